//! Bailey's webmap (fixtures/bailey-webmap): determinism, seeded snapshots, association
//! robustness and consistency. Figures and their discussion: docs/SLAM.md.

use sim_world::{Association, Config, World, chi2_band, monte_carlo, run};
use std::fmt::Write;

fn webmap() -> World {
    World::from_csv_dir(&test_fixtures::path("bailey-webmap")).unwrap()
}

#[test]
fn the_webmap_fixture_is_bailey_s() {
    let w = webmap();
    assert_eq!((w.landmarks.len(), w.waypoints.len()), (35, 17));
}

#[test]
fn same_seed_same_run_and_thread_count_does_not_matter() {
    let (w, c) = (
        webmap(),
        Config {
            loops: 1,
            ..Config::default()
        },
    );
    let a = run(&w, &c, Association::NearestNeighbour, 11).unwrap();
    let b = run(&w, &c, Association::NearestNeighbour, 11).unwrap();
    assert_eq!(a, b);
    assert_ne!(a, run(&w, &c, Association::NearestNeighbour, 12).unwrap());
    let seeds: Vec<u64> = (1..=6).collect();
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let m1 = one.install(|| monte_carlo(&w, &c, Association::Known, &seeds).unwrap());
    let m2 = two.install(|| monte_carlo(&w, &c, Association::Known, &seeds).unwrap());
    assert_eq!(m1, m2);
}

#[test]
fn seeded_two_loop_runs() {
    let w = webmap();
    let mut s = String::new();
    for (filter, c) in [
        ("textbook", Config::default()),
        ("consistent", Config::consistent()),
    ] {
        for association in [
            Association::Known,
            Association::NearestNeighbour,
            Association::Jcbb,
        ] {
            let r = run(&w, &c, association, 1).unwrap();
            writeln!(s, "{filter} {association:?}: {} observation steps, {} landmarks mapped of {} seen, final pose error {:.3} m, landmark RMS {:.3} m", r.log.len(), r.mapped, r.seen, r.final_pose_error, r.landmark_rms).unwrap();
        }
    }
    insta::assert_snapshot!("webmap_seed_1", s);
}

#[test]
fn association_robustness_over_20_seeds() {
    let w = webmap();
    let seeds: Vec<u64> = (1..=20).collect();
    let mut s = String::from(
        "| filter | association | assumed noise | runs with duplicates | runs missing landmarks | final pose error median (max) | landmark RMS median (max) | nearest-true RMS median (max) |\n|---|---|---|---|---|---|---|---|\n",
    );
    for (filter, base) in [
        ("textbook", Config::default()),
        ("consistent", Config::consistent()),
    ] {
        for (association, scale) in [
            (Association::NearestNeighbour, 1.0),
            (Association::Jcbb, 1.0),
            (Association::Jcbb, 2.0),
        ] {
            let c = Config {
                assumed_noise_scale: scale,
                ..base
            };
            let mc = monte_carlo(&w, &c, association, &seeds).unwrap();
            let (dup, missing) = (mc.runs_with_duplicates(), mc.runs_missing_landmarks());
            if filter == "consistent" && association == Association::Jcbb {
                // The demand: JCBB closes the loop without duplicates in every run.
                assert_eq!((dup, missing), (0, 0), "×{scale}");
                assert_eq!(mc.runs_lost(5.0), 0, "×{scale}: no run is lost");
            }
            writeln!(
                s,
                "| {filter} | {association:?} | ×{scale} | {dup} of 20 | {missing} of 20 | {} | {} | {} |",
                mc.final_pose_error(),
                mc.landmark_rms(),
                mc.landmark_rms_nearest()
            )
            .unwrap();
        }
    }
    insta::assert_snapshot!("webmap_association_20_seeds", s);
}

