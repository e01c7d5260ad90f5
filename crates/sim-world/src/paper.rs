//! The paper's SLAM scenario (spec §10): its two landmark sets, and a waypoint loop of ours.
//!
//! DECISION (the paper gives neither waypoints nor its pixel-to-metre mapping): the loop below
//! starts and ends at the origin and passes within sensor range (30 m, forward half-plane) of
//! the ship (≈ 54, 62; closest approach 17 m), the branch (≈ 19, −12; 6 m) and the body
//! (≈ −100, −70; 24 m). 432 m, about 144 s per loop at 3 m/s.

use crate::vehicle::World;

/// The loop, in metres (the vehicle starts at the origin heading east).
pub const WAYPOINTS: [[f64; 2]; 12] = [
    [30.0, 30.0],
    [40.0, 50.0],
    [60.0, 40.0],
    [20.0, 10.0],
    [-40.0, -20.0],
    [-80.0, -50.0],
    [-95.0, -45.0],
    [-70.0, -60.0],
    [-20.0, -40.0],
    [20.0, -30.0],
    [10.0, -5.0],
    [0.0, 0.0],
];

/// One of the paper's landmark sets: names, true and estimated positions (metres).
pub struct LandmarkSet {
    /// Which segmentation produced the landmarks.
    pub method: &'static str,
    /// Landmark names.
    pub names: &'static [&'static str],
    /// The paper's "true" positions.
    pub truth: &'static [[f64; 2]],
    /// The paper's estimates after loop closure (one run).
    pub paper_estimate: &'static [[f64; 2]],
}

impl LandmarkSet {
    /// This set in the loop of [`WAYPOINTS`].
    pub fn world(&self) -> World {
        World {
            landmarks: self.truth.to_vec(),
            waypoints: WAYPOINTS.to_vec(),
        }
    }

    /// RMS distance between the paper's estimates and truths (its reported accuracy).
    pub fn paper_rms(&self) -> f64 {
        let sum: f64 = self
            .truth
            .iter()
            .zip(self.paper_estimate)
            .map(|(t, e)| (t[0] - e[0]).powi(2) + (t[1] - e[1]).powi(2))
            .sum();
        (sum / self.truth.len() as f64).sqrt()
    }
}

/// Landmarks from the improved Otsu (2 ship, 1 branch, 5 body) and from maximum entropy
/// (2 ship, 1 branch, 2 body), spec §10.
pub const PAPER_SETS: [LandmarkSet; 2] = [
    LandmarkSet {
        method: "improved Otsu",
        names: &[
            "ship 1", "ship 2", "branch", "body 1", "body 2", "body 3", "body 4", "body 5",
        ],
        truth: &[
            [53.5, 60.3],
            [54.23, 65.39],
            [18.73, -11.56],
            [-94.98, -66.29],
            [-96.69, -66.06],
            [-102.12, -61.57],
            [-102.41, -70.3],
            [-106.55, -81.13],
        ],
        paper_estimate: &[
            [53.66, 60.23],
            [54.31, 65.32],
            [18.8, -11.49],
            [-94.99, -66.35],
            [-96.67, -66.12],
            [-102.2, -61.59],
            [-102.4, -70.34],
            [-106.4, -81.44],
        ],
    },
    LandmarkSet {
        method: "maximum entropy",
        names: &["ship 1", "ship 2", "branch", "body 1", "body 2"],
        truth: &[
            [53.61, 60.18],
            [54.22, 65.4],
            [18.75, -11.55],
            [-99.23, -67.7],
            [-97.59, -72.08],
        ],
        paper_estimate: &[
            [54.24, 59.12],
            [54.96, 64.35],
            [18.62, -11.69],
            [-100.1, -65.82],
            [-98.58, -70.23],
        ],
    },
];
