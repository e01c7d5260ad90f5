//! Canny edge detection with MATLAB `edge(I, 'canny', thresh, sigma)` semantics (spec §6).
//!
//! 1. Separable derivative of Gaussian over `x = −⌈4σ⌉..⌈4σ⌉`: `g` normalised to sum 1; `g′`
//!    its central-difference gradient (one-sided at the ends) with positive taps scaled to sum
//!    +1 and negative taps to −1. `dx = (I ∗ g down columns) ∗ g′ along rows`, `dy` likewise
//!    transposed; convolution with replicated borders, each sum in kernel order from 0.0.
//! 2. Magnitude `hypot(dx, dy)`, divided by its maximum when that is positive.
//!    DECISION (deviation from a literal port): when the maximum is within the convolutions'
//!    rounding-error bound, `taps² · ε · max|I|`, the gradient is taken as exactly zero. On a
//!    constant image the derivative filter leaves only ~1e-17 of rounding noise, which the
//!    normalisation would otherwise blow up to 1 everywhere and report as edges (the numpy
//!    reference does, on `syn_const`). The weakest real gradient of 8-bit data is ~1e-3, so
//!    nothing else changes.
//! 3. Thresholds: [`CannyThresholds`].
//! 4. Non-maximum suppression in four direction sectors, interpolating the two neighbours
//!    along the gradient; kept when `≥` both and `> low`; the one-pixel border is never an edge.
//! 5. Hysteresis: the 8-connected groups of kept pixels that contain a pixel `> high`.
//! 6. Optionally one pass of thinning ([`crate::thin_once`]), as older MATLAB releases did.
//!
//! Written by hand because `imageproc::edges::canny` blurs with a fixed σ = 1.4 in u8, uses
//! absolute Sobel thresholds and follows only 6 of the 8 neighbours in hysteresis.

mod gradient;
mod suppress;

use crate::bands::{band_rows_mut, on_threads, row_bands};
use crate::components::{Components, Connectivity};
use crate::error::{Error, Result};
use crate::float_image::FloatImage;
use crate::gaussian::{check_sigma, numpy_sum};
use crate::mask::{Mask, MaskView};
use gradient::{CACHE_BYTES, GradientRows, RowSource, SmoothedMask};
use std::ops::Range;
use suppress::{GradientRow, MARGIN, Neighbourhood, Pending, Screen, hysteresis, suppress_row};

/// Buffers that repeated calls keep instead of allocating them afresh
/// ([`canny_smoothed_mask_with`]; `seg_otsu::improved_otsu_with`). It holds on to the largest
/// call's memory until it is dropped: for Canny, 16 bytes per suppression candidate (a sixth
/// of the pixels on speckle). One per thread: calls that share one run in turn.
#[derive(Default)]
pub struct Workspace {
    /// One per row band, for the suppression's candidates.
    pending: Vec<Pending>,
}

impl std::fmt::Debug for Workspace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Workspace")
            .field("bands", &self.pending.len())
            .finish_non_exhaustive()
    }
}

/// How Canny chooses its two thresholds (on the magnitude normalised to [0, 1]).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum CannyThresholds {
    /// MATLAB's default: `high` = (first bin of a 64-bin histogram of the magnitude whose
    /// cumulative count exceeds 0.7 · pixels) / 64, `low = 0.4 · high`.
    #[default]
    Automatic,
    /// `edge(I, 'canny', t)`: `high = t`, `low = 0.4 · t`; needs `0 < t < 1`.
    Scalar(f64),
    /// `edge(I, 'canny', [low high])`; needs `0 ≤ low < high < 1`.
    Pair {
        /// Low threshold.
        low: f64,
        /// High threshold.
        high: f64,
    },
}

/// How the gradient magnitude is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum CannyPrecision {
    /// `hypot(dx, dy)` (glibc), as MATLAB and the numpy reference: bit-exact with them.
    #[default]
    Exact,
    /// `sqrt(dx² + dy²)` (`hypot` where the squares would overflow or underflow): within 1 ulp
    /// of `hypot`, and cheaper where the largest magnitude is sought. Edge maps can differ only
    /// where two magnitudes tie to the last bit. The suppression of `Exact` screens with the
    /// same root and calls `hypot` only where a comparison is that close, so the two now cost
    /// about the same.
    Fast,
}

/// Parameters of [`canny`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CannyParams {
    /// Threshold choice.
    pub thresholds: CannyThresholds,
    /// Gaussian σ of the derivative filter; MATLAB's default is √2.
    pub sigma: f64,
    /// One pass of `bwmorph(…,'thin',1)` after hysteresis (off by default; direction-biased).
    pub thin: bool,
    /// Exact (default) or fast gradient magnitude.
    pub precision: CannyPrecision,
    /// Threads to compute row bands of the image on at once (1, the default: this thread
    /// only; 0 counts as 1). The edges are the same bits for every count. With automatic
    /// thresholds, images small enough to keep their derivative planes (2 Mpx) use one thread.
    pub threads: usize,
}

