//! Per-channel waterfalls (rows = pings, columns = samples) and slant-range correction.

use super::header::{ChannelKind, FileHeader};
use super::packet::{Packet, PingHeader};
use super::reader::{PacketCounts, XtfReader};
use crate::error::{Damage, Error, Result};
use crate::raster::WideImage;
use std::collections::VecDeque;
use std::path::Path;

/// Column order of a waterfall.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SampleOrder {
    /// As stored in the file. XTF stores port far range → nadir and starboard nadir → far.
    #[default]
    Stored,
    /// Nadir at column 0 for every channel: port channels (`ChannelKind::Port`) are reversed.
    NadirOutward,
}

/// One channel's waterfall.
#[derive(Clone, Debug, PartialEq)]
pub struct ChannelWaterfall {
    /// Channel number in the pings.
    pub channel_number: u16,
    /// Kind from the file header.
    pub kind: ChannelKind,
    /// Name from the file header.
    pub name: String,
    /// Samples as a `u16` image: one row per ping, in file order.
    pub image: WideImage<u16>,
    /// Slant range (m) of each row.
    pub slant_range: Vec<f32>,
    /// Column order of `image`.
    pub order: SampleOrder,
    /// Rows shorter than the widest, padded with 0 at the far end.
    pub padded_rows: usize,
}

/// Everything `read_waterfalls` gathers from a file.
#[derive(Clone, Debug, PartialEq)]
pub struct Waterfalls {
    /// The file header.
    pub header: FileHeader,
    /// Ping headers, in file order (one per waterfall row).
    pub pings: Vec<PingHeader>,
    /// One waterfall per sonar channel that occurs in the pings, by channel number.
    pub channels: Vec<ChannelWaterfall>,
    /// Packet counts by type.
    pub counts: PacketCounts,
    /// Where the file stopped being readable, if it did: every complete ping before it is in
    /// the waterfalls. `None` for a file read to its end.
    pub damage: Option<Damage>,
}

/// Reads every side-scan ping of an XTF file into per-channel waterfalls.
///
/// ```no_run
/// use sonar_io::{Gray8Mapping, xtf::{SampleOrder, read_waterfalls}};
/// let w = read_waterfalls("survey.xtf", SampleOrder::NadirOutward)?;
/// for channel in &w.channels {
///     let grey = channel.image.to_gray8(&Gray8Mapping::default())?;
///     println!("{}: {} pings x {} samples", channel.name, grey.height(), grey.width());
/// }
/// # Ok::<(), sonar_io::Error>(())
/// ```
pub fn read_waterfalls(path: impl AsRef<Path>, order: SampleOrder) -> Result<Waterfalls> {
    Waterfalls::from_reader(XtfReader::open(path.as_ref())?, order)
}

impl Waterfalls {
    /// [`read_waterfalls`] from any reader (in-memory data, standard input, …).
    pub fn from_reader<R: std::io::Read>(reader: XtfReader<R>, order: SampleOrder) -> Result<Self> {
        build(reader, order)
    }
}

/// Waterfalls padded to more than this many times the samples actually present (plus one
/// megasample of slack) are refused: a few long pings among many empty ones would otherwise
/// make gigabytes out of a small file.
const MAX_PADDING_FACTOR: usize = 8;

/// One side-scan ping as read: its header and each channel's samples and slant range.
struct BufferedPing {
    header: PingHeader,
    channels: Vec<(u16, Vec<u16>, f32)>,
}

/// Reads pings into `buffer` until it holds `until` of them or the data ends (`Ok(false)`).
/// Damage after `already` + buffered pings > 0 is recorded in `damage` and ends the data;
/// damage before any ping at all is the error itself.
fn read_pings<R: std::io::Read>(
    reader: &mut XtfReader<R>,
    buffer: &mut VecDeque<BufferedPing>,
    until: usize,
    already: usize,
    damage: &mut Option<Damage>,
) -> Result<bool> {
    while buffer.len() < until {
        let at = reader.offset();
        let Some(packet) = reader.next_packet() else {
            return Ok(false);
        };
        let ping = match packet {
            Ok(Packet::Sonar(ping)) => ping,
            Ok(_) => continue,
            Err(e) if already + buffer.len() == 0 => return Err(e),
            Err(e) => {
                *damage = Some(Damage {
                    offset: at,
                    detail: e.to_string(),
                });
                return Ok(false);
            }
        };
        let channels = ping
            .channels
            .iter()
            .map(|c| {
                let mut row = Vec::with_capacity(c.samples.len());
                c.samples.extend_u16(&mut row);
                (c.channel_number, row, c.slant_range)
            })
            .collect();
        buffer.push_back(BufferedPing {
            header: ping.header,
            channels,
        });
    }
    Ok(true)
}

