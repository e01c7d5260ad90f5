//! The improved Otsu TSM of Yuan et al. (2016), as the spec (§4) decides it: the steps are
//! on [`improved_otsu`].

use crate::error::{Error, Result};
use crate::histogram::Histogram;
use crate::level::Level;
use crate::otsu::{OtsuResult, TieRule, otsu};
use edge_morph::{
    CannyParams, CannyPrecision, CannyThresholds, Mask, Workspace, canny_smoothed_mask_with,
    gaussian_kernel_2d,
};
use image::GrayImage;

/// The paper's three image kinds, with its constants (spec §4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Preset {
    /// High-resolution side-scan (the ship): `x = 30`, limit 300, Canny high 0.33.
    HighResSss,
    /// Low-resolution side-scan (the branch): `x = 15`, limit 100, Canny high 0.1255.
    LowResSss,
    /// Forward-looking sonar (the body): `x = 40`, limit 600, Canny high 0.13.
    Fls,
}

impl Preset {
    /// All presets, in the paper's order.
    pub const ALL: [Preset; 3] = [Preset::HighResSss, Preset::LowResSss, Preset::Fls];

    /// The preset's one name: `high-res-sss`, `low-res-sss` or `fls`.
    pub fn name(self) -> &'static str {
        match self {
            Preset::HighResSss => "high-res-sss",
            Preset::LowResSss => "low-res-sss",
            Preset::Fls => "fls",
        }
    }

    /// One line saying what the preset is for, with its constants.
    pub fn description(self) -> &'static str {
        match self {
            Preset::HighResSss => "high-resolution side-scan (x = 30, limit 300, Canny 0.33)",
            Preset::LowResSss => "low-resolution side-scan (x = 15, limit 100, Canny 0.1255)",
            Preset::Fls => "forward-looking sonar (x = 40, limit 600, Canny 0.13)",
        }
    }
}

impl std::fmt::Display for Preset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Preset {
    type Err = Error;

    /// Parses a [`Preset::name`].
    ///
    /// ```
    /// assert_eq!("fls".parse::<seg_otsu::Preset>()?, seg_otsu::Preset::Fls);
    /// assert!("FLS".parse::<seg_otsu::Preset>().is_err());
    /// # Ok::<(), seg_otsu::Error>(())
    /// ```
    fn from_str(s: &str) -> Result<Self> {
        Preset::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| Error::UnknownPreset {
                given: s.to_string(),
            })
    }
}

/// Every constant of the improved Otsu.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImprovedOtsuParams {
    /// `x` in the paper: edge components with fewer pixels are noise contours (also
    /// Algorithm 2's area-opening size).
    pub small_contour_size: u64,
    /// The rule fires when `N_x > limit`.
    pub limit: usize,
    /// When set, replaces `limit` by `⌊limit_per_megapixel · pixels / 10⁶⌋`: a size-free rule.
    /// `N_x` counts speckle specks, whose number grows with the image's area, so a fixed count
    /// set on one image size cannot transfer to another (measurements: docs/DETECTION.md, "A
    /// size-free firing rule"). `None` (the paper's rule) in every preset.
    pub limit_per_megapixel: Option<f64>,
    /// Canny's high threshold (low = `canny_low_ratio · high`).
    pub canny_high: f64,
    /// Canny's low threshold as a fraction of the high one; MATLAB: 0.4.
    pub canny_low_ratio: f64,
    /// Canny's σ; MATLAB's default √2.
    pub canny_sigma: f64,
    /// σ of the 3×3 Gaussian applied to the Otsu binary before Canny.
    pub presmooth_sigma: f64,
    /// Power-law exponent; 1.415 in the paper, 1 turns it off.
    pub gamma: f64,
    /// Tie rule of both Otsu steps; MATLAB's mean by default.
    pub ties: TieRule,
    /// Threads for the row bands of Canny ([`CannyParams::threads`], whose hysteresis also
    /// counts N_x's components) and of the histogram (1 in every preset); `sonar-detect` also
    /// gives them to Algorithm 2's labelling and to an XTF window's channels side by side. The
    /// result is the same bits for every count.
    pub threads: usize,
}

