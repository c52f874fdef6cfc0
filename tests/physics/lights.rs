//! Point and spot lights against closed forms: the floor under flat water lit through one
//! refraction (inverse square, cosine, Fresnel), a spot's cone edge and power, a lamp inside a
//! glass box, and the same bits at any thread count.

use crate::common;

use caustics::bake::{BakeOptions, Estimator, bake_texture};
use caustics::brdf::Irradiance;
use caustics::photon_map::PhotonMap;
use caustics::scene::{Material, ObjectId, PointLight, Receiver, Scene, SpotLight, surfaces};
use caustics::trace::{BeamOptions, TraceOptions, trace_beams, trace_photons};
use caustics::{Error, Rgb};
use glam::{Vec2, Vec3};

const IOR: f64 = 1.33;
/// The light's height, the water's (a flat surface), the intensity.
const H: f64 = 2.0;
const S: f64 = 1.0;
const I: f32 = 100.0;

/// Flat water at z = S (`[-3, 3]^2`) over a floor (`[-half, half]^2`, irradiance BRDF) at
/// z = 0, lit by `light`.
fn pool(light: impl Into<caustics::scene::Light>, half: f32) -> (Scene, ObjectId) {
    let mut scene = Scene::new();
    scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-3.0),
            Vec2::splat(3.0),
            S as f32,
            Material::refractive(IOR as f32).unwrap(),
        )
        .unwrap(),
    );
    let floor = scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-half),
            Vec2::splat(half),
            0.0,
            Material::Receiver(Receiver::new().with_brdf(Irradiance)),
        )
        .unwrap(),
    );
    scene.add_light(light);
    (scene, floor)
}

/// The path of the ray leaving the light at `theta` from the vertical, in f64: where it lands
/// on the floor (its distance from the axis), the derivative of that distance, and the Fresnel
/// transmittance of its one refraction.
fn landing(theta: f64) -> (f64, f64, f64) {
    let a = H - S;
    let sin_t = theta.sin() / IOR;
    let t2 = sin_t.asin();
    let r = a * theta.tan() + S * t2.tan();
    let dt2 = theta.cos() / (IOR * t2.cos());
    let dr = a / theta.cos().powi(2) + S / t2.cos().powi(2) * dt2;
    let (ci, ct) = (theta.cos(), t2.cos());
    let rs = ((ci - IOR * ct) / (ci + IOR * ct)).powi(2);
    let rp = ((IOR * ci - ct) / (IOR * ci + ct)).powi(2);
    (r, dr, 1.0 - 0.5 * (rs + rp))
}