impl Default for CannyParams {
    fn default() -> Self {
        Self {
            thresholds: CannyThresholds::Automatic,
            sigma: std::f64::consts::SQRT_2,
            thin: false,
            precision: CannyPrecision::Exact,
            threads: 1,
        }
    }
}

/// The result of [`canny`]: the edge map and the thresholds it used.
#[derive(Clone, Debug, PartialEq)]
pub struct CannyOutput {
    /// Edge pixels.
    pub edges: Mask,
    /// The pixel count of each 8-connected component of `edges`, ascending: the areas of
    /// [`regions`](crate::regions) of `edges` with [`Connectivity::Eight`], sorted. Without
    /// thinning the hysteresis's floods count them (labelling the edges again took 9.8 ms on
    /// the 8 Mpx mosaic, the minimum of 15 runs); thinning changes the components, so then
    /// the thinned edges are labelled. [`CannyOutput::components_below`] is the improved
    /// Otsu's N_x.
    pub component_areas: Vec<u64>,
    /// Low threshold used.
    pub low: f64,
    /// High threshold used.
    pub high: f64,
}

impl CannyOutput {
    /// The number of 8-connected components of the edges with fewer than `size` pixels: the
    /// same as [`count_small_components`](crate::count_small_components) on `edges`.
    ///
    /// ```
    /// use edge_morph::{CannyParams, Connectivity, FloatImage, Mask, canny, count_small_components};
    /// let square = Mask::from_fn(32, 32, |x, y| (8..24).contains(&x) && (8..24).contains(&y));
    /// let out = canny(&FloatImage::from_mask(&square), &CannyParams::default())?;
    /// assert!(!out.component_areas.is_empty());
    /// for size in [1, 10, 100] {
    ///     let labelled = count_small_components(out.edges.view(), size, Connectivity::Eight);
    ///     assert_eq!(out.components_below(size), labelled);
    /// }
    /// # Ok::<(), edge_morph::Error>(())
    /// ```
    pub fn components_below(&self, size: u64) -> usize {
        self.component_areas.partition_point(|&a| a < size)
    }
}

/// Canny edges of `image` (values conventionally in [0, 1]). Images narrower or shorter than
/// 3 pixels have no interior and so no edges; a constant image has none either.
///
/// The gradient is computed in row strips (see [`canny_smoothed_mask`] for the memory this
/// takes), once: the suppression screens each row with `sqrt(dx² + dy²)` as it comes and
/// settles on MATLAB's `hypot(dx, dy) / max` when the maximum is known (three times with
/// [`CannyThresholds::Automatic`], whose histogram needs the maximum first). Every decision
/// is the one MATLAB's values give, bit for bit.
///
/// ```
/// use edge_morph::{CannyParams, CannyThresholds, FloatImage, canny};
/// // A vertical step between columns 4 and 5 of a 10×6 image.
/// let step = FloatImage::from_vec(10, 6, (0..60).map(|i| f64::from(u8::from(i % 10 >= 5))).collect())?;
/// let params = CannyParams { thresholds: CannyThresholds::Scalar(0.5), ..Default::default() };
/// let out = canny(&step, &params)?;
/// assert!(out.edges.count() > 0);
/// # Ok::<(), edge_morph::Error>(())
/// ```
pub fn canny(image: &FloatImage, params: &CannyParams) -> Result<CannyOutput> {
    canny_rows(image, params, &mut Workspace::default())
}

/// Canny of a binary mask smoothed by a square `kernel` with replicated borders: the same bits
/// as `canny(&filter_replicate(&FloatImage::from_mask(..), kernel)?, params)` (the improved
/// Otsu's step 2), without either `f64` image. Extra memory is one byte per pixel for the
/// kept pixels (the strong ones marked in the same bytes), 16 bytes per suppression candidate
/// until the maximum is known (a sixth of the pixels on speckle), the hysteresis stack, and
/// rings of `2·⌈4σ⌉ + 1` rows of `f64` (26 rows at σ = √2) per row band
/// ([`CannyParams::threads`]): about 4 bytes per pixel on speckle, where the whole-image
/// computation needs about 40. With automatic thresholds, images up to 2 Mpx also keep their
/// two derivative planes (16 bytes per pixel) to save the later passes' convolutions.
///
/// ```
/// use edge_morph::{CannyParams, CannyThresholds, FloatImage, Mask, canny, canny_smoothed_mask,
///     filter_replicate, gaussian_kernel_2d};
/// let disc = Mask::from_fn(40, 40, |x, y| (x as i32 - 20).pow(2) + (y as i32 - 20).pow(2) < 100);
/// let kernel = gaussian_kernel_2d(3, 0.5)?;
/// let params = CannyParams { thresholds: CannyThresholds::Scalar(0.33), ..Default::default() };
/// let streamed = canny_smoothed_mask(disc.view(), &kernel, &params)?;
/// let whole = canny(&filter_replicate(&FloatImage::from_mask(&disc), &kernel)?, &params)?;
/// assert_eq!(streamed, whole);
/// assert!(streamed.edges.count() > 0);
/// # Ok::<(), edge_morph::Error>(())
/// ```
pub fn canny_smoothed_mask(
    mask: MaskView<'_>,
    kernel: &[f64],
    params: &CannyParams,
) -> Result<CannyOutput> {
    canny_smoothed_mask_with(mask, kernel, params, &mut Workspace::default())
}

