//! Non-maximum suppression one row at a time, and hysteresis over the kept pixels.

use crate::mask::Mask;
use std::ops::Range;

/// A kept pixel in the suppression's byte mask: a local maximum `> low`.
pub(crate) const WEAK: u8 = 1;
/// A kept pixel `> high`: hysteresis starts from these. Marked in the same bytes as the weak
/// ones, so that row bands can suppress in parallel into disjoint rows and strong pixels
/// cost no memory of their own.
pub(crate) const STRONG: u8 = 3;

/// The magnitude rows around row `y` (normalised) and the raw derivatives of row `y`.
pub(crate) struct Neighbourhood<'a> {
    pub up: &'a [f64],
    pub row: &'a [f64],
    pub down: &'a [f64],
    pub gx: &'a [f64],
    pub gy: &'a [f64],
}

/// Interpolated non-maximum suppression of interior row `y`: marks in `keep` (the row's
/// bytes) the pixels that are local maxima along the gradient and `> low` as [`WEAK`], or as
/// [`STRONG`] when they are `> high`. Border columns are never kept.
pub(crate) fn suppress_row(n: &Neighbourhood<'_>, (low, high): (f64, f64), keep: &mut [u8]) {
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
            keep[x] = if m > high { STRONG } else { WEAK };
        }
    }
}

/// Marks the hysteresis has made: a pixel of a group that holds a strong one.
const KEPT: u8 = 2;

/// Keeps the 8-connected groups of `candidates` ([`WEAK`] and [`STRONG`] bytes) that contain
/// a strong pixel and clears the rest, in place. The groups kept do not depend on the order
/// of the seeds, so the row `bands` (one band: the whole image) are flooded each on its own
/// thread, from their strong pixels and within their rows; then every pair of neighbours
/// across a band border, one kept and one still a candidate, floods on from the candidate
/// over the whole image. A group with a strong pixel is kept within the band of that pixel,
/// and every way out of the kept pixels into the group's candidates crosses such a border.
///
/// Candidates are interior pixels (the suppression never keeps a border pixel), so every
/// neighbour of one is inside the image.
pub(crate) fn hysteresis(mut candidates: Mask, bands: &[Range<usize>]) -> Mask {
    let w = candidates.width();
    let bytes = candidates.bytes_mut();
    super::on_threads(super::band_rows_mut(bytes, w, bands), |band| {
        let mut stack = Vec::new();
        let mut from = 0;
        while let Some(offset) = band[from..].iter().position(|&b| b == STRONG) {
            let seed = from + offset;
            from = seed + 1;
            flood(band, w, seed, &mut stack);
        }
    });
    let mut stack = Vec::new();
    for border in bands.iter().skip(1).map(|b| b.start) {
        for x in 1..w.saturating_sub(1) {
            for (kept_row, other_row) in [(border - 1, border), (border, border - 1)] {
                if bytes[kept_row * w + x] != KEPT {
                    continue;
                }
                for j in other_row * w + x - 1..=other_row * w + x + 1 {
                    if bytes[j] == WEAK || bytes[j] == STRONG {
                        flood(bytes, w, j, &mut stack);
                    }
                }
            }
        }
    }
    for b in bytes.iter_mut() {
        *b = u8::from(*b == KEPT);
    }
    candidates
}

/// Marks `seed` and every candidate 8-connected to it [`KEPT`], through `bytes` (rows of width
/// `w`: the image, or a band of it, whose neighbours beyond its first and last rows are not
/// followed). The stack holds each kept pixel at most once (no component table: that took 5
/// bytes per pixel on speckle).
fn flood(bytes: &mut [u8], w: usize, seed: usize, stack: &mut Vec<usize>) {
    bytes[seed] = KEPT;
    stack.push(seed);
    while let Some(i) = stack.pop() {
        debug_assert!(i % w != 0 && i % w != w - 1, "border pixel {i}");
        // Above the first row the index wraps to far beyond the end, and is skipped too.
        let neighbours = [
            i.wrapping_sub(w + 1),
            i.wrapping_sub(w),
            i.wrapping_sub(w - 1),
            i - 1,
            i + 1,
            i + w - 1,
            i + w,
            i + w + 1,
        ];
        for j in neighbours {
            if let Some(b @ (&mut WEAK | &mut STRONG)) = bytes.get_mut(j) {
                *b = KEPT;
                stack.push(j);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn bands(h: usize, n: usize) -> Vec<Range<usize>> {
        (0..n).map(|b| b * h / n..(b + 1) * h / n).collect()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        /// Flooding in row bands keeps the same pixels as one flood over the whole image, for
        /// groups that wind across the borders any number of times.
        #[test]
        fn banded_hysteresis_keeps_what_one_flood_keeps(
            (w, h, marks) in (3usize..16, 3usize..40).prop_flat_map(|(w, h)| {
                let marks = prop::collection::vec(
                    prop_oneof![6 => Just(0u8), 6 => Just(WEAK), 1 => Just(STRONG)],
                    w * h,
                );
                (Just(w), Just(h), marks)
            }),
            n in 2usize..8,
        ) {
            // Candidates are interior pixels only.
            let mut candidates = Mask::new(w, h);
            for (i, b) in candidates.bytes_mut().iter_mut().enumerate() {
                let (x, y) = (i % w, i / w);
                if x > 0 && x < w - 1 && y > 0 && y < h - 1 {
                    *b = marks[i];
                }
            }
            let one = hysteresis(candidates.clone(), &bands(h, 1));
            let many = hysteresis(candidates, &bands(h, n.min(h)));
            prop_assert_eq!(many, one);
        }
    }

    #[test]
    fn a_group_winding_through_three_bands_is_kept_whole() {
        // A snake down column 1, along row 7, up column 5 and back down column 9 to its one
        // strong pixel at the bottom, across bands of 3 rows each.
        let (w, h) = (11, 9);
        let mut candidates = Mask::new(w, h);
        let on_snake = |x: usize, y: usize| {
            (x == 1 && (1..=7).contains(&y))
                || (y == 7 && (1..=5).contains(&x))
                || (x == 5 && (1..=7).contains(&y))
                || (y == 1 && (5..=9).contains(&x))
                || (x == 9 && (1..=7).contains(&y))
        };
        for (i, b) in candidates.bytes_mut().iter_mut().enumerate() {
            if on_snake(i % w, i / w) {
                *b = WEAK;
            }
        }
        candidates.bytes_mut()[7 * w + 9] = STRONG;
        let snake = candidates.bytes_mut().iter().filter(|&&b| b != 0).count();
        let kept = hysteresis(candidates, &bands(h, 3));
        assert_eq!(kept.count(), snake);
    }
}
