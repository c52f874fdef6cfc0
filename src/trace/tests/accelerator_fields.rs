//! The accelerators against brute force on displaced height fields, axis-aligned
//! rectangles and off-plane quads, and on whole traces of a directional light's photons (its
//! first-hit grid included).

use super::accelerators::{accelerators, check, displaced_field, field, rays, try_field, unit};
use crate::scene::{Material, Object, Scene, surfaces};
use crate::trace::{
    Acceleration, BruteForce, ElementTest, Intersector, Ray, TraceOptions, trace_photons,
};
use glam::{Vec2, Vec3};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Height fields whose vertices are moved sideways (as Gerstner waves move them), so that
    /// elements cross cell boundaries anywhere and the grid lists each only in the cells its
    /// projection overlaps, not all those under its box.
    #[test]
    fn displaced_height_fields_match_brute_force(
        n in 8u32..24,
        shift in 0.0f32..0.45,
        heights in proptest::collection::vec(-1.0f32..1.0, 1..40),
        amplitude in 0.0f32..0.5,
        r in proptest::collection::vec(0.0f32..1.0, 64),
    ) {
        let (min, size) = (Vec2::splat(-1.0), Vec2::splat(2.0));
        let (positions, polygons) = displaced_field(n, shift, &heights, (0.0, amplitude), Vec3::ZERO);
        let object = Object::new(positions, polygons, Material::refractive(1.33).unwrap()).unwrap();
        let b = object.bounds();
        let mut scene = Scene::new();
        scene.add_object(object);
        let (two, bvh) = accelerators(&scene);
        prop_assert_eq!(two.grid_count(), 1);
        for ray in rays(min, size, (n, n), (b.min.z, b.max.z), &r) {
            check(&scene, &two, &bvh, &ray)?;
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Axis-aligned rectangles across each axis (either winding, any first corner) with rays from
    /// everywhere, through their edges and corners too: the accelerators' shortcut for a rectangle
    /// seen along its own axis decides as the brute force's watertight test does.
    #[test]
    fn axis_aligned_rectangles_match_brute_force(
        axis in 0usize..3,
        lo in proptest::collection::vec(-2.0f32..0.0, 3),
        hi in proptest::collection::vec(0.1f32..2.0, 3),
        start in 0usize..4,
        reversed in any::<bool>(),
        r in proptest::collection::vec(-1.0f32..1.0, 96),
    ) {
        let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
        let corner = |a: f32, b: f32| {
            let mut p = Vec3::ZERO;
            p[axis] = lo[axis];
            p[i] = a;
            p[j] = b;
            p
        };
        let mut corners = vec![
            corner(lo[i], lo[j]),
            corner(hi[i], lo[j]),
            corner(hi[i], hi[j]),
            corner(lo[i], hi[j]),
        ];
        corners.rotate_left(start);
        if reversed {
            corners.reverse();
        }
        let object = Object::new(corners.clone(), vec![vec![0, 1, 2, 3]], Material::receiver())
            .unwrap();
        let mut scene = Scene::new();
        scene.add_object(object);
        let (two, bvh) = accelerators(&scene);
        for k in 0..16 {
            let v = |n: usize| r[(6 * k + n) % r.len()];
            // Aimed at a random point of the rectangle's plane, at a corner, or at an edge's middle.
            let mut target = corner(1.5 * v(0), 1.5 * v(1));
            match k % 4 {
                1 => target = corners[k % 4],
                2 => target = 0.5 * (corners[0] + corners[1]),
                _ => {}
            }
            let origin = target + 3.0 * Vec3::new(v(2), v(3), v(4));
            let mut d = target - origin;
            if k % 5 == 0 {
                // Mostly along the rectangle's axis.
                d[axis] = 4.0 * d[axis].signum() * d.length().max(0.1);
            }
            if let Some(d) = unit(d) {
                check(&scene, &two, &bvh, &Ray::new(origin, d))?;
                check(&scene, &two, &bvh, &Ray::new(origin, -d))?;
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// A directional light's first hits, which `Acceleration::PerLight` (and `Auto` for many photons) finds in a grid laid over the
    /// light's emission plane, deciding most rays by the elements' edges seen along the light:
    /// whole traces match brute force bit for bit, for steep and folded displaced height fields,
    /// shards of glass above them and a floor, lights from any side above, and scenes far from
    /// the origin (where rounding is coarse).
    #[test]
    fn directional_first_hits_match_brute_force(
        n in 4u32..14,
        shift in 0.0f32..0.45,
        heights in proptest::collection::vec(-1.0f32..1.0, 1..30),
        amplitude in 0.0f32..1.2,
        shards in proptest::collection::vec(-1.0f32..1.0, 0..36),
        light in (-1.5f32..1.5, -1.5f32..1.5),
        offset in prop_oneof![Just(Vec3::ZERO), (-1e3f32..1e3, -1e3f32..1e3, -50f32..50.0).prop_map(|(x, y, z)| Vec3::new(x, y, z))],
        paper in any::<bool>(),
    ) {
        let (positions, polygons) = displaced_field(n, shift, &heights, (1.0, amplitude), offset);
        // A fold may make a sliver the crate refuses (too thin to have a normal): such water is
        // no case.
        let water = Object::new(positions, polygons, Material::refractive(1.33).unwrap());
        prop_assume!(water.is_ok());
        let mut scene = Scene::new();
        scene.add_object(water.unwrap());
        // Shards: triangles of glass over the water, any orientation.
        let mut shard_positions = Vec::new();
        let mut shard_polygons = Vec::new();
        for t in shards.chunks_exact(9) {
            let base = shard_positions.len() as u32;
            for c in t.chunks_exact(3) {
                shard_positions.push(Vec3::new(c[0], c[1], 2.5 + 0.5 * c[2]) + offset);
            }
            shard_polygons.push(vec![base, base + 1, base + 2]);
        }
        if let Ok(glass) = Object::new(shard_positions, shard_polygons, Material::refractive(1.5).unwrap()) {
            scene.add_object(glass);
        }
        scene.add_object(
            surfaces::rectangle(Vec2::splat(-3.0) + offset.truncate(), Vec2::splat(3.0) + offset.truncate(), offset.z - 1.0, Material::receiver()).unwrap(),
        );
        scene.add_light(
            crate::scene::DirectionalLight::new(Vec3::new(light.0, light.1, -1.0), Vec3::ONE).unwrap(),
        );
        let test = if paper { ElementTest::Paper } else { ElementTest::Watertight };
        let options = TraceOptions::default().photons(3_000).element_test(test);
        let reference =
            trace_photons(&scene, &options.acceleration(Acceleration::BruteForce)).unwrap().photons;
        for a in [Acceleration::Auto, Acceleration::PerLight] {
            let auto = trace_photons(&scene, &options.acceleration(a)).unwrap().photons;
            prop_assert!(auto == reference, "{a:?}: {} photons against {}", auto.len(), reference.len());
        }
    }
}

/// A quad whose corners lie off its plane (within the planarity the crate accepts) under a light
/// nearly along it, with a wall in front: the watertight test decides from the corners seen
/// along the ray but takes the plane's `t`, which lies `deviation / cos` nearer than the corners
/// along the light, so a depth bound from the corners alone let the wall win. Both element tests,
/// every accelerator, bit for bit.
#[test]
fn off_plane_quads_under_a_grazing_light_match_brute_force() {
    let d = 0.01f32;
    let wall = -0.1f32;
    let positions = vec![
        Vec3::new(0.0, 0.0, d),
        Vec3::new(10.0, 0.0, -d),
        Vec3::new(10.0, 10.0, d),
        Vec3::new(0.0, 10.0, -d),
        Vec3::new(wall, 0.0, -0.05),
        Vec3::new(wall, 0.0, 0.05),
        Vec3::new(wall, 10.0, 0.05),
        Vec3::new(wall, 10.0, -0.05),
    ];
    let water = Object::new(
        positions,
        vec![vec![0, 1, 2, 3], vec![4, 5, 6, 7]],
        Material::refractive(1.33).unwrap(),
    )
    .unwrap();
    let mut scene = Scene::new();
    scene.add_object(water);
    scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-100.0),
            Vec2::splat(300.0),
            -5.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    scene.add_light(
        crate::scene::DirectionalLight::new(Vec3::new(1.0, 0.0, -0.05), Vec3::ONE).unwrap(),
    );
    for test in [ElementTest::Watertight, ElementTest::Paper] {
        let options = TraceOptions::default().photons(200_000).element_test(test);
        let reference = trace_photons(&scene, &options.acceleration(Acceleration::BruteForce))
            .unwrap()
            .photons;
        assert!(reference.len() > 100_000);
        for a in [
            Acceleration::Auto,
            Acceleration::PerLight,
            Acceleration::Bvh,
        ] {
            let p = trace_photons(&scene, &options.acceleration(a))
                .unwrap()
                .photons;
            let differ = p.iter().zip(&reference).filter(|(x, y)| x != y).count();
            assert!(
                p == reference,
                "{a:?} {test:?}: {} photons against {}, {differ} differ",
                p.len(),
                reference.len()
            );
        }
    }
}

/// A scene of one refractive object of `positions` and `polygons`.
fn glass_scene<P: AsRef<[u32]>>(positions: Vec<Vec3>, polygons: Vec<P>) -> Scene {
    let mut s = Scene::new();
    s.add_object(Object::new(positions, polygons, Material::refractive(1.33).unwrap()).unwrap());
    s
}

/// Rays over `scene`'s bounds from above and along each axis through its middle, both ways: no
/// panic, the brute-force hits from every accelerator, and some hits (`name` in messages).
fn check_scene(name: &str, scene: &Scene) {
    let (two, bvh) = accelerators(scene);
    let b = scene.bounds();
    let size = b.size();
    let r: Vec<f32> = (0..64).map(|k| (k as f32 * 0.618_034) % 1.0).collect();
    let (min, extent) = (
        Vec2::new(b.min.x, b.min.y),
        Vec2::new(size.x, size.y).max(Vec2::splat(1e-30)),
    );
    let mut hits = 0;
    for ray in rays(min, extent, (16, 16), (b.min.z, b.max.z), &r) {
        let h = check(scene, &two, &bvh, &ray).unwrap_or_else(|e| panic!("{name}: {e}"));
        hits += usize::from(h[1].is_some());
    }
    for axis in 0..3 {
        for sign in [1.0f32, -1.0] {
            let mut d = Vec3::ZERO;
            d[axis] = sign;
            let o = b.center() - d * (size.max_element() + 1.0) + Vec3::splat(1e-3) * size;
            check(scene, &two, &bvh, &Ray::new(o, d)).unwrap_or_else(|e| panic!("{name}: {e}"));
        }
    }
    assert!(hits > 0, "{name}");
}

/// Objects a grid would serve badly because their elements crowd one cell: a fan of 200
/// slivers around one point, and 100 stacked copies of one triangle.
#[test]
fn slivers_and_stacked_copies_match_brute_force() {
    let mut positions = vec![Vec3::new(0.0, 0.0, 1.0)];
    let n = 200;
    for k in 0..n {
        let a = k as f32 / n as f32 * std::f32::consts::TAU;
        positions.push(Vec3::new(a.cos(), a.sin(), 1.0 + 0.1 * (3.0 * a).sin()));
    }
    let polygons: Vec<[u32; 3]> = (0..n).map(|k| [0, k + 1, (k + 1) % n + 1]).collect();
    check_scene("fan", &glass_scene(positions, polygons));
    let mut positions = Vec::new();
    let mut polygons = Vec::new();
    for k in 0..100u32 {
        positions.extend([Vec3::ZERO, Vec3::X, Vec3::Y].map(|p| p + Vec3::Z * (k as f32 * 1e-3)));
        polygons.push([3 * k, 3 * k + 1, 3 * k + 2]);
    }
    check_scene("stack", &glass_scene(positions, polygons));
}

/// Objects a grid would serve badly for their shape: a wavy field standing in the x = const
/// and y = const planes, and a flat field seen edge-on by every other axis beside a long thin
/// strip of 1000 x 1 cells.
#[test]
fn walls_and_strips_match_brute_force() {
    for axis in [0usize, 1] {
        let flat = field(
            12,
            12,
            Vec2::ZERO,
            Vec2::splat(3.0),
            &[0.0, 0.05, -0.03, 0.02, 0.07],
            false,
        );
        let positions: Vec<Vec3> = flat
            .positions()
            .iter()
            .map(|p| {
                if axis == 0 {
                    Vec3::new(p.z, p.x, p.y)
                } else {
                    Vec3::new(p.y, p.z, p.x)
                }
            })
            .collect();
        let polygons: Vec<Vec<u32>> = (0..flat.elements().len())
            .map(|e| flat.element_vertices(e).to_vec())
            .collect();
        check_scene("wall", &glass_scene(positions, polygons));
    }
    let mut s = Scene::new();
    s.add_object(field(10, 10, Vec2::ZERO, Vec2::splat(1.0), &[2.0], true));
    s.add_object(field(
        1000,
        1,
        Vec2::new(-5.0, 3.0),
        Vec2::new(10.0, 0.01),
        &[0.5, 0.52, 0.49],
        false,
    ));
    check_scene("strip", &s);
}

/// Huge and tiny coordinates (as large as an object accepts: its normals' squared lengths must
/// stay finite in `f32`), and small fields far from the origin (at 1e18 a flat one, which
/// builds): no panic, and the brute-force hits.
#[test]
fn extreme_coordinates_match_brute_force() {
    let mut built = 0;
    for scale in [1e18f32, 1e9, 1e6, 1e-12] {
        let heights: Vec<f32> = [0.3f32, -0.2, 0.5, 0.1, -0.4, 0.0, 0.25]
            .map(|h| h * scale)
            .to_vec();
        let Ok(water) = try_field(
            (16, 16),
            (Vec2::splat(-scale), Vec2::splat(2.0 * scale)),
            &heights,
            false,
        ) else {
            continue;
        };
        let mut s = Scene::new();
        s.add_object(water);
        if let Ok(floor) = surfaces::rectangle(
            Vec2::splat(-2.0 * scale),
            Vec2::splat(2.0 * scale),
            -scale,
            Material::receiver(),
        ) {
            s.add_object(floor);
        }
        check_scene("scaled", &s);
        built += 1;
    }
    assert!(built >= 3);
    for offset in [1e9f32, 1e18] {
        if let Ok(water) = try_field(
            (16, 16),
            (Vec2::splat(offset), Vec2::splat(2.0)),
            &[offset * 0.0 + 1.0, 1.1, 0.9],
            false,
        ) {
            let mut s = Scene::new();
            s.add_object(water);
            check_scene("far", &s);
        }
    }
}

/// A vertical ray through a shared vertex of a steep triangle far from the origin: its plane
/// point lies off the corners' box by more than the box test's padding (the rounding of the
/// ray-plane numerator over the small cosine), so the grid's box test must leave the decision to
/// the watertight test, which decides from the corners.
#[test]
fn steep_elements_far_out_keep_their_watertight_hits() {
    let h = [
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        -0.49690884,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        -0.9896958,
        0.0,
        0.0,
        0.0,
        0.6956244,
        -0.976007,
        0.0,
        0.0,
        0.9951661,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ];
    let heights: Vec<f32> = h.iter().map(|h| 2.008_788_3 + 2.354_441_6 * h).collect();
    let min = Vec2::new(50.977_684, 99.818_86);
    let object = field(
        19,
        16,
        min,
        Vec2::new(7.447_266, 0.512_731_73),
        &heights,
        false,
    );
    let mut scene = Scene::new();
    scene.add_object(object);
    let (two, bvh) = accelerators(&scene);
    let ray = Ray::new(Vec3::new(56.46514, 99.88296, 7.619_345_7), Vec3::NEG_Z);
    let want = BruteForce.closest_hit_with(&scene, &ray, None, ElementTest::Watertight);
    assert_eq!(want.map(|h| h.element), Some(104));
    for found in [
        two.closest_hit_with(&scene, &ray, None, ElementTest::Watertight),
        bvh.closest_hit_with(&scene, &ray, None, ElementTest::Watertight),
    ] {
        assert_eq!(found, want);
    }
    check(&scene, &two, &bvh, &ray).unwrap();
}
