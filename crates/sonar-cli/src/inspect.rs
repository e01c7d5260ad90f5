//! `inspect` and `waterfall`: what a file holds, and its picture.

use crate::error::CliError;
use sonar_io::aris::{ArisReader, FanGeometry, beams_for_ping_mode, fan_image};
use sonar_io::oculus::{OculusReader, fan_picture};
use sonar_io::xtf::{
    ChannelKind, Packet, SampleOrder, SonarPing, XtfReader, XtfTime, read_waterfalls,
};
use sonar_io::{Gray8Mapping, InputKind};
use std::collections::BTreeSet;
use std::path::Path;

/// Lines of a description (writing to a `String` cannot fail, so no line can be lost).
#[derive(Default)]
struct Text(String);

impl Text {
    fn line(&mut self, line: std::fmt::Arguments<'_>) {
        self.0.push_str(&line.to_string());
        self.0.push('\n');
    }
}

/// A `gdalinfo`-style description of `path`.
pub fn inspect(path: &Path) -> Result<String, CliError> {
    let mut text = Text::default();
    match InputKind::of(path) {
        InputKind::Xtf => inspect_xtf(path, &mut text)?,
        InputKind::Aris => inspect_aris(path, &mut text)?,
        InputKind::Oculus => inspect_oculus(path, &mut text)?,
        InputKind::Image => {
            let raster = sonar_io::load_raster(path)?;
            let (width, height) = raster.dimensions();
            text.line(format_args!(
                "Format: image, {width} × {height} pixels, {} samples",
                raster.sample_type()
            ));
        }
    }
    Ok(text.0)
}

fn inspect_xtf(path: &Path, text: &mut Text) -> Result<(), CliError> {
    let mut reader = XtfReader::open(path)?;
    let h = reader.header().clone();
    text.line(format_args!(
        "Format: XTF (FileFormat {}, SystemType {})",
        h.file_format, h.system_type
    ));
    text.line(format_args!(
        "Recorded by: {} {} / sonar {} (type {})",
        h.recording_program, h.recording_program_version, h.sonar_name, h.sonar_type
    ));
    let units = if h.geographic_navigation() {
        "latitude/longitude (degrees)"
    } else {
        "metres"
    };
    text.line(format_args!("Navigation units: {units}"));
    text.line(format_args!(
        "Channels: {} sonar, {} bathymetry",
        h.sonar_channels, h.bathymetry_channels
    ));
    for (i, c) in h.channels.iter().enumerate() {
        text.line(format_args!(
            "  {i}: {} ({:?}), {} bytes/sample, format {}, frequency {} (as recorded)",
            c.name, c.kind, c.bytes_per_sample, c.sample_format, c.frequency
        ));
    }
    let mut pings = PingSummary::default();
    let mut broken = None;
    while let Some(packet) = reader.next_packet() {
        match packet {
            Ok(Packet::Sonar(p)) => pings.add(&p),
            Ok(_) => {}
            Err(e) => broken = Some(e.to_string()),
        }
    }
    pings.describe(text);
    let counts: Vec<String> = reader
        .counts()
        .by_type
        .iter()
        .map(|(t, n)| format!("type {t}: {n}"))
        .collect();
    text.line(format_args!(
        "Packets: {} ({} skipped as undecoded)",
        counts.join(", "),
        reader.counts().skipped
    ));
    if let Some(e) = broken {
        text.line(format_args!("Stopped early: {e}"));
    }
    Ok(())
}

/// What the side-scan pings of an XTF file span.
#[derive(Default)]
struct PingSummary {
    pings: u64,
    first: Option<XtfTime>,
    last: Option<XtfTime>,
    samples: BTreeSet<usize>,
    /// `(min, max)` latitude and longitude of the pings with a fix.
    extent: Option<((f64, f64), (f64, f64))>,
}

impl PingSummary {
    fn add(&mut self, p: &SonarPing<'_>) {
        self.pings += 1;
        self.first.get_or_insert(p.header.time);
        self.last = Some(p.header.time);
        self.samples
            .extend(p.channels.iter().map(|c| c.samples.len()));
        let (lat, lon) = (p.header.sensor_y, p.header.sensor_x);
        if lat != 0.0 && lon != 0.0 {
            let ((a, b), (c, d)) = self.extent.unwrap_or(((lat, lat), (lon, lon)));
            self.extent = Some(((a.min(lat), b.max(lat)), (c.min(lon), d.max(lon))));
        }
    }

