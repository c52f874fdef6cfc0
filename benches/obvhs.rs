//! The `obvhs` crate's hierarchies against the crate's own, on the same scenes and the same rays:
//! build time, and the closest-hit time of photon rays, each structure's leaves deciding hits by
//! the crate's watertight element test (the default, [`ElementTest::Watertight`]).
//!
//! - ours: [`Bvh`] (binned SAH, binary) and [`TwoLevel`] (the default: a 2D grid per
//!   height-field object, an SAH BVH over the rest);
//! - obvhs 0.4: its compressed 8-wide `CwBvh` and its binary `Bvh2`, both built by PLOC with
//!   reinsertion (`BvhBuildParams::medium_build`, its preset of about Embree's build time), single
//!   threaded (without its `parallel` feature; ours build on one thread too). Their leaves call
//!   [`intersect_element_watertight`] through the `internals` feature, so their element test reads the
//!   object's element, index and position lists, where ours read a packed per-element copy.
//!
//! Scenes: the examples' pool (the regular Fournier-Reeves water, 128 x 128 quads = 32,768
//! triangles, over a floor), a glass icosphere of 20,480 triangles over a floor, and a soup of
//! 20,000 random triangles over a floor (no height field: `TwoLevel` is one BVH there). Rays: the
//! light's emission grid (the first rays of the photons), and those rays refracted at their first
//! hit on the refractive object (leaving the element they start on). Before timing, every
//! structure's hits are compared with `Bvh`'s (the same element, the same `t` bit for bit) and
//! the counts printed.
//!
//! `cargo bench --bench obvhs` (`-- --quick` for a short run). Instruction counts: run the bench
//! binary under `valgrind --tool=callgrind` with `--bench --profile-time 1 obvhs_pool_` (one scene
//! per run) and divide each timed loop's (`first_bvh`, `refracted_cwbvh`, ...) inclusive count by
//! its calls; the set-up builds every scene's structures once, so the build functions' counts mix
//! the scenes.

use std::hint::black_box;
use std::time::Duration;

use caustics::internals::{
    Bvh, Intersector, Ray, RaySpace, TwoLevel, emission_grid, intersect_element_watertight,
};
use caustics::scene::{DirectionalLight, Material, Object, ObjectId, Scene, surfaces};
use caustics::trace::{ElementTest, Refraction, refract};
use criterion::measurement::WallTime;
use criterion::{
    BenchmarkGroup, Criterion, SamplingMode, Throughput, criterion_group, criterion_main,
};
use glam::{Vec2, Vec3, Vec3A};
use obvhs::BvhBuildParams;
use obvhs::aabb::Aabb as OAabb;
use obvhs::bvh2::Bvh2;
use obvhs::cwbvh::CwBvh;
use obvhs::ray::{Ray as ORay, RayHit};

/// Rays of each set: the emission grid has at most this many cells.
const RAYS: usize = 1 << 16;
const TEST: ElementTest = ElementTest::Watertight;

/// The examples' pool (`examples/common/mod.rs`, `pool(&regular_water(), 128, 0.0, _)`) with a
/// plain receiver floor: the regular Fournier-Reeves water, 2 m deep, 10 m x 10 m.
fn pool() -> (Scene, Vec<ObjectId>) {
    use caustics::scene::water::{Water, WaveTrain};
    let water = Water::new(
        2.0,
        Some(2.0),
        vec![
            WaveTrain::new(Vec2::new(1.0, 0.15), 1.6, 0.050, 0.0),
            WaveTrain::new(Vec2::new(0.45, 1.0), 1.1, 0.035, 1.3),
            WaveTrain::new(Vec2::new(-0.7, 1.0), 0.8, 0.020, 2.1),
        ],
    )
    .unwrap();
    let half = Vec2::splat(5.0);
    let mut scene = Scene::new();
    let ids = vec![
        scene.add_object(
            water
                .mesh(
                    128,
                    128,
                    -half,
                    half,
                    0.0,
                    Material::refractive(1.33).unwrap(),
                )
                .unwrap(),
        ),
        scene.add_object(surfaces::rectangle(-half, half, 0.0, Material::receiver()).unwrap()),
    ];
    scene.add_light(
        DirectionalLight::new(Vec3::new(0.08, 0.04, -1.0), Vec3::splat(1000.0)).unwrap(),
    );
    (scene, ids)
}

