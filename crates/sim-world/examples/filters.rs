//! Every filter on Bailey's webmap in one Monte-Carlo table (docs/SLAM.md, "All filters"): the
//! EKF (textbook and consistent), the UKF, FastSLAM 1.0 and 2.0 with 100 and 1000 particles.
//! Per row: runs with duplicates, runs lost (final error > 5 m), final pose error and one-to-one
//! landmark RMS (median and max), the pose ANEES of those runs against the χ² band every 25th
//! observation step, and the time of one run (seed 1, one thread, best of three).
//!
//! `cargo run --release -p sim-world --example filters -- fixtures/bailey-webmap [FIRST LAST]...`
//! (seed ranges; default `1 20 1000 1199`)
//!
//! With `--targets` instead of seed ranges: issue 22's loop-closure target for the consistent
//! EKF with JCBB. The assumed-noise scale and the new-landmark gate swept on tuning seeds
//! 3000–3399, then the true noise and the chosen ×2 (Bailey's `SWITCH_INFLATE_NOISE`) on the
//! report seeds 61–260, 1000–1199 and 2000–2199, each failing run listed and explained (which
//! landmark it mapped twice, seen from how far, with what pose error).

use sim_world::{
    Association, Config, Filter, MonteCarlo, RunResult, World, chi2_band, monte_carlo, run,
};
use std::time::Instant;

/// The rows: a name, the configuration and the association.
fn rows() -> Vec<(&'static str, Config, Association)> {
    let ukf = Config {
        filter: Filter::Ukf,
        ..Config::default()
    };
    let ukf_point = Config {
        new_landmark_as_point: true,
        ..ukf
    };
    let particles = |filter| Config {
        filter,
        ..Config::default()
    };
    vec![
        (
            "EKF textbook",
            Config::default(),
            Association::NearestNeighbour,
        ),
        ("EKF textbook", Config::default(), Association::Jcbb),
        (
            "EKF consistent",
            Config::consistent(),
            Association::NearestNeighbour,
        ),
        ("EKF consistent", Config::consistent(), Association::Jcbb),
        (
            "EKF consistent, assumed noise ×2",
            Config {
                assumed_noise_scale: 2.0,
                ..Config::consistent()
            },
            Association::Jcbb,
        ),
        ("EKF textbook", Config::default(), Association::Known),
        ("UKF", ukf, Association::Known),
        ("UKF", ukf, Association::NearestNeighbour),
        ("UKF", ukf, Association::Jcbb),
        (
            "UKF, point-form new-landmark test",
            ukf_point,
            Association::Jcbb,
        ),
        (
            "FastSLAM 1.0, 100 particles",
            particles(Filter::FastSlam1 { particles: 100 }),
            Association::NearestNeighbour,
        ),
        (
            "FastSLAM 2.0, 100 particles",
            particles(Filter::FastSlam2 { particles: 100 }),
            Association::NearestNeighbour,
        ),
        (
            "FastSLAM 2.0, 100 particles",
            particles(Filter::FastSlam2 { particles: 100 }),
            Association::Known,
        ),
        (
            "FastSLAM 1.0, 1000 particles",
            particles(Filter::FastSlam1 { particles: 1000 }),
            Association::NearestNeighbour,
        ),
        (
            "FastSLAM 2.0, 1000 particles",
            particles(Filter::FastSlam2 { particles: 1000 }),
            Association::NearestNeighbour,
        ),
    ]
}

/// `tested steps inside the band of tested, largest ANEES`, every 25th observation step up to
/// the shortest run.
fn anees(mc: &MonteCarlo) -> String {
    let (lo, hi) = chi2_band(3, mc.runs.len());
    let shortest = mc.runs.iter().map(|r| r.log.len()).min().unwrap_or(0);
    let values: Vec<f64> = (25..shortest)
        .step_by(25)
        .filter_map(|k| mc.mean_nees(k).map(|(m, _)| m))
        .collect();
    let inside = values.iter().filter(|v| (lo..=hi).contains(*v)).count();
    let max = values.iter().copied().fold(0.0, f64::max);
    // A collapsed particle cloud has a near-singular covariance: print such NEES compactly.
    let max = if max < 1e4 {
        format!("{max:.1}")
    } else {
        format!("{max:.1e}")
    };
    format!("{inside} of {} (max {max})", values.len())
}

/// The runs that map a duplicate, miss a landmark or end more than 5 m off, with their seeds.
fn failing<'a>(mc: &'a MonteCarlo, seeds: &'a [u64]) -> impl Iterator<Item = (&'a RunResult, u64)> {
    mc.runs
        .iter()
        .zip(seeds.iter().copied())
        .filter(|(r, _)| r.mapped != r.seen || r.final_pose_error > 5.0)
}

/// `duplicates | missing | lost | final pose error | failing runs` of the consistent EKF with
/// JCBB, and the runs.
fn target_row(
    world: &World,
    config: &Config,
    seeds: &[u64],
) -> Result<(String, MonteCarlo), sim_world::WorldError> {
    let mc = monte_carlo(world, config, Association::Jcbb, seeds)?;
    let listed: Vec<String> = failing(&mc, seeds)
        .map(|(r, s)| {
            format!(
                "{s} ({} of {}, {:.1} m)",
                r.mapped, r.seen, r.final_pose_error
            )
        })
        .collect();
    let row = format!(
        "{} | {} | {} | {} | {}",
        mc.runs_with_duplicates(),
        mc.runs_missing_landmarks(),
        mc.runs_lost(5.0),
        mc.final_pose_error(),
        listed.join(", ")
    );
    Ok((row, mc))
}

