//! Beams and the estimators that deposit flux into the texture: exact against analytic answers,
//! energy conserved, deterministic at any thread count, bad input refused.

use std::sync::Arc;

use caustics::bake::{BakeOptions, Estimator, bake_texture};
use caustics::photon_map::PhotonMap;
use caustics::scene::{
    DirectionalLight, ExtentsMapping, Material, ObjectId, Scene, SurfaceMapping, SurfacePoint,
    surfaces,
};
use caustics::trace::{
    Beam, BeamOptions, BeamStart, Normals, TraceOptions, trace_beams, trace_photons,
};
use caustics::{Error, Rgb};

use crate::common;
use glam::{DVec2, Vec2, Vec3};

const E: f32 = 1000.0;
const IOR: f32 = 1.33;

/// A flat interface at z = 1 over the floor [-1, 1]^2 at z = 0, light `d`.
fn flat(d: Vec3) -> (Scene, ObjectId, ObjectId) {
    let mut scene = Scene::new();
    let water = scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-1.0),
            Vec2::splat(1.0),
            1.0,
            Material::refractive(IOR).unwrap(),
        )
        .unwrap(),
    );
    let floor = scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-1.0),
            Vec2::splat(1.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    scene.add_light(DirectionalLight::new(d, Vec3::splat(E)).unwrap());
    (scene, water, floor)
}

/// A faceted height field of 16 x 16 quads at about z = 1 over the floor [-1.2, 1.2]^2.
fn faceted() -> (Scene, ObjectId, ObjectId) {
    let mut scene = Scene::new();
    let water = scene.add_object(
        surfaces::height_field(
            16,
            16,
            Vec2::splat(-1.0),
            Vec2::splat(1.0),
            |x, y| 1.0 + 0.05 * (3.1 * x + 0.4).sin() + 0.04 * (2.3 * y - 1.1 * x).cos(),
            Material::refractive(IOR).unwrap(),
        )
        .unwrap(),
    );
    let floor = scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-1.2),
            Vec2::splat(1.2),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    scene.add_light(DirectionalLight::new(Vec3::new(0.1, 0.05, -1.0), Vec3::splat(E)).unwrap());
    (scene, water, floor)
}

/// The exact radiance per texel of `floor` (white Lambertian, z = 0) lit through the flat elements
/// of `water`: each element's refracted beam projected onto the floor, clipped by every texel.
fn exact(scene: &Scene, water: ObjectId, floor: ObjectId, d: Vec3, n: usize) -> Vec<f64> {
    let d = d.normalize();
    let object = scene.object(water).unwrap();
    let b = scene.object(floor).unwrap().bounds();
    let (lo, hi) = (b.min.truncate().as_dvec2(), b.max.truncate().as_dvec2());
    let size = hi - lo;
    let texel_area = size.x * size.y / (n * n) as f64;
    let mut flux = vec![0.0; n * n];
    for (i, element) in object.elements().iter().enumerate() {
        let normal = element.normal().as_dvec3();
        let Some((t, cos_incident, transmittance)) =
            common::refracted(d.as_dvec3(), normal, 1.0, f64::from(IOR))
        else {
            continue;
        };
        let power = f64::from(E) * cos_incident * f64::from(element.area()) * transmittance;
        let poly: Vec<DVec2> = object
            .element_vertices(i)
            .iter()
            .map(|&v| {
                let p = object.positions()[v as usize].as_dvec3();
                let q = p + t * (-p.z / t.z);
                DVec2::new(
                    (q.x - lo.x) / size.x * n as f64,
                    (hi.y - q.y) / size.y * n as f64,
                )
            })
            .collect();
        let area = signed_area(&poly).abs();
        for row in 0..n {
            for col in 0..n {
                let a = clipped_area(&poly, col as f64, row as f64);
                if a > 0.0 {
                    flux[row * n + col] += power * a / area;
                }
            }
        }
    }
    flux.iter()
        .map(|f| f / texel_area / std::f64::consts::PI)
        .collect()
}

fn signed_area(p: &[DVec2]) -> f64 {
    (0..p.len())
        .map(|i| p[i].perp_dot(p[(i + 1) % p.len()]))
        .sum::<f64>()
        * 0.5
}

/// The area of `poly` inside the unit square at `(x, y)`, by clipping against its four sides.
fn clipped_area(poly: &[DVec2], x: f64, y: f64) -> f64 {
    let mut p = poly.to_vec();
    for (axis, at, above) in [
        (0, x, true),
        (0, x + 1.0, false),
        (1, y, true),
        (1, y + 1.0, false),
    ] {
        let inside = |q: DVec2| if above { q[axis] >= at } else { q[axis] <= at };
        let input = std::mem::take(&mut p);
        for i in 0..input.len() {
            let (a, b) = (input[i], input[(i + 1) % input.len()]);
            if inside(a) {
                p.push(a);
            }
            if inside(a) != inside(b) {
                let t = (at - a[axis]) / (b[axis] - a[axis]);
                p.push(a + (b - a) * t);
            }
        }
        if p.is_empty() {
            return 0.0;
        }
    }
    signed_area(&p).abs()
}

fn radiance(texture: &caustics::bake::CausticTexture) -> Vec<f64> {
    texture
        .image()
        .pixels()
        .map(|p| f64::from(p.0[0]))
        .collect()
}

/// The texture's integral (radiance x pi x texel area) over a square floor of side `side`.
fn integral(texture: &caustics::bake::CausticTexture, side: f64) -> f64 {
    let n = f64::from(texture.width() * texture.height());
    radiance(texture).iter().sum::<f64>() * std::f64::consts::PI * side * side / n
}

