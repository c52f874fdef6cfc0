//! The slowest beam traces the options admit, timed: each trace's rays and rays per second, the
//! figures that choose `TraceOptions::MAX_BEAM_RAYS`. Minutes long:
//!
//! ```sh
//! cargo run --release -p caustics-benches --example beam_time [spheres|disc|jagged]
//! ```
//! `DISC=<n>` sets the sun disc's directions (default `DirectionalLight::MAX_DISC_DIRECTIONS`).

use std::time::Instant;

use caustics::scene::{DirectionalLight, Material, Scene, surfaces};
use caustics::trace::{BeamOptions, TraceOptions, trace_beams};
use caustics_examples::shapes;
use glam::{Vec2, Vec3};

fn floor(scene: &mut Scene) {
    scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-3.0),
            Vec2::splat(3.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
}

fn spheres() -> Scene {
    let mut scene = spheres_unlit();
    scene.add_light(DirectionalLight::new(Vec3::new(0.2, 0.1, -1.0), Vec3::splat(1000.0)).unwrap());
    scene
}

fn spheres_unlit() -> Scene {
    let mut scene = Scene::new();
    let glass = Material::refractive(1.5).unwrap();
    scene.add_object(shapes::icosphere(
        3,
        Vec3::new(-0.3, 0.0, 1.0),
        0.6,
        glass.clone(),
    ));
    scene.add_object(shapes::icosphere(3, Vec3::new(0.3, 0.1, 1.1), 0.6, glass));
    floor(&mut scene);
    scene
}

fn jagged(n: u32) -> Scene {
    let mut scene = Scene::new();
    scene.add_object(
        surfaces::height_field(
            n,
            n,
            Vec2::splat(-1.0),
            Vec2::splat(1.0),
            |x, y| 1.0 + 0.1 * (97.0 * x).sin() * (83.0 * y).cos() + 0.05 * (311.0 * x * y).sin(),
            Material::refractive(1.5).unwrap(),
        )
        .unwrap(),
    );
    floor(&mut scene);
    scene
        .add_light(DirectionalLight::new(Vec3::new(0.2, -0.1, -1.0), Vec3::splat(1000.0)).unwrap());
    scene
}

fn time(name: &str, scene: &Scene, beams: &BeamOptions) {
    let start = Instant::now();
    let got = trace_beams(scene, &TraceOptions::default(), beams);
    let s = start.elapsed().as_secs_f64();
    match got {
        Ok(t) => println!(
            "{name}: {} cells, {} rays, {} beams, {} photons in {s:.1} s: {:.0} rays/s",
            t.cells,
            t.rays,
            t.beams.len(),
            t.photons.len(),
            t.rays as f64 / s
        ),
        Err(e) => println!("{name}: {e} after {s:.1} s"),
    }
}

fn time_intersecting_spheres() {
    time("spheres", &spheres(), &BeamOptions::default().cells(4_000));
}

fn time_sun_disc() {
    let mut scene = spheres_unlit();
    let light = DirectionalLight::new(Vec3::new(0.2, 0.1, -1.0), Vec3::splat(1000.0))
        .unwrap()
        .with_angular_diameter(DirectionalLight::SUN_ANGULAR_DIAMETER)
        .unwrap()
        .with_disc_directions(
            std::env::var("DISC")
                .ok()
                .and_then(|s| s.parse().ok())
                .unwrap_or(DirectionalLight::MAX_DISC_DIRECTIONS),
        )
        .unwrap();
    scene.add_light(light);
    time("disc", &scene, &BeamOptions::default().cells(100_000));
}

fn time_jagged_subdivided() {
    time(
        "jagged",
        &jagged(256),
        &BeamOptions::default().cells(2_000).subdivisions(8),
    );
}

fn main() {
    let which = std::env::args().nth(1);
    let run = |name: &str| which.as_deref().is_none_or(|w| w == name);
    if run("spheres") {
        time_intersecting_spheres();
    }
    if run("disc") {
        time_sun_disc();
    }
    if run("jagged") {
        time_jagged_subdivided();
    }
}
