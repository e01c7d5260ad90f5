//! Project automation, run as `cargo run -p xtask -- <subcommand>` (or `cargo xtask`).

/// Image-sized buffers are allocated and freed per call; glibc returns those above 32 MB to the
/// kernel each time, and the next call page-faults them in again (half the time at 8 Mpx).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

use clap::{Args, Parser, Subcommand};
use sim_world::scene::Scene;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;
use xtask::peers;
use xtask::report::{claims, seed_sweep_table, segmentation_tables, timing_table};
use xtask::reproduce::{
    Input, InputReport, pictures, real_inputs, reproduce, synthetic_inputs, timings,
};
use xtask::slam::{
    SceneFit, SlamResult, detected_sets, filter_table, paper_sets, run_set, summary_table,
};
use xtask::table::{Table, markdown};

type BoxError = Box<dyn std::error::Error>;

/// Project automation: the paper's report, and our pipeline timed against its peers.
#[derive(Parser)]
#[command(name = "xtask", bin_name = "cargo xtask")]
struct Cli {
    #[command(subcommand)]
    task: Task,
}

#[derive(Subcommand)]
enum Task {
    /// Regenerate the paper's tables on synthetic scenes and the bundled real data, next to the
    /// paper's numbers, as report.md, CSVs and pictures under target/ (build with --release for
    /// representative timings).
    ReproducePaper(ReproduceArgs),
    /// Time our pipeline against OpenCV and scikit-image on the same images, single thread, and
    /// regenerate docs/PERFORMANCE.md's peer section (build with --release).
    BenchPeers(BenchPeersArgs),
    /// Peak memory of the release `sonar-landmarks detect` on large images (synthetic ship
    /// mosaics of 8 and 40 Mpx unless --images), in bytes per pixel against the 12 B/px target.
    BenchMemory(BenchMemoryArgs),
    /// Score segmentation methods side by side on images with ground-truth masks (spec §8
    /// counting rule): TP, FN, FP, TN, PPV, recall and F1 per method, and a per-image CSV;
    /// or score the rows of a detections CSV (--rows), such as `sonar-landmarks detect` writes.
    Evaluate(Box<EvaluateArgs>),
    /// Our side of bench-peers on one image, as JSON on standard output (run by bench-peers).
    #[command(hide = true)]
    BenchPeersWorker {
        /// The image.
        image: PathBuf,
        /// Timed runs per stage.
        repeats: usize,
    },
}

#[derive(Args)]
struct ReproduceArgs {
    /// Output directory [default: target/reproduce-paper].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Timed runs per method and input; the median is reported.
    #[arg(long, default_value_t = 15)]
    repeats: usize,
    /// Also refresh the committed copy, docs/reproduction.md and its figures.
    #[arg(long)]
    update_docs: bool,
}