#[test]
fn beams_through_a_flat_interface_are_exact() {
    for d in [Vec3::NEG_Z, Vec3::new(0.5, 0.2, -1.0)] {
        let (scene, water, floor) = flat(d);
        let traced = trace_beams(
            &scene,
            &TraceOptions::default(),
            &BeamOptions::default().cells(4_000),
        )
        .unwrap();
        assert!(traced.beams.len() > 3_000, "{}", traced.beams.len());
        let landed = f64::from(traced.stats.stored_power.x);
        let map = PhotonMap::build_beams(traced).unwrap();
        let options = BakeOptions::default()
            .resolution(64, 64)
            .estimator(Estimator::Beams);
        let texture = bake_texture(&scene, floor, &map, &options).unwrap();
        let exact = exact(&scene, water, floor, d, 64);
        let rms = common::relative_rms(&radiance(&texture), &exact);
        // The error is at the border of the lit area, resolved by subdivision down to 1/128 of
        // a cell and photons past that.
        assert!(rms < 0.01, "light {d}: relative RMS {rms}");
        // Fully lit texels away from the floor's border match the analytic irradiance
        // E cos(i) T / pi.
        let got = radiance(&texture);
        let inner = |i: usize| (2..62).contains(&(i % 64)) && (2..62).contains(&(i / 64));
        let worst = (0..64 * 64)
            .filter(|&i| inner(i) && (exact[i] - exact[32 * 64 + 32]).abs() < 1e-9 * exact[i])
            .map(|i| (got[i] / exact[i] - 1.0).abs())
            .fold(0.0, f64::max);
        assert!(
            worst < 1e-3,
            "light {d}: worst interior texel off by {worst}"
        );
        let energy = integral(&texture, 2.0) / landed;
        assert!((energy - 1.0).abs() < 1e-4, "light {d}: energy {energy}");
    }
}

#[test]
fn beams_through_facets_match_the_projected_answer() {
    let (scene, water, floor) = faceted();
    let d = Vec3::new(0.1, 0.05, -1.0);
    let exact = exact(&scene, water, floor, d, 96);
    let bake = |beams: BeamOptions| {
        let traced = trace_beams(&scene, &TraceOptions::default(), &beams).unwrap();
        let landed = f64::from(traced.stats.stored_power.x);
        let map = PhotonMap::build_beams(traced).unwrap();
        let options = BakeOptions::default()
            .resolution(96, 96)
            .estimator(Estimator::Beams);
        let texture = bake_texture(&scene, floor, &map, &options).unwrap();
        let rms = common::relative_rms(&radiance(&texture), &exact);
        let energy = integral(&texture, 2.4) / landed;
        (rms, energy)
    };
    // Started from the elements, the beams are the facets' own: exact up to rounding at any
    // cell count.
    for cells in [100, 2_000, 20_000, 200_000] {
        let (rms, energy) = bake(BeamOptions::default().cells(cells));
        println!(
            "elements, {cells} cells: relative RMS {:.5}%, energy {energy:.6}",
            rms * 100.0
        );
        assert!((energy - 1.0).abs() < 1e-5, "energy {energy}");
        assert!(rms < 1e-4, "{cells} cells: relative RMS {rms}");
    }
    // Started from the cells, they converge to it.
    let mut last = f64::INFINITY;
    for cells in [2_000, 20_000, 200_000] {
        let (rms, energy) = bake(BeamOptions::default().cells(cells).start(BeamStart::Cells));
        println!(
            "cells, {cells} cells: relative RMS {:.3}%, energy {energy:.6}",
            rms * 100.0
        );
        assert!((energy - 1.0).abs() < 1e-4, "energy {energy}");
        assert!(
            rms < last,
            "{cells} cells: {rms} does not fall below {last}"
        );
        last = rms;
    }
    assert!(last < 0.01, "relative RMS {last} at 200,000 cells");
}

#[test]
fn footprint_conserves_energy_and_counts_photons() {
    let (scene, _, floor) = faceted();
    let (photons, stats) = trace_photons(&scene, &TraceOptions::default().photons(50_000))
        .unwrap()
        .into_parts();
    let map = PhotonMap::build(photons.clone()).unwrap();
    for blur in [0.0, 0.5, 1.0, 3.0] {
        let options = BakeOptions::default()
            .resolution(48, 48)
            .estimator(Estimator::Footprint)
            .footprint_blur(blur);
        let texture = bake_texture(&scene, floor, &map, &options).unwrap();
        let energy = integral(&texture, 2.4) / f64::from(stats.stored_power.x);
        assert!((energy - 1.0).abs() < 1e-5, "blur {blur}: energy {energy}");
    }
    // No blur: each texel is the power landed in it over its area, over pi.
    let options = BakeOptions::default()
        .resolution(48, 48)
        .estimator(Estimator::Footprint)
        .footprint_blur(0.0);
    let texture = bake_texture(&scene, floor, &map, &options).unwrap();
    let mut counted = vec![0.0f64; 48 * 48];
    for p in &photons {
        let col = (((p.position.x + 1.2) / 2.4 * 48.0).floor() as usize).min(47);
        let row = (((1.2 - p.position.y) / 2.4 * 48.0).floor() as usize).min(47);
        counted[row * 48 + col] += f64::from(p.power.x);
    }
    // Equal but for photons within rounding of a texel's edge, which may fall either side.
    let texel_area = (2.4f64 / 48.0).powi(2);
    let one = f64::from(photons[0].power.x) / texel_area / std::f64::consts::PI;
    let mut moved = 0;
    for (got, power) in radiance(&texture).iter().zip(&counted) {
        let want = power / texel_area / std::f64::consts::PI;
        if (got - want).abs() > 1e-4 * want.max(1.0) {
            moved += 1;
            assert!((got - want).abs() <= 2.01 * one, "{got} vs {want}");
        }
    }
    assert!(moved < 48 * 48 / 20, "{moved} texels differ");
}

