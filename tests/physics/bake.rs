//! The gather of `bake_texture`: front-facing photons only, the reach and the minimum count.

use caustics::bake::{BakeOptions, bake_texture};
use caustics::photon_map::PhotonMap;
use caustics::scene::{Material, ObjectId, Scene, surfaces};
use caustics::trace::Photon;
use glam::{Vec2, Vec3};

/// A 1 m x 1 m floor, and photons on a regular 200 x 200 lattice over it, each of power
/// 1e-4 W (1 W/m^2 in all).
fn floor_with_lattice(direction: impl Fn(usize) -> Vec3) -> (Scene, ObjectId, Vec<Photon>) {
    let mut scene = Scene::new();
    let floor = scene
        .add_object(surfaces::rectangle(Vec2::ZERO, Vec2::ONE, 0.0, Material::receiver()).unwrap());
    let n = 200;
    let photons = (0..n * n)
        .map(|i| Photon {
            position: Vec3::new(
                ((i % n) as f32 + 0.5) / n as f32,
                ((i / n) as f32 + 0.5) / n as f32,
                0.0,
            ),
            direction: direction(i),
            power: Vec3::splat(1.0 / (n * n) as f32),
            object: floor,
            element: 0,
        })
        .collect();
    (scene, floor, photons)
}

#[test]
fn back_facing_photons_take_no_place_among_the_k() {
    let options = BakeOptions::default().resolution(8, 8).neighbours(32);
    // All photons arrive from above.
    let (scene, floor, down) = floor_with_lattice(|_| Vec3::NEG_Z);
    let reference = bake_texture(
        &scene,
        floor,
        &PhotonMap::build(down.clone()).unwrap(),
        &options,
    )
    .unwrap();
    // The same, plus as many photons arriving from below (at the back) interleaved at the same
    // places, shifted by a quarter of the spacing.
    let mut both = down;
    let (_, _, mut up) = floor_with_lattice(|_| Vec3::Z);
    for p in &mut up {
        p.position += Vec3::new(0.25 / 200.0, 0.25 / 200.0, 0.0);
    }
    both.extend(up);
    let mixed = bake_texture(&scene, floor, &PhotonMap::build(both).unwrap(), &options).unwrap();
    assert_eq!(reference.image().as_raw(), mixed.image().as_raw());
    // 1 W/m^2 on a white Lambertian floor: 1/pi, within the lattice's k-NN error.
    let centre = reference.texel(4, 4).x;
    assert!(
        (centre * std::f32::consts::PI - 1.0).abs() < 0.05,
        "{centre}"
    );
}

#[test]
fn texels_without_enough_photons_in_reach_are_zero() {
    // Photons only on the left half of the floor.
    let (scene, floor, photons) = floor_with_lattice(|_| Vec3::NEG_Z);
    let left: Vec<Photon> = photons.into_iter().filter(|p| p.position.x < 0.5).collect();
    let map = PhotonMap::build(left).unwrap();
    let tex = bake_texture(
        &scene,
        floor,
        &map,
        &BakeOptions::default().resolution(16, 16).max_radius(0.05),
    )
    .unwrap();
    for y in 0..16 {
        // Texel centres at x = (i + 0.5) / 16: columns 9 and up are over 0.05 from the lit half.
        for x in 9..16 {
            assert_eq!(tex.texel(x, y), Vec3::ZERO, "texel {x},{y}");
        }
        for x in 0..7 {
            assert!(tex.texel(x, y).x > 0.0, "texel {x},{y}");
        }
    }
}

#[test]
fn attenuation_scales_linearly() {
    let (scene, floor, photons) = floor_with_lattice(|_| Vec3::NEG_Z);
    let map = PhotonMap::build(photons).unwrap();
    let a = bake_texture(
        &scene,
        floor,
        &map,
        &BakeOptions::default().resolution(8, 8),
    )
    .unwrap();
    let b = bake_texture(
        &scene,
        floor,
        &map,
        &BakeOptions::default().resolution(8, 8).attenuation(2.5),
    )
    .unwrap();
    for (x, y) in a.image().as_raw().iter().zip(b.image().as_raw()) {
        assert!((y - 2.5 * x).abs() <= 1e-6 * y.abs());
    }
}