#[derive(Args)]
struct EvaluateArgs {
    /// Folder of images (PNG, TIFF, …).
    #[arg(long)]
    images: PathBuf,
    /// Folder of masks: `NAME.png` or `NAME_mask.png` for each image `NAME.*`.
    #[arg(long)]
    masks: PathBuf,
    /// Parameter preset (high-res-sss, low-res-sss, fls).
    #[arg(long, value_parser = |s: &str| s.parse::<sonar_detect::Preset>(), required_unless_present = "rows")]
    preset: Option<sonar_detect::Preset>,
    /// A method to score (repeat for several) [default: improved-otsu, max-entropy and
    /// recommended].
    #[arg(long, value_parser = |s: &str| s.parse::<sonar_detect::Method>())]
    method: Vec<sonar_detect::Method>,
    /// Score the detections of this CSV instead of running a method: rows with `file`,
    /// `centroid_x`, `centroid_y` and `landmark`, as `sonar-landmarks detect` writes them (one
    /// entry per value of its `method` column).
    #[arg(long, conflicts_with_all = ["method", "preset"])]
    rows: Option<PathBuf>,
    /// Improved Otsu: override the preset's limit on N_x (0 always refines).
    #[arg(long)]
    limit: Option<usize>,
    /// Reject regions not followed by a shadow this many spreads darker than the seabed.
    #[arg(long, requires = "shadow_direction")]
    min_shadow: Option<f64>,
    /// Where shadows fall: right, left (side-scan, away from nadir) or up (a fan, apex at the
    /// bottom).
    #[arg(long, value_parser = ["right", "left", "up"])]
    shadow_direction: Option<String>,
    /// The detector's own settings (opening, contrast, flattening, cells, merging, …).
    #[command(flatten)]
    detector: sonar_detect::DetectorFlags,
    /// A class id not to count as a part (repeat for several), e.g. a tank wall.
    #[arg(long)]
    ignore_class: Vec<u8>,
    /// How masks become parts: binary (each 8-connected component) or classes (each class
    /// value) [default: binary when a mask holds one non-zero value, 255 or 1].
    #[arg(long, value_parser = ["binary", "classes"])]
    mask_kind: Option<String>,
    /// Also resample the images this many times with replacement, whole, and report 95 %
    /// intervals of each method's PPV and recall (bootstrap.csv): how far these images vouch
    /// for others like them.
    #[arg(long, value_name = "RESAMPLES")]
    bootstrap: Option<std::num::NonZeroUsize>,
    /// The bootstrap's seed: the same seed and images give the same intervals.
    #[arg(long, default_value_t = 1, requires = "bootstrap")]
    seed: u64,
    /// With --bootstrap: also report the share of resamples with at least this PPV and the
    /// recall of --target-recall.
    #[arg(long, requires_all = ["bootstrap", "target_recall"])]
    target_ppv: Option<f64>,
    /// With --bootstrap: the least recall of the target (see --target-ppv).
    #[arg(long, requires_all = ["bootstrap", "target_ppv"])]
    target_recall: Option<f64>,
    /// With --bootstrap: also report, per method, the share of the same resamples in which its
    /// PPV and recall are both at least this method's (one of the --method list, or of the
    /// rows' methods with --rows), and with a target, the share that also meets it.
    #[arg(long, requires = "bootstrap")]
    against: Option<String>,
    /// Output directory for evaluation.csv and evaluation_per_image.csv [default:
    /// target/evaluate].
    #[arg(long)]
    out: Option<PathBuf>,
}

#[derive(Args)]
struct BenchMemoryArgs {
    /// Images to run `detect` on [default: synthetic ship mosaics of 8 and 40 Mpx].
    #[arg(long, num_args = 1..)]
    images: Vec<PathBuf>,
}

#[derive(Args)]
struct BenchPeersArgs {
    /// Images to time, with the high-resolution side-scan preset [default: synthetic ship
    /// mosaics of 0.5, 1, 8 and 40 Mpx].
    #[arg(long, num_args = 1..)]
    images: Vec<PathBuf>,
    /// Timed runs per stage [default: 7 at 1 Mpx and below, 5 at 8 Mpx, 3 at 40 Mpx].
    #[arg(long)]
    repeats: Option<usize>,
    /// Time ours only, without the Python peers.
    #[arg(long)]
    no_python: bool,
    /// Print the section without writing docs/PERFORMANCE.md.
    #[arg(long)]
    no_docs: bool,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let (name, result) = match cli.task {
        Task::ReproducePaper(args) => ("reproduce-paper", reproduce_paper(&args)),
        Task::BenchPeers(args) => ("bench-peers", bench_peers(&args)),
        Task::BenchMemory(args) => ("bench-memory", bench_memory(&args)),
        Task::Evaluate(args) => ("evaluate", evaluate(&args)),
        Task::BenchPeersWorker { image, repeats } => {
            ("bench-peers-worker", bench_peers_worker(&image, repeats))
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask {name}: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Seeds of the synthetic scenes in the PPV comparison over seeds.
const SWEEP_SEEDS: u64 = 10;

/// The workspace's `target/` folder.
fn target_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target")
}

/// Where the committed copy of the report and its figures live.
fn docs_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs")
}

/// Prints a numbered step with the time since `started`.
fn step(started: Instant, n: usize, what: &str) {
    eprintln!("[{n}/6 {:>5.1} s] {what}", started.elapsed().as_secs_f64());
}

/// Everything the report is made of.
struct Reproduction {
    synthetic: Vec<(Input, Scene)>,
    real: Vec<Input>,
    reports: Vec<InputReport>,
    tables: Vec<Table>,
    sweep: Table,
    slam: Vec<SlamResult>,
}

impl Reproduction {
    fn inputs(&self) -> Vec<&Input> {
        self.synthetic
            .iter()
            .map(|(i, _)| i)
            .chain(&self.real)
            .collect()
    }

