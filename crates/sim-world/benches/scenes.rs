//! Generating each preset scene (issue: milliseconds, not seconds).
//! `cargo bench -p sim-world --bench scenes`

// criterion_group! and criterion_main! generate undocumented items.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use sim_world::scene::ScenePreset;

fn presets(c: &mut Criterion) {
    let mut group = c.benchmark_group("scene");
    group.sample_size(20);
    for preset in ScenePreset::ALL {
        let config = preset.config();
        group.bench_function(preset.name(), |b| b.iter(|| config.generate(1).unwrap()));
    }
    group.finish();
}

criterion_group!(benches, presets);
criterion_main!(benches);
