//! The error type of `edge-morph`.

/// Invalid parameters or buffers. Image content never causes an error: empty and tiny images
/// give empty results.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A buffer does not hold `width * height` elements.
    #[error("a {width} x {height} image needs {expected} elements, the buffer holds {len}")]
    BufferSize {
        /// Width asked for.
        width: usize,
        /// Height asked for.
        height: usize,
        /// `width * height`.
        expected: usize,
        /// Elements given.
        len: usize,
    },
    /// A floating-point pixel is NaN or infinite.
    #[error("pixel {index} (row {row}, column {column}) is not finite")]
    NonFinite {
        /// Row-major index.
        index: usize,
        /// Its row.
        row: usize,
        /// Its column.
        column: usize,
    },
    /// A Gaussian σ that is not finite and positive.
    #[error("Gaussian sigma must be finite and > 0, got {0}")]
    InvalidSigma(f64),
    /// A filter size of zero, or one too large to be meaningful.
    #[error("filter size must be between 1 and 4096, got {0}")]
    InvalidFilterSize(usize),
    /// Canny thresholds outside `0 ≤ low < high < 1` (or a scalar outside `(0, 1)`).
    #[error("Canny thresholds must satisfy 0 <= low < high < 1, got low = {low}, high = {high}")]
    InvalidThresholds {
        /// Low threshold.
        low: f64,
        /// High threshold.
        high: f64,
    },
    /// Square structuring elements must have an odd side (a centred origin).
    #[error("square structuring element side must be odd and >= 1, got {0}")]
    EvenStructuringElement(usize),
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
