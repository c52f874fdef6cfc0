//! `PhotonMap::nearest` and `within` against a brute-force scan (proptest).

use caustics::photon_map::PhotonMap;
use caustics::scene::{Material, ObjectId, Scene, surfaces};
use caustics::trace::Photon;
use glam::{Vec2, Vec3};
use proptest::prelude::*;

use crate::common;

/// Three receivers' ids, from a real scene.
fn ids() -> Vec<ObjectId> {
    let mut s = Scene::new();
    (0..3)
        .map(|_| {
            s.add_object(
                surfaces::rectangle(Vec2::ZERO, Vec2::ONE, 0.0, Material::receiver()).unwrap(),
            )
        })
        .collect()
}

fn photons(points: &[(f32, f32, f32, usize)]) -> Vec<Photon> {
    let ids = ids();
    points
        .iter()
        .map(|&(x, y, z, o)| Photon {
            position: Vec3::new(x, y, z),
            direction: Vec3::NEG_Z,
            power: Vec3::ONE,
            object: ids[o % 3],
            element: 0,
        })
        .collect()
}

fn brute(ph: &[Photon], q: Vec3, object: Option<ObjectId>) -> Vec<f32> {
    let mut d: Vec<f32> = ph
        .iter()
        .filter(|p| object.is_none_or(|o| p.object == o))
        .map(|p| (p.position - q).length_squared().sqrt())
        .collect();
    d.sort_by(f32::total_cmp);
    d
}

