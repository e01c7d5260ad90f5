//! Augmented EKF-SLAM with point landmarks (Yuan et al. 2016, §4; Bailey & Nieto's simulator).
//!
//! State `x = [x, y, φ, m₁x, m₁y, …]` (metres, radians; x east, y north, φ counter-clockwise
//! from +x, wrapped to (−π, π]) with covariance `P`, in contiguous storage that grows by
//! doubling. Per step:
//!
//! - [`Slam::predict`]: `x_v ← f(x_v, u)`, `P_vv ← G_v P_vv G_vᵀ + G_u Q G_uᵀ`,
//!   `P_vm ← G_v P_vm` (O(n), in place); [`FrontSteered`] (Bailey's vehicle) or any
//!   [`MotionModel`], whose [`Motion`] carries `G_v` and `G_u` as fixed-size nalgebra matrices.
//! - [`Slam::observe`]: range–bearing `z = [√(Δx²+Δy²), wrap(atan2(Δy, Δx) − φ)]` with exact
//!   Jacobians; association by gated nearest neighbour or JCBB ([`Associator`]), or
//!   [`Slam::observe_known`]; update by the Cholesky factor of the symmetrised `S`
//!   (`P ← P − W₁W₁ᵀ`, `W₁ = P Hᵀ L⁻ᵀ`), batch or sequential ([`UpdateMode`]), downdate or
//!   Joseph form ([`CovarianceUpdate`]); new landmarks augmented with their full
//!   cross-covariances.
//!
//! Inputs are checked: a time step must be finite and positive, gates positive and ordered,
//! observations finite with a positive range (any finite bearing is taken modulo 2π). Ids the
//! caller names ([`Slam::observe_known`]) and ids the filter assigns ([`Slam::observe`],
//! [`Slam::augment`]) never collide. Matrices at the API are nalgebra's; inside, `P` is a
//! growable symmetric store with a doubling stride, because `DMatrix` would reallocate and copy
//! the whole covariance at every new landmark.
//!
//! Every bearing difference is wrapped. Errors leave the filter unchanged.
//!
//! The defaults are Bailey's textbook EKF. Three options keep it consistent over long runs
//! (docs/SLAM.md measures each): first-estimates Jacobians ([`Jacobians::FirstEstimates`]),
//! second-order observation terms ([`Options::second_order`]) and a new-landmark test in the
//! vehicle-frame point form too ([`Gates::new_landmark_as_point`]). [`Jacobians::Unscented`]
//! makes the same filter a UKF-SLAM: every step is linearised by the unscented transform over
//! the few states it touches, as a linear model whose residual joins the noise, so association,
//! update modes and O(n) predictions stay the EKF's.
//!
//! ```
//! use aekf_slam::{FrontSteered, Observation, Options, Pose, Slam, SpeedSteer};
//! let mut slam = Slam::new(FrontSteered::default(), Pose { x: 0.0, y: 0.0, phi: 0.0 }, Options::default())?;
//! slam.observe_known(&[(7, Observation { range: 20.0, bearing: 0.3 })])?;
//! for _ in 0..40 {
//!     slam.predict(&SpeedSteer { speed: 3.0, steer: 0.0 }, 0.025)?;
//! }
//! let outcomes = slam.observe_known(&[(7, Observation { range: 17.1, bearing: 0.35 })])?;
//! let (id, m) = slam.landmarks().next().unwrap();
//! assert_eq!(id, 7);
//! assert!((m[0] - 19.1).abs() < 1.0 && slam.pose().x > 2.5);
//! # let _ = outcomes;
//! # Ok::<(), aekf_slam::Error>(())
//! ```

mod association;
mod covariance;
mod error;
pub mod models;
mod slam;
mod unscented;
mod update;

pub use association::{Associator, Gates, Outcome, chi2_quantile_even};
pub use error::{Error, Result};
pub use models::{
    FrontSteered, Motion, MotionModel, Observation, Pose, SpeedSteer, SpeedTurn, Unicycle, wrap,
};
pub use slam::{CovarianceUpdate, Jacobians, ObservationNoise, Options, Slam, UpdateMode};
pub use unscented::psd_cholesky;

/// Re-exported so callers use the same nalgebra as the filter.
pub use nalgebra;
