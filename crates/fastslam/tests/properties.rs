//! Properties of the particle filter over random drives: the cloud's covariance is symmetric
//! and positive semidefinite, every landmark covariance positive definite, the effective
//! sample size between 1 and the particle count; and per-particle association maps each
//! landmark of an easy scene once.

use aekf_slam::models::observe;
use aekf_slam::{FrontSteered, Gates, MotionModel, Observation, Pose, SpeedSteer};
use fastslam::{FastSlam, Options, Version};
use proptest::prelude::*;

const START: Pose = Pose {
    x: 0.0,
    y: 0.0,
    phi: 0.0,
};

/// Landmarks within 30 m ahead of `truth`, observed exactly.
fn visible(truth: &Pose, landmarks: &[[f64; 2]]) -> Vec<(u64, Observation)> {
    landmarks
        .iter()
        .enumerate()
        .filter_map(|(id, &m)| {
            let z = observe(truth, m).0;
            (z.range < 30.0 && z.bearing.abs() < 1.5).then_some((id as u64, z))
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn covariances_stay_symmetric_and_positive(
        seed in any::<u64>(),
        two in any::<bool>(),
        steers in proptest::collection::vec(-0.3f64..0.3, 5..40),
        landmarks in proptest::collection::vec((5.0f64..60.0, -20.0f64..20.0), 1..8),
    ) {
        let landmarks: Vec<[f64; 2]> = landmarks.into_iter().map(|(x, y)| [x, y]).collect();
        let options = Options {
            version: if two { Version::Two } else { Version::One },
            particles: 30,
            seed,
            ..Options::default()
        };
        let model = FrontSteered::default();
        let mut slam = FastSlam::new(model, START, options).unwrap();
        let mut truth = START;
        for steer in steers {
            let control = SpeedSteer { speed: 3.0, steer };
            for _ in 0..8 {
                truth = model.step(&truth, &control, 0.025).pose;
                slam.predict(&control, 0.025).unwrap();
            }
            slam.observe_known(&visible(&truth, &landmarks)).unwrap();
            let p = slam.pose_covariance();
            prop_assert!((p - p.transpose()).abs().max() <= 1e-12 * p.abs().max().max(1e-300));
            let min = p.symmetric_eigen().eigenvalues.min();
            prop_assert!(min >= -1e-12 * p.abs().max(), "smallest eigenvalue {}", min);
            for (id, _) in slam.landmarks() {
                let c = slam.landmark_covariance(id).unwrap();
                prop_assert!(c.cholesky().is_some(), "landmark {}: {}", id, c);
            }
            let n_eff = slam.effective_sample_size();
            prop_assert!((1.0 - 1e-9..=30.0 + 1e-9).contains(&n_eff), "{}", n_eff);
        }
    }
}

/// A short straight drive past three well-separated landmarks, exact observations: each
/// particle's own nearest neighbour pairs every re-sighting, so the map holds three landmarks.
#[test]
fn per_particle_association_maps_each_landmark_once() {
    let landmarks = [[20.0, 5.0], [30.0, -6.0], [45.0, 2.0]];
    for version in [Version::One, Version::Two] {
        let options = Options {
            version,
            particles: 50,
            ..Options::default()
        };
        let model = FrontSteered::default();
        let mut slam = FastSlam::new(model, START, options).unwrap();
        let mut truth = START;
        let control = SpeedSteer {
            speed: 3.0,
            steer: 0.0,
        };
        for _ in 0..40 {
            for _ in 0..8 {
                truth = model.step(&truth, &control, 0.025).pose;
                slam.predict(&control, 0.025).unwrap();
            }
            let zs: Vec<Observation> = visible(&truth, &landmarks)
                .into_iter()
                .map(|o| o.1)
                .collect();
            slam.observe(&zs, &Gates::default()).unwrap();
        }
        assert_eq!(slam.landmarks().count(), 3, "{version:?}");
    }
}
