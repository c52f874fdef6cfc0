//! Whole traces give the same photons with every accelerator (the structures themselves are
//! checked against brute force, ray by ray, by the crate's own tests).

use caustics::scene::{Material, ObjectId, Scene, surfaces};
use caustics::trace::{Acceleration, ElementTest, Normals, TraceOptions, trace_photons};
use glam::{Vec2, Vec3};

/// Whole traces give the same photons, bit for bit, with every accelerator and both normals.
#[test]
fn traces_are_the_same_with_every_accelerator() {
    let mut scene = Scene::new();
    let water = surfaces::height_field(
        20,
        20,
        Vec2::splat(-2.0),
        Vec2::splat(2.0),
        |x, y| 1.0 + 0.05 * (3.0 * x + 1.0).sin() * (2.0 * y).cos(),
        Material::refractive(1.33).unwrap(),
    )
    .unwrap();
    scene.add_object(water);
    scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-3.0),
            Vec2::splat(3.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    scene.add_light(
        caustics::scene::DirectionalLight::new(Vec3::new(0.3, -0.2, -1.0), Vec3::ONE).unwrap(),
    );
    for normals in [Normals::Flat, Normals::Interpolated] {
        for test in [ElementTest::Paper, ElementTest::Watertight] {
            let options = TraceOptions::default()
                .photons(20_000)
                .normals(normals)
                .element_test(test);
            let reference = trace_photons(&scene, &options.acceleration(Acceleration::BruteForce))
                .unwrap()
                .photons;
            assert!(reference.len() > 15_000);
            for a in [
                Acceleration::Auto,
                Acceleration::PerLight,
                Acceleration::Bvh,
            ] {
                let p = trace_photons(&scene, &options.acceleration(a))
                    .unwrap()
                    .photons;
                assert!(p == reference, "{a:?} {normals:?} {test:?}");
            }
        }
    }
    let _ = ObjectId::index;
}
