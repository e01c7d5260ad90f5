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

use crate::components::{Components, Connectivity};
use crate::error::{Error, Result};
use crate::float_image::FloatImage;
use crate::gaussian::{check_sigma, numpy_sum, pad_replicate};
use crate::mask::Mask;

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
    /// `sqrt(dx² + dy²)`: within 1 ulp of `hypot` and several times cheaper (it vectorises).
    /// Edge maps can differ only where two magnitudes tie to the last bit.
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
}

impl Default for CannyParams {
    fn default() -> Self {
        Self {
            thresholds: CannyThresholds::Automatic,
            sigma: std::f64::consts::SQRT_2,
            thin: false,
            precision: CannyPrecision::Exact,
        }
    }
}

/// The result of [`canny`]: the edge map and the thresholds it used.
#[derive(Clone, Debug, PartialEq)]
pub struct CannyOutput {
    /// Edge pixels.
    pub edges: Mask,
    /// Low threshold used.
    pub low: f64,
    /// High threshold used.
    pub high: f64,
}

/// Canny edges of `image` (values conventionally in [0, 1]). Images narrower or shorter than
/// 3 pixels have no interior and so no edges; a constant image has none either.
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
    check_sigma(params.sigma)?;
    let thresholds = validate(params.thresholds)?;
    let Gradient {
        dx: gx,
        dy: gy,
        scratch: mut magnitude,
        taps,
    } = smoothed_gradient(image, params.sigma);
    match params.precision {
        CannyPrecision::Exact => fill_magnitude(&mut magnitude, &gx, &gy, f64::hypot),
        CannyPrecision::Fast => {
            fill_magnitude(&mut magnitude, &gx, &gy, |x, y| (x * x + y * y).sqrt())
        }
    }
    let max = magnitude.iter().copied().fold(0.0, f64::max);
    let largest_input = image.pixels().iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let rounding_bound = (taps * taps) as f64 * f64::EPSILON * largest_input;
    if max <= rounding_bound {
        magnitude.fill(0.0);
    } else {
        for m in &mut magnitude {
            *m /= max;
        }
    }
    let (low, high) = match thresholds {
        CannyThresholds::Automatic => automatic_thresholds(&magnitude),
        CannyThresholds::Scalar(t) => (0.4 * t, t),
        CannyThresholds::Pair { low, high } => (low, high),
    };
    let (w, h) = (image.width(), image.height());
    let candidates = suppress_non_maxima(w, h, &gx, &gy, &magnitude, low);
    let mut edges = hysteresis(&candidates, &magnitude, high);
    if params.thin {
        edges = crate::thin::thin_once(edges.view());
    }
    Ok(CannyOutput { edges, low, high })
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

/// `magnitude[i] = norm(dx[i], dy[i])`.
#[inline]
fn fill_magnitude(magnitude: &mut [f64], dx: &[f64], dy: &[f64], norm: impl Fn(f64, f64) -> f64) {
    for ((m, &x), &y) in magnitude.iter_mut().zip(dx).zip(dy) {
        *m = norm(x, y);
    }
}

/// The derivatives of the Gaussian-smoothed image (row-major), the spent smoothing buffer
/// (reused for the magnitude, saving one image-sized allocation) and the number of taps.
struct Gradient {
    dx: Vec<f64>,
    dy: Vec<f64>,
    scratch: Vec<f64>,
    taps: usize,
}

fn smoothed_gradient(image: &FloatImage, sigma: f64) -> Gradient {
    let (g, d) = gaussian_and_derivative(sigma);
    let (w, h) = (image.width(), image.height());
    let src = image.pixels();
    let (mut smoothed, mut dx, mut dy) = (vec![0.0; w * h], vec![0.0; w * h], vec![0.0; w * h]);
    // dx: smooth down the columns, then differentiate along the rows.
    convolve_columns(src, w, h, &g, &mut smoothed);
    convolve_rows(&smoothed, w, h, &d, &mut dx);
    // dy: smooth along the rows, then differentiate down the columns.
    convolve_rows(src, w, h, &g, &mut smoothed);
    convolve_columns(&smoothed, w, h, &d, &mut dy);
    Gradient {
        dx,
        dy,
        scratch: smoothed,
        taps: g.len(),
    }
}

/// Pixels per register block in the convolutions: each block's sums stay in registers over
/// all taps, and the compiler vectorises across the block.
const BLOCK: usize = 8;

