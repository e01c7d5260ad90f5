//! Simulated worlds with exact ground truth: synthetic sonar scenes for judging segmentation
//! ([`scene`]: side-scan and forward-looking images of objects on a textured seabed, with a
//! label image of their parts), and vehicle worlds for judging SLAM filters, in the manner of
//! Bailey & Nieto's EKF-SLAM simulator: a front-steered vehicle follows waypoints, a range–bearing sensor sees point
//! landmarks, and [`aekf_slam`] estimates the map. Runs are seeded (ChaCha8) and reproducible on
//! every machine; [`monte_carlo`] repeats them over seeds in parallel, with results independent
//! of the thread count.
//!
//! ```
//! use sim_world::{Association, Config, World, run};
//! let world = World { landmarks: vec![[10.0, 5.0], [20.0, -5.0]], waypoints: vec![[30.0, 0.0], [0.0, 0.0]] };
//! let config = Config { loops: 1, ..Config::default() };
//! let result = run(&world, &config, Association::Known, 7)?;
//! assert_eq!(result.mapped, 2);
//! assert!(result.final_pose_error < 1.0);
//! # Ok::<(), sim_world::WorldError>(())
//! ```

mod matching;
pub mod paper;
pub mod plot;
mod rng;
pub mod scene;
mod vehicle;

pub use vehicle::{
    Association, Config, Filter, MedianMax, MonteCarlo, RunResult, StepLog, World, WorldError,
    chi2_band, monte_carlo, run,
};
