//! Single-thread timings of the histogram + Otsu on 1 Mpx and 8 Mpx sonar-like images, and
//! of the improved Otsu end to end on the Scotsman waterfall; the improved Otsu at 8 Mpx on
//! one and on two threads (Canny's row bands). Run: `cargo bench -p seg-otsu`.

// criterion_group! and criterion_main! generate undocumented items.
#![allow(missing_docs)]

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use seg_otsu::{Histogram, ImprovedOtsuParams, Preset, TieRule, improved_otsu, otsu};
use std::hint::black_box;
use std::time::Duration;

fn global(c: &mut Criterion) {
    let mut group = c.benchmark_group("otsu");
    group
        .sample_size(30)
        .measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_secs(1));
    for (name, w, h) in [("1Mpx", 1024u32, 1024u32), ("8Mpx", 4096, 2048)] {
        let img = test_fixtures::sonar_like_image(w, h, 1);
        group.throughput(Throughput::Elements(u64::from(w) * u64::from(h)));
        group.bench_with_input(BenchmarkId::new("histogram", name), &img, |b, img| {
            b.iter(|| Histogram::of(black_box(img)))
        });
        group.bench_with_input(
            BenchmarkId::new("histogram_and_level", name),
            &img,
            |b, img| b.iter(|| otsu(&Histogram::of(black_box(img)), TieRule::Mean).unwrap()),
        );
    }
    group.finish();
}

fn improved(c: &mut Criterion) {
    let path = test_fixtures::path("reference/inputs/scotsman_stbd.png");
    let sonar_io::Raster::Gray8(img) = sonar_io::load_raster(path).unwrap() else {
        panic!("the Scotsman waterfall is 8-bit")
    };
    let mut group = c.benchmark_group("improved_otsu");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(4))
        .warm_up_time(Duration::from_secs(1));
    group.throughput(Throughput::Elements(
        u64::from(img.width()) * u64::from(img.height()),
    ));
    let params = ImprovedOtsuParams::preset(Preset::HighResSss);
    group.bench_function("scotsman_stbd_1024x461", |b| {
        b.iter(|| improved_otsu(black_box(&img), &params).unwrap())
    });
    let large = test_fixtures::sonar_like_image(4096, 2048, 1);
    group.throughput(Throughput::Elements(4096 * 2048));
    for threads in [1, 2] {
        let params = ImprovedOtsuParams { threads, ..params };
        group.bench_function(BenchmarkId::new("8Mpx_threads", threads), |b| {
            b.iter(|| improved_otsu(black_box(&large), &params).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, global, improved);
criterion_main!(benches);
