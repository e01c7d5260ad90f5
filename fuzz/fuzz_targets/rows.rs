//! Coverage-guided fuzzing of `xtask evaluate --rows`: a detections CSV read against two small
//! images, then counted.
#![no_main]

use edge_morph::Mask;
use libfuzzer_sys::fuzz_target;
use std::path::Path;
use xtask::evaluate::{Scored, evaluate_rows, rows_from};

fuzz_target!(|data: &[u8]| {
    let image = |name: &str, w: u32, h: u32| Scored {
        name: name.into(),
        image: image::GrayImage::new(w, h),
        parts: vec![Mask::from_fn(w as usize, h as usize, |x, y| x + y < 3)],
    };
    let inputs = [image("a.png", 8, 8), image("b.png", 3, 5)];
    if let Ok(rows) = rows_from(data, Path::new("<fuzz>"), &inputs) {
        evaluate_rows(&inputs, rows).expect("rows read against these images count");
    }
});
