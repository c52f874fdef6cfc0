//! Baking: texels per second at 128^2 to 1024^2 texels from one million photons, and at 512^2
//! from 100k to 4M photons (k = 16).

mod common;

use caustics::bake::{BakeOptions, bake_texture};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

fn bake(c: &mut Criterion) {
    let (scene, floor) = common::pool(128);
    let mut g = common::group(c, "bake");
    let map = common::map(&scene, 1_000_000);
    for size in [128u32, 256, 512, 1024] {
        g.throughput(Throughput::Elements(u64::from(size * size)));
        let options = BakeOptions::default().resolution(size, size).neighbours(16);
        g.bench_with_input(
            BenchmarkId::new("texels_1m_photons", size),
            &options,
            |b, o| b.iter(|| black_box(bake_texture(&scene, floor, &map, o).unwrap())),
        );
    }
    drop(map);
    let options = BakeOptions::default().resolution(512, 512).neighbours(16);
    g.throughput(Throughput::Elements(512 * 512));
    for photons in [100_000usize, 1_000_000, 4_000_000] {
        let map = common::map(&scene, photons);
        g.bench_with_input(BenchmarkId::new("photons_512", photons), &map, |b, m| {
            b.iter(|| black_box(bake_texture(&scene, floor, m, &options).unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, bake);
criterion_main!(benches);