/// A glass icosphere (an icosahedron subdivided 5 times: 20,480 triangles) of radius 1 resting
/// above a 6 m x 6 m floor, lit obliquely.
fn sphere() -> (Scene, Vec<ObjectId>) {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut positions: Vec<Vec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| Vec3::new(x, y, z).normalize())
    .collect();
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..5 {
        let mut mid = std::collections::HashMap::new();
        let mut midpoint = |a: u32, b: u32, positions: &mut Vec<Vec3>| {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                positions.push(((positions[a as usize] + positions[b as usize]) * 0.5).normalize());
                positions.len() as u32 - 1
            })
        };
        let mut next = Vec::with_capacity(faces.len() * 4);
        for [a, b, c] in faces {
            let ab = midpoint(a, b, &mut positions);
            let bc = midpoint(b, c, &mut positions);
            let ca = midpoint(c, a, &mut positions);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    let centre = Vec3::new(0.0, 0.0, 1.5);
    let positions = positions.into_iter().map(|p| p + centre).collect();
    let mut scene = Scene::new();
    let half = Vec2::splat(3.0);
    let ids = vec![
        scene
            .add_object(Object::new(positions, faces, Material::refractive(1.5).unwrap()).unwrap()),
        scene.add_object(surfaces::rectangle(-half, half, 0.0, Material::receiver()).unwrap()),
    ];
    scene.add_light(DirectionalLight::new(Vec3::new(0.3, 0.2, -1.0), Vec3::splat(1000.0)).unwrap());
    (scene, ids)
}

/// A soup of 20,000 random triangles (sides up to 0.3 m, random orientations; glass) in a
/// 4 m x 4 m x 2 m box above a floor: no object is a height field, so `TwoLevel` is one BVH.
fn soup() -> (Scene, Vec<ObjectId>) {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut uniform = move || {
        // splitmix64
        state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
    };
    let mut positions = Vec::new();
    let mut faces = Vec::new();
    while faces.len() < 20_000 {
        let c = Vec3::new(
            4.0 * uniform() - 2.0,
            4.0 * uniform() - 2.0,
            0.5 + 2.0 * uniform(),
        );
        let mut corner = || c + 0.15 * Vec3::new(uniform(), uniform(), uniform()) * 2.0 - 0.15;
        let (a, b, d) = (corner(), corner(), corner());
        // Keep well-shaped triangles only (no slivers, which the scene would reject as degenerate).
        if (b - a).cross(d - a).length() < 0.004 {
            continue;
        }
        let i = positions.len() as u32;
        positions.extend([a, b, d]);
        faces.push([i, i + 1, i + 2]);
    }
    let mut scene = Scene::new();
    let half = Vec2::splat(3.0);
    let ids = vec![
        scene
            .add_object(Object::new(positions, faces, Material::refractive(1.5).unwrap()).unwrap()),
        scene.add_object(surfaces::rectangle(-half, half, 0.0, Material::receiver()).unwrap()),
    ];
    scene.add_light(DirectionalLight::new(Vec3::new(0.3, 0.2, -1.0), Vec3::splat(1000.0)).unwrap());
    (scene, ids)
}

/// A ray with the element it leaves.
type Query = (Ray, Option<(ObjectId, u32)>);

