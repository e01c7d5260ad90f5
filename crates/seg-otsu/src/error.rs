//! The error type of every threshold in the workspace: `seg-otsu`'s and, re-exported,
//! `seg-baselines`' global and local methods.

/// What can go wrong computing a threshold.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The histogram counts no pixel (an empty image, or a mask that selects nothing).
    #[error("the histogram is empty: no pixels to threshold")]
    EmptyHistogram,
    /// The image has no pixels (local methods).
    #[error("the image is empty (0 pixels)")]
    EmptyImage,
    /// A local window must have an odd side so that it centres on a pixel.
    #[error("window side must be odd, got {0}")]
    EvenWindow(usize),
    /// A mask and an image differ in size.
    #[error("mask is {mask_width} x {mask_height}, image is {width} x {height}")]
    MaskSize {
        /// Image width.
        width: usize,
        /// Image height.
        height: usize,
        /// Mask width.
        mask_width: usize,
        /// Mask height.
        mask_height: usize,
    },
    /// An improved-Otsu parameter is out of range.
    #[error("invalid parameter {name} = {value}: {why}")]
    InvalidParameter {
        /// The field.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        why: &'static str,
    },
    /// A preset name that is not one of [`crate::Preset::ALL`]'s.
    #[error("unknown preset `{given}` (known: high-res-sss, low-res-sss, fls)")]
    UnknownPreset {
        /// The name given.
        given: String,
    },
    /// Canny or morphology rejected its parameters.
    #[error(transparent)]
    EdgeMorph(#[from] edge_morph::Error),
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
