//! The streaming packet reader: constant memory (one reusable record buffer).

use super::header::{FILE_HEADER_LEN, FileHeader, HeaderProblem};
use super::packet::{self, MAGIC, PACKET_HEADER_LEN, Packet, PacketHeader, PacketProblem};
use crate::error::{Error, Result};
use std::collections::BTreeMap;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};

/// How many packets of each header type the reader has passed, decoded or not.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PacketCounts {
    /// Packets by `HeaderType`.
    pub by_type: BTreeMap<u8, u64>,
    /// Packets of types this crate does not decode (skipped by their length).
    pub skipped: u64,
    /// Bytes of packets read (headers excluded).
    pub bytes: u64,
}

/// Reads an XTF stream packet by packet.
///
/// ```no_run
/// use sonar_io::xtf::{Packet, XtfReader};
/// let mut reader = XtfReader::open("survey.xtf")?;
/// while let Some(packet) = reader.next_packet() {
///     if let Packet::Sonar(ping) = packet? {
///         println!("ping {} with {} channels", ping.header.ping_number, ping.channels.len());
///     }
/// }
/// # Ok::<(), sonar_io::Error>(())
/// ```
pub struct XtfReader<R> {
    source: R,
    origin: PathBuf,
    header: FileHeader,
    offset: u64,
    record: Vec<u8>,
    counts: PacketCounts,
    finished: bool,
}

impl XtfReader<BufReader<std::fs::File>> {
    /// Opens an XTF file and reads its header.
    pub fn open(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
        Self::new(BufReader::with_capacity(1 << 16, file), path)
    }
}

impl<R: Read> XtfReader<R> {
    /// Reads the file header from `source`; `origin` names the data in errors.
    pub fn new(mut source: R, origin: &Path) -> Result<Self> {
        let mut bytes = Vec::new();
        let io = |source| Error::Io {
            path: origin.into(),
            source,
        };
        (&mut source)
            .take(FILE_HEADER_LEN as u64)
            .read_to_end(&mut bytes)
            .map_err(io)?;
        if bytes.is_empty() {
            return Err(Error::EmptyFile {
                path: origin.into(),
            });
        }
        let header = match FileHeader::parse(&bytes) {
            Err(HeaderProblem::Short { needed, .. }) if bytes.len() == FILE_HEADER_LEN => {
                // More channel blocks follow the first 1024 bytes.
                let extra = (needed - FILE_HEADER_LEN) as u64;
                (&mut source)
                    .take(extra)
                    .read_to_end(&mut bytes)
                    .map_err(io)?;
                FileHeader::parse(&bytes)
            }
            other => other,
        };
        let header = header.map_err(|problem| match problem {
            HeaderProblem::NotXtf(code) => Error::UnsupportedFormat {
                path: origin.into(),
                detail: format!("not an XTF file: FileFormat byte is {code}, XTF has 123"),
            },
            HeaderProblem::Short { needed, available } => Error::Truncated {
                path: origin.into(),
                offset: 0,
                detail: format!(
                    "the XTF file header needs {needed} bytes, the file has {available}"
                ),
            },
        })?;
        let offset = header.len as u64;
        Ok(Self {
            source,
            origin: origin.into(),
            header,
            offset,
            record: Vec::new(),
            counts: PacketCounts::default(),
            finished: false,
        })
    }

    /// The file header.
    pub fn header(&self) -> &FileHeader {
        &self.header
    }

    /// Packets passed so far, by type.
    pub fn counts(&self) -> &PacketCounts {
        &self.counts
    }

    /// What names the data in errors (the path, for [`XtfReader::open`]).
    pub fn origin(&self) -> &Path {
        &self.origin
    }

    /// Byte offset of the next packet.
    pub fn offset(&self) -> u64 {
        self.offset
    }

    /// The next packet, `None` at the end of the data. After an error the reader is finished:
    /// a truncated last packet is reported as [`Error::Truncated`], never read past, and a
    /// missing magic number as [`Error::Corrupt`]. Memory use is one record; a record never
    /// allocates more than the bytes the source actually holds.
    #[allow(clippy::should_implement_trait)] // a lending iterator: packets borrow the buffer
    pub fn next_packet(&mut self) -> Option<Result<Packet<'_>>> {
        if self.finished {
            return None;
        }
        match self.read_record() {
            Ok(None) => {
                self.finished = true;
                None
            }
            Ok(Some(header)) => {
                let infos = &self.header.channels;
                Some(
                    packet::decode(header, &self.record, infos).map_err(|problem| {
                        self.finished = true;
                        let detail = describe(&problem, header.header_type);
                        Error::Corrupt {
                            path: self.origin.clone(),
                            detail: format!(
                                "packet at byte {}: {detail}",
                                self.offset - u64::from(header.len)
                            ),
                        }
                    }),
                )
            }
            Err(e) => {
                self.finished = true;
                Some(Err(e))
            }
        }
    }

    /// Reads the next record into `self.record`; `None` at a clean end.
    fn read_record(&mut self) -> Result<Option<PacketHeader>> {
        let io = |source| Error::Io {
            path: self.origin.clone(),
            source,
        };
        self.record.clear();
        let got = (&mut self.source)
            .take(PACKET_HEADER_LEN as u64)
            .read_to_end(&mut self.record)
            .map_err(io)?;
        if got == 0 {
            return Ok(None);
        }
        let start = self.offset;
        let truncated = |available: u64, needed: u64| Error::Truncated {
            path: self.origin.clone(),
            offset: start,
            detail: format!("packet needs {needed} bytes, the file holds {available}"),
        };
        let fixed: [u8; PACKET_HEADER_LEN] = match self.record.as_slice().try_into() {
            Ok(h) => h,
            Err(_) => return Err(truncated(got as u64, PACKET_HEADER_LEN as u64)),
        };
        let header = PacketHeader::parse(&fixed);
        if header.magic != MAGIC {
            return Err(Error::Corrupt {
                path: self.origin.clone(),
                detail: format!(
                    "no packet magic 0xFACE at byte {start} (found 0x{:04X})",
                    header.magic
                ),
            });
        }
        if (header.len as usize) < PACKET_HEADER_LEN {
            return Err(Error::Corrupt {
                path: self.origin.clone(),
                detail: format!(
                    "packet at byte {start} claims {} bytes, less than its own header",
                    header.len
                ),
            });
        }
        let body = u64::from(header.len) - PACKET_HEADER_LEN as u64;
        let read = (&mut self.source)
            .take(body)
            .read_to_end(&mut self.record)
            .map_err(io)? as u64;
        if read < body {
            return Err(truncated(
                PACKET_HEADER_LEN as u64 + read,
                u64::from(header.len),
            ));
        }
        self.offset += u64::from(header.len);
        *self.counts.by_type.entry(header.header_type).or_default() += 1;
        self.counts.bytes += u64::from(header.len);
        if !packet::header_type::is_decoded(header.header_type) {
            self.counts.skipped += 1;
        }
        Ok(Some(header))
    }
}

fn describe(problem: &PacketProblem, header_type: u8) -> String {
    match problem {
        PacketProblem::TooShort { needed, len } => {
            format!("type {header_type} record of {len} bytes is too short (needs {needed})")
        }
        PacketProblem::UnknownChannel(n) => {
            format!("ping names channel {n}, which the file header does not describe")
        }
        PacketProblem::UnsupportedSampleFormat {
            channel,
            format,
            bytes_per_sample,
        } => format!(
            "channel {channel} has sample format {format} with {bytes_per_sample} bytes per sample (supported: u8, u16, u32, f32)"
        ),
    }
}
