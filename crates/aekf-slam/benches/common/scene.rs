//! The mapped scene the SLAM step benchmarks start from, shared by `aekf-slam`'s and
//! `fastslam`'s benches (each includes this file with `#[path]`) so that both measure the same
//! map.

use aekf_slam::{Observation, Pose, SpeedSteer};

/// Where the vehicle starts.
pub const START: Pose = Pose {
    x: 0.0,
    y: 0.0,
    phi: 0.0,
};

/// `landmarks` known landmarks in front of the vehicle, seen from [`START`]: ranges 5–30 m,
/// bearings spread over ±1.5 rad.
pub fn landmark_fan(landmarks: usize) -> Vec<(u64, Observation)> {
    (0..landmarks as u64)
        .map(|id| {
            let z = Observation {
                range: 5.0 + (id % 25) as f64,
                bearing: -1.5 + 3.0 * (id as f64 / landmarks as f64),
            };
            (id, z)
        })
        .collect()
}

/// A few steps of driving after the first sighting: ten predictions of 25 ms at 3 m/s,
/// steering 0.1 rad.
pub fn drive(mut predict: impl FnMut(&SpeedSteer, f64)) {
    let control = SpeedSteer {
        speed: 3.0,
        steer: 0.1,
    };
    for _ in 0..10 {
        predict(&control, 0.025);
    }
}