/// [`canny_smoothed_mask`] with the suppression's buffers kept in `workspace` for the next
/// call: repeated calls on images of one size then neither allocate them nor fault in fresh
/// pages for them (at 8 Mpx of speckle, tens of megabytes a call). The same bits.
///
/// ```
/// use edge_morph::{CannyParams, Mask, Workspace, canny_smoothed_mask, canny_smoothed_mask_with,
///     gaussian_kernel_2d};
/// let kernel = gaussian_kernel_2d(3, 0.5)?;
/// let mut workspace = Workspace::default();
/// for radius in [6, 9, 12] {
///     let disc = Mask::from_fn(40, 40, |x, y| (x as i32 - 20).pow(2) + (y as i32 - 20).pow(2) < radius * radius);
///     let params = CannyParams::default();
///     let reused = canny_smoothed_mask_with(disc.view(), &kernel, &params, &mut workspace)?;
///     assert_eq!(reused, canny_smoothed_mask(disc.view(), &kernel, &params)?);
/// }
/// # Ok::<(), edge_morph::Error>(())
/// ```
pub fn canny_smoothed_mask_with(
    mask: MaskView<'_>,
    kernel: &[f64],
    params: &CannyParams,
    workspace: &mut Workspace,
) -> Result<CannyOutput> {
    let side = check_square_kernel(kernel)?;
    canny_rows(SmoothedMask::new(mask, kernel, side), params, workspace)
}

fn canny_rows<S: RowSource + Clone + Send>(
    source: S,
    params: &CannyParams,
    workspace: &mut Workspace,
) -> Result<CannyOutput> {
    let automatic = params.thresholds == CannyThresholds::Automatic;
    let planes = 2 * source.width() * source.height() * std::mem::size_of::<f64>();
    let cached = automatic && planes <= CACHE_BYTES;
    let bands = if cached { 1 } else { params.threads.max(1) };
    canny_in_bands(source, params, CACHE_BYTES, bands, MARGIN, workspace)
}

