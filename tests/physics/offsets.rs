//! Rays leaving a surface start from a bound on their hit point's rounding, not from the scene's
//! size: glass resting on a receiver lights it, thin glass refracts at both faces under a huge
//! floor, and a closed jagged object lets no photon out after one crossing, under every
//! accelerator and for beams as for photons.

use caustics::scene::{DirectionalLight, Material, Object, Scene, surfaces};
use caustics::trace::{
    Acceleration, BeamOptions, ElementTest, TraceOptions, trace_beams, trace_photons,
};
use common::cuboid;
use glam::{Vec2, Vec3};

use crate::common;

const ACCELERATIONS: [Acceleration; 4] = [
    Acceleration::Auto,
    Acceleration::PerLight,
    Acceleration::Bvh,
    Acceleration::BruteForce,
];

/// A slab of two faces only, `z = top` facing up over the square `[-half, half]^2` and
/// `z = top - thickness` facing down, wider by twice the thickness on every side so that all
/// that enters the top leaves by the bottom: along the direction it came.
fn two_face_slab(half: f32, top: f32, thickness: f32, ior: f32) -> Object {
    let bottom = top - thickness;
    let wide = half + 2.0 * thickness;
    let positions = vec![
        Vec3::new(-half, -half, top),
        Vec3::new(half, -half, top),
        Vec3::new(half, half, top),
        Vec3::new(-half, half, top),
        Vec3::new(-wide, -wide, bottom),
        Vec3::new(wide, -wide, bottom),
        Vec3::new(wide, wide, bottom),
        Vec3::new(-wide, wide, bottom),
    ];
    let faces = vec![vec![0, 1, 2, 3], vec![4, 7, 6, 5]];
    Object::new(positions, faces, Material::refractive(ior).unwrap()).unwrap()
}

fn floor(half: f32) -> Object {
    surfaces::rectangle(
        Vec2::splat(-half),
        Vec2::splat(half),
        0.0,
        Material::receiver(),
    )
    .unwrap()
}

/// Transmittance of one interface at normal incidence from air into index `n` (or back).
fn normal_transmittance(n: f32) -> f64 {
    let r = f64::from((n - 1.0) / (n + 1.0));
    1.0 - r * r
}

#[test]
fn glass_resting_on_the_floor_lights_it() {
    let ior = 1.5;
    let expected = 1.0 * normal_transmittance(ior).powi(2);
    for lift in [0.0f32, 1e-6] {
        let mut scene = Scene::new();
        scene.add_object(cuboid(
            Vec3::new(0.0, 0.0, lift),
            Vec3::new(1.0, 1.0, lift + 1.0),
            Material::refractive(ior).unwrap(),
        ));
        scene.add_object(floor(2.0));
        scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::ONE).unwrap());
        for acceleration in ACCELERATIONS {
            for test in [ElementTest::Watertight, ElementTest::Paper] {
                // The transmitted light alone (the parts Fresnel reflects are not followed).
                let options = TraceOptions::default()
                    .photons(40_000)
                    .acceleration(acceleration)
                    .element_test(test)
                    .reflections(0);
                let (photons, stats) = trace_photons(&scene, &options).unwrap().into_parts();
                // Area 1 under irradiance 1: 1 W enters, (1 - R)^2 of it leaves the bottom.
                let stored = f64::from(stats.stored_power.x);
                assert!(
                    (stored - expected).abs() <= 1e-4 * expected,
                    "lift {lift} {acceleration:?} {test:?}: stored {stored} W, expected {expected} \
                     ({} photons, {} escaped)",
                    photons.len(),
                    stats.escaped
                );
                assert_eq!(stats.escaped, 0, "lift {lift} {acceleration:?} {test:?}");
                assert!(photons.iter().all(|p| p.position.z == 0.0));
            }
            let beams = trace_beams(
                &scene,
                &TraceOptions::default()
                    .acceleration(acceleration)
                    .reflections(0),
                &BeamOptions::default().cells(10_000),
            )
            .unwrap();
            let stored = f64::from(beams.stats.stored_power.x);
            assert!(
                (stored - expected).abs() <= 1e-4 * expected,
                "beams, lift {lift} {acceleration:?}: {stored} W of {expected}"
            );
        }
    }
}

