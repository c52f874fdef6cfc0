//! Every light and material together: in random scenes (directional, sun-disc, point and spot
//! lights; refractive, dispersive and conductor objects; Fresnel reflections followed) the power
//! of every fate adds up to the power emitted, per channel; and a scene with all of them gives
//! the same bits at 1, 2 and 4 threads.

use crate::common;

use caustics::Rgb;
use caustics::scene::{
    Conductor, DirectionalLight, Dispersion, Light, Material, PointLight, Refractive, Scene,
    SpotLight, surfaces,
};
use caustics::trace::{
    BeamOptions, BeamStart, TraceOptions, TraceStats, trace_beams, trace_photons,
};
use common::cuboid;
use glam::{DVec3, Vec2, Vec3};
use proptest::prelude::*;

fn material(kind: u8, ior: f32) -> Material {
    match kind % 5 {
        0 => Material::refractive(ior).unwrap(),
        1 => Material::Refractive(Refractive::dispersive(Dispersion::FLINT).unwrap()),
        2 => Material::Conductor(Conductor::gold()),
        3 => Material::Conductor(Conductor::aluminium()),
        _ => Material::Refractive(
            Refractive::new(ior)
                .unwrap()
                .with_absorption(Vec3::new(0.4, 0.1, 0.05))
                .unwrap(),
        ),
    }
}

fn light(kind: u8, d: Vec3, p: Vec3) -> Light {
    let power = Vec3::new(700.0, 1000.0, 300.0);
    match kind % 4 {
        0 => DirectionalLight::new(d, power).unwrap().into(),
        1 => DirectionalLight::new(d, power)
            .unwrap()
            .with_angular_diameter(0.05)
            .unwrap()
            .with_disc_directions(7)
            .unwrap()
            .into(),
        2 => PointLight::new(p, power).unwrap().into(),
        _ => SpotLight::new(p, d, power, 0.3, 0.9).unwrap().into(),
    }
}

fn scene(objects: &[(Vec3, Vec3, u8, f32)], light: Light, water: bool) -> Scene {
    let mut scene = Scene::new();
    for &(lo, size, kind, ior) in objects {
        scene.add_object(cuboid(lo, lo + size, material(kind, ior)));
    }
    if water {
        scene.add_object(
            surfaces::height_field(
                6,
                6,
                Vec2::splat(-2.0),
                Vec2::splat(2.0),
                |x, y| 2.2 + 0.1 * (2.0 * x).sin() * y.cos(),
                Material::refractive(1.33).unwrap(),
            )
            .unwrap(),
        );
    }
    scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-4.0),
            Vec2::splat(4.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    scene.add_light(light);
    scene
}

fn sum(parts: &[Rgb]) -> DVec3 {
    parts.iter().map(|p| p.as_dvec3()).sum()
}

/// A random scene: one to three boxes of random materials, perhaps the water above them, the
/// floor, and a light of a random kind.
fn random_scene() -> impl Strategy<Value = Scene> {
    (
        proptest::collection::vec(
            (
                (-1.5f32..1.0, -1.5f32..1.0, 0.2f32..1.5),
                (0.2f32..1.2, 0.2f32..1.2, 0.1f32..1.0),
                any::<u8>(),
                1.1f32..2.4,
            ),
            1..4,
        ),
        any::<u8>(),
        (-0.8f32..0.8, -0.8f32..0.8),
        (-2.0f32..2.0, -2.0f32..2.0, 3.0f32..5.0),
        any::<bool>(),
    )
        .prop_map(|(objects, light_kind, (dx, dy), (px, py, pz), water)| {
            let objects: Vec<_> = objects
                .into_iter()
                .map(|((x, y, z), (w, h, d), kind, ior)| {
                    (Vec3::new(x, y, z), Vec3::new(w, h, d), kind, ior)
                })
                .collect();
            let light = light(light_kind, Vec3::new(dx, dy, -1.0), Vec3::new(px, py, pz));
            scene(&objects, light, water)
        })
}