#[test]
fn beams_and_their_bake_are_the_same_bits_at_any_thread_count() {
    let (scene, _, floor) = faceted();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let options = TraceOptions::default().normals(Normals::Interpolated);
                let beam_options = BeamOptions::default().cells(30_000);
                let traced = trace_beams(&scene, &options, &beam_options).unwrap();
                let beams = traced.beams.clone();
                let map = PhotonMap::build_beams(traced).unwrap();
                let mut textures = Vec::new();
                for e in [Estimator::Beams, Estimator::Footprint] {
                    let options = BakeOptions::default().resolution(64, 64).estimator(e);
                    let t = bake_texture(&scene, floor, &map, &options).unwrap();
                    textures.push(
                        t.image()
                            .as_raw()
                            .iter()
                            .map(|v| v.to_bits())
                            .collect::<Vec<_>>(),
                    );
                }
                (beams, textures)
            })
    };
    let one = run(1);
    for threads in [2, 3] {
        let other = run(threads);
        assert_eq!(one.0, other.0, "beams differ at {threads} threads");
        assert_eq!(one.1, other.1, "textures differ at {threads} threads");
    }
}

#[test]
fn smooth_normals_converge() {
    let (scene, _, floor) = faceted();
    let bake = |cells: usize| {
        let options = TraceOptions::default().normals(Normals::Interpolated);
        let beam_options = BeamOptions::default().cells(cells);
        let map =
            PhotonMap::build_beams(trace_beams(&scene, &options, &beam_options).unwrap()).unwrap();
        let options = BakeOptions::default()
            .resolution(64, 64)
            .estimator(Estimator::Beams);
        radiance(&bake_texture(&scene, floor, &map, &options).unwrap())
    };
    let reference = bake(400_000);
    let coarse = common::relative_rms(&bake(10_000), &reference);
    let fine = common::relative_rms(&bake(100_000), &reference);
    println!(
        "interpolated normals: 10,000 cells {:.3}%, 100,000 cells {:.3}%",
        coarse * 100.0,
        fine * 100.0
    );
    assert!(fine < coarse && fine < 0.02, "{coarse} -> {fine}");
}

/// A mapping with no inverse.
#[derive(Debug)]
struct Forward;

impl SurfaceMapping for Forward {
    fn surface_point(&self, uv: Vec2) -> Option<SurfacePoint> {
        Some(SurfacePoint::new(Vec3::new(uv.x, uv.y, 0.0), Vec3::Z, 0))
    }
}

#[test]
fn bad_input_is_refused() {
    let (scene, _, floor) = flat(Vec3::NEG_Z);
    let too_deep = trace_beams(
        &scene,
        &TraceOptions::default(),
        &BeamOptions::default().subdivisions(9),
    );
    assert!(matches!(
        too_deep,
        Err(Error::InvalidOption {
            name: "subdivisions",
            ..
        })
    ));
    let no_cells = trace_beams(
        &scene,
        &TraceOptions::default(),
        &BeamOptions::default().cells(0),
    );
    assert!(matches!(
        no_cells,
        Err(Error::InvalidOption { name: "cells", .. })
    ));
    let blur = bake_texture(
        &scene,
        floor,
        &PhotonMap::default(),
        &BakeOptions::default()
            .estimator(Estimator::Footprint)
            .footprint_blur(3.5),
    );
    assert!(matches!(
        blur,
        Err(Error::InvalidOption {
            name: "footprint_blur",
            ..
        })
    ));
    let good = Beam {
        object: floor,
        element: 0,
        corners: [Vec3::ZERO, Vec3::X, Vec3::ONE, Vec3::Y],
        power: Rgb::ONE,
        direction: Vec3::NEG_Z,
        spread: [Vec3::ZERO; 2],
    };
    for (beam, index) in [
        (
            Beam {
                spread: [Vec3::X, Vec3::INFINITY],
                ..good
            },
            1,
        ),
        (
            Beam {
                corners: [Vec3::NAN; 4],
                ..good
            },
            1,
        ),
        (
            Beam {
                power: Vec3::splat(-1.0),
                ..good
            },
            1,
        ),
        (
            Beam {
                direction: Vec3::ZERO,
                ..good
            },
            1,
        ),
    ] {
        let map = PhotonMap::default().with_beams(vec![good, beam]);
        assert!(matches!(map, Err(Error::InvalidBeam { index: i, .. }) if i == index));
    }
    // A receiver whose mapping has no inverse cannot take deposits.
    let mut scene = Scene::new();
    let floor = scene.add_object(
        surfaces::rectangle(Vec2::ZERO, Vec2::ONE, 0.0, Material::receiver())
            .unwrap()
            .with_mapping(Arc::new(Forward)),
    );
    for estimator in [Estimator::Beams, Estimator::Footprint] {
        let r = bake_texture(
            &scene,
            floor,
            &PhotonMap::default(),
            &BakeOptions::default().estimator(estimator),
        );
        assert!(
            matches!(r, Err(Error::NoInverseMapping { object: 0, .. })),
            "{r:?}"
        );
    }
    // The energy correction needs a diffuse BRDF.
    let mut scene = Scene::new();
    let receiver = caustics::scene::Receiver::new().with_brdf(caustics::brdf::PaperCosine);
    let floor = scene.add_object(
        surfaces::rectangle(Vec2::ZERO, Vec2::ONE, 0.0, Material::Receiver(receiver)).unwrap(),
    );
    let r = bake_texture(
        &scene,
        floor,
        &PhotonMap::default(),
        &BakeOptions::default().conserve_energy(true),
    );
    assert!(
        matches!(
            r,
            Err(Error::InvalidOption {
                name: "conserve_energy",
                ..
            })
        ),
        "{r:?}"
    );
    // An empty map bakes black.
    let (scene, _, floor) = flat(Vec3::NEG_Z);
    let t = bake_texture(
        &scene,
        floor,
        &PhotonMap::default(),
        &BakeOptions::default().estimator(Estimator::Beams),
    )
    .unwrap();
    assert_eq!(t.mean(), Rgb::ZERO);
}