/// Photons through a parallel-faced slab of `thickness` at height 1 under a floor `half_floor`
/// wide on a side, with an oblique light: each must leave along the light's direction.
///
/// The slab's bottom is wider than its top, so rays also meet the bottom's rim from above and
/// are bent (an open surface's artefact, not the case tested); bent by that second face only,
/// they land beyond `x = 1.5`, while whatever enters the top lands in `0.25 <= x <= 1.25`,
/// `|y| <= 0.5` (0.75 per unit of drop, plus the slab's shift), where a tunnelled photon (bent
/// once) lands too.
fn slab_keeps_direction(thickness: f32, half_floor: f32) {
    let light = Vec3::new(0.6, 0.0, -0.8);
    let through_top = |p: Vec3| p.x < 1.4 && p.y.abs() < 0.5;
    let mut scene = Scene::new();
    scene.add_object(two_face_slab(0.5, 1.0, thickness, 1.5));
    scene.add_object(floor(half_floor));
    scene.add_light(DirectionalLight::new(light, Vec3::ONE).unwrap());
    for acceleration in ACCELERATIONS {
        let options = TraceOptions::default()
            .photons(20_000)
            .fresnel(false)
            .acceleration(acceleration);
        let (photons, stats) = trace_photons(&scene, &options).unwrap().into_parts();
        let tested: Vec<_> = photons.iter().filter(|p| through_top(p.position)).collect();
        assert!(
            tested.len() > stats.emitted / 2,
            "{thickness} under {half_floor}: {} of {} through the top",
            tested.len(),
            stats.emitted
        );
        let worst = tested
            .iter()
            .map(|p| (p.direction - light).abs().max_element())
            .fold(0.0f32, f32::max);
        assert!(
            worst <= 1e-5,
            "{thickness} m slab under a {} m floor, {acceleration:?}: a photon left {worst} off \
             the light's direction",
            2.0 * half_floor
        );
        let beams = trace_beams(
            &scene,
            &TraceOptions::default()
                .fresnel(false)
                .acceleration(acceleration),
            &BeamOptions::default().cells(2_000),
        )
        .unwrap();
        let tested: Vec<_> = beams
            .beams
            .iter()
            .filter(|b| through_top(b.corners.iter().sum::<Vec3>() / 4.0))
            .collect();
        assert!(tested.len() > beams.cells / 2, "{} beams", tested.len());
        for b in tested {
            assert!((b.direction - light).abs().max_element() <= 1e-5, "{b:?}");
        }
    }
}

#[test]
fn a_tenth_of_a_millimetre_of_glass_under_a_400_m_floor_refracts_twice() {
    slab_keeps_direction(1e-4, 200.0);
}

#[test]
fn a_centimetre_of_glass_under_a_40_km_floor_refracts_twice() {
    slab_keeps_direction(1e-2, 20_000.0);
}

/// The light's rays start far out over a huge floor, where their parameters round by far more
/// than the slab's thickness: found again from just before the slab, its faces are met in order.
#[test]
fn a_tenth_of_a_millimetre_of_glass_under_a_40_km_floor_refracts_twice() {
    slab_keeps_direction(1e-4, 20_000.0);
}

