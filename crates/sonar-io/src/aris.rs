//! Sound Metrics ARIS recordings (`.aris`, forward-looking imaging sonar).
//!
//! Layout (the maker's `understanding-aris-data.md` and field tables; packed little-endian):
//! a 1024-byte file header, then frames of a 1024-byte frame header followed by
//! `beams × samples` bytes, sample-major (all beams of range sample 0, then sample 1, …), beam 0
//! right-most. The beam count follows from the ping mode (`get_beams_from_pingmode` of the SDK);
//! the frame count from the file size, as the maker recommends, not from the header.

use crate::error::{Error, Result};
use crate::fields::{Fields, read_up_to};
use image::GrayImage;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};

const HEADER_LEN: usize = 1024;
/// `Version` of ARIS files: "DDF" followed by 0x05.
pub const ARIS_VERSION: u32 = 0x0546_4444;

/// The fields of the file header that are not superseded by frame headers.
#[derive(Clone, Debug, PartialEq)]
pub struct ArisFileHeader {
    /// `Version`, [`ARIS_VERSION`].
    pub version: u32,
    /// `FrameCount` as the writer recorded it (readers should count frames instead).
    pub frame_count: u32,
    /// `NumRawBeams`.
    pub num_raw_beams: u32,
    /// `SamplesPerChannel`.
    pub samples_per_channel: u32,
    /// Sonar serial number.
    pub serial_number: u32,
}

/// The frame-header fields needed to place samples in space and time.
#[derive(Clone, Debug, PartialEq)]
pub struct ArisFrameHeader {
    /// Frame index in the file (0-based).
    pub frame_index: u32,
    /// PC time stamp, microseconds since 1970-01-01.
    pub frame_time_us: u64,
    /// Sonar time stamp, microseconds since 1970-01-01.
    pub sonar_time_us: u64,
    /// Ping mode (1–12), which fixes the beam count.
    pub ping_mode: u32,
    /// Window start, metres.
    pub window_start: f32,
    /// Window length, metres.
    pub window_length: f32,
    /// Down-range sample period, microseconds.
    pub sample_period_us: u32,
    /// Sound speed used, m/s.
    pub sound_speed: f32,
    /// Samples per beam.
    pub samples_per_beam: u32,
    /// Delay from transmit to the first sample, microseconds.
    pub sample_start_delay_us: u32,
    /// Non-zero when samples are stored in order (every recorded file).
    pub reordered_samples: u32,
}

impl ArisFrameHeader {
    /// Range of sample `i`, metres, by the maker's formula
    /// `(SampleStartDelay + SamplePeriod·i)·1e-6·SoundSpeed/2`. On the SDK's sample file this
    /// gives 3.2975 m for sample 0 where the header's `WindowStart` says 3.330 m.
    pub fn sample_range(&self, i: f64) -> f64 {
        let half_c = f64::from(self.sound_speed) / 2.0;
        (f64::from(self.sample_start_delay_us) + f64::from(self.sample_period_us) * i)
            * 1e-6
            * half_c
    }
}

/// One frame: its header and `samples × beams` bytes.
#[derive(Clone, Debug, PartialEq)]
pub struct ArisFrame {
    /// The frame header.
    pub header: ArisFrameHeader,
    /// Number of beams.
    pub beams: u32,
    /// The samples as an image: row = range sample (near first), column = beam (beam 0, the
    /// right-most, first).
    pub samples: GrayImage,
}

/// Beams of a ping mode (Sound Metrics' `get_beams_from_pingmode`): 1–2 → 48 (ARIS 1200/1800
/// LF), 3–5 → 96 (ARIS 1800), 6–8 → 64 and 9–12 → 128 (ARIS 3000); `None` otherwise.
pub fn beams_for_ping_mode(ping_mode: u32) -> Option<u32> {
    match ping_mode {
        1 | 2 => Some(48),
        3..=5 => Some(96),
        6..=8 => Some(64),
        9..=12 => Some(128),
        _ => None,
    }
}