/// The angle from the vertical of the ray landing at distance `r` (bisection).
fn angle_landing_at(r: f64) -> f64 {
    let (mut lo, mut hi) = (0.0, 1.5);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if landing(mid).0 < r {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The closed-form irradiance on the floor at distance `r`: `I T sin(theta) / (r dr/dtheta)`.
fn irradiance_at(r: f64) -> f64 {
    let theta = angle_landing_at(r);
    let (_, dr, t) = landing(theta);
    f64::from(I) * t * theta.sin() / (r * dr)
}

#[test]
fn a_point_light_over_flat_water_lands_the_closed_form_power_in_every_ring() {
    let (scene, _) = pool(
        PointLight::new(Vec3::Z * H as f32, Vec3::splat(I)).unwrap(),
        6.0,
    );
    let traced = trace_photons(&scene, &TraceOptions::default().photons(1_000_000)).unwrap();
    assert!(traced.stats.stored > 900_000, "{:?}", traced.stats);
    // The power landing between radii r0 and r1 is 2 pi I times the integral of T sin(theta)
    // over the angles landing there.
    let rings = 16;
    let outer = 3.5;
    let mut landed = vec![0.0f64; rings];
    for p in &traced.photons {
        let r = f64::from(p.position.truncate().length());
        let k = (r / outer * rings as f64) as usize;
        if k < rings {
            landed[k] += f64::from(p.power.x);
        }
    }
    for (k, &got) in landed.iter().enumerate() {
        let (r0, r1) = (
            outer * k as f64 / rings as f64,
            outer * (k + 1) as f64 / rings as f64,
        );
        let (t0, t1) = (angle_landing_at(r0), angle_landing_at(r1));
        let steps = 2000;
        let h = (t1 - t0) / steps as f64;
        let integral: f64 = (0..steps)
            .map(|i| {
                let t = t0 + (i as f64 + 0.5) * h;
                landing(t).2 * t.sin() * h
            })
            .sum();
        let expected = 2.0 * std::f64::consts::PI * f64::from(I) * integral;
        assert!(
            (got / expected - 1.0).abs() < 0.01,
            "ring {k} ({r0:.3}..{r1:.3}): {got} W against {expected} W"
        );
    }
}

#[test]
fn a_point_light_over_flat_water_bakes_the_closed_form_irradiance_in_every_texel() {
    let half = 2.0;
    let (scene, floor) = pool(
        PointLight::new(Vec3::Z * H as f32, Vec3::splat(I)).unwrap(),
        half,
    );
    let traced = trace_beams(
        &scene,
        &TraceOptions::default(),
        &BeamOptions::default().cells(200_000),
    )
    .unwrap();
    let map = PhotonMap::build_beams(traced).unwrap();
    let n = 32;
    let options = BakeOptions::default()
        .resolution(n, n)
        .estimator(Estimator::Beams);
    let texture = bake_texture(&scene, floor, &map, &options).unwrap();
    let mut worst = 0.0f64;
    for row in 0..n {
        for col in 0..n {
            let x =
                -f64::from(half) + (f64::from(col) + 0.5) / f64::from(n) * 2.0 * f64::from(half);
            let y = f64::from(half) - (f64::from(row) + 0.5) / f64::from(n) * 2.0 * f64::from(half);
            let expected = irradiance_at(x.hypot(y));
            let got = f64::from(texture.texel(col, row).x);
            worst = worst.max((got / expected - 1.0).abs());
        }
    }
    assert!(worst < 0.01, "worst texel off by {worst}");
}

#[test]
fn a_spot_light_lights_the_floor_out_to_its_cone_edge_with_its_power() {
    let (inner, outer) = (0.3f32, 0.5f32);
    // A hard edge: no photon lands past the edge ray's refracted landing point, and the
    // outermost land within a cell of it.
    let hard = SpotLight::new(
        Vec3::Z * H as f32,
        Vec3::NEG_Z,
        Vec3::splat(I),
        outer,
        outer,
    );
    let (scene, _) = pool(hard.unwrap(), 6.0);
    let options = TraceOptions::default().photons(200_000).jitter(false);
    let traced = trace_photons(&scene, &options).unwrap();
    let edge = landing(f64::from(outer)).0;
    let farthest = traced
        .photons
        .iter()
        .map(|p| f64::from(p.position.truncate().length()))
        .fold(0.0, f64::max);
    assert!(
        farthest <= edge && farthest > edge - 0.01,
        "{farthest} against the edge at {edge}"
    );
    // The cone's power: 2 pi I ((1 - cos inner) + (cos inner - cos outer) / 2) with the
    // smoothstep falloff between the two angles.
    let soft = SpotLight::new(
        Vec3::Z * H as f32,
        Vec3::NEG_Z,
        Vec3::splat(I),
        inner,
        outer,
    );
    let (scene, _) = pool(soft.unwrap(), 6.0);
    let traced = trace_photons(&scene, &TraceOptions::default().photons(200_000)).unwrap();
    let (ci, co) = (f64::from(inner.cos()), f64::from(outer.cos()));
    let expected = 2.0 * std::f64::consts::PI * f64::from(I) * ((1.0 - ci) + 0.5 * (ci - co));
    let emitted = f64::from(traced.stats.emitted_power.x);
    assert!(
        (emitted / expected - 1.0).abs() < 1e-3,
        "{emitted} W emitted against {expected} W"
    );
    // Every photon went through the water onto the floor.
    assert_eq!(traced.stats.stored, traced.stats.emitted);
}

#[test]
fn a_lamp_inside_a_glass_box_sends_its_whole_sphere_of_power_through_it() {
    let mut scene = Scene::new();
    scene.add_object(common::cuboid(
        Vec3::new(-0.5, -0.5, 0.5),
        Vec3::new(0.5, 0.5, 1.5),
        Material::refractive(1.5).unwrap(),
    ));
    let floor = scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-20.0),
            Vec2::splat(20.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    scene
        .add_light(PointLight::new(Vec3::new(0.1, -0.05, 1.0), Vec3::new(10.0, 5.0, 1.0)).unwrap());
    let options = TraceOptions::default().photons(60_000).fresnel(false);
    let traced = trace_photons(&scene, &options).unwrap();
    let stats = traced.stats;
    let sphere = 4.0 * std::f64::consts::PI;
    for (c, i) in [10.0, 5.0, 1.0].into_iter().enumerate() {
        let emitted = f64::from(stats.emitted_power[c]);
        assert!(
            (emitted / (sphere * i) - 1.0).abs() < 1e-5,
            "channel {c}: {emitted} W emitted, 4 pi I = {} W",
            sphere * i
        );
    }
    // Every ray meets the box first (no direct light): it leaves it, or stays trapped by total
    // internal reflection between faces at right angles; those leaving downward land on the
    // floor.
    assert_eq!(stats.direct, 0);
    assert_eq!(stats.stored + stats.escaped + stats.too_deep, stats.emitted);
    assert!(stats.stored > stats.emitted / 4, "{stats:?}");
    let _ = floor;
}

#[test]
fn point_and_spot_lights_give_the_same_bits_at_any_thread_count() {
    let lights: [caustics::scene::Light; 2] = [
        PointLight::new(Vec3::new(0.3, 0.2, 2.0), Vec3::splat(I))
            .unwrap()
            .into(),
        SpotLight::new(
            Vec3::new(-0.5, 0.0, 2.5),
            Vec3::new(0.3, 0.1, -1.0),
            Vec3::new(I, 0.5 * I, 0.2 * I),
            0.2,
            0.6,
        )
        .unwrap()
        .into(),
    ];
    for light in lights {
        let mut scene = Scene::new();
        scene.add_object(
            surfaces::height_field(
                12,
                12,
                Vec2::splat(-1.5),
                Vec2::splat(1.5),
                |x, y| 1.0 + 0.05 * (2.9 * x).sin() * (2.1 * y + 0.3).cos(),
                Material::refractive(IOR as f32).unwrap(),
            )
            .unwrap(),
        );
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
        let options = TraceOptions::default().photons(30_000);
        let run = |threads: usize| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap()
                .install(|| {
                    (
                        trace_photons(&scene, &options).unwrap(),
                        trace_beams(&scene, &options, &BeamOptions::default().cells(5_000))
                            .unwrap(),
                    )
                })
        };
        let one = run(1);
        assert!(!one.0.photons.is_empty() && !one.1.beams.is_empty());
        for threads in [2, 4] {
            assert_eq!(one, run(threads), "{light:?} at {threads} threads");
        }
    }
}

#[test]
fn beams_of_a_point_light_carry_the_power_the_photons_do() {
    let (scene, _) = pool(
        PointLight::new(Vec3::Z * H as f32, Vec3::splat(I)).unwrap(),
        6.0,
    );
    let options = TraceOptions::default().photons(40_000);
    let beam_options = BeamOptions::default().cells(40_000);
    let photons = trace_photons(&scene, &options).unwrap().stats;
    let beams = trace_beams(&scene, &options, &beam_options).unwrap();
    let emitted = f64::from(photons.emitted_power.x);
    assert!((f64::from(beams.stats.emitted_power.x) / emitted - 1.0).abs() < 1e-6);
    let (stored, landed) = (
        f64::from(photons.stored_power.x),
        f64::from(beams.stats.stored_power.x),
    );
    assert!(
        (landed / stored - 1.0).abs() < 2e-3,
        "{landed} against {stored}"
    );
    let _: Rgb = beams.stats.stored_power;
}

#[test]
fn bad_point_and_spot_lights_are_refused() {
    let nan = Vec3::new(f32::NAN, 0.0, 0.0);
    assert!(matches!(
        PointLight::new(nan, Vec3::ONE),
        Err(Error::InvalidLightPosition { .. })
    ));
    assert!(matches!(
        PointLight::new(Vec3::ZERO, Vec3::new(-1.0, 0.0, 0.0)),
        Err(Error::InvalidColour {
            what: "intensity",
            ..
        })
    ));
    let spot =
        |inner: f32, outer: f32| SpotLight::new(Vec3::Z, Vec3::NEG_Z, Vec3::ONE, inner, outer);
    for (inner, outer) in [
        (0.5, 0.4),
        (-0.1, 0.4),
        (0.0, 0.0),
        (0.1, 1.6),
        (0.1, f32::NAN),
    ] {
        assert!(
            matches!(spot(inner, outer), Err(Error::InvalidConeAngles { .. })),
            "{inner} {outer}"
        );
    }
    assert!(matches!(
        SpotLight::new(Vec3::Z, Vec3::ZERO, Vec3::ONE, 0.1, 0.2),
        Err(Error::InvalidLightDirection { .. })
    ));
    assert!(spot(0.0, std::f32::consts::FRAC_PI_2).is_ok());
}

/// The floor irradiance profile across the edge x = 1 of flat water at height `depth` under a
/// straight-down light of angular diameter `diameter` (photons in the strip |y| < 0.5), and the
/// full width of the edge's blur it shows: the profile falls from its level inside to 0 as
/// the cumulative distribution of the rays' sideways offsets rises, and a uniform disc's
/// offsets of full width `w` have variance `w^2 / 16`.
fn edge_blur(depth: f32, diameter: f32) -> f64 {
    let mut scene = Scene::new();
    scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-1.0),
            Vec2::splat(1.0),
            depth,
            Material::refractive(IOR as f32).unwrap(),
        )
        .unwrap(),
    );
    scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-2.0),
            Vec2::splat(2.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    let sun = caustics::scene::DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(1000.0))
        .unwrap()
        .with_angular_diameter(diameter)
        .unwrap();
    scene.add_light(sun);
    let traced = trace_photons(&scene, &TraceOptions::default().photons(1_000_000)).unwrap();
    // Power per bin of x in the strip, over the edge and a stretch inside it.
    let (lo, hi, bins) = (0.6f64, 1.2f64, 1200usize);
    let width = (hi - lo) / bins as f64;
    let mut profile = vec![0.0f64; bins];
    for p in &traced.photons {
        let (x, y) = (f64::from(p.position.x), f64::from(p.position.y));
        if y.abs() < 0.5 && (lo..hi).contains(&x) {
            profile[((x - lo) / width) as usize] += f64::from(p.power.x);
        }
    }
    // The level inside, over [0.6, 0.8]; the offsets' distribution over [0.8, 1.2], whose
    // survival function is the profile over its level.
    let inside = bins / 3;
    let level = profile[..inside].iter().sum::<f64>() / inside as f64;
    let x0 = lo + inside as f64 * width;
    let (mut mean, mut square) = (x0, x0 * x0);
    for (i, p) in profile.iter().enumerate().skip(inside) {
        let x = lo + (i as f64 + 0.5) * width;
        mean += p / level * width;
        square += 2.0 * x * p / level * width;
    }
    4.0 * (square - mean * mean).sqrt()
}

