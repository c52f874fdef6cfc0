//! Media: Beer-Lambert absorption along the path, objects nested inside one another (each
//! refraction between the medium a photon is in and the one beyond), and the power of every
//! fate adding up to the power emitted (proptest over random scenes).

use caustics::Error;
use caustics::scene::{DirectionalLight, Material, Refractive, Scene, surfaces};
use caustics::trace::{BeamOptions, TraceOptions, TraceStats, trace_beams, trace_photons};
use common::cuboid;
use glam::{DVec3, Vec2, Vec3};

use crate::common;

fn medium(ior: f32, transmittance: Vec3, sigma: Vec3) -> Material {
    Material::Refractive(
        Refractive::new(ior)
            .unwrap()
            .with_transmittance(transmittance)
            .unwrap()
            .with_absorption(sigma)
            .unwrap(),
    )
}

fn floor(scene: &mut Scene, z: f32, half: f32) {
    scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-half),
            Vec2::splat(half),
            z,
            Material::receiver(),
        )
        .unwrap(),
    );
}

/// stored / emitted, per channel.
fn ratio(stats: &TraceStats) -> DVec3 {
    stats.stored_power.as_dvec3() / stats.emitted_power.as_dvec3()
}

fn assert_close(got: DVec3, want: DVec3, tolerance: f64, what: &str) {
    assert!(
        (got - want).abs().max_element() <= tolerance,
        "{what}: got {got}, want {want}"
    );
}

#[test]
fn absorption_is_validated_like_a_colour() {
    for bad in [
        Vec3::new(-0.1, 0.0, 0.0),
        Vec3::new(0.0, f32::NAN, 0.0),
        Vec3::new(0.0, 0.0, f32::INFINITY),
    ] {
        match Refractive::new(1.33).unwrap().with_absorption(bad) {
            Err(Error::InvalidColour { what, .. }) => assert_eq!(what, "absorption"),
            other => panic!("{bad}: {other:?}"),
        }
    }
    let water = Refractive::new(1.33).unwrap();
    assert_eq!(water.absorption(), Vec3::ZERO);
    let sigma = Vec3::new(0.45, 0.07, 0.0);
    assert_eq!(water.with_absorption(sigma).unwrap().absorption(), sigma);
}

/// A slab (a closed box) of thickness `d`, Fresnel off, light straight down: the floor gets
/// `exp(-sigma d)` of the power per channel, times the transmittance colour where there is one;
/// the rest is counted absorbed.
#[test]
fn a_slab_of_thickness_d_passes_exp_minus_sigma_d() {
    let sigma = Vec3::new(0.5, 1.25, 3.0);
    for (d, transmittance) in [
        (0.7f32, Vec3::ONE),
        (0.7, Vec3::new(0.8, 0.6, 0.9)),
        (2.0, Vec3::new(0.5, 1.0, 0.25)),
    ] {
        let mut scene = Scene::new();
        scene.add_object(cuboid(
            Vec3::new(-1.0, -1.0, 1.0),
            Vec3::new(1.0, 1.0, 1.0 + d),
            medium(1.5, transmittance, sigma),
        ));
        floor(&mut scene, 0.0, 3.0);
        scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(1000.0)).unwrap());
        let options = TraceOptions::default().photons(20_000).fresnel(false);
        let stats = trace_photons(&scene, &options).unwrap().stats;
        assert_eq!(stats.stored, stats.emitted);
        let want = transmittance.as_dvec3() * (-sigma.as_dvec3() * f64::from(d)).exp();
        assert_close(ratio(&stats), want, 1e-4, &format!("d = {d}"));
        let absorbed = stats.absorbed_power.as_dvec3() / stats.emitted_power.as_dvec3();
        assert_close(absorbed, DVec3::ONE - want, 1e-4, "absorbed");
        assert_eq!(stats.reflected_power, Vec3::ZERO);
    }
}

