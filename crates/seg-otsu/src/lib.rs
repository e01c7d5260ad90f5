//! Histograms, Otsu's threshold with MATLAB semantics, and the paper's improved Otsu.
//!
//! - [`Histogram`]: 256 `u64` bins in one pass (interleaved tables), also over a mask.
//! - [`Level`]: a threshold in grey levels and on MATLAB's [0, 1] scale, with a degenerate flag;
//!   [`Level::binarize`] is `I > level` as `im2bw` does.
//! - [`GlobalThreshold`]: the trait every histogram method implements (also `seg-baselines`).
//! - [`otsu`]: `graythresh` (tie → mean of maxima) or the first maximum (OpenCV, scikit-image),
//!   with the effectiveness metric.
//! - [`improved_otsu`]: Yuan et al.'s rule — Canny on the Otsu binary, count small contours
//!   `N_x`, and when there are too many, re-threshold the upper class after a power law.
//!   [`Preset`] holds the paper's constants for its three images.
//!
//! Written by hand rather than with `imageproc::contrast::otsu_level`: that takes the first
//! maximum (not MATLAB's mean) and sums in `u32`, which overflows above 2^24 pixels.
//!
//! ```
//! use seg_otsu::{GlobalThreshold, ImprovedOtsuParams, Otsu, Preset, improved_otsu};
//! let img = image::GrayImage::from_fn(40, 40, |x, _| image::Luma([if x < 20 { 30 } else { 180 }]));
//! let t = Otsu::default().level_of(&img)?;
//! assert_eq!(t.grey(), 104.5); // the centre of the empty plateau 30..=179
//! let report = improved_otsu(&img, &ImprovedOtsuParams::preset(Preset::HighResSss))?;
//! assert!(!report.fired); // one clean edge: nothing to refine
//! assert_eq!(report.binary.count(), 800);
//! # Ok::<(), seg_otsu::Error>(())
//! ```

mod error;
mod histogram;
mod improved;
mod level;
mod otsu;

pub use edge_morph::Workspace;
pub use error::{Error, Result};
pub use histogram::Histogram;
pub use improved::{
    ImprovedOtsuParams, ImprovedOtsuReport, Preset, improved_otsu, improved_otsu_with,
    power_law_lut,
};
pub use level::{GlobalThreshold, Level};
pub use otsu::{Otsu, OtsuResult, TieRule, otsu};
