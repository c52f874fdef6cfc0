//! Fields of twisted quads (corners off their planes, as far as the crate accepts): whole traces
//! under lights from steep to grazing, Fresnel reflections followed, match brute force bit for
//! bit.

use crate::scene::{Material, Object, Scene, surfaces};
use crate::trace::{Acceleration, ElementTest, TraceOptions, trace_photons};
use glam::{Vec2, Vec3};
use proptest::prelude::*;

/// `n x n` quads over `[-1, 1]^2` at height 1, each vertex lifted by `twist x cell x` its entry
/// of `heights` (cycled): quads whose corners lie off their planes.
fn twisted_field(n: u32, heights: &[f32], twist: f32) -> crate::Result<Object> {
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
    Object::new(positions, quads, Material::refractive(1.33)?)
}

/// The field over a floor under a directional light along `light`.
fn scene(water: Object, light: Vec3) -> Scene {
    let mut scene = Scene::new();
    scene.add_object(water);
    scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-30.0),
            Vec2::splat(30.0),
            -1.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    scene.add_light(crate::scene::DirectionalLight::new(light, Vec3::ONE).unwrap());
    scene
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
        let water = twisted_field(n, &heights, twist);
        prop_assume!(water.is_ok());
        let scene = scene(water.unwrap(), Vec3::new(light.0, light.1, -light.2));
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

/// A ray Fresnel-reflected near grazing off a field of twisted quads, next to a neighbour tilted
/// by the twist: brute force took the neighbour's plane crossing ahead for a hit, though the
/// ray's segment never passes its box and no structure tests it (the case the property test
/// above found once reflections were followed).
#[test]
fn a_grazing_reflection_off_twisted_quads_meets_what_brute_force_meets() {
    let (n, heights, twist) = (
        7u32,
        [
            0.0f32,
            0.606_785_1,
            0.259_853_45,
            -0.694_610_9,
            0.323_363_57,
            0.625_799,
            0.0,
            -0.645_022_2,
            0.0,
            0.0,
        ],
        0.001_605_573_7f32,
    );
    let scene = scene(
        twisted_field(n, &heights, twist).unwrap(),
        Vec3::new(-1.164_860_4, 1.392_391_6, -0.02),
    );
    let options = TraceOptions::default()
        .photons(4_000)
        .element_test(ElementTest::Watertight);
    let reference = trace_photons(&scene, &options.acceleration(Acceleration::BruteForce)).unwrap();
    assert!(reference.stats.branches > 0);
    for a in [
        Acceleration::Auto,
        Acceleration::PerLight,
        Acceleration::Bvh,
    ] {
        assert_eq!(
            trace_photons(&scene, &options.acceleration(a)).unwrap(),
            reference,
            "{a:?}"
        );
    }
}
