//! Blueprint Subsea Oculus multibeam imaging sonar (forward-looking): the ping messages the
//! sonar sends over the network, recorded back to back (as `liboculus` dumps them, `.raw`).
//! ViewPoint's `.oculus` log files wrap these messages in another container and are not read.
//!
//! Layout (packed little-endian): each message is a 16-byte header (`oculusId` 0x4F53, source
//! and destination device, `msgId`, `msgVersion`, `payloadSize`, a spare) and `payloadSize`
//! bytes. A *simple ping result* (`msgId` 35, version 0 or 1) repeats the fire message that
//! asked for it (mode, flags, range, gain, speed of sound, salinity), then gives the ping's
//! id, frequency, the speed of sound used, the data size (0: 8-bit samples), the range
//! resolution, the range and beam counts, the image's offset and size, and the message size;
//! the beams' bearings follow (`i16`, hundredths of a degree), and the image lies at its
//! offset from the message's start: one row per range (nearest first) of one byte per beam,
//! each row led by a 4-byte gain when flag bit 2 is set. The field offsets were checked on
//! `liboculus`'s test pings (`fixtures/oculus/`): this module's tests read back the values an
//! independent reading of them gives (ping 415323, 703 ranges × 256 beams, 2 m range, 1490.7
//! m/s, bearings ±30°) and those liboculus's own tests assert (message 35, a 182 000-byte
//! payload). Other messages in the stream (status, user configuration) are skipped.

use crate::error::{Error, Result};
use crate::fields::{Fields, append_up_to, read_up_to};
use image::GrayImage;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};

/// `oculusId`, the first two bytes of every message ("SO" as stored).
pub const OCULUS_ID: u16 = 0x4F53;
/// `msgId` of a simple ping result.
pub const SIMPLE_PING_RESULT: u16 = 35;

const MESSAGE_HEADER_LEN: usize = 16;
/// Bytes of a version-1 simple ping result before its bearings, the message header included.
const PING_FIELDS_LEN: usize = 122;
/// The largest ping payload read, 128 MiB: 512 beams (the most an Oculus forms) × 65 535
/// ranges (the count's limit) of 2-byte samples, each row with its 4-byte gain, is 64.3 MiB.
/// A larger size is corrupt, refused before its bytes are read.
const MAX_PING_LEN: usize = 1 << 27;
/// Flag bit 2 of the fire message: each image row is led by a 4-byte gain.
const GAIN_PER_ROW: u8 = 0x04;

/// One ping: what places its samples in range and bearing, and the samples.
#[derive(Clone, Debug, PartialEq)]
pub struct OculusPing {
    /// `pingId`, counted by the sonar.
    pub ping_id: u32,
    /// Index of the message in the file (0-based, every message counted).
    pub message_index: usize,
    /// The fire message's `masterMode` (1: low frequency, wide aperture; 2: high frequency).
    pub master_mode: u8,
    /// The fire message's flags: bit 0, the range is in metres (else percent); bit 2, a gain
    /// leads each image row.
    pub flags: u8,
    /// The range asked for, metres or percent ([`OculusPing::range_in_metres`]).
    pub range: f64,
    /// The gain asked for, percent.
    pub gain_percent: f64,
    /// Acoustic frequency, Hz.
    pub frequency_hz: f64,
    /// Speed of sound used to place the samples, m/s.
    pub speed_of_sound: f64,
    /// Range spacing of the samples, m.
    pub range_resolution_m: f64,
    /// Bearing of each beam, degrees (positive to starboard), in column order.
    pub bearings_deg: Vec<f64>,
    /// The samples as an image: row = range (nearest first), column = beam.
    pub samples: GrayImage,
}

impl OculusPing {
    /// Whether [`OculusPing::range`] is in metres (flag bit 0), not a percentage.
    pub fn range_in_metres(&self) -> bool {
        self.flags & 1 != 0
    }

    /// Range of row `i` (fractional rows allowed), metres: `i · range_resolution`. The ping
    /// gives no start range, so row 0 is taken to be at the transducer; the last row then lies
    /// at the range asked for (702 × 2.842 mm = 1.995 m on the fixture's 2 m ping).
    pub fn row_range(&self, i: f64) -> f64 {
        i * self.range_resolution_m
    }

    /// The mean angle between neighbouring beams, radians (0 with fewer than two beams).
    pub fn beam_spacing_rad(&self) -> f64 {
        match (self.bearings_deg.first(), self.bearings_deg.last()) {
            (Some(first), Some(last)) if self.bearings_deg.len() > 1 => {
                (last - first).abs().to_radians() / (self.bearings_deg.len() - 1) as f64
            }
            _ => 0.0,
        }
    }
}

