//! The error type of `aekf-slam`. Every error leaves the filter unchanged.

/// What the filter refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A control component or the time step is NaN or infinite.
    #[error("control or time step is not finite: {0:?}")]
    NonFiniteControl(Vec<f64>),
    /// An observation is NaN or infinite, or its range is not positive.
    #[error(
        "observation {index} is invalid (range {range}, bearing {bearing}): range must be finite and > 0, bearing finite"
    )]
    InvalidObservation {
        /// Index in the batch.
        index: usize,
        /// Its range.
        range: f64,
        /// Its bearing.
        bearing: f64,
    },
    /// The innovation covariance is not positive definite.
    #[error("innovation covariance is not positive definite{}", match .observation { Some(i) => format!(" (observation {i})"), None => String::new() })]
    NotPositiveDefinite {
        /// The observation whose own innovation covariance fails, when one does.
        observation: Option<usize>,
    },
    /// A landmark id the filter does not know.
    #[error("unknown landmark id {0}")]
    UnknownLandmark(u64),
    /// A noise parameter is not finite and positive.
    #[error("noise {name} = {value} must be finite and > 0")]
    InvalidNoise {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// An association parameter is out of range.
    #[error("associator: {name} = {value} {requirement}")]
    InvalidAssociator {
        /// The parameter.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        requirement: &'static str,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
