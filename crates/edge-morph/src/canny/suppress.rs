//! Non-maximum suppression one row at a time, and hysteresis over the kept pixels.

use super::root_or_hypot;
use crate::bands::{band_rows_mut, on_threads};
use crate::mask::Mask;
use std::ops::Range;

/// A kept pixel in the suppression's byte mask: a local maximum `> low`.
pub(crate) const WEAK: u8 = 1;
/// A kept pixel `> high`: hysteresis starts from these. Marked in the same bytes as the weak
/// ones, so that row bands can suppress in parallel into disjoint rows and strong pixels
/// cost no memory of their own.
pub(crate) const STRONG: u8 = 3;

/// One row of the gradient: the derivatives and the screening magnitude the suppression
/// compares (`sqrt(dx² + dy²)`, unnormalised; see [`Screen`]).
#[derive(Clone, Copy)]
pub(crate) struct GradientRow<'a> {
    pub dx: &'a [f64],
    pub dy: &'a [f64],
    pub m: &'a [f64],
}

/// The gradient rows around row `y`.
pub(crate) struct Neighbourhood<'a> {
    pub up: GradientRow<'a>,
    pub row: GradientRow<'a>,
    pub down: GradientRow<'a>,
}

/// A suppression candidate, marked in the band's bytes until the maximum is known.
const CANDIDATE: u8 = 4;

/// How the suppression of one pass decides before the magnitude's maximum is known.
///
/// MATLAB compares `m = hypot(dx, dy) / max`, and `max` is known only once every row has been
/// seen. The suppression screens instead with the unnormalised `s = sqrt(dx² + dy²)`: within
/// 6 ε (relative) of `hypot(dx, dy) / max · max` where `dx² + dy²` is normal and finite (two
/// squares, a sum, a root, the division each round by half an ulp, and glibc's `hypot` is
/// within one ulp). The interpolated neighbours add non-negative terms with three more
/// roundings, so no compared quantity moves by more than 12 ε of itself, and a comparison
/// whose two sides differ by more than `margin` (relative to the larger; [`MARGIN`] leaves
/// ample room over 24 ε) comes out the same on MATLAB's values. A pixel below `low · max`
/// for the largest magnitude seen so far is below it for the final one too.
#[derive(Clone, Copy)]
pub(crate) struct Screen {
    /// `Some(margin)`: close calls are decided again from `hypot` ([`CannyPrecision::Exact`]);
    /// `None`: the screening magnitudes decide alone ([`CannyPrecision::Fast`]).
    ///
    /// [`CannyPrecision::Exact`]: super::CannyPrecision::Exact
    /// [`CannyPrecision::Fast`]: super::CannyPrecision::Fast
    pub margin: Option<f64>,
    /// The low threshold (on the normalised magnitude).
    pub low: f64,
}

/// The relative slack below which a screened comparison is decided again from `hypot`.
pub(crate) const MARGIN: f64 = 1e-12;

/// Screening magnitudes outside this range are close calls: there products may lose their
/// relative accuracy (subnormal) or overflow.
const SCREEN_RANGE: std::ops::RangeInclusive<f64> = 1e-290..=1e290;

/// What a band's suppression leaves for when the maximum is known ([`Pending::resolve`]).
#[derive(Default)]
pub(crate) struct Pending {
    /// The derivatives of each [`CANDIDATE`] pixel of the band, in raster order, a slice per
    /// row: on speckle a sixth of the pixels are candidates, and one growing vector would
    /// hold up to twice their 16 bytes each at its last doubling. (Their `hypot` alone would
    /// take half the memory, but it cost 8 % of the 8 Mpx pipeline's time; the threshold
    /// test needs it only when the screening magnitude is within the margin of a threshold.)
    gradients: Vec<Box<[(f64, f64)]>>,
    /// The current row's candidates' derivatives.
    row: Vec<(f64, f64)>,
    close_calls: Vec<CloseCall>,
}

/// A pixel whose screened comparisons were too close to call: its derivatives and the
/// `hypot` magnitudes of its 3 × 3 neighbourhood.
struct CloseCall {
    at: usize,
    gradient: (f64, f64),
    magnitudes: [[f64; 3]; 3],
}

/// Interpolated non-maximum suppression of interior row `y`, whose bytes in the band start at
/// `at`: marks the local maxima along the gradient that may be `> low` as [`CANDIDATE`]s,
/// or leaves them in `pending`. Border columns are never kept.
pub(crate) fn suppress_row<'a>(
    n: &Neighbourhood<'a>,
    screen: Screen,
    largest_so_far: f64,
    at: usize,
    keep: &mut [u8],
    pending: &mut Pending,
) {
    let rows = [n.up, n.row, n.down];
    let margin = screen.margin.unwrap_or(0.0);
    let floor = screen.low * largest_so_far * (1.0 - 2.0 * margin);
    // Each pixel's three neighbours in a row, as arrays (`array_windows` is newer than the
    // MSRV).
    let triples = |row: &'a [f64]| row.windows(3).map(|w| [w[0], w[1], w[2]]);
    let windows = triples(n.up.m).zip(triples(n.row.m)).zip(triples(n.down.m));
    let gradients = n.row.dx.iter().zip(n.row.dy).skip(1);
    for (x, (((up, row), down), (&ix, &iy))) in (1..).zip(windows.zip(gradients)) {
        let centre = row[1];
        if centre <= floor {
            continue;
        }
        let gradient = (ix, iy);
        let (is_max, close) = local_maximum(&[up, row, down], gradient, margin);
        if screen.margin.is_some() && (close || near(centre, 0.0, margin)) {
            let magnitudes = std::array::from_fn(|r| {
                std::array::from_fn(|c| rows[r].dx[x + c - 1].hypot(rows[r].dy[x + c - 1]))
            });
            pending.close_calls.push(CloseCall {
                at: at + x,
                gradient,
                magnitudes,
            });
        } else if is_max {
            keep[x] = CANDIDATE;
            pending.row.push(gradient);
        }
    }
    pending.gradients.push(pending.row.as_slice().into());
    pending.row.clear();
}

