//! Bad files give the right error variant, naming the file, and never panic.

use sonar_io::{Error, LoadOptions, decode_raster, load_raster, load_raster_with};
use std::path::{Path, PathBuf};
use test_fixtures::bytes;

fn scratch(name: &str, contents: &[u8]) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("sonar-io-bad-input");
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, contents).unwrap();
    p
}

/// A minimal uncompressed little-endian 8-bit grey TIFF header claiming `width` x `height`,
/// with one strip of `data` (which may be far shorter than the claim).
fn tiff_claiming(width: u32, height: u32, data: &[u8]) -> Vec<u8> {
    let entries: [(u16, u16, u32); 9] = [
        (256, 4, width),         // ImageWidth, LONG
        (257, 4, height),        // ImageLength
        (258, 3, 8),             // BitsPerSample
        (259, 3, 1),             // Compression: none
        (262, 3, 1),             // Photometric: BlackIsZero
        (273, 4, 0),             // StripOffsets (patched below)
        (277, 3, 1),             // SamplesPerPixel
        (278, 4, height.max(1)), // RowsPerStrip
        (279, 4, data.len() as u32),
    ];
    let ifd_len = 2 + entries.len() * 12 + 4;
    let data_offset = (8 + ifd_len) as u32;
    let mut out = b"II*\0".to_vec();
    out.extend(8u32.to_le_bytes());
    out.extend((entries.len() as u16).to_le_bytes());
    for (tag, kind, value) in entries {
        let value = if tag == 273 { data_offset } else { value };
        out.extend(tag.to_le_bytes());
        out.extend(kind.to_le_bytes());
        out.extend(1u32.to_le_bytes());
        if kind == 3 {
            out.extend((value as u16).to_le_bytes());
            out.extend([0, 0]);
        } else {
            out.extend(value.to_le_bytes());
        }
    }
    out.extend(0u32.to_le_bytes());
    out.extend(data);
    out
}

fn assert_names(err: &Error, file: &Path) {
    let message = err.to_string();
    assert!(
        message.contains(&file.display().to_string()),
        "message {message:?} does not name {}",
        file.display()
    );
}

#[test]
fn the_tiff_builder_makes_a_valid_tiff() {
    // Guards the helper: the same bytes with a true size decode.
    let p = scratch("valid.tif", &tiff_claiming(3, 2, &[1, 2, 3, 4, 5, 6]));
    let raster = load_raster(&p).unwrap();
    assert_eq!(raster.dimensions(), (3, 2));
}

#[test]
fn missing_file_is_not_found() {
    let p = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("no-such-file.png");
    let err = load_raster(&p).unwrap_err();
    assert!(matches!(err, Error::NotFound { .. }), "{err:?}");
    assert_names(&err, &p);
}

#[test]
fn empty_file_is_empty() {
    let p = scratch("empty.png", b"");
    let err = load_raster(&p).unwrap_err();
    assert!(matches!(err, Error::EmptyFile { .. }), "{err:?}");
    assert_names(&err, &p);
}

#[test]
fn text_named_png_is_unsupported_format() {
    let p = scratch("notes.png", b"ping 1: nothing to see here\n");
    let err = load_raster(&p).unwrap_err();
    assert!(matches!(err, Error::UnsupportedFormat { .. }), "{err:?}");
    assert_names(&err, &p);
}

#[test]
fn truncated_png_is_corrupt() {
    let png = bytes("sdvds/tile.png");
    for cut in [9, 40, png.len() / 2, png.len() - 13] {
        let p = scratch(&format!("truncated-{cut}.png"), &png[..cut]);
        let err = load_raster(&p).unwrap_err();
        assert!(
            matches!(err, Error::Corrupt { .. }),
            "cut at {cut}: {err:?}"
        );
        assert_names(&err, &p);
    }
}

#[test]
fn zero_by_zero_tiff_is_zero_sized() {
    let p = scratch("zero.tif", &tiff_claiming(0, 0, &[]));
    let err = load_raster(&p).unwrap_err();
    assert!(matches!(err, Error::ZeroSized { .. }), "{err:?}");
    assert_names(&err, &p);
}

#[test]
fn huge_tiff_claim_is_too_large_before_allocating() {
    let p = scratch("huge.tif", &tiff_claiming(100_000, 100_000, &[0; 16]));
    let err = load_raster(&p).unwrap_err();
    assert!(
        matches!(
            err,
            Error::TooLarge {
                width: 100_000,
                height: 100_000,
                ..
            }
        ),
        "{err:?}"
    );
    assert_names(&err, &p);
}

#[test]
fn the_pixel_limit_is_the_callers() {
    let p = scratch("small.tif", &tiff_claiming(3, 2, &[1, 2, 3, 4, 5, 6]));
    let tight = LoadOptions { max_pixels: 5 };
    let err = load_raster_with(&p, &tight).unwrap_err();
    assert!(
        matches!(err, Error::TooLarge { max_pixels: 5, .. }),
        "{err:?}"
    );
}

#[test]
fn tiff_with_missing_strip_bytes_is_corrupt() {
    let p = scratch("short-strip.tif", &tiff_claiming(64, 64, &[7; 100]));
    let err = load_raster(&p).unwrap_err();
    assert!(matches!(err, Error::Corrupt { .. }), "{err:?}");
}

#[test]
fn every_prefix_of_real_files_is_an_error_or_an_image() {
    // Cheap exhaustive-ish robustness: no prefix of a valid file may panic.
    for name in [
        "synthetic/gray16.tif",
        "synthetic/float32.tif",
        "synthetic/gray16.pgm",
    ] {
        let data = bytes(name);
        for cut in 0..data.len() {
            let _ = decode_raster(&data[..cut], Path::new(name), &LoadOptions::default());
        }
    }
}

#[test]
fn fuzzer_found_inputs_are_errors_not_panics() {
    // Found by `cargo fuzz run image`: a TIFF whose SampleFormat tag has no values made
    // tiff 0.10 index an empty vector (fixed by moving to tiff 0.11).
    let data = bytes("fuzz-regressions/tiff-empty-sampleformat.bin");
    let err = decode_raster(&data, Path::new("crash.tif"), &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(
            err,
            Error::Corrupt { .. } | Error::UnsupportedPixelType { .. } | Error::ZeroSized { .. }
        ),
        "{err:?}"
    );
}
