//! One two-loop run of Bailey's webmap (35 landmarks, 17 waypoints), the unit of the
//! Monte-Carlo tables of docs/SLAM.md; issue 21's SLAM target is 20 ms for the textbook filter
//! with nearest-neighbour association. `cargo bench -p sim-world --bench webmap`

// criterion_group! and criterion_main! generate undocumented items.
#![allow(missing_docs)]

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use sim_world::{Association, Config, World, run};

fn webmap_runs(c: &mut Criterion) {
    let world = World::from_csv_dir(&test_fixtures::path("bailey-webmap")).unwrap();
    let mut group = c.benchmark_group("webmap_two_loops");
    group.sample_size(20);
    for (filter, config) in [
        ("textbook", Config::default()),
        ("consistent", Config::consistent()),
    ] {
        for association in [Association::NearestNeighbour, Association::Jcbb] {
            let name = format!("{filter}_{association:?}");
            group.bench_function(BenchmarkId::new(name, 1), |b| {
                b.iter(|| run(&world, &config, association, 1).unwrap())
            });
        }
    }
    group.finish();
}

criterion_group!(benches, webmap_runs);
criterion_main!(benches);