/// [`canny_rows`] in `bands` row bands (each on its own thread when there are several),
/// keeping the derivative planes when they fit in `cache_bytes`, there is one band and the
/// thresholds are automatic (the one case with more than one pass over the gradient).
///
/// With a scalar or a pair of thresholds there is one pass: the suppression screens each row
/// as it is computed, with `sqrt(dx² + dy²)` unnormalised, and the maximum it needs is known at
/// the end of the pass; the candidates then keep or drop on `hypot / max`, and the close calls
/// ([`Screen`]; within `margin`, relative, or every pixel for infinity) are decided again from
/// `hypot` ([`CannyPrecision::Exact`]). Automatic thresholds first find the maximum and the
/// histogram, in two more passes.
///
/// Every pass is split by rows: the maximum is the largest of the bands' maxima, the
/// histogram the sum of theirs, and each band suppresses into its own rows of the candidate
/// mask, reading the gradient of one row beyond each end. Each value is computed from the
/// same terms in the same order as in one band, so the result is the same bits.
fn canny_in_bands<S: RowSource + Clone + Send>(
    source: S,
    params: &CannyParams,
    cache_bytes: usize,
    bands: usize,
    margin: f64,
    workspace: &mut Workspace,
) -> Result<CannyOutput> {
    check_sigma(params.sigma)?;
    let thresholds = validate(params.thresholds)?;
    let (g, d) = gaussian_and_derivative(params.sigma);
    let (w, h) = (source.width(), source.height());
    let rows = row_bands(h, bands);
    let bands = rows.len();
    let automatic = thresholds == CannyThresholds::Automatic;
    let cache_bytes = if bands == 1 && automatic {
        cache_bytes
    } else {
        0
    };
    let mut gradients: Vec<GradientRows<S>> = (0..bands)
        .map(|_| GradientRows::new(source.clone(), g.clone(), d.clone(), cache_bytes))
        .collect();
    let norm = match params.precision {
        CannyPrecision::Exact => f64::hypot,
        CannyPrecision::Fast => root_or_hypot,
    };
    // Below a maximum within the convolutions' rounding noise there is no gradient (DECISION,
    // module docs, step 2); `largest_input` is known once every row has been read.
    let rounding_bound = |gradients: &[GradientRows<S>]| {
        let largest_input = gradients
            .iter()
            .map(GradientRows::largest_input)
            .fold(0.0, f64::max);
        (g.len() * g.len()) as f64 * f64::EPSILON * largest_input
    };
    let (low, high) = match thresholds {
        CannyThresholds::Automatic => {
            let max = if w == 0 || h == 0 {
                0.0
            } else {
                on_threads(bands_of(&mut gradients, &rows), |(gradient, rows)| {
                    let mut largest = Largest::default();
                    for_each_gradient_row(gradient, rows, |dx, dy| largest.add_row(dx, dy, norm));
                    largest.value
                })
                .into_iter()
                .fold(0.0, f64::max)
            };
            let mut counts = [0u64; 64];
            if max > rounding_bound(&gradients) {
                let bands = bands_of(&mut gradients, &rows);
                let band_counts = on_threads(bands, |(gradient, rows)| {
                    let mut counts = [0u64; 64];
                    let mut m = vec![0.0; w];
                    for_each_gradient_row(gradient, rows, |dx, dy| {
                        for ((m, &x), &y) in m.iter_mut().zip(dx).zip(dy) {
                            *m = norm(x, y) / max;
                        }
                        for &v in &m {
                            counts[magnitude_bin(v)] += 1;
                        }
                    });
                    counts
                });
                for band in band_counts {
                    for (total, c) in counts.iter_mut().zip(band) {
                        *total += c;
                    }
                }
            } else {
                counts[0] = (w * h) as u64;
            }
            automatic_thresholds(&counts)
        }
        CannyThresholds::Scalar(t) => (0.4 * t, t),
        CannyThresholds::Pair { low, high } => (low, high),
    };
    let screen = Screen {
        margin: (params.precision == CannyPrecision::Exact).then_some(margin),
        low,
    };
    let mut candidates = Mask::new(w, h);
    let band_bytes = band_rows_mut(candidates.bytes_mut(), w, &rows);
    // Kept for every band count seen, so that calls alternating between counts reuse them.
    if workspace.pending.len() < bands {
        workspace.pending.resize_with(bands, Pending::default);
    }
    let bands = bands_of(&mut gradients, &rows)
        .into_iter()
        .zip(band_bytes)
        .zip(&mut workspace.pending);
    let suppressed = on_threads(bands.collect(), |(((gradient, rows), keep), pending)| {
        let largest = suppress_non_maxima(gradient, screen, norm, rows, keep, pending);
        (largest, pending, keep)
    });
    let max = suppressed.iter().map(|(m, _, _)| *m).fold(0.0, f64::max);
    if max > rounding_bound(&gradients) {
        on_threads(suppressed, |(_, pending, keep)| {
            pending.resolve(keep, max, (low, high), screen)
        });
    } else {
        drop(suppressed);
        candidates.bytes_mut().fill(0);
    }
    drop(gradients);
    let mut kept = hysteresis(candidates, &rows);
    if params.thin {
        kept.edges = crate::thin::thin_once(kept.edges.view());
        let components = Components::of(kept.edges.view(), true, Connectivity::Eight);
        kept.component_areas = components.areas();
        kept.component_areas.sort_unstable();
    }
    Ok(CannyOutput {
        edges: kept.edges,
        component_areas: kept.component_areas,
        low,
        high,
    })
}

/// `filter_replicate`'s kernel check: a non-empty square with an odd side. Returns the side.
fn check_square_kernel(kernel: &[f64]) -> Result<usize> {
    let side = (kernel.len() as f64).sqrt() as usize;
    if side * side != kernel.len() || side % 2 == 0 {
        return Err(Error::InvalidFilterSize(side));
    }
    Ok(side)
}

/// Relative margin under the largest `dx² + dy²` within which a pixel may still have the
/// largest `norm(dx, dy)`: the squares and the sum each round by at most half an ulp and
/// `hypot` is within one ulp, about 12 ε of relative disagreement in all, far below 1e-12.
const TIE_MARGIN: f64 = 1e-12;

/// Where the sum of squares `dx² + dy²` is normal and finite, so that its root has the
/// relative accuracy of the roundings: below, the squares may be subnormal; above, overflow.
const ROOT_RANGE: std::ops::RangeInclusive<f64> = 1e-250..=1e300;

/// Each band's gradient rows with its row range.
fn bands_of<'a, S>(
    gradients: &'a mut [GradientRows<S>],
    rows: &[Range<usize>],
) -> Vec<(&'a mut GradientRows<S>, Range<usize>)> {
    gradients.iter_mut().zip(rows.iter().cloned()).collect()
}

/// `max norm(dx, dy)` over gradient rows, evaluating `norm` only for the pixels whose
/// `dx² + dy²` is within [`TIE_MARGIN`] of the largest seen so far (the exact maximum is among
/// them; `hypot` for every pixel was 14 % of `detect`'s time on an 8 Mpx image, by `perf`).
/// Below [`ROOT_RANGE`] the squares may be subnormal and lose their relative accuracy, so
/// there every pixel is a candidate.
#[derive(Default)]
struct Largest {
    squared: f64,
    value: f64,
}

