//! Local (adaptive) thresholds: a threshold per pixel from a window around it.

use crate::integral::Integral;
use edge_morph::Mask;
use image::GrayImage;
use seg_otsu::{Error, Result};

/// A per-pixel threshold, in grey levels, row-major.
#[derive(Clone, Debug, PartialEq)]
pub struct ThresholdSurface {
    width: usize,
    height: usize,
    values: Vec<f64>,
}

impl ThresholdSurface {
    /// Width in pixels.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> usize {
        self.height
    }

    /// The thresholds, row-major, in grey levels.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// `image > surface`, pixel by pixel.
    pub fn mask(&self, image: &GrayImage) -> Mask {
        let bits = image
            .as_raw()
            .iter()
            .zip(&self.values)
            .map(|(&v, &t)| u8::from(f64::from(v) > t))
            .collect();
        Mask::from_bytes(self.width, self.height, bits).expect("same size as the image")
    }

    /// The surface's mean on MATLAB's [0, 1] scale, `Σ(t/255) / N`, summed with compensation
    /// (Neumaier) so it agrees with an exactly rounded sum to ~1e-15. This is the single "Th"
    /// the paper reports for its local TSM.
    pub fn mean_level(&self) -> f64 {
        let (mut sum, mut compensation) = (0.0f64, 0.0f64);
        for &t in &self.values {
            let v = t / 255.0;
            let s = sum + v;
            compensation += if sum.abs() >= v.abs() {
                (sum - s) + v
            } else {
                (v - s) + sum
            };
            sum = s;
        }
        (sum + compensation) / self.values.len() as f64
    }
}

/// A local threshold method; every implementation returns the full surface so callers can
/// look at it, and [`LocalThreshold::mask`] for the segmentation.
pub trait LocalThreshold {
    /// A short stable name.
    fn name(&self) -> &'static str;

    /// The threshold of every pixel. Errors on an empty image or invalid parameters.
    fn surface(&self, image: &GrayImage) -> Result<ThresholdSurface>;

    /// `image > surface`.
    fn mask(&self, image: &GrayImage) -> Result<Mask> {
        Ok(self.surface(image)?.mask(image))
    }
}

/// How windows that reach past the image border are handled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Border {
    /// Mirror the image without repeating the edge pixel (numpy `reflect`, scikit-image's
    /// choice for Sauvola and Niblack); every window has the full size.
    #[default]
    Reflect,
    /// Use only the pixels inside the image (MATLAB `adaptthresh`-style, Bradley–Roth).
    Clip,
}

/// Bradley & Roth (2007) local mean, the method behind MATLAB's `adaptthresh`/`imbinarize
/// (…, 'adaptive')`: foreground when `I > mean_window · (1 − t)`. The paper's "local TSM"
/// (spec §5): window `s = round(width / 8)` (half away from zero) made odd, clipped at the
/// borders, `t = 0.15`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BradleyRoth {
    /// Window side in pixels (odd); `None` for the spec's `round(width / 8)` forced odd.
    pub window: Option<usize>,
    /// Sensitivity `t` in [0, 1).
    pub t: f64,
}

impl Default for BradleyRoth {
    fn default() -> Self {
        Self {
            window: None,
            t: 0.15,
        }
    }
}

impl BradleyRoth {
    /// The window side used for an image `width` pixels wide.
    pub fn window_for(&self, width: usize) -> usize {
        self.window.unwrap_or_else(|| {
            let s = (width as f64 / 8.0).round() as usize;
            if s % 2 == 0 { s + 1 } else { s }
        })
    }
}

impl LocalThreshold for BradleyRoth {
    fn name(&self) -> &'static str {
        "local-bradley"
    }

    fn surface(&self, image: &GrayImage) -> Result<ThresholdSurface> {
        if !(0.0..1.0).contains(&self.t) {
            return Err(Error::InvalidParameter {
                name: "t",
                value: self.t,
                why: "must be in [0, 1)",
            });
        }
        let (w, h) = dimensions(image)?;
        let side = check_window(self.window_for(w))?;
        let integral = identity_integral(image, false);
        let scale = 1.0 - self.t;
        let half = side / 2;
        let mut values = vec![0.0f64; w * h];
        let (mut sums, mut widths) = (vec![0.0f64; w], vec![0.0f64; w]);
        for (y, out) in values.chunks_exact_mut(w).enumerate() {
            let (y0, y1) = (y.saturating_sub(half), (y + half + 1).min(h));
            integral.row_sums(false, y0..y1, half, side, &mut sums, &mut widths);
            let rows = (y1 - y0) as f64;
            // Pure f64 over the row, so the divisions vectorise.
            for ((t, &sum), &width) in out.iter_mut().zip(&sums).zip(&widths) {
                *t = (sum / (width * rows)) * scale;
            }
        }
        Ok(ThresholdSurface {
            width: w,
            height: h,
            values,
        })
    }
}

/// Sauvola & Pietikäinen (2000), scikit-image's `threshold_sauvola`:
/// `T = m · (1 + k · (s / r − 1))` with the window's mean `m` and standard deviation `s`
/// (population; variance clipped at 0).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sauvola {
    /// Odd window side; scikit-image's default is 15, the reference uses 25.
    pub window: usize,
    /// `k`, default 0.2.
    pub k: f64,
    /// Dynamic range of the standard deviation `r`; 127.5 (half the u8 range) by default.
    pub r: f64,
    /// Border handling; reflect (scikit-image) by default.
    pub border: Border,
}

impl Default for Sauvola {
    fn default() -> Self {
        Self {
            window: 15,
            k: 0.2,
            r: 127.5,
            border: Border::Reflect,
        }
    }
}

