//! The paper's SLAM tables (spec §10): landmark sets through one seeded AEKF-SLAM loop and 50
//! Monte-Carlo seeds. Bailey's configuration, 2 loops, gated nearest neighbour, our waypoint
//! loop (`sim_world::paper::WAYPOINTS`).
//!
//! Two kinds of set: the paper's own landmark coordinates, and the landmarks our segmentation
//! detected in the synthetic ship, branch and body scenes (the true positives of the counting
//! rule) mapped to metres.
//!
//! DECISION (spec §10, pixel-to-metre mapping): a scene's pixels go to ground metres through its
//! sonar geometry (slant-range corrected), then through one similarity transform per scene
//! (scale, rotation, offset; least squares, Umeyama) that puts the scene's ground-truth part
//! centroids on the paper's "true" coordinates of the improved-Otsu set (ship 1–2, branch,
//! body 1–5; the paper does not say which part is which, so each part goes to the paper point
//! that, over all assignments, gives the smallest residual). The same transform maps both
//! methods' detections, so their landmarks are comparable.

use crate::reproduce::{Input, InputReport};
use crate::table::Table;
use sim_world::paper::{PAPER_SETS, WAYPOINTS};
use sim_world::scene::Scene;
use sim_world::{Association, Config, Filter, MonteCarlo, RunResult, World, monte_carlo};

/// Seeds of the Monte-Carlo summary.
const SEEDS: u64 = 50;

type BoxError = Box<dyn std::error::Error>;

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

fn metres(p: [f64; 2]) -> String {
    format!("({:.2}, {:.2})", p[0], p[1])
}

/// `p ↦ a·p + t` with `a` a complex number (scale and rotation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Similarity {
    a: [f64; 2],
    t: [f64; 2],
}

impl Similarity {
    /// The least-squares similarity taking `from` onto `to` (Umeyama 1991 in complex form); a
    /// pure translation for a single pair.
    pub fn fit(from: &[[f64; 2]], to: &[[f64; 2]]) -> Self {
        let n = from.len() as f64;
        let mean = |v: &[[f64; 2]]| {
            let s = v.iter().fold([0.0, 0.0], |s, p| [s[0] + p[0], s[1] + p[1]]);
            [s[0] / n, s[1] / n]
        };
        let (mf, mt) = (mean(from), mean(to));
        let (mut num, mut den) = ([0.0, 0.0], 0.0);
        for (f, t) in from.iter().zip(to) {
            let (p, q) = ([f[0] - mf[0], f[1] - mf[1]], [t[0] - mt[0], t[1] - mt[1]]);
            // conj(p)·q
            num[0] += p[0] * q[0] + p[1] * q[1];
            num[1] += p[0] * q[1] - p[1] * q[0];
            den += p[0] * p[0] + p[1] * p[1];
        }
        let a = if from.len() < 2 || den == 0.0 {
            [1.0, 0.0]
        } else {
            [num[0] / den, num[1] / den]
        };
        let s = Self { a, t: [0.0, 0.0] };
        let moved = s.apply(mf);
        Self {
            a,
            t: [mt[0] - moved[0], mt[1] - moved[1]],
        }
    }

    /// The image of `p`.
    pub fn apply(&self, p: [f64; 2]) -> [f64; 2] {
        [
            self.a[0] * p[0] - self.a[1] * p[1] + self.t[0],
            self.a[1] * p[0] + self.a[0] * p[1] + self.t[1],
        ]
    }

    /// Its scale factor.
    pub fn scale(&self) -> f64 {
        self.a[0].hypot(self.a[1])
    }
}

