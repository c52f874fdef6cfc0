//! A light's rays cover each refractive object's own footprint: objects apart get a grid each,
//! so almost no ray lands on the floor between them, and objects whose footprints overlap share
//! one grid, so no part of the light is emitted twice.

use caustics::scene::{DirectionalLight, Material, Scene, surfaces};
use caustics::trace::{BeamOptions, TraceOptions, trace_beams, trace_photons};
use common::cuboid;
use glam::{Vec2, Vec3};

use crate::common;

fn scene_of(cubes: &[(Vec3, Vec3)], light: Vec3) -> Scene {
    let mut scene = Scene::new();
    for &(lo, hi) in cubes {
        scene.add_object(cuboid(lo, hi, Material::refractive(1.5).unwrap()));
    }
    scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-20.0),
            Vec2::splat(20.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    scene.add_light(DirectionalLight::new(light, Vec3::ONE).unwrap());
    scene
}

#[test]
fn two_glass_objects_apart_waste_almost_no_rays() {
    let cubes = [
        (Vec3::new(0.0, 0.0, 1.0), Vec3::new(1.0, 1.0, 2.0)),
        (Vec3::new(6.0, 4.0, 1.0), Vec3::new(7.0, 5.0, 2.0)),
    ];
    // Along an axis plane each cube's silhouette is a rectangle: its footprint is its shadow.
    for light in [
        Vec3::NEG_Z,
        Vec3::new(0.5, 0.0, -1.0),
        Vec3::new(0.0, -0.7, -1.0),
    ] {
        let scene = scene_of(&cubes, light);
        let options = TraceOptions::default().photons(40_000);
        let (_, stats) = trace_photons(&scene, &options).unwrap().into_parts();
        let wasted = stats.direct as f64 / stats.emitted as f64;
        assert!(
            wasted <= 0.05,
            "light {light}: {} of {} rays hit the floor directly",
            stats.direct,
            stats.emitted
        );
        let beams = trace_beams(
            &scene,
            &TraceOptions::default(),
            &BeamOptions::default().cells(4_000),
        )
        .unwrap();
        let landed = f64::from(beams.stats.stored_power.x);
        let photons = f64::from(stats.stored_power.x);
        assert!(
            (landed - photons).abs() <= 0.02 * photons,
            "light {light}: beams {landed} W, photons {photons} W"
        );
    }
}

#[test]
fn overlapping_footprints_share_one_grid() {
    // The second cube lies under the first along the light: one target, emitted once.
    let cubes = [
        (Vec3::new(0.0, 0.0, 3.0), Vec3::new(1.0, 1.0, 4.0)),
        (Vec3::new(0.5, 0.0, 1.0), Vec3::new(1.5, 1.0, 2.0)),
    ];
    let scene = scene_of(&cubes, Vec3::NEG_Z);
    let (_, stats) = trace_photons(&scene, &TraceOptions::default().photons(10_000))
        .unwrap()
        .into_parts();
    // The union's footprint is [0, 1.5] x [0, 1] under irradiance 1.
    let emitted = f64::from(stats.emitted_power.x);
    assert!((emitted - 1.5).abs() <= 1e-5, "{emitted} W emitted");
}
