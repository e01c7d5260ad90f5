//! Non-maximum suppression one row at a time, and hysteresis over the kept pixels.

use crate::mask::Mask;

/// One bit per pixel, row-major: the kept pixels whose magnitude is `> high`.
pub(crate) struct StrongPixels {
    words: Vec<u64>,
}

impl StrongPixels {
    pub(crate) fn new(pixels: usize) -> Self {
        Self {
            words: vec![0; pixels.div_ceil(64)],
        }
    }

    fn set(&mut self, i: usize) {
        self.words[i / 64] |= 1 << (i % 64);
    }

    /// The set pixels, in raster order.
    fn iter(&self) -> impl Iterator<Item = usize> + '_ {
        self.words.iter().enumerate().flat_map(|(k, &word)| {
            let mut rest = word;
            std::iter::from_fn(move || {
                (rest != 0).then(|| {
                    let bit = rest.trailing_zeros() as usize;
                    rest &= rest - 1;
                    k * 64 + bit
                })
            })
        })
    }
}

/// The magnitude rows around row `y` (normalised) and the raw derivatives of row `y`.
pub(crate) struct Neighbourhood<'a> {
    pub up: &'a [f64],
    pub row: &'a [f64],
    pub down: &'a [f64],
    pub gx: &'a [f64],
    pub gy: &'a [f64],
}

/// Interpolated non-maximum suppression of interior row `y`: marks in `keep` (the row's
/// bytes) the pixels that are local maxima along the gradient and `> low`, and in `strong`
/// those of them `> high`. Border columns are never kept.
pub(crate) fn suppress_row(
    n: &Neighbourhood<'_>,
    (low, high): (f64, f64),
    keep: &mut [u8],
    strong: &mut StrongPixels,
    row_start: usize,
) {
    let Neighbourhood {
        up,
        row,
        down,
        gx,
        gy,
    } = *n;
    let w = row.len();
    for x in 1..w.saturating_sub(1) {
        let m = row[x];
        if m <= low {
            continue;
        }
        let (ix, iy) = (gx[x], gy[x]);
        // A pixel may fall in two sectors on their boundary; it is kept if either keeps it.
        let mut is_max = false;
        if (iy <= 0.0 && ix > -iy) || (iy >= 0.0 && ix < -iy) {
            let d = (iy / ix).abs();
            let g1 = row[x + 1] * (1.0 - d) + up[x + 1] * d;
            let g2 = row[x - 1] * (1.0 - d) + down[x - 1] * d;
            is_max |= m >= g1 && m >= g2;
        }
        if (ix > 0.0 && -iy >= ix) || (ix < 0.0 && -iy <= ix) {
            let d = (ix / iy).abs();
            let g1 = up[x] * (1.0 - d) + up[x + 1] * d;
            let g2 = down[x] * (1.0 - d) + down[x - 1] * d;
            is_max |= m >= g1 && m >= g2;
        }
        if (ix <= 0.0 && ix > iy) || (ix >= 0.0 && ix < iy) {
            let d = (ix / iy).abs();
            let g1 = up[x] * (1.0 - d) + up[x - 1] * d;
            let g2 = down[x] * (1.0 - d) + down[x + 1] * d;
            is_max |= m >= g1 && m >= g2;
        }
        if (iy < 0.0 && ix <= iy) || (iy > 0.0 && ix >= iy) {
            let d = (iy / ix).abs();
            let g1 = row[x - 1] * (1.0 - d) + up[x - 1] * d;
            let g2 = row[x + 1] * (1.0 - d) + down[x + 1] * d;
            is_max |= m >= g1 && m >= g2;
        }
        if is_max {
            keep[x] = 1;
            if m > high {
                strong.set(row_start + x);
            }
        }
    }
}

/// Keeps the 8-connected groups of `candidates` that contain a strong pixel and clears the
/// rest, in place: a flood fill from each strong pixel, whose stack holds each kept pixel at
/// most once (no component table: that took 5 bytes per pixel on speckle).
///
/// Candidates are interior pixels (the suppression never keeps a border pixel), so every
/// neighbour of one is inside the image.
pub(crate) fn hysteresis(mut candidates: Mask, strong: &StrongPixels) -> Mask {
    const KEPT: u8 = 2;
    let w = candidates.width();
    let bytes = candidates.bytes_mut();
    let mut stack: Vec<usize> = Vec::new();
    for seed in strong.iter() {
        if bytes[seed] != 1 {
            continue;
        }
        bytes[seed] = KEPT;
        stack.push(seed);
        while let Some(i) = stack.pop() {
            debug_assert!(i % w != 0 && i % w != w - 1 && i >= w, "border pixel {i}");
            for j in crate::mask::neighbours_8(i, w) {
                if bytes[j] == 1 {
                    bytes[j] = KEPT;
                    stack.push(j);
                }
            }
        }
    }
    for b in bytes.iter_mut() {
        *b = u8::from(*b == KEPT);
    }
    candidates
}
