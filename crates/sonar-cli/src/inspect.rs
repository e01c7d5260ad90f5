//! `inspect` and `waterfall`: what a file holds, and its picture.

use sonar_io::xtf::{Packet, SampleOrder, XtfReader, read_waterfalls};
use std::fmt::Write;
use std::path::Path;

/// A `gdalinfo`-style description of `path`.
pub fn inspect(path: &Path) -> Result<String, String> {
    let err = |e: sonar_io::Error| e.to_string();
    let mut s = String::new();
    let w = &mut s;
    match crate::kind_of(path) {
        crate::Kind::Xtf => {
            let mut reader = XtfReader::open(path).map_err(err)?;
            let h = reader.header().clone();
            writeln!(
                w,
                "Format: XTF (FileFormat {}, SystemType {})",
                h.file_format, h.system_type
            )
            .unwrap();
            writeln!(
                w,
                "Recorded by: {} {} / sonar {} (type {})",
                h.recording_program, h.recording_program_version, h.sonar_name, h.sonar_type
            )
            .unwrap();
            writeln!(
                w,
                "Navigation units: {}",
                if h.nav_units == 3 {
                    "latitude/longitude (degrees)"
                } else {
                    "metres"
                }
            )
            .unwrap();
            writeln!(
                w,
                "Channels: {} sonar, {} bathymetry",
                h.sonar_channels, h.bathymetry_channels
            )
            .unwrap();
            for (i, c) in h.channels.iter().enumerate() {
                writeln!(
                    w,
                    "  {i}: {} ({:?}), {} bytes/sample, format {}, frequency {} (as recorded)",
                    c.name, c.kind, c.bytes_per_sample, c.sample_format, c.frequency
                )
                .unwrap();
            }
            let (mut pings, mut first, mut last, mut samples) =
                (0u64, None, None, std::collections::BTreeSet::new());
            let (mut lat, mut lon) = (
                (f64::INFINITY, f64::NEG_INFINITY),
                (f64::INFINITY, f64::NEG_INFINITY),
            );
            let mut broken = None;
            while let Some(packet) = reader.next_packet() {
                match packet {
                    Ok(Packet::Sonar(p)) => {
                        pings += 1;
                        first.get_or_insert(p.header.time);
                        last = Some(p.header.time);
                        samples.extend(p.channels.iter().map(|c| c.samples.len()));
                        if p.header.sensor_x != 0.0 && p.header.sensor_y != 0.0 {
                            lat = (lat.0.min(p.header.sensor_y), lat.1.max(p.header.sensor_y));
                            lon = (lon.0.min(p.header.sensor_x), lon.1.max(p.header.sensor_x));
                        }
                    }
                    Ok(_) => {}
                    Err(e) => broken = Some(e.to_string()),
                }
            }
            writeln!(
                w,
                "Side-scan pings: {pings}, samples per channel: {samples:?}"
            )
            .unwrap();
            if let (Some(a), Some(b)) = (first, last) {
                writeln!(w, "Time span: {a} to {b}").unwrap();
            }
            if lat.0.is_finite() {
                writeln!(
                    w,
                    "Navigation extent: lat {:.6} to {:.6}, lon {:.6} to {:.6}",
                    lat.0, lat.1, lon.0, lon.1
                )
                .unwrap();
            }
            let counts: Vec<String> = reader
                .counts()
                .by_type
                .iter()
                .map(|(t, n)| format!("type {t}: {n}"))
                .collect();
            writeln!(
                w,
                "Packets: {} ({} skipped as undecoded)",
                counts.join(", "),
                reader.counts().skipped
            )
            .unwrap();
            if let Some(e) = broken {
                writeln!(w, "Stopped early: {e}").unwrap();
            }
        }
        crate::Kind::Aris => {
            let mut reader = sonar_io::aris::ArisReader::open(path).map_err(err)?;
            let h = reader.header().clone();
            writeln!(
                w,
                "Format: ARIS (version 0x{:08X}), serial number {}",
                h.version, h.serial_number
            )
            .unwrap();
            let mut frames = Vec::new();
            while let Some(f) = reader.next_frame() {
                frames.push(f.map_err(err)?.header);
            }
            writeln!(
                w,
                "Frames: {} (header says {})",
                frames.len(),
                h.frame_count
            )
            .unwrap();
            if let Some(f) = frames.first() {
                let beams = sonar_io::aris::beams_for_ping_mode(f.ping_mode).unwrap_or(0);
                writeln!(
                    w,
                    "Beams × samples: {beams} × {} (ping mode {})",
                    f.samples_per_beam, f.ping_mode
                )
                .unwrap();
                writeln!(
                    w,
                    "Window: {:.3} m + {:.3} m, sample period {} µs, sound speed {:.1} m/s",
                    f.window_start, f.window_length, f.sample_period_us, f.sound_speed
                )
                .unwrap();
            }
        }
        crate::Kind::Image => {
            let raster = sonar_io::load_raster(path).map_err(err)?;
            let (wd, ht) = raster.dimensions();
            writeln!(
                w,
                "Format: image, {wd} × {ht} pixels, {} samples",
                raster.sample_type()
            )
            .unwrap();
        }
    }
    Ok(s)
}

/// The 8-bit picture of a recording: an XTF waterfall (port | starboard, nadir in the middle,
/// as stored) or an ARIS frame as a fan; an image is mapped to 8 bits.
pub fn waterfall(path: &Path, frame: usize) -> Result<image::GrayImage, String> {
    let err = |e: sonar_io::Error| e.to_string();
    match crate::kind_of(path) {
        crate::Kind::Xtf => {
            let w = read_waterfalls(path, SampleOrder::Stored).map_err(err)?;
            let sides: Vec<image::GrayImage> = w
                .channels
                .iter()
                .filter(|c| {
                    matches!(
                        c.kind,
                        sonar_io::xtf::ChannelKind::Port | sonar_io::xtf::ChannelKind::Starboard
                    )
                })
                .map(|c| c.image.to_gray8(&sonar_io::Gray8Mapping::default()))
                .collect::<Result<_, _>>()
                .map_err(err)?;
            let height = sides
                .iter()
                .map(|g| g.height())
                .max()
                .ok_or("the file has no side-scan pings")?;
            let width: u32 = sides.iter().map(|g| g.width()).sum();
            let mut out = image::GrayImage::new(width, height);
            let mut x0 = 0;
            for g in &sides {
                image::imageops::replace(&mut out, g, i64::from(x0), 0);
                x0 += g.width();
            }
            Ok(out)
        }
        crate::Kind::Aris => {
            let mut reader = sonar_io::aris::ArisReader::open(path).map_err(err)?;
            let mut index = 0;
            while let Some(f) = reader.next_frame() {
                let f = f.map_err(err)?;
                if index == frame {
                    return Ok(sonar_io::aris::fan_image(
                        &f,
                        &sonar_io::aris::FanGeometry::for_beams(f.beams),
                    ));
                }
                index += 1;
            }
            Err(format!(
                "frame {frame} requested, the recording has {index}"
            ))
        }
        crate::Kind::Image => {
            sonar_io::load_gray8(path, &sonar_io::Gray8Mapping::default()).map_err(err)
        }
    }
}
