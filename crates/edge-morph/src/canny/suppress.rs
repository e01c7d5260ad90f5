//! Non-maximum suppression one row at a time, and hysteresis over the kept pixels.

use super::root_or_hypot;
use crate::bands::{band_rows_mut, on_threads, streaming_pass_bands};
use crate::mask::Mask;
use std::ops::Range;

/// A kept pixel in the suppression's byte mask: a local maximum `> low`.
pub(crate) const WEAK: u8 = 1;
/// A kept pixel `> high`: hysteresis starts from these. Marked in the same bytes as the weak
/// ones, so that row bands can suppress in parallel into disjoint rows and strong pixels
/// cost no memory of their own.
pub(crate) const STRONG: u8 = 3;
/// A suppression candidate, marked in the band's bytes until the maximum is known.
const CANDIDATE: u8 = 4;
/// Marks the hysteresis has made: a pixel of a group that holds a strong one.
const KEPT: u8 = 2;
/// A pixel of an edge that touches a band border, once counted ([`hysteresis`]).
const COUNTED: u8 = 8;

/// The marks' bits, which the passes test instead of comparing each mark: the candidates of
/// the hysteresis ([`WEAK`], [`STRONG`]) are the odd marks; no other mark has [`CANDIDATE`]'s
/// bit ([`Pending::resolve`] finds the candidates by it); and when the kept pixels are
/// counted, no strong pixel is left (each was a seed), so [`KEPT`] is the only mark left with
/// its bit.
const ODD: u8 = 1;
const _: () = {
    let marks = [WEAK, STRONG, CANDIDATE, KEPT, COUNTED];
    let mut i = 0;
    while i < marks.len() {
        let m = marks[i];
        assert!((m & ODD == 1) == (m == WEAK || m == STRONG));
        assert!((m & CANDIDATE != 0) == (m == CANDIDATE));
        assert!((m & KEPT != 0) == (m == KEPT || m == STRONG));
        i += 1;
    }
};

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
    /// Each row's slice comes with the offset of the row's first byte in the band, so that
    /// [`Pending::resolve`] marks a row at a time. The first `rows` entries are this pass's;
    /// the vectors are kept (cleared) for the next pass over an image through the same
    /// [`Workspace`](crate::Workspace), which then neither allocates nor faults in fresh
    /// pages for them.
    gradients: Vec<(usize, Vec<Gradient>)>,
    rows: usize,
    /// The image's width: each row's bytes in the band.
    width: usize,
    /// The current row's candidates' columns (scratch; one slot per pixel).
    maxima_at: Vec<u32>,
    close_calls: Vec<CloseCall>,
    /// The current row's classification (scratch, one byte per pixel).
    codes: Vec<u8>,
}

/// A pixel's derivatives `(dx, dy)`.
type Gradient = (f64, f64);

/// A pixel whose screened comparisons were too close to call: its derivatives and the
/// `hypot` magnitudes of its 3 × 3 neighbourhood.
struct CloseCall {
    at: usize,
    gradient: (f64, f64),
    magnitudes: [[f64; 3]; 3],
}

/// What the suppression makes of one pixel before the magnitude's maximum is known.
const SKIP: u8 = 0;
const MAXIMUM: u8 = 1;
const CLOSE_CALL: u8 = 2;

