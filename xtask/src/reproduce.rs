//! `reproduce-paper`: the paper's tables regenerated on the bundled real data.
//!
//! Inputs: the Scotsman wreck (starboard waterfall read from the XTF with the default 8-bit
//! mapping; high-resolution preset; ground truth = OpenSidescan's labelled hit point) and the ten
//! SDVDs mannequin side-scan tiles (low-resolution preset; ground truth = their masks). The
//! synthetic ship/branch/body scenes and the SLAM tables need the `sim-world` and `aekf-slam`
//! crates, which are not built yet; the output says so.
//!
//! Counting rule (spec §8, DECISION): every region left by Algorithm 2 gives one centroid. It is
//! "real object" when it lies inside a ground-truth mask (for the Scotsman's single hit point:
//! when the hit lies inside the region's bounding box, OpenSidescan's own rule), at most one per
//! part; "detected as object" when the region's area is at least `4·x`. Missing parts are FN.

use crate::paper::{METHODS, PAPER, PaperImage};
use edge_morph::{Algorithm2Output, Algorithm2Params, Mask, MaskView, landmark_centroids};
use image::GrayImage;
use seg_baselines::{BradleyRoth, Iterative, LocalThreshold, MaxEntropy};
use seg_otsu::{
    GlobalThreshold, Histogram, ImprovedOtsuParams, ImprovedOtsuReport, Otsu, Preset, improved_otsu,
};
use sonar_io::xtf::{SampleOrder, read_waterfalls};
use sonar_io::{Gray8Mapping, Raster, load_raster};
use std::fmt::Write;
use std::path::{Path, PathBuf};

/// What an input's objects are known by.
pub enum Truth {
    /// One labelled point `(x, y)` (column, row).
    Point(f64, f64),
    /// One mask per object part.
    Parts(Vec<Mask>),
}

/// One image to reproduce the paper's steps on.
pub struct Input {
    /// Name in the tables.
    pub name: String,
    /// The paper image it stands in for.
    pub paper: &'static PaperImage,
    /// Improved-Otsu preset.
    pub preset: Preset,
    /// The 8-bit image.
    pub image: GrayImage,
    /// Ground truth.
    pub truth: Truth,
}

/// Loads the bundled real inputs from `fixtures`.
pub fn real_inputs(fixtures: &Path) -> Result<Vec<Input>, Box<dyn std::error::Error>> {
    let waterfalls = read_waterfalls(fixtures.join("xtf/scotsman-iver2.xtf"), SampleOrder::Stored)?;
    let stbd = waterfalls
        .channels
        .iter()
        .find(|c| c.channel_number == 1)
        .ok_or("no starboard channel")?;
    let hit = std::fs::read_to_string(fixtures.join("xtf/scotsman-iver2.xtf.hits"))?;
    let fields: Vec<f64> = hit
        .split_whitespace()
        .map(str::parse)
        .collect::<Result<_, _>>()?;
    let [_, x, y] = fields[..] else {
        return Err("hits file: expected `channel x y`".into());
    };
    let mut inputs = vec![Input {
        name: "Scotsman wreck, starboard (XTF)".into(),
        paper: &PAPER[0],
        preset: Preset::HighResSss,
        image: stbd.image.to_gray8(&Gray8Mapping::default())?,
        truth: Truth::Point(x, y),
    }];
    let dir = fixtures.join("reference/inputs");
    let mut tiles: Vec<PathBuf> = std::fs::read_dir(&dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            let n = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
            n.starts_with("sdvds_") && !n.ends_with("_mask.png")
        })
        .collect();
    tiles.sort();
    for tile in tiles {
        let stem = tile
            .file_stem()
            .and_then(|s| s.to_str())
            .ok_or("tile name")?
            .to_string();
        let mask_path = dir.join(format!("{stem}_mask.png"));
        let (Raster::Gray8(image), Raster::Gray8(mask)) =
            (load_raster(&tile)?, load_raster(&mask_path)?)
        else {
            return Err(format!("{stem}: 8-bit tile and mask expected").into());
        };
        inputs.push(Input {
            name: format!("mannequin {}", stem.trim_start_matches("sdvds_")),
            paper: &PAPER[1],
            preset: Preset::LowResSss,
            image,
            truth: Truth::Parts(vec![MaskView::from_gray(&mask).to_mask()]),
        });
    }
    Ok(inputs)
}

/// Real-versus-detected counts (the paper's 2×2 tables).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counts {
    /// Real object detected as object.
    pub tp: u32,
    /// Real object detected as non-object, or missed.
    pub fn_: u32,
    /// Real non-object detected as object.
    pub fp: u32,
    /// Real non-object detected as non-object.
    pub tn: u32,
}

