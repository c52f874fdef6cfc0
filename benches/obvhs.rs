//! The `obvhs` crate's hierarchies against the crate's own, on the same scenes and the same rays:
//! build time, and the closest-hit time of photon rays, each structure's leaves deciding hits by
//! the crate's watertight element test. The structures, scenes, rays and the hit check are those
//! of `benches/kernels.rs` (shared with the benchmark report's per-ray rows), which
//! describes them.
//!
//! Scenes: the examples' pool (`caustics-examples`, `examples/common/lib.rs`: the regular Fournier-Reeves water,
//! 128 x 128 quads = 32,768 triangles, over a floor), a glass icosphere of 20,480 triangles over a
//! floor, and a soup of 20,000 random triangles over a floor (no height field: `TwoLevel` is one
//! BVH there). Rays: the light's emission grid (the first rays of the photons), and those rays
//! refracted at their first hit on the refractive object. Before timing, every structure's hits
//! are compared with `Bvh`'s (the same element, the same `t` bit for bit) and the counts printed.
//!
//! `cargo bench -p caustics-benches --bench obvhs` (`-- --quick` for a short run). Instruction counts: run the bench
//! binary under `valgrind --tool=callgrind` with `--bench --profile-time 1 obvhs_pool_` (one scene
//! per run) and divide each timed loop's (`first_bvh`, `refracted_cwbvh`, ...) inclusive count by
//! its calls; the set-up builds every scene's structures once, so the build functions' counts mix
//! the scenes.

use std::hint::black_box;
use std::time::Duration;

use caustics::scene::{ObjectId, Scene};
use caustics_benches::kernels::{
    self, Bvh, Query, Setup, TwoLevel, build_bvh2, build_cw, count, obvhs_hit, our_hit,
};
use caustics_examples as common;
use criterion::measurement::WallTime;
use criterion::{
    BenchmarkGroup, Criterion, SamplingMode, Throughput, criterion_group, criterion_main,
};
use obvhs::bvh2::Bvh2;
use obvhs::cwbvh::CwBvh;

/// Rays of each set: the emission grid has at most this many cells.
const RAYS: usize = 1 << 16;

/// The examples' pool with its objects (water, floor).
fn pool() -> (Scene, Vec<ObjectId>) {
    let p = common::pool(&common::regular_water(), 128, 0.0, 16).unwrap();
    (p.scene, vec![p.water, p.floor])
}

// The timed loops, one function per structure and ray set, never inlined, so that a profiler
// (`valgrind --tool=callgrind`) reports each one's instructions per call (each reads its own
// constant, so that the compiler cannot merge the identical pairs).
macro_rules! timed_loops {
    ($($name:ident = $id:literal: $acc:ty, |$q:ident, $scene:ident, $a:ident, $e:ident| $hit:expr;)*) => {$(
        #[inline(never)]
        fn $name(rays: &[Query], $scene: &Scene, $a: &$acc, $e: &[(ObjectId, u32)]) -> usize {
            black_box($id);
            count(rays, |$q| $hit)
        }
    )*};
}

timed_loops! {
    first_bvh = 0u8: Bvh, |q, scene, bvh, _e| our_hit(bvh, scene, q);
    refracted_bvh = 1u8: Bvh, |q, scene, bvh, _e| our_hit(bvh, scene, q);
    first_two_level = 2u8: TwoLevel, |q, scene, two, _e| our_hit(two, scene, q);
    refracted_two_level = 3u8: TwoLevel, |q, scene, two, _e| our_hit(two, scene, q);
    first_cwbvh = 4u8: CwBvh, |q, scene, cw, e| obvhs_hit(cw, e, scene, q);
    refracted_cwbvh = 5u8: CwBvh, |q, scene, cw, e| obvhs_hit(cw, e, scene, q);
    first_bvh2 = 6u8: Bvh2, |q, scene, b2, e| obvhs_hit(b2, e, scene, q);
    refracted_bvh2 = 7u8: Bvh2, |q, scene, b2, e| obvhs_hit(b2, e, scene, q);
}

fn group<'a>(c: &'a mut Criterion, name: &str) -> BenchmarkGroup<'a, WallTime> {
    let mut g = c.benchmark_group(name);
    g.sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    g
}

fn obvhs_against_ours(c: &mut Criterion) {
    for (name, (scene, ids), ior) in [
        ("pool", pool(), 1.33),
        ("icosphere", kernels::icosphere(5), 1.5),
        ("soup", kernels::shards(20_000), 1.5),
    ] {
        let setup = Setup::new(scene, &ids, ior, RAYS);
        let (scene, elements, origin_scale) =
            (&setup.scene, setup.elements.as_slice(), setup.origin_scale);
        let (bvh, two, cw, b2) = (&setup.bvh, &setup.two, &setup.cw, &setup.b2);
        let (first, refracted) = (&setup.first, &setup.refracted);
        println!(
            "{name}: {} elements, {} first rays, {} refracted rays, {} grid(s) in TwoLevel",
            elements.len(),
            first.len(),
            refracted.len(),
            two.grid_count()
        );
        for (set, rays) in setup.sets() {
            let (reference, [d_two, d_cw, d_b2]) = setup.disagreements(name, rays);
            let hits = reference.iter().filter(|h| h.is_some()).count();
            println!(
                "{name}/{set}: {} rays, {hits} hits by Bvh; hits differing from Bvh's: \
                 TwoLevel {d_two}, obvhs CwBvh {d_cw}, obvhs Bvh2 {d_b2}",
                rays.len()
            );
        }

        let mut g = group(c, &format!("obvhs_{name}_build"));
        g.bench_function("ours_bvh", |b| b.iter(|| black_box(Bvh::build(scene))));
        g.bench_function("ours_two_level", |b| {
            b.iter(|| black_box(TwoLevel::build(scene)))
        });
        g.bench_function("obvhs_cwbvh_ploc", |b| {
            b.iter(|| black_box(build_cw(scene, elements, origin_scale)))
        });
        g.bench_function("obvhs_bvh2_ploc", |b| {
            b.iter(|| black_box(build_bvh2(scene, elements, origin_scale)))
        });
        g.finish();

        for (set, rays) in setup.sets() {
            let mut g = group(c, &format!("obvhs_{name}_{set}_rays"));
            g.throughput(Throughput::Elements(rays.len() as u64));
            let first = set == "first";
            g.bench_function("ours_bvh", |b| {
                b.iter(|| {
                    if first {
                        black_box(first_bvh(rays, scene, bvh, elements))
                    } else {
                        black_box(refracted_bvh(rays, scene, bvh, elements))
                    }
                })
            });
            g.bench_function("ours_two_level", |b| {
                b.iter(|| {
                    if first {
                        black_box(first_two_level(rays, scene, two, elements))
                    } else {
                        black_box(refracted_two_level(rays, scene, two, elements))
                    }
                })
            });
            g.bench_function("obvhs_cwbvh_ploc", |b| {
                b.iter(|| {
                    if first {
                        black_box(first_cwbvh(rays, scene, cw, elements))
                    } else {
                        black_box(refracted_cwbvh(rays, scene, cw, elements))
                    }
                })
            });
            g.bench_function("obvhs_bvh2_ploc", |b| {
                b.iter(|| {
                    if first {
                        black_box(first_bvh2(rays, scene, b2, elements))
                    } else {
                        black_box(refracted_bvh2(rays, scene, b2, elements))
                    }
                })
            });
            g.finish();
        }
    }
}

criterion_group!(benches, obvhs_against_ours);
criterion_main!(benches);
