//! `sonar-landmarks`: detect landmarks in sonar images and recordings.

mod batch;
mod choice;
mod detect;
mod error;
mod formats;
mod inspect;
mod output;
mod spill;

use clap::{Parser, Subcommand};
use detect::{DetectOptions, Detected, detect_file};
use error::CliError;
use rayon::prelude::*;
use sim_world::scene::ScenePreset;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Detect landmarks (object centroids) in side-scan and forward-looking sonar data.
///
/// Reads XTF side-scan recordings, Sound Metrics ARIS recordings, Blueprint Oculus pings as
/// the sonar sends them (.raw) and images (PNG, JPEG, TIFF, PGM; 8, 16 or 32-bit float).
/// Segments them with the improved Otsu of Yuan et al. (2016) or any other method of the
/// workspace, cleans the binary with the paper's morphology (Algorithm 2) and reports every
/// region with its centroid and box.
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
  sonar-landmarks waterfall survey.xtf -o waterfall.png
  sonar-landmarks simulate ship --seed 3 -o scenes/

Each input is processed on its own: a failure (or, should one remain, a crash) costs only that
input, is listed with its cause at the end, and every other input's rows are still written.
A truncated or corrupt recording is used up to its damage, with a warning giving the byte
offset (--strict refuses it). Outputs are written to a temporary file and renamed, and never
over an input.

Exit status: 0 when every input was processed, 1 when any failed or nothing at all was
processed, 2 for usage errors.";

