//! Photon tracing: photons per second against the photon count and against the water's element
//! count, through the default two-level structure (`Acceleration::Auto`), one SAH BVH over every
//! element, and the paper's brute force on a small grid.

mod common;

use caustics::trace::{Acceleration, TraceOptions, trace_photons};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

fn trace(c: &mut Criterion) {
    let mut g = common::group(c, "trace");
    // Photons through the 128 x 128-quad water (32,768 triangles).
    let (scene, _) = common::pool(128);
    for photons in [100_000usize, 1_000_000, 4_000_000] {
        g.throughput(Throughput::Elements(photons as u64));
        let options = TraceOptions::default().photons(photons);
        g.bench_with_input(
            BenchmarkId::new("photons_32768_triangles", photons),
            &options,
            |b, o| b.iter(|| black_box(trace_photons(&scene, o).unwrap().photons)),
        );
    }
    // One million photons through water grids of 32^2 to 256^2 quads.
    let photons = 1_000_000;
    let options = TraceOptions::default().photons(photons);
    g.throughput(Throughput::Elements(photons as u64));
    for quads in [32u32, 64, 128, 256] {
        let (scene, _) = common::pool(quads);
        g.bench_with_input(
            BenchmarkId::new("triangles_1m_photons", 2 * quads * quads),
            &scene,
            |b, s| b.iter(|| black_box(trace_photons(s, &options).unwrap().photons)),
        );
    }
    // One SAH BVH over every element, against the default, at 1M photons through 32,768 triangles.
    let (scene, _) = common::pool(128);
    let bvh = TraceOptions::default()
        .photons(photons)
        .acceleration(Acceleration::Bvh);
    g.bench_with_input(
        BenchmarkId::new("bvh_only_1m_photons", 2 * 128 * 128),
        &scene,
        |b, s| b.iter(|| black_box(trace_photons(s, &bvh).unwrap().photons)),
    );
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
        |b, s| b.iter(|| black_box(trace_photons(s, &options).unwrap().photons)),
    );
    g.finish();
}

criterion_group!(benches, trace);
criterion_main!(benches);
