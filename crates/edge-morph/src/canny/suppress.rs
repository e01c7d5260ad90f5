//! Non-maximum suppression one row at a time, and hysteresis over the kept pixels.

use crate::components::{Components, Connectivity};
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

    fn any_in(&self, range: std::ops::Range<usize>) -> bool {
        range
            .into_iter()
            .any(|i| self.words[i / 64] >> (i % 64) & 1 == 1)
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

/// Keeps the 8-connected groups of `candidates` that contain a strong pixel; clears the rest
/// in place.
pub(crate) fn hysteresis(mut candidates: Mask, strong: &StrongPixels) -> Mask {
    let w = candidates.width();
    let components = Components::of(candidates.view(), true, Connectivity::Eight);
    let mut is_strong = vec![false; components.count];
    for (run, c) in components.iter() {
        if !is_strong[c] {
            let start = run.y as usize * w;
            is_strong[c] = strong.any_in(start + run.x0 as usize..start + run.x1 as usize);
        }
    }
    let bytes = candidates.bytes_mut();
    for (run, c) in components.iter() {
        if !is_strong[c] {
            let start = run.y as usize * w;
            bytes[start + run.x0 as usize..start + run.x1 as usize].fill(0);
        }
    }
    candidates
}