#[test]
fn conserve_energy_makes_a_knn_texture_integrate_to_the_landed_power() {
    let (scene, _, floor) = faceted();
    let (photons, stats) = trace_photons(&scene, &TraceOptions::default().photons(60_000))
        .unwrap()
        .into_parts();
    let map = PhotonMap::build(photons).unwrap();
    for estimator in [
        Estimator::Paper,
        Estimator::BoundaryCorrected,
        Estimator::Auto,
    ] {
        let options = BakeOptions::default()
            .resolution(48, 48)
            .estimator(estimator);
        let plain = bake_texture(&scene, floor, &map, &options.conserve_energy(false)).unwrap();
        let kept = bake_texture(&scene, floor, &map, &options.conserve_energy(true)).unwrap();
        // The default on photons keeps the energy by default.
        let default = bake_texture(&scene, floor, &map, &options).unwrap();
        let by_default = integral(&default, 2.4) / f64::from(stats.stored_power.x);
        assert_eq!(
            (by_default - 1.0).abs() < 1e-4,
            estimator == Estimator::Auto,
            "{estimator:?}: {by_default}"
        );
        let before = integral(&plain, 2.4) / f64::from(stats.stored_power.x);
        let after = integral(&kept, 2.4) / f64::from(stats.stored_power.x);
        assert!((before - 1.0).abs() > 1e-3, "{estimator:?}: {before}");
        assert!((after - 1.0).abs() < 1e-4, "{estimator:?}: {after}");
    }
}

#[test]
fn the_default_bakes_beams_where_the_map_has_them_and_k_nn_otherwise() {
    let (scene, _, floor) = faceted();
    let options = TraceOptions::default().photons(20_000);
    let beam_options = BeamOptions::default().cells(20_000);
    let photons = PhotonMap::build(
        caustics::trace::trace_photons(&scene, &options)
            .unwrap()
            .photons,
    )
    .unwrap();
    let beams =
        PhotonMap::build_beams(trace_beams(&scene, &options, &beam_options).unwrap()).unwrap();
    let bits = |map: &PhotonMap, e: Option<Estimator>| {
        let mut o = BakeOptions::default().resolution(40, 40);
        if let Some(e) = e {
            o = o.estimator(e);
        }
        let t = bake_texture(&scene, floor, map, &o).unwrap();
        t.image()
            .as_raw()
            .iter()
            .map(|v| v.to_bits())
            .collect::<Vec<_>>()
    };
    assert_eq!(
        BakeOptions::default(),
        BakeOptions::default().estimator(Estimator::Auto)
    );
    // On photons, the k nearest: not the deposit of `Footprint` that beams fall back to.
    assert_eq!(bits(&photons, None), bits(&photons, Some(Estimator::Auto)));
    assert_ne!(
        bits(&photons, None),
        bits(&photons, Some(Estimator::Footprint))
    );
    assert_eq!(bits(&beams, None), bits(&beams, Some(Estimator::Beams)));
}

mod hostile {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 48,
            rng_seed: proptest::test_runner::RngSeed::Fixed(0xbea5),
            ..ProptestConfig::default()
        })]

        /// Random wavy or jagged surfaces, glass or water, any light direction from above, any
        /// subdivision limit: beams are valid, never carry more power than was emitted, and bake
        /// to a finite texture that holds their power.
        #[test]
        fn random_surfaces_give_valid_beams(
            n in 2u32..24,
            amplitude in 0.0f32..0.6,
            frequency in 0.5f32..12.0,
            ior in 1.0f32..2.6,
            dx in -1.5f32..1.5,
            dy in -1.5f32..1.5,
            levels in 0u32..5,
            cells in 10usize..6_000,
            smooth in any::<bool>(),
        ) {
            let mut scene = Scene::new();
            let water = surfaces::height_field(
                n,
                n,
                Vec2::splat(-1.0),
                Vec2::splat(1.0),
                |x, y| 1.0 + amplitude * (frequency * x).sin() * (0.7 * frequency * y + 0.3).cos(),
                Material::refractive(ior).unwrap(),
            );
            let Ok(water) = water else { return Ok(()); };
            scene.add_object(water);
            let floor = scene.add_object(
                surfaces::rectangle(Vec2::splat(-2.0), Vec2::splat(2.0), -1.0, Material::receiver())
                    .unwrap(),
            );
            scene.add_light(DirectionalLight::new(Vec3::new(dx, dy, -1.0), Vec3::splat(E)).unwrap());
            let normals = if smooth { Normals::Interpolated } else { Normals::Flat };
            let options = TraceOptions::default()
                .normals(normals);
            let beam_options = BeamOptions::default().cells(cells).subdivisions(levels);
            let traced = trace_beams(&scene, &options, &beam_options).unwrap();
            for b in &traced.beams {
                prop_assert!(b.corners.iter().all(|c| c.is_finite()), "{b:?}");
                prop_assert!(b.power.is_finite() && b.power.min_element() >= 0.0, "{b:?}");
            }
            prop_assert!(
                traced.stats.stored_power.x <= traced.stats.emitted_power.x * (1.0 + 1e-5),
                "stored {} of {} emitted", traced.stats.stored_power.x, traced.stats.emitted_power.x
            );
            let landed = f64::from(traced.stats.stored_power.x);
            let map = PhotonMap::build_beams(traced).unwrap();
            let texture = bake_texture(
                &scene,
                floor,
                &map,
                &BakeOptions::default().resolution(32, 32).estimator(Estimator::Beams),
            )
            .unwrap();
            prop_assert!(texture.image().as_raw().iter().all(|v| v.is_finite() && *v >= 0.0));
            let held = integral(&texture, 4.0);
            prop_assert!((held - landed).abs() <= 1e-4 * landed.max(1e-6), "{held} of {landed}");
        }
    }
}

/// Beams run the same path loop as photons, through the same structures: every accelerator
/// gives brute force's beams and photons, bit for bit, with flat and interpolated normals,
/// including a light's own first-hit grid and second-hit shortcut (`PerLight`).
#[test]
fn beams_are_the_same_with_every_accelerator() {
    use caustics::trace::Acceleration;
    let (scene, _, _) = faceted();
    for normals in [Normals::Flat, Normals::Interpolated] {
        let options = TraceOptions::default().normals(normals);
        let beam_options = BeamOptions::default().cells(3_000);
        let reference = trace_beams(
            &scene,
            &options.acceleration(Acceleration::BruteForce),
            &beam_options,
        )
        .unwrap();
        assert!(!reference.beams.is_empty());
        for acceleration in [
            Acceleration::Auto,
            Acceleration::PerLight,
            Acceleration::Bvh,
        ] {
            let beams =
                trace_beams(&scene, &options.acceleration(acceleration), &beam_options).unwrap();
            assert!(beams == reference, "{normals:?} {acceleration:?}");
        }
    }
}