/// Interpolated non-maximum suppression of interior row `y`, whose bytes in the band start at
/// `at`: marks the local maxima along the gradient that may be `> low` as [`CANDIDATE`]s,
/// or leaves them in `pending`. Border columns are never kept.
pub(crate) fn suppress_row(
    n: &Neighbourhood<'_>,
    screen: Screen,
    largest_so_far: f64,
    at: usize,
    keep: &mut [u8],
    pending: &mut Pending,
) {
    let w = n.row.m.len();
    debug_assert_eq!(w, pending.width, "rows of the image's width");
    pending.codes.resize(w, SKIP);
    crate::simd::dispatch(ClassifyRow {
        n,
        screen,
        largest_so_far,
        codes: &mut pending.codes,
    });
    let rows = [n.up, n.row, n.down];
    // Branch-free for the maxima (a random sixth of the pixels on speckle): every pixel's
    // column is written at the end of the row's list, which grows by one only for a maximum;
    // their marks and derivatives follow in a loop over the maxima alone. Groups of pixels
    // that are all skipped (most of a smooth image) are passed over whole.
    pending.maxima_at.resize(w, 0);
    let mut maxima = 0;
    let interior = 1..w.saturating_sub(1);
    for start in interior.clone().step_by(GROUP) {
        let group = start..(start + GROUP).min(interior.end);
        let codes = &pending.codes[group.clone()];
        if codes.iter().fold(SKIP, |any, &code| any | code) == SKIP {
            continue;
        }
        for (x, &code) in group.zip(codes) {
            pending.maxima_at[maxima] = x as u32;
            maxima += usize::from(code == MAXIMUM);
            if code == CLOSE_CALL {
                let magnitudes = std::array::from_fn(|r| {
                    std::array::from_fn(|c| rows[r].dx[x + c - 1].hypot(rows[r].dy[x + c - 1]))
                });
                pending.close_calls.push(CloseCall {
                    at: at + x,
                    gradient: (n.row.dx[x], n.row.dy[x]),
                    magnitudes,
                });
            }
        }
    }
    let maxima_at = &pending.maxima_at[..maxima];
    for &x in maxima_at {
        keep[x as usize] = CANDIDATE;
    }
    let (dx, dy) = (n.row.dx, n.row.dy);
    let gradients = maxima_at.iter().map(|&x| (dx[x as usize], dy[x as usize]));
    if pending.rows == pending.gradients.len() {
        pending.gradients.push((at, Vec::new()));
    }
    let (row_at, row) = &mut pending.gradients[pending.rows];
    *row_at = at;
    row.clear();
    row.extend(gradients);
    pending.rows += 1;
}

/// Classifies the interior pixels of a row into `codes` ([`SKIP`], [`MAXIMUM`] or
/// [`CLOSE_CALL`]) under [`crate::simd::dispatch`] (AVX-512 or AVX2 where the CPU has it): the
/// same operations per pixel in the same order on every machine, so the same decisions.
struct ClassifyRow<'a, 'n> {
    n: &'a Neighbourhood<'n>,
    screen: Screen,
    largest_so_far: f64,
    codes: &'a mut [u8],
}

impl pulp::WithSimd for ClassifyRow<'_, '_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<V: pulp::Simd>(self, _: V) {
        let Self {
            n,
            screen,
            largest_so_far,
            codes,
        } = self;
        let w = codes.len();
        if w < 3 {
            return;
        }
        let margin = screen.margin.unwrap_or(0.0);
        let floor = screen.low * largest_so_far * (1.0 - 2.0 * margin);
        // Interior pixel `i + 1` reads index `i + k` of each `[k]` slice below: equal lengths
        // let the compiler drop the bounds checks and vectorise the loop.
        let count = w - 2;
        let (up, row, down) = (
            shifted(n.up.m, count),
            shifted(n.row.m, count),
            shifted(n.down.m, count),
        );
        let (dx, dy) = (&n.row.dx[1..count + 1], &n.row.dy[1..count + 1]);
        let codes = &mut codes[1..count + 1];
        let rows = [up, row, down];
        // Rows where few pixels pass the floor (smooth grey images) skip the rest one by one,
        // as a branch that predicts well; rows where many do (speckle) are tested whole.
        let passing = row[1].iter().filter(|&&m| above_floor(m, floor)).count();
        if passing * SPARSE_ROW_FRACTION < count {
            // A search with an early exit, which the compiler does not turn back into a
            // vectorised test of every pixel.
            codes.fill(SKIP);
            let mut from = 0;
            while let Some(k) = row[1][from..].iter().position(|&m| above_floor(m, floor)) {
                let i = from + k;
                codes[i] = classify(around(&rows, i), (dx[i], dy[i]), screen, floor);
                from = i + 1;
            }
        } else {
            for (i, c) in codes.iter_mut().enumerate() {
                *c = classify(around(&rows, i), (dx[i], dy[i]), screen, floor);
            }
        }
    }
}

/// Pixels whose codes are checked together for a skip.
const GROUP: usize = 8;

/// A row is sparse when fewer than one pixel in this many passes the suppression's floor.
const SPARSE_ROW_FRACTION: usize = 8;

impl Pending {
    /// Nothing pending, for rows `width` pixels wide; the buffers of an earlier pass are kept.
    pub(crate) fn reset(&mut self, width: usize) {
        self.rows = 0;
        self.width = width;
        self.close_calls.clear();
    }

