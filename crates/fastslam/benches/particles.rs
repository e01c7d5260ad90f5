//! FastSLAM 2.0 step costs against the map size (issue 22's scale: 100 to 10 000 landmarks),
//! with 100 particles: a prediction, and an update by one observation of a known landmark
//! (proposal, landmark update, weights, and the resampling it triggers, which copies every
//! particle's map). `cargo bench -p fastslam`

// criterion_group! and criterion_main! generate undocumented items.
#![allow(missing_docs)]

use aekf_slam::models::observe;
use aekf_slam::{FrontSteered, Observation, SpeedSteer};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use fastslam::{FastSlam, Options, Version};
use std::hint::black_box;
use std::time::Duration;

#[path = "../../aekf-slam/benches/common/scene.rs"]
mod scene;

/// The shared scene (`landmarks` known landmarks in front of the vehicle, a few steps of
/// driving) and the observation of landmark 0 from the mean pose.
fn mapped(version: Version, landmarks: usize) -> (FastSlam<FrontSteered>, Vec<(u64, Observation)>) {
    let options = Options {
        version,
        ..Options::default()
    };
    let mut slam = FastSlam::new(FrontSteered::default(), scene::START, options).unwrap();
    slam.observe_known(&scene::landmark_fan(landmarks)).unwrap();
    scene::drive(|control, dt| slam.predict(control, dt).unwrap());
    let (id, m) = slam.landmarks().next().unwrap();
    let z = observe(&slam.pose(), m).0;
    (slam, vec![(id, z)])
}

fn scale(c: &mut Criterion) {
    let mut group = c.benchmark_group("fastslam_scale");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_millis(500));
    for n in [100usize, 1000, 10_000] {
        for (name, version) in [("fastslam1", Version::One), ("fastslam2", Version::Two)] {
            let (mut slam, obs) = mapped(version, n);
            let mut updating = slam.clone();
            let control = SpeedSteer {
                speed: 3.0,
                steer: 0.05,
            };
            group.bench_function(BenchmarkId::new(format!("{name}_predict"), n), |b| {
                b.iter(|| slam.predict(black_box(&control), 0.025).unwrap())
            });
            group.bench_function(BenchmarkId::new(format!("{name}_update_1_obs"), n), |b| {
                b.iter(|| {
                    // A prediction first, so FastSLAM 2.0 has a pose covariance to refine.
                    updating.predict(&control, 0.025).unwrap();
                    updating.observe_known(black_box(&obs)).unwrap()
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, scale);
criterion_main!(benches);
