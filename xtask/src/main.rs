//! Project automation, run as `cargo run -p xtask -- <subcommand>` (or `cargo xtask`).

/// Image-sized buffers are allocated and freed per call; glibc returns those above 32 MB to the
/// kernel each time, and the next call page-faults them in again (half the time at 8 Mpx).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;
use xtask::peers;
use xtask::report::{claims, seed_sweep_table, segmentation_tables, timing_table};
use xtask::reproduce::{Input, pictures, real_inputs, reproduce, synthetic_inputs, timings};
use xtask::slam::{detected_sets, paper_sets, run_set, summary_table};
use xtask::table::markdown;

/// The subcommands, with one line each; `help` prints this table.
const SUBCOMMANDS: &[(&str, &str)] = &[
    ("help", "list the subcommands (this text)"),
    (
        "reproduce-paper",
        "regenerate the paper's tables on synthetic scenes and the bundled real data, next to \
         the paper's numbers, as report.md, CSVs and pictures \
         [--out DIR (default target/reproduce-paper)] [--repeats N (default 15)] \
         [--no-docs (do not refresh docs/reproduction.md)]",
    ),
    (
        "bench-peers",
        "time our pipeline against OpenCV and scikit-image on the same images, single thread, \
         and regenerate docs/PERFORMANCE.md's peer section (build with --release) \
         [--images A.png B.png ... (run with the high-resolution side-scan preset)] \
         [--repeats N (default: 7, 5 at 8 Mpx, 3 at 40 Mpx)] \
         [--no-python] [--no-docs]",
    ),
    (
        "bench-peers-worker",
        "(internal) our side of bench-peers on one image: IMAGE REPEATS, JSON on stdout",
    ),
];

fn usage() -> String {
    let mut text = String::from("usage: cargo run -p xtask -- <subcommand>\n\nsubcommands:\n");
    for (name, about) in SUBCOMMANDS {
        text.push_str(&format!("  {name:<16} {about}\n"));
    }
    text
}

type Task = fn(&[String]) -> Result<(), Box<dyn std::error::Error>>;

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (name, task): (&str, Task) = match args.first().map(String::as_str) {
        None | Some("help" | "-h" | "--help") => {
            print!("{}", usage());
            return ExitCode::SUCCESS;
        }
        Some("reproduce-paper") => ("reproduce-paper", reproduce_paper),
        Some("bench-peers") => ("bench-peers", bench_peers),
        Some("bench-peers-worker") => ("bench-peers-worker", bench_peers_worker),
        Some(other) => {
            eprintln!("xtask: unknown subcommand `{other}`\n\n{}", usage());
            return ExitCode::from(2);
        }
    };
    match task(&args[1..]) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask {name}: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Seeds of the synthetic scenes in the PPV comparison over seeds.
const SWEEP_SEEDS: u64 = 10;

/// Where the committed copy of the report and its figures live.
fn docs_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs")
}