    fn synthetic_reports(&self) -> &[InputReport] {
        &self.reports[..self.synthetic.len()]
    }
}

fn reproduce_paper(args: &ReproduceArgs) -> Result<(), BoxError> {
    let started = Instant::now();
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| target_dir().join("reproduce-paper"));
    std::fs::create_dir_all(&out)?;
    let mut r = segment_inputs(started, &out)?;
    step(
        started,
        4,
        "AEKF-SLAM: four landmark sets, seed 1 and 50 Monte-Carlo seeds each",
    );
    let fits;
    (r.slam, fits) = slam_sets(&r)?;
    for s in &r.slam {
        r.tables.push(s.table());
        std::fs::write(out.join(format!("{}.svg", s.set.id)), s.svg())?;
    }
    r.tables.push(summary_table(&r.slam, &fits));
    r.tables.push(filter_table(&r.slam));

    let repeats = args.repeats;
    step(
        started,
        5,
        &format!("timing each method, median of {repeats} runs per input"),
    );
    let mut timed = Vec::new();
    for (input, report) in r.inputs().into_iter().zip(&r.reports) {
        timed.push((report, timings(input, repeats)?));
    }
    r.tables.push(timing_table(&timed, repeats));

    step(started, 6, "writing the report, CSV tables and pictures");
    let mut figures = Vec::new();
    for (input, report) in r.inputs().into_iter().zip(&r.reports) {
        let overlays = pictures(report, input, &out)?;
        if !report.name.starts_with("mannequin") {
            figures.extend(
                overlays
                    .into_iter()
                    .map(|(name, image)| (report.name.clone(), name, image)),
            );
        }
    }
    for t in &r.tables {
        t.write_csv(&out)?;
    }
    let claims = claims(r.synthetic_reports(), &r.sweep, &r.slam, &timed);
    let figure_names: Vec<(String, String)> = figures
        .iter()
        .map(|(input, name, _)| (input.clone(), name.clone()))
        .collect();
    let text = report_text(&r, &claims, &figure_names, "", "png");
    std::fs::write(out.join("report.md"), &text)?;
    print!("{text}");
    if args.update_docs {
        write_docs(
            &r,
            &figures,
            &report_text(&r, &claims, &figure_names, "reproduction/", "jpg"),
        )?;
    }
    eprintln!(
        "\ndone in {:.1} s: {} inputs, {} tables; wrote {} (report.md, CSVs, PNGs, SVGs){}",
        started.elapsed().as_secs_f64(),
        r.reports.len(),
        r.tables.len(),
        out.display(),
        if args.update_docs {
            " and docs/reproduction.md"
        } else {
            ""
        }
    );
    Ok(())
}