/// The light's emission grid onto the refractive object (jittered, seed 0), and those rays
/// refracted at their first hit on it (index 1 outside, `ior` inside).
fn rays(scene: &Scene, bvh: &Bvh, ior: f32) -> (Vec<Query>, Vec<Query>) {
    let grid = emission_grid(
        &scene.lights()[0],
        scene.refractive_bounds(),
        scene.bounds(),
        RAYS,
    )
    .unwrap();
    let first: Vec<Query> = (0..grid.len())
        .map(|i| {
            let (o, d) = grid.ray(i, Some(0));
            (Ray::new(o, d), None)
        })
        .collect();
    let mut refracted = Vec::new();
    for (ray, _) in &first {
        let Some(hit) = bvh.closest_hit_with(scene, ray, None, TEST) else {
            continue;
        };
        let object = &scene.objects()[hit.object.index()];
        if object.material().is_receiver() {
            continue;
        }
        let normal = object.elements()[hit.element as usize].normal();
        if let Refraction::Transmitted { direction, .. } = refract(ray.direction, normal, 1.0, ior)
        {
            refracted.push((
                Ray::new(hit.position, direction),
                Some((hit.object, hit.element)),
            ));
        }
    }
    (first, refracted)
}

/// Every (object, element) of the scene (`ids` its objects), in order: the primitives of the
/// obvhs hierarchies.
fn elements(scene: &Scene, ids: &[ObjectId]) -> Vec<(ObjectId, u32)> {
    ids.iter()
        .flat_map(|&o| (0..scene.objects()[o.index()].elements().len() as u32).map(move |e| (o, e)))
        .collect()
}

/// The elements' boxes for obvhs, grown against rounding: obvhs's box tests have no pad, so
/// each box is grown by the pad `Bvh` applies to its box tests for these rays
/// (32 epsilon (largest origin coordinate + scene scale)).
fn boxes(scene: &Scene, elements: &[(ObjectId, u32)], origin_scale: f32) -> Vec<OAabb> {
    let b = scene.bounds();
    let scale = b.min.abs().max(b.max.abs()).max_element();
    let pad = Vec3A::splat(32.0 * f32::EPSILON * (origin_scale + scale));
    elements
        .iter()
        .map(|&(o, e)| {
            let object = &scene.objects()[o.index()];
            let mut min = Vec3A::INFINITY;
            let mut max = Vec3A::NEG_INFINITY;
            for &v in object.element_vertices(e as usize) {
                let p = Vec3A::from(object.positions()[v as usize]);
                min = min.min(p);
                max = max.max(p);
            }
            OAabb::new(min - pad, max + pad)
        })
        .collect()
}

/// The running nearest hit with the crate's tie rule (of equal `t`, the lowest (object,
/// element)), so that hits do not depend on the order the leaves are visited in.
struct Best {
    t: f32,
    id: Option<(ObjectId, u32)>,
    bound: f32,
}

impl Best {
    fn new(ray: &Ray) -> Self {
        Self {
            t: ray.t_max,
            id: None,
            bound: ray.t_max,
        }
    }

    /// Tests element `id`; returns the bound obvhs should cull beyond (just above the nearest
    /// hit, so that a tie is still visited), or infinity for no new hit.
    #[inline(always)]
    fn test(
        &mut self,
        scene: &Scene,
        ray: &Ray,
        space: &RaySpace,
        id: (ObjectId, u32),
        skip: Option<(ObjectId, u32)>,
    ) -> f32 {
        if skip == Some(id) {
            return f32::INFINITY;
        }
        let r = Ray::with_range(ray.origin, ray.direction, ray.t_min, self.bound);
        let object = &scene.objects()[id.0.index()];
        let Some(t) = intersect_element_watertight(&r, space, object, id.1 as usize) else {
            return f32::INFINITY;
        };
        let better = match self.id {
            None => true,
            Some(best) => t < self.t || (t == self.t && id < best),
        };
        if better {
            self.t = t;
            self.id = Some(id);
            self.bound = t.next_up();
        }
        self.bound
    }
}

fn oray(ray: &Ray) -> ORay {
    ORay::new(
        ray.origin.into(),
        ray.direction.into(),
        ray.t_min,
        ray.t_max,
    )
}

