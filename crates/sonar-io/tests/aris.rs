//! The ARIS reader on Sound Metrics' own sample recording, against SOURCES.md, and its
//! robustness on arbitrary, truncated and bit-flipped data.

use proptest::prelude::*;
use sonar_io::aris::{ARIS_VERSION, ArisReader, FanGeometry, beams_for_ping_mode, fan_image};
use sonar_io::{Raster, load_raster};
use std::io::Cursor;
use std::path::Path;
use std::sync::OnceLock;
use test_fixtures::path;

fn sample() -> &'static [u8] {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| test_fixtures::bytes("aris/sample.aris"))
}

#[test]
fn sample_recording_matches_sources() {
    let mut reader = ArisReader::open(path("aris/sample.aris")).unwrap();
    let h = reader.header().clone();
    assert_eq!(
        (
            h.version,
            h.frame_count,
            h.num_raw_beams,
            h.samples_per_channel,
            h.serial_number
        ),
        (ARIS_VERSION, 6, 48, 2000, 1098)
    );
    let sums = [
        8_735_309u64,
        8_796_114,
        8_800_152,
        8_794_289,
        8_791_888,
        8_763_677,
    ];
    let mut frames = Vec::new();
    while let Some(frame) = reader.next_frame() {
        frames.push(frame.unwrap());
    }
    assert_eq!(frames.len(), 6);
    for (i, (frame, sum)) in frames.iter().zip(sums).enumerate() {
        let f = &frame.header;
        assert_eq!(f.frame_index, i as u32);
        assert_eq!(
            (f.ping_mode, frame.beams, f.samples_per_beam),
            (1, 48, 2000)
        );
        assert_eq!((f.sample_period_us, f.sample_start_delay_us), (14, 4593));
        assert!((f.sound_speed - 1435.9).abs() < 0.05, "{}", f.sound_speed);
        assert!((f.window_start - 3.330).abs() < 5e-4 && (f.window_length - 20.300).abs() < 5e-4);
        assert!(
            f.reordered_samples != 0,
            "recorded files are stored in order"
        );
        let total: u64 = frame.samples.as_raw().iter().map(|&v| u64::from(v)).sum();
        assert_eq!(total, sum, "frame {i}");
        // The maker's formula gives 4593 µs · 1435.9 m/s / 2 = 3.2975 m; the header stores
        // WindowStart 3.330 m (1 % apart, measured on this file).
        assert!(
            (f.sample_range(0.0) - 3.2975).abs() < 1e-3,
            "{}",
            f.sample_range(0.0)
        );
    }
    // Frame 0 as an image equals the reference set's aris_frame0 (2000 samples × 48 beams).
    let Raster::Gray8(reference) = load_raster(path("reference/inputs/aris_frame0.png")).unwrap()
    else {
        panic!("8-bit reference")
    };
    assert_eq!(frames[0].samples, reference);
}

#[test]
fn fan_image_places_the_samples_in_a_fan() {
    let mut reader = ArisReader::open(path("aris/sample.aris")).unwrap();
    let frame = reader.next_frame().unwrap().unwrap();
    let fan = fan_image(&frame, &FanGeometry::for_beams(frame.beams));
    assert_eq!(fan.width(), 600);
    assert!(
        fan.height() > fan.width(),
        "a 28° fan over 3.3–23.6 m is tall and narrow"
    );
    // Bottom corners are outside the fan; the centre column near the far range is inside.
    assert_eq!(fan.get_pixel(0, fan.height() - 1).0[0], 0);
    assert_eq!(fan.get_pixel(599, fan.height() - 1).0[0], 0);
    let column: u64 = (0..fan.height())
        .map(|y| u64::from(fan.get_pixel(300, y).0[0]))
        .sum();
    assert!(column > 0);
    assert_eq!(beams_for_ping_mode(9), Some(128));
    assert_eq!(beams_for_ping_mode(0), None);
}

#[test]
fn bad_files_are_clear_errors() {
    let err = ArisReader::new(Cursor::new(&[][..]), Path::new("empty.aris"))
        .err()
        .unwrap();
    assert!(matches!(err, sonar_io::Error::EmptyFile { .. }));
    let png = test_fixtures::bytes("sdvds/tile.png");
    let err = ArisReader::new(Cursor::new(&png), Path::new("tile.png"))
        .err()
        .unwrap();
    assert!(
        matches!(err, sonar_io::Error::UnsupportedFormat { .. }),
        "{err}"
    );
    let cut = &sample()[..1024 + 1024 + 50_000];
    let mut reader = ArisReader::new(Cursor::new(cut), Path::new("cut.aris")).unwrap();
    let err = reader.next_frame().unwrap().unwrap_err();
    assert!(
        matches!(err, sonar_io::Error::Truncated { offset: 1024, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("cut.aris"));
    assert!(reader.next_frame().is_none());
}

fn drain(bytes: &[u8]) {
    if let Ok(mut reader) = ArisReader::new(Cursor::new(bytes), Path::new("<fuzz>")) {
        let mut n = 0;
        while let Some(frame) = reader.next_frame() {
            n += 1;
            assert!(n <= bytes.len() / 1024 + 1);
            match frame {
                Ok(frame) => {
                    let _ = fan_image(
                        &frame,
                        &FanGeometry {
                            field_of_view_deg: 28.0,
                            width: 32,
                        },
                    );
                }
                Err(_) => break,
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn arbitrary_bytes_never_panic(data in prop::collection::vec(any::<u8>(), 0..4096)) {
        drain(&data);
    }

    #[test]
    fn truncations_never_panic(cut in 0usize..583_168) {
        drain(&sample()[..cut]);
    }

    #[test]
    fn bit_flips_in_headers_never_panic(flips in prop::collection::vec((0usize..2048, 0u8..8), 1..6)) {
        let mut data = sample()[..2 * 97_024 + 1024].to_vec();
        for (at, bit) in flips {
            data[at] ^= 1 << bit;
        }
        drain(&data);
    }
}
