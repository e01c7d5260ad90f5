//! Single-thread timings of every baseline on 1 Mpx and 8 Mpx sonar-like images: global
//! methods end to end (histogram + level), local methods at a small and a large window.
//! Run: `cargo bench -p seg-baselines`.

// criterion_group! and criterion_main! generate undocumented items.
#![allow(missing_docs)]

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use seg_baselines::{
    BradleyRoth, Intermeans, Isodata, Iterative, Li, LocalThreshold, MaxEntropy, Mean, Moments,
    Niblack, Sauvola, Triangle, Yen,
};
use seg_otsu::GlobalThreshold;
use std::hint::black_box;
use std::time::Duration;

const SIZES: [(&str, u32, u32); 2] = [("1Mpx", 1024, 1024), ("8Mpx", 4096, 2048)];

fn global(c: &mut Criterion) {
    let methods: [&dyn GlobalThreshold; 9] = [
        &MaxEntropy,
        &Iterative,
        &Isodata,
        &Li,
        &Yen,
        &Triangle,
        &Mean,
        &Moments,
        &Intermeans,
    ];
    let mut group = c.benchmark_group("global");
    group
        .sample_size(20)
        .measurement_time(Duration::from_secs(2))
        .warm_up_time(Duration::from_millis(500));
    for &(name, w, h) in &SIZES {
        let img = test_fixtures::sonar_like_image(w, h, 1);
        group.throughput(Throughput::Elements(u64::from(w) * u64::from(h)));
        for method in methods {
            group.bench_with_input(BenchmarkId::new(method.name(), name), &img, |b, img| {
                b.iter(|| method.level_of(black_box(img)).unwrap())
            });
        }
    }
    group.finish();
}

fn local(c: &mut Criterion) {
    let mut group = c.benchmark_group("local");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(3))
        .warm_up_time(Duration::from_millis(500));
    for &(name, w, h) in &SIZES {
        let img = test_fixtures::sonar_like_image(w, h, 1);
        group.throughput(Throughput::Elements(u64::from(w) * u64::from(h)));
        let methods: Vec<(String, Box<dyn LocalThreshold>)> = vec![
            ("bradley_w8".into(), Box::new(BradleyRoth::default())),
            (
                "bradley_25".into(),
                Box::new(BradleyRoth {
                    window: Some(25),
                    t: 0.15,
                }),
            ),
            (
                "sauvola_25".into(),
                Box::new(Sauvola {
                    window: 25,
                    ..Default::default()
                }),
            ),
            (
                "sauvola_129".into(),
                Box::new(Sauvola {
                    window: 129,
                    ..Default::default()
                }),
            ),
            (
                "niblack_25".into(),
                Box::new(Niblack {
                    window: 25,
                    ..Default::default()
                }),
            ),
        ];
        for (label, method) in &methods {
            group.bench_with_input(BenchmarkId::new(label.as_str(), name), &img, |b, img| {
                b.iter(|| method.mask(black_box(img)).unwrap())
            });
        }
    }
    group.finish();
}

criterion_group!(benches, global, local);
criterion_main!(benches);