impl Counts {
    fn total(&self) -> u32 {
        self.tp + self.fn_ + self.fp + self.tn
    }

    fn add(&mut self, o: &Counts) {
        self.tp += o.tp;
        self.fn_ += o.fn_;
        self.fp += o.fp;
        self.tn += o.tn;
    }

    fn ratio(a: u32, b: u32) -> String {
        if b == 0 {
            "—".into()
        } else {
            format!("{:.1} %", 100.0 * f64::from(a) / f64::from(b))
        }
    }

    /// PPV = TP / (TP + FP).
    pub fn ppv(&self) -> String {
        Self::ratio(self.tp, self.tp + self.fp)
    }

    /// FPR = FP / (FP + TN).
    pub fn fpr(&self) -> String {
        Self::ratio(self.fp, self.fp + self.tn)
    }
}

/// Everything computed for one input (no timings: those are never snapshotted).
pub struct InputReport {
    /// Input name.
    pub name: String,
    /// `(width, height)`.
    pub size: (u32, u32),
    /// The five levels in the paper's order (improved Otsu: T* on the original scale).
    pub thresholds: [f64; 5],
    /// The improved Otsu's report.
    pub improved: ImprovedOtsuReport,
    /// Algorithm 2 on the improved-Otsu binary, and on the maximum-entropy binary.
    pub algorithm2: [Algorithm2Output; 2],
    /// Counts for improved Otsu, then maximum entropy.
    pub counts: [Counts; 2],
}

/// Runs every step on one input.
pub fn reproduce(input: &Input) -> Result<InputReport, Box<dyn std::error::Error>> {
    let hist = Histogram::of(&input.image);
    let otsu = Otsu::default().level(&hist)?;
    let local = BradleyRoth::default().surface(&input.image)?.mean_level();
    let iterative = Iterative.level(&hist)?;
    let max_entropy = MaxEntropy.level(&hist)?;
    let params = ImprovedOtsuParams::preset(input.preset);
    let improved = improved_otsu(&input.image, &params)?;
    let alg2 = Algorithm2Params::with_min_area(params.x);
    let on_improved = landmark_centroids(improved.binary.view(), &alg2)?;
    let on_max_entropy = landmark_centroids(max_entropy.binarize(&input.image).view(), &alg2)?;
    let min_area = 4 * params.x;
    let counts = [
        count(&on_improved, &input.truth, min_area),
        count(&on_max_entropy, &input.truth, min_area),
    ];
    Ok(InputReport {
        name: input.name.clone(),
        size: input.image.dimensions(),
        thresholds: [
            otsu.value(),
            local,
            iterative.value(),
            max_entropy.value(),
            improved.refined_on_original,
        ],
        improved,
        algorithm2: [on_improved, on_max_entropy],
        counts,
    })
}

/// The counting rule of the module docs.
fn count(out: &Algorithm2Output, truth: &Truth, min_area: u64) -> Counts {
    let parts = match truth {
        Truth::Point(..) => 1,
        Truth::Parts(masks) => masks.len(),
    };
    let mut part_taken = vec![false; parts];
    let mut c = Counts::default();
    for r in &out.regions {
        let (cx, cy) = r.centroid();
        let part = match truth {
            Truth::Point(x, y) => {
                let inside = *x >= f64::from(r.min_x)
                    && *x <= f64::from(r.max_x)
                    && *y >= f64::from(r.min_y)
                    && *y <= f64::from(r.max_y);
                inside.then_some(0)
            }
            Truth::Parts(masks) => masks
                .iter()
                .position(|m| m.get(cx.round() as usize, cy.round() as usize)),
        };
        let real = match part {
            Some(p) if !part_taken[p] => {
                part_taken[p] = true;
                true
            }
            _ => false,
        };
        let detected = r.area >= min_area;
        match (real, detected) {
            (true, true) => c.tp += 1,
            (true, false) => c.fn_ += 1,
            (false, true) => c.fp += 1,
            (false, false) => c.tn += 1,
        }
    }
    c.fn_ += part_taken.iter().filter(|&&t| !t).count() as u32;
    c
}