/// One waterfall per channel that occurs in `pings` (in order of first appearance); a channel
/// missing from a ping gets an empty (zero-padded) row there. The samples are copied once,
/// straight into each waterfall.
fn channels_of(
    origin: &Path,
    header: &FileHeader,
    pings: &VecDeque<BufferedPing>,
    order: SampleOrder,
) -> Result<Vec<ChannelWaterfall>> {
    let mut numbers: Vec<u16> = Vec::new();
    for ping in pings.iter() {
        for (n, ..) in &ping.channels {
            if !numbers.contains(n) {
                numbers.push(*n);
            }
        }
    }
    numbers
        .into_iter()
        .map(|number| {
            let (rows, ranges): (Vec<&[u16]>, Vec<f32>) = pings
                .iter()
                .map(|ping| {
                    ping.channels
                        .iter()
                        .find(|(n, ..)| *n == number)
                        .map_or((&[][..], 0.0), |(_, row, range)| (row.as_slice(), *range))
                })
                .unzip();
            let info = header.channels.get(usize::from(number));
            let kind = info.map_or(ChannelKind::Other(u8::MAX), |i| i.kind);
            let reverse = order == SampleOrder::NadirOutward && kind == ChannelKind::Port;
            assemble(
                origin,
                number,
                kind,
                info.map(|i| i.name.clone()).unwrap_or_default(),
                &rows,
                ranges,
                order,
                reverse,
            )
        })
        .collect()
}

fn build<R: std::io::Read>(mut reader: XtfReader<R>, order: SampleOrder) -> Result<Waterfalls> {
    let header = reader.header().clone();
    let origin = reader.origin().to_path_buf();
    let (mut buffer, mut damage) = (VecDeque::new(), None);
    read_pings(&mut reader, &mut buffer, usize::MAX, 0, &mut damage)?;
    let channels = channels_of(&origin, &header, &buffer, order)?;
    Ok(Waterfalls {
        header,
        pings: buffer.into_iter().map(|p| p.header).collect(),
        channels,
        counts: reader.counts().clone(),
        damage,
    })
}

/// Along-track windows of a line: `size` pings each, consecutive windows sharing `overlap`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WindowSpec {
    /// Pings per window (> `overlap`).
    pub size: usize,
    /// Pings shared by consecutive windows.
    pub overlap: usize,
}

/// The pings of one window and their waterfalls.
#[derive(Clone, Debug, PartialEq)]
pub struct PingWindow {
    /// Index in the file of the window's first ping (its row 0).
    pub first_ping: usize,
    /// Ping headers, one per row.
    pub pings: Vec<PingHeader>,
    /// One waterfall per channel that occurs in these pings.
    pub channels: Vec<ChannelWaterfall>,
    /// Whether it is the line's last window.
    pub last: bool,
}

/// Streams a line as [`PingWindow`]s: memory holds one window whatever the line's length.
/// Damage ends the stream after the last complete window ([`PingWindows::damage`]).
///
/// ```no_run
/// use sonar_io::xtf::{PingWindows, SampleOrder, WindowSpec, XtfReader};
/// let reader = XtfReader::open("line.xtf")?;
/// let spec = WindowSpec { size: 1024, overlap: 256 };
/// for window in PingWindows::new(reader, SampleOrder::Stored, spec)? {
///     let window = window?;
///     println!("pings {}..{}", window.first_ping, window.first_ping + window.pings.len());
/// }
/// # Ok::<(), sonar_io::Error>(())
/// ```
pub struct PingWindows<R> {
    reader: XtfReader<R>,
    order: SampleOrder,
    spec: WindowSpec,
    buffer: VecDeque<BufferedPing>,
    first_ping: usize,
    damage: Option<Damage>,
    done: bool,
}

impl<R: std::io::Read> PingWindows<R> {
    /// Windows of `spec` over `reader`'s pings; `spec.size` must exceed `spec.overlap`.
    pub fn new(reader: XtfReader<R>, order: SampleOrder, spec: WindowSpec) -> Result<Self> {
        if spec.size <= spec.overlap {
            return Err(Error::InvalidWindowSpec {
                size: spec.size,
                overlap: spec.overlap,
            });
        }
        Ok(Self {
            reader,
            order,
            spec,
            buffer: VecDeque::new(),
            first_ping: 0,
            damage: None,
            done: false,
        })
    }