/// Streams the frames of an ARIS recording.
///
/// ```no_run
/// let mut reader = sonar_io::aris::ArisReader::open("fish.aris")?;
/// while let Some(frame) = reader.next_frame() {
///     let frame = frame?;
///     println!("frame {}: {} beams, window {:.2} m", frame.header.frame_index, frame.beams, frame.header.window_start);
/// }
/// # Ok::<(), sonar_io::Error>(())
/// ```
pub struct ArisReader<R> {
    source: R,
    origin: PathBuf,
    header: ArisFileHeader,
    offset: u64,
    finished: bool,
}

impl ArisReader<BufReader<std::fs::File>> {
    /// Opens a recording and reads its file header.
    pub fn open(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
        Self::new(BufReader::with_capacity(1 << 17, file), path)
    }
}

impl<R: Read> ArisReader<R> {
    /// Reads the file header from `source`; `origin` names the data in errors.
    pub fn new(mut source: R, origin: &Path) -> Result<Self> {
        let bytes = read_up_to(&mut source, HEADER_LEN, origin)?;
        if bytes.is_empty() {
            return Err(Error::EmptyFile {
                path: origin.into(),
            });
        }
        let f = Fields(&bytes);
        let version = f.u32(0).unwrap_or(0);
        if version != ARIS_VERSION {
            return Err(Error::UnsupportedFormat {
                path: origin.into(),
                detail: format!(
                    "not an ARIS recording: version 0x{version:08X}, ARIS has 0x{ARIS_VERSION:08X}"
                ),
            });
        }
        if bytes.len() < HEADER_LEN {
            return Err(Error::Truncated {
                path: origin.into(),
                offset: 0,
                detail: format!(
                    "the file header needs {HEADER_LEN} bytes, the file has {}",
                    bytes.len()
                ),
            });
        }
        let header = ArisFileHeader {
            version,
            frame_count: f.u32(4).unwrap_or(0),
            num_raw_beams: f.u32(16).unwrap_or(0),
            samples_per_channel: f.u32(24).unwrap_or(0),
            serial_number: f.u32(44).unwrap_or(0),
        };
        Ok(Self {
            source,
            origin: origin.into(),
            header,
            offset: HEADER_LEN as u64,
            finished: false,
        })
    }

    /// The file header.
    pub fn header(&self) -> &ArisFileHeader {
        &self.header
    }

    /// Byte offset of the next frame.
    pub fn offset(&self) -> u64 {
        self.offset
    }

    /// The next frame, `None` at the end. A frame cut short is [`Error::Truncated`]; a frame
    /// whose ping mode is unknown or whose size is zero is [`Error::Corrupt`]. Reads never
    /// allocate more than the bytes the source holds.
    #[allow(clippy::should_implement_trait)] // mirrors `XtfReader::next_packet`
    pub fn next_frame(&mut self) -> Option<Result<ArisFrame>> {
        if self.finished {
            return None;
        }
        let result = self.read_frame();
        self.finished = !matches!(result, Ok(Some(_)));
        result.transpose()
    }