/// The tables as Markdown: thresholds, improved-Otsu diagnostics, real-versus-detected counts.
pub fn tables(reports: &[InputReport]) -> String {
    let mut s = String::new();
    let w = &mut s;
    writeln!(
        w,
        "## Thresholds of the five TSMs (paper: Figures 4, 6, 9)\n"
    )
    .unwrap();
    writeln!(w, "| input | size | {} |", METHODS.join(" | ")).unwrap();
    writeln!(w, "|---|---|{}", "---|".repeat(5)).unwrap();
    for p in &PAPER {
        let t: Vec<String> = p.thresholds.iter().map(|v| format!("{v:.4}")).collect();
        writeln!(w, "| paper: {} | | {} |", p.name, t.join(" | ")).unwrap();
    }
    for r in reports {
        let t: Vec<String> = r.thresholds.iter().map(|v| format!("{v:.4}")).collect();
        writeln!(
            w,
            "| {} | {}×{} | {} |",
            r.name,
            r.size.0,
            r.size.1,
            t.join(" | ")
        )
        .unwrap();
    }
    writeln!(
        w,
        "\n## Improved Otsu diagnostics (paper: Figures 5, 7, 10)\n"
    )
    .unwrap();
    writeln!(
        w,
        "| input | Canny high | N_x | limit | fired | T | T* (J scale) | T* (original) |"
    )
    .unwrap();
    writeln!(w, "|---|---|---|---|---|---|---|---|").unwrap();
    for p in &PAPER {
        writeln!(
            w,
            "| paper: {} | {} | N{} = {} | {} | yes | {:.4} | {:.4} | |",
            p.name, p.canny_high, p.x, p.n_x, p.limit, p.thresholds[0], p.thresholds[4]
        )
        .unwrap();
    }
    for r in reports {
        let i = &r.improved;
        writeln!(
            w,
            "| {} | {} | {} | {} | {} | {:.4} | {:.4} | {:.4} |",
            r.name,
            i.canny_thresholds.1,
            i.n_x,
            i.limit,
            if i.fired { "yes" } else { "no" },
            i.otsu.level.value(),
            i.refined.value(),
            i.refined_on_original
        )
        .unwrap();
    }
    writeln!(
        w,
        "\n## Real versus detected centroids after Algorithm 2 (paper: Tables 1–2, 4–5, 7–8)\n"
    )
    .unwrap();
    writeln!(
        w,
        "| input | method | TP | FN | FP | TN | total | PPV | FPR |"
    )
    .unwrap();
    writeln!(w, "|---|---|---|---|---|---|---|---|---|").unwrap();
    let row = |w: &mut String, name: &str, method: &str, c: &Counts| {
        writeln!(
            w,
            "| {name} | {method} | {} | {} | {} | {} | {} | {} | {} |",
            c.tp,
            c.fn_,
            c.fp,
            c.tn,
            c.total(),
            c.ppv(),
            c.fpr()
        )
        .unwrap();
    };
    for p in &PAPER {
        for (k, method) in ["improved Otsu", "maximum entropy"].iter().enumerate() {
            let [tp, fn_, fp, tn] = p.counts[k];
            row(
                w,
                &format!("paper: {}", p.name),
                method,
                &Counts { tp, fn_, fp, tn },
            );
        }
    }
    let mut mannequin = [Counts::default(); 2];
    for r in reports {
        for (k, method) in ["improved Otsu", "maximum entropy"].iter().enumerate() {
            row(w, &r.name, method, &r.counts[k]);
            if r.name.starts_with("mannequin") {
                mannequin[k].add(&r.counts[k]);
            }
        }
    }
    for (k, method) in ["improved Otsu", "maximum entropy"].iter().enumerate() {
        row(w, "all 10 mannequin tiles", method, &mannequin[k]);
    }
    writeln!(w, "\nNot yet reproduced: the synthetic ship, branch and body sonar scenes (sim-world); the SLAM tables below use the paper's landmark coordinates directly.").unwrap();
    s
}

/// Median seconds of `repeats` runs of each method's whole segmentation of `image`.
pub fn timings(input: &Input, repeats: usize) -> Result<[f64; 5], Box<dyn std::error::Error>> {
    let image = &input.image;
    let params = ImprovedOtsuParams::preset(input.preset);
    let median = |f: &dyn Fn() -> Result<(), Box<dyn std::error::Error>>| -> Result<f64, Box<dyn std::error::Error>> {
        f()?; // warm-up
        let mut t = Vec::with_capacity(repeats);
        for _ in 0..repeats.max(1) {
            let start = std::time::Instant::now();
            f()?;
            t.push(start.elapsed().as_secs_f64());
        }
        t.sort_by(f64::total_cmp);
        Ok(t[t.len() / 2])
    };
    let global = |m: &dyn GlobalThreshold| -> Result<(), Box<dyn std::error::Error>> {
        let level = m.level_of(image)?;
        std::hint::black_box(level.binarize(image));
        Ok(())
    };
    Ok([
        median(&|| global(&Otsu::default()))?,
        median(&|| {
            std::hint::black_box(BradleyRoth::default().mask(image)?);
            Ok(())
        })?,
        median(&|| global(&Iterative))?,
        median(&|| global(&MaxEntropy))?,
        median(&|| {
            std::hint::black_box(improved_otsu(image, &params)?);
            Ok(())
        })?,
    ])
}

