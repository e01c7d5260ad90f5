//! Summed-area tables of pixel values (and optionally their squares), in exact integers.

/// `sum[y·(w+1) + x]` = Σ of the pixels above and left of `(x, y)` (exclusive), likewise for
/// squares. `u64` holds any image up to 2.8·10¹⁴ pixels of 255², so every window sum is exact,
/// and so is its conversion to `f64` below 2^53.
pub(crate) struct Integral {
    width: usize,
    sum: Vec<u64>,
    squares: Option<Vec<u64>>,
}

impl Integral {
    /// Tables of the image whose row `y` is `pixels[rows[y]·stride + cols[x]]`: `rows` and
    /// `cols` map table coordinates to source coordinates (identity, or reflected padding).
    pub fn new(
        pixels: &[u8],
        stride: usize,
        rows: &[usize],
        cols: &[usize],
        with_squares: bool,
    ) -> Self {
        let (width, height) = (cols.len(), rows.len());
        let t = width + 1;
        let mut sum = vec![0u64; t * (height + 1)];
        let mut squares = with_squares.then(|| vec![0u64; t * (height + 1)]);
        let mut row_values = vec![0u8; width];
        for (y, &sy) in rows.iter().enumerate() {
            let src = &pixels[sy * stride..(sy + 1) * stride];
            for (v, &sx) in row_values.iter_mut().zip(cols) {
                *v = src[sx];
            }
            let (above, here) = sum.split_at_mut((y + 1) * t);
            let (above, here) = (&above[y * t..], &mut here[..t]);
            let mut running = 0u64;
            for x in 0..width {
                running += u64::from(row_values[x]);
                here[x + 1] = above[x + 1] + running;
            }
            if let Some(sq) = squares.as_mut() {
                let (above, here) = sq.split_at_mut((y + 1) * t);
                let (above, here) = (&above[y * t..], &mut here[..t]);
                let mut running = 0u64;
                for x in 0..width {
                    let v = u64::from(row_values[x]);
                    running += v * v;
                    here[x + 1] = above[x + 1] + running;
                }
            }
        }
        Self {
            width,
            sum,
            squares,
        }
    }

    /// Σ over columns `x0..x1` and rows `y0..y1` (half-open).
    #[inline]
    pub fn sum(&self, x0: usize, y0: usize, x1: usize, y1: usize) -> u64 {
        corner(&self.sum, self.width + 1, x0, y0, x1, y1)
    }

    /// Σ² over the same window; the table must have been built `with_squares`.
    #[inline]
    pub fn squares(&self, x0: usize, y0: usize, x1: usize, y1: usize) -> u64 {
        let sq = self.squares.as_ref().expect("integral built with squares");
        corner(sq, self.width + 1, x0, y0, x1, y1)
    }
}

#[inline]
fn corner(t: &[u64], s: usize, x0: usize, y0: usize, x1: usize, y1: usize) -> u64 {
    t[y1 * s + x1] + t[y0 * s + x0] - t[y0 * s + x1] - t[y1 * s + x0]
}