/// Why a run failed: each later copy of a true landmark (the estimates nearest to it, in the
/// order the filter started them) with the observation that started it, the true range from
/// the vehicle then, and the pose error then; or, with no copy, the peak pose error.
fn explain(world: &World, run: &RunResult) -> String {
    let started: Vec<usize> = run
        .log
        .iter()
        .enumerate()
        .flat_map(|(k, s)| std::iter::repeat_n(k, s.new_landmarks))
        .collect();
    let distance = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
    let error = |k: usize| {
        let s = &run.log[k];
        distance([s.truth[0], s.truth[1]], [s.estimate[0], s.estimate[1]])
    };
    let mut copies: Vec<Vec<usize>> = vec![Vec::new(); world.landmarks.len()];
    for (i, (m, _)) in run.landmarks.iter().enumerate() {
        let nearest = (0..world.landmarks.len()).min_by(|&a, &b| {
            distance(*m, world.landmarks[a]).total_cmp(&distance(*m, world.landmarks[b]))
        });
        if let Some(j) = nearest {
            copies[j].push(i);
        }
    }
    let twins: Vec<String> = copies
        .iter()
        .enumerate()
        .flat_map(|(j, c)| c.iter().skip(1).map(move |&i| (j, i)))
        .filter_map(|(j, i)| {
            let k = *started.get(i)?;
            let truth = run.log[k].truth;
            Some(format!(
                "({:.1}, {:.1}) again at observation {}, from {:.1} m, pose error {:.1} m",
                world.landmarks[j][0],
                world.landmarks[j][1],
                k + 1,
                distance([truth[0], truth[1]], world.landmarks[j]),
                error(k)
            ))
        })
        .collect();
    if twins.is_empty() {
        let peak = (0..run.log.len()).map(error).fold(0.0, f64::max);
        format!("no copy; peak pose error {peak:.1} m")
    } else {
        twins.join("; ")
    }
}

fn targets(world: &World) -> Result<(), Box<dyn std::error::Error>> {
    let tuning: Vec<u64> = (3000..3400).collect();
    println!(
        "tuning seeds 3000–3399, consistent EKF, JCBB\n| assumed noise | new-landmark gate | duplicates | missing | lost | final pose error median (max) | failing runs |\n|---|---|---|---|---|---|---|"
    );
    let sweep = [1.0, 1.25, 1.5, 1.75, 2.0, 2.5]
        .map(|scale| (scale, 25.0))
        .into_iter()
        .chain([50.0, 100.0, 200.0, 400.0].map(|gate| (1.0, gate)));
    for (scale, gate) in sweep {
        let c = Config {
            assumed_noise_scale: scale,
            new_landmark_gate: gate,
            ..Config::consistent()
        };
        println!(
            "| ×{scale} | {gate} | {} |",
            target_row(world, &c, &tuning)?.0
        );
    }
    println!(
        "\nreport seeds, consistent EKF, JCBB\n| seeds | assumed noise | duplicates | missing | lost | final pose error median (max) | failing runs |\n|---|---|---|---|---|---|---|"
    );
    let mut explained = Vec::new();
    for (first, last) in [(61u64, 260u64), (1000, 1199), (2000, 2199)] {
        let seeds: Vec<u64> = (first..=last).collect();
        for scale in [1.0, 2.0] {
            let c = Config {
                assumed_noise_scale: scale,
                ..Config::consistent()
            };
            let (row, mc) = target_row(world, &c, &seeds)?;
            println!("| {first}–{last} | ×{scale} | {row} |");
            explained.extend(failing(&mc, &seeds).map(|(r, s)| (scale, s, explain(world, r))));
        }
    }
    println!("\nfailing report runs\n| assumed noise | seed | what went wrong |\n|---|---|---|");
    for (scale, seed, why) in explained {
        println!("| ×{scale} | {seed} | {why} |");
    }
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let dir = args
        .first()
        .cloned()
        .unwrap_or_else(|| "fixtures/bailey-webmap".into());
    let world = World::from_csv_dir(std::path::Path::new(&dir))?;
    if args.get(1).map(String::as_str) == Some("--targets") {
        return targets(&world);
    }
    let bounds: Vec<u64> = if args.len() > 1 {
        args[1..]
            .iter()
            .map(|a| a.parse())
            .collect::<Result<_, _>>()?
    } else {
        vec![1, 20, 1000, 1199]
    };
    for range in bounds.chunks(2) {
        let &[first, last] = range else {
            return Err("seed ranges come in pairs: FIRST LAST".into());
        };
        let seeds: Vec<u64> = (first..=last).collect();
        println!(
            "\nseeds {first}–{last} ({} runs, 2 loops)\n| filter | association | duplicates | lost | final pose error median (max) | landmark RMS median (max) | pose ANEES steps in the 95 % band | time per run |\n|---|---|---|---|---|---|---|---|",
            seeds.len()
        );
        for (name, config, association) in rows() {
            let time = (0..3)
                .map(|_| {
                    let t = Instant::now();
                    run(&world, &config, association, 1).map(|_| t.elapsed().as_secs_f64())
                })
                .collect::<Result<Vec<_>, _>>()?
                .into_iter()
                .fold(f64::INFINITY, f64::min);
            let mc = monte_carlo(&world, &config, association, &seeds)?;
            let n = mc.runs.len();
            println!(
                "| {name} | {association:?} | {} of {n} | {} | {} | {} | {} | {time:.3} s |",
                mc.runs_with_duplicates(),
                mc.runs_lost(5.0),
                mc.final_pose_error(),
                mc.landmark_rms(),
                anees(&mc),
            );
        }
    }
    Ok(())
}
