//! Every segmentation method of the workspace behind one choice.

use crate::error::{Error, Result};
use edge_morph::Mask;
use image::GrayImage;
use seg_baselines::{
    BradleyRoth, Intermeans, Isodata, Iterative, Li, LocalThreshold, MaxEntropy, Mean, Moments,
    Niblack, Sauvola, Triangle, Yen,
};
use seg_otsu::{GlobalThreshold, ImprovedOtsuParams, Otsu};

/// A segmentation method: how an 8-bit image becomes the binary that Algorithm 2 cleans.
///
/// Each has one name (kebab-case, [`Method::name`]), used by the command line, the reports and
/// [`std::str::FromStr`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Method {
    /// The paper's improved Otsu, exactly (spec §4): Otsu, then the small-contour rule.
    ImprovedOtsu,
    /// The improved Otsu with a size-free rule: refine when `N_x` exceeds
    /// [`SIZE_FREE_LIMIT_PER_MEGAPIXEL`] per megapixel of the image (unless the parameters set
    /// their own `limit_per_megapixel`), so that the same scene fires the same way at any size.
    SizeFreeOtsu,
    /// Traditional Otsu (MATLAB `graythresh`).
    Otsu,
    /// Bradley–Roth local mean (the paper's local TSM).
    Local,
    /// The DIPUM iterative threshold.
    Iterative,
    /// Kapur's maximum entropy.
    MaxEntropy,
    /// The default ([`Method::default`]): the best combination on the real sonar the project
    /// has (docs/DETECTION.md). Thresholds with [`Method::recommended_for`] the preset (maximum
    /// entropy for `fls` and `low-res-sss`, the size-free improved Otsu for `high-res-sss`),
    /// then rejects regions less than [`DEFAULT_MIN_CONTRAST`] seabed spreads brighter than
    /// the seabed around them ([`crate::local_contrast`]).
    Recommended,
    /// scikit-image's isodata.
    Isodata,
    /// Li's minimum cross entropy.
    Li,
    /// Yen's threshold.
    Yen,
    /// The triangle threshold.
    Triangle,
    /// The mean grey level.
    Mean,
    /// Octave's moments.
    Moments,
    /// Octave's intermeans.
    Intermeans,
    /// Sauvola's local threshold, window 25.
    Sauvola,
    /// Niblack's local threshold, window 25.
    Niblack,
}

/// Window side of the Sauvola and Niblack methods: odd, about the size of a small target on the
/// paper's images.
const LOCAL_WINDOW: usize = 25;

impl Method {
    /// Every method, the paper's own first.
    pub const ALL: [Method; 16] = [
        Method::ImprovedOtsu,
        Method::SizeFreeOtsu,
        Method::Recommended,
        Method::Otsu,
        Method::Local,
        Method::Iterative,
        Method::MaxEntropy,
        Method::Isodata,
        Method::Li,
        Method::Yen,
        Method::Triangle,
        Method::Mean,
        Method::Moments,
        Method::Intermeans,
        Method::Sauvola,
        Method::Niblack,
    ];