#[test]
fn a_sun_disc_blurs_a_caustic_edge_over_depth_times_the_refracted_diameter() {
    let diameter = 10f32.to_radians();
    for depth in [0.5f32, 1.0] {
        let blur = edge_blur(depth, diameter);
        let refracted = 2.0 * ((f64::from(diameter) * 0.5).sin() / IOR).asin();
        let expected = 2.0 * f64::from(depth) * (0.5 * refracted).tan();
        assert!(
            (blur / expected - 1.0).abs() < 0.05,
            "depth {depth}: blur {blur} against depth x refracted diameter {expected}"
        );
    }
    // Diameter 0 is the parallel light, bit for bit.
    let parallel = |diameter: Option<f32>| {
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
        scene.add_object(
            surfaces::rectangle(
                Vec2::splat(-2.0),
                Vec2::splat(2.0),
                0.0,
                Material::receiver(),
            )
            .unwrap(),
        );
        let mut sun =
            caustics::scene::DirectionalLight::new(Vec3::new(0.2, 0.1, -1.0), Vec3::ONE).unwrap();
        if let Some(d) = diameter {
            sun = sun.with_angular_diameter(d).unwrap();
        }
        scene.add_light(sun);
        let options = TraceOptions::default().photons(20_000);
        let beam_options = BeamOptions::default().cells(20_000);
        (
            trace_photons(&scene, &options).unwrap(),
            trace_beams(&scene, &options, &beam_options).unwrap(),
        )
    };
    assert_eq!(parallel(None), parallel(Some(0.0)));
}

