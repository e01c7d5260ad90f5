//! `detect`: the detector's findings in every input, as rows.

use crate::choice;
use crate::error::CliError;
use crate::spill::{Spill, SpillWriter};
use serde::{Deserialize, Serialize};
use sonar_detect::{
    Channels, Detection, Detector, DetectorFlags, ImageDetections, ImprovedOtsuParams, InputKind,
    Method, Overrides, Preset, ReadOptions, RuleDecision, default_preset,
};
use std::path::{Path, PathBuf};

/// Options shared by every input of a `detect` run (also its command-line flags).
#[derive(Clone, Debug, clap::Args)]
pub struct DetectOptions {
    /// Segmentation method. The default, recommended, scored best on the real sonar the
    /// project has (docs/DETECTION.md), by preset: fls redraws a fan image in range × bearing
    /// cells (--fan-cells), flattens the frame in range and bearing, thresholds with maximum
    /// entropy, opens at 140 pixels or cells (--open-area) with every region left a landmark,
    /// and rejects regions under 1.25 seabed spreads of local contrast;
    /// low-res-sss thresholds with maximum entropy, high-res-sss with the size-free improved
    /// Otsu (600 per megapixel), both at the preset's x and rejecting regions under 1 spread
    /// (--min-contrast changes it) and segmenting a tile without its zero padding
    /// (--crop-padding). On every preset it reports one landmark per echo (--merge-fraction,
    /// --merge-reach). improved-otsu is the paper's exact method.
    #[arg(long, value_parser = choice::parser::<Method>(), default_value_t = Method::default())]
    pub method: Method,
    /// The paper's parameter preset (sets x for the area opening and the improved Otsu's limit
    /// and Canny threshold). Default: fls for ARIS and Oculus recordings, high-res-sss otherwise.
    #[arg(long, value_parser = choice::parser::<Preset>())]
    pub preset: Option<Preset>,
    /// The detector's own settings (opening, contrast, flattening, cells, merging, …).
    #[command(flatten)]
    pub detector: DetectorFlags,
    /// The old name of --open-area (it sets the opening, not the landmark size).
    #[arg(long, hide = true)]
    pub min_area: Option<u64>,
    /// Improved Otsu: refine the threshold when more than this many small edge contours (N_x)
    /// are found, overriding the preset's limit.
    #[arg(long)]
    pub limit: Option<usize>,
    /// Improved Otsu: Canny's high threshold on the smoothed Otsu binary (low = 0.4 × high),
    /// overriding the preset's.
    #[arg(long)]
    pub canny_high: Option<f64>,
    /// Improved Otsu: the power-law exponent γ applied before the refined threshold (1 turns
    /// it off); the paper's 1.415 by default.
    #[arg(long)]
    pub gamma: Option<f64>,
    /// Improved Otsu: a size-free rule, refining when N_x exceeds this many per megapixel of
    /// the image (replaces --limit; size-free-otsu uses 600 unless this is given).
    #[arg(long)]
    pub limit_per_mpx: Option<f64>,
    /// Beyond the paper: where the pixel size is known (XTF, ARIS, Oculus), report only regions
    /// whose larger extent on the seabed is at least this many metres. Off by default.
    #[arg(long)]
    pub min_size_m: Option<f64>,
    /// Beyond the paper: where the pixel size is known (XTF, ARIS, Oculus), report only regions
    /// whose larger extent on the seabed is at most this many metres. Off by default.
    #[arg(long)]
    pub max_size_m: Option<f64>,
    /// Threads for one input: an XTF window's two channels side by side, and row bands of an
    /// image (the improved Otsu's Canny and N_x, Algorithm 2's labelling and bridge); the
    /// result is the same for every count. Default: every core when there is one input, else 1, since several inputs
    /// already run in parallel.
    #[arg(long, value_name = "N")]
    pub image_threads: Option<std::num::NonZeroUsize>,
    /// XTF: which side-scan channels.
    #[arg(long, value_parser = choice::parser::<Channels>(), default_value = "both")]
    pub channel: Channels,
    /// XTF: resample to flat-seafloor ground range before segmenting.
    #[arg(long)]
    pub slant_correct: bool,
    /// XTF: segment lines in along-track windows of this many pings, each with its own 8-bit
    /// mapping and threshold, holding one window in memory; 0 segments the whole line as one
    /// image (the paper's way, memory growing with the line).
    #[arg(long, default_value_t = 1024)]
    pub window_pings: usize,
    /// XTF: pings shared by consecutive windows; an object in the overlap is reported once,
    /// by the window whose core holds its centroid. Make it longer than the largest target.
    #[arg(long, default_value_t = 256)]
    pub window_overlap: usize,
    /// XTF: keep regions in or touching the water column (nadir to the first bottom return)
    /// as landmarks; by default they never are.
    #[arg(long)]
    pub keep_water_column: bool,
    /// ARIS, Oculus: one frame or ping (0-based) instead of all.
    #[arg(long)]
    pub frame: Option<usize>,
    /// Write a PNG overlay of boxes and centroids per image into this directory (created if
    /// needed); inputs with the same file name get `-2`, `-3`, … appended.
    #[arg(long)]
    pub overlay: Option<PathBuf>,
    /// Refuse truncated or corrupt recordings. By default every complete ping or frame before
    /// the damage is used, with a warning that gives the byte offset.
    #[arg(long)]
    pub strict: bool,
    /// The largest image (width × height) decoded; larger ones fail before any pixel memory is
    /// allocated.
    #[arg(long, default_value_t = 1 << 28)]
    pub max_pixels: u64,
    /// Memory budget for the inputs processed at once, in bytes or with a K, M or G suffix
    /// (e.g. 8G); an input larger than the budget runs alone [default: half the machine's
    /// memory].
    #[arg(long, value_parser = parse_bytes)]
    pub max_memory: Option<u64>,
}