/// Every fate's power is finite and not negative, and together they are the power emitted, per
/// channel, to within `tolerance` of it.
fn accounts_for_its_light(stats: &TraceStats, tolerance: f64) -> Result<(), TestCaseError> {
    let parts = [
        stats.stored_power,
        stats.direct_power,
        stats.escaped_power,
        stats.too_deep_power,
        stats.absorbed_power,
        stats.reflected_power,
        stats.untraced_power,
    ];
    prop_assert!(
        parts
            .iter()
            .all(|p| p.is_finite() && p.min_element() >= 0.0),
        "{stats:?}"
    );
    let emitted = stats.emitted_power.as_dvec3();
    prop_assert!(
        ((sum(&parts) - emitted).abs() - tolerance * emitted).max_element() <= 0.0,
        "fates {} of {emitted} emitted: {stats:?}",
        sum(&parts)
    );
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 32,
        ..ProptestConfig::default()
    })]

    /// stored + direct + escaped + too deep + absorbed + reflected = emitted, per channel, to
    /// 1e-4, with no term negative, every Fresnel reflection split.
    #[test]
    fn every_light_and_material_conserves_power(
        scene in random_scene(),
        reflections in 0u32..3,
        bands in 1u32..6,
    ) {
        // Every reflection split, as the sum is exact only then (the roulette's choices balance
        // on average: tests/physics/reflection.rs).
        let options = TraceOptions::default()
            .photons(3_000)
            .reflections(reflections)
            .reflection_roulette(0.0)
            .spectral_bands(bands);
        let stats = trace_photons(&scene, &options).unwrap().stats;
        accounts_for_its_light(&stats, 1e-4)?;
        prop_assert_eq!(
            stats.stored + stats.direct + stats.escaped + stats.too_deep + stats.absorbed,
            stats.emitted + stats.branches
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 24,
        ..ProptestConfig::default()
    })]

    /// Beams account for their light as photons do: stored + direct + escaped + too deep +
    /// absorbed + reflected + untraced = emitted, per channel, to 1e-5, with no term negative,
    /// from the cells and from the elements, every light and material (the transmitted light;
    /// Fresnel reflections not followed are counted as reflected).
    #[test]
    fn beams_account_for_every_light_and_material(
        scene in random_scene(),
        bands in 1u32..4,
        cells_start in any::<bool>(),
    ) {
        let options = TraceOptions::default()
            .reflections(0)
            .spectral_bands(bands);
        let start = if cells_start { BeamStart::Cells } else { BeamStart::Elements };
        let beams = BeamOptions::default().cells(400).subdivisions(2).start(start);
        let stats = trace_beams(&scene, &options, &beams).unwrap().stats;
        accounts_for_its_light(&stats, 1e-5)?;
    }
}

#[test]
fn every_light_and_material_gives_the_same_bits_at_any_thread_count() {
    let objects = [
        (Vec3::new(-1.0, -0.5, 0.5), Vec3::new(0.8, 0.6, 0.5), 1, 1.5),
        (Vec3::new(0.3, 0.2, 0.3), Vec3::new(0.6, 0.9, 0.4), 2, 1.5),
        (Vec3::new(-0.2, 0.9, 0.6), Vec3::new(0.5, 0.4, 0.9), 4, 1.4),
    ];
    let d = Vec3::new(0.3, -0.2, -1.0);
    let p = Vec3::new(0.5, -0.4, 4.0);
    for kind in 0..4u8 {
        let scene = scene(&objects, light(kind, d, p), true);
        let options = TraceOptions::default()
            .photons(12_000)
            .reflections(2)
            .spectral_bands(5);
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| {
                    (
                        trace_photons(&scene, &options).unwrap(),
                        trace_beams(&scene, &options, &BeamOptions::default().cells(1_500))
                            .unwrap(),
                    )
                })
        };
        let one = run(1);
        assert!(one.0.stats.branches > 0 && !one.1.beams.is_empty());
        for threads in [2, 4] {
            assert_eq!(one, run(threads), "light {kind} at {threads} threads");
        }
    }
}
