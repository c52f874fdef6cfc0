//! End to end: trace, build the photon map and bake, as the pool example does.

mod common;

use caustics::bake::{BakeOptions, bake_texture};
use caustics::photon_map::PhotonMap;
use caustics::trace::{TraceOptions, trace_photons};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

fn pipeline(c: &mut Criterion) {
    let (scene, floor) = common::pool(128);
    let mut g = c.benchmark_group("pipeline");
    g.sample_size(10);
    for photons in [100_000usize, 1_000_000] {
        g.throughput(Throughput::Elements(photons as u64));
        g.bench_with_input(BenchmarkId::new("pool_512", photons), &photons, |b, &n| {
            b.iter(|| {
                let p = trace_photons(&scene, &TraceOptions::default().photons(n)).unwrap();
                let map = PhotonMap::build(p).unwrap();
                black_box(
                    bake_texture(
                        &scene,
                        floor,
                        &map,
                        &BakeOptions::default().resolution(512, 512),
                    )
                    .unwrap(),
                )
            })
        });
    }
    g.finish();
}

criterion_group!(benches, pipeline);
criterion_main!(benches);
