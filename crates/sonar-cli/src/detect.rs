//! `detect`: regions and centroids of every input, as rows.

use crate::segment::{Method, PresetArg, segment};
use clap::ValueEnum;
use image::GrayImage;
use serde::Serialize;
use sonar_io::xtf::{ChannelKind, PingHeader, SampleOrder, read_waterfalls};
use std::path::Path;

/// Which side-scan channels of an XTF file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum ChannelArg {
    /// Port only.
    Port,
    /// Starboard only.
    Starboard,
    /// Both (default).
    Both,
}

/// Options shared by every input of a `detect` run (also its command-line flags).
#[derive(Clone, Debug, clap::Args)]
pub struct DetectOptions {
    /// Segmentation method.
    #[arg(long, value_enum, default_value = "improved-otsu")]
    pub method: Method,
    /// The paper's parameter preset (sets x for the area opening and the improved Otsu's limit
    /// and Canny threshold).
    #[arg(long, value_enum, default_value = "high-res-sss")]
    pub preset: PresetArg,
    /// Override the preset's area-opening size x (regions of at least 4·x pixels are
    /// landmarks).
    #[arg(long)]
    pub min_area: Option<u64>,
    /// XTF: which side-scan channels.
    #[arg(long, value_enum, default_value = "both")]
    pub channel: ChannelArg,
    /// XTF: resample to flat-seafloor ground range before segmenting.
    #[arg(long)]
    pub slant_correct: bool,
    /// ARIS: one frame (0-based) instead of all.
    #[arg(long)]
    pub frame: Option<usize>,
    /// Write a PNG overlay of boxes and centroids per image into this directory.
    #[arg(long)]
    pub overlay: Option<std::path::PathBuf>,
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
    /// Bounding box left, top, width, height (0-based pixels).
    pub bbox_x: u32,
    /// Top.
    pub bbox_y: u32,
    /// Width.
    pub bbox_w: u32,
    /// Height.
    pub bbox_h: u32,
    /// Whether the region is large enough to be a landmark (area ≥ 4·x).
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

/// Detects regions in one input file.
pub fn detect_file(path: &Path, options: &DetectOptions) -> Result<Vec<Row>, String> {
    let file = path.display().to_string();
    let err = |e: sonar_io::Error| e.to_string();
    match crate::kind_of(path) {
        crate::Kind::Xtf => {
            let w = read_waterfalls(path, SampleOrder::Stored).map_err(err)?;
            let mut rows = Vec::new();
            for channel in &w.channels {
                let wanted = matches!(
                    (options.channel, channel.kind),
                    (ChannelArg::Both, ChannelKind::Port | ChannelKind::Starboard)
                        | (ChannelArg::Port, ChannelKind::Port)
                        | (ChannelArg::Starboard, ChannelKind::Starboard)
                );
                if !wanted || channel.image.height() == 0 {
                    continue;
                }
                let source = if channel.kind == ChannelKind::Port {
                    "port"
                } else {
                    "starboard"
                };
                let altitudes: Vec<f32> = w.pings.iter().map(|p| p.altitude).collect();
                let (grey, geometry) = if options.slant_correct {
                    let ground = channel.to_ground_range(&altitudes).map_err(err)?;
                    (
                        ground
                            .image
                            .to_gray8(&sonar_io::Gray8Mapping::default())
                            .map_err(err)?,
                        Geometry::Ground(ground.spacing),
                    )
                } else {
                    let g = channel
                        .image
                        .to_gray8(&sonar_io::Gray8Mapping::default())
                        .map_err(err)?;
                    (
                        g,
                        Geometry::Slant {
                            port: channel.kind == ChannelKind::Port,
                            ranges: channel.slant_range.clone(),
                        },
                    )
                };
                let mut found = image_rows(&file, source, &grey, options)?;
                for row in &mut found {
                    georeference(
                        row,
                        &w.pings,
                        &geometry,
                        grey.width(),
                        w.header.nav_units == 3,
                        channel.kind == ChannelKind::Port,
                    );
                }
                rows.extend(found);
            }
            Ok(rows)
        }
        crate::Kind::Aris => {
            let mut reader = sonar_io::aris::ArisReader::open(path).map_err(err)?;
            let mut rows = Vec::new();
            let mut index = 0usize;
            while let Some(frame) = reader.next_frame() {
                let frame = frame.map_err(err)?;
                if options.frame.is_none_or(|f| f == index) {
                    rows.extend(image_rows(
                        &file,
                        &format!("frame {index}"),
                        &frame.samples,
                        options,
                    )?);
                }
                index += 1;
            }
            if let Some(f) = options.frame.filter(|&f| f >= index) {
                return Err(format!(
                    "{file}: frame {f} requested, the recording has {index}"
                ));
            }
            Ok(rows)
        }
        crate::Kind::Image => {
            let grey =
                sonar_io::load_gray8(path, &sonar_io::Gray8Mapping::default()).map_err(err)?;
            image_rows(&file, "image", &grey, options)
        }
    }
}

fn image_rows(
    file: &str,
    source: &str,
    grey: &GrayImage,
    options: &DetectOptions,
) -> Result<Vec<Row>, String> {
    let s = segment(grey, options.method, options.preset, options.min_area)
        .map_err(|e| format!("{file} ({source}): {e}"))?;
    if let Some(dir) = &options.overlay {
        let marks: Vec<sonar_io::Annotation> = s.regions.regions.iter().map(Into::into).collect();
        let stem = Path::new(file)
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("input");
        let out = dir.join(format!("{stem}_{}.png", source.replace(' ', "_")));
        sonar_io::save_rgb_png(&sonar_io::draw_overlay(grey, &marks), &out)
            .map_err(|e| e.to_string())?;
    }
    Ok(s.regions
        .regions
        .iter()
        .map(|r| {
            let (cx, cy) = r.centroid();
            Row {
                file: file.to_string(),
                source: source.to_string(),
                area: r.area,
                centroid_x: cx,
                centroid_y: cy,
                bbox_x: r.min_x,
                bbox_y: r.min_y,
                bbox_w: r.width(),
                bbox_h: r.height(),
                landmark: r.area >= s.landmark_area,
                level: s.level,
                ping: None,
                across_track_m: None,
                latitude: None,
                longitude: None,
            }
        })
        .collect())
}

/// How columns map to across-track distance.
enum Geometry {
    /// Slant-range waterfall in stored order (port far → nadir), slant range per ping.
    Slant { port: bool, ranges: Vec<f32> },
    /// Ground-range waterfall, nadir at column 0, metres per column per ping.
    Ground(Vec<f32>),
}

/// Mean Earth radius (IUGG), m.
const EARTH_RADIUS: f64 = 6_371_008.8;

/// Fills ping, across-track distance and position. Flat-seafloor approximation: ground range
/// `√(r² − h²)` from the ping's altitude, perpendicular to the heading (port to the left), no
/// layback; positions on a sphere of the mean Earth radius.
fn georeference(
    row: &mut Row,
    pings: &[PingHeader],
    geometry: &Geometry,
    width: u32,
    lat_lon: bool,
    is_port: bool,
) {
    let y = (row.centroid_y.round().max(0.0) as usize).min(pings.len().saturating_sub(1));
    let Some(ping) = pings.get(y) else { return };
    row.ping = Some(ping.ping_number);
    let across = match geometry {
        Geometry::Slant { port, ranges } => {
            let n = f64::from(width);
            let from_nadir = if *port {
                n - 1.0 - row.centroid_x
            } else {
                row.centroid_x
            };
            let r = from_nadir * f64::from(ranges[y]) / n;
            let h = f64::from(ping.altitude);
            (r * r - h * h).max(0.0).sqrt()
        }
        Geometry::Ground(spacing) => row.centroid_x * f64::from(spacing[y]),
    };
    let signed = if is_port { -across } else { across };
    row.across_track_m = Some(signed);
    if lat_lon && ping.sensor_x != 0.0 && ping.sensor_y != 0.0 {
        // Starboard is 90° clockwise from the heading (degrees from north).
        let bearing = (f64::from(ping.heading) + 90.0).to_radians();
        let (north, east) = (signed * bearing.cos(), signed * bearing.sin());
        let lat = ping.sensor_y + (north / EARTH_RADIUS).to_degrees();
        let lon =
            ping.sensor_x + (east / (EARTH_RADIUS * ping.sensor_y.to_radians().cos())).to_degrees();
        row.latitude = Some(lat);
        row.longitude = Some(lon);
    }
}