/// Over 50 known-association runs of one loop of `filter`, the pose ANEES lies in the 95 %
/// band every 25 observation steps up to `horizon` (the end of the shortest run when `None`),
/// and the mean NIS in its band.
fn assert_consistent(filter: Config, horizon: Option<usize>) {
    let (w, c) = (webmap(), Config { loops: 1, ..filter });
    let seeds: Vec<u64> = (1..=50).collect();
    let mc = monte_carlo(&w, &c, Association::Known, &seeds).unwrap();
    let (lo, hi) = chi2_band(3, 50);
    assert!(
        (lo - 2.360).abs() < 0.01 && (hi - 3.716).abs() < 0.01,
        "band [{lo}, {hi}]"
    );
    let shortest = mc.runs.iter().map(|r| r.log.len()).min().unwrap();
    assert!(shortest > 1000, "a lap has {shortest} observation steps");
    for k in (25..=horizon.unwrap_or(shortest)).step_by(25) {
        let (m, n) = mc.mean_nees(k).unwrap();
        assert_eq!(n, 50);
        assert!(
            (lo..=hi).contains(&m),
            "ANEES {m:.3} after {k} observations"
        );
    }
    let (nis, count) = mc.mean_nis(usize::MAX);
    let (nlo, nhi) = chi2_band(2, 50);
    assert!((nlo - 1.484).abs() < 0.01 && (nhi - 2.591).abs() < 0.01);
    assert!(
        (nlo..=nhi).contains(&nis) && count > 10_000,
        "NIS {nis} over {count}"
    );
}

/// The textbook filter is consistent for the first 500 observation steps; later it becomes
/// optimistic (docs/SLAM.md shows the whole curve).
#[test]
fn consistent_over_the_documented_horizon() {
    assert_consistent(Config::default(), Some(500));
}

/// With first-estimates Jacobians and the second-order terms, the pose ANEES stays in the
/// band over the whole lap.
#[test]
fn the_consistent_filter_stays_in_the_band_over_the_whole_lap() {
    assert_consistent(Config::consistent(), None);
}

#[test]
fn the_paper_scenario_maps_every_landmark() {
    for set in &sim_world::paper::PAPER_SETS {
        let r = run(
            &set.world(),
            &Config::default(),
            Association::NearestNeighbour,
            1,
        )
        .unwrap();
        assert_eq!(
            r.seen,
            set.truth.len(),
            "{}: the loop passes every landmark",
            set.method
        );
        assert_eq!(r.mapped, set.truth.len(), "{}: no duplicates", set.method);
        // The error itself is reported by `xtask reproduce-paper` (seed 1 and 50 seeds), not
        // asserted: it is dominated by the vehicle's drift before each first sighting.
        assert!(r.landmark_rms.is_finite() && r.landmark_rms > 0.0);
    }
    assert!((sim_world::paper::PAPER_SETS[0].paper_rms() - 0.15).abs() < 0.01);
    assert!((sim_world::paper::PAPER_SETS[1].paper_rms() - 1.54).abs() < 0.01);
}

#[test]
fn logs_and_pictures() {
    let (w, c) = (
        webmap(),
        Config {
            loops: 1,
            ..Config::default()
        },
    );
    let r = run(&w, &c, Association::Known, 3).unwrap();
    let mut csv = Vec::new();
    r.write_log_csv(&mut csv).unwrap();
    let text = String::from_utf8(csv).unwrap();
    assert!(text.starts_with("time,true_x,true_y,true_phi,est_x,est_y,est_phi,p_xx,"));
    assert_eq!(text.lines().count(), r.log.len() + 1);
    let svg = sim_world::plot::trajectory_svg(&w, &r);
    assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
    assert_eq!(svg.matches("<ellipse").count(), r.mapped);
    assert_eq!(svg.matches("<polyline").count(), 2);
    let mc = monte_carlo(&w, &c, Association::Known, &[1, 2]).unwrap();
    let anees = sim_world::plot::anees_svg(&mc, chi2_band(3, 2));
    assert_eq!(anees.matches("<line").count(), 2, "the two band edges");
}