/// A closed, jagged, flattened star-shaped mesh about `(0, 0, 0.5)`: a latitude-longitude sphere
/// whose vertices' radii vary at random, triangulated, so every face is planar and the mesh is
/// watertight.
fn jagged_lens(seed: u64) -> Object {
    let (rings, segments) = (24u32, 48u32);
    let radius = |i: u64| 0.2 + 0.3 * common::uniform(seed, i, 0);
    let mut positions = vec![Vec3::new(0.0, 0.0, 0.5 + 0.3 * radius(0))];
    for r in 1..rings {
        let theta = std::f32::consts::PI * r as f32 / rings as f32;
        for s in 0..segments {
            let phi = std::f32::consts::TAU * s as f32 / segments as f32;
            let k = radius(u64::from(1 + (r - 1) * segments + s));
            positions.push(Vec3::new(
                k * theta.sin() * phi.cos(),
                k * theta.sin() * phi.sin(),
                0.5 + 0.3 * k * theta.cos(),
            ));
        }
    }
    positions.push(Vec3::new(0.0, 0.0, 0.5 - 0.3 * radius(9_999)));
    let last = positions.len() as u32 - 1;
    let at = |r: u32, s: u32| 1 + (r - 1) * segments + s % segments;
    let mut faces = Vec::new();
    for s in 0..segments {
        faces.push(vec![0, at(1, s), at(1, s + 1)]);
        faces.push(vec![last, at(rings - 1, s + 1), at(rings - 1, s)]);
    }
    for r in 1..rings - 1 {
        for s in 0..segments {
            faces.push(vec![at(r, s), at(r + 1, s), at(r + 1, s + 1)]);
            faces.push(vec![at(r, s), at(r + 1, s + 1), at(r, s + 1)]);
        }
    }
    Object::new(positions, faces, Material::refractive(1.5).unwrap()).unwrap()
}

#[test]
fn a_closed_jagged_lens_lets_nothing_out_after_one_crossing_under_any_floor() {
    for half in [0.6f32, 5.0, 50.0] {
        for (seed, light) in [(1u64, Vec3::NEG_Z), (2, Vec3::new(0.3, -0.2, -1.0))] {
            let mut scene = Scene::new();
            scene.add_object(jagged_lens(seed));
            scene.add_object(floor(half));
            scene.add_light(DirectionalLight::new(light, Vec3::ONE).unwrap());
            for acceleration in ACCELERATIONS {
                // One specular event allowed: a photon stored after it left the closed lens
                // without meeting its surface again.
                // (Light Fresnel reflects off the lens is not followed: it would land after one
                // event without crossing anything.)
                let options = TraceOptions::default()
                    .photons(photons_under(acceleration, 16_384))
                    .max_depth(1)
                    .acceleration(acceleration)
                    .reflections(0);
                let (photons, stats) = trace_photons(&scene, &options).unwrap().into_parts();
                assert_eq!(
                    photons.len(),
                    0,
                    "floor {} m, seed {seed}, {acceleration:?}: {} photons out after one \
                     crossing",
                    2.0 * half,
                    photons.len()
                );
                assert!(stats.too_deep > stats.emitted / 4, "{stats:?}");
            }
        }
    }
}

/// Stored photons and power of `scene` under every accelerator (all must agree).
fn stored(scene: &Scene, photons: usize) -> (usize, f64, usize) {
    let mut out = None;
    for acceleration in ACCELERATIONS {
        let options = TraceOptions::default()
            .photons(photons)
            .acceleration(acceleration);
        let stats = trace_photons(scene, &options).unwrap().stats;
        let got = (
            stats.stored,
            f64::from(stats.stored_power.x),
            stats.too_deep,
        );
        assert!(
            out.is_none_or(|o| o == got),
            "{acceleration:?}: {got:?} against {out:?}"
        );
        out = Some(got);
    }
    out.unwrap()
}

#[test]
fn glass_resting_on_the_floor_does_not_depend_on_the_objects_order() {
    let glass = || cuboid(Vec3::ZERO, Vec3::ONE, Material::refractive(1.5).unwrap());
    let light = DirectionalLight::new(Vec3::new(0.3, 0.2, -1.0), Vec3::ONE).unwrap();
    let mut glass_first = Scene::new();
    glass_first.add_object(glass());
    glass_first.add_object(floor(3.0));
    glass_first.add_light(light);
    let mut floor_first = Scene::new();
    floor_first.add_object(floor(3.0));
    floor_first.add_object(glass());
    floor_first.add_light(light);
    // A photon inside the glass meets its bottom face before the floor it touches: it refracts
    // out or is totally reflected, whichever object was added first.
    assert_eq!(stored(&glass_first, 20_000), stored(&floor_first, 20_000));
}

