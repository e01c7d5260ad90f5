//! The landmark detector: sonar files in, regions, landmarks and positions out.
//!
//! This is the one place that knows how a detection is made, for the command line
//! (`sonar-landmarks detect`) and for `xtask reproduce-paper` alike:
//!
//! - [`Method`]: every segmentation method of the workspace behind one choice, with one name
//!   each; [`Preset`] (from `seg-otsu`): the paper's constants for its three kinds of image.
//! - [`Detector`]: a method, a preset and Algorithm 2's area opening; [`Detector::segment`]
//!   turns an 8-bit image into Algorithm 2's regions.
//! - [`LandmarkRule`]: the paper's rule that a region of at least `4·x` pixels is a landmark.
//! - Beyond the paper: [`flatten_range_bearing`] (a forward-looking frame's range and bearing
//!   trends removed before thresholding), [`local_contrast`] and [`shadow_contrast`]
//!   (false-alarm rejection), [`merge_fragments`] (one landmark per echo: the detections a
//!   lower threshold joins are one object's fragments), [`DataWindow`] (a tile's zero padding
//!   left out of its segmentation); [`Method::Recommended`] combines them per preset
//!   ([`Recipe`]).
//! - [`Detector::detect_file`]: every image of an XTF (port and starboard waterfalls), ARIS
//!   (frames) or image file, with [`Georef`] positions for XTF detections ([`Geometry`]).
//! - [`mosaic`]: a north-up picture of a side-scan line on the Earth, with its world file.
//! - [`default_preset`]: the preset for each kind of input.
//! - With the `clap` feature, `DetectorFlags`: the command-line flags that set [`Overrides`].
//!
//! Every failure is an [`Error`] that names the file and, for files of several images, the
//! image.
//!
//! ```
//! use sonar_detect::{Detector, Method, Preset};
//! let image = image::GrayImage::from_fn(64, 64, |x, y| {
//!     image::Luma([if (10..30).contains(&x) && (10..30).contains(&y) { 220 } else { 30 }])
//! });
//! let s = Detector::new("max-entropy".parse()?, Preset::LowResSss).segment(&image)?;
//! let landmarks: Vec<_> = s.regions.regions.iter().filter(|r| s.is_landmark(r)).collect();
//! assert_eq!(landmarks.len(), 1);
//! # Ok::<(), sonar_detect::Error>(())
//! ```

mod cells;
pub mod contrast;
mod detector;
mod error;
mod extent;
mod file;
#[cfg(feature = "clap")]
mod flags;
mod flatten;
mod fragments;
mod georef;
mod method;
mod mosaic;
mod padding;

pub use cells::FanCells;
pub use contrast::{Rejection, ShadowDirection, local_contrast, shadow_contrast};
pub use detector::{Detector, LandmarkRule, Overrides, Segmentation};
pub use error::{Error, Result};
pub use extent::Extent;
pub use file::{Channels, Detection, FileReport, ImageDetections, ReadOptions, Source};
#[cfg(feature = "clap")]
pub use flags::DetectorFlags;
pub use flatten::{BEARING_SECTORS, FanLayout, flatten_range_bearing};
pub use fragments::{MAX_REACH, merge_fragments};
pub use georef::{Geometry, Georef};
pub use method::{
    DEFAULT_MERGE_REACH, DEFAULT_MIN_CONTRAST, DEFAULT_MIN_THICKNESS, Method,
    RECOMMENDED_FLS_MERGE_REACH, RECOMMENDED_FLS_MIN_CONTRAST, RECOMMENDED_FLS_OPEN_AREA,
    RECOMMENDED_MERGE_FRACTION, RECOMMENDED_SSS_MERGE_REACH, Recipe, RuleDecision,
    SIZE_FREE_LIMIT_PER_MEGAPIXEL, Thresholded,
};
pub use mosaic::{Mosaic, mosaic};
pub use padding::DataWindow;
pub use seg_otsu::{ImprovedOtsuParams, Preset};
pub use sonar_io::InputKind;
pub use sonar_io::xtf::WindowSpec;

/// The preset for a kind of input when none is chosen: forward-looking sonar for ARIS and Oculus
/// recordings, high-resolution side-scan for XTF recordings and images.
pub fn default_preset(kind: InputKind) -> Preset {
    match kind {
        InputKind::Aris | InputKind::Oculus => Preset::Fls,
        InputKind::Xtf | InputKind::Image => Preset::HighResSss,
    }
}