/// The ping drawn as a Cartesian fan for people to look at, `width` pixels wide (at least 2):
/// the transducer at the bottom centre, range upward, each pixel the nearest sample of the
/// beam whose bearing is nearest its own; pixels outside the fan are 0. Bearings are positive
/// to starboard, drawn to the right.
///
/// ```
/// let path = test_fixtures::path("oculus/one_ping_8bit.raw");
/// let ping = sonar_io::oculus::OculusReader::open(&path)?.next_ping().expect("a ping")?;
/// let fan = sonar_io::oculus::fan_picture(&ping, 600);
/// // ±30° and half a beam over 2 m: 600 pixels across, 597 up.
/// assert_eq!(fan.dimensions(), (600, 597));
/// # Ok::<(), sonar_io::Error>(())
/// ```
pub fn fan_picture(ping: &OculusPing, width: u32) -> GrayImage {
    let (beams, ranges) = ping.samples.dimensions();
    let bearings = &ping.bearings_deg;
    let (lowest, highest) = bearings
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &b| {
            (lo.min(b), hi.max(b))
        });
    let half_beam = ping.beam_spacing_rad().to_degrees() / 2.0;
    let (from, to) = (lowest - half_beam, highest + half_beam);
    let widest = from.abs().max(to.abs()).clamp(1e-3, 89.0).to_radians();
    let far = ping.row_range(f64::from(ranges) - 1.0).max(f64::EPSILON);
    let width = width.max(2);
    let scale = 2.0 * far * widest.sin() / f64::from(width - 1);
    let height = ((far / scale).ceil() as u32).clamp(2, 20_000);
    // Beams in order of bearing, for the nearest-bearing search.
    let mut by_bearing: Vec<(f64, u32)> = bearings.iter().copied().zip(0..beams).collect();
    by_bearing.sort_by(|a, b| a.0.total_cmp(&b.0));
    let nearest_beam = |angle: f64| {
        let i = by_bearing.partition_point(|&(b, _)| b < angle);
        let below = i.checked_sub(1).map(|j| by_bearing[j]);
        let above = by_bearing.get(i).copied();
        match (below, above) {
            (Some(b), Some(a)) if angle - b.0 <= a.0 - angle => b.1,
            (_, Some(a)) => a.1,
            (Some(b), None) => b.1,
            (None, None) => 0,
        }
    };
    GrayImage::from_fn(width, height, |px, py| {
        let x = f64::from(px) * scale - far * widest.sin();
        let y = far - f64::from(py) * scale;
        let (r, angle) = ((x * x + y * y).sqrt(), x.atan2(y).to_degrees());
        if r > far || angle < from || angle > to {
            return image::Luma([0]);
        }
        let row = ((r / ping.range_resolution_m).round() as u32).min(ranges - 1);
        *ping.samples.get_pixel(nearest_beam(angle), row)
    })
}

/// Streams the pings of a recorded Oculus message stream.
///
/// ```
/// let path = test_fixtures::path("oculus/one_ping_8bit.raw");
/// let mut reader = sonar_io::oculus::OculusReader::open(&path)?;
/// let ping = reader.next_ping().expect("one ping")?;
/// assert_eq!((ping.samples.width(), ping.samples.height()), (256, 703));
/// assert_eq!(ping.ping_id, 415323);
/// assert!(reader.next_ping().is_none());
/// # Ok::<(), sonar_io::Error>(())
/// ```
pub struct OculusReader<R> {
    source: R,
    origin: PathBuf,
    offset: u64,
    messages: usize,
    finished: bool,
}

impl OculusReader<BufReader<std::fs::File>> {
    /// Opens a recording. Its first bytes are checked by the first [`OculusReader::next_ping`].
    pub fn open(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
        Ok(Self::new(BufReader::with_capacity(1 << 18, file), path))
    }
}

impl<R: Read> OculusReader<R> {
    /// Reads messages from `source`; `origin` names the data in errors.
    pub fn new(source: R, origin: &Path) -> Self {
        Self {
            source,
            origin: origin.into(),
            offset: 0,
            messages: 0,
            finished: false,
        }
    }

    /// Byte offset of the next message.
    pub fn offset(&self) -> u64 {
        self.offset
    }