/// The similarity and the assignment of `parts` to `targets` (`order[part]` = target) with
/// the smallest RMS residual, over every assignment (at most 5! = 120 here), with that residual.
fn best_fit(parts: &[[f64; 2]], targets: &[[f64; 2]]) -> (Vec<usize>, Similarity, f64) {
    let mut order: Vec<usize> = (0..parts.len()).collect();
    let mut best: Option<(Vec<usize>, Similarity, f64)> = None;
    permute(&mut order, 0, &mut |order| {
        let to: Vec<[f64; 2]> = order.iter().map(|&t| targets[t]).collect();
        let sim = Similarity::fit(parts, &to);
        let residual = (parts
            .iter()
            .zip(&to)
            .map(|(p, t)| distance(sim.apply(*p), *t).powi(2))
            .sum::<f64>()
            / parts.len() as f64)
            .sqrt();
        if best.as_ref().is_none_or(|b| residual < b.2 - 1e-12) {
            best = Some((order.to_vec(), sim, residual));
        }
    });
    best.expect("at least one assignment")
}

/// Calls `visit` with every permutation of `v[k..]` (after the fixed prefix `v[..k]`).
fn permute(v: &mut [usize], k: usize, visit: &mut dyn FnMut(&[usize])) {
    if k + 1 >= v.len() {
        visit(v);
        return;
    }
    for i in k..v.len() {
        v.swap(k, i);
        permute(v, k + 1, visit);
        v.swap(k, i);
    }
}

/// How one scene's ground metres were mapped onto the paper's coordinates.
pub struct SceneFit {
    /// The scene's name.
    pub scene: String,
    /// The transform.
    pub similarity: Similarity,
    /// RMS distance between the mapped part centroids and the paper's points, metres.
    pub residual_m: f64,
}

/// One landmark set for the filter.
pub struct LandmarkSet {
    /// Table id and display name.
    pub id: String,
    /// Which segmentation it came from.
    pub method: String,
    /// Landmark names.
    pub names: Vec<String>,
    /// The landmarks' positions in the simulation, metres.
    pub truth: Vec<[f64; 2]>,
    /// For detected sets: the ground-truth part centroid each landmark was detected on.
    pub part_centroids: Option<Vec<[f64; 2]>>,
    /// For the paper's sets: its estimates.
    pub paper_estimate: Option<Vec<[f64; 2]>>,
}

/// One seeded run and the Monte-Carlo landmark RMS of a set.
pub struct SlamResult {
    /// The set.
    pub set: LandmarkSet,
    /// Seed 1.
    pub run: RunResult,
    /// The world it ran in (for the picture).
    pub world: World,
    /// Over the seeds, with Bailey's textbook filter (seed 1 is `run`).
    pub textbook: Spread,
    /// Over the same seeds, with `Config::consistent()`.
    pub consistent: Spread,
    /// Over the same seeds, with the filters of [`OTHER_FILTERS`].
    pub others: Vec<Spread>,
}

/// The filters beside the EKF in [`filter_table`]: the UKF, and FastSLAM 1.0 and 2.0 with 100
/// particles (Bailey's count), all with per-particle or gated nearest neighbour.
pub const OTHER_FILTERS: [Filter; 3] = [
    Filter::Ukf,
    Filter::FastSlam1 { particles: 100 },
    Filter::FastSlam2 { particles: 100 },
];

/// The landmark RMS error over Monte-Carlo seeds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Spread {
    /// Mean, m.
    pub mean: f64,
    /// Sample standard deviation, m.
    pub std: f64,
    /// Runs that mapped exactly the set's landmarks.
    pub complete: usize,
}

impl Spread {
    fn of(mc: &MonteCarlo, landmarks: usize) -> Self {
        let rms: Vec<f64> = mc.runs.iter().map(|r| r.landmark_rms).collect();
        let mean = rms.iter().sum::<f64>() / rms.len() as f64;
        let std =
            (rms.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (rms.len() - 1) as f64).sqrt();
        let complete = mc.runs.iter().filter(|r| r.mapped == landmarks).count();
        Self {
            mean,
            std,
            complete,
        }
    }
}

impl std::fmt::Display for Spread {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{:.2} ± {:.2} m", self.mean, self.std)
    }
}

/// The paper's two landmark sets, as it gives them.
pub fn paper_sets() -> Vec<LandmarkSet> {
    PAPER_SETS
        .iter()
        .map(|s| LandmarkSet {
            id: format!("slam_paper_{}", s.method.replace(' ', "_")),
            method: s.method.into(),
            names: s.names.iter().map(|n| n.to_string()).collect(),
            truth: s.truth.to_vec(),
            part_centroids: None,
            paper_estimate: Some(s.paper_estimate.to_vec()),
        })
        .collect()
}

