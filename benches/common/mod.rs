//! The benchmark scene: the pool of `examples/pool.rs` with a water grid of `quads^2` quads.

use caustics::scene::{DirectionalLight, Material, ObjectId, Scene, surfaces};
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
