//! Helpers shared by the golden tests: loading reference inputs and comparing masks.

#![allow(dead_code)]

use edge_morph::Mask;
use image::GrayImage;
use test_fixtures::{MaskDigest, fnv1a64, path};

/// A reference input as 8-bit grey.
pub fn input(name: &str) -> GrayImage {
    match sonar_io::load_raster(path(&format!("reference/inputs/{name}.png"))).unwrap() {
        sonar_io::Raster::Gray8(g) => g,
        other => panic!("{name}: expected 8-bit input, got {}", other.sample_type()),
    }
}

/// The digest of a mask, as the fixture script computes it.
pub fn digest(mask: &Mask) -> MaskDigest {
    MaskDigest {
        rows: mask.height(),
        cols: mask.width(),
        count: mask.count(),
        fnv1a64: fnv1a64(mask.as_bytes()),
    }
}

/// Reads one CSV value: `column` of the row whose first field is `key`.
pub fn csv_value(relative: &str, key: &str, column: &str) -> String {
    let mut reader = csv::Reader::from_path(path(relative)).unwrap();
    let headers = reader.headers().unwrap().clone();
    let col = headers.iter().position(|h| h == column).unwrap();
    reader
        .records()
        .map(|r| r.unwrap())
        .find(|r| &r[0] == key)
        .unwrap_or_else(|| panic!("{relative}: no row {key}"))[col]
        .to_string()
}