    /// The next ping, `None` at the end. An empty file is [`Error::EmptyFile`]; a first message
    /// that is not an Oculus message is [`Error::UnsupportedFormat`]; a message cut short is
    /// [`Error::Truncated`]; a later message without the Oculus id, or a ping whose counts,
    /// offsets or sizes do not fit its message, is [`Error::Corrupt`]; 16-bit samples and
    /// version-2 pings are [`Error::UnsupportedFormat`]. Reads never allocate more than the
    /// bytes the source holds.
    #[allow(clippy::should_implement_trait)] // mirrors `ArisReader::next_frame`
    pub fn next_ping(&mut self) -> Option<Result<OculusPing>> {
        if self.finished {
            return None;
        }
        let result = self.read_ping();
        self.finished = !matches!(result, Ok(Some(_)));
        result.transpose()
    }

    fn read_ping(&mut self) -> Result<Option<OculusPing>> {
        loop {
            let start = self.offset;
            let header = read_up_to(&mut self.source, MESSAGE_HEADER_LEN, &self.origin)?;
            if header.is_empty() {
                return if start == 0 {
                    Err(Error::EmptyFile {
                        path: self.origin.clone(),
                    })
                } else {
                    Ok(None)
                };
            }
            let f = Fields(&header);
            let id = f.u16(0).unwrap_or(0);
            if id != OCULUS_ID {
                let detail = format!(
                    "message at byte {start}: id 0x{id:04X}, Oculus messages start with 0x{OCULUS_ID:04X}"
                );
                return Err(if start == 0 {
                    Error::UnsupportedFormat {
                        path: self.origin.clone(),
                        detail: format!("not an Oculus message stream: {detail}"),
                    }
                } else {
                    Error::Corrupt {
                        path: self.origin.clone(),
                        detail,
                    }
                });
            }
            let truncated = |detail: String| Error::Truncated {
                path: self.origin.clone(),
                offset: start,
                detail,
            };
            if header.len() < MESSAGE_HEADER_LEN {
                return Err(truncated(format!(
                    "a message header needs {MESSAGE_HEADER_LEN} bytes, {} remain",
                    header.len()
                )));
            }
            let (msg_id, version) = (f.u16(6).unwrap_or(0), f.u16(8).unwrap_or(0));
            let payload_len = f.u32(10).unwrap_or(0) as usize;
            let index = self.messages;
            if msg_id != SIMPLE_PING_RESULT {
                // Another kind of message: passed over without holding its bytes.
                let skipped = std::io::copy(
                    &mut (&mut self.source).take(payload_len as u64),
                    &mut std::io::sink(),
                )
                .map_err(|e| Error::io(&self.origin, e))?;
                if skipped < payload_len as u64 {
                    return Err(truncated(format!(
                        "the message's payload needs {payload_len} bytes, {skipped} remain"
                    )));
                }
                self.offset += (MESSAGE_HEADER_LEN + payload_len) as u64;
                self.messages += 1;
                continue;
            }
            if payload_len > MAX_PING_LEN {
                return Err(Error::Corrupt {
                    path: self.origin.clone(),
                    detail: format!(
                        "ping message at byte {start}: a {payload_len}-byte payload, more than \
                         any ping holds ({MAX_PING_LEN} bytes)"
                    ),
                });
            }
            // The payload read onto the header: the whole message in one buffer.
            let mut message = header;
            let read = append_up_to(&mut self.source, payload_len, &self.origin, &mut message)?;
            if read < payload_len {
                return Err(truncated(format!(
                    "the message's payload needs {payload_len} bytes, {read} remain"
                )));
            }
            self.offset += (MESSAGE_HEADER_LEN + payload_len) as u64;
            self.messages += 1;
            return self.parse_ping(&message, version, index, start).map(Some);
        }
    }

