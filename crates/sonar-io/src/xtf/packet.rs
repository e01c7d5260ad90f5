//! XTF data packets: the common header, side-scan pings (type 0) and attitude (type 3).

use super::header::ChannelInfo;
use crate::fields::Fields;

/// Every packet starts with this 16-bit magic number.
pub const MAGIC: u16 = 0xFACE;
/// Bytes of the header common to all packets (magic … `NumBytesThisRecord`).
pub const PACKET_HEADER_LEN: usize = 14;
const PING_HEADER_LEN: usize = 256;
const CHANNEL_HEADER_LEN: usize = 64;

/// `HeaderType` codes decoded here.
pub mod header_type {
    /// `XTF_HEADER_SONAR`: side-scan ping.
    pub const SONAR: u8 = 0;
    /// `XTF_HEADER_ATTITUDE`.
    pub const ATTITUDE: u8 = 3;
    /// `XTF_HEADER_POS_RAW_NAVIGATION`.
    pub const POS_RAW_NAVIGATION: u8 = 107;

    /// Whether this crate decodes packets of `header_type` (others are skipped by length).
    pub fn is_decoded(header_type: u8) -> bool {
        matches!(header_type, SONAR | ATTITUDE | POS_RAW_NAVIGATION)
    }
}

/// Date and time as XTF stores them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct XtfTime {
    /// Year, four digits as recorded.
    pub year: u16,
    /// Month 1–12.
    pub month: u8,
    /// Day 1–31.
    pub day: u8,
    /// Hour 0–23, in the recorder's clock (XTF does not say which zone; usually UTC).
    pub hour: u8,
    /// Minute 0–59.
    pub minute: u8,
    /// Second 0–59.
    pub second: u8,
    /// Milliseconds (pings store hundredths; converted here).
    pub millisecond: u16,
}

impl std::fmt::Display for XtfTime {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{:04}-{:02}-{:02} {:02}:{:02}:{:02}.{:03}",
            self.year, self.month, self.day, self.hour, self.minute, self.second, self.millisecond
        )
    }
}

/// How a packet stores the fraction of a second that follows its `Seconds` byte.
#[derive(Clone, Copy)]
enum SubSecond {
    /// One byte of hundredths (ping headers).
    Hundredths,
    /// A 16-bit count of milliseconds (attitude).
    Milliseconds,
    /// A 16-bit count of tenths of a millisecond (raw navigation).
    TenthsOfMilliseconds,
}

impl XtfTime {
    /// Year (u16), month, day, hour, minute, second (u8 each) from byte `at`, then the
    /// sub-second field; missing bytes read as 0.
    fn read(f: &Fields<'_>, at: usize, sub: SubSecond) -> Self {
        let byte = |k| f.u8(at + k).unwrap_or(0);
        let millisecond = match sub {
            SubSecond::Hundredths => u16::from(byte(7)) * 10,
            SubSecond::Milliseconds => f.u16(at + 7).unwrap_or(0),
            SubSecond::TenthsOfMilliseconds => f.u16(at + 7).unwrap_or(0) / 10,
        };
        XtfTime {
            year: f.u16(at).unwrap_or(0),
            month: byte(2),
            day: byte(3),
            hour: byte(4),
            minute: byte(5),
            second: byte(6),
            millisecond,
        }
    }
}

/// The fields of a side-scan ping header (`XTFPINGHEADER`) that a survey user needs.
#[derive(Clone, Debug, PartialEq)]
pub struct PingHeader {
    /// When the ping was transmitted.
    pub time: XtfTime,
    /// The recorder's running ping counter (`PingNumber`): not always from 0 or contiguous.
    pub ping_number: u32,
    /// Sound velocity as recorded (Isis stores half the speed, m/s).
    pub sound_velocity: f32,
    /// Sensor easting or longitude (`SensorXcoordinate`), per the header's `nav_units`.
    pub sensor_x: f64,
    /// Sensor northing or latitude (`SensorYcoordinate`).
    pub sensor_y: f64,
    /// Sensor speed, knots.
    pub sensor_speed: f32,
    /// Sensor depth, metres.
    pub sensor_depth: f32,
    /// Sensor altitude above the seabed, metres (`SensorPrimaryAltitude`).
    pub altitude: f32,
    /// Sensor heading, degrees.
    pub heading: f32,
    /// Sensor pitch, degrees.
    pub pitch: f32,
    /// Sensor roll, degrees.
    pub roll: f32,
    /// Layback, metres.
    pub layback: f32,
}

