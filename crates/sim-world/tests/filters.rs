//! The UKF and FastSLAM on Bailey's webmap beside the EKF: agreement where the models are
//! nearly linear, early consistency of the particle filters, reproducibility, and the
//! combinations no filter implements. The Monte-Carlo table: docs/SLAM.md, "All filters".

use sim_world::{Association, Config, Filter, World, WorldError, chi2_band, monte_carlo, run};

fn webmap() -> World {
    World::from_csv_dir(&test_fixtures::path("bailey-webmap")).unwrap()
}

fn one_loop(filter: Filter) -> Config {
    Config {
        loops: 1,
        filter,
        ..Config::default()
    }
}

/// Over the first 50 observation steps (10 s) the UKF and the EKF see nearly linear models: the
/// two estimates stay within 5 cm (measured: at most 1.3 cm, the unscented mean's shortening of
/// each noisy step), and their position variances within 1 %.
#[test]
fn the_ukf_agrees_with_the_ekf_while_the_models_are_nearly_linear() {
    let w = webmap();
    for seed in 1..=5 {
        let ekf = run(&w, &one_loop(Filter::Ekf), Association::Known, seed).unwrap();
        let ukf = run(&w, &one_loop(Filter::Ukf), Association::Known, seed).unwrap();
        for (e, u) in ekf.log.iter().zip(&ukf.log).take(50) {
            let apart = (e.estimate[0] - u.estimate[0]).hypot(e.estimate[1] - u.estimate[1]);
            assert!(apart < 0.05, "seed {seed} at {} s: {apart} m", e.time);
            let ratio = u.pose_covariance[0] / e.pose_covariance[0];
            assert!(
                (ratio - 1.0).abs() < 0.01,
                "seed {seed} at {} s: {ratio}",
                e.time
            );
        }
        assert_eq!(ukf.mapped, ukf.seen);
    }
}

/// With known ids both FastSLAMs map every landmark they see, and their pose ANEES over ten
/// runs is inside the χ² band at the 25th observation step (measured: 3.14 for 1.0, 2.11 for
/// 2.0, band [1.68, 4.70]). Later they grow optimistic, as particle filters without enough
/// particles do (docs/SLAM.md).
#[test]
fn both_fastslams_start_consistent() {
    let w = webmap();
    let seeds: Vec<u64> = (1..=10).collect();
    let (lo, hi) = chi2_band(3, seeds.len());
    for filter in [
        Filter::FastSlam1 { particles: 50 },
        Filter::FastSlam2 { particles: 50 },
    ] {
        let mc = monte_carlo(&w, &one_loop(filter), Association::Known, &seeds).unwrap();
        let (anees, runs) = mc.mean_nees(25).unwrap();
        assert_eq!(runs, 10);
        assert!(
            (lo..=hi).contains(&anees),
            "{filter}: {anees} outside [{lo}, {hi}]"
        );
        assert!(mc.runs.iter().all(|r| r.mapped == r.seen), "{filter}");
    }
}

/// A particle filter draws from its own stream: the same seed gives the same run, and the
/// world (truth and observations) is the one every other filter sees at that seed.
#[test]
fn particle_runs_are_reproducible_and_share_the_world() {
    let w = webmap();
    let c = Config {
        loops: 1,
        max_steps: 2000,
        ..one_loop(Filter::FastSlam2 { particles: 20 })
    };
    let a = run(&w, &c, Association::NearestNeighbour, 5).unwrap();
    assert_eq!(a, run(&w, &c, Association::NearestNeighbour, 5).unwrap());
    let ekf = run(
        &w,
        &Config {
            filter: Filter::Ekf,
            ..c
        },
        Association::NearestNeighbour,
        5,
    )
    .unwrap();
    let truths = |r: &sim_world::RunResult| r.log.iter().map(|s| s.truth).collect::<Vec<_>>();
    assert_eq!(truths(&a), truths(&ekf));
}

#[test]
fn combinations_no_filter_implements_are_refused() {
    let w = webmap();
    let jcbb = run(
        &w,
        &one_loop(Filter::FastSlam2 { particles: 10 }),
        Association::Jcbb,
        1,
    );
    assert!(matches!(jcbb, Err(WorldError::Unsupported(_))), "{jcbb:?}");
    let ukf = Config {
        second_order: true,
        ..one_loop(Filter::Ukf)
    };
    assert!(matches!(
        run(&w, &ukf, Association::Known, 1),
        Err(WorldError::Unsupported(_))
    ));
    let none = Config {
        loops: 1,
        ..one_loop(Filter::FastSlam1 { particles: 0 })
    };
    let err = run(&w, &none, Association::Known, 1).unwrap_err();
    assert!(err.to_string().contains("particles"), "{err}");
}