/// The nearest hit in obvhs's `CwBvh`: (object, element, t).
fn cw_hit(
    bvh: &CwBvh,
    elements: &[(ObjectId, u32)],
    scene: &Scene,
    (ray, skip): &Query,
) -> Option<(ObjectId, u32, f32)> {
    let space = RaySpace::new(ray);
    let mut best = Best::new(ray);
    let mut hit = RayHit::none();
    bvh.ray_traverse(oray(ray), &mut hit, |_, i| {
        let id = elements[bvh.primitive_indices[i] as usize];
        best.test(scene, ray, &space, id, *skip)
    });
    best.id.map(|(o, e)| (o, e, best.t))
}

/// The nearest hit in obvhs's `Bvh2`: (object, element, t).
fn bvh2_hit(
    bvh: &Bvh2,
    elements: &[(ObjectId, u32)],
    scene: &Scene,
    (ray, skip): &Query,
) -> Option<(ObjectId, u32, f32)> {
    let space = RaySpace::new(ray);
    let mut best = Best::new(ray);
    let mut hit = RayHit::none();
    bvh.ray_traverse(oray(ray), &mut hit, |_, i| {
        let id = elements[bvh.primitive_indices[i] as usize];
        best.test(scene, ray, &space, id, *skip)
    });
    best.id.map(|(o, e)| (o, e, best.t))
}

/// The nearest hit by one of the crate's intersectors: (object, element, t).
fn our_hit(
    acc: &impl Intersector,
    scene: &Scene,
    (ray, skip): &Query,
) -> Option<(ObjectId, u32, f32)> {
    acc.closest_hit_with(scene, ray, *skip, TEST)
        .map(|h| (h.object, h.element, h.t))
}

/// The number of `rays` that hit something.
#[inline(always)]
fn count(rays: &[Query], hit: impl Fn(&Query) -> Option<(ObjectId, u32, f32)>) -> usize {
    rays.iter().filter(|q| hit(q).is_some()).count()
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
    first_cwbvh = 4u8: CwBvh, |q, scene, cw, e| cw_hit(cw, e, scene, q);
    refracted_cwbvh = 5u8: CwBvh, |q, scene, cw, e| cw_hit(cw, e, scene, q);
    first_bvh2 = 6u8: Bvh2, |q, scene, b2, e| bvh2_hit(b2, e, scene, q);
    refracted_bvh2 = 7u8: Bvh2, |q, scene, b2, e| bvh2_hit(b2, e, scene, q);
}

const PARAMS: BvhBuildParams = BvhBuildParams::medium_build();

#[inline(never)]
fn build_cw(scene: &Scene, elements: &[(ObjectId, u32)], origin_scale: f32) -> CwBvh {
    let boxes = boxes(scene, elements, origin_scale);
    obvhs::cwbvh::builder::build_cwbvh(&boxes, PARAMS, &mut Duration::default())
}

#[inline(never)]
fn build_bvh2(scene: &Scene, elements: &[(ObjectId, u32)], origin_scale: f32) -> Bvh2 {
    let boxes = boxes(scene, elements, origin_scale);
    obvhs::bvh2::builder::build_bvh2(&boxes, PARAMS, &mut Duration::default())
}

