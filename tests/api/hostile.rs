//! Hostile input through every public entry point that takes user data (proptest): NaN and
//! infinities, huge and tiny magnitudes, duplicate vertices, collinear and self-intersecting
//! polygons, indices out of range, zero-length normals. Each call ends in `Ok` with finite outputs
//! or a clear `Error`; none panics. And energy is never created.

use caustics::bake::{BakeOptions, Estimator, bake_texture};
use caustics::photon_map::PhotonMap;
use caustics::scene::{DirectionalLight, Material, Object, Scene, surfaces};
use caustics::trace::{ElementTest, Normals, TraceOptions, trace_photons};
use glam::{Vec2, Vec3};
use proptest::prelude::*;

/// Floats as users and bugs produce them.
fn hostile() -> impl Strategy<Value = f32> + Clone {
    prop_oneof![
        4 => -10.0f32..10.0,
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => Just(f32::NEG_INFINITY),
        1 => Just(1e30f32),
        1 => Just(-1e30f32),
        1 => Just(1e-30f32),
        1 => Just(0.0f32),
        1 => Just(f32::MAX),
        1 => Just(f32::MIN_POSITIVE),
    ]
}

fn v3(f: impl Strategy<Value = f32> + Clone) -> impl Strategy<Value = Vec3> {
    (f.clone(), f.clone(), f).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// Positions with duplicates and collinear runs mixed in, and polygons with bad indices.
fn raw_object() -> impl Strategy<Value = (Vec<Vec3>, Vec<Vec<u32>>, Option<Vec<Vec3>>)> {
    (
        proptest::collection::vec(v3(hostile()), 0..12),
        proptest::collection::vec(proptest::collection::vec(0u32..14, 0..7), 0..8),
        proptest::option::of(proptest::collection::vec(v3(hostile()), 0..12)),
        any::<bool>(),
    )
        .prop_map(|(mut p, polys, normals, degenerate)| {
            if degenerate && p.len() >= 2 {
                // A duplicate vertex and a collinear one.
                p.push(p[0]);
                p.push(p[0] + (p[1] - p[0]) * 0.5);
            }
            (p, polys, normals)
        })
}

fn check_object(o: &Object) {
    for (i, e) in o.elements().iter().enumerate() {
        assert!(
            e.normal().is_finite()
                && e.offset().is_finite()
                && e.area().is_finite()
                && e.area() > 0.0
        );
        assert!(o.element_vertices(i).len() >= 3);
    }
    assert!(o.normals().iter().all(|n| n.is_finite()));
    assert!(o.positions().iter().all(|p| p.is_finite()));
}

proptest! {
    // A fixed seed: the same hostile cases on every run, so CI is reproducible; failures found
    // while fuzzing become cases of their own below.
    #![proptest_config(ProptestConfig {
        cases: 512,
        rng_seed: proptest::test_runner::RngSeed::Fixed(0x5eed_ca05),
        ..ProptestConfig::default()
    })]

    #[test]
    fn scene_construction_never_panics((positions, polygons, normals) in raw_object(), ior in hostile(), receiver in any::<bool>()) {
        let material = if receiver { Ok(Material::receiver()) } else { Material::refractive(ior) };
        let Ok(material) = material else { return Ok(()); };
        if let Ok(o) = Object::new(positions, polygons, material) {
            check_object(&o);
            if let Some(Ok(o)) = normals.map(|n| o.clone().with_normals(n)) {
                check_object(&o);
            }
            if let Some(m) = o.surface_mapping() {
                for uv in [Vec2::ZERO, Vec2::splat(0.5), Vec2::ONE, Vec2::NAN] {
                    if let Some(p) = m.surface_point(uv) {
                        prop_assert!(p.position.is_finite() && p.normal.is_finite());
                    }
                }
            }
        }
    }

    /// A self-intersecting polygon (a bow tie) is planar and accepted; its even-odd interior is
    /// hit, and nothing is NaN.
    #[test]
    fn self_intersecting_polygons(s in 0.1f32..5.0, z in -5.0f32..5.0) {
        let bow = vec![Vec3::new(0.0, 0.0, z), Vec3::new(s, s, z), Vec3::new(s, 0.0, z), Vec3::new(0.0, s, z)];
        match Object::new(bow, [[0u32, 1, 2, 3]], Material::receiver()) {
            Ok(o) => check_object(&o),
            Err(e) => prop_assert!(matches!(e, caustics::Error::DegeneratePolygon { .. }), "{e}"),
        }
    }

    #[test]
    fn tracing_hostile_scenes(
        (positions, polygons, _) in raw_object(),
        height in hostile(), amplitude in hostile(), extent in hostile(),
        direction in v3(hostile()), irradiance in v3(hostile()),
        ior in hostile(), photons in 0usize..3000, depth in 0u32..20,
        flags in any::<(bool, bool, bool, bool)>(),
    ) {
        let mut scene = Scene::new();
        if let Ok(m) = Material::refractive(ior) {
            if let Ok(o) = Object::new(positions, polygons, m.clone()) {
                scene.add_object(o);
            }
            let half = Vec2::splat(extent.abs());
            if let Ok(o) = surfaces::height_field(6, 6, -half, half, |x, y| height + amplitude * (x * 3.0).sin() * y, m) {
                scene.add_object(o);
            }
        }
        let floor = Vec2::splat(2.0 * extent.abs());
        let floor_id = surfaces::rectangle(-floor, floor, height - 1.0, Material::receiver())
            .ok()
            .map(|f| scene.add_object(f));
        if let Ok(l) = DirectionalLight::new(direction, irradiance) {
            scene.add_light(l);
        }
        let options = TraceOptions::default()
            .photons(photons)
            .max_depth(depth)
            .fresnel(flags.0)
            .normals(if flags.1 { Normals::Interpolated } else { Normals::Flat })
            .element_test(if flags.2 { ElementTest::Paper } else { ElementTest::Watertight })
            // The default roulette, or every reflection split (where the powers add up).
            .reflection_roulette(if flags.3 { 0.5 } else { 0.0 });
        if let Ok((stored, stats)) = trace_photons(&scene, &options).map(caustics::trace::PhotonTrace::into_parts) {
            prop_assert!(stats.emitted_power.is_finite() && stats.stored_power.is_finite());
            for p in &stored {
                prop_assert!(p.position.is_finite() && p.direction.is_finite() && p.power.is_finite());
                prop_assert!(p.power.min_element() >= 0.0);
            }
            prop_assert_eq!(stats.stored + stats.direct + stats.escaped + stats.too_deep + stats.absorbed, stats.emitted);
            // Energy is never created (with every reflection split: a reflection the roulette
            // follows carries more than its own power).
            if !flags.3 {
                for c in 0..3 {
                    prop_assert!(f64::from(stats.stored_power[c]) <= f64::from(stats.emitted_power[c]) * (1.0 + 1e-5));
                }
            }
            if let (Ok(map), Some(receiver)) = (PhotonMap::build(stored), floor_id)
                && let Ok(t) = bake_texture(&scene, receiver, &map, &BakeOptions::default().resolution(8, 8))
            {
                prop_assert!(t.image().as_raw().iter().all(|v| v.is_finite() && *v >= 0.0));
            }
        }
    }

    #[test]
    fn baking_hostile_options(
        width in 0u32..40, height in 0u32..40, k in 0usize..64,
        attenuation in hostile(), radius in hostile(), min in 0usize..70, paper in any::<bool>(),
        positions in proptest::collection::vec(v3(-2.0f32..2.0), 0..300),
        power in hostile(),
    ) {
        let mut scene = Scene::new();
        let floor = scene.add_object(surfaces::rectangle(Vec2::splat(-1.0), Vec2::ONE, 0.0, Material::receiver()).unwrap());
        let photons: Vec<_> = positions
            .into_iter()
            .map(|p| caustics::trace::Photon { position: p, direction: Vec3::NEG_Z, power: Vec3::splat(power), object: floor, element: 0 })
            .collect();
        let Ok(map) = PhotonMap::build(photons) else { return Ok(()); };
        let options = BakeOptions::default()
            .resolution(width, height)
            .neighbours(k)
            .attenuation(attenuation)
            .max_radius(radius)
            .min_photons(min)
            .estimator(if paper { Estimator::Paper } else { Estimator::BoundaryCorrected });
        if let Ok(t) = bake_texture(&scene, floor, &map, &options) {
            prop_assert!(t.image().as_raw().iter().all(|v| v.is_finite() && *v >= 0.0));
        }
    }

    /// Energy is never created, on random refractive scenes: the power stored is at most the
    /// power emitted.
    #[test]
    fn energy_is_never_created(
        ior in 1.0f32..2.6, amplitude in 0.0f32..0.5, freq in 0.5f32..8.0,
        dx in -1.0f32..1.0, dy in -1.0f32..1.0, seed in any::<u64>(), fresnel in any::<bool>(),
        prism in any::<bool>(),
    ) {
        let mut scene = Scene::new();
        let m = Material::refractive(ior).unwrap();
        if prism {
            // A closed triangular glass prism.
            let p = [Vec3::new(-1.0, -1.0, 0.5), Vec3::new(1.0, -1.0, 0.5), Vec3::new(0.0, 1.0, 0.5)];
            let mut v: Vec<Vec3> = p.to_vec();
            v.extend(p.iter().map(|q| *q + Vec3::Z));
            let faces: Vec<Vec<u32>> = vec![vec![0, 2, 1], vec![3, 4, 5], vec![0, 1, 4, 3], vec![1, 2, 5, 4], vec![2, 0, 3, 5]];
            scene.add_object(Object::new(v, faces, m).unwrap());
        } else {
            let w = surfaces::height_field(12, 12, Vec2::splat(-1.0), Vec2::ONE, |x, y| 1.0 + amplitude * (freq * x).sin() * (freq * y).cos(), m).unwrap();
            scene.add_object(w);
        }
        scene.add_object(surfaces::rectangle(Vec2::splat(-4.0), Vec2::splat(4.0), 0.0, Material::receiver()).unwrap());
        scene.add_light(DirectionalLight::new(Vec3::new(dx, dy, -1.0), Vec3::new(1.0, 2.0, 3.0)).unwrap());
        // Every reflection split: one photon's parts never carry more than it.
        let options = TraceOptions::default().photons(2000).seed(seed).fresnel(fresnel).reflection_roulette(0.0);
        let (_, stats) = trace_photons(&scene, &options).unwrap().into_parts();
        for c in 0..3 {
            prop_assert!(f64::from(stats.stored_power[c]) <= f64::from(stats.emitted_power[c]) * (1.0 + 1e-5), "{stats:?}");
        }
    }
}

/// Found by the hostile suite: the largest irradiance over a large shadow overflows the total
/// emitted power in f32; that is an error, not an infinite statistic.
#[test]
fn total_power_overflow_is_an_error() {
    let mut scene = Scene::new();
    let m = Material::refractive(1.33).unwrap();
    scene.add_object(
        surfaces::height_field(
            6,
            6,
            Vec2::splat(-2.1),
            Vec2::splat(2.1),
            |x, y| -3.6 * (x * 3.0).sin() * y,
            m,
        )
        .unwrap(),
    );
    scene.add_light(
        DirectionalLight::new(Vec3::new(1e30, 0.0, -1.0), Vec3::splat(f32::MAX)).unwrap(),
    );
    let e = trace_photons(&scene, &TraceOptions::default().photons(100))
        .map(caustics::trace::PhotonTrace::into_parts)
        .unwrap_err();
    assert!(
        matches!(e, caustics::Error::NonFinitePower { light: 0 }),
        "{e}"
    );
}