    /// The file header.
    pub fn header(&self) -> &FileHeader {
        self.reader.header()
    }

    /// Where the line stopped being readable, once the stream has reached it.
    pub fn damage(&self) -> Option<&Damage> {
        self.damage.as_ref()
    }

    fn next_window(&mut self) -> Result<Option<PingWindow>> {
        let more = read_pings(
            &mut self.reader,
            &mut self.buffer,
            self.spec.size,
            self.first_ping,
            &mut self.damage,
        )?;
        // A last window of only the previous window's overlap adds nothing.
        if self.buffer.is_empty()
            || (!more && self.first_ping > 0 && self.buffer.len() <= self.spec.overlap)
        {
            return Ok(None);
        }
        let channels = channels_of(
            self.reader.origin(),
            self.reader.header(),
            &self.buffer,
            self.order,
        )?;
        let pings = self.buffer.iter().map(|p| p.header.clone()).collect();
        let last = !more || self.reader_is_exhausted()?;
        let window = PingWindow {
            first_ping: self.first_ping,
            pings,
            channels,
            last,
        };
        let step = self.spec.size - self.spec.overlap;
        self.buffer.drain(..step.min(self.buffer.len()));
        self.first_ping += step;
        if last {
            self.done = true;
        }
        Ok(Some(window))
    }

    /// Whether no ping follows the buffered ones (reads ahead by at most one ping).
    fn reader_is_exhausted(&mut self) -> Result<bool> {
        let wanted = self.buffer.len() + 1;
        let more = read_pings(
            &mut self.reader,
            &mut self.buffer,
            wanted,
            self.first_ping,
            &mut self.damage,
        )?;
        Ok(!more)
    }
}

impl<R: std::io::Read> Iterator for PingWindows<R> {
    type Item = Result<PingWindow>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.done {
            return None;
        }
        match self.next_window() {
            Ok(Some(w)) => Some(Ok(w)),
            Ok(None) => {
                self.done = true;
                None
            }
            Err(e) => {
                self.done = true;
                Some(Err(e))
            }
        }
    }
}

#[allow(clippy::too_many_arguments)] // one call site, every argument a different thing
fn assemble(
    origin: &Path,
    channel_number: u16,
    kind: ChannelKind,
    name: String,
    rows: &[&[u16]],
    slant_range: Vec<f32>,
    order: SampleOrder,
    reverse: bool,
) -> Result<ChannelWaterfall> {
    let width = rows.iter().map(|r| r.len()).max().unwrap_or(0);
    let present: usize = rows.iter().map(|r| r.len()).sum();
    let padded = width.saturating_mul(rows.len());
    if padded
        > present
            .saturating_mul(MAX_PADDING_FACTOR)
            .saturating_add(1 << 20)
    {
        return Err(Error::RaggedWaterfall {
            path: origin.to_path_buf(),
            channel: channel_number,
            pings: rows.len(),
            widest: width,
            present,
        });
    }
    let mut padded_rows = 0;
    let mut data = Vec::with_capacity(width * rows.len());
    for row in rows {
        padded_rows += usize::from(row.len() < width);
        if reverse {
            data.extend(row.iter().rev());
        } else {
            data.extend_from_slice(row);
        }
        data.extend(std::iter::repeat_n(0, width - row.len()));
    }
    let height = slant_range.len();
    let too_large = || Error::WaterfallTooLarge {
        width: width as u64,
        height: height as u64,
    };
    let image = WideImage::from_vec(
        u32::try_from(width).map_err(|_| too_large())?,
        u32::try_from(height).map_err(|_| too_large())?,
        data,
    )?;
    Ok(ChannelWaterfall {
        channel_number,
        kind,
        name,
        image,
        slant_range,
        order,
        padded_rows,
    })
}

/// A waterfall resampled to ground range.
#[derive(Clone, Debug, PartialEq)]
pub struct GroundRangeWaterfall {
    /// Samples on a uniform ground-range grid, nadir at column 0; 0 where `valid` is false.
    pub image: WideImage<u16>,
    /// Whether each pixel has data (false beyond the last recorded slant range).
    pub valid: Vec<bool>,
    /// Ground-range spacing of each row, metres per column (the row's slant spacing).
    pub spacing: Vec<f32>,
    /// Water-column samples (slant range below the altitude) dropped from each row.
    pub water_column: Vec<usize>,
    /// Rows with no ground-range data at all: an altitude beyond the row's slant range
    /// (absurd, e.g. a corrupt 1.8e20 m), or no slant range. They stay all invalid.
    pub unusable_rows: usize,
}