/// An open water surface over a pool floor: the floor lies in the water, and the segment that
/// ends on it is absorbed too.
#[test]
fn a_floor_under_open_water_gets_the_water_column_absorbed() {
    let sigma = Vec3::new(0.45, 0.07, 0.02);
    let depth = 1.5f32;
    let mut scene = Scene::new();
    scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-1.0),
            Vec2::splat(1.0),
            depth,
            medium(1.33, Vec3::ONE, sigma),
        )
        .unwrap(),
    );
    floor(&mut scene, 0.0, 2.0);
    scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(1000.0)).unwrap());
    let stats = trace_photons(
        &scene,
        &TraceOptions::default().photons(10_000).fresnel(false),
    )
    .unwrap()
    .stats;
    let want = (-sigma.as_dvec3() * f64::from(depth)).exp();
    assert_close(ratio(&stats), want, 1e-4, "pool floor");
    // Beams run the same path loop: against the same beams without absorption (the lit
    // square's rim is not all stored as beams), the water keeps `exp(-sigma h)`.
    let beams = |scene: &Scene| {
        let traced = trace_beams(
            scene,
            &TraceOptions::default().fresnel(false),
            &BeamOptions::default().cells(400),
        )
        .unwrap();
        traced.stats.stored_power.as_dvec3()
    };
    let clear = {
        let mut clear = Scene::new();
        clear.add_object(
            surfaces::rectangle(
                Vec2::splat(-1.0),
                Vec2::splat(1.0),
                depth,
                Material::refractive(1.33).unwrap(),
            )
            .unwrap(),
        );
        floor(&mut clear, 0.0, 2.0);
        clear.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(1000.0)).unwrap());
        clear
    };
    assert_close(beams(&scene) / beams(&clear), want, 1e-4, "beams");
}

/// A tall narrow glass box lit from the side of its top: the photons that enter by the top are
/// totally reflected by the side walls on their way down, and a mirror keeps the vertical speed,
/// so each travels `h / cos t` inside and keeps `exp(-sigma h / cos t)`, reflections and all.
#[test]
fn segments_after_total_internal_reflection_are_absorbed() {
    let sigma = Vec3::new(0.3, 0.6, 0.9);
    let (h, angle) = (2.0f32, 40f32.to_radians());
    let mut scene = Scene::new();
    scene.add_object(cuboid(
        Vec3::new(-0.25, -1.0, 1.0),
        Vec3::new(0.25, 1.0, 1.0 + h),
        medium(1.5, Vec3::ONE, sigma),
    ));
    floor(&mut scene, 0.0, 4.0);
    let light = Vec3::new(angle.sin(), 0.0, -angle.cos());
    scene.add_light(DirectionalLight::new(light, Vec3::splat(1000.0)).unwrap());
    let traced = trace_photons(
        &scene,
        &TraceOptions::default().photons(60_000).fresnel(false),
    )
    .unwrap();
    let emitted = traced.stats.emitted_power / traced.stats.emitted as f32;
    let cos_t = (1.0 - (angle.sin() / 1.5).powi(2)).sqrt();
    let want = (-sigma.as_dvec3() * f64::from(h / cos_t)).exp();
    // Going back against the light: reflected by a side wall (light entering by the side wall
    // leaves by the far one, or by the bottom, still going with the light).
    let reflected: Vec<_> = traced
        .photons
        .iter()
        .filter(|p| p.direction.x < 0.0)
        .collect();
    assert!(reflected.len() > 500, "{} reflected", reflected.len());
    for p in reflected {
        let kept = p.power.as_dvec3() / emitted.as_dvec3();
        assert_close(kept, want, 1e-5, "after a total internal reflection");
    }
}

