//! End to end: trace one million photons through the 128 x 128-quad water, build the photon map
//! and bake the floor at 512 x 512 texels (k = 16), as the pool example does.

mod common;

use caustics::bake::{BakeOptions, bake_texture};
use caustics::photon_map::PhotonMap;
use caustics::trace::{TraceOptions, trace_photons};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

fn pipeline(c: &mut Criterion) {
    let (scene, floor) = common::pool(128);
    let mut g = common::group(c, "pipeline");
    let photons = 1_000_000usize;
    g.throughput(Throughput::Elements(photons as u64));
    let trace = TraceOptions::default().photons(photons);
    let bake = BakeOptions::default().resolution(512, 512).neighbours(16);
    g.bench_with_input(BenchmarkId::new("pool_512", photons), &photons, |b, _| {
        b.iter(|| {
            let p = trace_photons(&scene, &trace).unwrap().photons;
            let map = PhotonMap::build(p).unwrap();
            black_box(bake_texture(&scene, floor, &map, &bake).unwrap())
        })
    });
    g.finish();
}

criterion_group!(benches, pipeline);
criterion_main!(benches);
