//! Same inputs and seed give bit-identical photons and textures with 1, 2, 4 and 7 rayon threads,
//! and across repeated runs.

use caustics::bake::{BakeOptions, bake_texture};
use caustics::photon_map::PhotonMap;
use caustics::scene::{DirectionalLight, Material, ObjectId, Refractive, Scene, surfaces};
use caustics::trace::{BeamOptions, Photon, TraceOptions, TraceStats, trace_beams, trace_photons};
use common::cuboid;
use glam::{Vec2, Vec3};

use crate::common;

fn wavy_pool() -> (Scene, ObjectId) {
    let mut scene = Scene::new();
    let water = surfaces::height_field(
        48,
        48,
        Vec2::splat(-2.0),
        Vec2::splat(2.0),
        |x, y| 1.5 + 0.04 * (3.1 * x + 0.4).sin() + 0.03 * (2.3 * y - 1.1 * x).cos(),
        Material::refractive(1.33).unwrap(),
    )
    .unwrap();
    scene.add_object(water);
    let floor = scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-3.0),
            Vec2::splat(3.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    scene.add_light(
        DirectionalLight::new(Vec3::new(0.2, 0.1, -1.0), Vec3::new(900.0, 950.0, 1000.0)).unwrap(),
    );
    (scene, floor)
}

fn run(threads: usize) -> (Vec<Photon>, Vec<u32>) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let (scene, floor) = wavy_pool();
        let photons = trace_photons(&scene, &TraceOptions::default().photons(150_000).seed(42))
            .unwrap()
            .photons;
        let map = PhotonMap::build(photons.clone()).unwrap();
        let tex = bake_texture(
            &scene,
            floor,
            &map,
            &BakeOptions::default().resolution(96, 80),
        )
        .unwrap();
        let bits = tex.image().as_raw().iter().map(|v| v.to_bits()).collect();
        (photons, bits)
    })
}

fn photon_bits(p: &[Photon]) -> Vec<u32> {
    p.iter()
        .flat_map(|p| {
            [p.position, p.direction, p.power]
                .into_iter()
                .flat_map(|v| v.to_array())
                .map(f32::to_bits)
                .chain([p.object.index() as u32, p.element])
        })
        .collect()
}

#[test]
fn bit_identical_at_one_two_and_more_threads_and_across_runs() {
    let (p1, t1) = run(1);
    assert!(p1.len() > 100_000, "{} photons", p1.len());
    assert!(t1.iter().any(|&b| f32::from_bits(b) > 0.0));
    for threads in [2, 4, 7, 2] {
        let (p, t) = run(threads);
        assert_eq!(photon_bits(&p1), photon_bits(&p), "{threads} threads");
        assert_eq!(t1, t, "{threads} threads");
    }
}

#[test]
fn seeds_change_the_jitter() {
    let (scene, _) = wavy_pool();
    let a = trace_photons(&scene, &TraceOptions::default().photons(10_000).seed(1))
        .unwrap()
        .photons;
    let b = trace_photons(&scene, &TraceOptions::default().photons(10_000).seed(2))
        .unwrap()
        .photons;
    assert_ne!(photon_bits(&a), photon_bits(&b));
}

/// Many lights of few photons each are traced together (their blocks in one parallel pass): the
/// same photons at any thread count and under every accelerator, the lights in order.
#[test]
fn many_lights_are_deterministic_and_agree_with_brute_force() {
    use caustics::trace::Acceleration;
    let (mut scene, _) = wavy_pool();
    for i in 0..6 {
        let a = i as f32;
        scene.add_light(
            DirectionalLight::new(Vec3::new(0.1 * a.cos(), 0.1 * a.sin(), -1.0), Vec3::ONE)
                .unwrap(),
        );
    }
    let options = TraceOptions::default().photons(7_000);
    let at = |threads: usize, acceleration: Acceleration| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                trace_photons(&scene, &options.acceleration(acceleration))
                    .unwrap()
                    .photons
            })
    };
    let reference = at(1, Acceleration::BruteForce);
    assert!(!reference.is_empty());
    for threads in [1, 2, 4] {
        for acceleration in [
            Acceleration::Auto,
            Acceleration::PerLight,
            Acceleration::Bvh,
        ] {
            assert!(
                at(threads, acceleration) == reference,
                "{threads} threads, {acceleration:?}"
            );
        }
    }
}

