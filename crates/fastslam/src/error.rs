//! The error type of `fastslam`. Every error leaves the filter unchanged.

/// What the filter refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// An option is out of range.
    #[error("option {name} = {value} {requirement}")]
    InvalidOption {
        /// The option.
        name: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        requirement: &'static str,
    },
    /// A time step, control or observation the EKF filter would refuse too.
    #[error(transparent)]
    Input(#[from] aekf_slam::Error),
    /// Known ids and per-particle association in one filter: per-particle maps differ, so a
    /// caller's id would name different landmarks in different particles.
    #[error(
        "known-id and per-particle association cannot be mixed in one filter (this one already used {used})"
    )]
    MixedAssociation {
        /// What the filter was used with first.
        used: &'static str,
    },
    /// A known landmark id that the filter does not have.
    #[error("unknown landmark id {0}")]
    UnknownLandmark(u64),
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