    /// Turns the band's candidates and close calls into [`WEAK`] and [`STRONG`] pixels (or
    /// nothing), as MATLAB decides them on `m / max`: kept when `> low` and a local maximum,
    /// strong when `> high`. The candidates are compared on their screening magnitude, and on
    /// `hypot / max` where that is within `screen`'s margin of a threshold.
    pub(crate) fn resolve(
        &mut self,
        keep: &mut [u8],
        max: f64,
        (low, high): (f64, f64),
        screen: Screen,
    ) {
        let mut marks = Vec::new();
        for (at, gradients) in &self.gradients[..self.rows] {
            marks.clear();
            marks.resize(gradients.len(), 0);
            crate::simd::dispatch(MarkCandidates {
                gradients,
                max,
                thresholds: (low, high),
                margin: screen.margin,
                marks: &mut marks,
            });
            for (mark, &gradient) in marks.iter_mut().zip(gradients.iter()) {
                if *mark == RECHECK {
                    *mark = rechecked(gradient, max, (low, high), screen.margin);
                }
            }
            // Eight bytes at a time: the row's bytes are 0 or [`CANDIDATE`], the only mark
            // with its bit, and each candidate takes the next mark. A select per byte (the
            // loop carried a count through every byte) made the 8 Mpx mosaic's resolution
            // take up to 1.2× as long on one thread and 1.2–1.3× on two (four traces of 10
            // pipelines, the two builds in turn, 2026-12-20).
            let mut next = 0;
            let mut chunks = keep[*at..*at + self.width].chunks_exact_mut(8);
            for chunk in &mut chunks {
                let word = u64::from_le_bytes((&*chunk).try_into().expect("8 bytes"));
                let mut found = word & u64::from_ne_bytes([CANDIDATE; 8]);
                while found != 0 {
                    chunk[found.trailing_zeros() as usize / 8] = marks[next];
                    next += 1;
                    found &= found - 1;
                }
            }
            for byte in chunks.into_remainder() {
                if *byte == CANDIDATE {
                    *byte = marks[next];
                    next += 1;
                }
            }
            debug_assert_eq!(next, gradients.len(), "one gradient per candidate");
        }
        for call in self.close_calls.drain(..) {
            let m = call.magnitudes.map(|row| row.map(|m| m / max));
            if m[1][1] > low && local_maximum(&m, call.gradient, 0.0).0 {
                keep[call.at] = mark(m[1][1], (low, high));
            }
        }
    }
}

/// A candidate's mark that [`MarkCandidates`] leaves to [`rechecked`].
const RECHECK: u8 = 0xFF;

/// What a kept pixel of normalised magnitude `m` becomes: [`STRONG`] above `high`, [`WEAK`]
/// above `low`, else nothing.
#[inline(always)]
fn mark(m: f64, (low, high): (f64, f64)) -> u8 {
    if m > high {
        STRONG
    } else if m > low {
        WEAK
    } else {
        0
    }
}

/// The marks of one row's candidates from their derivatives, under [`crate::simd::dispatch`]
/// (the roots and divisions vectorise): `sqrt(dx² + dy²) / max` where the sum of squares is
/// in [`ROOT_RANGE`] and the result is not within `margin` of a threshold, else [`RECHECK`].
///
/// [`ROOT_RANGE`]: super::ROOT_RANGE
struct MarkCandidates<'a> {
    gradients: &'a [Gradient],
    max: f64,
    thresholds: (f64, f64),
    margin: Option<f64>,
    marks: &'a mut [u8],
}

impl pulp::WithSimd for MarkCandidates<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<V: pulp::Simd>(self, _: V) {
        let (low, high) = self.thresholds;
        let (checked, margin) = (self.margin.is_some(), self.margin.unwrap_or(0.0));
        let range = super::ROOT_RANGE;
        for (mark_out, &(dx, dy)) in self.marks.iter_mut().zip(self.gradients) {
            let squared = dx * dx + dy * dy;
            let m = squared.sqrt() / self.max;
            let rooted = (squared >= *range.start()) & (squared <= *range.end());
            let close = checked & (near(m, low, margin) | near(m, high, margin));
            let code = mark(m, self.thresholds);
            *mark_out = if rooted & !close { code } else { RECHECK };
        }
    }
}