    /// A simple ping result from its whole message (header and payload).
    fn parse_ping(
        &self,
        message: &[u8],
        version: u16,
        message_index: usize,
        start: u64,
    ) -> Result<OculusPing> {
        let corrupt = |detail: String| Error::Corrupt {
            path: self.origin.clone(),
            detail: format!("ping message at byte {start}: {detail}"),
        };
        let unsupported = |detail: String| Error::UnsupportedFormat {
            path: self.origin.clone(),
            detail: format!("ping message at byte {start}: {detail}"),
        };
        if version > 1 {
            return Err(unsupported(format!(
                "version {version} (only version 0 and 1 pings are read)"
            )));
        }
        if message.len() < PING_FIELDS_LEN {
            return Err(corrupt(format!(
                "{} bytes, a ping's fields need {PING_FIELDS_LEN}",
                message.len()
            )));
        }
        let f = Fields(message);
        let flags = f.u8(20).unwrap_or(0);
        let data_size = f.u8(97).unwrap_or(0);
        if data_size != 0 {
            return Err(unsupported(format!(
                "data size {data_size} (only 8-bit samples, data size 0, are read)"
            )));
        }
        let ranges = usize::from(f.u16(106).unwrap_or(0));
        let beams = usize::from(f.u16(108).unwrap_or(0));
        let image_offset = f.u32(110).unwrap_or(0) as usize;
        let image_len = f.u32(114).unwrap_or(0) as usize;
        if ranges == 0 || beams == 0 {
            return Err(corrupt(format!("{ranges} ranges × {beams} beams")));
        }
        let bearings_end = PING_FIELDS_LEN + 2 * beams;
        let gain = if flags & GAIN_PER_ROW != 0 { 4 } else { 0 };
        let stride = beams + gain;
        let fits = image_offset >= bearings_end
            && image_offset
                .checked_add(image_len)
                .is_some_and(|end| end <= message.len());
        if !fits {
            return Err(corrupt(format!(
                "the image ({image_len} bytes at offset {image_offset}) does not fit between the \
                 {beams} bearings (to byte {bearings_end}) and the message's end ({} bytes)",
                message.len()
            )));
        }
        if image_len != ranges * stride {
            return Err(corrupt(format!(
                "the image has {image_len} bytes, {ranges} ranges of {stride} bytes need {}",
                ranges * stride
            )));
        }
        let range_resolution_m = f.f64(98).unwrap_or(f64::NAN);
        if !(range_resolution_m.is_finite() && range_resolution_m > 0.0) {
            return Err(corrupt(format!(
                "range resolution {range_resolution_m} m (must be finite and > 0 to place samples in range)"
            )));
        }
        let bearings_deg = (0..beams)
            .map(|b| f64::from(f.u16(PING_FIELDS_LEN + 2 * b).unwrap_or(0) as i16) / 100.0)
            .collect();
        let image = &message[image_offset..image_offset + image_len];
        let mut samples = Vec::with_capacity(ranges * beams);
        for row in image.chunks_exact(stride) {
            samples.extend_from_slice(&row[gain..]);
        }
        let samples = GrayImage::from_raw(beams as u32, ranges as u32, samples)
            .expect("ranges × beams bytes");
        Ok(OculusPing {
            ping_id: f.u32(53).unwrap_or(0),
            message_index,
            master_mode: f.u8(16).unwrap_or(0),
            flags,
            range: f.f64(21).unwrap_or(f64::NAN),
            gain_percent: f.f64(29).unwrap_or(f64::NAN),
            frequency_hz: f.f64(61).unwrap_or(f64::NAN),
            speed_of_sound: f.f64(85).unwrap_or(f64::NAN),
            range_resolution_m,
            bearings_deg,
            samples,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixture() -> Vec<u8> {
        std::fs::read(test_fixtures::path("oculus/one_ping_8bit.raw")).unwrap()
    }

    fn pings(bytes: &[u8]) -> Vec<Result<OculusPing>> {
        let mut reader = OculusReader::new(bytes, Path::new("pings.raw"));
        std::iter::from_fn(|| reader.next_ping()).collect()
    }

    #[test]
    fn the_liboculus_ping_reads_as_its_documented_values() {
        let ping = pings(&fixture()).remove(0).unwrap();
        assert_eq!(ping.ping_id, 415_323);
        assert_eq!(
            (ping.master_mode, ping.range, ping.gain_percent),
            (2, 2.0, 50.0)
        );
        assert_eq!(ping.flags, 0x19);
        assert!(ping.range_in_metres());
        assert!((ping.frequency_hz - 2_098_881.0).abs() < 1.0);
        assert!((ping.speed_of_sound - 1490.7).abs() < 0.05);
        assert!((ping.range_resolution_m - 0.00284).abs() < 5e-6);
        assert_eq!((ping.samples.width(), ping.samples.height()), (256, 703));
        // Bearings from −30° to +30°, evenly spread.
        assert_eq!(ping.bearings_deg.first(), Some(&-30.0));
        assert_eq!(ping.bearings_deg.last(), Some(&30.0));
        assert!((ping.beam_spacing_rad() - 60f64.to_radians() / 255.0).abs() < 1e-12);
        // 703 rows of the 2 m window: the last row about 2 m out.
        assert!((ping.row_range(702.0) - 2.0).abs() < 0.01);
        // The image is the message's last 179 968 bytes, unchanged.
        assert_eq!(ping.samples.as_raw()[..], fixture()[2048..]);
    }

    #[test]
    fn the_fan_picture_takes_each_pixel_from_its_range_and_bearing() {
        let ping = pings(&fixture()).remove(0).unwrap();
        let fan = fan_picture(&ping, 600);
        let (w, h) = fan.dimensions();
        assert_eq!((w, h), (600, 597));
        // The far corners lie beyond ±30°: no data.
        assert_eq!((fan.get_pixel(0, 0)[0], fan.get_pixel(w - 1, 0)[0]), (0, 0));
        // Just right of the middle (x = half a pixel, bearing just above 0°): beam 128 (+0.11°;
        // beam 127 is at −0.11°), the sample nearest the pixel's range. The fan is as wide as
        // the outer beams' edges, 30° and half a beam spacing each side.
        let far = ping.row_range(702.0);
        let widest = 30f64.to_radians() + ping.beam_spacing_rad() / 2.0;
        let scale = 2.0 * far * widest.sin() / 599.0;
        for py in [10, 100, 200, 400] {
            let (x, y) = (0.5 * scale, far - f64::from(py) * scale);
            let row = ((x * x + y * y).sqrt() / ping.range_resolution_m).round() as u32;
            assert_eq!(
                fan.get_pixel(300, py),
                ping.samples.get_pixel(128, row),
                "row {py}"
            );
            assert_eq!(
                fan.get_pixel(299, py),
                ping.samples.get_pixel(127, row),
                "row {py}"
            );
        }
    }

    #[test]
    fn other_messages_are_skipped_and_gain_prefixes_dropped() {
        let ping = fixture();
        // A status-like message (id 1, 4 bytes of payload) before the ping.
        let mut other = ping[..16].to_vec();
        other[6..8].copy_from_slice(&1u16.to_le_bytes());
        other[10..14].copy_from_slice(&4u32.to_le_bytes());
        other.extend_from_slice(&[9, 9, 9, 9]);
        let stream = [other, ping.clone()].concat();
        let found = pings(&stream);
        assert_eq!(found.len(), 1);
        assert_eq!(found[0].as_ref().unwrap().message_index, 1);
        // The same ping with a 4-byte gain before each row.
        let (ranges, beams) = (703, 256);
        let mut gained = ping[..2048].to_vec();
        gained[20] |= GAIN_PER_ROW;
        for row in ping[2048..].chunks_exact(beams) {
            gained.extend_from_slice(&[1, 2, 3, 4]);
            gained.extend_from_slice(row);
        }
        let payload = (gained.len() - 16) as u32;
        gained[10..14].copy_from_slice(&payload.to_le_bytes());
        gained[114..118].copy_from_slice(&((ranges * (beams + 4)) as u32).to_le_bytes());
        let read = pings(&gained).remove(0).unwrap();
        assert_eq!(read.samples.as_raw()[..], ping[2048..]);
    }

    #[test]
    fn damage_is_a_clear_error_naming_the_file() {
        let ping = fixture();
        let message = |bytes: &[u8]| pings(bytes).remove(0).unwrap_err().to_string();
        assert!(matches!(pings(&[])[0], Err(Error::EmptyFile { .. })));
        assert!(message(b"PNG not a sonar").contains("not an Oculus message stream"));
        let cut = message(&ping[..100_000]);
        assert!(
            cut.contains("pings.raw") && cut.contains("payload needs 182000"),
            "{cut}"
        );
        assert!(message(&ping[..10]).contains("message header needs 16"));
        // One field of the ping changed at a time: (offset, new bytes, what the error says).
        let nan = f64::NAN.to_le_bytes();
        let damaged: [(usize, &[u8], &str); 6] = [
            (106, &0u16.to_le_bytes(), "0 ranges"),
            (110, &u32::MAX.to_le_bytes(), "does not fit"),
            (97, &[1], "only 8-bit"),
            (8, &2u16.to_le_bytes(), "version 2"),
            (98, &nan, "range resolution"),
            (10, &u32::MAX.to_le_bytes(), "more than any ping holds"),
        ];
        for (at, bytes, says) in damaged {
            let mut bad = ping.clone();
            bad[at..at + bytes.len()].copy_from_slice(bytes);
            let said = message(&bad);
            assert!(said.contains(says), "byte {at}: {said}");
        }
        // A second message without the id: the first ping is kept, then the damage.
        let stream = [ping.clone(), vec![0; 16]].concat();
        let found = pings(&stream);
        assert!(found[0].is_ok());
        assert!(matches!(found[1], Err(Error::Corrupt { .. })));
    }
}