/// The extents mapping, broken one way.
#[derive(Clone, Copy, Debug)]
enum Breakage {
    /// Texture coordinates that are not finite.
    NanCoordinates,
    /// Areas that are infinite.
    InfiniteArea,
    /// Normals of length 1e-37 (found by the `mapping` fuzz target: a bake keeping the energy returned
    /// infinite texels).
    TinyNormal,
    /// Positions that are not finite.
    NanPosition,
    /// An element past the receiver's.
    UnknownElement,
}

#[derive(Debug)]
struct Broken {
    inner: ExtentsMapping,
    breakage: Breakage,
}

impl SurfaceMapping for Broken {
    fn surface_point(&self, uv: Vec2) -> Option<SurfacePoint> {
        let mut sp = self.inner.surface_point(uv)?;
        match self.breakage {
            Breakage::TinyNormal => sp.normal = Vec3::splat(1.278_407_6e-37),
            Breakage::NanPosition => sp.position = Vec3::NAN,
            Breakage::UnknownElement => sp.element = 1_000,
            _ => {}
        }
        Some(sp)
    }
    fn texture_coordinates(&self, point: Vec3, element: u32) -> Option<Vec2> {
        let uv = self.inner.texture_coordinates(point, element)?;
        Some(match self.breakage {
            Breakage::NanCoordinates => Vec2::NAN,
            _ => uv,
        })
    }
    fn area_per_uv(&self, point: &SurfacePoint) -> Option<f32> {
        match self.breakage {
            Breakage::InfiniteArea => Some(f32::INFINITY),
            _ => self.inner.area_per_uv(point),
        }
    }
}

/// A mapping whose inverse gives coordinates that are not finite, whose areas are infinite, or
/// whose surface points are off the numbers, of no unit normal or on an element the receiver
/// lacks, is an error naming the receiver, not a texture missing the flux, baked black or
/// infinite.
#[test]
fn broken_mappings_are_errors() {
    let (mut scene, _, floor) = flat(Vec3::NEG_Z);
    let beams = trace_beams(
        &scene,
        &TraceOptions::default(),
        &BeamOptions::default().cells(400),
    )
    .unwrap();
    let photons = trace_photons(&scene, &TraceOptions::default().photons(2000)).unwrap();
    let map = PhotonMap::build(photons.photons)
        .unwrap()
        .with_beams(beams.beams)
        .unwrap();
    for breakage in [
        Breakage::NanCoordinates,
        Breakage::InfiniteArea,
        Breakage::TinyNormal,
        Breakage::NanPosition,
        Breakage::UnknownElement,
    ] {
        let object = scene.object(floor).unwrap().clone();
        let inner = ExtentsMapping::new(&object);
        let broken = object.with_mapping(Arc::new(Broken { inner, breakage }));
        scene.replace_object(floor, broken).unwrap();
        let estimators: &[Estimator] = match breakage {
            Breakage::NanCoordinates | Breakage::InfiniteArea => &[Estimator::Beams],
            _ => &[Estimator::Beams, Estimator::Auto, Estimator::Paper],
        };
        for &estimator in estimators {
            let options = BakeOptions::default().resolution(8, 8).estimator(estimator);
            let result = bake_texture(&scene, floor, &map, &options);
            assert!(
                matches!(result, Err(Error::InvalidMapping { object, .. }) if object == floor.index()),
                "{breakage:?} {estimator:?}: {result:?}"
            );
        }
    }
}

#[test]
fn beams_from_elements_share_the_light_where_one_element_shadows_another() {
    // A glass box over part of a flat water sheet: where it shadows the water, the light meets
    // the box first, and the water's beams there carry nothing.
    let mut scene = Scene::new();
    scene.add_object(common::cuboid(
        Vec3::new(-0.5, -0.4, 1.3),
        Vec3::new(0.2, 0.3, 1.8),
        Material::refractive(1.5).unwrap(),
    ));
    scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-1.0),
            Vec2::splat(1.0),
            1.0,
            Material::refractive(IOR).unwrap(),
        )
        .unwrap(),
    );
    let floor = scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-2.0),
            Vec2::splat(2.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    scene.add_light(DirectionalLight::new(Vec3::new(0.3, 0.2, -1.0), Vec3::splat(E)).unwrap());
    let landed = |b: &caustics::trace::BeamTrace| f64::from(b.stats.stored_power.x);
    let elements = trace_beams(
        &scene,
        &TraceOptions::default(),
        &BeamOptions::default().cells(10_000),
    )
    .unwrap();
    let cells = trace_beams(
        &scene,
        &TraceOptions::default(),
        &BeamOptions::default()
            .cells(200_000)
            .start(BeamStart::Cells),
    )
    .unwrap();
    let photons = trace_photons(&scene, &TraceOptions::default().photons(1_000_000)).unwrap();
    let (e, c, p) = (
        landed(&elements),
        landed(&cells),
        f64::from(photons.stats.stored_power.x),
    );
    println!("landed: elements {e}, cells {c}, photons {p}");
    // Counted twice where shadowed, or lost there, the flux would be off by far more.
    assert!(
        (e / p - 1.0).abs() < 5e-4,
        "elements {e} against photons {p}"
    );
    assert!((c / p - 1.0).abs() < 5e-4, "cells {c} against photons {p}");
    let bake = |map: PhotonMap| {
        radiance(
            &bake_texture(
                &scene,
                floor,
                &map,
                &BakeOptions::default()
                    .resolution(64, 64)
                    .estimator(Estimator::Beams),
            )
            .unwrap(),
        )
    };
    let rms = common::relative_rms(
        &bake(PhotonMap::build_beams(elements).unwrap()),
        &bake(PhotonMap::build_beams(cells).unwrap()),
    );
    println!("elements against cells: relative RMS {rms}");
    assert!(rms < 0.01, "elements against cells: relative RMS {rms}");
}

