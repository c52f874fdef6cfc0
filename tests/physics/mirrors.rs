//! Mirrors and metals: a gold mirror's reflected colour against its Fresnel reflectance, the
//! nephroid a cylindrical mirror ring throws under parallel light, beams against photons, and
//! the same bits at any thread count.

use caustics::scene::{Conductor, DirectionalLight, Material, Object, Scene, surfaces};
use caustics::trace::{
    Acceleration, BeamOptions, Normals, TraceOptions, trace_beams, trace_photons,
};
use glam::{Vec2, Vec3};

/// A flat mirror of `metal` at z = 1 over x, y in [-1, 1], facing up, and a receiver wall at
/// x = 3 facing -x, under a light at 45 degrees in the x-z plane.
fn mirror_and_wall(metal: Conductor) -> Scene {
    let mut scene = Scene::new();
    scene.add_object(
        surfaces::rectangle(Vec2::NEG_ONE, Vec2::ONE, 1.0, Material::Conductor(metal)).unwrap(),
    );
    // The wall: a quad in the plane x = 3, wound to face -x.
    let wall = Object::new(
        vec![
            Vec3::new(3.0, -3.0, 0.0),
            Vec3::new(3.0, -3.0, 8.0),
            Vec3::new(3.0, 3.0, 8.0),
            Vec3::new(3.0, 3.0, 0.0),
        ],
        vec![vec![0, 1, 2, 3]],
        Material::receiver(),
    )
    .unwrap();
    scene.add_object(wall);
    scene.add_light(DirectionalLight::new(Vec3::new(1.0, 0.0, -1.0), Vec3::splat(100.0)).unwrap());
    scene
}

#[test]
fn a_gold_mirror_reflects_each_channel_by_its_fresnel_reflectance() {
    let gold = Conductor::gold();
    let scene = mirror_and_wall(gold);
    let traced = trace_photons(&scene, &TraceOptions::default().photons(10_000)).unwrap();
    let stats = traced.stats;
    assert_eq!(stats.stored, stats.emitted, "{stats:?}");
    let cos = std::f32::consts::FRAC_1_SQRT_2;
    let expected = gold.reflectance(cos);
    let ratio = stats.stored_power / stats.emitted_power;
    assert!(
        (ratio - expected).abs().max_element() < 1e-5,
        "{ratio} against {expected}"
    );
    // Gold's colour: red over blue as its reflectances are.
    assert!(((ratio.x / ratio.z) / (expected.x / expected.z) - 1.0).abs() < 1e-5);
    assert!(ratio.x > ratio.y && ratio.y > ratio.z);
    // A perfect mirror keeps all the power, and beams carry what the photons do.
    let perfect = mirror_and_wall(Conductor::perfect());
    let options = TraceOptions::default().photons(4_000);
    let beam_options = BeamOptions::default().cells(4_000);
    let traced = trace_photons(&perfect, &options).unwrap().stats;
    assert!(
        (traced.stored_power / traced.emitted_power - 1.0)
            .abs()
            .max_element()
            < 1e-6
    );
    let beams = trace_beams(&scene, &options, &beam_options).unwrap();
    let photons = trace_photons(&scene, &options).unwrap().stats;
    // Beams lose a little flux on the rims of the lit area (cells whose corner rays graze the
    // mirror's edges), a known limit of the beam tracer.
    assert!(
        (beams.stats.stored_power / photons.stored_power - 1.0)
            .abs()
            .max_element()
            < 1e-3,
        "{} against {}",
        beams.stats.stored_power,
        photons.stored_power
    );
}

/// A cylinder of `segments` quads, radius `radius`, from z = 0 to `height`, open at both ends,
/// its vertex normals those of the smooth cylinder.
fn cylinder(segments: u32, radius: f32, height: f32, material: Material) -> Object {
    let mut positions = Vec::new();
    for k in 0..segments {
        let a = k as f32 / segments as f32 * std::f32::consts::TAU;
        let (s, c) = a.sin_cos();
        positions.push(Vec3::new(radius * c, radius * s, 0.0));
        positions.push(Vec3::new(radius * c, radius * s, height));
    }
    let faces: Vec<Vec<u32>> = (0..segments)
        .map(|k| {
            let (a, b) = (2 * k, 2 * ((k + 1) % segments));
            vec![a, b, b + 1, a + 1]
        })
        .collect();
    Object::new(positions, faces, material).unwrap()
}