/// How many of `rays` give a hit other than `reference`'s (another element, or another `t`
/// bit pattern, or a hit against a miss); the first few printed.
fn disagreements(
    name: &str,
    rays: &[Query],
    reference: &[Option<(ObjectId, u32, f32)>],
    hit: impl Fn(&Query) -> Option<(ObjectId, u32, f32)>,
) -> usize {
    let mut n = 0;
    for (q, r) in rays.iter().zip(reference) {
        let h = hit(q);
        let same = match (h, *r) {
            (None, None) => true,
            (Some(a), Some(b)) => a.0 == b.0 && a.1 == b.1 && a.2.to_bits() == b.2.to_bits(),
            _ => false,
        };
        if !same {
            if n < 3 {
                println!("  {name}: {q:?}: {h:?} against Bvh's {r:?}");
            }
            n += 1;
        }
    }
    n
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
        ("icosphere", sphere(), 1.5),
        ("soup", soup(), 1.5),
    ] {
        let elements = elements(&scene, &ids);
        let bvh = Bvh::build(&scene);
        let two = TwoLevel::build(&scene);
        let (first, refracted) = rays(&scene, &bvh, ior);
        let origin_scale = first
            .iter()
            .chain(&refracted)
            .map(|(r, _)| r.origin.abs().max_element())
            .fold(0.0, f32::max);
        let cw = build_cw(&scene, &elements, origin_scale);
        let b2 = build_bvh2(&scene, &elements, origin_scale);
        println!(
            "{name}: {} elements, {} first rays, {} refracted rays, {} grid(s) in TwoLevel",
            elements.len(),
            first.len(),
            refracted.len(),
            two.grid_count()
        );
        for (set, rays) in [("first", &first), ("refracted", &refracted)] {
            let reference: Vec<_> = rays.iter().map(|q| our_hit(&bvh, &scene, q)).collect();
            let hits = reference.iter().filter(|h| h.is_some()).count();
            let d_two = disagreements("TwoLevel", rays, &reference, |q| our_hit(&two, &scene, q));
            let d_cw = disagreements("CwBvh", rays, &reference, |q| {
                cw_hit(&cw, &elements, &scene, q)
            });
            let d_b2 = disagreements("Bvh2", rays, &reference, |q| {
                bvh2_hit(&b2, &elements, &scene, q)
            });
            println!(
                "{name}/{set}: {} rays, {hits} hits by Bvh; hits differing from Bvh's: \
                 TwoLevel {d_two}, obvhs CwBvh {d_cw}, obvhs Bvh2 {d_b2}",
                rays.len()
            );
        }

        let mut g = group(c, &format!("obvhs_{name}_build"));
        g.bench_function("ours_bvh", |b| b.iter(|| black_box(Bvh::build(&scene))));
        g.bench_function("ours_two_level", |b| {
            b.iter(|| black_box(TwoLevel::build(&scene)))
        });
        g.bench_function("obvhs_cwbvh_ploc", |b| {
            b.iter(|| black_box(build_cw(&scene, &elements, origin_scale)))
        });
        g.bench_function("obvhs_bvh2_ploc", |b| {
            b.iter(|| black_box(build_bvh2(&scene, &elements, origin_scale)))
        });
        g.finish();

        for (set, rays) in [("first", &first), ("refracted", &refracted)] {
            let mut g = group(c, &format!("obvhs_{name}_{set}_rays"));
            g.throughput(Throughput::Elements(rays.len() as u64));
            let first = set == "first";
            g.bench_function("ours_bvh", |b| {
                b.iter(|| {
                    if first {
                        black_box(first_bvh(rays, &scene, &bvh, &elements))
                    } else {
                        black_box(refracted_bvh(rays, &scene, &bvh, &elements))
                    }
                })
            });
            g.bench_function("ours_two_level", |b| {
                b.iter(|| {
                    if first {
                        black_box(first_two_level(rays, &scene, &two, &elements))
                    } else {
                        black_box(refracted_two_level(rays, &scene, &two, &elements))
                    }
                })
            });
            g.bench_function("obvhs_cwbvh_ploc", |b| {
                b.iter(|| {
                    if first {
                        black_box(first_cwbvh(rays, &scene, &cw, &elements))
                    } else {
                        black_box(refracted_cwbvh(rays, &scene, &cw, &elements))
                    }
                })
            });
            g.bench_function("obvhs_bvh2_ploc", |b| {
                b.iter(|| {
                    if first {
                        black_box(first_bvh2(rays, &scene, &b2, &elements))
                    } else {
                        black_box(refracted_bvh2(rays, &scene, &b2, &elements))
                    }
                })
            });
            g.finish();
        }
    }
}

criterion_group!(benches, obvhs_against_ours);
criterion_main!(benches);
