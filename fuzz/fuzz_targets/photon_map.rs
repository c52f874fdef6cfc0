//! Photon maps over hostile positions, queried with hostile points, counts and radii.
#![no_main]

use arbitrary::Arbitrary;
use caustics::photon_map::PhotonMap;
use caustics::scene::{Material, Scene, surfaces};
use caustics::trace::Photon;
use glam::{Vec2, Vec3};
use libfuzzer_sys::fuzz_target;

#[derive(Arbitrary, Debug)]
struct Input {
    positions: Vec<([f32; 3], u8)>,
    queries: Vec<([f32; 3], u16, f32)>,
}

fuzz_target!(|input: Input| {
    let mut scene = Scene::new();
    let ids: Vec<_> = (0..3)
        .map(|_| scene.add_object(surfaces::rectangle(Vec2::ZERO, Vec2::ONE, 0.0, Material::receiver()).unwrap()))
        .collect();
    let photons: Vec<Photon> = input
        .positions
        .iter()
        .take(4096)
        .map(|(p, o)| Photon { position: Vec3::from_array(*p), direction: Vec3::NEG_Z, power: Vec3::ONE, object: ids[usize::from(*o) % 3], element: 0 })
        .collect();
    let Ok(map) = PhotonMap::build(photons) else { return };
    for (q, k, r) in input.queries.iter().take(16) {
        let q = Vec3::from_array(*q);
        let (near, radius) = map.nearest(q, usize::from(*k % 64));
        assert!(near.len() <= usize::from(*k % 64));
        assert!(!radius.is_nan() && radius >= 0.0);
        for n in &near {
            assert!(n.distance >= 0.0);
        }
        let _ = map.nearest_on(ids[0], q, usize::from(*k % 64), *r);
        for n in map.within(q, *r) {
            assert!(n.distance <= *r, "{} > {r}", n.distance);
        }
    }
});