/// Every power of the stats, as bits.
fn stats_bits(s: &TraceStats) -> Vec<u32> {
    [
        s.emitted_power,
        s.stored_power,
        s.direct_power,
        s.escaped_power,
        s.too_deep_power,
        s.absorbed_power,
        s.reflected_power,
    ]
    .iter()
    .flat_map(|v| v.to_array())
    .map(f32::to_bits)
    .collect()
}

/// Absorbing wavy water over a tinted, absorbing glass block resting in it (a path inside both
/// at once), light at an angle: the photons, every power of the stats and the beams are the same
/// bits at 1, 2 and 4 threads and under every accelerator.
#[test]
fn absorbing_nested_media_are_deterministic_and_agree_with_brute_force() {
    let mut scene = Scene::new();
    let water = Refractive::new(1.33)
        .unwrap()
        .with_absorption(Vec3::new(0.45, 0.07, 0.02))
        .unwrap();
    let pool = surfaces::height_field(
        16,
        16,
        Vec2::splat(-2.0),
        Vec2::splat(2.0),
        |x, y| 1.5 + 0.05 * (2.7 * x - 0.3).sin() * (1.9 * y).cos(),
        Material::Refractive(water),
    )
    .unwrap();
    scene.add_object(pool);
    let glass = Refractive::new(1.5)
        .unwrap()
        .with_transmittance(Vec3::new(0.9, 0.8, 0.95))
        .unwrap()
        .with_absorption(Vec3::new(0.2, 0.6, 1.1))
        .unwrap();
    scene.add_object(cuboid(
        Vec3::new(-0.8, -0.6, 0.2),
        Vec3::new(0.7, 0.9, 0.9),
        Material::Refractive(glass),
    ));
    scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-3.0),
            Vec2::splat(3.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    scene.add_light(
        DirectionalLight::new(Vec3::new(0.3, -0.2, -1.0), Vec3::new(900.0, 950.0, 1000.0)).unwrap(),
    );
    // Fresnel reflections followed, every one (splitting) and by the default roulette: the
    // paths split off, and the roulette's choices, are deterministic too.
    for (share, least_branches) in [(0.0, 10_000), (0.5, 300)] {
        agree_at_every_thread_count(&scene, share, least_branches);
    }
}

fn agree_at_every_thread_count(scene: &Scene, share: f32, least_branches: usize) {
    use caustics::trace::Acceleration;
    let options = TraceOptions::default()
        .photons(12_000)
        .seed(7)
        .reflections(2)
        .reflection_roulette(share);
    let at = |threads: usize, acceleration: Acceleration| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let options = options.acceleration(acceleration);
                let traced = trace_photons(scene, &options).unwrap();
                // Few cells: their corners part ways often here, and brute force traces every
                // ray of every subdivision.
                let beams =
                    trace_beams(scene, &options, &BeamOptions::default().cells(600)).unwrap();
                let beam_bits: Vec<u32> = beams
                    .beams
                    .iter()
                    .flat_map(|b| b.corners.into_iter().chain([b.power]))
                    .chain(beams.photons.iter().map(|p| p.power))
                    .flat_map(|v| v.to_array())
                    .map(f32::to_bits)
                    .collect();
                (
                    photon_bits(&traced.photons),
                    stats_bits(&traced.stats),
                    traced.stats,
                    beam_bits,
                )
            })
    };
    let reference = at(1, Acceleration::BruteForce);
    assert!(reference.0.len() > 8_000 * 11);
    assert!(reference.2.absorbed_power.min_element() > 0.0);
    assert!(reference.2.branches > least_branches, "{:?}", reference.2);
    for threads in [1, 2, 4] {
        for acceleration in [
            Acceleration::Auto,
            Acceleration::PerLight,
            Acceleration::Bvh,
        ] {
            assert!(
                at(threads, acceleration) == reference,
                "{threads} threads, {acceleration:?}, roulette {share}"
            );
        }
    }
}