#[test]
fn a_hemispherical_spot_inside_glass_sends_its_whole_cone() {
    // Full on the axis, none at 90 degrees: 2 pi I times the smoothstep's mean over the cosine,
    // 1/2, so pi I, every direction of the hemisphere emitted (its angle is pi / 2 rounded to
    // f32, just past it).
    let mut scene = Scene::new();
    scene.add_object(common::cuboid(
        Vec3::new(-0.5, -0.5, 0.5),
        Vec3::new(0.5, 0.5, 1.5),
        Material::refractive(1.5).unwrap(),
    ));
    scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-20.0),
            Vec2::splat(20.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    let spot = SpotLight::new(
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(0.2, -0.1, -1.0),
        Vec3::splat(I),
        0.0,
        std::f32::consts::FRAC_PI_2,
    )
    .unwrap();
    scene.add_light(spot);
    let options = TraceOptions::default().photons(100_000).fresnel(false);
    let stats = trace_photons(&scene, &options).unwrap().stats;
    let expected = std::f64::consts::PI * f64::from(I);
    let emitted = f64::from(stats.emitted_power.x);
    assert!(
        (emitted / expected - 1.0).abs() < 2e-3,
        "{emitted} W emitted against {expected} W"
    );
}

/// Lights whose photons would carry no power or an infinite one are refused, at construction
/// where the light alone says so: a point light of intensity `f32::MAX` (its whole power
/// overflows, and it once emitted 1 photon of the 20,000 asked), one placed beyond
/// `PointLight::MAX_COORDINATE` or of a subnormal intensity, a spot of a cone narrower than
/// `SpotLight::MIN_OUTER_ANGLE` (all of which stored photons of 0 W); and at the trace, a light
/// whose photons' power underflows `f32`.
#[test]
fn lights_whose_photons_carry_no_power_or_too_much_are_refused() {
    for intensity in [
        Vec3::splat(f32::MAX),
        Vec3::new(0.0, 1e38, 0.0),
        Vec3::splat(1e-44),
    ] {
        let e = PointLight::new(Vec3::Z, intensity).unwrap_err();
        assert!(
            matches!(
                e,
                Error::InvalidOption {
                    name: "intensity",
                    ..
                }
            ),
            "{intensity}: {e:?}"
        );
        let e = SpotLight::new(Vec3::Z, Vec3::NEG_Z, intensity, 0.1, 0.2).unwrap_err();
        assert!(
            matches!(
                e,
                Error::InvalidOption {
                    name: "intensity",
                    ..
                }
            ),
            "{e:?}"
        );
    }
    for far in [1e30f32, -2e18, f32::MAX] {
        let e = PointLight::new(Vec3::new(0.0, 0.0, far), Vec3::ONE).unwrap_err();
        assert!(
            matches!(e, Error::InvalidLightPosition { .. }),
            "{far}: {e:?}"
        );
        assert!(e.to_string().contains("1e18"), "{e}");
        let spot = SpotLight::new(Vec3::new(far, 0.0, 0.0), Vec3::NEG_X, Vec3::ONE, 0.1, 0.2);
        assert!(matches!(spot, Err(Error::InvalidLightPosition { .. })));
    }
    assert!(PointLight::new(Vec3::splat(PointLight::MAX_COORDINATE), Vec3::ONE).is_ok());
    for outer in [1e-30f32, 1e-4, 0.5 * SpotLight::MIN_OUTER_ANGLE] {
        let e = SpotLight::new(Vec3::Z, Vec3::NEG_Z, Vec3::ONE, 0.0, outer).unwrap_err();
        assert!(
            matches!(e, Error::InvalidConeAngles { .. }),
            "{outer}: {e:?}"
        );
    }
    let narrow = SpotLight::MIN_OUTER_ANGLE;
    let spot = SpotLight::new(Vec3::Z * 2.0, Vec3::NEG_Z, Vec3::splat(1e6), narrow, narrow);
    let (scene, _) = pool(spot.unwrap(), 3.0);
    let traced = trace_photons(&scene, &TraceOptions::default().photons(2_000)).unwrap();
    assert!(traced.stats.stored > 0);
    assert!(traced.photons.iter().all(|p| p.power.min_element() > 0.0));
    // The largest intensity accepted traces to finite statistics.
    let bright = PointLight::new(Vec3::Z * 2.0, Vec3::splat(f32::MAX / 16.0)).unwrap();
    let (scene, _) = pool(bright, 3.0);
    let traced = trace_photons(&scene, &TraceOptions::default().photons(20_000)).unwrap();
    assert!(traced.stats.emitted > 15_000, "{}", traced.stats.emitted);
    assert!(traced.stats.emitted_power.is_finite() && traced.stats.stored_power.is_finite());
    // A normal but tiny intensity whose photons' power would underflow.
    let faint = PointLight::new(Vec3::Z * 2.0, Vec3::splat(1e-36)).unwrap();
    let (scene, _) = pool(faint, 3.0);
    let e = trace_photons(&scene, &TraceOptions::default().photons(20_000)).unwrap_err();
    assert!(matches!(e, Error::VanishingPower { light: 0 }), "{e:?}");
    assert!(
        trace_beams(
            &scene,
            &TraceOptions::default(),
            &BeamOptions::default().cells(2_000)
        )
        .is_err()
    );
}
