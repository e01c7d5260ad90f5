//! Gaussian kernels with MATLAB normalisation and replicate-border filtering, in f64.
//!
//! Sums run in a fixed, documented order (kernel index ascending, from 0.0, no fused
//! multiply-add), so results are reproducible bit for bit against a reference that sums the
//! same way (`reference/canny/` in the project's fixtures).

use crate::error::{Error, Result};
use crate::float_image::FloatImage;

/// `fspecial('gaussian', [size size], sigma)`: `exp(−(x² + y²)/(2σ²))` on the centred grid,
/// entries below `eps · max` set to 0, normalised to sum 1. Row-major, `size × size`.
pub fn gaussian_kernel_2d(size: usize, sigma: f64) -> Result<Vec<f64>> {
    check_sigma(sigma)?;
    if size == 0 || size > 4096 {
        return Err(Error::InvalidFilterSize(size));
    }
    let r = (size as f64 - 1.0) / 2.0;
    let mut h: Vec<f64> = (0..size * size)
        .map(|i| {
            let (x, y) = ((i % size) as f64 - r, (i / size) as f64 - r);
            (-(x * x + y * y) / (2.0 * sigma * sigma)).exp()
        })
        .collect();
    let max = h.iter().copied().fold(0.0, f64::max);
    for v in &mut h {
        if *v < f64::EPSILON * max {
            *v = 0.0;
        }
    }
    let total = numpy_sum(&h);
    for v in &mut h {
        *v /= total;
    }
    Ok(h)
}

/// Correlates `image` with a square kernel (row-major, odd side), replicating borders
/// (`imfilter(I, h, 'replicate')`). Each output sums `h[dy][dx] · I[y+dy−r][x+dx−r]` in
/// row-major kernel order from 0.0.
pub fn filter_replicate(image: &FloatImage, kernel: &[f64]) -> Result<FloatImage> {
    let side = (kernel.len() as f64).sqrt() as usize;
    if side * side != kernel.len() || side % 2 == 0 {
        return Err(Error::InvalidFilterSize(side));
    }
    let (w, h) = (image.width(), image.height());
    let r = side / 2;
    let src = image.pixels();
    let mut out = vec![0.0f64; w * h];
    if w == 0 || h == 0 {
        return Ok(FloatImage::trusted(w, h, out));
    }
    let mut padded = vec![0.0f64; w + 2 * r];
    for (dy, kernel_row) in kernel.chunks_exact(side).enumerate() {
        for y in 0..h {
            let sy = (y + dy).saturating_sub(r).min(h - 1);
            pad_replicate(&src[sy * w..(sy + 1) * w], r, &mut padded);
            let out_row = &mut out[y * w..(y + 1) * w];
            for (dx, &k) in kernel_row.iter().enumerate() {
                for (o, &v) in out_row.iter_mut().zip(&padded[dx..dx + w]) {
                    *o += k * v;
                }
            }
        }
    }
    Ok(FloatImage::trusted(w, h, out))
}

/// `row` with `r` copies of its end pixels on each side, into `padded` (`row.len() + 2r`).
#[inline]
pub(crate) fn pad_replicate(row: &[f64], r: usize, padded: &mut [f64]) {
    padded[r..r + row.len()].copy_from_slice(row);
    replicate_ends(padded, r);
}

/// `padded` (a row with `r` extra values at each end) with those ends set to copies of the
/// row's first and last values: [`pad_replicate`] in place.
#[inline(always)]
pub(crate) fn replicate_ends(padded: &mut [f64], r: usize) {
    let end = padded.len() - r;
    let (first, last) = (padded[r], padded[end - 1]);
    padded[..r].fill(first);
    padded[end..].fill(last);
}

pub(crate) fn check_sigma(sigma: f64) -> Result<()> {
    if sigma.is_finite() && sigma > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidSigma(sigma))
    }
}

/// numpy's `sum` of a float64 array: pairwise summation with eight accumulators per block of
/// up to 128 elements. Used where the reference normalises kernels with `ndarray.sum()`, so
/// the kernels agree to the last bit.
pub(crate) fn numpy_sum(a: &[f64]) -> f64 {
    const BLOCK: usize = 128;
    let n = a.len();
    if n < 8 {
        let mut res = 0.0;
        for &v in a {
            res += v;
        }
        res
    } else if n <= BLOCK {
        let mut r = [0.0f64; 8];
        r.copy_from_slice(&a[..8]);
        let mut i = 8;
        while i < n - n % 8 {
            for (j, rj) in r.iter_mut().enumerate() {
                *rj += a[i + j];
            }
            i += 8;
        }
        let mut res = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        for &v in &a[i..] {
            res += v;
        }
        res
    } else {
        let mut half = n / 2;
        half -= half % 8;
        numpy_sum(&a[..half]) + numpy_sum(&a[half..])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fspecial_3x3_sigma_half_sums_to_one_and_is_symmetric() {
        let h = gaussian_kernel_2d(3, 0.5).unwrap();
        assert!((h.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        assert_eq!(h[0], h[8]);
        assert_eq!(h[1], h[3]);
        // 1 / (1 + 4·e^−2 + 4·e^−4) = 0.6193470305571773
        assert!((h[4] - 0.619_347_030_557_177_3).abs() < 1e-15, "{}", h[4]);
    }

    #[test]
    fn replicate_filter_of_a_constant_is_the_constant() {
        let img = FloatImage::from_vec(4, 3, vec![0.25; 12]).unwrap();
        let h = gaussian_kernel_2d(5, 1.0).unwrap();
        let out = filter_replicate(&img, &h).unwrap();
        assert!(out.pixels().iter().all(|&v| (v - 0.25).abs() < 1e-15));
    }

    #[test]
    fn numpy_sum_pairs_like_numpy() {
        // For 9 values numpy adds the 9th to the pairwise sum of the first eight.
        let a = [1e16, 1.0, -1e16, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0];
        assert_eq!(numpy_sum(&a), ((1e16 + 1.0) + (-1e16 + 1.0)) + 1.0);
    }
}