impl ChannelWaterfall {
    /// Per row, the samples nearer than the ping's altitude: the water column, up to the first
    /// bottom return, `⌈h / Δr⌉` (at most the row). 0 where the altitude is unknown (not finite,
    /// or not positive) or the row has no slant range. `altitudes` holds one per row.
    pub fn water_column(&self, altitudes: &[f32]) -> Result<Vec<usize>> {
        let (w, h) = self.row_dimensions(altitudes)?;
        Ok((0..h)
            .map(|y| water_samples(usable_altitude(altitudes[y]), self.sample_spacing(y), w))
            .collect())
    }

    /// `(samples, rows)`, checking that `altitudes` holds one per row.
    fn row_dimensions(&self, altitudes: &[f32]) -> Result<(usize, usize)> {
        let (w, h) = (self.image.width() as usize, self.image.height() as usize);
        if altitudes.len() != h {
            return Err(Error::RowCountMismatch {
                what: "altitude",
                expected: h,
                got: altitudes.len(),
            });
        }
        Ok((w, h))
    }

    /// Slant-range spacing of row `y`'s samples, m (0 for a waterfall without columns).
    fn sample_spacing(&self, y: usize) -> f64 {
        let w = self.image.width();
        if w > 0 {
            f64::from(self.slant_range[y]) / f64::from(w)
        } else {
            0.0
        }
    }

    /// Flat-seafloor slant-range correction: sample `i` lies at slant range `r = i · Δr`
    /// (`Δr` = slant range / samples, nadir at `i = 0`), ground range `g = √(r² − h²)` with
    /// `h` the ping's altitude. Each row is resampled to `g_j = j · Δr` by linear interpolation
    /// between the two nearest samples; samples with `r < h` (the water column) have no ground
    /// position and are dropped, never invented; cells beyond the last sample are invalid.
    /// `altitudes` holds one altitude (m) per row; non-finite or negative ones count as 0, and
    /// one beyond the row's slant range leaves the row without data
    /// ([`GroundRangeWaterfall::unusable_rows`]), never a panic.
    pub fn to_ground_range(&self, altitudes: &[f32]) -> Result<GroundRangeWaterfall> {
        let (w, h) = self.row_dimensions(altitudes)?;
        let mut data = vec![0u16; w * h];
        let mut valid = vec![false; w * h];
        let (mut spacing, mut water_column) = (Vec::with_capacity(h), Vec::with_capacity(h));
        let mut unusable_rows = 0;
        for y in 0..h {
            let stored = self.image.row(y as u32).expect("row in range");
            // Work nadir-outward.
            let row: Vec<u16> = match (self.order, self.kind) {
                (SampleOrder::Stored, ChannelKind::Port) => stored.iter().rev().copied().collect(),
                _ => stored.to_vec(),
            };
            let (dr, alt) = (self.sample_spacing(y), usable_altitude(altitudes[y]));
            spacing.push(dr as f32);
            water_column.push(water_samples(alt, dr, w));
            if !(dr > 0.0 && dr.is_finite()) || alt / dr > (w - 1) as f64 {
                unusable_rows += 1;
                continue;
            }
            let last = (w - 1) as f64;
            for j in 0..w {
                let g = j as f64 * dr;
                let index = (g * g + alt * alt).sqrt() / dr;
                // Compared in f64: a huge index must never reach an integer cast.
                if index >= last {
                    if index == last {
                        data[y * w + j] = row[w - 1];
                        valid[y * w + j] = true;
                    }
                    continue;
                }
                let i0 = index.floor() as usize;
                let t = index - i0 as f64;
                let v = f64::from(row[i0]) * (1.0 - t) + f64::from(row[i0 + 1]) * t;
                data[y * w + j] = (v + 0.5).floor() as u16;
                valid[y * w + j] = true;
            }
        }
        let image = WideImage::from_vec(w as u32, h as u32, data)?;
        Ok(GroundRangeWaterfall {
            image,
            valid,
            spacing,
            water_column,
            unusable_rows,
        })
    }
}

/// An altitude as the corrections use it: 0 (unknown) unless finite and positive.
fn usable_altitude(altitude: f32) -> f64 {
    let a = f64::from(altitude);
    if a.is_finite() && a > 0.0 { a } else { 0.0 }
}

/// Samples of spacing `dr` nearer than altitude `alt`, at most `w`.
fn water_samples(alt: f64, dr: f64, w: usize) -> usize {
    if dr > 0.0 {
        ((alt / dr).ceil() as usize).min(w)
    } else {
        0
    }
}
