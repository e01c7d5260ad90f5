//! Single-thread timings of each Algorithm 2 stage and of Canny, on sonar-like images of
//! 1 Mpx and 8 Mpx. Run: `cargo bench -p edge-morph`. Figures go to docs/PERFORMANCE.md.

// criterion_group! and criterion_main! generate undocumented items.
#![allow(missing_docs)]

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use edge_morph::{
    Algorithm2Params, CannyParams, CannyPrecision, CannyThresholds, Connectivity, FloatImage, Mask,
    area_open, bridge, canny, canny_smoothed_mask, dilate_square, fill_holes, gaussian_kernel_2d,
    label, landmark_centroids, regions,
};
use std::hint::black_box;
use std::time::Duration;

/// (label, width, height): 1 Mpx and 8 Mpx.
const SIZES: [(&str, u32, u32); 2] = [("1Mpx", 1024, 1024), ("8Mpx", 4096, 2048)];
/// The binarisation level: near Otsu's for this speckle (the reference `syn_rayleigh` has 44).
const LEVEL: u8 = 44;

fn binaries() -> Vec<(&'static str, u64, Mask)> {
    SIZES
        .iter()
        .map(|&(name, w, h)| {
            let img = test_fixtures::sonar_like_image(w, h, 1);
            (name, u64::from(w) * u64::from(h), Mask::above(&img, LEVEL))
        })
        .collect()
}

fn morphology(c: &mut Criterion) {
    let mut group = c.benchmark_group("morphology");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_secs(1));
    for (name, pixels, bw) in binaries() {
        group.throughput(Throughput::Elements(pixels));
        let opened = area_open(bw.view(), 30, Connectivity::Eight);
        let bridged = bridge(opened.view());
        let dilated = dilate_square(bridged.view(), 3).unwrap();
        group.bench_with_input(BenchmarkId::new("label_with_stats", name), &bw, |b, m| {
            b.iter(|| label(black_box(m.view()), Connectivity::Eight))
        });
        group.bench_with_input(BenchmarkId::new("regions", name), &bw, |b, m| {
            b.iter(|| regions(black_box(m.view()), Connectivity::Eight))
        });
        group.bench_with_input(BenchmarkId::new("area_open_30", name), &bw, |b, m| {
            b.iter(|| area_open(black_box(m.view()), 30, Connectivity::Eight))
        });
        group.bench_with_input(BenchmarkId::new("bridge", name), &opened, |b, m| {
            b.iter(|| bridge(black_box(m.view())))
        });
        group.bench_with_input(BenchmarkId::new("dilate_3x3", name), &bridged, |b, m| {
            b.iter(|| dilate_square(black_box(m.view()), 3).unwrap())
        });
        group.bench_with_input(BenchmarkId::new("fill_holes", name), &dilated, |b, m| {
            b.iter(|| fill_holes(black_box(m.view()), Connectivity::Four))
        });
        group.bench_with_input(BenchmarkId::new("algorithm2", name), &bw, |b, m| {
            b.iter(|| {
                landmark_centroids(black_box(m.view()), &Algorithm2Params::with_min_area(30))
                    .unwrap()
            })
        });
    }
    group.finish();
}

fn edges(c: &mut Criterion) {
    let mut group = c.benchmark_group("canny");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(5))
        .warm_up_time(Duration::from_secs(1));
    for &(name, w, h) in &SIZES {
        let img = FloatImage::from_gray(&test_fixtures::sonar_like_image(w, h, 1));
        group.throughput(Throughput::Elements(u64::from(w) * u64::from(h)));
        for (label, precision) in [
            ("sigma_sqrt2", CannyPrecision::Exact),
            ("sigma_sqrt2_fast", CannyPrecision::Fast),
        ] {
            let params = CannyParams {
                thresholds: CannyThresholds::Scalar(0.33),
                precision,
                ..Default::default()
            };
            group.bench_with_input(BenchmarkId::new(label, name), &img, |b, img| {
                b.iter(|| canny(black_box(img), &params).unwrap())
            });
        }
        // The improved Otsu's step 2: the Otsu binary, pre-smoothed 3×3, streamed.
        let binary = Mask::above(&test_fixtures::sonar_like_image(w, h, 1), LEVEL);
        let kernel = gaussian_kernel_2d(3, 0.5).unwrap();
        let params = CannyParams {
            thresholds: CannyThresholds::Scalar(0.33),
            ..Default::default()
        };
        group.bench_with_input(BenchmarkId::new("smoothed_mask", name), &binary, |b, m| {
            b.iter(|| canny_smoothed_mask(black_box(m.view()), &kernel, &params).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, morphology, edges);
criterion_main!(benches);
