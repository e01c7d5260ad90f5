//! Streaming XTF throughput on the Scotsman file (2.07 MB, 461 two-channel pings), in MB/s:
//! packet parsing from memory, from the file, and whole waterfalls. Run:
//! `cargo bench -p sonar-io`.

// criterion_group! and criterion_main! generate undocumented items.
#![allow(missing_docs)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use sonar_io::xtf::{Packet, SampleOrder, XtfReader, read_waterfalls};
use std::hint::black_box;
use std::io::Cursor;
use std::path::Path;

fn xtf(c: &mut Criterion) {
    let path = test_fixtures::path("xtf/scotsman-iver2.xtf");
    let bytes = std::fs::read(&path).unwrap();
    let mut group = c.benchmark_group("xtf");
    group.throughput(Throughput::Bytes(bytes.len() as u64));
    group.bench_function("packets_from_memory", |b| {
        b.iter(|| {
            let mut reader =
                XtfReader::new(Cursor::new(black_box(&bytes)), Path::new("mem")).unwrap();
            let mut samples = 0;
            while let Some(packet) = reader.next_packet() {
                if let Packet::Sonar(ping) = packet.unwrap() {
                    samples += ping.channels.iter().map(|c| c.samples.len()).sum::<usize>();
                }
            }
            samples
        })
    });
    group.bench_function("packets_from_file", |b| {
        b.iter(|| {
            let mut reader = XtfReader::open(&path).unwrap();
            let mut n = 0;
            while let Some(packet) = reader.next_packet() {
                packet.unwrap();
                n += 1;
            }
            n
        })
    });
    group.bench_function("waterfalls_from_file", |b| {
        b.iter(|| read_waterfalls(&path, SampleOrder::Stored).unwrap())
    });
    group.finish();
}

criterion_group!(benches, xtf);
criterion_main!(benches);
