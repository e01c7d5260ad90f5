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

    /// Window sums over table rows `rows` (half-open) for output columns `x = 0..out.len()`, each over
    /// table columns `[x − lead, x − lead + side)` clipped to the table, as `f64`; `widths`
    /// gets each window's column count. `squares` selects the table of squares (which must
    /// have been built).
    pub fn row_sums(
        &self,
        squares: bool,
        rows: std::ops::Range<usize>,
        lead: usize,
        side: usize,
        out: &mut [f64],
        widths: &mut [f64],
    ) {
        let table = if squares {
            self.squares
                .as_deref()
                .expect("integral built with squares")
        } else {
            &self.sum
        };
        let stride = self.width + 1;
        let (y0, y1) = (rows.start, rows.end);
        let (t0, t1) = (
            &table[y0 * stride..(y0 + 1) * stride],
            &table[y1 * stride..(y1 + 1) * stride],
        );
        let n = out.len();
        let window = |x: usize| {
            let lo = x.saturating_sub(lead).min(self.width);
            let hi = (x + side).saturating_sub(lead).min(self.width);
            (lo, hi)
        };
        // Columns whose window lies inside the table: contiguous corner slices, no clipping.
        let first = lead.min(n);
        let end = (self.width + lead + 1).saturating_sub(side).clamp(first, n);
        for x in (0..first).chain(end..n) {
            let (lo, hi) = window(x);
            out[x] = exact_f64(t1[hi] + t0[lo] - t0[hi] - t1[lo]);
            widths[x] = (hi - lo) as f64;
        }
        if end > first {
            let (lo, hi) = (first - lead, first - lead + side);
            let len = end - first;
            let corners = t1[hi..hi + len]
                .iter()
                .zip(&t0[lo..lo + len])
                .zip(&t0[hi..hi + len])
                .zip(&t1[lo..lo + len]);
            for (o, (((a, b), c), d)) in out[first..end].iter_mut().zip(corners) {
                *o = exact_f64(a + b - c - d);
            }
            widths[first..end].fill(side as f64);
        }
    }
}

/// A window sum as `f64`, through `i64`: the same value (sums stay far below 2^63), but one
/// `cvtsi2sd` instead of SSE2's multi-instruction unsigned conversion.
#[inline]
fn exact_f64(sum: u64) -> f64 {
    debug_assert!(sum < 1 << 62);
    sum as i64 as f64
}