impl Largest {
    #[inline(always)]
    fn add_row(&mut self, dx: &[f64], dy: &[f64], norm: fn(f64, f64) -> f64) {
        let row_squared = largest_square(dx, dy);
        self.squared = self.squared.max(row_squared);
        let floor = if self.squared < *ROOT_RANGE.start() {
            0.0
        } else {
            self.squared.min(f64::MAX) * (1.0 - TIE_MARGIN)
        };
        if row_squared < floor {
            return;
        }
        for (&x, &y) in dx.iter().zip(dy) {
            if x * x + y * y >= floor {
                self.value = self.value.max(norm(x, y));
            }
        }
    }
}

/// The largest `x² + y²` of a row, at least 0 (NaN ignored, as `f64::max` does), kept in
/// four lanes so that the loop vectorises: a maximum is exact in any order.
#[inline(always)]
fn largest_square(dx: &[f64], dy: &[f64]) -> f64 {
    let (xs, ys) = (dx.chunks_exact(4), dy.chunks_exact(4));
    let tail = (xs.remainder().iter().zip(ys.remainder()))
        .fold(0.0f64, |m, (&x, &y)| m.max(x * x + y * y));
    let mut lanes = [0.0f64; 4];
    for (x, y) in xs.zip(ys) {
        for i in 0..4 {
            lanes[i] = lanes[i].max(x[i] * x[i] + y[i] * y[i]);
        }
    }
    lanes.iter().fold(tail, |m, &lane| m.max(lane))
}

/// The screening magnitudes of a gradient row, and (`largest`, for the band's own rows) the
/// running maximum, under [`crate::simd::dispatch`] (AVX-512 or AVX2 where the CPU has it): a
/// struct whose `with_simd` is `#[inline(always)]`, as a closure there was not inlined and ran
/// at the SSE2 baseline. The same operations in the same order, so the same bits on every
/// machine.
struct ScreenRow<'a> {
    dx: &'a [f64],
    dy: &'a [f64],
    m: &'a mut [f64],
    largest: Option<&'a mut Largest>,
    norm: fn(f64, f64) -> f64,
}

impl pulp::WithSimd for ScreenRow<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<V: pulp::Simd>(self, _: V) {
        if let Some(largest) = self.largest {
            largest.add_row(self.dx, self.dy, self.norm);
        }
        screening_magnitude(self.dx, self.dy, self.m);
    }
}

/// Calls `visit(dx, dy)` for each of `rows` in order.
fn for_each_gradient_row<S: RowSource>(
    gradient: &mut GradientRows<S>,
    rows: Range<usize>,
    mut visit: impl FnMut(&[f64], &[f64]),
) {
    let w = gradient.width();
    let (mut dx, mut dy) = (vec![0.0; w], vec![0.0; w]);
    gradient.start_at(rows.start);
    for y in rows {
        gradient.row(y, &mut dx, &mut dy);
        visit(&dx, &dy);
    }
}

/// `m[i] = sqrt(dx[i]² + dy[i]²)`, or `hypot(dx[i], dy[i])` where the sum of squares is not
/// normal and finite (there the root loses its relative accuracy): the suppression's
/// screening magnitude ([`Screen`]). The first loop vectorises.
#[inline(always)]
fn screening_magnitude(dx: &[f64], dy: &[f64], m: &mut [f64]) {
    // `hypot(0, 0)` is the root's 0 too.
    let rooted = |x: f64, y: f64, squared: f64| {
        ((squared >= *ROOT_RANGE.start()) & (squared <= *ROOT_RANGE.end()))
            | ((x == 0.0) & (y == 0.0))
    };
    let mut all_rooted = true;
    for ((m, &x), &y) in m.iter_mut().zip(dx).zip(dy) {
        let squared = x * x + y * y;
        *m = squared.sqrt();
        all_rooted &= rooted(x, y, squared);
    }
    if all_rooted {
        return;
    }
    for ((m, &x), &y) in m.iter_mut().zip(dx).zip(dy) {
        if !rooted(x, y, x * x + y * y) {
            *m = x.hypot(y);
        }
    }
}

/// `sqrt(x² + y²)` where the sum of squares is normal and finite, else `hypot(x, y)`: a pixel
/// of [`screening_magnitude`].
pub(crate) fn root_or_hypot(x: f64, y: f64) -> f64 {
    let squared = x * x + y * y;
    if ROOT_RANGE.contains(&squared) {
        squared.sqrt()
    } else {
        x.hypot(y)
    }
}