/// The mark of a candidate [`MarkCandidates`] could not settle: on `root_or_hypot / max`, and
/// on `hypot / max` where that is within `margin` of a threshold, as MATLAB's values decide.
fn rechecked((dx, dy): Gradient, max: f64, thresholds: (f64, f64), margin: Option<f64>) -> u8 {
    let (low, high) = thresholds;
    let m = root_or_hypot(dx, dy) / max;
    let m = match margin {
        Some(margin) if near(m, low, margin) || near(m, high, margin) => dx.hypot(dy) / max,
        _ => m,
    };
    mark(m, thresholds)
}

/// The 3 × 3 magnitudes around pixel `i` of [`shifted`] rows (up, the pixel's, down).
#[inline(always)]
fn around(rows: &[[&[f64]; 3]; 3], i: usize) -> [[f64; 3]; 3] {
    let [up, row, down] = rows;
    [
        [up[0][i], up[1][i], up[2][i]],
        [row[0][i], row[1][i], row[2][i]],
        [down[0][i], down[1][i], down[2][i]],
    ]
}

/// `r[k..k + count]` for `k` = 0, 1, 2: each pixel's left neighbour, itself and its right one.
#[inline(always)]
fn shifted(r: &[f64], count: usize) -> [&[f64]; 3] {
    [&r[..count], &r[1..count + 1], &r[2..count + 2]]
}

/// Whether a pixel of magnitude `m` goes on to the suppression's tests. Not `m > floor`: a
/// NaN goes on too, as it always has.
#[inline(always)]
#[allow(clippy::neg_cmp_op_on_partial_ord)]
fn above_floor(m: f64, floor: f64) -> bool {
    !(m <= floor)
}

/// The [`ClassifyRow`] code of a pixel with magnitudes `m` around it and `gradient`.
#[inline(always)]
fn classify(m: [[f64; 3]; 3], gradient: (f64, f64), screen: Screen, floor: f64) -> u8 {
    let centre = m[1][1];
    let margin = screen.margin.unwrap_or(0.0);
    let (is_max, close) = local_maximum(&m, gradient, margin);
    let passes = above_floor(centre, floor);
    let close = screen.margin.is_some() & (close | near(centre, 0.0, margin));
    let code = if close {
        CLOSE_CALL
    } else {
        u8::from(is_max) * MAXIMUM
    };
    u8::from(passes) * code
}

/// Whether `a` and `b` are within `margin` of each other (relative to the larger), or their
/// scale is out of [`SCREEN_RANGE`], or either is NaN: a comparison too close to call.
#[inline(always)]
fn near(a: f64, b: f64, margin: f64) -> bool {
    let scale = a.abs().max(b.abs());
    let in_range = (scale >= *SCREEN_RANGE.start()) & (scale <= *SCREEN_RANGE.end());
    !(((a - b).abs() > margin * scale) & in_range)
}

/// Whether the centre of the 3 × 3 magnitudes `m` (rows up, the pixel's, down), whose
/// derivatives are `(ix, iy)`, is at least both neighbours interpolated along its gradient;
/// and whether a comparison that decided it was [`near`] within `margin`.
#[inline(always)]
fn local_maximum(m: &[[f64; 3]; 3], (ix, iy): (f64, f64), margin: f64) -> (bool, bool) {
    let [up, row, down] = m;
    let centre = row[1];
    // The four sectors of the gradient's direction; every non-zero gradient lies in exactly
    // one (a zero or NaN one in none). The neighbours are chosen by selects rather than
    // branches, so that [`ClassifyRow`] vectorises.
    let a = (iy <= 0.0) & (ix > -iy) | (iy >= 0.0) & (ix < -iy);
    let b = (ix > 0.0) & (-iy >= ix) | (ix < 0.0) & (-iy <= ix);
    let c = (ix <= 0.0) & (ix > iy) | (ix >= 0.0) & (ix < iy);
    let d = (iy < 0.0) & (ix <= iy) | (iy > 0.0) & (ix >= iy);
    let pick = |condition: bool, yes: f64, no: f64| if condition { yes } else { no };
    // Sectors a and d interpolate between a row neighbour and a diagonal by |iy / ix|, b and c
    // between a column neighbour and a diagonal by |ix / iy|.
    let along_row = a | d;
    let fraction = (pick(along_row, iy, ix) / pick(along_row, ix, iy)).abs();
    let (first_from, second_from) = (
        pick(along_row, pick(a, row[2], row[0]), up[1]),
        pick(along_row, pick(a, row[0], row[2]), down[1]),
    );
    let towards_right_up = a | b;
    let (first_to, second_to) = (
        pick(towards_right_up, up[2], up[0]),
        pick(towards_right_up, down[0], down[2]),
    );
    let lerp = |from: f64, to: f64| from * (1.0 - fraction) + to * fraction;
    let (g1, g2) = (lerp(first_from, first_to), lerp(second_from, second_to));
    let within = a | b | c | d;
    let first = centre >= g1;
    let close = near(centre, g1, margin) | (first & near(centre, g2, margin));
    (within & first & (centre >= g2), within & close)
}

