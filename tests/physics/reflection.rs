//! Fresnel reflection followed: flat water at 60 degrees reflects the Fresnel fraction of the
//! light onto a wall and transmits the rest onto the floor, for photons and beams, and the
//! reflected and transmitted parts add up to the light that met the water.

use caustics::scene::{DirectionalLight, Material, Object, ObjectId, Scene, surfaces};
use caustics::trace::{BeamOptions, TraceOptions, trace_beams, trace_photons};
use glam::{DVec3, Vec2, Vec3};

const IOR: f64 = 1.33;

/// Flat water at z = 1 over a floor at z = 0, a wall at x = 4 beyond it (out of the light's
/// way), light 60 degrees from the vertical travelling toward +x.
fn scene() -> (Scene, ObjectId, ObjectId, Vec3) {
    let mut scene = Scene::new();
    scene.add_object(
        surfaces::rectangle(
            Vec2::NEG_ONE,
            Vec2::ONE,
            1.0,
            Material::refractive(IOR as f32).unwrap(),
        )
        .unwrap(),
    );
    let floor = scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-5.0),
            Vec2::splat(5.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    let wall = scene.add_object(
        Object::new(
            vec![
                Vec3::new(4.0, -10.0, 1.0),
                Vec3::new(4.0, -10.0, 10.0),
                Vec3::new(4.0, 10.0, 10.0),
                Vec3::new(4.0, 10.0, 1.0),
            ],
            vec![vec![0, 1, 2, 3]],
            Material::receiver(),
        )
        .unwrap(),
    );
    let theta = 60f32.to_radians();
    let d = Vec3::new(theta.sin(), 0.0, -theta.cos());
    scene.add_light(DirectionalLight::new(d, Vec3::new(1000.0, 800.0, 600.0)).unwrap());
    (scene, floor, wall, d)
}

/// The Fresnel reflectance of unpolarised light from air into water at `theta`, in f64.
fn reflectance(theta: f64) -> f64 {
    let (ci, st) = (theta.cos(), theta.sin() / IOR);
    let ct = (1.0 - st * st).sqrt();
    let rs = ((ci - IOR * ct) / (ci + IOR * ct)).powi(2);
    let rp = ((IOR * ci - ct) / (IOR * ci + ct)).powi(2);
    0.5 * (rs + rp)
}

/// The default roulette on the reflection (`TraceOptions::reflection_roulette`): one photon in
/// `share / R` follows it, carrying `share` of its power, so the reflected power is the Fresnel
/// fraction on average (here within 4 standard deviations of the binomial count), the
/// transmitted power is exact, and the counts of paths followed are what the share asks.
#[test]
fn the_roulette_reflects_the_fresnel_fraction_on_average() {
    let (scene, floor, wall, _) = scene();
    let r = reflectance(60f64.to_radians());
    let share = 0.5;
    let photons = 50_000;
    let options = TraceOptions::default().photons(photons);
    let traced = trace_photons(&scene, &options).unwrap();
    let stats = traced.stats;
    let on = |object: ObjectId| -> (DVec3, usize) {
        let mut sum = DVec3::ZERO;
        let mut count = 0;
        for p in traced.photons.iter().filter(|p| p.object == object) {
            sum += p.power.as_dvec3();
            count += 1;
        }
        (sum, count)
    };
    let incident = stats.emitted_power.as_dvec3();
    let ((reflected, followed), (transmitted, _)) = (on(wall), on(floor));
    // Each ray follows its reflection with chance q = R / share.
    let n = stats.emitted as f64;
    let q = r / share;
    let sigma = (n * q * (1.0 - q)).sqrt();
    assert!(
        (followed as f64 - n * q).abs() < 4.0 * sigma,
        "{followed} followed of {n}, expected {}",
        n * q
    );
    assert_eq!(stats.branches, followed);
    for c in 0..3 {
        // The followed photons' power is their count times `share` of a ray's.
        let relative = 4.0 * sigma / (n * q);
        assert!(
            (reflected[c] / incident[c] / r - 1.0).abs() < relative,
            "channel {c}: reflected {} of {}, R = {r}",
            reflected[c],
            incident[c]
        );
        assert!(
            (transmitted[c] / incident[c] - (1.0 - r)).abs() < 1e-4,
            "channel {c}: transmitted {} of {}, T = {}",
            transmitted[c],
            incident[c],
            1.0 - r
        );
    }
    // Nothing counted as reflected and lost: the roulette's choices carry it.
    assert_eq!(stats.reflected_power, Vec3::ZERO);
}

#[test]
fn flat_water_reflects_the_fresnel_fraction_and_transmits_the_rest() {
    let (scene, floor, wall, d) = scene();
    let r = reflectance(60f64.to_radians());
    // Every reflection split: exact parts.
    let options = TraceOptions::default()
        .photons(50_000)
        .reflection_roulette(0.0);
    let traced = trace_photons(&scene, &options).unwrap();
    let stats = traced.stats;
    let on = |object: ObjectId| -> DVec3 {
        traced
            .photons
            .iter()
            .filter(|p| p.object == object)
            .map(|p| p.power.as_dvec3())
            .sum()
    };
    let incident = stats.emitted_power.as_dvec3();
    let (reflected, transmitted) = (on(wall), on(floor));
    for c in 0..3 {
        assert!(
            (reflected[c] / incident[c] - r).abs() < 1e-4 * r,
            "channel {c}: reflected {} of {}, R = {r}",
            reflected[c],
            incident[c]
        );
        assert!(
            ((reflected[c] + transmitted[c]) / incident[c] - 1.0).abs() < 1e-4,
            "channel {c}: {} + {} of {}",
            reflected[c],
            transmitted[c],
            incident[c]
        );
    }
    // Every ray split once; the reflected photons go along the mirror direction.
    assert_eq!(stats.branches, stats.emitted);
    assert_eq!(stats.stored, 2 * stats.emitted);
    let mirror = Vec3::new(d.x, d.y, -d.z);
    assert!(
        traced
            .photons
            .iter()
            .filter(|p| p.object == wall)
            .all(|p| (p.direction - mirror).length() < 1e-5)
    );
    // Without reflections the reflected part is counted, not followed.
    let alone = trace_photons(
        &scene,
        &TraceOptions::default().photons(50_000).reflections(0),
    )
    .unwrap()
    .stats;
    assert!(
        (alone.reflected_power.as_dvec3() / incident - r)
            .abs()
            .max_element()
            < 1e-4 * r
    );
    // Beams carry the same parts.
    let beams = trace_beams(
        &scene,
        &TraceOptions::default(),
        &BeamOptions::default().cells(20_000),
    )
    .unwrap();
    let beam_on = |object: ObjectId| -> DVec3 {
        beams
            .beams
            .iter()
            .filter(|b| b.object == object)
            .map(|b| b.power.as_dvec3())
            .chain(
                beams
                    .photons
                    .iter()
                    .filter(|p| p.object == object)
                    .map(|p| p.power.as_dvec3()),
            )
            .sum()
    };
    let emitted = beams.stats.emitted_power.as_dvec3();
    let (reflected, transmitted) = (beam_on(wall), beam_on(floor));
    assert!(
        (reflected / emitted - r).abs().max_element() < 1e-3 * r,
        "beams: reflected {reflected} of {emitted}, R = {r}"
    );
    assert!(
        ((reflected + transmitted) / emitted - 1.0)
            .abs()
            .max_element()
            < 1e-3
    );
}
