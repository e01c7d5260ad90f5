//! The XTF file header (`XTFFILEHEADER`) and its channel descriptions (`CHANINFO`).

use crate::fields::Fields;

/// The size of the file header without extra channel blocks.
pub const FILE_HEADER_LEN: usize = 1024;
const CHANINFO_LEN: usize = 128;
const CHANINFO_OFFSET: usize = 256;

/// What a channel records (`CHANINFO.TypeOfChannel`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ChannelKind {
    /// 0: sub-bottom profiler.
    Subbottom,
    /// 1: port side-scan.
    Port,
    /// 2: starboard side-scan.
    Starboard,
    /// 3: bathymetry.
    Bathymetry,
    /// Any other code.
    Other(u8),
}

impl From<u8> for ChannelKind {
    fn from(code: u8) -> Self {
        match code {
            0 => ChannelKind::Subbottom,
            1 => ChannelKind::Port,
            2 => ChannelKind::Starboard,
            3 => ChannelKind::Bathymetry,
            other => ChannelKind::Other(other),
        }
    }
}

/// One `CHANINFO` block: what does not change during a run.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelInfo {
    /// Kind of channel.
    pub kind: ChannelKind,
    /// Sub-channel index.
    pub sub_channel: u8,
    /// Bytes per sample (1, 2 or 4).
    pub bytes_per_sample: u16,
    /// Sample format code (0 legacy: use `bytes_per_sample`; 3 = 2-byte integer, 5 = f32,
    /// 8 = 1-byte integer, 2 = 4-byte integer, 1 = IBM float).
    pub sample_format: u8,
    /// Channel name, e.g. `PORT`.
    pub name: String,
    /// Centre frequency, Hz (stored in kHz in some files; as recorded).
    pub frequency: f32,
    /// Horizontal beam angle, degrees.
    pub horizontal_beam_angle: f32,
    /// Tilt angle, degrees.
    pub tilt_angle: f32,
    /// 3 dB beam width, degrees.
    pub beam_width: f32,
}

/// The file header: recording system, channel counts and channel descriptions.
#[derive(Clone, Debug, PartialEq)]
pub struct FileHeader {
    /// `FileFormat`: 123 for XTF.
    pub file_format: u8,
    /// `SystemType`.
    pub system_type: u8,
    /// Recording program, e.g. `SEASCAN`, `QINSy`.
    pub recording_program: String,
    /// Its version string.
    pub recording_program_version: String,
    /// Sonar name.
    pub sonar_name: String,
    /// Sonar type code.
    pub sonar_type: u16,
    /// Navigation units: 0 = metres, 3 = latitude/longitude in degrees.
    pub nav_units: u16,
    /// Number of side-scan (sonar) channels.
    pub sonar_channels: u16,
    /// Number of bathymetry channels.
    pub bathymetry_channels: u16,
    /// One description per channel (sonar first, then bathymetry, …).
    pub channels: Vec<ChannelInfo>,
    /// Header size in bytes (1024, plus 1024 per 8 channels beyond 6).
    pub len: usize,
}

/// Why a header could not be read.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum HeaderProblem {
    Short { needed: usize, available: usize },
    NotXtf(u8),
}

impl FileHeader {
    /// Whether ping positions (`SensorX/Ycoordinate`) are longitude and latitude in degrees
    /// (`NavUnits = 3`) rather than projected metres.
    pub fn geographic_navigation(&self) -> bool {
        self.nav_units == 3
    }

    /// Header size implied by `channels` channel descriptions.
    pub(crate) fn len_for(channels: usize) -> usize {
        FILE_HEADER_LEN + channels.saturating_sub(6).div_ceil(8) * FILE_HEADER_LEN
    }

    /// Parses the header from the start of `bytes` (which may hold more).
    pub(crate) fn parse(bytes: &[u8]) -> Result<Self, HeaderProblem> {
        let f = Fields(bytes);
        let short = |needed| HeaderProblem::Short {
            needed,
            available: bytes.len(),
        };
        if bytes.len() < FILE_HEADER_LEN {
            return Err(short(FILE_HEADER_LEN));
        }
        let file_format = bytes[0];
        if file_format != 123 {
            return Err(HeaderProblem::NotXtf(file_format));
        }
        let sonar_channels = f.u16(166).unwrap_or(0);
        let bathymetry_channels = f.u16(168).unwrap_or(0);
        let count = usize::from(sonar_channels)
            + usize::from(bathymetry_channels)
            + usize::from(f.u8(170).unwrap_or(0))
            + usize::from(f.u8(171).unwrap_or(0))
            + usize::from(f.u16(172).unwrap_or(0))
            + usize::from(f.u8(174).unwrap_or(0));
        let len = Self::len_for(count);
        if bytes.len() < len {
            return Err(short(len));
        }
        let channels = (0..count)
            .map(|k| {
                // Blocks beyond the sixth continue after the first 1024 bytes, 8 per 1024.
                let at = if k < 6 {
                    CHANINFO_OFFSET + k * CHANINFO_LEN
                } else {
                    FILE_HEADER_LEN + (k - 6) * CHANINFO_LEN
                };
                let c = Fields(&bytes[at..at + CHANINFO_LEN]);
                ChannelInfo {
                    kind: ChannelKind::from(c.u8(0).unwrap_or(0)),
                    sub_channel: c.u8(1).unwrap_or(0),
                    bytes_per_sample: c.u16(6).unwrap_or(0),
                    sample_format: c.u8(74).unwrap_or(0),
                    name: c.text(12, 16).unwrap_or_default(),
                    frequency: c.f32(32).unwrap_or(0.0),
                    horizontal_beam_angle: c.f32(36).unwrap_or(0.0),
                    tilt_angle: c.f32(40).unwrap_or(0.0),
                    beam_width: c.f32(44).unwrap_or(0.0),
                }
            })
            .collect();
        Ok(Self {
            file_format,
            system_type: bytes[1],
            recording_program: f.text(2, 8).unwrap_or_default(),
            recording_program_version: f.text(10, 8).unwrap_or_default(),
            sonar_name: f.text(18, 16).unwrap_or_default(),
            sonar_type: f.u16(34).unwrap_or(0),
            nav_units: f.u16(164).unwrap_or(0),
            sonar_channels,
            bathymetry_channels,
            channels,
            len,
        })
    }
}