    /// The method's one name: `improved-otsu`, `max-entropy`, …
    pub fn name(self) -> &'static str {
        match self {
            Method::ImprovedOtsu => "improved-otsu",
            Method::SizeFreeOtsu => "size-free-otsu",
            Method::Otsu => "otsu",
            Method::Local => "local",
            Method::Iterative => "iterative",
            Method::MaxEntropy => "max-entropy",
            Method::Recommended => "recommended",
            Method::Isodata => "isodata",
            Method::Li => "li",
            Method::Yen => "yen",
            Method::Triangle => "triangle",
            Method::Mean => "mean",
            Method::Moments => "moments",
            Method::Intermeans => "intermeans",
            Method::Sauvola => "sauvola",
            Method::Niblack => "niblack",
        }
    }

    /// Whether the method thresholds against a local window (a surface of levels) rather than
    /// one global level.
    pub fn is_local(self) -> bool {
        matches!(self, Method::Local | Method::Sauvola | Method::Niblack)
    }

    /// The local-contrast rejection the method includes ([`Method::Recommended`]);
    /// [`crate::Detector::with_min_contrast`] overrides it.
    pub fn min_contrast(self) -> Option<f64> {
        (self == Method::Recommended).then_some(DEFAULT_MIN_CONTRAST)
    }

    /// The method that thresholds for `self` with `preset`: itself, except for
    /// [`Method::Recommended`], which is maximum entropy on forward-looking and low-resolution
    /// side-scan images (the ARIS frames and the SDVDs tiles, where it finds the most targets)
    /// and the size-free improved Otsu on high-resolution side-scan (on the Scotsman line
    /// maximum entropy merges the wreck with the seabed into one region of most of the
    /// channel).
    ///
    /// ```
    /// use sonar_detect::{Method, Preset};
    /// assert_eq!(Method::Recommended.recommended_for(Preset::Fls), Method::MaxEntropy);
    /// assert_eq!(Method::Recommended.recommended_for(Preset::HighResSss), Method::SizeFreeOtsu);
    /// assert_eq!(Method::Otsu.recommended_for(Preset::Fls), Method::Otsu);
    /// ```
    pub fn recommended_for(self, preset: seg_otsu::Preset) -> Method {
        match (self, preset) {
            (Method::Recommended, seg_otsu::Preset::HighResSss) => Method::SizeFreeOtsu,
            (Method::Recommended, _) => Method::MaxEntropy,
            (method, _) => method,
        }
    }

    /// One line saying what the method is.
    pub fn description(self) -> &'static str {
        match self {
            Method::ImprovedOtsu => "the paper's improved Otsu (Yuan et al. 2016)",
            Method::SizeFreeOtsu => {
                "improved Otsu, refining when N_x exceeds 600 per megapixel (size-free)"
            }
            Method::Otsu => "traditional Otsu (MATLAB graythresh)",
            Method::Local => "Bradley–Roth local mean (the paper's local TSM)",
            Method::Iterative => "DIPUM iterative threshold",
            Method::MaxEntropy => "Kapur maximum entropy",
            Method::Recommended => {
                "the default: max-entropy (fls, low-res-sss) or size-free-otsu (high-res-sss), then local contrast >= 1"
            }
            Method::Isodata => "scikit-image isodata",
            Method::Li => "Li minimum cross entropy",
            Method::Yen => "Yen",
            Method::Triangle => "triangle",
            Method::Mean => "mean grey level",
            Method::Moments => "Octave moments",
            Method::Intermeans => "Octave intermeans",
            Method::Sauvola => "Sauvola (window 25)",
            Method::Niblack => "Niblack (window 25)",
        }
    }

    /// The binary of `image` and its level in [0, 1] (improved Otsu: `T*` on the original
    /// scale; local methods: the mean of the threshold surface). `params` matter only to the
    /// improved Otsu's two rules, `preset` only to [`Method::Recommended`].
    pub fn threshold(
        self,
        image: &GrayImage,
        preset: seg_otsu::Preset,
        params: &ImprovedOtsuParams,
    ) -> Result<Thresholded> {
        let global = |m: &dyn GlobalThreshold| -> Result<Thresholded> {
            let level = m.level_of(image)?;
            Ok(Thresholded {
                binary: level.binarize(image),
                level: level.value(),
                rule: None,
            })
        };
        let local = |m: &dyn LocalThreshold| -> Result<Thresholded> {
            let surface = m.surface(image)?;
            Ok(Thresholded {
                binary: surface.mask(image),
                level: surface.mean_level(),
                rule: None,
            })
        };
        match self {
            Method::ImprovedOtsu => improved(image, params),
            Method::Recommended => self
                .recommended_for(preset)
                .threshold(image, preset, params),
            Method::SizeFreeOtsu => {
                let density = params
                    .limit_per_megapixel
                    .unwrap_or(SIZE_FREE_LIMIT_PER_MEGAPIXEL);
                let params = ImprovedOtsuParams {
                    limit_per_megapixel: Some(density),
                    ..*params
                };
                improved(image, &params)
            }
            Method::Otsu => global(&Otsu::default()),
            Method::Iterative => global(&Iterative),
            Method::MaxEntropy => global(&MaxEntropy),
            Method::Isodata => global(&Isodata),
            Method::Li => global(&Li),
            Method::Yen => global(&Yen),
            Method::Triangle => global(&Triangle),
            Method::Mean => global(&Mean),
            Method::Moments => global(&Moments),
            Method::Intermeans => global(&Intermeans),
            Method::Local => local(&BradleyRoth::default()),
            Method::Sauvola => local(&Sauvola {
                window: LOCAL_WINDOW,
                ..Default::default()
            }),
            Method::Niblack => local(&Niblack {
                window: LOCAL_WINDOW,
                ..Default::default()
            }),
        }
    }
}