/// Writes the binaries and Algorithm 2 overlays of `report` as PNGs into `dir`.
pub fn pictures(
    report: &InputReport,
    input: &Input,
    dir: &Path,
) -> Result<(), Box<dyn std::error::Error>> {
    let stem: String = report
        .name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    for (k, method) in ["improved_otsu", "max_entropy"].iter().enumerate() {
        let out = &report.algorithm2[k];
        sonar_io::save_gray_png(
            &out.filled.to_gray(),
            dir.join(format!("{stem}_{method}_algorithm2.png")),
        )?;
        let marks: Vec<sonar_io::Annotation> = out.regions.iter().map(Into::into).collect();
        sonar_io::save_rgb_png(
            &sonar_io::draw_overlay(&input.image, &marks),
            dir.join(format!("{stem}_{method}_centroids.png")),
        )?;
    }
    sonar_io::save_gray_png(
        &report.improved.binary.to_gray(),
        dir.join(format!("{stem}_improved_otsu_binary.png")),
    )?;
    Ok(())
}

/// The paper's SLAM tables (spec §10) from `sim-world`: for each landmark set, one seeded run's
/// true-versus-estimated table next to the paper's estimates, and the landmark RMS error over 50
/// seeds. Bailey's configuration, 2 loops, gated nearest neighbour, our waypoint loop
/// (`sim_world::paper::WAYPOINTS`).
pub fn slam_tables() -> Result<String, Box<dyn std::error::Error>> {
    use sim_world::{Association, Config, monte_carlo, paper::PAPER_SETS, run};
    let mut s = String::new();
    let w = &mut s;
    writeln!(
        w,
        "## AEKF-SLAM landmarks (paper: Section 4 tables; seed 1, 2 loops, gated nearest neighbour)\n"
    )?;
    let config = Config::default();
    for set in &PAPER_SETS {
        let world = set.world();
        let r = run(&world, &config, Association::NearestNeighbour, 1)?;
        writeln!(w, "### {} landmarks\n", set.method)?;
        writeln!(
            w,
            "| landmark | true | ours (seed 1) | error | paper's estimate | paper's error |"
        )?;
        writeln!(w, "|---|---|---|---|---|---|")?;
        for (k, name) in set.names.iter().enumerate() {
            let t = set.truth[k];
            let ours = r
                .landmarks
                .iter()
                .find(|(_, m)| *m == Some(k))
                .map(|(e, _)| *e);
            let p = set.paper_estimate[k];
            let err = |e: [f64; 2]| ((e[0] - t[0]).powi(2) + (e[1] - t[1]).powi(2)).sqrt();
            let (ours_s, ours_e) = match ours {
                Some(e) => (
                    format!("({:.2}, {:.2})", e[0], e[1]),
                    format!("{:.2} m", err(e)),
                ),
                None => ("not mapped".into(), "—".into()),
            };
            writeln!(
                w,
                "| {name} | ({:.2}, {:.2}) | {ours_s} | {ours_e} | ({:.2}, {:.2}) | {:.2} m |",
                t[0],
                t[1],
                p[0],
                p[1],
                err(p)
            )?;
        }
        let seeds: Vec<u64> = (1..=50).collect();
        let mc = monte_carlo(&world, &config, Association::NearestNeighbour, &seeds)?;
        let rms: Vec<f64> = mc.runs.iter().map(|r| r.landmark_rms).collect();
        let mean = rms.iter().sum::<f64>() / rms.len() as f64;
        let std =
            (rms.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (rms.len() - 1) as f64).sqrt();
        let complete = mc
            .runs
            .iter()
            .filter(|r| r.mapped == set.truth.len())
            .count();
        writeln!(
            w,
            "\nLandmark RMS error: seed 1 {:.2} m; 50 seeds {mean:.2} ± {std:.2} m (mean ± std; {complete} of 50 runs map exactly the {} landmarks); the paper's single run {:.2} m.\n",
            r.landmark_rms,
            set.truth.len(),
            set.paper_rms()
        )?;
    }
    Ok(s)
}
