//! Photon tracing: photons per second through water grids of several sizes, with the default
//! two-level structure, one BVH, and brute force.

mod common;

use caustics::trace::{Acceleration, TraceOptions, trace_photons};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

fn trace(c: &mut Criterion) {
    let mut g = c.benchmark_group("trace");
    g.sample_size(10);
    let photons = 100_000;
    g.throughput(Throughput::Elements(photons as u64));
    for quads in [32u32, 64, 128] {
        let (scene, _) = common::pool(quads);
        for (name, acceleration) in [("auto", Acceleration::Auto), ("bvh", Acceleration::Bvh)] {
            let options = TraceOptions::default()
                .photons(photons)
                .acceleration(acceleration);
            g.bench_with_input(BenchmarkId::new(name, 2 * quads * quads), &scene, |b, s| {
                b.iter(|| black_box(trace_photons(s, &options).unwrap()))
            });
        }
    }
    // The paper's every-ray-against-every-element loop, on a small grid and fewer photons.
    let (scene, _) = common::pool(16);
    let photons = 10_000;
    g.throughput(Throughput::Elements(photons as u64));
    let options = TraceOptions::default()
        .photons(photons)
        .acceleration(Acceleration::BruteForce);
    g.bench_with_input(
        BenchmarkId::new("brute_force", 2 * 16 * 16),
        &scene,
        |b, s| b.iter(|| black_box(trace_photons(s, &options).unwrap())),
    );
    g.finish();
}

criterion_group!(benches, trace);
criterion_main!(benches);
