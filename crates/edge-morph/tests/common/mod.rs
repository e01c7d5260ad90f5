//! Helpers shared by the golden tests: loading reference inputs and comparing masks.

#![allow(dead_code)]

use edge_morph::Mask;
use test_fixtures::{MaskDigest, fnv1a64};

/// The digest of a mask, as the fixture script computes it.
pub fn digest(mask: &Mask) -> MaskDigest {
    MaskDigest {
        rows: mask.height(),
        cols: mask.width(),
        count: mask.count(),
        fnv1a64: fnv1a64(mask.as_bytes()),
    }
}