/// `8G`, `512M`, `64K` or plain bytes.
fn parse_bytes(text: &str) -> Result<u64, String> {
    let (digits, unit) = match text.char_indices().find(|(_, c)| !c.is_ascii_digit()) {
        Some((i, _)) => text.split_at(i),
        None => (text, ""),
    };
    let shift = match unit.to_ascii_uppercase().trim_end_matches(['B', 'I']) {
        "" => 0,
        "K" => 10,
        "M" => 20,
        "G" => 30,
        "T" => 40,
        _ => {
            return Err(format!(
                "`{text}`: expected bytes with an optional K, M, G or T"
            ));
        }
    };
    let n: u64 = digits
        .parse()
        .map_err(|_| format!("`{text}`: expected a whole number of bytes"))?;
    n.checked_mul(1 << shift)
        .filter(|&b| b > 0)
        .ok_or_else(|| format!("`{text}`: must be more than 0 and fit in 64 bits"))
}

impl DetectOptions {
    /// The detector for an input of `kind`.
    fn detector(&self, kind: InputKind) -> Result<Detector, CliError> {
        let preset = self.preset.unwrap_or_else(|| default_preset(kind));
        let mut params = ImprovedOtsuParams::preset(preset);
        params.limit = self.limit.unwrap_or(params.limit);
        params.canny_high = self.canny_high.unwrap_or(params.canny_high);
        params.gamma = self.gamma.unwrap_or(params.gamma);
        params.limit_per_megapixel = self.limit_per_mpx.or(params.limit_per_megapixel);
        params.threads = self.image_threads.map_or(1, std::num::NonZeroUsize::get);
        let size_limits_m = (self.min_size_m.is_some() || self.max_size_m.is_some()).then(|| {
            (
                self.min_size_m.unwrap_or(0.0),
                self.max_size_m.unwrap_or(f64::INFINITY),
            )
        });
        let overrides = Overrides {
            open_area: self.detector.open_area.or(self.min_area),
            size_limits_m,
            ..self.detector.overrides()
        };
        Ok(Detector::new(self.method, preset)
            .with_params(params)
            .with_overrides(&overrides)?)
    }

