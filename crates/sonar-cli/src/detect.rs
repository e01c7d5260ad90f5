//! `detect`: the detector's findings in every input, as rows.

use crate::choice;
use crate::error::CliError;
use serde::Serialize;
use sonar_detect::{
    Channels, Detection, Detector, ImageDetections, InputKind, Method, Preset, ReadOptions,
    default_preset,
};
use std::path::{Path, PathBuf};

/// Options shared by every input of a `detect` run (also its command-line flags).
#[derive(Clone, Debug, clap::Args)]
pub struct DetectOptions {
    /// Segmentation method.
    #[arg(long, value_parser = choice::parser::<Method>(), default_value = "improved-otsu")]
    pub method: Method,
    /// The paper's parameter preset (sets x for the area opening and the improved Otsu's limit
    /// and Canny threshold). Default: fls for ARIS recordings, high-res-sss otherwise.
    #[arg(long, value_parser = choice::parser::<Preset>())]
    pub preset: Option<Preset>,
    /// Override the preset's area-opening size x (regions of at least 4·x pixels are
    /// landmarks).
    #[arg(long)]
    pub min_area: Option<u64>,
    /// XTF: which side-scan channels.
    #[arg(long, value_parser = choice::parser::<Channels>(), default_value = "both")]
    pub channel: Channels,
    /// XTF: resample to flat-seafloor ground range before segmenting.
    #[arg(long)]
    pub slant_correct: bool,
    /// ARIS: one frame (0-based) instead of all.
    #[arg(long)]
    pub frame: Option<usize>,
    /// Write a PNG overlay of boxes and centroids per image into this directory.
    #[arg(long)]
    pub overlay: Option<PathBuf>,
}

impl DetectOptions {
    /// The detector for an input of `kind`.
    fn detector(&self, kind: InputKind) -> Result<Detector, CliError> {
        let preset = self.preset.unwrap_or_else(|| default_preset(kind));
        let detector = Detector::new(self.method, preset);
        Ok(match self.min_area {
            Some(x) => detector.with_open_area(x)?,
            None => detector,
        })
    }

    fn read_options(&self) -> ReadOptions {
        ReadOptions {
            channels: self.channel,
            slant_correct: self.slant_correct,
            frame: self.frame,
        }
    }
}

/// One region of one image.
#[derive(Clone, Debug, Serialize, PartialEq)]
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
    /// Whether the region is reported as a detection (the landmark rule: area ≥ 4·x).
    pub landmark: bool,
    /// Threshold level used, in [0, 1].
    pub level: f64,
    /// XTF: ping number of the centroid's row.
    pub ping: Option<u32>,
    /// XTF: across-track ground distance from nadir, m (port negative).
    pub across_track_m: Option<f64>,
    /// XTF: centroid latitude, degrees (flat seafloor, no layback).
    pub latitude: Option<f64>,
    /// XTF: centroid longitude, degrees.
    pub longitude: Option<f64>,
}

impl Row {
    fn new(file: &str, source: &str, d: &Detection) -> Self {
        let r = &d.region;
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
            level: d.level,
            ping: d.georef.map(|g| g.ping),
            across_track_m: d.georef.map(|g| g.across_track_m),
            latitude: position.map(|p| p.0),
            longitude: position.map(|p| p.1),
        }
    }
}

/// Detects regions in one input file: its rows, and an overlay per image when asked.
pub fn detect_file(path: &Path, options: &DetectOptions) -> Result<Vec<Row>, CliError> {
    let file = path.display().to_string();
    let detector = options.detector(InputKind::of(path))?;
    let mut rows = Vec::new();
    detector.detect_file(path, &options.read_options(), |found| {
        let source = found.source.to_string();
        if let Some(dir) = &options.overlay {
            write_overlay(dir, path, &source, &found)?;
        }
        rows.extend(found.detections.iter().map(|d| Row::new(&file, &source, d)));
        Ok::<(), CliError>(())
    })?;
    Ok(rows)
}

/// `dir/<stem>_<source>.png`: the image with every region's box and centroid.
fn write_overlay(
    dir: &Path,
    input: &Path,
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
    let stem = input
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("input");
    let out = dir.join(format!("{stem}_{}.png", source.replace(' ', "_")));
    sonar_io::save_rgb_png(&sonar_io::draw_overlay(&found.image, &marks), &out)?;
    Ok(())
}
