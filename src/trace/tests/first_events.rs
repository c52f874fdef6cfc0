//! The memo of a directional light's first events
//! ([`FirstEvents`](crate::trace::layer::FirstEvents)) on every specular kind: conductors and
//! receiving conductors met first take their memoised event, which must be the one computed at
//! the hit.

use super::accelerators::displaced_field;
use crate::scene::{Conductor, DirectionalLight, Material, Object, Receiver, Scene, surfaces};
use crate::trace::{Acceleration, Normals, TraceOptions, trace_photons};
use glam::{Vec2, Vec3};

/// A gold height field under a glass pane, over a copper floor that also receives, under lights
/// from several sides: a whole trace with the light's own structures (its first events
/// memoised) is the brute-force trace, which computes every event, bit for bit.
#[test]
fn memoised_first_events_of_every_material_match_computed_ones() {
    let heights = [0.3, -0.2, 0.5, -0.4, 0.1, 0.0, -0.5];
    let (positions, polygons) = displaced_field(6, 0.3, &heights, (0.0, 0.6), Vec3::ZERO);
    let mut scene = Scene::new();
    let gold = Material::Conductor(Conductor::gold());
    scene.add_object(Object::new(positions, polygons, gold).unwrap());
    let glass = Material::refractive(1.5).unwrap();
    scene.add_object(surfaces::rectangle(Vec2::splat(-0.6), Vec2::splat(0.4), 1.5, glass).unwrap());
    let copper = Material::ReceivingConductor(Conductor::copper(), Receiver::new());
    scene.add_object(
        surfaces::rectangle(Vec2::splat(-4.0), Vec2::splat(4.0), -1.0, copper).unwrap(),
    );
    for (x, y) in [(0.0, 0.0), (0.7, -0.3), (-1.2, 0.9)] {
        let mut lit = scene.clone();
        lit.add_light(DirectionalLight::new(Vec3::new(x, y, -1.0), Vec3::ONE).unwrap());
        let options = TraceOptions::default()
            .photons(4_000)
            .normals(Normals::Flat);
        let own = trace_photons(&lit, &options.acceleration(Acceleration::PerLight)).unwrap();
        let brute = trace_photons(&lit, &options.acceleration(Acceleration::BruteForce)).unwrap();
        assert!(!own.photons.is_empty(), "light ({x}, {y}) stores nothing");
        assert!(
            own == brute,
            "light ({x}, {y}): {:?} against {:?}",
            own.stats,
            brute.stats
        );
    }
}