#[test]
fn glass_stacked_on_glass_does_not_trap_photons_between_the_shared_faces() {
    let light = DirectionalLight::new(Vec3::new(0.1, 0.05, -1.0), Vec3::ONE).unwrap();
    let mut scene = Scene::new();
    let glass = Material::refractive(1.5).unwrap();
    scene.add_object(cuboid(Vec3::ZERO, Vec3::ONE, glass.clone()));
    scene.add_object(cuboid(
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(1.0, 1.0, 2.0),
        glass,
    ));
    scene.add_object(floor(3.0));
    scene.add_light(light);
    // A photon crossing from one cube into the other does not find the first cube's coincident
    // face again: none bounces between the two until the depth limit. (Which pair of indices
    // refracts it there is the nested media's question, not this test's.)
    let (stored, _, too_deep) = stored(&scene, 20_000);
    assert_eq!(too_deep, 0, "{too_deep} too deep, {stored} stored");
    assert!(stored > 15_000, "{stored} stored");
}

/// A closed biconvex lens: two faceted spherical caps of sagitta `sag` meeting at a sharp rim
/// of radius `rim` in the plane `z = centre`, triangulated (every face planar), wound outwards.
/// Near the rim the two faces are nearly coplanar and a ray between them travels a tiny distance.
fn biconvex_lens(rim: f32, sag: f32, centre: f32, ior: f32) -> Object {
    let (rings, segments) = (12u32, 40u32);
    let radius = (rim * rim + sag * sag) / (2.0 * sag);
    let mut positions = Vec::new();
    // Ring 0 is the apex, ring `rings` the rim, shared by both caps.
    let point = |r: u32, s: u32, up: bool| {
        let rho = rim * r as f32 / rings as f32;
        let phi = std::f32::consts::TAU * (s % segments) as f32 / segments as f32;
        let height = (radius * radius - rho * rho).max(0.0).sqrt() - (radius - sag);
        let z = if up { centre + height } else { centre - height };
        Vec3::new(rho * phi.cos(), rho * phi.sin(), z)
    };
    positions.push(point(0, 0, true));
    for r in 1..=rings {
        for s in 0..segments {
            positions.push(point(r, s, true));
        }
    }
    let bottom_apex = positions.len() as u32;
    positions.push(point(0, 0, false));
    for r in 1..rings {
        for s in 0..segments {
            positions.push(point(r, s, false));
        }
    }
    let top = |r: u32, s: u32| {
        if r == 0 {
            0
        } else {
            1 + (r - 1) * segments + s % segments
        }
    };
    let bottom = |r: u32, s: u32| match r {
        0 => bottom_apex,
        r if r == rings => top(rings, s),
        r => bottom_apex + 1 + (r - 1) * segments + s % segments,
    };
    let mut faces = Vec::new();
    for s in 0..segments {
        faces.push(vec![0, top(1, s), top(1, s + 1)]);
        faces.push(vec![bottom_apex, bottom(1, s + 1), bottom(1, s)]);
        for r in 1..rings {
            faces.push(vec![top(r, s), top(r + 1, s), top(r + 1, s + 1)]);
            faces.push(vec![top(r, s), top(r + 1, s + 1), top(r, s + 1)]);
            faces.push(vec![bottom(r, s), bottom(r + 1, s + 1), bottom(r + 1, s)]);
            faces.push(vec![bottom(r, s), bottom(r, s + 1), bottom(r + 1, s + 1)]);
        }
    }
    Object::new(positions, faces, Material::refractive(ior).unwrap()).unwrap()
}