/// The size-free rule's limit: `N_x` per megapixel above which [`Method::SizeFreeOtsu`]
/// refines. Chosen from data (docs/DETECTION.md, "A size-free firing rule"): the synthetic
/// ship, branch and body scenes rendered at 0.25× to 2× their resolution give 965–5 760 per
/// Mpx, the 40 ARIS frames 1 953–3 770 and 9 of the 10 SDVDs tiles 2 014–7 843 (refining helps
/// on all of these), while the clean synthetic references (`syn_const`, `syn_gap`,
/// `syn_holes`) give at most 183. 600 sits in that gap, with room on both sides, so resampling
/// a scene does not cross it. One value for every sensor kind, where the paper's three limits
/// are 300, 400 and 2 650 per Mpx on the stand-ins for its three images.
pub const SIZE_FREE_LIMIT_PER_MEGAPIXEL: f64 = 600.0;

/// The paper's improved Otsu as a [`Thresholded`] with its decision.
fn improved(image: &GrayImage, params: &ImprovedOtsuParams) -> Result<Thresholded> {
    let report = seg_otsu::improved_otsu(image, params)?;
    Ok(Thresholded {
        rule: Some(RuleDecision {
            otsu: report.otsu.level.value(),
            small_contours: report.small_contours,
            limit: report.limit,
            fired: report.fired,
            refined_on_power_scale: report.refined.value(),
            refined_on_original: report.refined_on_original,
            gamma: params.gamma,
        }),
        binary: report.binary,
        level: report.refined_on_original,
    })
}

/// The default method's local-contrast limit, in seabed spreads. Measured on the visible sets
/// (docs/DETECTION.md, "Local contrast"): at 1, maximum entropy keeps every true positive of
/// the SDVDs tiles while their false alarms fall from 45 to 19, and keeps 62 of 63 on the ARIS
/// frames; at 1.5 or more the tiles lose a target.
pub const DEFAULT_MIN_CONTRAST: f64 = 1.0;

impl Default for Method {
    /// [`Method::Recommended`].
    fn default() -> Self {
        Method::Recommended
    }
}

impl std::fmt::Display for Method {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Method {
    type Err = Error;

    /// Parses a [`Method::name`].
    fn from_str(s: &str) -> Result<Self> {
        crate::error::parse_name("method", &Method::ALL, Method::name, s)
    }
}

/// A method's binary and the level that made it.
#[derive(Clone, Debug, PartialEq)]
pub struct Thresholded {
    /// Foreground pixels.
    pub binary: Mask,
    /// The threshold level in [0, 1].
    pub level: f64,
    /// The improved Otsu's decision ([`Method::ImprovedOtsu`] and [`Method::SizeFreeOtsu`]).
    pub rule: Option<RuleDecision>,
}

/// How the improved Otsu decided, for users who want to see why it did or did not refine.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RuleDecision {
    /// `T`, traditional Otsu, in [0, 1].
    pub otsu: f64,
    /// `N_x`: edge contours smaller than the preset's `x`.
    pub small_contours: usize,
    /// The limit `N_x` was compared with.
    pub limit: usize,
    /// Whether `N_x > limit`, so that the threshold was refined.
    pub fired: bool,
    /// `T*` on the power-law scale `J = I^γ` (equal to `T` when the rule did not fire).
    pub refined_on_power_scale: f64,
    /// `T*` on the original scale, `(T*)^(1/γ)`.
    pub refined_on_original: f64,
    /// The power-law exponent `γ`.
    pub gamma: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_name_parses_back_to_its_method() {
        for m in Method::ALL {
            assert_eq!(m.name().parse::<Method>().unwrap(), m);
        }
        let e = "otsu2".parse::<Method>().unwrap_err().to_string();
        assert!(e.contains("otsu2") && e.contains("max-entropy"), "{e}");
    }
}