/// Sample storage of one channel of one ping, borrowed from the packet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Samples<'a> {
    /// 1-byte unsigned samples.
    U8(&'a [u8]),
    /// 2-byte unsigned samples, little-endian.
    U16(&'a [u8]),
    /// 4-byte unsigned samples, little-endian.
    U32(&'a [u8]),
    /// 4-byte IEEE floats, little-endian.
    F32(&'a [u8]),
}

impl Samples<'_> {
    /// Number of samples.
    pub fn len(&self) -> usize {
        match self {
            Samples::U8(b) => b.len(),
            Samples::U16(b) => b.len() / 2,
            Samples::U32(b) | Samples::F32(b) => b.len() / 4,
        }
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Appends the samples as `u16` (u8 widened; u32 saturated; f32 rounded and clamped).
    pub fn extend_u16(&self, out: &mut Vec<u16>) {
        match *self {
            Samples::U8(b) => out.extend(b.iter().map(|&v| u16::from(v))),
            Samples::U16(b) => {
                out.extend(b.chunks_exact(2).map(|c| u16::from_le_bytes([c[0], c[1]])))
            }
            Samples::U32(b) => out.extend(b.chunks_exact(4).map(|c| {
                u32::from_le_bytes([c[0], c[1], c[2], c[3]]).min(u32::from(u16::MAX)) as u16
            })),
            Samples::F32(b) => out.extend(b.chunks_exact(4).map(|c| {
                let v = f32::from_le_bytes([c[0], c[1], c[2], c[3]]);
                // `as` saturates and maps NaN to 0.
                v.round() as u16
            })),
        }
    }
}

/// One channel of a ping (`XTFPINGCHANHEADER` and its samples).
#[derive(Clone, Debug, PartialEq)]
pub struct PingChannel<'a> {
    /// Channel number (index into the file's sonar channels: 0 port, 1 starboard, …).
    pub channel_number: u16,
    /// Slant range of the last sample, metres.
    pub slant_range: f32,
    /// Ground range, metres, if the recorder computed one.
    pub ground_range: f32,
    /// Time delay to the first sample, seconds.
    pub time_delay: f32,
    /// Duration of the recorded window, seconds.
    pub time_duration: f32,
    /// Seconds per ping.
    pub seconds_per_ping: f32,
    /// Frequency, kHz.
    pub frequency: u16,
    /// The samples, in stored order.
    pub samples: Samples<'a>,
}

/// A side-scan ping: header and channels.
#[derive(Clone, Debug, PartialEq)]
pub struct SonarPing<'a> {
    /// Time, counter, navigation and attitude of the ping.
    pub header: PingHeader,
    /// Channels in stored order.
    pub channels: Vec<PingChannel<'a>>,
}

/// An attitude packet (`XTFATTITUDEDATA`).
#[derive(Clone, Debug, PartialEq)]
pub struct Attitude {
    /// When the attitude was measured.
    pub time: XtfTime,
    /// System time tag, ms.
    pub time_tag: u32,
    /// Pitch, degrees, nose up positive.
    pub pitch: f32,
    /// Roll, degrees, starboard down positive.
    pub roll: f32,
    /// Heave, metres, up positive.
    pub heave: f32,
    /// Yaw, degrees.
    pub yaw: f32,
    /// Heading, degrees.
    pub heading: f32,
}

/// A raw navigation fix (`XTFPOSRAWNAVIGATION`, header type 107).
#[derive(Clone, Debug, PartialEq)]
pub struct RawNavigation {
    /// Fix time (the field's tenths of milliseconds rounded down to milliseconds).
    pub time: XtfTime,
    /// Raw Y coordinate (latitude or northing).
    pub y: f64,
    /// Raw X coordinate (longitude or easting).
    pub x: f64,
    /// Altitude, metres (may hold an RTK height).
    pub altitude: f64,
    /// Pitch, degrees.
    pub pitch: f32,
    /// Roll, degrees.
    pub roll: f32,
    /// Heave, metres.
    pub heave: f32,
    /// Heading, degrees.
    pub heading: f32,
}

/// One packet of the stream, decoded where this crate knows its type.
#[derive(Clone, Debug, PartialEq)]
pub enum Packet<'a> {
    /// Header type 0.
    Sonar(SonarPing<'a>),
    /// Header type 3.
    Attitude(Attitude),
    /// Header type 107.
    Navigation(RawNavigation),
    /// Any other header type: skipped by its `NumBytesThisRecord`.
    Other {
        /// The header type.
        header_type: u8,
        /// The record's size in bytes.
        len: usize,
    },
}

/// The common 14 bytes of every packet.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct PacketHeader {
    pub magic: u16,
    pub header_type: u8,
    pub channels_to_follow: u16,
    pub len: u32,
}

impl PacketHeader {
    pub fn parse(b: &[u8; PACKET_HEADER_LEN]) -> Self {
        let f = Fields(b);
        Self {
            magic: f.u16(0).unwrap_or(0),
            header_type: b[2],
            channels_to_follow: f.u16(4).unwrap_or(0),
            len: f.u32(10).unwrap_or(0),
        }
    }
}

/// Why a packet's body could not be decoded.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum PacketProblem {
    TooShort {
        needed: usize,
        len: usize,
    },
    UnknownChannel(u16),
    UnsupportedSampleFormat {
        channel: u16,
        format: u8,
        bytes_per_sample: u16,
    },
}

