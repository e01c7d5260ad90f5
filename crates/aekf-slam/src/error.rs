//! The error type of `aekf-slam`. Every error leaves the filter unchanged.

/// What the filter refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A control component is NaN or infinite.
    #[error("control is not finite: {0:?}")]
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
    /// The time step is not finite and positive.
    #[error("time step {0} s must be finite and > 0")]
    InvalidTimeStep(f64),
    /// A known-association id that the filter assigned itself to a landmark it started.
    #[error(
        "landmark id {0} was assigned by the filter (observe or augment); known-association ids must be the caller's own"
    )]
    IdCollision(u64),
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
    /// Two options that cannot be used together.
    #[error("options: {0}")]
    IncompatibleOptions(&'static str),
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