/// The landmark sets our improved Otsu and maximum entropy detected in the synthetic scenes
/// (`synthetic` and their `reports`, in the order ship, branch, body), with the per-scene
/// similarity transforms and their fit residual (RMS, metres).
pub fn detected_sets(
    synthetic: &[(Input, Scene)],
    reports: &[InputReport],
) -> Result<(Vec<LandmarkSet>, Vec<SceneFit>), BoxError> {
    let paper = &PAPER_SETS[0].truth;
    let slices = [0..2, 2..3, 3..8];
    let mut transforms = Vec::new();
    let mut sets: Vec<LandmarkSet> = ["improved Otsu", "maximum entropy"]
        .iter()
        .map(|m| LandmarkSet {
            id: format!("slam_detected_{}", m.replace(' ', "_")),
            method: m.to_string(),
            names: Vec::new(),
            truth: Vec::new(),
            part_centroids: Some(Vec::new()),
            paper_estimate: None,
        })
        .collect();
    for (((_, scene), report), slice) in synthetic.iter().zip(reports).zip(slices) {
        let ground = |c: [f64; 2]| {
            scene
                .sonar
                .pixel_to_ground(c[0], c[1])
                .ok_or_else(|| format!("{}: centroid {c:?} is not on the ground", scene.name))
        };
        let parts: Vec<[f64; 2]> = scene
            .parts
            .iter()
            .map(|p| {
                let f = p.footprint.as_ref().ok_or("a part is not imaged")?;
                ground(f.centroid)
            })
            .collect::<Result<_, _>>()?;
        let targets = &paper[slice.clone()];
        if parts.len() != targets.len() {
            return Err(format!(
                "{}: {} parts, the paper has {} landmarks",
                scene.name,
                parts.len(),
                targets.len()
            )
            .into());
        }
        let (order, sim, residual) = best_fit(&parts, targets);
        let paper_name = |part: usize| PAPER_SETS[0].names[slice.start + order[part]];
        transforms.push(SceneFit {
            scene: scene.name.clone(),
            similarity: sim,
            residual_m: residual,
        });
        for (set, (out, classified)) in sets
            .iter_mut()
            .zip(report.algorithm2.iter().zip(&report.classified))
        {
            for k in classified.iter().filter(|k| k.detected) {
                let Some(part) = k.part else { continue };
                let (cx, cy) = out.regions[k.region].centroid();
                set.names
                    .push(format!("{} ({})", paper_name(part), scene.parts[part].name));
                set.truth.push(sim.apply(ground([cx, cy])?));
                if let Some(c) = set.part_centroids.as_mut() {
                    c.push(sim.apply(parts[part]));
                }
            }
        }
    }
    Ok((sets, transforms))
}

/// Runs `set` over 50 seeds (gated nearest neighbour) with the textbook and the consistent
/// filter; seed 1 of the textbook runs is the one of the tables.
pub fn run_set(set: LandmarkSet) -> Result<SlamResult, BoxError> {
    let world = World {
        landmarks: set.truth.clone(),
        waypoints: WAYPOINTS.to_vec(),
    };
    let seeds: Vec<u64> = (1..=SEEDS).collect();
    let runs = |config: Config| -> Result<(MonteCarlo, Spread), BoxError> {
        let mc = monte_carlo(&world, &config, Association::NearestNeighbour, &seeds)?;
        let spread = Spread::of(&mc, set.truth.len());
        Ok((mc, spread))
    };
    let (mut mc, textbook) = runs(Config::default())?;
    let (_, consistent) = runs(Config::consistent())?;
    let others = OTHER_FILTERS
        .iter()
        .map(|&filter| {
            runs(Config {
                filter,
                ..Config::default()
            })
            .map(|r| r.1)
        })
        .collect::<Result<_, _>>()?;
    // Runs come in seed order: the first is the seed-1 run of the tables.
    let one = mc.runs.swap_remove(0);
    Ok(SlamResult {
        set,
        run: one,
        world,
        textbook,
        consistent,
        others,
    })
}