/// Decodes a whole record (`record` starts at the magic number).
pub(crate) fn decode<'a>(
    header: PacketHeader,
    record: &'a [u8],
    channels: &[ChannelInfo],
) -> Result<Packet<'a>, PacketProblem> {
    match header.header_type {
        header_type::SONAR => decode_ping(header, record, channels).map(Packet::Sonar),
        header_type::ATTITUDE => decode_attitude(record).map(Packet::Attitude),
        header_type::POS_RAW_NAVIGATION => decode_navigation(record).map(Packet::Navigation),
        other => Ok(Packet::Other {
            header_type: other,
            len: record.len(),
        }),
    }
}

fn too_short(needed: usize, record: &[u8]) -> PacketProblem {
    PacketProblem::TooShort {
        needed,
        len: record.len(),
    }
}

fn decode_ping<'a>(
    header: PacketHeader,
    record: &'a [u8],
    infos: &[ChannelInfo],
) -> Result<SonarPing<'a>, PacketProblem> {
    let f = Fields(record);
    let g = |v: Option<f32>| v.unwrap_or(0.0);
    let ping = PingHeader {
        time: XtfTime::read(&f, 14, SubSecond::Hundredths),
        ping_number: f.u32(28).unwrap_or(0),
        sound_velocity: g(f.f32(32)),
        sensor_speed: g(f.f32(152)),
        sensor_y: f.f64(160).unwrap_or(0.0),
        sensor_x: f.f64(168).unwrap_or(0.0),
        layback: g(f.f32(184)),
        sensor_depth: g(f.f32(192)),
        altitude: g(f.f32(196)),
        pitch: g(f.f32(204)),
        roll: g(f.f32(208)),
        heading: g(f.f32(212)),
    };
    if record.len() < PING_HEADER_LEN {
        return Err(too_short(PING_HEADER_LEN, record));
    }
    let mut at = PING_HEADER_LEN;
    let mut channels = Vec::with_capacity(usize::from(header.channels_to_follow).min(16));
    for _ in 0..header.channels_to_follow {
        let end = at + CHANNEL_HEADER_LEN;
        let c = Fields(record.get(at..end).ok_or(too_short(end, record))?);
        let number = c.u16(0).unwrap_or(0);
        let info = infos
            .get(usize::from(number))
            .ok_or(PacketProblem::UnknownChannel(number))?;
        let n = c.u32(42).unwrap_or(0) as usize;
        let width = usize::from(info.bytes_per_sample);
        let data_end = n
            .checked_mul(width)
            .and_then(|b| end.checked_add(b))
            .ok_or(too_short(usize::MAX, record))?;
        let data = record
            .get(end..data_end)
            .ok_or(too_short(data_end, record))?;
        let samples = match (info.sample_format, info.bytes_per_sample) {
            (8, 1) | (0, 1) => Samples::U8(data),
            (3, 2) | (0, 2) => Samples::U16(data),
            (2, 4) | (0, 4) => Samples::U32(data),
            (5, 4) => Samples::F32(data),
            (format, bytes_per_sample) => {
                return Err(PacketProblem::UnsupportedSampleFormat {
                    channel: number,
                    format,
                    bytes_per_sample,
                });
            }
        };
        channels.push(PingChannel {
            channel_number: number,
            slant_range: g(c.f32(4)),
            ground_range: g(c.f32(8)),
            time_delay: g(c.f32(12)),
            time_duration: g(c.f32(16)),
            seconds_per_ping: g(c.f32(20)),
            frequency: c.u16(26).unwrap_or(0),
            samples,
        });
        at = data_end;
    }
    Ok(SonarPing {
        header: ping,
        channels,
    })
}

fn decode_attitude(record: &[u8]) -> Result<Attitude, PacketProblem> {
    const LEN: usize = 64;
    if record.len() < LEN {
        return Err(too_short(LEN, record));
    }
    let f = Fields(record);
    let g = |at| f.f32(at).unwrap_or(0.0);
    Ok(Attitude {
        time: XtfTime::read(&f, 54, SubSecond::Milliseconds),
        time_tag: f.u32(46).unwrap_or(0),
        pitch: g(30),
        roll: g(34),
        heave: g(38),
        yaw: g(42),
        heading: g(50),
    })
}

fn decode_navigation(record: &[u8]) -> Result<RawNavigation, PacketProblem> {
    const LEN: usize = 63;
    if record.len() < LEN {
        return Err(too_short(LEN, record));
    }
    let f = Fields(record);
    let g = |at| f.f32(at).unwrap_or(0.0);
    Ok(RawNavigation {
        time: XtfTime::read(&f, 14, SubSecond::TenthsOfMilliseconds),
        y: f.f64(23).unwrap_or(0.0),
        x: f.f64(31).unwrap_or(0.0),
        altitude: f.f64(39).unwrap_or(0.0),
        pitch: g(47),
        roll: g(51),
        heave: g(55),
        heading: g(59),
    })
}
