//! Bailey's webmap: association robustness over seeds 1–20 and held-out seeds 21–60, the
//! first-lap drift, and consistency over 50 runs (the figures of docs/SLAM.md).
//!
//! `cargo run --release -p sim-world --example webmap -- fixtures/bailey-webmap [OUT_DIR]`
//! (pictures and a CSV log go to OUT_DIR, default `target/sim-world`)

use sim_world::plot::{anees_svg, trajectory_svg};
use sim_world::{Association, Config, World, chi2_band, monte_carlo, run};
use std::time::Instant;

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "fixtures/bailey-webmap".into());
    let world = World::from_csv_dir(std::path::Path::new(&dir))?;
    let config = Config::default();
    let t = Instant::now();
    let one = run(&world, &config, Association::NearestNeighbour, 1)?;
    println!(
        "one run (nearest neighbour, seed 1): {:.3} s, {} steps observed, {} mapped of {} seen, final pose error {:.3} m, landmark RMS {:.3} m",
        t.elapsed().as_secs_f64(),
        one.log.len(),
        one.mapped,
        one.seen,
        one.final_pose_error,
        one.landmark_rms
    );
    let out = std::path::PathBuf::from(
        std::env::args()
            .nth(2)
            .unwrap_or_else(|| "target/sim-world".into()),
    );
    std::fs::create_dir_all(&out)?;
    std::fs::write(
        out.join("webmap_nn_seed1.svg"),
        trajectory_svg(&world, &one),
    )?;
    one.write_log_csv(std::fs::File::create(out.join("webmap_nn_seed1.csv"))?)?;
    let jcbb = run(&world, &config, Association::Jcbb, 2)?;
    std::fs::write(
        out.join("webmap_jcbb_seed2.svg"),
        trajectory_svg(&world, &jcbb),
    )?;
    // docs/SLAM.md's association tables: seeds 1–20 (the test's snapshot) and held out 21–60.
    let configs = [
        (Association::NearestNeighbour, 1.0),
        (Association::Jcbb, 1.0),
        (Association::Jcbb, 2.0),
        (Association::CautiousJcbb, 2.0),
        (Association::Known, 1.0),
    ];
    for seeds in [(1..=20).collect::<Vec<u64>>(), (21..=60).collect()] {
        let n = seeds.len();
        println!(
            "\nseeds {}–{}\n| association | assumed noise | duplicates | missing landmarks | final pose error median (max) | landmark RMS median (max) | lost (final error > 5 m) |\n|---|---|---|---|---|---|---|",
            seeds[0],
            seeds[n - 1]
        );
        for (association, scale) in configs {
            let t = Instant::now();
            let c = Config {
                assumed_noise_scale: scale,
                ..config
            };
            let mc = monte_carlo(&world, &c, association, &seeds)?;
            let fe: Vec<f64> = mc.runs.iter().map(|r| r.final_pose_error).collect();
            let lr: Vec<f64> = mc.runs.iter().map(|r| r.landmark_rms).collect();
            let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
            let lost = fe.iter().filter(|&&e| e > 5.0).count();
            println!(
                "| {association:?} | ×{scale} | {} of {n} | {} of {n} | {:.2} m ({:.2} m) | {:.2} m ({:.2} m) | {lost} | ({:.1} s)",
                mc.runs_with_duplicates(),
                mc.runs_missing_landmarks(),
                median(fe.clone()),
                max(&fe),
                median(lr.clone()),
                max(&lr),
                t.elapsed().as_secs_f64()
            );
        }
    }
    // The drift before any loop closure, with the association known.
    let first_lap = Config { loops: 1, ..config };
    let seeds: Vec<u64> = (1..=20).collect();
    let mc = monte_carlo(&world, &first_lap, Association::Known, &seeds)?;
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
    let max = peak.iter().copied().fold(0.0, f64::max);
    println!(
        "\nknown association, one loop, seeds 1–20: peak position error median {:.2} m, max {max:.2} m",
        median(peak)
    );
    let one_loop = Config { loops: 1, ..config };
    let seeds: Vec<u64> = (1..=50).collect();
    let mc = monte_carlo(&world, &one_loop, Association::Known, &seeds)?;
    let (lo, hi) = chi2_band(3, 50);
    println!("\nknown association, 50 runs, one loop: pose ANEES (band [{lo:.3}, {hi:.3}])");
    for k in [25, 50, 100, 150, 200, 250, 300, 400, 500, 600, 700, 750] {
        if let Some((m, n)) = mc.mean_nees(k) {
            println!(
                "  after {k:>3} observations: {m:.3} ({n} runs){}",
                if (lo..=hi).contains(&m) {
                    ""
                } else {
                    "  outside"
                }
            );
        }
    }
    std::fs::write(out.join("webmap_anees_50.svg"), anees_svg(&mc, (lo, hi)))?;
    println!("pictures and the seed-1 log in {}", out.display());
    let (nis, count) = mc.mean_nis(usize::MAX);
    let (nlo, nhi) = chi2_band(2, 50);
    println!(
        "mean NIS over {count} observations: {nis:.3} (50-run band for 2 dof [{nlo:.3}, {nhi:.3}])"
    );
    Ok(())
}
