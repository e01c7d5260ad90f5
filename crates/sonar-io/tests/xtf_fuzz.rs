//! Robustness of the XTF reader: arbitrary bytes, truncations and bit flips of real files give
//! a `Result`, never a panic, and reading always terminates (every packet advances ≥ 14 bytes).
//! A coverage-guided target for the same entry point is in `fuzz/` (see its README).

use proptest::prelude::*;
use sonar_io::xtf::{SampleOrder, Waterfalls, XtfReader};
use std::io::Cursor;
use std::path::Path;
use std::sync::OnceLock;

fn scotsman() -> &'static [u8] {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| test_fixtures::bytes("xtf/scotsman-iver2.xtf"))
}

fn r2sonic() -> &'static [u8] {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| test_fixtures::bytes("xtf/0009_150708_R2Testing_0001.xtf"))
}

/// Reads every packet; returns how many were read before the end or the first error.
fn drain(bytes: &[u8]) -> usize {
    let Ok(mut reader) = XtfReader::new(Cursor::new(bytes), Path::new("<fuzz>")) else {
        return 0;
    };
    let mut n = 0;
    while let Some(packet) = reader.next_packet() {
        n += 1;
        assert!(
            n <= bytes.len() / 14 + 1,
            "more packets than the bytes can hold"
        );
        if packet.is_err() {
            assert!(
                reader.next_packet().is_none(),
                "the reader stops after an error"
            );
            break;
        }
    }
    n
}

fn waterfalls(bytes: &[u8]) {
    if let Ok(reader) = XtfReader::new(Cursor::new(bytes), Path::new("<fuzz>")) {
        let _ = Waterfalls::from_reader(reader, SampleOrder::NadirOutward);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn arbitrary_bytes(data in prop::collection::vec(any::<u8>(), 0..4096)) {
        drain(&data);
        waterfalls(&data);
    }

    #[test]
    fn arbitrary_bytes_after_a_valid_header(tail in prop::collection::vec(any::<u8>(), 0..8192), magic in any::<bool>()) {
        let mut data = scotsman()[..1024].to_vec();
        if magic {
            data.extend([0xCE, 0xFA]);
        }
        data.extend(tail);
        drain(&data);
        waterfalls(&data);
    }

    #[test]
    fn truncations_of_real_files(cut in 0usize..2_163_520, which in any::<bool>()) {
        let file = if which { scotsman() } else { r2sonic() };
        let data = &file[..cut.min(file.len())];
        drain(data);
    }

    #[test]
    fn bit_flips_of_the_real_header_and_first_packets(flips in prop::collection::vec((0usize..1024 + 3 * 4480, 0u8..8), 1..8)) {
        let mut data = scotsman()[..1024 + 4 * 4480].to_vec();
        for (at, bit) in flips {
            data[at] ^= 1 << bit;
        }
        drain(&data);
        waterfalls(&data);
    }
}

#[test]
fn a_truncated_last_packet_is_reported_not_read_past() {
    let data = &scotsman()[..1024 + 2 * 4480 + 100];
    let mut reader = XtfReader::new(Cursor::new(data), Path::new("cut.xtf")).unwrap();
    assert!(reader.next_packet().unwrap().is_ok());
    assert!(reader.next_packet().unwrap().is_ok());
    let err = reader.next_packet().unwrap().unwrap_err();
    assert!(
        matches!(err, sonar_io::Error::Truncated { offset, .. } if offset == 1024 + 2 * 4480),
        "{err}"
    );
    assert!(err.to_string().contains("cut.xtf"), "{err}");
    assert!(reader.next_packet().is_none());
}

#[test]
fn wrong_magic_and_not_xtf_are_clear_errors() {
    let mut data = scotsman()[..1024 + 4480].to_vec();
    data[1024] = 0;
    let mut reader = XtfReader::new(Cursor::new(&data), Path::new("bad.xtf")).unwrap();
    let err = reader.next_packet().unwrap().unwrap_err();
    assert!(
        err.to_string()
            .contains("no packet magic 0xFACE at byte 1024"),
        "{err}"
    );
    let png = test_fixtures::bytes("sdvds/tile.png");
    let err = XtfReader::new(Cursor::new(&png), Path::new("tile.png"))
        .err()
        .unwrap();
    assert!(
        matches!(err, sonar_io::Error::UnsupportedFormat { .. }),
        "{err}"
    );
    let err = XtfReader::new(Cursor::new(&scotsman()[..500]), Path::new("short.xtf"))
        .err()
        .unwrap();
    assert!(matches!(err, sonar_io::Error::Truncated { .. }), "{err}");
    let err = XtfReader::new(Cursor::new(&[][..]), Path::new("empty.xtf"))
        .err()
        .unwrap();
    assert!(matches!(err, sonar_io::Error::EmptyFile { .. }), "{err}");
}
