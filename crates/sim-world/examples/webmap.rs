//! Bailey's webmap: association robustness over 20 seeds and consistency over 50 runs.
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
    let seeds: Vec<u64> = (1..=20).collect();
    println!(
        "\n| association | runs with duplicates | final pose error median (max) | landmark RMS median (max) |\n|---|---|---|---|"
    );
    for association in [Association::NearestNeighbour, Association::Jcbb] {
        let t = Instant::now();
        let mc = monte_carlo(&world, &config, association, &seeds)?;
        let dup = mc.runs.iter().filter(|r| r.mapped > r.seen).count();
        let fe: Vec<f64> = mc.runs.iter().map(|r| r.final_pose_error).collect();
        let lr: Vec<f64> = mc.runs.iter().map(|r| r.landmark_rms).collect();
        let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
        println!(
            "| {association:?} | {dup} of 20 | {:.2} m ({:.2} m) | {:.2} m ({:.2} m) | ({:.1} s)",
            median(fe.clone()),
            max(&fe),
            median(lr.clone()),
            max(&lr),
            t.elapsed().as_secs_f64()
        );
    }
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