impl Pending {
    /// Turns the band's candidates and close calls into [`WEAK`] and [`STRONG`] pixels (or
    /// nothing), as MATLAB decides them on `m / max`: kept when `> low` and a local maximum,
    /// strong when `> high`. The candidates are compared on their screening magnitude, and on
    /// `hypot / max` where that is within `screen`'s margin of a threshold.
    pub(crate) fn resolve(
        self,
        keep: &mut [u8],
        max: f64,
        (low, high): (f64, f64),
        screen: Screen,
    ) {
        let mark = |m: f64| {
            if m > high {
                STRONG
            } else if m > low {
                WEAK
            } else {
                0
            }
        };
        let magnitude = |(dx, dy): (f64, f64)| {
            let m = root_or_hypot(dx, dy) / max;
            match screen.margin {
                Some(margin) if near(m, low, margin) || near(m, high, margin) => dx.hypot(dy) / max,
                _ => m,
            }
        };
        let mut gradients = self.gradients.iter().flat_map(|row| row.iter());
        for (byte, &gradient) in keep
            .iter_mut()
            .filter(|b| **b == CANDIDATE)
            .zip(&mut gradients)
        {
            *byte = mark(magnitude(gradient));
        }
        debug_assert!(gradients.next().is_none(), "one gradient per candidate");
        for call in self.close_calls {
            let m = call.magnitudes.map(|row| row.map(|m| m / max));
            if m[1][1] > low && local_maximum(&m, call.gradient, 0.0).0 {
                keep[call.at] = mark(m[1][1]);
            }
        }
    }
}

/// Whether `a` and `b` are within `margin` of each other (relative to the larger), or their
/// scale is out of [`SCREEN_RANGE`], or either is NaN: a comparison too close to call.
fn near(a: f64, b: f64, margin: f64) -> bool {
    let scale = a.abs().max(b.abs());
    !((a - b).abs() > margin * scale && SCREEN_RANGE.contains(&scale))
}

/// Whether the centre of the 3 × 3 magnitudes `m` (rows up, the pixel's, down), whose
/// derivatives are `(ix, iy)`, is at least both neighbours interpolated along its gradient;
/// and whether a comparison that decided it was [`near`] within `margin`.
#[inline(always)]
fn local_maximum(m: &[[f64; 3]; 3], (ix, iy): (f64, f64), margin: f64) -> (bool, bool) {
    let [up, row, down] = m;
    let centre = row[1];
    let mut close = false;
    let mut at_least_both = |g1: f64, g2: f64| {
        let first = centre >= g1;
        close |= near(centre, g1, margin) || (first && near(centre, g2, margin));
        first && centre >= g2
    };
    let lerp = |a: f64, b: f64, d: f64| a * (1.0 - d) + b * d;
    // A pixel may fall in two sectors on their boundary; it is kept if either keeps it.
    let mut kept = false;
    if (iy <= 0.0 && ix > -iy) || (iy >= 0.0 && ix < -iy) {
        let d = (iy / ix).abs();
        kept |= at_least_both(lerp(row[2], up[2], d), lerp(row[0], down[0], d));
    }
    if (ix > 0.0 && -iy >= ix) || (ix < 0.0 && -iy <= ix) {
        let d = (ix / iy).abs();
        kept |= at_least_both(lerp(up[1], up[2], d), lerp(down[1], down[0], d));
    }
    if (ix <= 0.0 && ix > iy) || (ix >= 0.0 && ix < iy) {
        let d = (ix / iy).abs();
        kept |= at_least_both(lerp(up[1], up[0], d), lerp(down[1], down[2], d));
    }
    if (iy < 0.0 && ix <= iy) || (iy > 0.0 && ix >= iy) {
        let d = (iy / ix).abs();
        kept |= at_least_both(lerp(row[0], up[0], d), lerp(row[2], down[2], d));
    }
    (kept, close)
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
    on_threads(band_rows_mut(bytes, w, bands), |band| {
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
    use crate::bands::row_bands;
    use proptest::prelude::*;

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
            let one = hysteresis(candidates.clone(), &row_bands(h, 1));
            let many = hysteresis(candidates, &row_bands(h, n));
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
        let kept = hysteresis(candidates, &row_bands(h, 3));
        assert_eq!(kept.count(), snake);
    }
}