    /// Checks every setting once, before any input is read, for each kind of input: a bad
    /// flag is one error, not the same failure for every input.
    pub fn check(&self) -> Result<(), CliError> {
        for kind in InputKind::ALL {
            self.detector(kind)?
                .params()
                .validate()
                .map_err(sonar_detect::Error::from)?;
        }
        Ok(())
    }

    /// The detector's peak memory per pixel, for the batch's budget (the preset does not
    /// change it; options that make no detector fail in [`DetectOptions::check`] first).
    pub fn peak_bytes_per_pixel(&self) -> u64 {
        self.detector(InputKind::Image)
            .map_or(0, |d| d.peak_bytes_per_pixel())
    }

    /// Refuses option values that cannot work together, before any input is read.
    pub fn validate(&self) -> Result<(), CliError> {
        if self.window_pings > 0 && self.window_overlap >= self.window_pings {
            return Err(CliError::Options(format!(
                "--window-overlap {} must be less than --window-pings {}",
                self.window_overlap, self.window_pings
            )));
        }
        Ok(())
    }

    /// Warnings about the options themselves (deprecated names).
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        if self.min_area.is_some() {
            w.push("--min-area is now --open-area (it sets Algorithm 2's area opening; landmarks are regions of at least 4 × it)".to_string());
        }
        w
    }

    fn read_options(&self) -> ReadOptions {
        ReadOptions {
            channels: self.channel,
            slant_correct: self.slant_correct,
            frame: self.frame,
            strict: self.strict,
            keep_water_column: self.keep_water_column,
            window: (self.window_pings > 0).then_some(sonar_detect::WindowSpec {
                size: self.window_pings,
                overlap: self.window_overlap,
            }),
            max_pixels: Some(self.max_pixels),
        }
    }
}

/// One region of one image.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Row {
    /// Input file.
    pub file: String,
    /// `image`, `port`, `starboard` or `frame N`.
    pub source: String,
    /// Region area, pixels.
    pub area: u64,
    /// Centroid column (XTF: sample), 0-based.
    pub centroid_x: f64,
    /// Centroid row (XTF: ping index in the file), 0-based.
    pub centroid_y: f64,
    /// Bounding box: leftmost column, 0-based.
    pub bbox_x: usize,
    /// Bounding box: top row, 0-based.
    pub bbox_y: usize,
    /// Bounding box width, pixels.
    pub bbox_w: usize,
    /// Bounding box height, pixels.
    pub bbox_h: usize,
    /// Whether the region is reported as a detection: it passes the landmark rule (area ≥ 4·x,
    /// ≥ x for the default method on fls; for the default method, a box at least
    /// --min-thickness on each side), no rejection step took it for clutter, it is not
    /// a fragment merged into a stronger one of its echo (--merge-fraction), and (XTF) it lies
    /// clear of the water column.
    pub landmark: bool,
    /// XTF: whether the region lies in or touches the water column.
    pub water_column: bool,
    /// Local contrast: the region's mean against the seabed around it, in units of the
    /// seabed's speckle spread; a score to rank detections by. Empty when the method does not
    /// measure it (the default does; other methods with --min-contrast).
    pub contrast: Option<f64>,
    /// Threshold level used, in [0, 1].
    pub level: f64,
    /// Segmentation method.
    pub method: String,
    /// Parameter preset.
    pub preset: String,
    /// Algorithm 2's area opening x, pixels (landmarks have at least 4·x; x for the default
    /// method on fls).
    pub x: u64,
    /// Improved Otsu: the Otsu level T, in [0, 1].
    pub t: Option<f64>,
    /// Improved Otsu: N_x, the small edge contours counted.
    pub n_x: Option<usize>,
    /// Improved Otsu: the limit N_x is compared with.
    pub limit: Option<usize>,
    /// Improved Otsu: whether N_x > limit, so that T was refined.
    pub fired: Option<bool>,
    /// Improved Otsu: T* on the power-law scale J = I^γ, in [0, 1].
    pub t_star_j: Option<f64>,
    /// Improved Otsu: T* on the original scale, in [0, 1] (the `level`).
    pub t_star: Option<f64>,
    /// Improved Otsu: the power-law exponent γ.
    pub gamma: Option<f64>,
    /// XTF: ping number of the centroid's row.
    pub ping: Option<u32>,
    /// XTF: across-track ground distance from nadir, m (port negative).
    pub across_track_m: Option<f64>,
    /// XTF: centroid latitude, degrees (flat seafloor, after the towfish layback).
    pub latitude: Option<f64>,
    /// XTF: centroid longitude, degrees.
    pub longitude: Option<f64>,
    /// XTF, ARIS and Oculus: extent along the range direction, m (side-scan: across track).
    pub range_extent_m: Option<f64>,
    /// XTF, ARIS and Oculus: extent across it, m (side-scan: along track, from the navigation).
    pub cross_range_extent_m: Option<f64>,
}

