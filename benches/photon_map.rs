//! Photon map: build time at 100k to 4M photons, and k-nearest-neighbour queries (k = 16) per
//! second at points spread over the pool's floor.

mod common;

use caustics::photon_map::PhotonMap;
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use glam::Vec3;
use std::hint::black_box;

fn photon_map(c: &mut Criterion) {
    let (scene, floor) = common::pool(128);
    let mut g = common::group(c, "photon_map");
    let queries: Vec<Vec3> = (0..10_000)
        .map(|i| {
            let (u, v) = ((i % 100) as f32 / 100.0, (i / 100) as f32 / 100.0);
            Vec3::new(-4.5 + 9.0 * u, -4.5 + 9.0 * v, 0.0)
        })
        .collect();
    for n in [100_000usize, 1_000_000, 4_000_000] {
        let photons = common::photons(&scene, n);
        g.throughput(Throughput::Elements(photons.len() as u64));
        g.bench_with_input(BenchmarkId::new("build", n), &photons, |b, p| {
            b.iter_batched(
                || p.clone(),
                |p| black_box(PhotonMap::build(p).unwrap()),
                criterion::BatchSize::LargeInput,
            )
        });
        let map = PhotonMap::build(photons).unwrap();
        g.throughput(Throughput::Elements(queries.len() as u64));
        g.bench_with_input(BenchmarkId::new("nearest_16", n), &queries, |b, q| {
            b.iter(|| {
                for &p in q {
                    black_box(map.nearest_on(floor, p, 16, f32::INFINITY));
                }
            })
        });
    }
    g.finish();
}

criterion_group!(benches, photon_map);
criterion_main!(benches);