/// The edges that [`hysteresis`] keeps, and the pixel count of each of their 8-connected
/// components, ascending.
pub(crate) struct Kept {
    pub edges: Mask,
    pub component_areas: Vec<u64>,
}

/// Keeps the 8-connected groups of `candidates` ([`WEAK`] and [`STRONG`] bytes) that contain
/// a strong pixel and clears the rest, in place. The groups kept do not depend on the order
/// of the seeds, so the row `bands` (one band: the whole image) are flooded each on its own
/// thread, from their strong pixels and within their rows; then every pair of neighbours
/// across a band border, one kept and one still a candidate, floods on from the candidate
/// over the whole image. A group with a strong pixel is kept within the band of that pixel,
/// and every way out of the kept pixels into the group's candidates crosses such a border.
///
/// A kept group is one component of the edges (two kept groups that touched would be one), so
/// the floods count the components' pixels too, for N_x without labelling the edges again: a
/// band's flood that reaches neither its first nor its last row is a whole component; the
/// components on those rows are counted by one more flood over the kept pixels, at the end.
///
/// Candidates are interior pixels (the suppression never keeps a border pixel), so every
/// neighbour of one is inside the image.
pub(crate) fn hysteresis(mut candidates: Mask, bands: &[Range<usize>]) -> Kept {
    let (w, h) = (candidates.width(), candidates.height());
    let bytes = candidates.bytes_mut();
    let inside = on_threads(band_rows_mut(bytes, w, bands), |band| {
        let mut stack = Vec::new();
        let mut areas = Vec::new();
        let mut from = 0;
        // A vectorised search: a byte at a time, the seeds' search was 1.2–1.6 % of the
        // samples of the 8 Mpx mosaic's pipeline (`perf record` of `bench-peers-worker`).
        while let Some(offset) = memchr::memchr(STRONG, &band[from..]) {
            let seed = from + offset;
            from = seed + 1;
            let group = flood(band, w, seed, &mut stack, Follow::Candidates);
            if !group.at_first_or_last_row {
                areas.push(group.area);
            }
        }
        areas
    });
    let mut stack = Vec::new();
    let borders: Vec<usize> = bands.iter().skip(1).map(|b| b.start).collect();
    for &border in &borders {
        for x in 1..w.saturating_sub(1) {
            for (kept_row, other_row) in [(border - 1, border), (border, border - 1)] {
                if bytes[kept_row * w + x] != KEPT {
                    continue;
                }
                for j in other_row * w + x - 1..=other_row * w + x + 1 {
                    if bytes[j] & ODD == 1 {
                        flood(bytes, w, j, &mut stack, Follow::Candidates);
                    }
                }
            }
        }
    }
    let mut component_areas = inside.concat();
    // Every band's first and last rows are the rows either side of a border (the image's
    // first and last rows hold no candidates).
    for &border in &borders {
        for y in [border - 1, border] {
            for i in y * w..(y + 1) * w {
                if bytes[i] == KEPT {
                    component_areas.push(flood(bytes, w, i, &mut stack, Follow::Kept).area);
                }
            }
        }
    }
    component_areas.sort_unstable();
    let streaming = streaming_pass_bands(w, h, bands.len());
    on_threads(band_rows_mut(bytes, w, &streaming), |band| {
        for b in band {
            *b = u8::from(*b == KEPT) | u8::from(*b == COUNTED);
        }
    });
    Kept {
        edges: candidates,
        component_areas,
    }
}

/// What a [`flood`] follows and marks: the candidates, marking them [`KEPT`], or the kept
/// pixels, marking them [`COUNTED`].
#[derive(Clone, Copy)]
enum Follow {
    Candidates,
    Kept,
}