/// Steps 1–3: the inputs, each segmented, and the segmentation tables (with the seed sweep).
fn segment_inputs(started: Instant, out: &Path) -> Result<Reproduction, BoxError> {
    step(
        started,
        1,
        "generating the synthetic ship, branch and body scenes (seed 1)",
    );
    let synthetic = synthetic_inputs(1)?;
    for (_, scene) in &synthetic {
        scene.write(out, &format!("scene_{}", scene.name))?;
        sonar_io::save_rgb_png(
            &scene.outlined(),
            out.join(format!("scene_{}_parts.png", scene.name)),
        )?;
    }
    step(
        started,
        2,
        "loading the real data (Scotsman XTF, 10 mannequin tiles)",
    );
    let real = real_inputs(&xtask::fixtures_dir())?;
    let inputs: Vec<&Input> = synthetic.iter().map(|(i, _)| i).chain(&real).collect();
    step(
        started,
        3,
        &format!(
            "segmenting {} inputs (five TSMs, improved-Otsu rule, Algorithm 2)",
            inputs.len()
        ),
    );
    let reports = inputs
        .iter()
        .map(|i| reproduce(i))
        .collect::<Result<Vec<_>, _>>()?;
    let mut tables = segmentation_tables(&reports);
    eprintln!("        and the synthetic scenes over seeds 1–{SWEEP_SEEDS}");
    let more_seeds = (2..=SWEEP_SEEDS)
        .map(|seed| -> Result<Vec<_>, BoxError> {
            synthetic_inputs(seed)?
                .iter()
                .map(|(i, _)| reproduce(i))
                .collect()
        })
        .collect::<Result<Vec<_>, _>>()?;
    let per_seed: Vec<&[_]> = std::iter::once(&reports[..synthetic.len()])
        .chain(more_seeds.iter().map(Vec::as_slice))
        .collect();
    let sweep = seed_sweep_table(&per_seed);
    tables.push(sweep.clone());
    Ok(Reproduction {
        synthetic,
        real,
        reports,
        tables,
        sweep,
        slam: Vec::new(),
    })
}

/// Step 4: the paper's landmark sets and ours (detected on the synthetic scenes), each run,
/// and how each scene was fitted to the paper's coordinates.
fn slam_sets(r: &Reproduction) -> Result<(Vec<SlamResult>, Vec<SceneFit>), BoxError> {
    let (detected, fits) = detected_sets(&r.synthetic, r.synthetic_reports())?;
    let runs = paper_sets()
        .into_iter()
        .chain(detected)
        .map(run_set)
        .collect::<Result<_, _>>()?;
    Ok((runs, fits))
}

/// The report in Markdown, its figures linked as `{figure_dir}<name>.{ext}`; `figures` are
/// `(input, file stem)` of the centroid overlays.
fn report_text(
    r: &Reproduction,
    claims: &str,
    figures: &[(String, String)],
    figure_dir: &str,
    ext: &str,
) -> String {
    let mut text = String::from(REPORT_HEAD);
    text.push_str(claims);
    text.push('\n');
    text.push_str(&markdown(&r.tables));
    text.push_str("\n## Figures\n\n");
    for (_, scene) in &r.synthetic {
        text.push_str(&format!(
            "![{} scene with its ground-truth parts outlined]({figure_dir}scene_{}_parts.{ext})\n\n",
            scene.name, scene.name
        ));
    }
    for (input, name) in figures {
        let method = if name.contains("improved_otsu") {
            "improved Otsu"
        } else {
            "maximum entropy"
        };
        text.push_str(&format!(
            "![{input}: Algorithm 2 regions and centroids on the {method} binary]({figure_dir}{name}.{ext})\n\n"
        ));
    }
    for s in &r.slam {
        text.push_str(&format!(
            "![loop map of seed 1, {}]({figure_dir}{}.svg)\n\n",
            s.table().title,
            s.set.id
        ));
    }
    text
}

/// Refreshes docs/reproduction.md and its figures (JPEGs and SVGs in docs/reproduction/).
fn write_docs(
    r: &Reproduction,
    figures: &[(String, String, image::RgbImage)],
    text: &str,
) -> Result<(), BoxError> {
    let dir = docs_dir().join("reproduction");
    std::fs::create_dir_all(&dir)?;
    for (_, scene) in &r.synthetic {
        scene.outlined().save_with_format(
            dir.join(format!("scene_{}_parts.jpg", scene.name)),
            image::ImageFormat::Jpeg,
        )?;
    }
    for (_, name, image) in figures {
        image.save_with_format(dir.join(format!("{name}.jpg")), image::ImageFormat::Jpeg)?;
    }
    for s in &r.slam {
        std::fs::write(dir.join(format!("{}.svg", s.set.id)), s.svg())?;
    }
    std::fs::write(docs_dir().join("reproduction.md"), text)?;
    Ok(())
}