/// The last pass: non-maximum suppression of the interior rows among `rows`, into `keep`
/// (the bytes of `rows`), with the three rows it needs kept in a ring. Returns the largest
/// `norm(dx, dy)` of the band's rows; what waits for the image's largest is left in `pending`.
fn suppress_non_maxima<S: RowSource>(
    gradient: &mut GradientRows<S>,
    screen: Screen,
    norm: fn(f64, f64) -> f64,
    rows: Range<usize>,
    keep: &mut [u8],
    pending: &mut Pending,
) -> f64 {
    let (w, h) = (gradient.width(), gradient.height());
    let mut largest = Largest::default();
    pending.reset(w);
    if w < 3 || h < 3 {
        // No interior, so no candidates, and the maximum is not needed.
        return 0.0;
    }
    let (first, end) = (rows.start.max(1), rows.end.min(h - 1));
    // Ring of three rows of (dx, dy, m), row y in slot y % 3.
    let mut ring: [[Vec<f64>; 3]; 3] =
        std::array::from_fn(|_| std::array::from_fn(|_| vec![0.0; w]));
    let compute = |gradient: &mut GradientRows<S>,
                   ring: &mut [[Vec<f64>; 3]; 3],
                   largest: &mut Largest,
                   y: usize| {
        let [dx, dy, m] = &mut ring[y % 3];
        gradient.row(y, dx, dy);
        crate::simd::dispatch(ScreenRow {
            dx,
            dy,
            m,
            largest: rows.contains(&y).then_some(largest),
            norm,
        });
    };
    gradient.start_at(first - 1);
    compute(gradient, &mut ring, &mut largest, first - 1);
    compute(gradient, &mut ring, &mut largest, first);
    for y in first..end {
        compute(gradient, &mut ring, &mut largest, y + 1);
        let row = |y: usize| {
            let [dx, dy, m] = &ring[y % 3];
            GradientRow { dx, dy, m }
        };
        let neighbourhood = Neighbourhood {
            up: row(y - 1),
            row: row(y),
            down: row(y + 1),
        };
        let at = (y - rows.start) * w;
        let band_row = &mut keep[at..at + w];
        suppress_row(&neighbourhood, screen, largest.value, at, band_row, pending);
    }
    largest.value
}

fn validate(t: CannyThresholds) -> Result<CannyThresholds> {
    let ok = match t {
        CannyThresholds::Automatic => true,
        CannyThresholds::Scalar(t) => t > 0.0 && t < 1.0,
        CannyThresholds::Pair { low, high } => 0.0 <= low && low < high && high < 1.0,
    };
    if ok {
        return Ok(t);
    }
    let (low, high) = match t {
        CannyThresholds::Scalar(t) => (0.4 * t, t),
        CannyThresholds::Pair { low, high } => (low, high),
        CannyThresholds::Automatic => unreachable!("automatic thresholds are always valid"),
    };
    Err(Error::InvalidThresholds { low, high })
}

/// The 1-D Gaussian `g` and its MATLAB-normalised derivative `g′` for `sigma`.
pub(crate) fn gaussian_and_derivative(sigma: f64) -> (Vec<f64>, Vec<f64>) {
    let ext = (4.0 * sigma).ceil() as i64;
    let scale = (2.0 * std::f64::consts::PI).sqrt() * sigma;
    let mut g: Vec<f64> = (-ext..=ext)
        .map(|x| {
            let x = x as f64;
            (-(x * x) / (2.0 * sigma * sigma)).exp() / scale
        })
        .collect();
    let total = numpy_sum(&g);
    for v in &mut g {
        *v /= total;
    }
    let n = g.len();
    let mut d = vec![0.0; n];
    if n > 1 {
        for i in 1..n - 1 {
            d[i] = (g[i + 1] - g[i - 1]) / 2.0;
        }
        d[0] = g[1] - g[0];
        d[n - 1] = g[n - 1] - g[n - 2];
    }
    let positive: Vec<f64> = d.iter().copied().filter(|&v| v > 0.0).collect();
    let negative: Vec<f64> = d.iter().copied().filter(|&v| v < 0.0).collect();
    let (pos_sum, neg_sum) = (numpy_sum(&positive), numpy_sum(&negative).abs());
    for v in &mut d {
        if *v > 0.0 {
            *v /= pos_sum;
        } else if *v < 0.0 {
            *v /= neg_sum;
        }
    }
    (g, d)
}

/// The bin of a normalised magnitude in MATLAB's 64-bin histogram (`bin = round(m · 63)`).
#[inline]
fn magnitude_bin(m: f64) -> usize {
    (m * 63.0 + 0.5).floor().clamp(0.0, 63.0) as usize
}