impl Row {
    /// The CSV header, in field order (written even when there are no rows).
    pub const COLUMNS: [&'static str; 29] = [
        "file",
        "source",
        "area",
        "centroid_x",
        "centroid_y",
        "bbox_x",
        "bbox_y",
        "bbox_w",
        "bbox_h",
        "landmark",
        "water_column",
        "contrast",
        "level",
        "method",
        "preset",
        "x",
        "t",
        "n_x",
        "limit",
        "fired",
        "t_star_j",
        "t_star",
        "gamma",
        "ping",
        "across_track_m",
        "latitude",
        "longitude",
        "range_extent_m",
        "cross_range_extent_m",
    ];

    fn new(file: &str, source: &str, d: &Detection, how: &How) -> Self {
        let r = &d.region;
        let rule = how.rule;
        let (centroid_x, centroid_y) = r.centroid();
        let position = d.georef.and_then(|g| g.position);
        Row {
            file: file.to_string(),
            source: source.to_string(),
            area: r.area,
            centroid_x,
            centroid_y,
            bbox_x: r.min_x,
            bbox_y: r.min_y,
            bbox_w: r.width(),
            bbox_h: r.height(),
            landmark: d.landmark,
            water_column: d.in_water_column,
            contrast: d.contrast,
            level: how.level,
            method: how.method.to_string(),
            preset: how.preset.to_string(),
            x: how.open_area,
            t: rule.map(|r| r.otsu),
            n_x: rule.map(|r| r.small_contours),
            limit: rule.map(|r| r.limit),
            fired: rule.map(|r| r.fired),
            t_star_j: rule.map(|r| r.refined_on_power_scale),
            t_star: rule.map(|r| r.refined_on_original),
            gamma: rule.map(|r| r.gamma),
            ping: d.georef.map(|g| g.ping),
            across_track_m: d.georef.map(|g| g.across_track_m),
            latitude: position.map(|p| p.0),
            longitude: position.map(|p| p.1),
            range_extent_m: d.extent.map(|e| e.range_m),
            cross_range_extent_m: d.extent.and_then(|e| e.cross_range_m),
        }
    }
}

/// How one image was segmented: the row fields every region of it shares.
struct How {
    method: Method,
    preset: Preset,
    open_area: u64,
    level: f64,
    rule: Option<RuleDecision>,
}

/// What `detect` found in one input.
pub struct Detected {
    /// One row per region, on disk until the batch is written.
    pub rows: Spill,
    /// Said on standard error: damage, pings without ground range, nothing to detect.
    pub warnings: Vec<String>,
    /// Images segmented.
    pub images: usize,
    /// XTF pings, ARIS frames or Oculus pings read.
    pub records: usize,
}

