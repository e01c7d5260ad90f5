//! Single-thread timings of the forward-looking default on an ARIS-sized fan (480 × 320, the
//! apex 265 rows below it, as the ARIS frames of docs/DETECTION.md): the flattening alone, and
//! the whole segmentation with and without it, and the default with its fan segmented in its
//! pixels instead of range × bearing cells.
//! Run: `cargo bench -p sonar-detect`.

// criterion_group! and criterion_main! generate undocumented items.
#![allow(missing_docs)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sonar_detect::{Detector, FanLayout, Method, Preset, flatten_range_bearing};
use std::hint::black_box;
use std::time::Duration;

/// Sonar-like speckle cut to a 30° fan with its apex at row 745, column 159.5.
fn aris_like_fan() -> image::GrayImage {
    let mut image = test_fixtures::sonar_like_image(320, 480, 1);
    test_fixtures::cut_to_fan(&mut image, 745.0, 745.0);
    image
}

fn forward_looking(c: &mut Criterion) {
    let fan = aris_like_fan();
    let layout = FanLayout::estimate(&fan);
    let mut group = c.benchmark_group("fls_480x320");
    group
        .sample_size(30)
        .measurement_time(Duration::from_secs(2))
        .warm_up_time(Duration::from_millis(500))
        .throughput(Throughput::Elements(u64::from(fan.width() * fan.height())));
    group.bench_function("estimate_layout", |b| {
        b.iter(|| FanLayout::estimate(black_box(&fan)))
    });
    group.bench_function("flatten", |b| {
        b.iter(|| flatten_range_bearing(black_box(&fan), layout))
    });
    for (name, detector) in [
        (
            "max_entropy",
            Detector::new(Method::MaxEntropy, Preset::Fls),
        ),
        (
            "recommended",
            Detector::new(Method::Recommended, Preset::Fls),
        ),
        (
            "recommended_in_pixels",
            Detector::new(Method::Recommended, Preset::Fls).with_fan_cells(false),
        ),
    ] {
        group.bench_function(name, |b| {
            b.iter(|| detector.segment(black_box(&fan)).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, forward_looking);
criterion_main!(benches);