/// The report's opening: what it is and how to read it.
const REPORT_HEAD: &str = "# The paper, reproduced\n\n\
Yuan et al., \"An Improved Otsu Threshold Segmentation Method for Underwater SLAM-Based \
Navigation\" (Sensors 2016), regenerated by `cargo run --release -p xtask -- reproduce-paper --update-docs`. \
Every table puts the paper's numbers (rows marked *paper*) beside ours. The paper's three images \
are not public: in their place we run the same steps on three synthetic scenes built to resemble \
them (`sim_world::scene`, seed 1, with exact part-level ground truth) and on real public sonar \
data (the Scotsman wreck XTF with its labelled hit; ten SDVDs mannequin side-scan tiles with \
masks). Where a number cannot be compared, the table's note says so. Everything but the timings \
is deterministic and pinned by snapshot tests (`cargo test -p xtask`).\n\n";

fn evaluate(args: &EvaluateArgs) -> Result<(), BoxError> {
    use xtask::evaluate::{MaskKind, evaluate, evaluate_rows, load, read_rows};
    let kind = match args.mask_kind.as_deref() {
        Some("binary") => Some(MaskKind::Binary),
        Some(_) => Some(MaskKind::Classes),
        None => None,
    };
    let direction = match args.shadow_direction.as_deref() {
        Some("right") => sonar_detect::ShadowDirection::Right,
        Some("left") => sonar_detect::ShadowDirection::Left,
        _ => sonar_detect::ShadowDirection::Up,
    };
    let settings = xtask::evaluate::Settings {
        limit: args.limit,
        overrides: sonar_detect::Overrides {
            min_shadow: args.min_shadow.map(|k| (direction, k)),
            ..args.detector.overrides()
        },
    };
    if args.rows.is_some() && settings != xtask::evaluate::Settings::default() {
        return Err("--rows scores the rows as they are: --limit, --min-shadow and the detector's flags do not apply".into());
    }
    let methods = if args.method.is_empty() {
        vec![
            sonar_detect::Method::ImprovedOtsu,
            sonar_detect::Method::MaxEntropy,
            sonar_detect::Method::default(),
        ]
    } else {
        args.method.clone()
    };
    if let Some(reference) = &args.against {
        let known = methods.iter().any(|m| m.to_string() == *reference);
        if args.rows.is_none() && !known {
            return Err(format!(
                "--against {reference}: not among the methods scored (add --method {reference})"
            )
            .into());
        }
    }
    // Everything is loaded and checked before anything is scored or written.
    let inputs = load(&args.images, &args.masks, kind, &args.ignore_class)?;
    let scores = match (&args.rows, args.preset) {
        (Some(rows), _) => {
            let rows = read_rows(rows, &inputs)?;
            if let Some(reference) = args
                .against
                .as_ref()
                .filter(|r| !rows.iter().any(|e| e.label == **r))
            {
                return Err(format!(
                    "--against {reference}: not among the rows' methods ({})",
                    rows.iter()
                        .map(|e| e.label.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
                .into());
            }
            evaluate_rows(&inputs, rows)?
        }
        (None, Some(preset)) => evaluate(&inputs, preset, settings, &methods)?,
        (None, None) => return Err("--preset is needed to run a method".into()),
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| target_dir().join("evaluate"));
    std::fs::create_dir_all(&out)?;
    scores.summary.write_csv(&out)?;
    scores.per_image.write_csv(&out)?;
    print!("{}", scores.summary.markdown());
    eprintln!(
        "wrote {} and {}",
        out.join("evaluation.csv").display(),
        out.join("evaluation_per_image.csv").display()
    );
    if let Some(resamples) = args.bootstrap {
        let target = args
            .target_ppv
            .zip(args.target_recall)
            .map(|(ppv, recall)| xtask::bootstrap::Target { ppv, recall });
        let spread = scores.bootstrap(resamples.get(), args.seed, target, args.against.as_deref());
        spread.write_csv(&out)?;
        print!("\n{}", spread.markdown());
        eprintln!("wrote {}", out.join("bootstrap.csv").display());
    }
    Ok(())
}

fn bench_peers_worker(image: &Path, repeats: usize) -> Result<(), BoxError> {
    let m = peers::measure_ours(image, repeats)?;
    println!("{}", serde_json::to_string(&m)?);
    Ok(())
}

fn bench_peers(args: &BenchPeersArgs) -> Result<(), BoxError> {
    let started = Instant::now();
    let elapsed = || started.elapsed().as_secs_f64();
    if cfg!(debug_assertions) {
        eprintln!("warning: a debug build; timings are only representative with --release");
    }
    let target = target_dir().join("bench-peers");
    eprintln!("[{:>5.1} s] preparing the images", elapsed());
    let images = if args.images.is_empty() {
        peers::default_images(&target.join("images"))?
    } else {
        peers::given_images(&args.images)?
    };
    let (python, note) = if args.no_python {
        (None, "The peers were not run (`--no-python`).".to_string())
    } else {
        eprintln!("[{:>5.1} s] preparing the Python peers", elapsed());
        match peers::PythonPeers::prepare(&target.join("venv")) {
            Ok(p) => (Some(p), String::new()),
            Err(why) => {
                eprintln!("Python peers unavailable ({why}); timing ours only");
                (None, format!("The peers did not run: {why}."))
            }
        }
    };
    // The whole-process comparison needs the Python helper that times a process.
    let cli = python.as_ref().map(|_| release_cli()).transpose()?;
    let mut runs = Vec::new();
    let steal_before = peers::cpu_steal_and_total();
    for image in images {
        let n = args.repeats.unwrap_or(match image.megapixels() {
            m if m > 20.0 => 3,
            m if m > 4.0 => 5,
            _ => 7,
        });
        eprintln!(
            "[{:>5.1} s] {} ({:.1} Mpx), {n} runs per stage",
            elapsed(),
            image.name,
            image.megapixels()
        );
        runs.push(time_image(
            image,
            n,
            python.as_ref(),
            cli.as_deref(),
            &target,
        )?);
    }
    let note = match peers::steal_share(steal_before, peers::cpu_steal_and_total()) {
        Some(steal) => format!(
            "{note} The host took {:.0} % of this machine's CPU time (steal, `/proc/stat`) \
             while the images were timed.",
            100.0 * steal
        )
        .trim_start()
        .to_string(),
        None => note,
    };
    let repeats = args.repeats.map_or(
        "7 (1 Mpx and below), 5 (8 Mpx) or 3 (40 Mpx)".to_string(),
        |n| n.to_string(),
    );
    let command = format!(
        "cargo run -p xtask --release -- bench-peers {}",
        std::env::args().skip(2).collect::<Vec<_>>().join(" ")
    );
    let section = peers::report(&runs, &repeats, command.trim_end(), &note);
    print!("{section}");
    if !args.no_docs {
        let path = docs_dir().join("PERFORMANCE.md");
        let doc = std::fs::read_to_string(&path)?;
        std::fs::write(&path, peers::splice(&doc, &section))?;
        eprintln!("\nupdated {}", path.display());
    }
    eprintln!("done in {:.1} s", elapsed());
    Ok(())
}

/// Builds the release `sonar-landmarks` and returns its path.
fn release_cli() -> Result<PathBuf, BoxError> {
    eprintln!("building the release CLI");
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let built = std::process::Command::new(cargo)
        .args(["build", "--release", "-p", "sonar-cli"])
        .status()?;
    if !built.success() {
        return Err("cargo build --release -p sonar-cli failed".into());
    }
    Ok(target_dir().join("release/sonar-landmarks"))
}

fn bench_memory(args: &BenchMemoryArgs) -> Result<(), BoxError> {
    let target = target_dir().join("bench-memory");
    std::fs::create_dir_all(&target)?;
    let cli = release_cli()?;
    let images = if args.images.is_empty() {
        peers::large_mosaics(&target.join("images"))?
    } else {
        peers::given_images(&args.images)?
    };
    let runs = images
        .into_iter()
        .map(|image| {
            eprintln!("{} ({:.1} Mpx)", image.name, image.megapixels());
            xtask::memory::measure(&cli, image, &target)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let command = format!(
        "cargo run -p xtask --release -- bench-memory {}",
        std::env::args().skip(2).collect::<Vec<_>>().join(" ")
    );
    print!(
        "{}",
        xtask::memory::report(&runs, command.trim_end(), &peers::machine())
    );
    Ok(())
}

/// Ours on `image` in a fresh process (so that its peak memory is its own), then each peer,
/// then (with the peers and the CLI) the job as whole processes, ours and OpenCV's in turn.
fn time_image(
    image: peers::BenchImage,
    repeats: usize,
    python: Option<&peers::PythonPeers>,
    cli: Option<&Path>,
    target: &Path,
) -> Result<peers::ImageRun, BoxError> {
    let ours_once = || -> Result<peers::Measurement, BoxError> {
        peers::run_json(
            std::process::Command::new(std::env::current_exe()?)
                .arg("bench-peers-worker")
                .arg(&image.path)
                .arg(repeats.to_string()),
        )
    };
    let params = seg_otsu::ImprovedOtsuParams::preset(seg_otsu::Preset::HighResSss);
    let job = |python: &peers::PythonPeers, library: &str, repeats: usize| {
        let (x, canny_high) = (params.small_contour_size, params.canny_high);
        python.job(library, &image.path, repeats, x, canny_high)
    };
    let peer = |library: &str| match python?.measure(&job(python?, library, repeats)) {
        Ok(m) => Some(m),
        Err(e) => {
            eprintln!("  {library} on {}: {e}", image.path.display());
            None
        }
    };
    let (mut our_rounds, mut opencv_rounds) = (Vec::new(), Vec::new());
    for _ in 0..peers::ROUNDS {
        our_rounds.push(ours_once()?);
        opencv_rounds.extend(peer("opencv"));
    }
    let ours = peers::Measurement::pooled(our_rounds)?;
    // A round that failed has said so already; the others are pooled.
    let opencv = if opencv_rounds.is_empty() {
        None
    } else {
        peers::Measurement::pooled(opencv_rounds)
            .map_err(|e| eprintln!("  opencv on {}: {e}", image.path.display()))
            .ok()
    };
    let skimage = peer("skimage");
    let whole = python.zip(cli).and_then(|(python, cli)| {
        let rows = target.join("whole-process-rows.csv");
        let ours: Vec<std::ffi::OsString> = [cli.as_os_str(), "detect".as_ref()]
            .into_iter()
            .chain(["--method", "improved-otsu", "--preset", "high-res-sss"].map(AsRef::as_ref))
            .chain(["--image-threads", "1", "-o"].map(AsRef::as_ref))
            .chain([rows.as_os_str(), image.path.as_os_str()])
            .map(Into::into)
            .collect();
        let opencv = job(python, "opencv", 0);
        let mut runs = peers::WholeProcesses::default();
        for _ in 0..3 {
            let timed = python
                .whole(&ours)
                .and_then(|o| Ok((o, python.whole(&opencv)?)));
            match timed {
                Ok((o, c)) => {
                    runs.ours.push(o);
                    runs.opencv.push(c);
                }
                Err(e) => {
                    eprintln!("  whole processes: {e}");
                    return None;
                }
            }
        }
        Some(runs)
    });
    Ok(peers::ImageRun {
        image,
        ours,
        opencv,
        skimage,
        whole,
    })
}
