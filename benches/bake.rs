//! Baking: texels per second at several resolutions from one million photons.

mod common;

use caustics::bake::{BakeOptions, bake_texture};
use caustics::photon_map::PhotonMap;
use caustics::trace::{TraceOptions, trace_photons};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

fn bake(c: &mut Criterion) {
    let (scene, floor) = common::pool(128);
    let map = PhotonMap::build(
        trace_photons(&scene, &TraceOptions::default().photons(1_000_000)).unwrap(),
    )
    .unwrap();
    let mut g = c.benchmark_group("bake");
    g.sample_size(10);
    for size in [128u32, 256, 512] {
        g.throughput(Throughput::Elements(u64::from(size * size)));
        let options = BakeOptions::default().resolution(size, size);
        g.bench_with_input(BenchmarkId::new("knn16", size), &options, |b, o| {
            b.iter(|| black_box(bake_texture(&scene, floor, &map, o).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, bake);
criterion_main!(benches);
