//! A sun's disc traced as beams: one grid along the disc's centre, each beam spread by the
//! disc's image where it lands, against the disc traced direction by direction (a parallel
//! light per direction of it, each its share of the irradiance), over faceted water whose
//! caustics have sharp edges for the disc to blur.

use caustics::bake::{BakeOptions, bake_texture};
use caustics::photon_map::PhotonMap;
use caustics::scene::{DirectionalLight, Material, ObjectId, Scene, surfaces};
use caustics::trace::{BeamOptions, TraceOptions, trace_beams};
use glam::{Vec2, Vec3};

use crate::common;

/// The sun's direction (a little off the vertical) and its irradiance across it.
const SUN: Vec3 = Vec3::new(0.15, -0.1, -1.0);
const IRRADIANCE: f32 = 1000.0;
const TEXELS: u32 = 96;

/// Faceted water (12 x 12 quads of a bumpy height field, flat normals) 1.5 above a floor wide
/// enough to catch every caustic of the disc, lit by `lights`.
fn scene(lights: Vec<DirectionalLight>) -> (Scene, ObjectId) {
    let mut scene = Scene::new();
    let water = surfaces::height_field(
        12,
        12,
        Vec2::splat(-1.0),
        Vec2::splat(1.0),
        |x, y| 1.5 + 0.06 * (3.1 * x).sin() * (2.3 * y + 0.4).cos() + 0.03 * (5.0 * y).sin(),
        Material::refractive(1.33).unwrap(),
    )
    .unwrap();
    scene.add_object(water);
    let floor = scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-2.0),
            Vec2::splat(2.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    for l in lights {
        scene.add_light(l);
    }
    (scene, floor)
}

/// The floor's texture from beams of `scene` at `cells` cells.
fn bake(scene: &Scene, floor: ObjectId, cells: usize) -> Vec<f64> {
    let traced = trace_beams(
        scene,
        &TraceOptions::default(),
        &BeamOptions::default().cells(cells),
    )
    .unwrap();
    let map = PhotonMap::build_beams(traced).unwrap();
    let bake = BakeOptions::default().resolution(TEXELS, TEXELS);
    let texture = bake_texture(scene, floor, &map, &bake).unwrap();
    texture
        .image()
        .pixels()
        .map(|p| f64::from(p.0[0]))
        .collect()
}

/// A disc of `diameter` radians as `n` parallel lights over it: directions spread evenly in
/// solid angle over its cap on a sunflower spiral, each with the same irradiance across
/// itself, together `IRRADIANCE` across the axis.
fn directions(diameter: f32, n: usize) -> Vec<DirectionalLight> {
    let d = SUN.normalize().as_dvec3();
    let u = d.cross(glam::DVec3::Z).normalize();
    let v = d.cross(u);
    let cos_rim = (0.5 * f64::from(diameter)).cos();
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let cosines: Vec<f64> = (0..n)
        .map(|k| 1.0 - (k as f64 + 0.5) / n as f64 * (1.0 - cos_rim))
        .collect();
    let across: f64 = cosines.iter().sum();
    cosines
        .iter()
        .enumerate()
        .map(|(k, &cos)| {
            let sin = (1.0 - cos * cos).sqrt();
            let phi = k as f64 * golden;
            let dk = d * cos + (u * phi.cos() + v * phi.sin()) * sin;
            let e = f64::from(IRRADIANCE) / across;
            DirectionalLight::new(dk.as_vec3(), Vec3::splat(e as f32)).unwrap()
        })
        .collect()
}

/// A 6 degree sun and a 0.53 degree one: beams of the disc's centre spread by its image bake
/// what 128 parallel lights over the disc bake (each traced as beams), within 0.6% RMS (the
/// reference's own sampling of the disc is part of that), while a parallel sun is at least 5
/// times further off; the disc lands the parallel sun's flux.
#[test]
fn a_sun_disc_s_beams_bake_the_disc_traced_direction_by_direction() {
    let cells = 20_000;
    let sun = DirectionalLight::new(SUN, Vec3::splat(IRRADIANCE)).unwrap();
    let (parallel_scene, floor) = scene(vec![sun]);
    let parallel = bake(&parallel_scene, floor, cells);
    for degrees in [6.0f32, 0.53] {
        let diameter = degrees.to_radians();
        let (disc_scene, _) = scene(vec![sun.with_angular_diameter(diameter).unwrap()]);
        let disc = bake(&disc_scene, floor, cells);
        let n = 128;
        let (reference_scene, _) = scene(directions(diameter, n));
        // Each direction a grid of its own share of the cells: the same cells per direction.
        let reference = bake(&reference_scene, floor, n * cells);
        let error = common::relative_rms(&disc, &reference);
        let unblurred = common::relative_rms(&parallel, &reference);
        assert!(
            error < 0.006 && error * 5.0 < unblurred,
            "{degrees} degrees: the disc's beams {error} off, the parallel sun {unblurred}"
        );
        let flux = |t: &[f64]| t.iter().sum::<f64>();
        assert!(
            (flux(&disc) / flux(&parallel) - 1.0).abs() < 1e-5,
            "{degrees} degrees: flux {} against the parallel sun's {}",
            flux(&disc),
            flux(&parallel)
        );
    }
}

/// A disc's beams, traced and baked, are the same bits at any thread count.
#[test]
fn a_sun_disc_s_beams_bake_the_same_bits_at_any_thread_count() {
    let sun = DirectionalLight::new(SUN, Vec3::splat(IRRADIANCE))
        .unwrap()
        .with_angular_diameter(4f32.to_radians())
        .unwrap();
    let (scene, floor) = scene(vec![sun]);
    let at = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| bake(&scene, floor, 3_000))
    };
    let one: Vec<u64> = at(1).iter().map(|v| v.to_bits()).collect();
    for threads in [2, 3] {
        let many: Vec<u64> = at(threads).iter().map(|v| v.to_bits()).collect();
        assert!(one == many, "{threads} threads");
    }
}