/// What each output column means (`detect --help`).
const COLUMNS: &str = "Columns (CSV header; the same fields in JSON):
  file, source         the input, and which image of it (image, port, starboard, frame N:
                       an ARIS frame or an Oculus ping)
  area                 region area, pixels
  centroid_x/_y        centroid, 0-based pixels (XTF: sample and ping index)
  bbox_x/_y/_w/_h      bounding box: left, top, width, height
  landmark             reported as a detection: area >= 4 x (x for the default method on
                       fls) and, for the default method, a box at least 4 pixels on each
                       side (--min-thickness); not rejected by local contrast, not a
                       fragment merged into its echo's strongest (XTF: and clear of the
                       water column, unless --keep-water-column)
  water_column         XTF: the region lies in or touches the water column
  contrast             the region's mean against the seabed around it, in units of the
                       seabed's speckle spread (local contrast: a score to rank detections
                       by; 0 when less seabed than a quarter of the region's area is around
                       it); empty unless measured (the default method, or --min-contrast)
  level                threshold level used, in [0, 1]
  method, preset       the segmentation method and the parameter preset
  x                    Algorithm 2's area opening, pixels (--open-area)
  t                    improved Otsu: the Otsu level T, in [0, 1]
  n_x                  improved Otsu: N_x, small edge contours counted
  limit                improved Otsu: the limit (--limit); the rule fires when n_x > limit
  fired                improved Otsu: whether the threshold was refined
  t_star_j, t_star     improved Otsu: T* on the power-law scale J = I^gamma, and on the
                       original scale (= level)
  gamma                improved Otsu: the power-law exponent (--gamma)
  ping                 XTF: ping number of the centroid's row
  across_track_m       XTF: ground distance from nadir, m (port negative; flat seafloor)
  latitude, longitude  XTF: centroid position, degrees (flat seafloor, after the layback)
  range_extent_m       XTF, ARIS, Oculus: size along the range direction, m (side-scan:
                       across track, flat seafloor; forward-looking: along the beams)
  cross_range_extent_m XTF, ARIS, Oculus: size across it, m (side-scan: along track, from
                       the pings' navigation; forward-looking: across the beams at the
                       region's range)
The improved-Otsu columns are empty for other methods.
Rows: inputs in order, each image's in file order; of one image, its landmarks first, then
the regions not reported, each group in Algorithm 2's order.";

#[derive(Subcommand)]
enum Command {
    /// Detect regions and centroids in every input; write CSV (default), JSON, GeoJSON or KML.
    #[command(after_help = COLUMNS)]
    Detect {
        /// Files, directories (their sonar and image files) or glob patterns.
        #[arg(required = true)]
        inputs: Vec<String>,
        #[command(flatten)]
        options: Box<DetectOptions>,
        /// Output format [default: from the -o extension (.csv, .json, .geojson, .kml), else
        /// csv].
        #[arg(long, value_enum)]
        format: Option<formats::Format>,
        /// Short for --format json.
        #[arg(long, conflicts_with = "format")]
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
    /// Write the 8-bit picture of a recording: an XTF waterfall (port | starboard), or an ARIS
    /// frame or Oculus ping as a fan.
    Waterfall {
        /// The file.
        input: PathBuf,
        /// Output picture; the format follows the extension (.png, .jpg, .tif, .pgm).
        #[arg(short, long, alias = "out")]
        output: PathBuf,
        /// ARIS, Oculus: frame (ping) to draw.
        #[arg(long, default_value_t = 0)]
        frame: usize,
        /// XTF: a north-up mosaic of the line on the Earth (flat-seafloor ground range placed
        /// from the ping navigation), with a world file beside the picture (.pgw, .jgw, .tfw)
        /// so that GIS tools place it.
        #[arg(long)]
        georef: bool,
        /// With --georef: metres per pixel [default: the coarser of the across-track sample
        /// spacing and the distance between pings].
        #[arg(long, requires = "georef")]
        resolution: Option<f64>,
        /// With --georef: mark the landmarks that `detect` reports (default options) on the
        /// mosaic, in colour.
        #[arg(long, requires = "georef")]
        detections: bool,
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
        #[arg(short, long, alias = "out")]
        output: PathBuf,
    },
}

/// Files named by `inputs`: files as given, directories by their sonar and image files
/// (sorted), glob patterns expanded; with a warning for each directory or pattern that names
/// nothing. A plain name that does not exist stays, to be reported as missing.
/// The warning for a directory `input` (at `path`) that holds no supported file, pointing at
/// its subdirectories when it has some: a dataset sorted into class folders holds its images
/// one level down, and directories are not searched recursively.
fn no_files_in(input: &str, path: &Path) -> String {
    let subdirectories = std::fs::read_dir(path)
        .into_iter()
        .flatten()
        .filter(|e| e.as_ref().is_ok_and(|e| e.path().is_dir()))
        .count();
    let hint = |which: &str| {
        format!("; {which} not searched (a pattern such as `{input}/*/*` names their files)")
    };
    let searched = match subdirectories {
        0 => String::new(),
        1 => hint("its subdirectory is"),
        n => hint(&format!("its {n} subdirectories are")),
    };
    format!(
        "{input}: no supported files in this directory (.{}){searched}",
        sonar_io::SUPPORTED_EXTENSIONS.join(", .")
    )
}

fn expand(inputs: &[String]) -> (Vec<PathBuf>, Vec<String>) {
    let (mut out, mut warnings) = (Vec::new(), Vec::new());
    for input in inputs {
        let path = PathBuf::from(input);
        if path.is_dir() {
            let mut files: Vec<PathBuf> = std::fs::read_dir(&path)
                .into_iter()
                .flatten()
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.is_file() && sonar_io::InputKind::is_supported(p))
                .collect();
            if files.is_empty() {
                warnings.push(no_files_in(input, &path));
            }
            files.sort();
            out.extend(files);
        } else if input.contains(['*', '?', '[']) {
            let matched: Vec<PathBuf> = glob::glob(input)
                .into_iter()
                .flatten()
                .filter_map(Result::ok)
                .collect();
            if matched.is_empty() {
                warnings.push(format!("{input}: the pattern matches no file"));
            }
            out.extend(matched);
        } else {
            out.push(path);
        }
    }
    (out, warnings)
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
        Command::Waterfall {
            input,
            output: out,
            georef: true,
            resolution,
            detections,
            ..
        } => {
            output::check_output(&out, std::slice::from_ref(&input))?;
            inspect::write_mosaic(&input, &out, resolution, detections)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Waterfall {
            input,
            output: out,
            frame,
            ..
        } => {
            output::check_output(&out, std::slice::from_ref(&input))?;
            let image = inspect::waterfall(&input, frame)?;
            output::save_picture(&image.clone().into(), &out)?;
            eprintln!(
                "sonar-landmarks: wrote {} ({} × {})",
                out.display(),
                image.width(),
                image.height()
            );
            Ok(ExitCode::SUCCESS)
        }
        Command::Simulate {
            preset,
            seed,
            output: out,
        } => {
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
            format,
            json,
            output,
        } => {
            let format = match (json, format) {
                (true, _) => formats::Format::Json,
                (false, Some(f)) => f,
                (false, None) => output
                    .as_deref()
                    .and_then(formats::Format::of_path)
                    .unwrap_or(formats::Format::Csv),
            };
            detect(&inputs, &options, format, output.as_deref())
        }
    }
}

/// `detect`: every input in parallel within the memory budget, each in isolation; a row per
/// region, a warning per damaged or empty input, and the failures listed at the end.
fn detect(
    inputs: &[String],
    options: &DetectOptions,
    format: formats::Format,
    output: Option<&Path>,
) -> Result<ExitCode, CliError> {
    options.validate()?;
    let (files, mut warnings) = expand(inputs);
    let mut options = options.clone();
    if files.len() == 1 {
        options.image_threads = options
            .image_threads
            .or(std::thread::available_parallelism().ok());
    }
    let options = &options;
    options.check()?;
    warnings.extend(options.warnings());
    for w in &warnings {
        eprintln!("sonar-landmarks: warning: {w}");
    }
    if files.is_empty() {
        return Err(CliError::NoInput {
            why: format!("{} names no file", inputs.join(" ")),
        });
    }
    if let Some(path) = output {
        output::check_output(path, &files)?;
    }
    if let Some(dir) = &options.overlay {
        std::fs::create_dir_all(dir).map_err(|source| CliError::Write {
            path: dir.clone(),
            source,
        })?;
    }
    let start = std::time::Instant::now();
    let results = run_batch(&files, options);
    let (mut spills, mut failures, mut images, mut records) = (Vec::new(), Vec::new(), 0, 0);
    for result in results {
        match result {
            Ok(found) => {
                for w in &found.warnings {
                    eprintln!("sonar-landmarks: warning: {w}");
                }
                images += found.images;
                records += found.records;
                spills.push(found.rows);
            }
            Err(message) => failures.push(message),
        }
    }
    let path = output.unwrap_or(Path::new("<stdout>"));
    output::write_to(output, |sink| {
        format.write(spills.iter().flat_map(spill::Spill::rows), sink, path)
    })?;
    let landmarks: usize = spills.iter().map(spill::Spill::landmarks).sum();
    let regions: usize = spills.iter().map(spill::Spill::len).sum();
    let seconds = start.elapsed().as_secs_f64();
    let rate = if records > 0 {
        format!(
            ", {records} pings or frames at {:.0}/s",
            records as f64 / seconds
        )
    } else {
        String::new()
    };
    let memory = batch::peak_memory_bytes().map_or(String::new(), |b| {
        format!(", peak memory {:.1} MiB", b as f64 / f64::from(1 << 20))
    });
    eprintln!(
        "sonar-landmarks: {} inputs, {images} images, {} regions ({landmarks} landmarks), {} failed, in {seconds:.2} s{rate}{memory}",
        files.len(),
        regions,
        failures.len(),
    );
    if !failures.is_empty() {
        eprintln!("sonar-landmarks: these inputs failed:");
        for f in &failures {
            eprintln!("  {f}");
        }
    }
    if images == 0 && failures.is_empty() {
        eprintln!("sonar-landmarks: nothing was processed");
    }
    Ok(if failures.is_empty() && images > 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

/// Each file's detections or its failure message, in input order.
fn run_batch(files: &[PathBuf], options: &DetectOptions) -> Vec<Result<Detected, String>> {
    let stems = output::unique_stems(files);
    let budget = batch::Budget::new(options.max_memory.unwrap_or_else(batch::default_budget));
    let bytes_per_pixel = options.peak_bytes_per_pixel();
    let bar = indicatif::ProgressBar::new(files.len() as u64);
    if !std::io::stderr().is_terminal() {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} inputs {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    // Long XTF lines come in windows: say how far into the line the last window reached.
    let progress = |file: &Path, rows: usize| {
        let name = file
            .file_name()
            .map(|n| n.to_string_lossy())
            .unwrap_or_default();
        bar.set_message(format!("{name}: {rows} pings or rows done"));
    };
    let results = files
        .par_iter()
        .zip(&stems)
        .map(|(file, stem)| {
            let result = budget.run(batch::estimate(file, bytes_per_pixel), || {
                batch::isolated(file, || detect_file(file, options, stem, &progress))
            });
            bar.inc(1);
            result
        })
        .collect();
    bar.finish_and_clear();
    results
}