/// Detects regions in one input file: its rows, what to warn about, and an overlay per image
/// (named `overlay_stem`) when asked; `progress` hears of the rows (XTF pings) done after each
/// image.
pub fn detect_file(
    path: &Path,
    options: &DetectOptions,
    overlay_stem: &str,
    progress: &(dyn Fn(&Path, usize) + Sync),
) -> Result<Detected, CliError> {
    let file = path.display().to_string();
    let kind = InputKind::of(path);
    let detector = options.detector(kind)?;
    let mut rows = SpillWriter::new()?;
    let report = detector.detect_file(path, &options.read_options(), |found| {
        let source = found.source.to_string();
        progress(path, found.first_row + found.image.height() as usize);
        if let Some(dir) = &options.overlay {
            write_overlay(dir, overlay_stem, &source, &found)?;
        }
        let how = How {
            method: detector.method(),
            preset: detector.preset(),
            open_area: detector.open_area(),
            level: found.segmentation.level,
            rule: found.segmentation.rule,
        };
        // Landmarks first: a reader who takes the first row on an object as its detection
        // (spec §8's "first centroid per part") then never takes a rejected fragment of it.
        let of_kind = |landmark: bool| {
            found
                .detections
                .iter()
                .filter(move |d| d.landmark == landmark)
        };
        for d in of_kind(true).chain(of_kind(false)) {
            rows.push(&Row::new(&file, &source, d, &how))?;
        }
        Ok::<(), CliError>(())
    });
    let report = match report {
        Ok(report) => report,
        Err(CliError::Detect(e @ sonar_detect::Error::NothingToDetect { .. })) => {
            return Ok(Detected {
                rows: rows.finish()?,
                warnings: vec![e.to_string()],
                images: 0,
                records: 0,
            });
        }
        Err(e) => return Err(e),
    };
    let mut warnings = Vec::new();
    if let Some(damage) = &report.damage {
        let records = if kind == InputKind::Aris {
            "frames"
        } else {
            "pings"
        };
        warnings.push(format!(
            "{}; used the {} complete {records} before byte {} (--strict refuses damaged files)",
            damage.detail, report.records, damage.offset
        ));
    }
    if report.pings_without_ground_range > 0 {
        warnings.push(format!(
            "{file}: {} pings have an altitude beyond their slant range and no ground-range data",
            report.pings_without_ground_range
        ));
    }
    Ok(Detected {
        rows: rows.finish()?,
        warnings,
        images: report.images,
        records: report.records,
    })
}

/// `dir/<stem>_<source>.png`: the image with every region's box and centroid.
fn write_overlay(
    dir: &Path,
    stem: &str,
    source: &str,
    found: &ImageDetections,
) -> Result<(), CliError> {
    let marks: Vec<sonar_io::Annotation> = found
        .segmentation
        .regions
        .regions
        .iter()
        .map(Into::into)
        .collect();
    let window = if found.first_row > 0 {
        format!("_ping{}", found.first_row)
    } else {
        String::new()
    };
    let out = dir.join(format!("{stem}_{}{window}.png", source.replace(' ', "_")));
    sonar_io::save_rgb_png(&sonar_io::draw_overlay(&found.image, &marks), &out)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_header_constant_is_the_serialised_header() {
        let row = Row {
            file: "f".into(),
            source: "image".into(),
            area: 1,
            centroid_x: 0.0,
            centroid_y: 0.0,
            bbox_x: 0,
            bbox_y: 0,
            bbox_w: 1,
            bbox_h: 1,
            landmark: false,
            water_column: false,
            contrast: Some(1.5),
            level: 0.5,
            method: "otsu".into(),
            preset: "fls".into(),
            x: 40,
            t: None,
            n_x: None,
            limit: None,
            fired: None,
            t_star_j: None,
            t_star: None,
            gamma: None,
            ping: None,
            across_track_m: None,
            latitude: None,
            longitude: None,
            range_extent_m: None,
            cross_range_extent_m: None,
        };
        let mut w = csv::Writer::from_writer(Vec::new());
        w.serialize(&row).unwrap();
        let text = String::from_utf8(w.into_inner().unwrap()).unwrap();
        assert_eq!(text.lines().next().unwrap(), Row::COLUMNS.join(","));
    }

    #[test]
    fn byte_sizes_parse_with_suffixes() {
        assert_eq!(parse_bytes("512"), Ok(512));
        assert_eq!(parse_bytes("8G"), Ok(8 << 30));
        assert_eq!(parse_bytes("64k"), Ok(64 << 10));
        assert_eq!(parse_bytes("2GiB"), Ok(2 << 30));
        assert!(parse_bytes("0").is_err() && parse_bytes("lots").is_err());
        assert!(parse_bytes("99999999999T").is_err());
    }
}