/// MATLAB's automatic thresholds from the 64-bin magnitude histogram: `high` = (first bin
/// whose cumulative count exceeds 0.7 · pixels + 1) / 64, `low = 0.4 · high`.
fn automatic_thresholds(counts: &[u64; 64]) -> (f64, f64) {
    let limit = 0.7 * counts.iter().sum::<u64>() as f64;
    let mut cumulative = 0u64;
    // numpy's argmax of an all-false array is 0, which an empty image reaches.
    let first = counts
        .iter()
        .position(|&c| {
            cumulative += c;
            cumulative as f64 > limit
        })
        .unwrap_or(0);
    let high = (first + 1) as f64 / 64.0;
    (0.4 * high, high)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn histogram(magnitudes: &[f64]) -> [u64; 64] {
        let mut counts = [0u64; 64];
        for &m in magnitudes {
            counts[magnitude_bin(m)] += 1;
        }
        counts
    }

    #[test]
    fn derivative_kernel_for_sqrt2_has_13_taps_and_unit_halves() {
        let (g, d) = gaussian_and_derivative(std::f64::consts::SQRT_2);
        assert_eq!(g.len(), 13);
        assert!((g.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        let pos: f64 = d.iter().filter(|&&v| v > 0.0).sum();
        let neg: f64 = d.iter().filter(|&&v| v < 0.0).sum();
        assert!((pos - 1.0).abs() < 1e-15 && (neg + 1.0).abs() < 1e-15);
        assert_eq!(d[6], 0.0);
        assert!(
            d[0] > 0.0,
            "left taps positive: convolution flips them to +x"
        );
    }

    #[test]
    fn automatic_threshold_on_a_hand_computable_histogram() {
        // 10 pixels: 7 at 0 (bin 0), 3 at 1.0 (bin 63). Cumulative count exceeds 7 first at
        // bin 63 (bin 0 holds exactly 7, not more than 7), so high = 64/64 = 1.
        let mut m = vec![0.0; 7];
        m.extend([1.0; 3]);
        assert_eq!(automatic_thresholds(&histogram(&m)), (0.4, 1.0));
        // 8 at 0.1 (bin round(6.3) = 6), 2 at 0.9: first bin over 7 is 6 → high = 7/64.
        let mut m = vec![0.1; 8];
        m.extend([0.9; 2]);
        assert_eq!(
            automatic_thresholds(&histogram(&m)),
            (0.4 * 7.0 / 64.0, 7.0 / 64.0)
        );
    }

    use proptest::prelude::*;

    /// Automatic thresholds, or the scalar `t`.
    fn automatic_or_scalar(automatic: bool, t: f64) -> CannyParams {
        CannyParams {
            thresholds: if automatic {
                CannyThresholds::Automatic
            } else {
                CannyThresholds::Scalar(t)
            },
            ..Default::default()
        }
    }

    /// Images of `width × height` pixels full of exact ties (0 and 1), with grey values and
    /// some far beyond the unit range either way.
    fn ties_and_wide_ranges(
        width: std::ops::Range<usize>,
        height: std::ops::Range<usize>,
    ) -> impl Strategy<Value = (usize, usize, Vec<f64>)> {
        (width, height).prop_flat_map(|(w, h)| {
            let value = prop_oneof![
                4 => Just(0.0),
                4 => Just(1.0),
                2 => 0.0f64..1.0,
                1 => -1e200f64..1e200,
                1 => -1e-200f64..1e-200,
            ];
            (Just(w), Just(h), prop::collection::vec(value, w * h))
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        /// Every instruction set the dispatch can pick (the widest the CPU has, AVX2, the
        /// baseline) gives the same edges and thresholds: on grey images with wide dynamic
        /// ranges (in one band, the derivatives cached), on smoothed masks wide enough for
        /// whole blocks of zeros (in two bands), with automatic and scalar thresholds, exact
        /// and fast.
        #[test]
        fn every_instruction_set_gives_the_same_edges(
            (w, h, pixels) in ties_and_wide_ranges(3..90, 3..24),
            automatic in any::<bool>(),
            fast in any::<bool>(),
        ) {
            let image = FloatImage::from_vec(w, h, pixels).unwrap();
            let params = CannyParams {
                precision: if fast { CannyPrecision::Fast } else { CannyPrecision::Exact },
                ..automatic_or_scalar(automatic, 0.3)
            };
            let mask = Mask::from_fn(w, h, |x, y| image.pixels()[y * w + x] > 0.5);
            let kernel = crate::gaussian_kernel_2d(3, 0.5).unwrap();
            let source = SmoothedMask::new(mask.view(), &kernel, 3);
            let levels = crate::simd::pinned::on_every_level(|| {
                let mut workspace = Workspace::default();
                (
                    canny_in_bands(&image, &params, usize::MAX, 1, MARGIN, &mut workspace).unwrap(),
                    canny_in_bands(source.clone(), &params, 0, 2, MARGIN, &mut workspace).unwrap(),
                )
            });
            for (level, edges) in &levels[1..] {
                prop_assert_eq!(edges, &levels[0].1, "{} against {}", level, levels[0].0);
            }
        }

        /// The shortcut of [`Largest`] (`hypot` only near the largest `dx² + dy²`) finds the same
        /// maximum as `hypot` everywhere, on inputs full of ties and on wide dynamic ranges.
        #[test]
        fn the_largest_magnitude_is_the_largest_hypot(
            (w, h, pixels) in (1usize..20, 1usize..20).prop_flat_map(|(w, h)| {
                (
                    Just(w),
                    Just(h),
                    prop::collection::vec(
                        prop_oneof![
                            Just(0.0),
                            Just(1.0),
                            0.0f64..1.0,
                            -1e300f64..1e300,
                            -1e-300f64..1e-300,
                        ],
                        w * h,
                    ),
                )
            }),
        ) {
            let image = FloatImage::from_vec(w, h, pixels).unwrap();
            let (g, d) = gaussian_and_derivative(std::f64::consts::SQRT_2);
            let mut rows = GradientRows::new(&image, g, d, 0);
            let (mut dx, mut dy) = (vec![0.0; w], vec![0.0; w]);
            let mut brute = 0.0f64;
            for y in 0..h {
                rows.row(y, &mut dx, &mut dy);
                brute = dx.iter().zip(&dy).fold(brute, |m, (&x, &y)| m.max(x.hypot(y)));
            }
            let mut largest = Largest::default();
            for_each_gradient_row(&mut rows, 0..h, |dx, dy| largest.add_row(dx, dy, f64::hypot));
            prop_assert_eq!(largest.value, brute);
        }

        /// Keeping the derivative planes (small images) and recomputing them (large ones) give
        /// the same edges, whatever the threshold kind.
        #[test]
        fn cached_and_recomputed_gradients_give_the_same_edges(
            (w, h, pixels) in (0usize..24, 0usize..24).prop_flat_map(|(w, h)| {
                (Just(w), Just(h), prop::collection::vec(0.0f64..1.0, w * h))
            }),
            automatic in any::<bool>(),
        ) {
            let image = FloatImage::from_vec(w, h, pixels).unwrap();
            let params = automatic_or_scalar(automatic, 0.3);
            let cached = canny_in_bands(&image, &params, usize::MAX, 1, MARGIN, &mut Workspace::default()).unwrap();
            let recomputed = canny_in_bands(&image, &params, 0, 1, MARGIN, &mut Workspace::default()).unwrap();
            prop_assert_eq!(cached, recomputed);
        }

        /// Screening the suppression with `sqrt(dx² + dy²)` and deciding close calls again from
        /// `hypot` keeps exactly the pixels that `hypot` everywhere keeps: on smoothed masks
        /// (full of exact ties), on grey images and on wide dynamic ranges.
        #[test]
        fn screened_suppression_keeps_what_hypot_keeps(
            (w, h, pixels) in ties_and_wide_ranges(3..32, 3..32),
            t in 0.05f64..0.9,
        ) {
            let image = FloatImage::from_vec(w, h, pixels).unwrap();
            let params = automatic_or_scalar(false, t);
            let screened = canny_in_bands(&image, &params, 0, 1, MARGIN, &mut Workspace::default()).unwrap();
            let hypot = canny_in_bands(&image, &params, 0, 1, f64::INFINITY, &mut Workspace::default()).unwrap();
            prop_assert_eq!(&screened, &hypot);
            let mask = Mask::from_fn(w, h, |x, y| image.pixels()[y * w + x] > 0.5);
            let kernel = crate::gaussian_kernel_2d(3, 0.5).unwrap();
            let source = SmoothedMask::new(mask.view(), &kernel, 3);
            let screened = canny_in_bands(source.clone(), &params, 0, 1, MARGIN, &mut Workspace::default()).unwrap();
            prop_assert_eq!(screened, canny_in_bands(source, &params, 0, 1, f64::INFINITY, &mut Workspace::default()).unwrap());
        }

        /// Row bands on several threads give the same edges and thresholds as one band, for
        /// any number of bands (more bands than rows included), on images and on smoothed
        /// masks, whatever the threshold kind, thinned or not; and a workspace carried from call
        /// to call (other pixels, other band counts) changes nothing.
        #[test]
        fn row_bands_give_the_same_edges_as_one_band(
            (w, h, pixels) in (0usize..30, 0usize..40).prop_flat_map(|(w, h)| {
                (Just(w), Just(h), prop::collection::vec(prop_oneof![Just(0.0), Just(1.0), 0.0f64..1.0], w * h))
            }),
            bands in 2usize..9,
            automatic in any::<bool>(),
            thin in any::<bool>(),
        ) {
            let image = FloatImage::from_vec(w, h, pixels).unwrap();
            let params = CannyParams { thin, ..automatic_or_scalar(automatic, 0.2) };
            let mut carried = Workspace::default();
            let one = canny_in_bands(&image, &params, 0, 1, MARGIN, &mut Workspace::default()).unwrap();
            // The component areas are the edges' (counted by the floods, or after thinning by
            // a labelling).
            let mut labelled = Components::of(one.edges.view(), true, Connectivity::Eight).areas();
            labelled.sort_unstable();
            prop_assert_eq!(&one.component_areas, &labelled);
            prop_assert_eq!(&canny_in_bands(&image, &params, 0, bands, MARGIN, &mut carried).unwrap(), &one);
            let mask = Mask::from_fn(w, h, |x, y| image.pixels()[y * w + x] > 0.5);
            let kernel = crate::gaussian_kernel_2d(3, 0.5).unwrap();
            let source = SmoothedMask::new(mask.view(), &kernel, 3);
            let one_mask = canny_in_bands(source.clone(), &params, 0, 1, MARGIN, &mut Workspace::default()).unwrap();
            prop_assert_eq!(&canny_in_bands(source, &params, 0, bands, MARGIN, &mut carried).unwrap(), &one_mask);
            prop_assert_eq!(canny_in_bands(&image, &params, 0, 1, MARGIN, &mut carried).unwrap(), one);
        }
    }
}