impl ImprovedOtsuParams {
    /// The paper's constants for `preset`.
    pub fn preset(preset: Preset) -> Self {
        let (small_contour_size, limit, canny_high) = match preset {
            Preset::HighResSss => (30, 300, 0.33),
            Preset::LowResSss => (15, 100, 0.1255),
            Preset::Fls => (40, 600, 0.13),
        };
        Self {
            small_contour_size,
            limit,
            limit_per_megapixel: None,
            canny_high,
            canny_low_ratio: 0.4,
            canny_sigma: std::f64::consts::SQRT_2,
            presmooth_sigma: 0.5,
            gamma: 1.415,
            ties: TieRule::Mean,
            threads: 1,
        }
    }

    /// Checks every constant (what [`improved_otsu`] checks before it reads a pixel): an
    /// [`Error::InvalidParameter`] naming the first bad one.
    ///
    /// ```
    /// use seg_otsu::{ImprovedOtsuParams, Preset};
    /// let mut params = ImprovedOtsuParams::preset(Preset::Fls);
    /// assert!(params.validate().is_ok());
    /// params.gamma = -1.0;
    /// assert!(params.validate().unwrap_err().to_string().contains("gamma"));
    /// ```
    pub fn validate(&self) -> Result<()> {
        let bad = |name, value, why| Err(Error::InvalidParameter { name, value, why });
        if !(self.gamma.is_finite() && self.gamma > 0.0) {
            return bad("gamma", self.gamma, "must be finite and > 0");
        }
        if self.small_contour_size == 0 {
            return bad("small_contour_size", 0.0, "must be >= 1");
        }
        if !(self.canny_high > 0.0 && self.canny_high < 1.0) {
            return bad("canny_high", self.canny_high, "must be in (0, 1)");
        }
        if !(self.canny_low_ratio >= 0.0 && self.canny_low_ratio < 1.0) {
            return bad("canny_low_ratio", self.canny_low_ratio, "must be in [0, 1)");
        }
        if let Some(d) = self.limit_per_megapixel
            && !(d.is_finite() && d >= 0.0)
        {
            return bad("limit_per_megapixel", d, "must be finite and >= 0");
        }
        Ok(())
    }

    /// The limit `N_x` is compared with on an image of `pixels` pixels: `limit`, or the
    /// density limit scaled to the image (saturating).
    ///
    /// ```
    /// let mut p = seg_otsu::ImprovedOtsuParams::default();
    /// assert_eq!(p.limit_for(4_000_000), 300);
    /// p.limit_per_megapixel = Some(600.0);
    /// assert_eq!(p.limit_for(250_000), 150);
    /// assert_eq!(p.limit_for(4_000_000), 2400);
    /// ```
    pub fn limit_for(&self, pixels: u64) -> usize {
        match self.limit_per_megapixel {
            None => self.limit,
            Some(d) => (d * pixels as f64 / 1e6).floor().min(usize::MAX as f64) as usize,
        }
    }
}

impl Default for ImprovedOtsuParams {
    /// The high-resolution side-scan preset.
    fn default() -> Self {
        Self::preset(Preset::HighResSss)
    }
}

/// Every intermediate of the improved Otsu.
#[derive(Clone, Debug, PartialEq)]
pub struct ImprovedOtsuReport {
    /// `T`, traditional Otsu on the whole image.
    pub otsu: OtsuResult,
    /// Canny of the smoothed Otsu binary.
    pub edges: Mask,
    /// The Canny thresholds used `(low, high)`.
    pub canny_thresholds: (f64, f64),
    /// `N_x` in the paper: edge components with fewer than `small_contour_size` pixels.
    pub small_contours: usize,
    /// The limit `N_x` was compared with.
    pub limit: usize,
    /// Whether `N_x > limit`, i.e. the threshold was refined.
    pub fired: bool,
    /// `T*`, on the scale of the image thresholded last: `J` when the rule fired, `I`
    /// otherwise (then `T* = T`).
    pub refined: Level,
    /// `T*` on the original image's scale, `(T*/255)^(1/γ)` in [0, 1] (equal to `T` when the
    /// rule did not fire).
    pub refined_on_original: f64,
    /// The rule fired but the upper class held a single grey level, so there was nothing to
    /// split: the binary stays `I > T` and `refined` is `J(⌊T⌋)`.
    pub upper_class_degenerate: bool,
    /// The final segmentation, ready for `edge_morph::landmark_centroids`.
    pub binary: Mask,
}