/// Convolution along each row: `out[x] = Σ_j k[j] · a[x + r − j]`, replicate borders,
/// summed for j ascending from 0.0.
fn convolve_rows(src: &[f64], w: usize, h: usize, k: &[f64], out: &mut [f64]) {
    let r = k.len() / 2;
    if w == 0 || h == 0 {
        return;
    }
    let mut padded = vec![0.0; w + 2 * r];
    for (row, out_row) in src.chunks_exact(w).zip(out.chunks_exact_mut(w)) {
        pad_replicate(row, r, &mut padded);
        // a[x + r − j] is padded[x + 2r − j].
        let mut blocks = out_row.chunks_exact_mut(BLOCK);
        for (b, block) in (&mut blocks).enumerate() {
            let mut acc = [0.0f64; BLOCK];
            for (j, &kj) in k.iter().enumerate() {
                let taps = &padded[b * BLOCK + 2 * r - j..][..BLOCK];
                for (a, &v) in acc.iter_mut().zip(taps) {
                    *a += kj * v;
                }
            }
            block.copy_from_slice(&acc);
        }
        let done = w - blocks.into_remainder().len();
        for (x, o) in out_row.iter_mut().enumerate().skip(done) {
            let mut acc = 0.0;
            for (j, &kj) in k.iter().enumerate() {
                acc += kj * padded[x + 2 * r - j];
            }
            *o = acc;
        }
    }
}

/// Convolution down each column, the same sum order as [`convolve_rows`].
fn convolve_columns(src: &[f64], w: usize, h: usize, k: &[f64], out: &mut [f64]) {
    let r = k.len() / 2;
    if w == 0 || h == 0 {
        return;
    }
    let mut rows: Vec<&[f64]> = Vec::with_capacity(k.len());
    for (y, out_row) in out.chunks_exact_mut(w).enumerate() {
        rows.clear();
        rows.extend((0..k.len()).map(|j| {
            let sy = (y + r).saturating_sub(j).min(h - 1);
            &src[sy * w..(sy + 1) * w]
        }));
        let mut blocks = out_row.chunks_exact_mut(BLOCK);
        for (b, block) in (&mut blocks).enumerate() {
            let mut acc = [0.0f64; BLOCK];
            for (&kj, row) in k.iter().zip(&rows) {
                for (a, &v) in acc.iter_mut().zip(&row[b * BLOCK..][..BLOCK]) {
                    *a += kj * v;
                }
            }
            block.copy_from_slice(&acc);
        }
        let done = w - blocks.into_remainder().len();
        for (x, o) in out_row.iter_mut().enumerate().skip(done) {
            let mut acc = 0.0;
            for (&kj, row) in k.iter().zip(&rows) {
                acc += kj * row[x];
            }
            *o = acc;
        }
    }
}

/// MATLAB's automatic high threshold from a 64-bin histogram (`bin = round(m · 63)`).
fn automatic_thresholds(magnitude: &[f64]) -> (f64, f64) {
    let mut counts = [0u64; 64];
    for &m in magnitude {
        let bin = (m * 63.0 + 0.5).floor().clamp(0.0, 63.0) as usize;
        counts[bin] += 1;
    }
    let limit = 0.7 * magnitude.len() as f64;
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

/// Interpolated non-maximum suppression; returns the pixels that are local maxima along the
/// gradient and `> low`. Interior pixels only.
fn suppress_non_maxima(w: usize, h: usize, gx: &[f64], gy: &[f64], mag: &[f64], low: f64) -> Mask {
    let mut keep = Mask::new(w, h);
    if w < 3 || h < 3 {
        return keep;
    }
    let out = keep.bytes_mut();
    for y in 1..h - 1 {
        let (up, row, down) = (
            &mag[(y - 1) * w..y * w],
            &mag[y * w..(y + 1) * w],
            &mag[(y + 1) * w..(y + 2) * w],
        );
        for x in 1..w - 1 {
            let i = y * w + x;
            let m = row[x];
            if m <= low {
                continue;
            }
            let (ix, iy) = (gx[i], gy[i]);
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
            out[i] = u8::from(is_max);
        }
    }
    keep
}

/// Keeps the 8-connected groups of `candidates` that contain a pixel with magnitude `> high`.
fn hysteresis(candidates: &Mask, magnitude: &[f64], high: f64) -> Mask {
    let w = candidates.width();
    let components = Components::of(candidates.view(), true, Connectivity::Eight);
    let mut strong = vec![false; components.count];
    for (run, c) in components.iter() {
        if !strong[c] {
            let start = run.y as usize * w;
            strong[c] = magnitude[start + run.x0 as usize..start + run.x1 as usize]
                .iter()
                .any(|&m| m > high);
        }
    }
    let mut edges = Mask::new(w, candidates.height());
    crate::morph::paint(&mut edges, &components, |c| strong[c]);
    edges
}

#[cfg(test)]
mod tests {
    use super::*;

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
        assert_eq!(automatic_thresholds(&m), (0.4, 1.0));
        // 8 at 0.1 (bin round(6.3) = 6), 2 at 0.9: first bin over 7 is 6 → high = 7/64.
        let mut m = vec![0.1; 8];
        m.extend([0.9; 2]);
        assert_eq!(automatic_thresholds(&m), (0.4 * 7.0 / 64.0, 7.0 / 64.0));
    }
}
