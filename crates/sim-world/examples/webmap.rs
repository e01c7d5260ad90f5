//! Bailey's webmap: association robustness over seeds 1–20 and held-out seeds 21–260, which
//! filter choice does what, the first-lap drift, and consistency over 50 runs, for the textbook
//! EKF and the consistent one (the figures of docs/SLAM.md).
//!
//! `cargo run --release -p sim-world --example webmap -- fixtures/bailey-webmap [OUT_DIR]`
//! (pictures and a CSV log go to OUT_DIR, default `target/sim-world`)

use sim_world::plot::{anees_svg, trajectory_svg};
use sim_world::{Association, Config, MedianMax, MonteCarlo, World, chi2_band, monte_carlo, run};
use std::time::Instant;

/// `| duplicates | missing | final pose error median (max) | landmark RMS median (max) |
/// nearest-true RMS median (max) | lost |`
fn row(mc: &MonteCarlo) -> String {
    let n = mc.runs.len();
    format!(
        "{} of {n} | {} of {n} | {} | {} | {} | {}",
        mc.runs_with_duplicates(),
        mc.runs_missing_landmarks(),
        mc.final_pose_error(),
        mc.landmark_rms(),
        mc.landmark_rms_nearest(),
        mc.runs_lost(5.0),
    )
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "fixtures/bailey-webmap".into());
    let world = World::from_csv_dir(std::path::Path::new(&dir))?;
    let out = std::path::PathBuf::from(
        std::env::args()
            .nth(2)
            .unwrap_or_else(|| "target/sim-world".into()),
    );
    std::fs::create_dir_all(&out)?;
    let filters = [
        ("textbook", Config::default()),
        ("consistent", Config::consistent()),
    ];
    for (name, config) in filters {
        let association = if name == "textbook" {
            Association::NearestNeighbour
        } else {
            Association::Jcbb
        };
        let t = Instant::now();
        let one = run(&world, &config, association, 1)?;
        println!(
            "one run ({name}, {association:?}, seed 1): {:.3} s, {} steps observed, {} mapped of {} seen, final pose error {:.3} m, landmark RMS {:.3} m",
            t.elapsed().as_secs_f64(),
            one.log.len(),
            one.mapped,
            one.seen,
            one.final_pose_error,
            one.landmark_rms
        );
        let stem = format!("webmap_{name}_{association:?}_seed1").to_lowercase();
        std::fs::write(
            out.join(format!("{stem}.svg")),
            trajectory_svg(&world, &one),
        )?;
        one.write_log_csv(std::fs::File::create(out.join(format!("{stem}.csv")))?)?;
    }
    // docs/SLAM.md's association tables: seeds 1–20 (the test's snapshot) and held out.
    let rows = [
        (Association::NearestNeighbour, 1.0),
        (Association::Jcbb, 1.0),
        (Association::Jcbb, 2.0),
        (Association::Known, 1.0),
    ];
    for seeds in [
        (1..=20).collect::<Vec<u64>>(),
        (21..=60).collect(),
        (61..=260).collect(),
    ] {
        println!(
            "\nseeds {}–{}\n| filter | association | assumed noise | duplicates | missing landmarks | final pose error median (max) | landmark RMS median (max) | nearest-true RMS median (max) | lost (final error > 5 m) |\n|---|---|---|---|---|---|---|---|---|",
            seeds[0],
            seeds[seeds.len() - 1]
        );
        for (name, base) in filters {
            for (association, scale) in rows {
                let t = Instant::now();
                let c = Config {
                    assumed_noise_scale: scale,
                    ..base
                };
                let mc = monte_carlo(&world, &c, association, &seeds)?;
                println!(
                    "| {name} | {association:?} | ×{scale} | {} | ({:.1} s)",
                    row(&mc),
                    t.elapsed().as_secs_f64()
                );
            }
        }
    }
    // Which choice does what: JCBB, true noise, the 200 held-out seeds.
    let seeds: Vec<u64> = (61..=260).collect();
    println!(
        "\nJCBB ×1, seeds 61–260, by filter choice\n| first-estimates Jacobians | second-order terms | new-landmark test as a point too | duplicates | missing landmarks | final pose error median (max) | landmark RMS median (max) | nearest-true RMS median (max) | lost |\n|---|---|---|---|---|---|---|---|---|"
    );
    for choice in 0..8u8 {
        let c = Config {
            first_estimate_jacobians: choice & 1 != 0,
            second_order: choice & 2 != 0,
            new_landmark_as_point: choice & 4 != 0,
            ..Config::default()
        };
        let mc = monte_carlo(&world, &c, Association::Jcbb, &seeds)?;
        let yes = |b: bool| if b { "yes" } else { "no" };
        println!(
            "| {} | {} | {} | {} |",
            yes(c.first_estimate_jacobians),
            yes(c.second_order),
            yes(c.new_landmark_as_point),
            row(&mc)
        );
    }
    for (name, config) in filters {
        // The drift before any loop closure, with the association known.
        let one_loop = Config { loops: 1, ..config };
        let seeds: Vec<u64> = (1..=20).collect();
        let mc = monte_carlo(&world, &one_loop, Association::Known, &seeds)?;
        let peak: Vec<f64> = mc
            .runs
            .iter()
            .map(|r| {
                r.log
                    .iter()
                    .map(|s| (s.truth[0] - s.estimate[0]).hypot(s.truth[1] - s.estimate[1]))
                    .fold(0.0, f64::max)
            })
            .collect();
        println!(
            "\n{name}: known association, one loop, seeds 1–20: peak position error, median (max): {}",
            MedianMax::of(peak)
        );
        let seeds: Vec<u64> = (1..=50).collect();
        let mc = monte_carlo(&world, &one_loop, Association::Known, &seeds)?;
        let (lo, hi) = chi2_band(3, 50);
        println!(
            "{name}: known association, 50 runs, one loop: pose ANEES (band [{lo:.3}, {hi:.3}])"
        );
        let shortest = mc.runs.iter().map(|r| r.log.len()).min().unwrap_or(0);
        // "After k observations" is log entry k − 1, as Bailey's NEES(k) is his k-th.
        for k in [
            25, 50, 100, 150, 200, 250, 300, 400, 500, 600, 700, 750, 800, 900, 1000,
        ] {
            if let Some((m, n)) = mc.mean_nees(k - 1) {
                println!(
                    "  after {k:>4} observations: {m:.3} ({n} runs){}",
                    if (lo..=hi).contains(&m) {
                        ""
                    } else {
                        "  outside"
                    }
                );
            }
        }
        let last = (25..=shortest).step_by(25).last().unwrap_or(0);
        if let Some((m, n)) = mc.mean_nees(last - 1) {
            println!("  after {last:>4} observations (the lap's end): {m:.3} ({n} runs)");
        }
        // Bailey's simulator observes every 0.225 s (docs/SLAM.md): his k-th observation is at
        // the time of our (9k/8)-th.
        for (k, bailey) in [(100usize, 2.10), (250, 2.77), (500, 4.54), (750, 7.12)] {
            let ours = (k * 9).div_ceil(8);
            if let Some((m, _)) = mc.mean_nees(ours - 1) {
                println!(
                    "  at Bailey's observation {k} ({:.1} s): ours after {ours} observations {m:.3}, Bailey {bailey}",
                    0.225 * k as f64
                );
            }
        }
        std::fs::write(
            out.join(format!("webmap_{name}_anees_50.svg")),
            anees_svg(&mc, (lo, hi)),
        )?;
        let (nis, count) = mc.mean_nis(usize::MAX);
        let (nlo, nhi) = chi2_band(2, 50);
        println!(
            "  mean NIS over {count} observations: {nis:.3} (50-run band for 2 dof [{nlo:.3}, {nhi:.3}])"
        );
    }
    println!("\npictures and the seed-1 logs in {}", out.display());
    Ok(())
}
