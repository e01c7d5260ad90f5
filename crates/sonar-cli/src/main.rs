//! `sonar-landmarks`: detect landmarks in sonar images and recordings.

mod choice;
mod detect;
mod error;
mod inspect;

use clap::{Parser, Subcommand};

/// Image-sized buffers are allocated and freed per stage; glibc returns those above 32 MB to
/// the kernel each time and the next stage page-faults them in again. mimalloc keeps them.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;
use detect::{DetectOptions, Row, detect_file};
use error::CliError;
use rayon::prelude::*;
use sim_world::scene::ScenePreset;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Detect landmarks (object centroids) in side-scan and forward-looking sonar data.
///
/// Reads XTF side-scan recordings, Sound Metrics ARIS recordings and images (PNG, JPEG, TIFF,
/// PGM; 8, 16 or 32-bit float). Segments them with the improved Otsu of Yuan et al. (2016) or
/// any other method of the workspace, cleans the binary with the paper's morphology
/// (Algorithm 2) and reports every region with its centroid and box.
#[derive(Parser)]
#[command(name = "sonar-landmarks", version, about, long_about, after_help = EXAMPLES)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

const EXAMPLES: &str = "Examples:
  sonar-landmarks detect survey.xtf --channel starboard --overlay out/
  sonar-landmarks detect tiles/ --method max-entropy --preset low-res-sss --json
  sonar-landmarks inspect survey.xtf
  sonar-landmarks waterfall survey.xtf --out waterfall.png
  sonar-landmarks simulate ship --seed 3 --out scenes/

Exit status: 0 when every input was processed, 1 when any failed (each failure is named on
standard error and the others are still processed), 2 for usage errors.";

#[derive(Subcommand)]
enum Command {
    /// Detect regions and centroids in every input; write CSV (default) or JSON.
    Detect {
        /// Files, directories (their sonar and image files) or glob patterns.
        #[arg(required = true)]
        inputs: Vec<String>,
        #[command(flatten)]
        options: DetectOptions,
        /// Write JSON instead of CSV.
        #[arg(long)]
        json: bool,
        /// Write to this file instead of standard output.
        #[arg(long, short)]
        output: Option<PathBuf>,
    },
    /// Describe what a file holds (format, channels, pings or frames, sizes, time span,
    /// navigation extent, packet counts).
    Inspect {
        /// The file.
        input: PathBuf,
    },
    /// Write the 8-bit picture of a recording: an XTF waterfall (port | starboard) or an ARIS
    /// frame as a fan.
    Waterfall {
        /// The file.
        input: PathBuf,
        /// Output PNG.
        #[arg(long)]
        out: PathBuf,
        /// ARIS: frame to draw.
        #[arg(long, default_value_t = 0)]
        frame: usize,
    },
    /// Write a synthetic sonar scene with exact ground truth: the 8-bit image, the part label
    /// image, the shadow mask, the parts as CSV and an overlay with the parts outlined.
    Simulate {
        /// The scene: a preset of `sim_world::scene`.
        #[arg(value_parser = choice::parser::<ScenePreset>())]
        preset: ScenePreset,
        /// Seed; the same seed gives the same scene on every machine.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Output directory (created if needed).
        #[arg(long)]
        out: PathBuf,
    },
}

/// Files named by `inputs`: files as given, directories by their sonar/image files (sorted),
/// glob patterns expanded. A name that matches nothing is reported as missing.
fn expand(inputs: &[String]) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for input in inputs {
        let path = PathBuf::from(input);
        if path.is_dir() {
            let mut files: Vec<PathBuf> = std::fs::read_dir(&path)
                .into_iter()
                .flatten()
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.is_file() && sonar_io::InputKind::is_supported(p))
                .collect();
            files.sort();
            out.extend(files);
        } else if input.contains(['*', '?', '[']) {
            let matched: Vec<PathBuf> = glob::glob(input)
                .into_iter()
                .flatten()
                .filter_map(Result::ok)
                .collect();
            if matched.is_empty() {
                out.push(path);
            }
            out.extend(matched);
        } else {
            out.push(path);
        }
    }
    out
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli.command) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("sonar-landmarks: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(command: Command) -> Result<ExitCode, CliError> {
    match command {
        Command::Inspect { input } => {
            print!("{}", inspect::inspect(&input)?);
            Ok(ExitCode::SUCCESS)
        }
        Command::Waterfall { input, out, frame } => {
            let image = inspect::waterfall(&input, frame)?;
            sonar_io::save_gray_png(&image, &out)?;
            eprintln!(
                "sonar-landmarks: wrote {} ({} × {})",
                out.display(),
                image.width(),
                image.height()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Simulate { preset, seed, out } => {
            let scene = preset.generate(seed)?;
            let stem = format!("{}_seed{seed}", preset.name());
            scene.write(&out, &stem)?;
            let overlay = out.join(format!("{stem}_parts_outlined.png"));
            sonar_io::save_rgb_png(&scene.outlined(), &overlay)?;
            eprintln!(
                "sonar-landmarks: wrote {stem}.png, {stem}_labels.png, {stem}_shadow.png, {stem}_parts.csv and {stem}_parts_outlined.png to {} ({} parts)",
                out.display(),
                scene.parts.len()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Detect {
            inputs,
            options,
            json,
            output,
        } => detect(&inputs, &options, json, output.as_deref()),
    }
}

/// `detect`: every input in parallel, a row per region, a line per failed input.
fn detect(
    inputs: &[String],
    options: &DetectOptions,
    json: bool,
    output: Option<&Path>,
) -> Result<ExitCode, CliError> {
    if let Some(dir) = &options.overlay {
        std::fs::create_dir_all(dir).map_err(|source| CliError::Write {
            path: dir.clone(),
            source,
        })?;
    }
    let files = expand(inputs);
    let start = std::time::Instant::now();
    let bar = indicatif::ProgressBar::new(files.len() as u64);
    if !std::io::stderr().is_terminal() {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let results: Vec<Result<Vec<Row>, CliError>> = files
        .par_iter()
        .map(|f| {
            let r = detect_file(f, options);
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    let mut rows = Vec::new();
    let mut failed = 0;
    for result in results {
        match result {
            Ok(r) => rows.extend(r),
            Err(e) => {
                failed += 1;
                eprintln!("sonar-landmarks: {e}");
            }
        }
    }
    write_rows(&rows, json, output)?;
    let landmarks = rows.iter().filter(|r| r.landmark).count();
    eprintln!(
        "sonar-landmarks: {} inputs, {} regions ({landmarks} landmarks), {failed} failed, in {:.2} s",
        files.len(),
        rows.len(),
        start.elapsed().as_secs_f64()
    );
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

fn write_rows(rows: &[Row], json: bool, output: Option<&Path>) -> Result<(), CliError> {
    let path = output.unwrap_or(Path::new("<stdout>")).to_path_buf();
    let write_error = |source| CliError::Write {
        path: path.clone(),
        source,
    };
    let mut sink: Box<dyn std::io::Write> = match output {
        Some(p) => Box::new(std::fs::File::create(p).map_err(write_error)?),
        None => Box::new(std::io::stdout().lock()),
    };
    if json {
        serde_json::to_writer_pretty(&mut sink, rows).map_err(|e| write_error(e.into()))?;
        writeln!(sink).map_err(write_error)
    } else {
        let csv_error = |source| CliError::Csv {
            path: path.clone(),
            source,
        };
        let mut writer = csv::Writer::from_writer(sink);
        for row in rows {
            writer.serialize(row).map_err(csv_error)?;
        }
        writer.flush().map_err(write_error)
    }
}
