//! The accelerators against brute force on displaced and twisted height fields, axis-aligned
//! rectangles and off-plane quads, and on whole traces of a directional light's photons (its
//! first-hit grid included).

use super::accelerators::{accelerators, check, displaced_field, rays, unit};
use crate::scene::{Material, Object, Scene, surfaces};
use crate::trace::{Acceleration, ElementTest, Ray, TraceOptions, trace_photons};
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

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Fields of slightly twisted quads (corners off their planes, as far as the crate accepts)
    /// under lights from steep to grazing, with a floor: whole traces match brute force bit for
    /// bit with both element tests.
    #[test]
    fn twisted_quad_fields_match_brute_force(
        n in 3u32..10,
        heights in proptest::collection::vec(-1.0f32..1.0, 1..30),
        twist in 0.0f32..2e-3,
        light in (-1.5f32..1.5, -1.5f32..1.5, 0.02f32..1.0),
        paper in any::<bool>(),
    ) {
        let cell = 2.0 / n as f32;
        let mut positions = Vec::new();
        for j in 0..=n {
            for i in 0..=n {
                let k = (j * (n + 1) + i) as usize;
                let p = Vec2::new(-1.0 + i as f32 * cell, -1.0 + j as f32 * cell);
                positions.push(p.extend(1.0 + twist * cell * heights[k % heights.len()]));
            }
        }
        let row = n + 1;
        let quads: Vec<Vec<u32>> = (0..n)
            .flat_map(|j| (0..n).map(move |i| (i, j)))
            .map(|(i, j)| {
                let a = j * row + i;
                vec![a, a + 1, a + row + 1, a + row]
            })
            .collect();
        let water = Object::new(positions, quads, Material::refractive(1.33).unwrap());
        prop_assume!(water.is_ok());
        let mut scene = Scene::new();
        scene.add_object(water.unwrap());
        scene.add_object(
            surfaces::rectangle(Vec2::splat(-30.0), Vec2::splat(30.0), -1.0, Material::receiver())
                .unwrap(),
        );
        scene.add_light(
            crate::scene::DirectionalLight::new(Vec3::new(light.0, light.1, -light.2), Vec3::ONE)
                .unwrap(),
        );
        let test = if paper { ElementTest::Paper } else { ElementTest::Watertight };
        let options = TraceOptions::default().photons(4_000).element_test(test);
        let reference =
            trace_photons(&scene, &options.acceleration(Acceleration::BruteForce)).unwrap().photons;
        for a in [Acceleration::Auto, Acceleration::PerLight, Acceleration::Bvh] {
            let p = trace_photons(&scene, &options.acceleration(a)).unwrap().photons;
            prop_assert!(p == reference, "{:?}: {} photons against {}", a, p.len(), reference.len());
        }
    }
}