    fn read_frame(&mut self) -> Result<Option<ArisFrame>> {
        let start = self.offset;
        let bytes = read_up_to(&mut self.source, HEADER_LEN, &self.origin)?;
        if bytes.is_empty() {
            return Ok(None);
        }
        let truncated = |detail: String| Error::Truncated {
            path: self.origin.clone(),
            offset: start,
            detail,
        };
        if bytes.len() < HEADER_LEN {
            return Err(truncated(format!(
                "frame header needs {HEADER_LEN} bytes, {} remain",
                bytes.len()
            )));
        }
        let f = Fields(&bytes);
        let u = |at| f.u32(at).unwrap_or(0);
        let header = ArisFrameHeader {
            frame_index: u(0),
            frame_time_us: f.u64(4).unwrap_or(0),
            sonar_time_us: f.u64(20).unwrap_or(0),
            ping_mode: u(436),
            window_start: f.f32(52).unwrap_or(0.0),
            window_length: f.f32(56).unwrap_or(0.0),
            sample_period_us: u(452),
            sound_speed: f.f32(464).unwrap_or(0.0),
            samples_per_beam: u(468),
            sample_start_delay_us: u(476),
            reordered_samples: u(516),
        };
        let corrupt = |detail: String| Error::Corrupt {
            path: self.origin.clone(),
            detail: format!("frame at byte {start}: {detail}"),
        };
        let beams = beams_for_ping_mode(header.ping_mode)
            .ok_or_else(|| corrupt(format!("unknown ping mode {}", header.ping_mode)))?;
        if header.samples_per_beam == 0 {
            return Err(corrupt("zero samples per beam".into()));
        }
        if !(header.sound_speed.is_finite() && header.sound_speed > 0.0) {
            return Err(corrupt(format!(
                "sound speed {} m/s (must be finite and > 0 to place samples in range)",
                header.sound_speed
            )));
        }
        let size = beams as usize * header.samples_per_beam as usize;
        let data = read_up_to(&mut self.source, size, &self.origin)?;
        if data.len() < size {
            return Err(truncated(format!(
                "frame data needs {size} bytes, {} remain",
                data.len()
            )));
        }
        self.offset += (HEADER_LEN + size) as u64;
        let samples = GrayImage::from_raw(beams, header.samples_per_beam, data)
            .expect("beams × samples bytes");
        Ok(Some(ArisFrame {
            header,
            beams,
            samples,
        }))
    }
}

/// How [`fan_image`] lays beams out in angle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FanGeometry {
    /// Total horizontal field of view, degrees. The SDK's per-model beam-angle tables are not
    /// reproduced here; beams are taken as equally spaced over this field (a stated linear
    /// approximation): 28° for 48 and 96 beams (ARIS 1200/1800), 30° for 64 and 128 (ARIS 3000).
    pub field_of_view_deg: f64,
    /// Output width in pixels; the height follows from the fan's aspect ratio.
    pub width: u32,
}

impl FanGeometry {
    /// The documented default for a beam count, 600 pixels wide.
    pub fn for_beams(beams: u32) -> Self {
        let field_of_view_deg = if beams == 64 || beams == 128 {
            30.0
        } else {
            28.0
        };
        Self {
            field_of_view_deg,
            width: 600,
        }
    }
}

/// The frame resampled to a Cartesian fan for people to look at: apex at the bottom centre,
/// range upward, nearest sample and nearest beam per pixel; pixels outside the fan are 0.
/// Beam 0 is the right-most.
pub fn fan_image(frame: &ArisFrame, geometry: &FanGeometry) -> GrayImage {
    let (beams, samples) = (frame.beams as f64, f64::from(frame.header.samples_per_beam));
    let r0 = frame.header.sample_range(0.0);
    let r1 = frame
        .header
        .sample_range(samples - 1.0)
        .max(r0 + f64::EPSILON);
    let half = (geometry.field_of_view_deg / 2.0).to_radians();
    // Metres spanned: x in [−r1 sin(half), r1 sin(half)], y in [r0 cos(half), r1].
    let (x_extent, y_min) = (r1 * half.sin(), r0 * half.cos());
    let width = geometry.width.max(2);
    let scale = (2.0 * x_extent) / f64::from(width - 1);
    let height = (((r1 - y_min) / scale).ceil() as u32).clamp(2, 20_000);
    let sample_step = (r1 - r0) / (samples - 1.0).max(1.0);
    let beam_step = 2.0 * half / beams;
    GrayImage::from_fn(width, height, |px, py| {
        let x = f64::from(px) * scale - x_extent;
        let y = r1 - f64::from(py) * scale;
        let (r, angle) = ((x * x + y * y).sqrt(), x.atan2(y));
        if r < r0 || r > r1 || angle.abs() > half {
            return image::Luma([0]);
        }
        let sample = ((r - r0) / sample_step).round() as u32;
        // Beam 0 is on the right (positive x).
        let beam = (((half - angle) / beam_step).floor() as u32).min(frame.beams - 1);
        let beam = frame.beams - 1 - beam;
        *frame
            .samples
            .get_pixel(beam, sample.min(frame.header.samples_per_beam - 1))
    })
}