/// The pixels one [`flood`] marked, and whether one of them is on the first or last row of
/// its `bytes`.
struct Group {
    area: u64,
    at_first_or_last_row: bool,
}

/// Marks `seed` and every pixel 8-connected to it that `follow` names, through `bytes` (rows
/// of width `w`: the image, or a band of it, whose neighbours beyond its first and last rows
/// are not followed). The stack holds each marked pixel at most once (no component table:
/// that took 5 bytes per pixel on speckle).
fn flood(bytes: &mut [u8], w: usize, seed: usize, stack: &mut Vec<usize>, follow: Follow) -> Group {
    let (open, mark) = match follow {
        Follow::Candidates => (ODD, KEPT),
        Follow::Kept => (KEPT, COUNTED),
    };
    let last_row = bytes.len().saturating_sub(w);
    let mut group = Group {
        area: 0,
        at_first_or_last_row: false,
    };
    bytes[seed] = mark;
    stack.push(seed);
    while let Some(i) = stack.pop() {
        debug_assert!(i % w != 0 && i % w != w - 1, "border pixel {i}");
        group.area += 1;
        group.at_first_or_last_row |= i < w || i >= last_row;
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
        // Which neighbours are still open, as bits, without a branch for each: a test and
        // branch per neighbour took 9–28 % longer over the 8 Mpx mosaic's hysteresis (six
        // traces of 10 pipelines, the two in turn, 2026-12-20). The same pixels are pushed
        // in the same order. The candidates are the odd marks, and when the kept pixels are
        // counted [`KEPT`] is the only mark left with its bit ([`ODD`]).
        let mut opened = 0u32;
        for (k, &j) in neighbours.iter().enumerate() {
            opened |= u32::from(bytes.get(j).map_or(0, |&b| u8::from(b & open != 0))) << k;
        }
        while opened != 0 {
            let j = neighbours[opened.trailing_zeros() as usize];
            opened &= opened - 1;
            bytes[j] = mark;
            stack.push(j);
        }
    }
    group
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bands::row_bands;
    use crate::components::Components;
    use proptest::prelude::*;

    /// The suppression's test as it was written before it went branch-free: one `if` per
    /// sector, the reference the branch-free [`local_maximum`] must equal.
    fn local_maximum_by_branches(
        m: &[[f64; 3]; 3],
        (ix, iy): (f64, f64),
        margin: f64,
    ) -> (bool, bool) {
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

    /// Magnitudes with ties (a few grey values), zeros and wide ranges; gradients on and off
    /// the sectors' boundaries (`ix = ±iy`, either zero) and NaN.
    fn magnitude() -> impl Strategy<Value = f64> {
        prop_oneof![
            (0u8..4).prop_map(f64::from),
            0.0..10.0f64,
            (-300.0..300.0f64).prop_map(|e| 10f64.powf(e)),
        ]
    }

    fn gradient() -> impl Strategy<Value = (f64, f64)> {
        let component = prop_oneof![
            Just(0.0),
            Just(-0.0),
            (-3i8..=3).prop_map(f64::from),
            -10.0..10.0f64,
            Just(f64::NAN),
        ];
        (component.clone(), component, 0u8..3).prop_map(|(x, y, tie)| match tie {
            0 => (x, y),
            1 => (x, x),
            _ => (x, -x),
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]

        #[test]
        fn the_branch_free_test_decides_as_the_branches_did(
            m in prop::array::uniform3(prop::array::uniform3(magnitude())),
            gradient in gradient(),
            margin in prop_oneof![Just(0.0), Just(MARGIN), Just(1e-3)],
        ) {
            prop_assert_eq!(
                local_maximum(&m, gradient, margin),
                local_maximum_by_branches(&m, gradient, margin)
            );
        }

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
            prop_assert_eq!(&many.edges, &one.edges);
            // The floods' areas are the edges' components', however banded.
            let mut labelled =
                Components::of(one.edges.view(), true, crate::Connectivity::Eight).areas();
            labelled.sort_unstable();
            prop_assert_eq!(&one.component_areas, &labelled);
            prop_assert_eq!(&many.component_areas, &labelled);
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
        assert_eq!(kept.edges.count(), snake);
        assert_eq!(kept.component_areas, vec![snake as u64]);
    }
}
