//! Every segmenter of the workspace behind one choice, and Algorithm 2 on its binary.

use clap::ValueEnum;
use edge_morph::{Algorithm2Output, Algorithm2Params, Mask, landmark_centroids};
use image::GrayImage;
use seg_baselines::{
    BradleyRoth, Intermeans, Isodata, Iterative, Li, LocalThreshold, MaxEntropy, Mean, Moments,
    Niblack, Sauvola, Triangle, Yen,
};
use seg_otsu::{GlobalThreshold, ImprovedOtsuParams, Otsu, Preset};

/// Segmentation methods.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Method {
    /// The paper's improved Otsu (default).
    ImprovedOtsu,
    /// Traditional Otsu (MATLAB graythresh).
    Otsu,
    /// Bradley–Roth local mean (the paper's local TSM).
    Local,
    /// DIPUM iterative threshold.
    Iterative,
    /// Kapur maximum entropy.
    MaxEntropy,
    /// scikit-image isodata.
    Isodata,
    /// Li minimum cross entropy.
    Li,
    /// Yen.
    Yen,
    /// Triangle.
    Triangle,
    /// Mean grey level.
    Mean,
    /// Octave moments.
    Moments,
    /// Octave intermeans.
    Intermeans,
    /// Sauvola (window 25).
    Sauvola,
    /// Niblack (window 25).
    Niblack,
}

/// The paper's presets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum PresetArg {
    /// High-resolution side-scan (x = 30, limit 300, Canny 0.33).
    HighResSss,
    /// Low-resolution side-scan (x = 15, limit 100, Canny 0.1255).
    LowResSss,
    /// Forward-looking sonar (x = 40, limit 600, Canny 0.13).
    Fls,
}

impl From<PresetArg> for Preset {
    fn from(p: PresetArg) -> Self {
        match p {
            PresetArg::HighResSss => Preset::HighResSss,
            PresetArg::LowResSss => Preset::LowResSss,
            PresetArg::Fls => Preset::Fls,
        }
    }
}

/// The segmentation of one image: its binary, the level (in [0, 1]; the mean of the surface for
/// local methods), and Algorithm 2's regions.
pub struct Segmentation {
    /// Threshold level used.
    pub level: f64,
    /// Regions after Algorithm 2.
    pub regions: Algorithm2Output,
    /// Regions with at least this many pixels count as landmarks.
    pub landmark_area: u64,
}

/// Segments `image` with `method`, then runs Algorithm 2 with the preset's `x` (or `min_area`).
pub fn segment(
    image: &GrayImage,
    method: Method,
    preset: PresetArg,
    min_area: Option<u64>,
) -> Result<Segmentation, String> {
    let params = ImprovedOtsuParams::preset(preset.into());
    let global = |m: &dyn GlobalThreshold| -> Result<(Mask, f64), String> {
        let level = m.level_of(image).map_err(|e| e.to_string())?;
        Ok((level.binarize(image), level.value()))
    };
    let local = |m: &dyn LocalThreshold| -> Result<(Mask, f64), String> {
        let surface = m.surface(image).map_err(|e| e.to_string())?;
        Ok((surface.mask(image), surface.mean_level()))
    };
    let (binary, level) = match method {
        Method::ImprovedOtsu => {
            let report = seg_otsu::improved_otsu(image, &params).map_err(|e| e.to_string())?;
            (report.binary, report.refined_on_original)
        }
        Method::Otsu => global(&Otsu::default())?,
        Method::Iterative => global(&Iterative)?,
        Method::MaxEntropy => global(&MaxEntropy)?,
        Method::Isodata => global(&Isodata)?,
        Method::Li => global(&Li)?,
        Method::Yen => global(&Yen)?,
        Method::Triangle => global(&Triangle)?,
        Method::Mean => global(&Mean)?,
        Method::Moments => global(&Moments)?,
        Method::Intermeans => global(&Intermeans)?,
        Method::Local => local(&BradleyRoth::default())?,
        Method::Sauvola => local(&Sauvola {
            window: 25,
            ..Default::default()
        })?,
        Method::Niblack => local(&Niblack {
            window: 25,
            ..Default::default()
        })?,
    };
    let x = min_area.unwrap_or(params.x);
    let regions = landmark_centroids(binary.view(), &Algorithm2Params::with_min_area(x))
        .map_err(|e| e.to_string())?;
    Ok(Segmentation {
        level,
        regions,
        landmark_area: 4 * x,
    })
}
