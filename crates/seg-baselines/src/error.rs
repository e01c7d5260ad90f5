//! The error type of the local methods (global ones use `seg_otsu::Error`).

/// Invalid input or parameters for a local threshold.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The image has no pixels.
    #[error("the image is empty (0 pixels)")]
    EmptyImage,
    /// Windows must have an odd side so that they centre on a pixel.
    #[error("window side must be odd, got {0}")]
    EvenWindow(usize),
    /// A parameter is out of range.
    #[error("invalid parameter {name} = {value}: {why}")]
    InvalidParameter {
        /// The field.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        why: &'static str,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