fn pt() -> impl Strategy<Value = (f32, f32, f32, usize)> {
    // Some clustered on a plane, as photons on a floor are.
    (
        -5.0f32..5.0,
        -5.0f32..5.0,
        prop_oneof![Just(0.0f32), -1.0f32..1.0],
        0usize..3,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn nearest_equals_brute_force(
        pts in proptest::collection::vec(pt(), 0..800),
        queries in proptest::collection::vec((-6.0f32..6.0, -6.0f32..6.0, -1.0f32..1.0), 8),
        k in 1usize..40,
        radius in 0.01f32..3.0,
    ) {
        let ph = photons(&pts);
        let map = PhotonMap::build(ph.clone()).unwrap();
        prop_assert_eq!(map.len(), ph.len());
        let obj = ids()[1];
        for (x, y, z) in queries {
            let q = Vec3::new(x, y, z);
            // nearest over all receivers
            let (near, r) = map.nearest(q, k);
            let want = brute(&ph, q, None);
            let got: Vec<f32> = near.iter().map(|n| n.distance).collect();
            prop_assert_eq!(got.len(), k.min(want.len()));
            for (g, w) in got.iter().zip(&want) {
                prop_assert!((g - w).abs() <= 1e-5 * (1.0 + w), "{g} vs {w}");
            }
            prop_assert_eq!(r, got.last().copied().unwrap_or(0.0));
            for n in &near {
                prop_assert!(((n.photon.position - q).length() - n.distance).abs() < 1e-4);
            }
            // nearest on one receiver, bounded by a radius
            let (near, _) = map.nearest_on(obj, q, k, radius);
            let want: Vec<f32> = brute(&ph, q, Some(obj)).into_iter().filter(|&d| d <= radius).take(k).collect();
            prop_assert!(near.iter().all(|n| n.photon.object == obj));
            // Photons right at the radius may fall either side in f32: compare away from it.
            let got: Vec<f32> = near.iter().map(|n| n.distance).filter(|&d| d < radius * (1.0 - 1e-4)).collect();
            let want_in: Vec<f32> = want.iter().copied().filter(|&d| d < radius * (1.0 - 1e-4)).collect();
            prop_assert_eq!(got.len(), want_in.len());
            // within
            let within: Vec<f32> = map.within(q, radius).iter().map(|n| n.distance).collect();
            // Photons right at the radius may fall either side in f32 (and the brute-force
            // distance and the map's differ in the last bit): every photon clearly inside is
            // found, none clearly outside.
            let all = brute(&ph, q, None);
            let inside = all.iter().filter(|&&d| d < radius * (1.0 - 1e-4)).count();
            let reach = all.iter().filter(|&&d| d <= radius * (1.0 + 1e-4)).count();
            prop_assert!(inside <= within.len() && within.len() <= reach, "{inside} <= {} <= {reach}", within.len());
            prop_assert!(within.iter().all(|&d| d <= radius * (1.0 + 1e-4)));
            prop_assert!(within.windows(2).all(|w| w[0] <= w[1]));
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Photons all on one axis-aligned plane (a floor, a wall) are indexed in 2D: the same
    /// neighbours as a brute-force scan in 3D, for query points on and off the plane.
    #[test]
    fn planar_groups_equal_brute_force(
        axis in 0usize..3,
        at in -2.0f32..2.0,
        pts in proptest::collection::vec((-5.0f32..5.0, -5.0f32..5.0), 1..600),
        queries in proptest::collection::vec((-6.0f32..6.0, -6.0f32..6.0, -3.0f32..3.0), 8),
        k in 1usize..40,
        radius in 0.01f32..4.0,
    ) {
        let ids = ids();
        let ph: Vec<Photon> = pts
            .iter()
            .map(|&(a, b)| {
                let mut p = Vec3::ZERO;
                p[axis] = at;
                p[(axis + 1) % 3] = a;
                p[(axis + 2) % 3] = b;
                Photon { position: p, direction: Vec3::NEG_Z, power: Vec3::ONE, object: ids[0], element: 0 }
            })
            .collect();
        let map = PhotonMap::build(ph.clone()).unwrap();
        for (x, y, z) in queries {
            let q = Vec3::new(x, y, z);
            let (near, _) = map.nearest(q, k);
            let want = brute(&ph, q, None);
            prop_assert_eq!(near.len(), k.min(want.len()));
            for (g, w) in near.iter().zip(&want) {
                prop_assert!((g.distance - w).abs() <= 1e-5 * (1.0 + w), "{} vs {}", g.distance, w);
            }
            let within = map.within(q, radius);
            let strict = |v: &mut dyn Iterator<Item = f32>| v.filter(|&d| (d - radius).abs() > 1e-4 * radius).count();
            prop_assert_eq!(strict(&mut within.iter().map(|n| n.distance)), strict(&mut want.iter().copied().filter(|&d| d <= radius)));
            let (bounded, _) = map.nearest_on(ids[0], q, k, radius);
            prop_assert!(bounded.iter().all(|n| n.distance <= radius));
            let expect = want.iter().filter(|&&d| d < radius * (1.0 - 1e-4)).take(k).count();
            prop_assert!(bounded.len() >= expect && bounded.len() <= k);
        }
    }
}

/// Radii are radii: a photon at distance 1.5 is within radius 2 (r^2 = 4), one at 3 is not;
/// passing a squared radius by mistake (or the square of a radius to a squared-distance
/// query) would get one of these wrong.
#[test]
fn within_takes_a_radius_not_its_square() {
    let ph = photons(&[(1.5, 0.0, 0.0, 0), (3.0, 0.0, 0.0, 0), (0.0, 0.5, 0.0, 0)]);
    let map = PhotonMap::build(ph).unwrap();
    let found: Vec<f32> = map
        .within(Vec3::ZERO, 2.0)
        .iter()
        .map(|n| n.distance)
        .collect();
    assert_eq!(found, vec![0.5, 1.5]);
    let (near, r) = map.nearest(Vec3::ZERO, 2);
    assert_eq!(near.len(), 2);
    assert_eq!(r, 1.5);
    let (near, _) = map.nearest_on(ids()[0], Vec3::ZERO, 3, 1.0);
    assert_eq!(near.len(), 1);
}

#[test]
fn empty_map_finds_nothing() {
    let map = PhotonMap::build(Vec::new()).unwrap();
    assert!(map.is_empty());
    assert_eq!(map.nearest(Vec3::ZERO, 5).0.len(), 0);
    assert!(map.within(Vec3::ZERO, 1.0).is_empty());
}

#[test]
fn many_coincident_photons() {
    // Photons piled on one point (a focused caustic) must not break the tree.
    let ph = photons(&vec![(1.0, 1.0, 0.0, 0); 5000]);
    let map = PhotonMap::build(ph).unwrap();
    let (near, r) = map.nearest(Vec3::new(1.0, 1.0, 0.0), 16);
    assert_eq!(near.len(), 16);
    assert_eq!(r, 0.0);
    assert_eq!(map.within(Vec3::new(1.0, 1.0, 0.0), 0.1).len(), 5000);
}

#[test]
fn invalid_photons_are_errors() {
    let good = photons(&[(0.0, 0.0, 0.0, 0), (1.0, 0.0, 0.0, 0)]);
    assert_eq!(PhotonMap::build(good.clone()).unwrap().len(), 2);
    type Spoil = fn(&mut Photon);
    let cases: [(Spoil, &str); 5] = [
        (|p| p.position.x = f32::NAN, "position"),
        (|p| p.direction = Vec3::ZERO, "direction"),
        (|p| p.direction.y = f32::INFINITY, "direction"),
        (|p| p.power.z = -1.0, "power"),
        (|p| p.power.x = f32::NAN, "power"),
    ];
    for (spoil, what) in cases {
        let mut bad = good.clone();
        spoil(&mut bad[1]);
        let e = PhotonMap::build(bad).unwrap_err();
        assert!(
            matches!(e, caustics::Error::InvalidPhoton { index: 1, .. }),
            "{e}"
        );
        assert!(e.to_string().contains(what), "{e}");
    }
}

/// Found by fuzzing (`fuzz/`, target `photon_map`): tiny radii (squared distances subnormal in
/// f32) returned a photon beyond the radius, and far coordinates overflowed the tree's f32
/// squared distances. Distances are now computed in f64 and filtered exactly, and coordinates past
/// `PhotonMap::MAX_COORDINATE` are an error.
#[test]
fn fuzz_found_radius_and_overflow_cases() {
    let near = photons(&[
        (1.2843682e-22, 1.2830058e-22, 7.8886086e-32, 0),
        (1.2830058e-22, 3.8e-44, -1.84e11, 0),
    ]);
    let map = PhotonMap::build(near).unwrap();
    let q = Vec3::new(6.361759e-39, 1.2830058e-22, 1.2889208e-22);
    for r in [1.2830058e-22f32, 1e-30, 1e20, f32::MAX] {
        for n in map.within(q, r) {
            assert!(n.distance <= r, "{} > {r}", n.distance);
        }
        let (found, _) = map.nearest_on(ids()[0], q, 5, r);
        assert!(found.iter().all(|n| n.distance <= r));
    }
    let far = photons(&[(2.2968361e18, -2.5136946e38, -2.286272e38, 0)]);
    assert!(matches!(
        PhotonMap::build(far),
        Err(caustics::Error::InvalidPhoton { index: 0, .. })
    ));
}

/// A huge k is clamped to the photons there are, never a huge allocation.
#[test]
fn huge_k_is_harmless() {
    let map = PhotonMap::build(photons(&[(0.0, 0.0, 0.0, 0), (1.0, 0.0, 0.0, 1)])).unwrap();
    assert_eq!(map.nearest(Vec3::ZERO, usize::MAX - 1).0.len(), 2);
    assert_eq!(
        map.nearest_on(ids()[0], Vec3::ZERO, 1 << 40, f32::INFINITY)
            .0
            .len(),
        1
    );
}

#[test]
fn heap_bytes_counts_photons_and_tree() {
    let points: Vec<(f32, f32, f32, usize)> = (0..10_000)
        .map(|i| ((i % 100) as f32, (i / 100) as f32, 0.0, 0))
        .collect();
    let map = PhotonMap::build(photons(&points)).unwrap();
    let per_photon = map.heap_bytes() as f64 / map.len() as f64;
    // At least the photons' own data and the tree's coordinates and items.
    assert!(per_photon >= 12.0, "{per_photon}");
    assert!(per_photon < 200.0, "{per_photon}");
}

/// A photon exactly as far as the bounds' farthest corner is still found (the search radius once
/// stopped at that distance, and rounding put the photon just beyond it).
#[test]
fn photon_at_the_search_limit_is_found() {
    let points = [(0.0, 0.0, 0.0, 0)];
    let map = PhotonMap::build(photons(&points)).unwrap();
    let q = Vec3::new(-0.915_420_83, 1.398_981_5, -0.535_138_1);
    let (near, r) = map.nearest(q, 1);
    assert_eq!(near.len(), 1);
    assert!((r - q.length()).abs() < 1e-6);
}

/// Every field of a photon, as bits.
fn bits(p: &Photon) -> ([u32; 10], ObjectId) {
    let f = |v: Vec3| [v.x.to_bits(), v.y.to_bits(), v.z.to_bits()];
    let [a, b, c] = f(p.position);
    let [d, e, g] = f(p.direction);
    let [h, i, j] = f(p.power);
    ([a, b, c, d, e, g, h, i, j, p.element], p.object)
}

/// Many photons (the build takes them in several tails and chunks) interleaved over four
/// receivers: a floor of one element, a wall (`x = 2.5`) of many, a receiver that is not planar,
/// and one whose photons sit on `z = -0`. The map holds each receiver's photons bit for bit in
/// emission order, finds what a brute-force scan finds, and is the same at any thread count.
#[test]
fn build_keeps_every_photon_bit_for_bit_over_receivers() {
    let mut s = Scene::new();
    let ids: Vec<ObjectId> = (0..4)
        .map(|_| {
            s.add_object(
                surfaces::rectangle(Vec2::ZERO, Vec2::ONE, 0.0, Material::receiver()).unwrap(),
            )
        })
        .collect();
    let mix = |i: u64, d: u64| common::uniform(7, i, d as u32);
    let photons: Vec<Photon> = (0..300_000u64)
        .map(|i| {
            let (u, v, w) = (mix(i, 0) * 5.0, mix(i, 1) * 5.0, mix(i, 2));
            let receiver = (mix(i, 3) * 4.0) as usize;
            let (position, element) = match receiver {
                0 => (Vec3::new(u, v, 0.0), 0),
                1 => (Vec3::new(2.5, u, v), (w * 6.0) as u32),
                2 => (Vec3::new(u, v, w), (w * 3.0) as u32),
                _ => (Vec3::new(u, v, -0.0), 2),
            };
            let direction = Vec3::new(mix(i, 4) - 0.5, mix(i, 5) - 0.5, -1.0).normalize();
            Photon {
                position,
                direction,
                power: Vec3::new(mix(i, 6), mix(i, 7), 0.0) * 1e-3,
                object: ids[receiver],
                element,
            }
        })
        .collect();
    let build = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| PhotonMap::build(photons.clone()).unwrap())
    };
    let queries: Vec<Vec3> = (0..40u64)
        .map(|i| Vec3::new(mix(i, 8) * 5.0, mix(i, 9) * 5.0, mix(i, 10) * 0.5))
        .collect();
    let answers = |map: &PhotonMap| {
        let mut out = Vec::new();
        for &q in &queries {
            for &id in &ids {
                out.push(map.nearest_on(id, q, 12, f32::INFINITY));
            }
            out.push(map.nearest(q, 7));
        }
        out
    };
    let map = build(2);
    assert_eq!(map.len(), photons.len());
    let mut all = Vec::new();
    for &id in &ids {
        let mine: Vec<([u32; 10], ObjectId)> = photons
            .iter()
            .filter(|p| p.object == id)
            .map(bits)
            .collect();
        let stored: Vec<([u32; 10], ObjectId)> = map.photons_on(id).iter().map(bits).collect();
        assert_eq!(stored, mine, "receiver {id:?}");
        assert_eq!(map.len_on(id), mine.len());
        all.extend(mine);
    }
    assert_eq!(map.photons().iter().map(bits).collect::<Vec<_>>(), all);
    for &q in &queries[..10] {
        for &id in &ids {
            let (near, _) = map.nearest_on(id, q, 12, f32::INFINITY);
            let brute = brute(&photons, q, Some(id));
            for (n, b) in near.iter().zip(&brute) {
                assert!((n.distance - b).abs() <= 1e-5 * b.max(1.0), "{q} {id:?}");
            }
        }
    }
    let reference = answers(&map);
    for threads in [1, 3] {
        let other = build(threads);
        assert_eq!(
            other.photons().iter().map(bits).collect::<Vec<_>>(),
            all,
            "{threads} threads"
        );
        assert_eq!(answers(&other), reference, "{threads} threads");
        assert_eq!(other.heap_bytes(), map.heap_bytes());
    }
}