/// "method (where the landmarks come from)".
fn set_label(r: &SlamResult) -> String {
    let kind = if r.set.part_centroids.is_some() {
        "ours, detected in the synthetic scenes"
    } else {
        "the paper's coordinates"
    };
    format!("{} ({kind})", r.set.method)
}

/// One row per set: the landmark RMS over the 50 seeds for the EKF (textbook and consistent),
/// the UKF and both FastSLAMs, each with its complete maps.
pub fn filter_table(results: &[SlamResult]) -> Table {
    let mut header = vec![
        "landmark set".to_string(),
        "EKF (textbook)".into(),
        "EKF (consistent)".into(),
    ];
    header.extend(OTHER_FILTERS.iter().map(|f| f.to_string()));
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    let mut t = Table::new(
        "slam_filters",
        "Landmark RMS by filter and landmark set (50 seeds, nearest-neighbour association)",
        &header,
    );
    let cell = |s: &Spread| format!("{s} ({} of {SEEDS} complete)", s.complete);
    for r in results {
        let mut row = vec![set_label(r), cell(&r.textbook), cell(&r.consistent)];
        row.extend(r.others.iter().map(cell));
        t.row(row);
    }
    t.comment = "Mean ± std of the one-to-one landmark RMS over the seeds, and the runs that map exactly the set's landmarks. The paper leaves UKF and FastSLAM comparisons as future work; the same world, noise and observations for every filter at each seed (docs/SLAM.md, \"All filters\", compares them on Bailey's webmap).".into();
    t
}

impl SlamResult {
    /// The seed-1 estimate of landmark `k`, if it was mapped.
    pub fn estimate_for(&self, k: usize) -> Option<[f64; 2]> {
        self.run
            .landmarks
            .iter()
            .find(|(_, m)| *m == Some(k))
            .map(|(e, _)| *e)
    }

    /// The true-versus-estimated table of seed 1.
    pub fn table(&self) -> Table {
        let set = &self.set;
        let title = match set.part_centroids {
            Some(_) => format!(
                "AEKF-SLAM on our {} landmarks from the synthetic scenes (paper: Section 4 tables; seed 1)",
                set.method
            ),
            None => format!(
                "AEKF-SLAM on the paper's {} landmarks (paper: Section 4 tables; seed 1)",
                set.method
            ),
        };
        let mut t = if set.part_centroids.is_some() {
            Table::new(
                &set.id,
                &title,
                &[
                    "landmark",
                    "part centroid",
                    "detected (true landmark)",
                    "detection offset",
                    "ours (seed 1)",
                    "SLAM error",
                    "map error vs part",
                ],
            )
        } else {
            Table::new(
                &set.id,
                &title,
                &[
                    "landmark",
                    "true",
                    "ours (seed 1)",
                    "error",
                    "paper's estimate",
                    "paper's error",
                ],
            )
        };
        for (k, name) in set.names.iter().enumerate() {
            let truth = set.truth[k];
            let ours = self.estimate_for(k);
            let (ours_s, ours_e) = match ours {
                Some(e) => (metres(e), format!("{:.2} m", distance(e, truth))),
                None => ("not mapped".into(), "—".into()),
            };
            let mut row = vec![name.clone()];
            if let Some(parts) = &set.part_centroids {
                let part = parts[k];
                row.extend([
                    metres(part),
                    metres(truth),
                    format!("{:.2} m", distance(truth, part)),
                    ours_s,
                    ours_e,
                    ours.map_or("—".into(), |e| format!("{:.2} m", distance(e, part))),
                ]);
            } else if let Some(paper) = &set.paper_estimate {
                row.extend([
                    metres(truth),
                    ours_s,
                    ours_e,
                    metres(paper[k]),
                    format!("{:.2} m", distance(paper[k], truth)),
                ]);
            }
            t.row(row);
        }
        t.comment = format!(
            "Landmark RMS error: seed 1 {:.2} m; {SEEDS} seeds {} (mean ± std; {} of {SEEDS} runs map exactly the {} landmarks); with the consistent filter (docs/SLAM.md) {}, {} of {SEEDS} exact.",
            self.run.landmark_rms,
            self.textbook,
            self.textbook.complete,
            set.truth.len(),
            self.consistent,
            self.consistent.complete,
        );
        if let Some(paper) = &set.paper_estimate {
            let rms = (paper
                .iter()
                .zip(&set.truth)
                .map(|(e, t)| distance(*e, *t).powi(2))
                .sum::<f64>()
                / paper.len() as f64)
                .sqrt();
            t.comment.push_str(&format!(
                " The paper's single run: {rms:.2} m. The paper gives neither its loop, its noise nor its seed; ours uses Bailey's noise (σ_V = 0.3 m/s, σ_G = 3°, σ_r = 0.1 m, σ_θ = 1°) on a 432 m loop of our choosing, so only the size of the errors is comparable, not the values."
            ));
        }
        t
    }