/// A glass sphere with a smaller sphere of the same index inside it, Fresnel off: the inner
/// sphere's surface is between glass and glass, so it bends nothing, and every photon lands
/// where the single sphere puts it.
#[test]
fn nested_spheres_of_one_index_land_where_the_single_sphere_puts_them() {
    let centre = Vec3::new(0.0, 0.0, 2.0);
    let glass = || Material::refractive(1.5).unwrap();
    let trace = |inner: bool| {
        let mut scene = Scene::new();
        scene.add_object(common::icosphere(3, centre, 1.0, glass()));
        // The floor before the inner sphere: the same object in both scenes.
        floor(&mut scene, 0.0, 6.0);
        if inner {
            scene.add_object(common::icosphere(
                2,
                centre + Vec3::new(0.1, -0.05, 0.0),
                0.5,
                glass(),
            ));
        }
        scene.add_light(DirectionalLight::new(Vec3::new(0.15, 0.1, -1.0), Vec3::ONE).unwrap());
        let options = TraceOptions::default()
            .photons(20_000)
            .fresnel(false)
            .max_depth(64);
        trace_photons(&scene, &options).unwrap()
    };
    let (single, nested) = (trace(false), trace(true));
    assert_eq!(single.stats.emitted, nested.stats.emitted);
    assert!(single.photons.len() > 10_000, "{}", single.photons.len());
    assert_eq!(single.photons.len(), nested.photons.len());
    let mut worst = 0.0f32;
    for (a, b) in single.photons.iter().zip(&nested.photons) {
        assert_eq!((a.object, a.element), (b.object, b.element));
        worst = worst.max((a.position - b.position).abs().max_element());
        assert!((a.power - b.power).abs().max_element() <= 1e-5 * a.power.max_element());
    }
    assert!(worst <= 1e-5, "photons moved by up to {worst}");
}

/// Glass inside water: the photon refracts at their shared interface by the pair's indices
/// (`1.33 sin t_water = 1.5 sin t_glass`), and back into the water (not air) below the glass.
#[test]
fn glass_in_water_refracts_by_the_pair_of_indices() {
    let angle = 30f32.to_radians();
    let sin_air = angle.sin();
    let sin_water = sin_air / 1.33;
    let sin_glass = 1.33 * sin_water / 1.5;
    for inner_receiver in [true, false] {
        let mut scene = Scene::new();
        scene.add_object(cuboid(
            Vec3::new(-3.0, -3.0, 0.0),
            Vec3::new(3.0, 3.0, 2.0),
            Material::refractive(1.33).unwrap(),
        ));
        scene.add_object(cuboid(
            Vec3::new(-1.0, -1.0, 0.5),
            Vec3::new(1.0, 1.0, 1.5),
            Material::refractive(1.5).unwrap(),
        ));
        // A receiver inside the glass, or one in the water below it.
        let (half, z) = if inner_receiver {
            (0.3, 1.0)
        } else {
            (2.9, 0.25)
        };
        floor(&mut scene, z, half);
        let light = Vec3::new(sin_air, 0.0, -angle.cos());
        scene.add_light(DirectionalLight::new(light, Vec3::ONE).unwrap());
        // The refracted light alone: no paths split off at Fresnel reflections.
        let options = TraceOptions::default().photons(60_000).reflections(0);
        let photons = trace_photons(&scene, &options).unwrap().photons;
        // Photons that entered the glass by its side (at x = -1) and left by its bottom land
        // below it up to x = -0.1: not in the window.
        let window = if inner_receiver { -0.3..0.3 } else { 0.0..0.3 };
        let checked: Vec<_> = photons
            .iter()
            // Arriving from above: not totally reflected at the glass's bottom after entering
            // by its side.
            .filter(|p| p.direction.z < 0.0)
            .filter(|p| window.contains(&p.position.x) && p.position.y.abs() < 0.3)
            .collect();
        assert!(checked.len() > 100, "{} photons", checked.len());
        let want = if inner_receiver { sin_glass } else { sin_water };
        for p in checked {
            assert!(
                (p.direction.x - want).abs() <= 1e-5 && p.direction.y.abs() <= 1e-5,
                "{:?}, want sin {want}",
                p.direction
            );
        }
    }
}

