//! Texel-coherent gathering (tiles of texels sharing one set of candidate photons) gives exactly
//! the bits of independent per-texel queries, for every estimator, on random photon sets.

use caustics::bake::{BakeOptions, Estimator, bake_texture};
use caustics::brdf::PaperCosine;
use caustics::photon_map::PhotonMap;
use caustics::scene::{Material, Object, Receiver, Scene, surfaces};
use caustics::trace::Photon;
use glam::{Vec2, Vec3};
use proptest::prelude::*;

/// A receiver in the plane `z = 0`: a rectangle, a triangle (texels off it cover no surface) or
/// a grid of several elements, or a square facing down.
fn receiver(kind: u8, cosine: bool) -> Object {
    let material = if cosine {
        Material::Receiver(Receiver::new().with_brdf(PaperCosine))
    } else {
        Material::receiver()
    };
    match kind {
        0 => surfaces::rectangle(Vec2::ZERO, Vec2::ONE, 0.0, material).unwrap(),
        1 => Object::new(
            vec![Vec3::ZERO, Vec3::X, Vec3::new(0.3, 1.0, 0.0)],
            [[0u32, 1, 2]],
            material,
        )
        .unwrap(),
        2 => surfaces::grid(3, 2, Vec2::ZERO, Vec2::ONE, |p| p.extend(0.0), material).unwrap(),
        // A ceiling: facing down, so the photons travelling up face it.
        _ => Object::new(
            vec![Vec3::ZERO, Vec3::Y, Vec3::ONE.with_z(0.0), Vec3::X],
            [[0u32, 1, 2, 3]],
            material,
        )
        .unwrap(),
    }
}

fn photon() -> impl Strategy<Value = (f32, f32, f32, f32, f32, u8)> {
    (
        -0.2f32..1.2,
        -0.2f32..1.2,
        -1.0f32..1.0,
        -1.0f32..1.0,
        0.0f32..2.0,
        0u8..6,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    #[test]
    fn tiles_equal_independent_queries(
        kind in 0u8..4,
        cosine in any::<bool>(),
        raw in proptest::collection::vec(photon(), 0..2500),
        clustered in proptest::collection::vec((0.3f32..0.32, 0.6f32..0.61), 0..300),
        width in 1u32..70,
        height in 1u32..70,
        k in 1usize..40,
        min_fraction in 0.0f32..1.0,
        reach in prop_oneof![Just(None), (0.01f32..2.0).prop_map(Some)],
        estimator in 0u8..4,
        splat_radius in prop_oneof![Just(None), (0.005f32..0.5).prop_map(Some)],
    ) {
        let mut scene = Scene::new();
        let object = scene.add_object(receiver(kind, cosine));
        let mut photons: Vec<Photon> = raw
            .iter()
            .map(|&(x, y, dx, dy, p, e)| Photon {
                position: Vec3::new(x, y, 0.0),
                // Mostly downwards, some upwards (back-facing for the receiver's front).
                direction: Vec3::new(dx, dy, if e == 0 { 0.5 } else { -1.0 }).normalize(),
                power: Vec3::new(p, 0.5 * p, 1.0),
                object,
                element: 0,
            })
            .collect();
        // A dense cluster (a bright caustic) and exact duplicates (equal distances).
        photons.extend(clustered.iter().map(|&(x, y)| Photon {
            position: Vec3::new(x, y, 0.0),
            direction: Vec3::NEG_Z,
            power: Vec3::ONE,
            object,
            element: 0,
        }));
        if let Some(&first) = photons.first() {
            photons.extend(std::iter::repeat_n(first, 20));
        }
        let map = PhotonMap::build(photons).unwrap();
        let mut options = BakeOptions::default()
            .resolution(width, height)
            .neighbours(k)
            .min_photons(((k as f32 * min_fraction) as usize).clamp(1, k))
            .estimator(match estimator {
                0 => Estimator::Paper,
                1 => Estimator::BoundaryCorrected,
                2 => Estimator::Splat,
                _ => Estimator::Auto,
            });
        if let Some(r) = reach {
            options = options.max_radius(r);
        }
        if let Some(r) = splat_radius {
            options = options.splat_radius(r);
        }
        let tiled = bake_texture(&scene, object, &map, &options);
        let alone = bake_texture(&scene, object, &map, &options.coherent(false));
        // An error (no texel reaching `min_photons` under `conserve_energy`) must be the same error.
        let (tiled, alone) = match (tiled, alone) {
            (Ok(tiled), Ok(alone)) => (tiled, alone),
            (tiled, alone) => {
                prop_assert_eq!(
                    tiled.map(|_| ()).map_err(|e| e.to_string()),
                    alone.map(|_| ()).map_err(|e| e.to_string())
                );
                return Ok(());
            }
        };
        let differ = tiled
            .image()
            .as_raw()
            .iter()
            .zip(alone.image().as_raw())
            .filter(|(a, b)| a.to_bits() != b.to_bits())
            .count();
        prop_assert_eq!(differ, 0, "{} of {} values differ", differ, tiled.image().as_raw().len());
    }
}

/// At the pool's sizes (one million photons, 512 x 512, k = 16) the tiles give the same bits.
#[test]
fn tiles_equal_independent_queries_at_full_size() {
    let mut scene = Scene::new();
    let floor = scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-5.0),
            Vec2::splat(5.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    // A caustic-like density: photons bunched along curves, from a hash of the index.
    let n = 1_000_000u64;
    let photons: Vec<Photon> = (0..n)
        .map(|i| {
            let h = |s: u64| {
                let mut z = i.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(s);
                z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
                z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
                ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
            };
            let (u, v) = (h(1), h(2));
            let bend = 0.15 * (9.0 * v).sin() * h(3);
            Photon {
                position: Vec3::new(10.0 * (u + bend).fract() - 5.0, 10.0 * v - 5.0, 0.0),
                direction: Vec3::new(0.05, 0.02, -1.0).normalize(),
                power: Vec3::splat(1e-4),
                object: floor,
                element: 0,
            }
        })
        .collect();
    let map = PhotonMap::build(photons).unwrap();
    let options = BakeOptions::default().resolution(512, 512);
    let tiled = bake_texture(&scene, floor, &map, &options).unwrap();
    let alone = bake_texture(&scene, floor, &map, &options.coherent(false)).unwrap();
    assert!(
        tiled
            .image()
            .as_raw()
            .iter()
            .zip(alone.image().as_raw())
            .all(|(a, b)| a.to_bits() == b.to_bits())
    );
    assert!(tiled.mean().max_element() > 0.0);
}