    fn describe(&self, text: &mut Text) {
        text.line(format_args!(
            "Side-scan pings: {}, samples per channel: {:?}",
            self.pings, self.samples
        ));
        if let (Some(a), Some(b)) = (self.first, self.last) {
            text.line(format_args!("Time span: {a} to {b}"));
        }
        if let Some((lat, lon)) = self.extent {
            text.line(format_args!(
                "Navigation extent: lat {:.6} to {:.6}, lon {:.6} to {:.6}",
                lat.0, lat.1, lon.0, lon.1
            ));
        }
    }
}

fn inspect_aris(path: &Path, text: &mut Text) -> Result<(), CliError> {
    let mut reader = ArisReader::open(path)?;
    let h = reader.header().clone();
    text.line(format_args!(
        "Format: ARIS (version 0x{:08X}), serial number {}",
        h.version, h.serial_number
    ));
    let mut frames = Vec::new();
    while let Some(f) = reader.next_frame() {
        frames.push(f?.header);
    }
    text.line(format_args!(
        "Frames: {} (header says {})",
        frames.len(),
        h.frame_count
    ));
    if let Some(f) = frames.first() {
        let beams = beams_for_ping_mode(f.ping_mode).unwrap_or(0);
        text.line(format_args!(
            "Beams × samples: {beams} × {} (ping mode {})",
            f.samples_per_beam, f.ping_mode
        ));
        text.line(format_args!(
            "Window: {:.3} m + {:.3} m, sample period {} µs, sound speed {:.1} m/s",
            f.window_start, f.window_length, f.sample_period_us, f.sound_speed
        ));
    }
    Ok(())
}

fn inspect_oculus(path: &Path, text: &mut Text) -> Result<(), CliError> {
    let mut reader = OculusReader::open(path)?;
    // The first ping describes the recording; of the others only the count and the last id
    // are kept, so that memory does not grow with the recording.
    let (mut first, mut pings, mut last_id, mut broken) = (None, 0, 0, None);
    while let Some(p) = reader.next_ping() {
        match p {
            Ok(p) => {
                pings += 1;
                last_id = p.ping_id;
                first.get_or_insert(p);
            }
            Err(e) if pings == 0 => return Err(e.into()),
            Err(e) => broken = Some(e.to_string()),
        }
    }
    text.line(format_args!("Format: Oculus simple ping results"));
    text.line(format_args!("Pings: {pings}"));
    if let Some(first) = first {
        text.line(format_args!("Ping ids: {} to {last_id}", first.ping_id));
        let bearing = |b: Option<&f64>| b.copied().unwrap_or(0.0);
        text.line(format_args!(
            "Beams × ranges: {} × {}, bearings {:.2}° to {:.2}°",
            first.samples.width(),
            first.samples.height(),
            bearing(first.bearings_deg.first()),
            bearing(first.bearings_deg.last())
        ));
        text.line(format_args!(
            "Range {} {} (mode {}), resolution {:.5} m, frequency {:.0} Hz, sound speed {:.1} m/s, gain {}%",
            first.range,
            if first.range_in_metres() { "m" } else { "%" },
            first.master_mode,
            first.range_resolution_m,
            first.frequency_hz,
            first.speed_of_sound,
            first.gain_percent
        ));
    }
    if let Some(e) = broken {
        text.line(format_args!("Stopped early: {e}"));
    }
    Ok(())
}

/// Width of the Oculus fans `waterfall` draws, pixels: that of ARIS's
/// ([`FanGeometry::for_beams`]).
const FAN_WIDTH: u32 = 600;

/// The 8-bit picture of a recording: an XTF waterfall (port | starboard, nadir in the middle,
/// as stored), or an ARIS frame or Oculus ping as a fan, as wide as an ARIS fan; an image is
/// mapped to 8 bits.
pub fn waterfall(path: &Path, frame: usize) -> Result<image::GrayImage, CliError> {
    match InputKind::of(path) {
        InputKind::Xtf => xtf_waterfall(path),
        InputKind::Aris => {
            let mut reader = ArisReader::open(path)?;
            let frames = std::iter::from_fn(|| reader.next_frame());
            nth_frame(path, frames, frame, |f| {
                fan_image(&f, &FanGeometry::for_beams(f.beams))
            })
        }
        InputKind::Oculus => {
            let mut reader = OculusReader::open(path)?;
            let pings = std::iter::from_fn(|| reader.next_ping());
            nth_frame(path, pings, frame, |p| fan_picture(&p, FAN_WIDTH))
        }
        InputKind::Image => Ok(sonar_io::load_gray8(path, &Gray8Mapping::default())?),
    }
}