#[test]
fn a_mirror_ring_throws_a_nephroid_with_its_cusp_at_half_the_radius() {
    let radius = 1.0;
    let mut scene = Scene::new();
    scene.add_object(cylinder(
        512,
        radius,
        2.0,
        Material::Conductor(Conductor::perfect()),
    ));
    scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-1.5),
            Vec2::splat(1.5),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    // Parallel light along +x, 60 degrees below the horizontal.
    let elevation = 60f32.to_radians();
    let d = Vec3::new(elevation.cos(), 0.0, -elevation.sin());
    scene.add_light(DirectionalLight::new(d, Vec3::splat(1.0)).unwrap());
    let options = TraceOptions::default()
        .photons(2_000_000)
        .normals(Normals::Interpolated)
        .max_depth(1);
    let traced = trace_photons(&scene, &options).unwrap();
    // Irradiance along the axis of symmetry, in texels of 1/64 of the radius (texel k centred
    // at k/64): the first reflection's caustic is the nephroid, brightest at its cusp, half the
    // radius from the centre on the side the light goes to.
    let texel = radius / 64.0;
    let bins = 64;
    let mut along = vec![0.0f64; bins];
    for p in &traced.photons {
        let (x, y) = (p.position.x, p.position.y);
        let k = (x / texel + 0.5).floor();
        if y.abs() < 0.5 * texel && (0.0..bins as f32).contains(&k) {
            along[k as usize] += f64::from(p.power.x);
        }
    }
    let brightest = (0..bins)
        .max_by(|&a, &b| along[a].total_cmp(&along[b]))
        .unwrap();
    let cusp = (0.5 * radius / texel).round() as usize;
    assert!(
        brightest.abs_diff(cusp) <= 1,
        "the brightest texel is {brightest}, the cusp's {cusp}: {:?}",
        &along[24..40]
    );
    // Nearer the centre only rays that crossed the axis past the cusp reach the texels' row.
    assert!(along[cusp * 6 / 10] < 0.25 * along[brightest], "{along:?}");
}

#[test]
fn mirrors_give_the_same_bits_at_any_thread_count_and_accelerator() {
    let mut scene = Scene::new();
    scene.add_object(cylinder(
        48,
        1.0,
        1.0,
        Material::Conductor(Conductor::copper()),
    ));
    scene.add_object(
        surfaces::height_field(
            8,
            8,
            Vec2::splat(-0.8),
            Vec2::splat(0.8),
            |x, y| 0.5 + 0.05 * (3.0 * x).sin() * y.cos(),
            Material::refractive(1.33).unwrap(),
        )
        .unwrap(),
    );
    scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-3.0),
            Vec2::splat(3.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    scene.add_light(DirectionalLight::new(Vec3::new(0.5, 0.2, -1.0), Vec3::ONE).unwrap());
    let run = |threads: usize, acceleration: Acceleration| {
        let options = TraceOptions::default()
            .photons(20_000)
            .acceleration(acceleration);
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                (
                    trace_photons(&scene, &options).unwrap(),
                    trace_beams(&scene, &options, &BeamOptions::default().cells(3_000)).unwrap(),
                )
            })
    };
    let reference = run(1, Acceleration::BruteForce);
    assert!(reference.0.photons.len() > 1000);
    for (threads, acceleration) in [
        (2, Acceleration::BruteForce),
        (1, Acceleration::Auto),
        (4, Acceleration::PerLight),
        (2, Acceleration::Bvh),
    ] {
        assert_eq!(
            reference,
            run(threads, acceleration),
            "{threads} threads, {acceleration:?}"
        );
    }
}