#[test]
fn beams_through_a_glass_ball_split_at_its_far_side_converge_to_their_reference() {
    // A closed glass ball (index 1.5) over a floor, lit obliquely: every beam from a lit facet
    // parts ways at the far side, where it is split at the far facets' edges carried back along
    // its path, exactly for flat facets.
    let mut scene = Scene::new();
    scene.add_object(common::icosphere(
        3,
        Vec3::new(0.0, 0.0, 1.5),
        1.0,
        Material::refractive(1.5).unwrap(),
    ));
    let floor = scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-3.0),
            Vec2::splat(3.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    scene.add_light(DirectionalLight::new(Vec3::new(0.3, 0.2, -1.0), Vec3::splat(E)).unwrap());
    let traced = |subdivisions: u32| {
        trace_beams(
            &scene,
            &TraceOptions::default(),
            &BeamOptions::default()
                .cells(4_000)
                .subdivisions(subdivisions),
        )
        .unwrap()
    };
    let bake = |t: caustics::trace::BeamTrace| {
        let map = PhotonMap::build_beams(t).unwrap();
        radiance(
            &bake_texture(
                &scene,
                floor,
                &map,
                &BakeOptions::default().resolution(96, 96),
            )
            .unwrap(),
        )
    };
    let coarse = traced(1);
    // Split exactly, most of the light lands as beams, little as photons left at the limit.
    let photons: f32 = coarse.photons.iter().map(|p| p.power.x).sum();
    let share = photons / coarse.stats.stored_power.x;
    let photons_traced =
        trace_photons(&scene, &TraceOptions::default().photons(1_000_000)).unwrap();
    let (landed, expected) = (
        f64::from(coarse.stats.stored_power.x),
        f64::from(photons_traced.stats.stored_power.x),
    );
    let rms = common::relative_rms(&bake(coarse), &bake(traced(4)));
    println!("photon share {share}, landed {landed} against {expected}, relative RMS {rms}");
    assert!(share < 0.02, "photons carry {share} of the light");
    assert!(
        (landed / expected - 1.0).abs() < 5e-4,
        "landed {landed} against {expected}"
    );
    assert!(rms < 0.01, "relative RMS {rms} against the reference");
}

/// The power the beams and photons of `traced` landed on `object`.
fn landed_on(traced: &caustics::trace::BeamTrace, object: ObjectId) -> f64 {
    traced
        .beams
        .iter()
        .filter(|b| b.object == object)
        .map(|b| f64::from(b.power.x))
        .sum::<f64>()
        + traced
            .photons
            .iter()
            .filter(|p| p.object == object)
            .map(|p| f64::from(p.power.x))
            .sum::<f64>()
}

#[test]
fn a_beam_whose_corners_three_different_elements_shadow_is_not_thrown_away() {
    // One water triangle, a small opaque block over each of its corners: the corners' rays are
    // all shadowed, each by another block, and the light between them still lands.
    let mut scene = Scene::new();
    let corners = [
        Vec3::new(-1.0, -1.0, 1.0),
        Vec3::new(1.0, -1.0, 1.0),
        Vec3::new(-1.0, 1.0, 1.0),
    ];
    scene.add_object(
        caustics::scene::Object::new(corners, [[0u32, 1, 2]], Material::refractive(IOR).unwrap())
            .unwrap(),
    );
    for c in corners {
        let lo = Vec3::new(c.x - 0.02, c.y - 0.02, 1.4);
        scene.add_object(common::cuboid(
            lo,
            lo + Vec3::splat(0.04),
            Material::receiver(),
        ));
    }
    let floor = scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-2.0),
            Vec2::splat(2.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(E)).unwrap());
    let beams = trace_beams(
        &scene,
        &TraceOptions::default(),
        &BeamOptions::default().cells(3),
    )
    .unwrap();
    let photons = trace_photons(&scene, &TraceOptions::default().photons(400_000)).unwrap();
    let (b, p) = (
        landed_on(&beams, floor),
        f64::from(photons.stats.stored_power.x),
    );
    assert!((b / p - 1.0).abs() < 0.01, "beams {b} against photons {p}");
}

#[test]
fn a_shell_wound_inwards_keeps_its_lit_side() {
    // One object of two boxes, the second wound inwards: each shell's own winding says which of
    // its elements face the light.
    let outward = common::cuboid(
        Vec3::new(-1.0, -0.5, 1.0),
        Vec3::new(-0.2, 0.5, 1.6),
        Material::refractive(1.5).unwrap(),
    );
    let inward = common::cuboid(
        Vec3::new(0.2, -0.5, 1.0),
        Vec3::new(1.0, 0.5, 1.6),
        Material::refractive(1.5).unwrap(),
    );
    let mut positions: Vec<Vec3> = outward.positions().to_vec();
    positions.extend_from_slice(inward.positions());
    let mut faces: Vec<Vec<u32>> = (0..outward.elements().len())
        .map(|e| outward.element_vertices(e).to_vec())
        .collect();
    faces.extend((0..inward.elements().len()).map(|e| {
        inward
            .element_vertices(e)
            .iter()
            .rev()
            .map(|&v| v + 8)
            .collect::<Vec<u32>>()
    }));
    let mut scene = Scene::new();
    scene.add_object(
        caustics::scene::Object::new(positions, faces, Material::refractive(1.5).unwrap()).unwrap(),
    );
    let floor = scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-3.0),
            Vec2::splat(3.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    scene.add_light(DirectionalLight::new(Vec3::new(0.2, 0.1, -1.0), Vec3::splat(E)).unwrap());
    let beams = trace_beams(
        &scene,
        &TraceOptions::default(),
        &BeamOptions::default().cells(20_000),
    )
    .unwrap();
    let photons = trace_photons(&scene, &TraceOptions::default().photons(1_000_000)).unwrap();
    let (b, p) = (
        landed_on(&beams, floor),
        f64::from(photons.stats.stored_power.x),
    );
    assert!((b / p - 1.0).abs() < 5e-4, "beams {b} against photons {p}");
}