/// The picture of frame `n` of a forward-looking recording, or the error that stopped the
/// reading before it.
fn nth_frame<T>(
    path: &Path,
    frames: impl Iterator<Item = sonar_io::Result<T>>,
    n: usize,
    picture: impl FnOnce(T) -> image::GrayImage,
) -> Result<image::GrayImage, CliError> {
    let mut index = 0;
    for f in frames {
        let f = f?;
        if index == n {
            return Ok(picture(f));
        }
        index += 1;
    }
    Err(sonar_detect::Error::FrameOutOfRange {
        file: path.to_path_buf(),
        requested: n,
        frames: index,
    }
    .into())
}

/// Port and starboard 8-bit waterfalls side by side.
fn xtf_waterfall(path: &Path) -> Result<image::GrayImage, CliError> {
    let w = read_waterfalls(path, SampleOrder::Stored)?;
    let sides: Vec<image::GrayImage> = w
        .channels
        .iter()
        .filter(|c| matches!(c.kind, ChannelKind::Port | ChannelKind::Starboard))
        .map(|c| {
            c.image
                .to_gray8(&Gray8Mapping::default())
                .map_err(|e| e.in_file(path))
        })
        .collect::<Result<_, _>>()?;
    let height = sides
        .iter()
        .map(|g| g.height())
        .max()
        .ok_or(CliError::Nothing {
            path: path.to_path_buf(),
            why: "the file has no side-scan pings",
        })?;
    let width: u32 = sides.iter().map(|g| g.width()).sum();
    let mut out = image::GrayImage::new(width, height);
    let mut x0 = 0;
    for g in &sides {
        image::imageops::replace(&mut out, g, i64::from(x0), 0);
        x0 += g.width();
    }
    Ok(out)
}

/// `waterfall --georef`: the line's mosaic at `out`, its world file beside it, and with
/// `detections` the landmarks `detect` reports marked on it.
pub fn write_mosaic(
    path: &Path,
    out: &Path,
    resolution: Option<f64>,
    detections: bool,
) -> Result<(), CliError> {
    if InputKind::of(path) != InputKind::Xtf {
        return Err(CliError::Nothing {
            path: path.to_path_buf(),
            why: "--georef needs an XTF line with navigation",
        });
    }
    let world = crate::output::world_file_path(out)?;
    let waterfalls = read_waterfalls(path, SampleOrder::Stored)?;
    let m = sonar_detect::mosaic(&waterfalls, resolution).map_err(|e| match e {
        sonar_detect::Error::InvalidParameter { .. } => CliError::Nothing {
            path: path.to_path_buf(),
            why: "cannot be placed as a mosaic (no latitude/longitude, or too fine a resolution)",
        },
        other => other.into(),
    })?;
    let picture: image::DynamicImage = if detections {
        let marks = landmark_marks(path, &m)?;
        sonar_io::draw_overlay(&m.image, &marks).into()
    } else {
        m.image.clone().into()
    };
    crate::output::save_picture(&picture, out)?;
    crate::output::write_atomically(&world, |sink| {
        sink.write_all(m.world_file().as_bytes())
            .map_err(|source| CliError::Write {
                path: world.clone(),
                source,
            })
    })?;
    eprintln!(
        "sonar-landmarks: wrote {} ({} × {} at {:.3} m per pixel) and {}; ground range assumes a flat seafloor",
        out.display(),
        m.image.width(),
        m.image.height(),
        m.resolution_m,
        world.display()
    );
    Ok(())
}

/// A small box and cross at each landmark `detect` reports on `path`, in mosaic pixels.
fn landmark_marks(
    path: &Path,
    m: &sonar_detect::Mosaic,
) -> Result<Vec<sonar_io::Annotation>, CliError> {
    let detector = sonar_detect::Detector::new(
        sonar_detect::Method::default(),
        sonar_detect::default_preset(InputKind::Xtf),
    );
    let mut marks = Vec::new();
    detector.detect_file(path, &sonar_detect::ReadOptions::default(), |found| {
        for d in found.detections.iter().filter(|d| d.landmark) {
            let Some((lat, lon)) = d.georef.and_then(|g| g.position) else {
                continue;
            };
            if let Some((x, y)) = m.pixel_of(lat, lon) {
                marks.push(sonar_io::Annotation {
                    left: x.saturating_sub(4),
                    top: y.saturating_sub(4),
                    width: 9,
                    height: 9,
                    centroid: (f64::from(x), f64::from(y)),
                });
            }
        }
        Ok::<(), CliError>(())
    })?;
    Ok(marks)
}
