//! The flux beams land, for every kind of light and both starts, against closed forms: a
//! square pane of water (one flat interface) over a floor that catches all it transmits, lit by
//! a sun (a direction, and a disc), a point light, and spots with a smooth and a hard edge.
//! Whatever the cells, beams carry the light's exact power through the pane times its exact
//! Fresnel transmittance, up to the rounding of the corner rays' transmittances: within 0.05%.

use caustics::Rgb;
use caustics::scene::{DirectionalLight, Light, Material, PointLight, Scene, SpotLight, surfaces};
use caustics::trace::{BeamOptions, BeamStart, TraceOptions, trace_beams};
use glam::{DVec3, Vec2, Vec3};

/// The pane's half side, its height, and its index.
const HALF: f64 = 1.0;
const HEIGHT: f64 = 1.0;
const IOR: f64 = 1.33;

/// The fraction of unpolarised light air passes into water at incidence `cos_i`.
fn transmittance(cos_i: f64) -> f64 {
    let eta = 1.0 / IOR;
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i);
    let cos_t = (1.0 - sin2_t).sqrt();
    let rs = (cos_i - IOR * cos_t) / (cos_i + IOR * cos_t);
    let rp = (IOR * cos_i - cos_t) / (IOR * cos_i + cos_t);
    1.0 - 0.5 * (rs * rs + rp * rp)
}

fn scene(light: impl Into<Light>) -> Scene {
    let mut scene = Scene::new();
    let half = Vec2::splat(HALF as f32);
    scene.add_object(
        surfaces::rectangle(
            -half,
            half,
            HEIGHT as f32,
            Material::refractive(IOR as f32).unwrap(),
        )
        .unwrap(),
    );
    scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-30.0),
            Vec2::splat(30.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    scene.add_light(light);
    scene
}

/// What a lamp at `position` of intensity `intensity` sends through the pane, transmitted: the
/// integral over the pane of `I f T cos / r^2` by the midpoint rule on `n x n` squares (the
/// integrand is smooth: `falloff` has no edge on the pane).
fn lamp_through_pane(position: DVec3, intensity: f64, falloff: impl Fn(DVec3) -> f64) -> f64 {
    let n = 1500;
    let h = 2.0 * HALF / n as f64;
    let mut sum = 0.0;
    for j in 0..n {
        for i in 0..n {
            let p = DVec3::new(
                -HALF + (i as f64 + 0.5) * h,
                -HALF + (j as f64 + 0.5) * h,
                HEIGHT,
            );
            let d = p - position;
            let r2 = d.length_squared();
            let d = d / r2.sqrt();
            let cos = -d.z;
            sum += falloff(d) * transmittance(cos) * cos / r2;
        }
    }
    intensity * sum * h * h
}

/// What a spot straight down from above the pane's centre sends through it, transmitted, its
/// cone wholly on the pane: `2 pi I` times the integral over the angle of `f T sin`, by
/// Simpson's rule on each side of the inner angle (where a smooth falloff's second derivative
/// jumps).
fn spot_through_pane(intensity: f64, inner: f64, outer: f64) -> f64 {
    let falloff = |theta: f64| {
        let (ci, co, c) = (inner.cos(), outer.cos(), theta.cos());
        if c >= ci {
            1.0
        } else if c <= co {
            0.0
        } else {
            let t = (c - co) / (ci - co);
            t * t * (3.0 - 2.0 * t)
        }
    };
    let integrand = |theta: f64| falloff(theta) * transmittance(theta.cos()) * theta.sin();
    let simpson = |a: f64, b: f64| {
        let n = 20_000;
        let h = (b - a) / n as f64;
        let mut s = integrand(a) + integrand(b);
        for k in 1..n {
            s += integrand(a + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
        }
        s * h / 3.0
    };
    2.0 * std::f64::consts::PI * intensity * (simpson(0.0, inner) + simpson(inner, outer))
}

/// The power the beams of `scene` land, both starts, at each of `cells`, each within 0.05% of
/// `exact`.
fn lands(what: &str, scene: &Scene, exact: f64, cells: &[usize]) {
    for start in [BeamStart::Elements, BeamStart::Cells] {
        for &n in cells {
            let beams = BeamOptions::default().cells(n).start(start);
            let traced = trace_beams(scene, &TraceOptions::default(), &beams).unwrap();
            let landed: f64 = traced
                .beams
                .iter()
                .map(|b| f64::from(b.power.x))
                .chain(traced.photons.iter().map(|p| f64::from(p.power.x)))
                .sum();
            let off = landed / exact - 1.0;
            eprintln!(
                "{what}, {start:?}, {n} cells: {:+.5}%, {} rays",
                100.0 * off,
                traced.rays
            );
            assert!(
                off.abs() < 5e-4,
                "{what}, {start:?}, {n} cells: {landed} W landed against {exact} W ({:+.4}%)",
                100.0 * off
            );
        }
    }
}

const CELLS: [usize; 4] = [16, 100, 1_000, 10_000];

#[test]
fn a_sun_lands_its_exact_flux_through_a_pane_at_any_cells() {
    let d = DVec3::new(0.3, 0.1, -1.0).normalize();
    let e = 1000.0;
    let exact = e * (2.0 * HALF).powi(2) * -d.z * transmittance(-d.z);
    let sun = DirectionalLight::new(d.as_vec3(), Rgb::splat(e as f32)).unwrap();
    lands("a parallel sun", &scene(sun), exact, &CELLS);
    // The sun's disc (0.53 degrees) changes the incidence by less than the tolerance's worth.
    let disc = sun
        .with_angular_diameter(DirectionalLight::SUN_ANGULAR_DIAMETER)
        .unwrap();
    lands("the sun's disc", &scene(disc), exact, &CELLS);
}

#[test]
fn a_point_light_lands_its_exact_flux_through_a_pane_at_any_cells() {
    let position = DVec3::new(0.3, -0.2, 2.5);
    let i = 50.0;
    let exact = lamp_through_pane(position, i, |_| 1.0);
    let lamp = PointLight::new(position.as_vec3(), Vec3::splat(i as f32)).unwrap();
    lands("a point light", &scene(lamp), exact, &CELLS);
}

#[test]
fn spots_land_their_exact_flux_through_a_pane_at_any_cells() {
    let position = Vec3::new(0.0, 0.0, 2.5);
    let i = 50.0;
    // Both cones end on the pane: tan(0.5) 1.5 m = 0.82 m from its centre.
    for (inner, outer) in [(0.3, 0.5), (0.45, 0.45)] {
        let exact = spot_through_pane(i, inner, outer);
        let spot = SpotLight::new(
            position,
            Vec3::NEG_Z,
            Vec3::splat(i as f32),
            inner as f32,
            outer as f32,
        )
        .unwrap();
        lands(
            &format!("a spot of {inner} to {outer} rad"),
            &scene(spot),
            exact,
            &CELLS,
        );
    }
}
