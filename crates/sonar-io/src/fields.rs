//! Little-endian field reads for the binary sonar formats (XTF, ARIS, Oculus) that never go
//! past the slice: a field beyond its end reads as `None`; and the bounded read of a record.

use crate::error::{Error, Result};
use std::io::Read;
use std::path::Path;

/// Reads at most `len` bytes (fewer at the end of the data) without allocating past them.
pub(crate) fn read_up_to(source: &mut impl Read, len: usize, origin: &Path) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    append_up_to(source, len, origin, &mut bytes)?;
    Ok(bytes)
}

/// [`read_up_to`] onto the end of `bytes`; how many bytes were read.
pub(crate) fn append_up_to(
    source: &mut impl Read,
    len: usize,
    origin: &Path,
    bytes: &mut Vec<u8>,
) -> Result<usize> {
    source
        .take(len as u64)
        .read_to_end(bytes)
        .map_err(|source| Error::Io {
            path: origin.into(),
            source,
        })
}

/// A cursor-free view of a record's bytes with bounds-checked little-endian getters.
#[derive(Clone, Copy)]
pub(crate) struct Fields<'a>(pub &'a [u8]);

impl Fields<'_> {
    fn array<const N: usize>(&self, at: usize) -> Option<[u8; N]> {
        self.0.get(at..at.checked_add(N)?)?.try_into().ok()
    }

    pub fn u8(&self, at: usize) -> Option<u8> {
        self.0.get(at).copied()
    }

    pub fn u16(&self, at: usize) -> Option<u16> {
        self.array(at).map(u16::from_le_bytes)
    }

    pub fn u32(&self, at: usize) -> Option<u32> {
        self.array(at).map(u32::from_le_bytes)
    }

    pub fn f32(&self, at: usize) -> Option<f32> {
        self.array(at).map(f32::from_le_bytes)
    }

    pub fn u64(&self, at: usize) -> Option<u64> {
        self.array(at).map(u64::from_le_bytes)
    }

    pub fn f64(&self, at: usize) -> Option<f64> {
        self.array(at).map(f64::from_le_bytes)
    }

    /// A fixed-size text field: up to the first NUL, lossy UTF-8, trailing spaces trimmed.
    pub fn text(&self, at: usize, len: usize) -> Option<String> {
        let raw = self.0.get(at..at.checked_add(len)?)?;
        let end = raw.iter().position(|&b| b == 0).unwrap_or(raw.len());
        Some(String::from_utf8_lossy(&raw[..end]).trim_end().to_string())
    }
}