#[test]
fn smooth_beams_from_elements_cover_their_footprint_without_seams() {
    // Still water as a height field with its (vertical) normals interpolated, light straight
    // down: the beams tile the floor under it exactly, with no seam between neighbours.
    let (scene, _) = still_quads(2.0, E);
    let options = TraceOptions::default().normals(Normals::Interpolated);
    let beam_options = BeamOptions::default().cells(1_000);
    let traced = trace_beams(&scene, &options, &beam_options).unwrap();
    let area: f64 = traced.beams.iter().map(|b| f64::from(b.area())).sum();
    assert!(
        (area / 4.0 - 1.0).abs() < 1e-4,
        "the beams cover {area} of 4 m^2"
    );
}

#[test]
fn beams_over_the_floor_s_edge_keep_their_flux() {
    // The light refracted by flat water leans past the floor's edge: the beams over that edge
    // are split there, and what lands on the floor is baked in full.
    let d = Vec3::new(0.5, 0.2, -1.0);
    let (scene, _, floor) = flat(d);
    let traced = trace_beams(
        &scene,
        &TraceOptions::default(),
        &BeamOptions::default().cells(200_000),
    )
    .unwrap();
    let landed = landed_on(&traced, floor);
    let map = PhotonMap::build_beams(traced).unwrap();
    let options = BakeOptions::default()
        .resolution(64, 64)
        .estimator(Estimator::Beams);
    let texture = bake_texture(&scene, floor, &map, &options).unwrap();
    let energy = integral(&texture, 2.0) / landed;
    assert!((energy - 1.0).abs() < 1e-5, "energy {energy}");
}

#[test]
fn a_beams_texture_holds_the_power_landed_on_its_front() {
    // A glass ball of index about 2 dipping through the floor near its edge, lit obliquely, with
    // Fresnel's partial reflections followed: light leaving the ball below the floor's plane
    // lands on the floor's back, which the texture (of the front) does not show. What lands on
    // the front is held in full, and with what lands on the back it makes the landed power.
    let mut scene = Scene::new();
    scene.add_object(common::icosphere(
        3,
        Vec3::new(2.36, -0.99, 0.83),
        1.01,
        Material::refractive(1.93).unwrap(),
    ));
    let floor = scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-2.14),
            Vec2::splat(2.14),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    scene.add_light(DirectionalLight::new(Vec3::new(-1.05, -1.7, -1.0), Vec3::splat(E)).unwrap());
    for start in [BeamStart::Cells, BeamStart::Elements] {
        let options = TraceOptions::default();
        let beam_options = BeamOptions::default()
            .cells(2_000)
            .subdivisions(2)
            .start(start);
        let traced = trace_beams(&scene, &options, &beam_options).unwrap();
        let landed = landed_on(&traced, floor);
        let back = traced
            .beams
            .iter()
            .filter(|b| b.object == floor && b.direction.z >= 0.0)
            .map(|b| f64::from(b.power.x))
            .sum::<f64>()
            + traced
                .photons
                .iter()
                .filter(|p| p.object == floor && p.direction.z >= 0.0)
                .map(|p| f64::from(p.power.x))
                .sum::<f64>();
        // The scene is of that kind: a share of the light lands on the back.
        assert!(back > 1e-3 * landed, "{start:?}: back {back} of {landed}");
        let map = PhotonMap::build_beams(traced).unwrap();
        for n in [8, 64] {
            let options = BakeOptions::default()
                .resolution(n, n)
                .estimator(Estimator::Beams);
            let texture = bake_texture(&scene, floor, &map, &options).unwrap();
            let held = integral(&texture, 4.28);
            let front = landed - back;
            assert!(
                (held / front - 1.0).abs() < 1e-4,
                "{start:?}, {n}x{n}: {held} of {front} on the front"
            );
        }
    }
}

/// Still water of 8 x 8 quads over [-1, 1]^2 at z = 1 above a floor [-half, half]^2 at z = 0,
/// lit straight down by `irradiance`: the water fills the light's grid.
fn still_quads(half: f32, irradiance: f32) -> (Scene, ObjectId) {
    let mut scene = Scene::new();
    scene.add_object(
        surfaces::height_field(
            8,
            8,
            Vec2::splat(-1.0),
            Vec2::splat(1.0),
            |_, _| 1.0,
            Material::refractive(IOR).unwrap(),
        )
        .unwrap(),
    );
    let floor = scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-half),
            Vec2::splat(half),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(irradiance)).unwrap());
    (scene, floor)
}

