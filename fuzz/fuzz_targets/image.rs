//! Coverage-guided fuzzing of the image decoders.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sonar_io::{LoadOptions, decode_raster};
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let _ = decode_raster(data, Path::new("<fuzz>"), &LoadOptions { max_pixels: 1 << 22 });
});