/// Runs the improved Otsu TSM of Yuan et al. (2016), as the spec (§4) decides it:
///
/// 1. `T = Otsu(I)`; `b = I > T` as 0/1 in f64.
/// 2. `b` smoothed by `fspecial('gaussian', [3 3], 0.5)` (replicate borders), then Canny with
///    `high = canny_high`, `low = 0.4 · high`, σ = √2 (MATLAB semantics, `edge-morph`).
/// 3. `N_x` = 8-connected edge components with fewer than `x` pixels: the sludge-and-fish
///    specks that Algorithm 2's area opening would remove.
/// 4. `N_x ≤ limit`: the Otsu segmentation stands (`T* = T`, binary `I > T`).
/// 5. `N_x > limit`: `T` is judged too low. `J = round(255 · (I/255)^γ)` (γ = 1.415; γ = 1 turns
///    the power law off); `T*` = Otsu of the histogram of `J` over the upper class `I > T` (the
///    narrowed search range); binary `J > T*`; `T*` on the original scale is `(T*/255)^(1/γ)`.
///
/// The paper states the rule but not these details; each choice here is the project's
/// (spec DECISION), and each constant is a field of [`ImprovedOtsuParams`].
///
/// ```
/// use seg_otsu::{ImprovedOtsuParams, improved_otsu};
/// // Dark seabed (20), one bright object (200) and 3×3 specks (150) every 10 pixels:
/// // Otsu puts the specks with the object, and each gives a small Canny contour.
/// let img = image::GrayImage::from_fn(80, 80, |x, y| {
///     let object = (30..50).contains(&x) && (30..50).contains(&y);
///     let speck = x % 10 < 3 && y % 10 < 3;
///     image::Luma([if object { 200 } else if speck { 150 } else { 20 }])
/// });
/// let params = ImprovedOtsuParams { limit: 10, ..ImprovedOtsuParams::default() };
/// let report = improved_otsu(&img, &params)?;
/// assert!(report.fired, "{} specks counted", report.small_contours);
/// assert!(report.refined_on_original > report.otsu.level.value());
/// assert_eq!(report.binary.count(), 400); // only the object is left
/// # Ok::<(), seg_otsu::Error>(())
/// ```
pub fn improved_otsu(image: &GrayImage, params: &ImprovedOtsuParams) -> Result<ImprovedOtsuReport> {
    improved_otsu_with(image, params, &mut Workspace::default())
}

/// [`improved_otsu`] keeping Canny's buffers in `workspace` between calls
/// ([`edge_morph::canny_smoothed_mask_with`]): for batches and repeated calls, which then
/// neither allocate nor fault in those pages afresh. The same report.
///
/// ```
/// use seg_otsu::{ImprovedOtsuParams, Workspace, improved_otsu, improved_otsu_with};
/// let mut workspace = Workspace::default();
/// let params = ImprovedOtsuParams::default();
/// for seed in 1..4u32 {
///     let img = image::GrayImage::from_fn(64, 48, |x, y| image::Luma([((x * 31 + y * 17) * seed % 251) as u8]));
///     let report = improved_otsu_with(&img, &params, &mut workspace)?;
///     assert_eq!(report.binary, improved_otsu(&img, &params)?.binary);
/// }
/// # Ok::<(), seg_otsu::Error>(())
/// ```
pub fn improved_otsu_with(
    image: &GrayImage,
    params: &ImprovedOtsuParams,
    workspace: &mut Workspace,
) -> Result<ImprovedOtsuReport> {
    params.validate()?;
    let histogram = histogram_on(image, params.threads);
    let otsu_t = otsu(&histogram, params.ties)?;
    let t = otsu_t.level;
    let b = t.binarize(image);
    let kernel = gaussian_kernel_2d(3, params.presmooth_sigma)?;
    let canny_params = CannyParams {
        thresholds: CannyThresholds::Pair {
            low: params.canny_low_ratio * params.canny_high,
            high: params.canny_high,
        },
        sigma: params.canny_sigma,
        thin: false,
        precision: CannyPrecision::Exact,
        threads: params.threads,
    };
    let edges = canny_smoothed_mask_with(b.view(), &kernel, &canny_params, workspace)?;
    let small_contours = edges.components_below(params.small_contour_size);
    let limit = params.limit_for(u64::from(image.width()) * u64::from(image.height()));
    let fired = small_contours > limit;
    let mut report = ImprovedOtsuReport {
        otsu: otsu_t,
        canny_thresholds: (edges.low, edges.high),
        edges: edges.edges,
        small_contours,
        limit,
        fired,
        refined: t,
        refined_on_original: t.value(),
        upper_class_degenerate: false,
        binary: b,
    };
    if fired {
        refine(image, &histogram, params, &mut report)?;
    }
    Ok(report)
}