    /// The loop map of seed 1 (true and estimated path, landmarks with 2σ ellipses) as SVG.
    pub fn svg(&self) -> String {
        sim_world::plot::trajectory_svg(&self.world, &self.run)
    }
}

/// One row per set: size, seed-1 and Monte-Carlo RMS, and the paper's single-run RMS; the
/// note gives each scene's pixel-to-metre fit.
pub fn summary_table(results: &[SlamResult], fits: &[SceneFit]) -> Table {
    let mut t = Table::new(
        "slam_summary",
        "AEKF-SLAM landmark error by landmark set (50 seeds)",
        &[
            "landmark set",
            "landmarks",
            "seed 1 RMS",
            "50 seeds mean ± std",
            "complete maps",
            "consistent filter, 50 seeds",
            "complete maps (consistent)",
            "paper's RMS",
        ],
    );
    let paper_rms = |method: &str| {
        PAPER_SETS
            .iter()
            .find(|s| s.method == method)
            .map(|s| format!("{:.2} m", s.paper_rms()))
            .unwrap_or_default()
    };
    for r in results {
        t.row(vec![
            set_label(r),
            r.set.truth.len().to_string(),
            format!("{:.2} m", r.run.landmark_rms),
            r.textbook.to_string(),
            format!("{} of {SEEDS}", r.textbook.complete),
            r.consistent.to_string(),
            format!("{} of {SEEDS}", r.consistent.complete),
            paper_rms(&r.set.method),
        ]);
    }
    let fits: Vec<String> = fits
        .iter()
        .map(|f| {
            format!(
                "{}: scale {:.2} (scene metres → paper metres), fit residual {:.2} m",
                f.scene,
                f.similarity.scale(),
                f.residual_m
            )
        })
        .collect();
    t.comment = format!(
        "Pixel-to-metre mapping (spec §10, ours): one similarity per scene puts its part centroids on the paper's true coordinates — {}.",
        fits.join("; ")
    );
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_similarity_is_recovered_and_parts_are_assigned_to_their_points() {
        let parts = [[0.0, 0.0], [2.0, 0.0], [0.0, 1.0], [3.0, 4.0]];
        // Scale 2, rotation 90°, offset (5, −1); the targets listed in a shuffled order.
        let truth = |p: [f64; 2]| [5.0 - 2.0 * p[1], -1.0 + 2.0 * p[0]];
        let targets = [
            truth(parts[2]),
            truth(parts[0]),
            truth(parts[3]),
            truth(parts[1]),
        ];
        let (order, sim, residual) = best_fit(&parts, &targets);
        assert_eq!(order, [1, 3, 0, 2]);
        assert!(residual < 1e-12 && (sim.scale() - 2.0).abs() < 1e-12);
        assert!(distance(sim.apply([1.0, 1.0]), truth([1.0, 1.0])) < 1e-12);
        // One pair: a pure translation.
        let one = Similarity::fit(&[[1.0, 2.0]], &[[4.0, 6.0]]);
        assert_eq!((one.scale(), one.apply([0.0, 0.0])), (1.0, [3.0, 4.0]));
    }
}
