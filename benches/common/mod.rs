//! The benchmark scene, the pool of `examples/pool.rs` with a water grid of `quads^2` quads, and
//! the settings every bench shares.
#![allow(dead_code)] // each bench uses its own part

use std::time::Duration;

use caustics::photon_map::PhotonMap;
use caustics::scene::{DirectionalLight, Material, ObjectId, Scene, surfaces};
use caustics::trace::{Photon, TraceOptions, trace_photons};
use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion, SamplingMode};
use glam::{Vec2, Vec3};

pub fn pool(quads: u32) -> (Scene, ObjectId) {
    let mut scene = Scene::new();
    let half = Vec2::splat(5.0);
    let water = surfaces::height_field(
        quads,
        quads,
        -half,
        half,
        |x, y| {
            2.0 + 0.03 * (3.9 * x + 1.2 * y).sin()
                + 0.022 * (1.8 * y - 5.5 * x + 1.3).sin()
                + 0.015 * (7.8 * x - 4.0 * y + 2.1).sin()
        },
        Material::refractive(1.33).unwrap(),
    )
    .unwrap();
    scene.add_object(water);
    let floor =
        scene.add_object(surfaces::rectangle(-half, half, 0.0, Material::receiver()).unwrap());
    scene.add_light(
        DirectionalLight::new(Vec3::new(0.08, 0.04, -1.0), Vec3::splat(1000.0)).unwrap(),
    );
    (scene, floor)
}

/// `n` photons traced through `scene` with the default options.
pub fn photons(scene: &Scene, n: usize) -> Vec<Photon> {
    trace_photons(scene, &TraceOptions::default().photons(n))
        .unwrap()
        .photons
}

/// The photon map of `n` photons traced through `scene`.
pub fn map(scene: &Scene, n: usize) -> PhotonMap {
    PhotonMap::build(photons(scene, n)).unwrap()
}

/// A benchmark group kept short: 10 samples of one iteration each (flat sampling, since one
/// iteration of the large sizes takes a second or more), half a second of warm-up.
pub fn group<'a>(c: &'a mut Criterion, name: &str) -> BenchmarkGroup<'a, WallTime> {
    let mut g = c.benchmark_group(name);
    g.sample_size(10)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2));
    g
}