mod conservation {
    use super::*;
    use proptest::prelude::*;

    /// A random box inside `[-1.5, 1.5]^2 x [0.3, 3]`.
    fn aabb() -> impl Strategy<Value = (Vec3, Vec3)> {
        (
            (-1.5f32..1.0, -1.5f32..1.0, 0.3f32..2.0),
            (0.2f32..1.5, 0.2f32..1.5, 0.1f32..1.0),
        )
            .prop_map(|((x, y, z), (w, h, d))| {
                let lo = Vec3::new(x, y, z);
                (lo, lo + Vec3::new(w, h, d))
            })
    }

    fn material() -> impl Strategy<Value = Material> {
        (
            1.0f32..2.4,
            0.0f32..1.0,
            0.0f32..1.0,
            0.0f32..3.0,
            0.0f32..3.0,
        )
            .prop_map(|(ior, t, u, s, r)| medium(ior, Vec3::new(t, 1.0, u), Vec3::new(s, 0.0, r)))
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 48,
            rng_seed: proptest::test_runner::RngSeed::Fixed(0x0e_e7_61),
            ..ProptestConfig::default()
        })]

        /// Random boxes (some nested in the one before: shrunk inside it), an open water surface
        /// or not, random indices, transmittances, absorptions, light directions, Fresnel on or
        /// off, depth limits: stored + direct + escaped + too deep + absorbed + reflected is the
        /// power emitted, per channel, to 1e-4.
        #[test]
        fn every_fate_adds_up_to_the_power_emitted(
            boxes in proptest::collection::vec((aabb(), material(), any::<bool>()), 1..4),
            water in proptest::option::of((0.5f32..3.5, material())),
            dx in -1.0f32..1.0,
            dy in -1.0f32..1.0,
            fresnel in any::<bool>(),
            max_depth in 1u32..20,
        ) {
            let mut scene = Scene::new();
            let mut last: Option<(Vec3, Vec3)> = None;
            for ((lo, hi), material, nest) in boxes {
                let (lo, hi) = match (nest, last) {
                    // Shrunk inside the box before it.
                    (true, Some((a, b))) => (a.lerp(b, 0.2), a.lerp(b, 0.8)),
                    _ => (lo, hi),
                };
                scene.add_object(cuboid(lo, hi, material));
                last = Some((lo, hi));
            }
            if let Some((z, material)) = water {
                scene.add_object(
                    surfaces::rectangle(Vec2::splat(-2.0), Vec2::splat(2.0), z, material).unwrap(),
                );
            }
            floor(&mut scene, 0.0, 2.5);
            scene.add_light(
                DirectionalLight::new(Vec3::new(dx, dy, -1.0), Vec3::new(700.0, 1000.0, 300.0))
                    .unwrap(),
            );
            // Every reflection split, as the sum is exact only then (the roulette's choices
            // balance on average: tests/physics/reflection.rs).
            let options = TraceOptions::default()
                .photons(3_000)
                .fresnel(fresnel)
                .max_depth(max_depth)
                .reflection_roulette(0.0);
            let stats = trace_photons(&scene, &options).unwrap().stats;
            let parts = [
                stats.stored_power,
                stats.direct_power,
                stats.escaped_power,
                stats.too_deep_power,
                stats.absorbed_power,
                stats.reflected_power,
            ];
            prop_assert!(parts.iter().all(|p| p.is_finite() && p.min_element() >= 0.0), "{stats:?}");
            let sum: DVec3 = parts.iter().map(|p| p.as_dvec3()).sum();
            let emitted = stats.emitted_power.as_dvec3();
            prop_assert!(
                ((sum - emitted).abs() - 1e-4 * emitted).max_element() <= 0.0,
                "fates {sum} of {emitted} emitted: {stats:?}"
            );
            let accounted = stats.accounted_power().as_dvec3();
            prop_assert!(((accounted - emitted).abs() - 1e-4 * emitted).max_element() <= 0.0);
        }
    }
}
