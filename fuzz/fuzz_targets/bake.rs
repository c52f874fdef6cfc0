//! Baking hostile photons with hostile options: `Ok` with finite, non-negative texels, or an `Error`;
//! texel-coherent and per-texel gathering agree bit for bit.
#![no_main]

use arbitrary::Arbitrary;
use caustics::bake::{BakeOptions, Estimator, bake_texture};
use caustics::photon_map::PhotonMap;
use caustics::scene::{Material, Scene, surfaces};
use caustics::trace::Photon;
use glam::{Vec2, Vec3};
use libfuzzer_sys::fuzz_target;

#[derive(Arbitrary, Debug)]
struct Input {
    photons: Vec<([f32; 3], [f32; 3], [f32; 3])>,
    width: u8,
    height: u8,
    k: u8,
    attenuation: f32,
    min_photons: Option<u8>,
    max_radius: Option<f32>,
    estimator: u8,
    splat_radius: Option<f32>,
    on_floor: bool,
    extent: [f32; 4],
}

fuzz_target!(|input: Input| {
    let mut scene = Scene::new();
    let (lo, hi) = (Vec2::new(input.extent[0], input.extent[1]), Vec2::new(input.extent[2], input.extent[3]));
    let Ok(floor) = surfaces::rectangle(lo, hi, 0.0, Material::receiver()) else { return };
    let floor = scene.add_object(floor);
    let photons: Vec<Photon> = input
        .photons
        .iter()
        .take(2048)
        .map(|(p, d, w)| {
            // Mostly on the floor's plane (a planar photon map, gathered in tiles), or anywhere.
            let mut position = Vec3::from_array(*p);
            if input.on_floor {
                position.z = 0.0;
            }
            Photon { position, direction: Vec3::from_array(*d), power: Vec3::from_array(*w), object: floor, element: 0 }
        })
        .collect();
    let Ok(map) = PhotonMap::build(photons) else { return };
    let mut options = BakeOptions::default()
        .resolution(u32::from(input.width % 40), u32::from(input.height % 40))
        .neighbours(usize::from(input.k % 40))
        .attenuation(input.attenuation)
        .estimator(match input.estimator % 4 {
            0 => Estimator::Paper,
            1 => Estimator::BoundaryCorrected,
            2 => Estimator::Splat,
            _ => Estimator::Auto,
        });
    if let Some(r) = input.splat_radius {
        options = options.splat_radius(r);
    }
    if let Some(m) = input.min_photons {
        options = options.min_photons(usize::from(m));
    }
    if let Some(r) = input.max_radius {
        options = options.max_radius(r);
    }
    let tiled = bake_texture(&scene, floor, &map, &options);
    let alone = bake_texture(&scene, floor, &map, &options.coherent(false));
    match (&tiled, &alone) {
        (Ok(a), Ok(b)) => {
            assert!(a.image().as_raw().iter().all(|v| v.is_finite() && *v >= 0.0));
            let same = a.image().as_raw().iter().zip(b.image().as_raw()).all(|(x, y)| x.to_bits() == y.to_bits());
            assert!(same, "tiles and per-texel gathering differ");
        }
        (Err(a), Err(b)) => assert_eq!(format!("{a}"), format!("{b}")),
        _ => panic!("one gathering failed, the other did not: {:?} / {:?}", tiled.is_ok(), alone.is_ok()),
    }
});