impl LocalThreshold for Sauvola {
    fn name(&self) -> &'static str {
        "sauvola"
    }

    fn surface(&self, image: &GrayImage) -> Result<ThresholdSurface> {
        if !(self.r.is_finite() && self.r > 0.0) {
            return Err(Error::InvalidParameter {
                name: "r",
                value: self.r,
                why: "must be finite and > 0",
            });
        }
        let (k, r) = (self.k, self.r);
        mean_std_surface(image, self.window, self.border, |m, s| {
            m * (1.0 + k * ((s / r) - 1.0))
        })
    }
}

/// Niblack (1986), scikit-image's `threshold_niblack`: `T = m − k · s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Niblack {
    /// Odd window side; scikit-image's default is 15.
    pub window: usize,
    /// `k`, default 0.2.
    pub k: f64,
    /// Border handling; reflect (scikit-image) by default.
    pub border: Border,
}

impl Default for Niblack {
    fn default() -> Self {
        Self {
            window: 15,
            k: 0.2,
            border: Border::Reflect,
        }
    }
}

impl LocalThreshold for Niblack {
    fn name(&self) -> &'static str {
        "niblack"
    }

    fn surface(&self, image: &GrayImage) -> Result<ThresholdSurface> {
        let k = self.k;
        mean_std_surface(image, self.window, self.border, |m, s| m - k * s)
    }
}

/// The surface `threshold(mean, std)` over `window × window` neighbourhoods, evaluated as
/// scikit-image's `_mean_std`: exact window sums, `m = Σ / n`, `g2 = Σ² / n`,
/// `s = sqrt(max(g2 − m², 0))`.
fn mean_std_surface(
    image: &GrayImage,
    window: usize,
    border: Border,
    threshold: impl Fn(f64, f64) -> f64,
) -> Result<ThresholdSurface> {
    let (w, h) = dimensions(image)?;
    let side = check_window(window)?;
    let half = side / 2;
    let px = image.as_raw();
    let integral = match border {
        // Pad by `half` on every side through precomputed reflected index maps.
        Border::Reflect => {
            let rows: Vec<usize> = (0..h + 2 * half).map(|p| reflect(p, half, h)).collect();
            let cols: Vec<usize> = (0..w + 2 * half).map(|p| reflect(p, half, w)).collect();
            Integral::new(px, w, &rows, &cols, true)
        }
        Border::Clip => identity_integral(image, true),
    };
    // Row buffers of exact window sums, then a pure-f64 pass that the compiler vectorises.
    let mut values = vec![0.0f64; w * h];
    let (mut sums, mut squares, mut widths) = (vec![0.0f64; w], vec![0.0f64; w], vec![0.0f64; w]);
    for (y, out) in values.chunks_exact_mut(w).enumerate() {
        // Reflect: the padded table holds every window whole (`lead` 0); clip: windows are
        // centred (`lead` = half) and cut at the image.
        let (y0, y1, lead) = match border {
            Border::Reflect => (y, y + side, 0),
            Border::Clip => (y.saturating_sub(half), (y + half + 1).min(h), half),
        };
        integral.row_sums(false, y0..y1, lead, side, &mut sums, &mut widths);
        integral.row_sums(true, y0..y1, lead, side, &mut squares, &mut widths);
        let rows = (y1 - y0) as f64;
        for (((t, &sum), &sq), &width) in out.iter_mut().zip(&sums).zip(&squares).zip(&widths) {
            *t = mean_std(sum, sq, width * rows, &threshold);
        }
    }
    Ok(ThresholdSurface {
        width: w,
        height: h,
        values,
    })
}

#[inline]
fn mean_std(sum: f64, squares: f64, n: f64, threshold: impl Fn(f64, f64) -> f64) -> f64 {
    let m = sum / n;
    let g2 = squares / n;
    let s = (g2 - m * m).max(0.0).sqrt();
    threshold(m, s)
}

/// The summed-area table of `image` itself (no padding).
fn identity_integral(image: &GrayImage, with_squares: bool) -> Integral {
    let (w, h) = (image.width() as usize, image.height() as usize);
    let (rows, cols): (Vec<usize>, Vec<usize>) = ((0..h).collect(), (0..w).collect());
    Integral::new(image.as_raw(), w, &rows, &cols, with_squares)
}

/// The source index of padded position `p` (padding `pad` before an axis of length `n`) under
/// numpy's `reflect` mode, which mirrors about the edge pixels and repeats for long pads.
fn reflect(p: usize, pad: usize, n: usize) -> usize {
    if n == 1 {
        return 0;
    }
    let period = 2 * (n - 1) as i64;
    let i = (p as i64 - pad as i64).rem_euclid(period);
    (if i >= n as i64 { period - i } else { i }) as usize
}

fn dimensions(image: &GrayImage) -> Result<(usize, usize)> {
    let (w, h) = (image.width() as usize, image.height() as usize);
    if w == 0 || h == 0 {
        Err(Error::EmptyImage)
    } else {
        Ok((w, h))
    }
}

fn check_window(side: usize) -> Result<usize> {
    if side % 2 == 1 {
        Ok(side)
    } else {
        Err(Error::EvenWindow(side))
    }
}

#[cfg(test)]
mod tests {
    use super::reflect;

    #[test]
    fn reflect_matches_numpy() {
        // numpy.pad([0, 1, 2, 3], 5, mode='reflect') → [1 2 3 2 1 | 0 1 2 3 | 2 1 0 1 2]
        let padded: Vec<usize> = (0..14).map(|p| reflect(p, 5, 4)).collect();
        assert_eq!(padded, vec![1, 2, 3, 2, 1, 0, 1, 2, 3, 2, 1, 0, 1, 2]);
        assert_eq!(reflect(0, 3, 1), 0);
    }
}
