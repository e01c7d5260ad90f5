//! Filter step costs for 50, 200 and 1000 landmarks: predict, a one-observation update, a
//! ten-observation batch, augmentation, ten observations associated by JCBB and applied (the
//! textbook filter and the consistent one of docs/SLAM.md), and a baseline that reads a buffer
//! the size of P once; and the `scale` group (100 to 10 000 landmarks, EKF and UKF).
//! Run: `cargo bench -p aekf-slam`.

// criterion_group! and criterion_main! generate undocumented items.
#![allow(missing_docs)]

use aekf_slam::{
    Associator, FrontSteered, Gates, Jacobians, Observation, Options, Slam, SpeedSteer,
    models::observe,
};
use criterion::{BatchSize, BenchmarkId, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;

#[path = "common/scene.rs"]
mod scene;

fn mapped(landmarks: usize) -> Slam<FrontSteered> {
    let mut slam = Slam::new(FrontSteered::default(), scene::START, Options::default()).unwrap();
    slam.observe_known(&scene::landmark_fan(landmarks)).unwrap();
    scene::drive(|control, dt| slam.predict(control, dt).unwrap());
    slam
}

fn observations(slam: &Slam<FrontSteered>, count: usize) -> Vec<(u64, Observation)> {
    slam.landmarks()
        .take(count)
        .map(|(id, m)| (id, observe(&slam.pose(), m).0))
        .collect()
}

fn filter(c: &mut Criterion) {
    let mut group = c.benchmark_group("aekf");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_millis(500));
    for n in [50usize, 200, 1000] {
        let base = mapped(n);
        let dim = 3 + 2 * n;
        let buffer = vec![1.0f64; dim * dim];
        group.bench_with_input(BenchmarkId::new("read_P_once", n), &buffer, |b, p| {
            b.iter(|| black_box(p).iter().sum::<f64>())
        });
        let mut slam = base.clone();
        group.bench_function(BenchmarkId::new("predict", n), |b| {
            b.iter(|| {
                slam.predict(
                    black_box(&SpeedSteer {
                        speed: 3.0,
                        steer: 0.05,
                    }),
                    0.025,
                )
                .unwrap()
            })
        });
        for k in [1usize, 10] {
            let mut slam = base.clone();
            let obs = observations(&slam, k);
            group.bench_function(BenchmarkId::new(format!("update_{k}_obs"), n), |b| {
                b.iter(|| slam.observe_known(black_box(&obs)).unwrap())
            });
        }
        let consistent = {
            let mut s = base.clone();
            s.set_options(Options {
                jacobians: Jacobians::FirstEstimates,
                second_order: true,
                ..s.options()
            })
            .expect("valid options");
            s
        };
        let zs: Vec<Observation> = observations(&base, 10).into_iter().map(|o| o.1).collect();
        for (name, filter, gates) in [
            ("observe_jcbb_10_obs", &base, Gates::default()),
            (
                "observe_jcbb_10_obs_consistent",
                &consistent,
                Gates {
                    new_landmark_as_point: true,
                    ..Gates::default()
                },
            ),
        ] {
            let jcbb = Associator::JointCompatibility {
                gates,
                confidence: 0.95,
                max_nodes: 100_000,
            };
            group.bench_function(BenchmarkId::new(name, n), |b| {
                b.iter_batched(
                    || filter.clone(),
                    |mut s| s.observe(black_box(&zs), &jcbb).unwrap(),
                    BatchSize::LargeInput,
                )
            });
        }
        let z = Observation {
            range: 12.0,
            bearing: 0.3,
        };
        group.bench_function(BenchmarkId::new("augment", n), |b| {
            b.iter_batched(
                || base.clone(),
                |mut s| s.augment(black_box(&z)).unwrap(),
                BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

/// Issue 22's scale: predict and a one-observation update for 100 to 10 000 landmarks, for the
/// EKF and the UKF (`Jacobians::Unscented`). Both are O(n) per prediction and O(n²) per update;
/// at 10 000 landmarks `P` is 20 003² doubles (3.2 GB touched). `cargo bench -p aekf-slam --
/// scale`
fn scale(c: &mut Criterion) {
    let mut group = c.benchmark_group("scale");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_millis(500));
    for n in [100usize, 1000, 10_000] {
        for (name, jacobians) in [("ekf", Jacobians::Current), ("ukf", Jacobians::Unscented)] {
            let mut slam = mapped(n);
            slam.set_options(Options {
                jacobians,
                ..slam.options()
            })
            .expect("valid options");
            let control = SpeedSteer {
                speed: 3.0,
                steer: 0.05,
            };
            group.bench_function(BenchmarkId::new(format!("{name}_predict"), n), |b| {
                b.iter(|| slam.predict(black_box(&control), 0.025).unwrap())
            });
            let obs = observations(&slam, 1);
            group.bench_function(BenchmarkId::new(format!("{name}_update_1_obs"), n), |b| {
                b.iter(|| slam.observe_known(black_box(&obs)).unwrap())
            });
        }
    }
    group.finish();
}

criterion_group!(benches, filter, scale);
criterion_main!(benches);