/// [`Histogram::of`] counted in row bands on up to `threads` threads
/// ([`edge_morph::in_row_bands`]: no more than one per megapixel), the counts summed: the same
/// histogram. On one thread it was 3.2 ms of the 8 Mpx mosaic's pipeline, run while the
/// other thread waits.
fn histogram_on(image: &GrayImage, threads: usize) -> Histogram {
    let (w, h) = (image.width() as usize, image.height() as usize);
    let pixels = image.as_raw();
    let parts = edge_morph::in_row_bands(w, h, threads, |rows| {
        Histogram::of_pixels(&pixels[rows.start * w..rows.end * w])
    });
    let mut counts = [0u64; 256];
    for part in &parts {
        for (total, &c) in counts.iter_mut().zip(part.counts()) {
            *total += c;
        }
    }
    Histogram::from_counts(counts)
}

/// Step 5: power law, Otsu on the upper class of `J`, binary `J > T*`, without `J` or a pass
/// over the pixels for its histogram: the upper class is `I ≥ ⌊T⌋ + 1`, so its histogram of
/// `J` is `histogram` (of `I`) above that cut with each grey level moved to its `J` value,
/// the same counts as counting `J` under the mask; and `J > T*` is a table of `I`.
fn refine(
    image: &GrayImage,
    histogram: &Histogram,
    params: &ImprovedOtsuParams,
    report: &mut ImprovedOtsuReport,
) -> Result<()> {
    let lut = power_law_lut(params.gamma);
    let mut upper = [0u64; 256];
    let cut = usize::from(report.otsu.level.first_foreground());
    for (&count, &j) in histogram.counts().iter().zip(&lut).skip(cut) {
        upper[usize::from(j)] += count;
    }
    let t_star = otsu(&Histogram::from_counts(upper), params.ties)?.level;
    if t_star.is_degenerate() {
        let below = report.otsu.level.grey().floor() as usize;
        report.refined = Level::from_grey(f64::from(lut[below]));
        report.upper_class_degenerate = true;
    } else {
        report.refined = t_star;
        report.binary = t_star.binarize_mapped(image, &lut);
    }
    report.refined_on_original = report.refined.value().powf(1.0 / params.gamma);
    Ok(())
}

/// `J(v) = ⌊255 · (v/255)^γ + 0.5⌋` for every grey level.
pub fn power_law_lut(gamma: f64) -> [u8; 256] {
    std::array::from_fn(|v| {
        (255.0 * (v as f64 / 255.0).powf(gamma) + 0.5)
            .floor()
            .clamp(0.0, 255.0) as u8
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Above a megapixel per band the histogram is counted in row bands: the same counts,
    /// for band heights that do and do not divide the image's.
    #[test]
    fn the_histogram_in_parts_is_the_histogram() {
        let image = GrayImage::from_fn(2049, 1031, |x, y| {
            image::Luma([((x * 7 + y * 13 + x * y) % 251) as u8])
        });
        let whole = Histogram::of(&image);
        for threads in [0, 1, 2, 3, 64] {
            assert_eq!(histogram_on(&image, threads), whole, "{threads} threads");
        }
    }
}