fn reproduce_paper(args: &[String]) -> Result<(), Box<dyn std::error::Error>> {
    let started = Instant::now();
    let mut out = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/reproduce-paper");
    let mut repeats = 15usize;
    let mut docs = true;
    let mut it = args.iter();
    while let Some(arg) = it.next() {
        match arg.as_str() {
            "--out" => out = it.next().ok_or("--out needs a directory")?.into(),
            "--repeats" => repeats = it.next().ok_or("--repeats needs a number")?.parse()?,
            "--no-docs" => docs = false,
            other => return Err(format!("unknown option `{other}`").into()),
        }
    }
    std::fs::create_dir_all(&out)?;
    let step = |n: usize, what: &str| {
        eprintln!("[{n}/6 {:>5.1} s] {what}", started.elapsed().as_secs_f64());
    };

    step(
        1,
        "generating the synthetic ship, branch and body scenes (seed 1)",
    );
    let synthetic = synthetic_inputs(1)?;
    for (_, scene) in &synthetic {
        scene.write(&out, &format!("scene_{}", scene.name))?;
        sonar_io::save_rgb_png(
            &scene.outlined(),
            out.join(format!("scene_{}_parts.png", scene.name)),
        )?;
    }
    step(
        2,
        "loading the real data (Scotsman XTF, 10 mannequin tiles)",
    );
    let real = real_inputs(&xtask::fixtures_dir())?;
    let inputs: Vec<&Input> = synthetic.iter().map(|(i, _)| i).chain(&real).collect();

    step(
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
        .map(|seed| -> Result<Vec<_>, Box<dyn std::error::Error>> {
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

    step(
        4,
        "AEKF-SLAM: four landmark sets, seed 1 and 50 Monte-Carlo seeds each",
    );
    let (detected, transforms) = detected_sets(&synthetic, &reports[..synthetic.len()])?;
    let slam = paper_sets()
        .into_iter()
        .chain(detected)
        .map(run_set)
        .collect::<Result<Vec<_>, _>>()?;
    for r in &slam {
        tables.push(r.table());
        std::fs::write(out.join(format!("{}.svg", r.set.id)), r.svg())?;
    }
    let mut summary = summary_table(&slam);
    summary.comment = transforms
        .iter()
        .map(|f| {
            format!(
                "{}: scale {:.2} (scene metres → paper metres), fit residual {:.2} m",
                f.scene,
                f.similarity.scale(),
                f.residual_m
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    summary.comment = format!(
        "Pixel-to-metre mapping (spec §10, ours): one similarity per scene puts its part centroids on the paper's true coordinates — {}.",
        summary.comment
    );
    tables.push(summary);

    step(
        5,
        &format!("timing each method, median of {repeats} runs per input"),
    );
    let mut timed = Vec::new();
    for (input, report) in inputs.iter().zip(&reports) {
        timed.push((report, timings(input, repeats)?));
    }
    tables.push(timing_table(&timed, repeats));

    step(6, "writing the report, CSV tables and pictures");
    let mut figures = Vec::new();
    for (input, report) in inputs.iter().zip(&reports) {
        let overlays = pictures(report, input, &out)?;
        if !report.name.starts_with("mannequin") {
            figures.extend(
                overlays
                    .into_iter()
                    .map(|(name, image)| (report.name.clone(), name, image)),
            );
        }
    }
    for t in &tables {
        t.write_csv(&out)?;
    }
    let claims = claims(&reports[..synthetic.len()], &sweep, &slam, &timed);
    let report = |figure_dir: &str, ext: &str| {
        let mut text = String::from(REPORT_HEAD);
        text.push_str(&claims);
        text.push('\n');
        text.push_str(&markdown(&tables));
        text.push_str("\n## Figures\n\n");
        for (_, scene) in &synthetic {
            text.push_str(&format!(
                "![{} scene with its ground-truth parts outlined]({figure_dir}scene_{}_parts.{ext})\n\n",
                scene.name, scene.name
            ));
        }
        for (input, name, _) in &figures {
            let method = if name.contains("improved_otsu") {
                "improved Otsu"
            } else {
                "maximum entropy"
            };
            text.push_str(&format!(
                "![{input}: Algorithm 2 regions and centroids on the {method} binary]({figure_dir}{name}.{ext})\n\n"
            ));
        }
        for r in &slam {
            text.push_str(&format!(
                "![loop map of seed 1, {}]({figure_dir}{}.svg)\n\n",
                r.table().title,
                r.set.id
            ));
        }
        text
    };
    let text = report("", "png");
    std::fs::write(out.join("report.md"), &text)?;
    print!("{text}");
    if docs {
        let dir = docs_dir().join("reproduction");
        std::fs::create_dir_all(&dir)?;
        for (_, scene) in &synthetic {
            scene.outlined().save_with_format(
                dir.join(format!("scene_{}_parts.jpg", scene.name)),
                image::ImageFormat::Jpeg,
            )?;
        }
        for (_, name, image) in &figures {
            image.save_with_format(dir.join(format!("{name}.jpg")), image::ImageFormat::Jpeg)?;
        }
        for r in &slam {
            std::fs::write(dir.join(format!("{}.svg", r.set.id)), r.svg())?;
        }
        std::fs::write(
            docs_dir().join("reproduction.md"),
            report("reproduction/", "jpg"),
        )?;
    }
    eprintln!(
        "\ndone in {:.1} s: {} inputs, {} tables; wrote {} (report.md, CSVs, PNGs, SVGs){}",
        started.elapsed().as_secs_f64(),
        inputs.len(),
        tables.len(),
        out.display(),
        if docs {
            " and docs/reproduction.md"
        } else {
            ""
        }
    );
    Ok(())
}

/// The report's opening: what it is and how to read it.
const REPORT_HEAD: &str = "# The paper, reproduced\n\n\
Yuan et al., \"An Improved Otsu Threshold Segmentation Method for Underwater SLAM-Based \
Navigation\" (Sensors 2016), regenerated by `cargo run --release -p xtask -- reproduce-paper`. \
Every table puts the paper's numbers (rows marked *paper*) beside ours. The paper's three images \
are not public: in their place we run the same steps on three synthetic scenes built to resemble \
them (`sim_world::scene`, seed 1, with exact part-level ground truth) and on real public sonar \
data (the Scotsman wreck XTF with its labelled hit; ten SDVDs mannequin side-scan tiles with \
masks). Where a number cannot be compared, the table's note says so. Everything but the timings \
is deterministic and pinned by snapshot tests (`cargo test -p xtask`).\n\n";

fn bench_peers_worker(args: &[String]) -> Result<(), Box<dyn std::error::Error>> {
    let [image, repeats] = args else {
        return Err("usage: bench-peers-worker IMAGE REPEATS".into());
    };
    let m = peers::measure_ours(image.as_ref(), repeats.parse()?)?;
    println!("{}", serde_json::to_string(&m)?);
    Ok(())
}

fn bench_peers(args: &[String]) -> Result<(), Box<dyn std::error::Error>> {
    let started = Instant::now();
    let mut images: Vec<PathBuf> = Vec::new();
    let (mut repeats, mut python, mut docs) = (None::<usize>, true, true);
    let mut it = args.iter().peekable();
    while let Some(arg) = it.next() {
        match arg.as_str() {
            "--images" => {
                while let Some(p) = it.next_if(|a| !a.starts_with("--")) {
                    images.push(p.into());
                }
                if images.is_empty() {
                    return Err("--images needs at least one image".into());
                }
            }
            "--repeats" => repeats = Some(it.next().ok_or("--repeats needs a number")?.parse()?),
            "--no-python" => python = false,
            "--no-docs" => docs = false,
            other => return Err(format!("unknown option `{other}`").into()),
        }
    }
    if cfg!(debug_assertions) {
        eprintln!("warning: a debug build; timings are only representative with --release");
    }
    let target = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/bench-peers");
    eprintln!(
        "[{:>5.1} s] preparing the images",
        started.elapsed().as_secs_f64()
    );
    let images = if images.is_empty() {
        peers::default_images(&target.join("images"))?
    } else {
        peers::given_images(&images)?
    };
    let (peers, note) = if python {
        eprintln!(
            "[{:>5.1} s] preparing the Python peers",
            started.elapsed().as_secs_f64()
        );
        match peers::PythonPeers::prepare(&target.join("venv")) {
            Ok(p) => (Some(p), String::new()),
            Err(why) => {
                eprintln!("Python peers unavailable ({why}); timing ours only");
                (None, format!("The peers did not run: {why}."))
            }
        }
    } else {
        (None, "The peers were not run (`--no-python`).".to_string())
    };
    let params = seg_otsu::ImprovedOtsuParams::preset(seg_otsu::Preset::HighResSss);
    let mut runs = Vec::new();
    for image in images {
        let n = repeats.unwrap_or(match image.megapixels() {
            m if m > 20.0 => 3,
            m if m > 4.0 => 5,
            _ => 7,
        });
        eprintln!(
            "[{:>5.1} s] {} ({:.1} Mpx), {n} runs per stage",
            started.elapsed().as_secs_f64(),
            image.name,
            image.megapixels()
        );
        let out = std::process::Command::new(std::env::current_exe()?)
            .arg("bench-peers-worker")
            .arg(&image.path)
            .arg(n.to_string())
            .output()?;
        if !out.status.success() {
            return Err(String::from_utf8_lossy(&out.stderr)
                .trim()
                .to_string()
                .into());
        }
        let ours: peers::Measurement = serde_json::from_slice(&out.stdout)?;
        let peer = |library: &str| {
            let p = peers.as_ref()?;
            match p.measure(library, &image.path, n, params.x, params.canny_high) {
                Ok(m) => Some(m),
                Err(e) => {
                    eprintln!("  {library}: {e}");
                    None
                }
            }
        };
        let (opencv, skimage) = (peer("opencv"), peer("skimage"));
        runs.push(peers::ImageRun {
            image,
            ours,
            opencv,
            skimage,
        });
    }
    let repeats = repeats.map_or(
        "7 (1 Mpx and below), 5 (8 Mpx) or 3 (40 Mpx)".to_string(),
        |n| n.to_string(),
    );
    let command = format!(
        "cargo run -p xtask --release -- bench-peers {}",
        args.join(" ")
    );
    let section = peers::report(&runs, &repeats, command.trim_end(), &note);
    print!("{section}");
    if docs {
        let path = docs_dir().join("PERFORMANCE.md");
        let doc = std::fs::read_to_string(&path)?;
        std::fs::write(&path, peers::splice(&doc, &section))?;
        eprintln!("\nupdated {}", path.display());
    }
    eprintln!("done in {:.1} s", started.elapsed().as_secs_f64());
    Ok(())
}