/// Stored photons and photons too deep of a lens of `scale` (rim radius `0.5 scale`) over a
/// floor, under light along `light`, with at most `max_depth` events and no Fresnel reflection
/// followed.
fn lens_trace(
    scale: f32,
    ior: f32,
    half_floor: f32,
    light: Vec3,
    max_depth: u32,
    acceleration: Acceleration,
) -> caustics::trace::TraceStats {
    let mut scene = Scene::new();
    scene.add_object(biconvex_lens(0.5 * scale, 0.08 * scale, 0.5 * scale, ior));
    scene.add_object(floor(half_floor));
    scene.add_light(DirectionalLight::new(light, Vec3::ONE).unwrap());
    let options = TraceOptions::default()
        .photons(photons_under(acceleration, 10_000))
        .max_depth(max_depth)
        .acceleration(acceleration)
        .reflections(0);
    trace_photons(&scene, &options).unwrap().stats
}

/// The photons a lens test traces under `acceleration`: `photons`, but a quarter of them by
/// brute force, the oracle whose hits every other accelerator matches bit for bit
/// (`tests/physics/acceleration.rs`), which costs a test of every element per ray.
fn photons_under(acceleration: Acceleration, photons: usize) -> usize {
    if acceleration == Acceleration::BruteForce {
        photons / 4
    } else {
        photons
    }
}

const LIGHTS: [Vec3; 3] = [
    Vec3::NEG_Z,
    Vec3::new(0.3, -0.2, -1.0),
    Vec3::new(2.0, 0.5, -1.0),
];

/// The accelerators a lens test runs under `light`: every accelerator, but brute force (whose
/// hits every other one matches bit for bit, `tests/physics/acceleration.rs`) under the oblique light
/// alone, so the tests stay cheap.
fn lens_accelerations(light: Vec3) -> impl Iterator<Item = Acceleration> {
    ACCELERATIONS
        .into_iter()
        .filter(move |a| *a != Acceleration::BruteForce || light == LIGHTS[1])
}

#[test]
fn a_closed_biconvex_lens_lets_nothing_out_after_one_crossing() {
    for (scale, half) in [
        (1.0f32, 0.6f32),
        (1.0, 50.0),
        (1.0, 2_000.0),
        (100.0, 100.0),
    ] {
        for light in LIGHTS {
            for acceleration in lens_accelerations(light) {
                let stats = lens_trace(scale, 1.5, half * scale.max(1.0), light, 1, acceleration);
                assert_eq!(
                    stats.stored, 0,
                    "lens {scale}, floor {half}, light {light}, {acceleration:?}: {} photons \
                     out after one crossing ({stats:?})",
                    stats.stored
                );
                assert!(stats.too_deep > stats.emitted / 4, "{stats:?}");
            }
        }
    }
}

#[test]
fn a_closed_lens_of_index_one_is_crossed_exactly_twice() {
    for (scale, half) in [
        (1.0f32, 0.6f32),
        (1.0, 50.0),
        (1.0, 2_000.0),
        (100.0, 100.0),
    ] {
        for light in LIGHTS {
            for acceleration in lens_accelerations(light) {
                let half = half * scale.max(1.0);
                let one = lens_trace(scale, 1.0, half, light, 1, acceleration);
                let two = lens_trace(scale, 1.0, half, light, 2, acceleration);
                // Every photon that met the lens crossed it twice: none lands after one event,
                // none needs a third.
                assert_eq!(
                    one.stored, 0,
                    "{scale} {half} {light} {acceleration:?}: {one:?}"
                );
                assert_eq!(
                    two.too_deep, 0,
                    "{scale} {half} {light} {acceleration:?}: {two:?}"
                );
                // What met the lens once meets it once more and lands or leaves the floor.
                assert_eq!(
                    two.stored + (two.escaped - one.escaped),
                    one.too_deep,
                    "{two:?} {one:?}"
                );
            }
        }
    }
}