#[test]
fn a_receiving_metal_keeps_what_it_does_not_reflect_and_reflects_the_rest() {
    use caustics::bake::{BakeOptions, bake_texture};
    use caustics::photon_map::PhotonMap;
    use caustics::scene::Receiver;
    // Glass sheet at z = 1 over a gold plate that also receives, light straight down: the
    // plate receives T (1 - R) of the light, R from inside the glass (index 1.5).
    let gold = Conductor::gold();
    let mut scene = Scene::new();
    scene.add_object(
        surfaces::rectangle(
            Vec2::NEG_ONE,
            Vec2::ONE,
            1.0,
            Material::refractive(1.5).unwrap(),
        )
        .unwrap(),
    );
    let plate = scene.add_object(
        surfaces::rectangle(
            Vec2::NEG_ONE,
            Vec2::ONE,
            0.0,
            Material::ReceivingConductor(gold, Receiver::new()),
        )
        .unwrap(),
    );
    scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(100.0)).unwrap());
    // Every reflection split, so each ray's two are followed.
    let options = TraceOptions::default()
        .photons(10_000)
        .reflection_roulette(0.0);
    let traced = trace_photons(&scene, &options).unwrap();
    // The glass's Fresnel transmittance at normal incidence: 1 - ((1.5 - 1) / (1.5 + 1))^2.
    let t = 0.96;
    let r = gold.reflectance_from(1.0, 1.5);
    let expected = (Vec3::ONE - r) * t;
    let on_plate: Vec3 = traced
        .photons
        .iter()
        .filter(|p| p.object == plate)
        .map(|p| p.power)
        .sum();
    let ratio = on_plate / traced.stats.emitted_power;
    assert!(
        (ratio - expected).abs().max_element() < 1e-4,
        "{ratio} against {expected}"
    );
    // Two paths split off each ray: the glass's reflection at its top, the plate's reflection
    // back up through the glass.
    assert_eq!(traced.stats.branches, 2 * traced.stats.emitted);
    let stats = traced.stats;
    let accounted = stats.accounted_power() / stats.emitted_power;
    assert!((accounted - 1.0).abs().max_element() < 1e-4, "{stats:?}");
    // Its texture bakes as a receiver's: the same photons on a plain receiver, carrying `T`
    // rather than `T (1 - R)`, bake the same texture over `1 - R`.
    let map = PhotonMap::build(traced.photons).unwrap();
    let bake = BakeOptions::default().resolution(8, 8);
    let texture = bake_texture(&scene, plate, &map, &bake).unwrap();
    let mut plain = Scene::new();
    plain.add_object(scene.objects()[0].clone());
    let floor = plain.add_object(
        surfaces::rectangle(Vec2::NEG_ONE, Vec2::ONE, 0.0, Material::receiver()).unwrap(),
    );
    plain.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(100.0)).unwrap());
    let photons = trace_photons(&plain, &TraceOptions::default().photons(10_000))
        .unwrap()
        .photons;
    let reference =
        bake_texture(&plain, floor, &PhotonMap::build(photons).unwrap(), &bake).unwrap();
    for (x, y) in [(4, 4), (1, 6), (7, 0)] {
        let ratio = texture.texel(x, y) / reference.texel(x, y);
        assert!(
            (ratio - (Vec3::ONE - r)).abs().max_element() < 1e-4,
            "texel ({x}, {y}): {ratio} against {}",
            Vec3::ONE - r
        );
    }
    // Beams land the same power on the plate.
    let beams = trace_beams(
        &scene,
        &TraceOptions::default(),
        &BeamOptions::default().cells(4_000),
    )
    .unwrap();
    let landed: Vec3 = beams
        .beams
        .iter()
        .filter(|b| b.object == plate)
        .map(|b| b.power)
        .sum();
    assert!(
        ((landed / beams.stats.emitted_power) - expected)
            .abs()
            .max_element()
            < 1e-4
    );
}

/// The six faces of the cube `[-1, 1]^3`, each a perfect mirror wound inwards: as one object, or
/// as six.
fn mirror_box(one_object: bool) -> Vec<Object> {
    let p = |i: u32| {
        Vec3::new(
            if i & 1 != 0 { 1.0 } else { -1.0 },
            if i & 2 != 0 { 1.0 } else { -1.0 },
            if i & 4 != 0 { 1.0 } else { -1.0 },
        )
    };
    // Outward windings reversed: every face's normal points into the box.
    let faces: [[u32; 4]; 6] = [
        [1, 3, 2, 0],
        [6, 7, 5, 4],
        [4, 5, 1, 0],
        [3, 7, 6, 2],
        [2, 6, 4, 0],
        [5, 7, 3, 1],
    ];
    let mirror = || Material::Conductor(Conductor::perfect());
    if one_object {
        let positions: Vec<Vec3> = (0..8).map(p).collect();
        let faces: Vec<Vec<u32>> = faces.iter().map(|f| f.to_vec()).collect();
        vec![Object::new(positions, faces, mirror()).unwrap()]
    } else {
        faces
            .iter()
            .map(|f| {
                Object::new(
                    f.iter().map(|&i| p(i)).collect::<Vec<Vec3>>(),
                    vec![vec![0, 1, 2, 3]],
                    mirror(),
                )
                .unwrap()
            })
            .collect()
    }
}

#[test]
fn a_closed_box_of_mirrors_lets_no_photon_out() {
    for one_object in [true, false] {
        for position in [Vec3::ZERO, Vec3::new(0.3, -0.55, 0.71)] {
            let mut scene = Scene::new();
            for object in mirror_box(one_object) {
                scene.add_object(object);
            }
            scene.add_light(caustics::scene::PointLight::new(position, Vec3::ONE).unwrap());
            for acceleration in [
                Acceleration::Auto,
                Acceleration::Bvh,
                Acceleration::BruteForce,
            ] {
                let options = TraceOptions::default()
                    .photons(2_000)
                    .max_depth(TraceOptions::MAX_DEPTH)
                    .acceleration(acceleration);
                let stats = trace_photons(&scene, &options).unwrap().stats;
                // Every photon reflects until the depth bound, with all its power.
                assert!(stats.emitted > 1_000, "{stats:?}");
                assert_eq!(
                    (stats.escaped, stats.too_deep),
                    (0, stats.emitted),
                    "one object {one_object}, light at {position}, {acceleration:?}: {stats:?}"
                );
                let ratio = stats.too_deep_power / stats.emitted_power;
                assert!((ratio - Vec3::ONE).abs().max_element() < 1e-5, "{stats:?}");
            }
        }
    }
}
