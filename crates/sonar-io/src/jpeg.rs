//! Whether a JPEG stream is complete. The decoder fills a truncated scan with grey and reports
//! success, so a cut file would pass for a whole image: this walk of the marker segments finds
//! the end-of-image marker, or says where the data ran out.

/// The byte offset where the stream stops short of its end-of-image marker (`FF D9`), or
/// `None` when the marker is reached. Segment lengths are followed and entropy-coded scans
/// skipped (in them `FF` is followed by a stuffed `00` or a restart marker `D0`–`D7`), so a
/// marker inside an EXIF thumbnail is never taken for the image's end.
pub(crate) fn missing_end(bytes: &[u8]) -> Option<usize> {
    let mut i = 2; // after SOI
    while i + 1 < bytes.len() {
        if bytes[i] != 0xFF {
            return Some(i); // not at a marker: the stream is damaged here
        }
        let marker = bytes[i + 1];
        match marker {
            0xD9 => return None,
            0xFF => {
                i += 1; // fill byte
                continue;
            }
            0x01 | 0xD0..=0xD7 => {
                i += 2; // markers without a length
                continue;
            }
            _ => {}
        }
        let Some(length) = bytes.get(i + 2..i + 4) else {
            return Some(bytes.len());
        };
        let length = usize::from(u16::from_be_bytes([length[0], length[1]]));
        i += 2 + length;
        if marker == 0xDA {
            // Start of scan: entropy-coded data up to the next real marker.
            while i + 1 < bytes.len()
                && !(bytes[i] == 0xFF
                    && bytes[i + 1] != 0x00
                    && !(0xD0..=0xD7).contains(&bytes[i + 1]))
            {
                i += 1;
            }
        }
    }
    Some(bytes.len())
}

#[cfg(test)]
mod tests {
    use super::missing_end;

    /// SOI, one APP0 segment, SOS with two data bytes (one a stuffed FF 00), EOI.
    const WHOLE: &[u8] = &[
        0xFF, 0xD8, 0xFF, 0xE0, 0x00, 0x04, 0xAA, 0xBB, 0xFF, 0xDA, 0x00, 0x02, 0x12, 0xFF, 0x00,
        0x34, 0xFF, 0xD0, 0x56, 0xFF, 0xD9,
    ];

    #[test]
    fn a_whole_stream_reaches_its_end_and_every_cut_does_not() {
        assert_eq!(missing_end(WHOLE), None);
        for cut in 2..WHOLE.len() {
            assert!(missing_end(&WHOLE[..cut]).is_some(), "cut at {cut}");
        }
    }

    #[test]
    fn trailing_bytes_after_the_end_are_allowed() {
        let mut longer = WHOLE.to_vec();
        longer.extend([0, 0, 0]);
        assert_eq!(missing_end(&longer), None);
    }
}