#[test]
fn beams_from_cells_keep_the_light_at_the_grid_s_far_edges() {
    let (scene, floor) = still_quads(1.5, 1.0);
    // Fresnel's transmittance at normal incidence, ((n - 1) / (n + 1))^2 reflected.
    let n = f64::from(IOR);
    let t0 = 1.0 - ((n - 1.0) / (n + 1.0)).powi(2);
    // Unit irradiance through the water's 2 x 2 m, straight down onto the floor.
    let expected = t0 * 4.0;
    let options = TraceOptions::default().reflections(0);
    let elements = trace_beams(&scene, &options, &BeamOptions::default().cells(100)).unwrap();
    let from_elements = f64::from(elements.stats.stored_power.x);
    assert!(
        (from_elements / expected - 1.0).abs() < 1e-4,
        "from the elements {from_elements} of {expected}"
    );
    // Beams from the cells store what lands, at a cell count that divides the grid evenly and
    // at one that does not.
    for cells in [100, 37] {
        let beams = BeamOptions::default().start(BeamStart::Cells).cells(cells);
        let traced = trace_beams(&scene, &options, &beams).unwrap();
        let stored = f64::from(traced.stats.stored_power.x);
        let landed = landed_on(&traced, floor);
        let map = PhotonMap::build_beams(traced).unwrap();
        // 12 x 12 texels of 0.25 m: the water's footprint is the middle 8 x 8.
        let bake = BakeOptions::default()
            .resolution(12, 12)
            .estimator(Estimator::Beams);
        let got = radiance(&bake_texture(&scene, floor, &map, &bake).unwrap());
        assert!(
            (stored / expected - 1.0).abs() < 1e-4 && (landed / expected - 1.0).abs() < 1e-4,
            "{cells} cells: stored {stored}, landed {landed} of {expected}"
        );
        // The texels under the water's +X and +Y edges read what the interior reads.
        let centre = got[6 * 12 + 6];
        for k in 2..10 {
            for texel in [got[k * 12 + 9], got[2 * 12 + k]] {
                assert!(
                    (texel / centre - 1.0).abs() < 0.01,
                    "{cells} cells: an edge texel {texel} against {centre} inside"
                );
            }
        }
        let lit = t0 / std::f64::consts::PI;
        for row in 2..10 {
            for col in 2..10 {
                let texel = got[row * 12 + col];
                assert!(
                    (texel / lit - 1.0).abs() < 0.01,
                    "{cells} cells: texel ({col}, {row}) {texel} of {lit}"
                );
            }
        }
    }
}

#[test]
fn beams_from_cells_store_what_beams_from_the_elements_store_on_a_faceted_pool() {
    // The examples' sea as 32 x 32 quads of flat triangles, filling the light's grid.
    let mut scene = Scene::new();
    let half = Vec2::splat(caustics_examples::HALF);
    let surface = caustics_examples::regular_water()
        .mesh(32, 32, -half, half, 0.0, Material::refractive(IOR).unwrap())
        .unwrap();
    scene.add_object(surface);
    scene.add_object(surfaces::rectangle(-half, half, 0.0, Material::receiver()).unwrap());
    scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(E)).unwrap());
    let options = TraceOptions::default()
        .normals(Normals::Flat)
        .reflections(0);
    let stored = |beams: BeamOptions| {
        let traced = trace_beams(&scene, &options, &beams).unwrap();
        f64::from(traced.stats.stored_power.x)
    };
    for cells in [781, 7_810] {
        let elements = stored(BeamOptions::default().cells(cells));
        let from_cells = stored(BeamOptions::default().cells(cells).start(BeamStart::Cells));
        assert!(
            (from_cells / elements - 1.0).abs() < 1e-3,
            "{cells} cells: from the cells {from_cells}, from the elements {elements}"
        );
    }
}

/// A glass bead of radius 0.08 at `centre`, far smaller than the cells of the tests' grids, over
/// a 6 m floor: the scene and the floor.
fn bead_over_floor(centre: Vec3) -> (Scene, ObjectId) {
    let mut scene = Scene::new();
    scene.add_object(common::icosphere(
        2,
        centre,
        0.08,
        Material::refractive(1.5).unwrap(),
    ));
    let floor = scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-3.0),
            Vec2::splat(3.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    (scene, floor)
}

/// The power 1M photons store in `scene`.
fn stored_by_photons(scene: &Scene) -> f64 {
    let photons = trace_photons(scene, &TraceOptions::default().photons(1_000_000)).unwrap();
    f64::from(photons.stats.stored_power.x)
}

#[test]
fn a_small_bead_above_a_large_pane_has_its_light_counted_once() {
    // A glass bead far smaller than a cell of the light's grid above a flat glass pane: the
    // pane's beams are larger than the bead and their rays pass beside it, yet the light the
    // bead meets first is the bead's alone (the pane's pieces are cut where the bead lies in
    // front), so beams store what photons store at any cell count.
    let (mut scene, floor) = bead_over_floor(Vec3::new(0.13, -0.21, 1.25));
    scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-1.0),
            Vec2::splat(1.0),
            1.0,
            Material::refractive(1.5).unwrap(),
        )
        .unwrap(),
    );
    scene.add_light(DirectionalLight::new(Vec3::new(0.2, 0.1, -1.0), Vec3::splat(E)).unwrap());
    let p = stored_by_photons(&scene);
    for cells in [16, 10_000] {
        let beams = trace_beams(
            &scene,
            &TraceOptions::default(),
            &BeamOptions::default().cells(cells),
        )
        .unwrap();
        let b = landed_on(&beams, floor);
        println!("{cells} cells: beams {b}, photons {p}");
        assert!(
            (b / p - 1.0).abs() < 5e-4,
            "{cells} cells: beams {b} against photons {p}"
        );
    }
}

#[test]
fn cells_whose_rays_pass_a_small_glass_bead_between_them_keep_its_light() {
    // A lamp over a floor with a glass bead smaller than a cell of its grid: the corner rays of
    // the cells around the bead all reach the floor, yet the light the bead meets is traced
    // (the cells are split where an element lies between their rays), for a point light and a
    // spot.
    use caustics::scene::{PointLight, SpotLight};
    let centre = Vec3::new(0.13, -0.21, 1.0);
    for spot in [false, true] {
        let (mut scene, floor) = bead_over_floor(centre);
        let at = Vec3::new(0.4, 0.3, 3.0);
        if spot {
            scene.add_light(SpotLight::new(at, centre - at, Vec3::splat(E), 0.3, 0.6).unwrap());
        } else {
            scene.add_light(PointLight::new(at, Vec3::splat(E)).unwrap());
        }
        let p = stored_by_photons(&scene);
        let beams = trace_beams(
            &scene,
            &TraceOptions::default(),
            &BeamOptions::default().cells(4).start(BeamStart::Cells),
        )
        .unwrap();
        let b = landed_on(&beams, floor);
        println!("spot {spot}: beams {b}, photons {p}, {} rays", beams.rays);
        assert!(
            (b / p - 1.0).abs() < 5e-3,
            "spot {spot}: beams {b} against photons {p}"
        );
    }
}
