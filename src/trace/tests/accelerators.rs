//! Every accelerator finds exactly the brute-force hit (the same element at the same `t`, bit for
//! bit, ties included) for both element tests: on random height-field grids (where `TwoLevel`
//! builds its 2D grid), grids over a floor, triangle soups, and degenerate objects; for tilted,
//! vertical and horizontal rays, rays starting inside the grid's height range, and rays along grid
//! lines and through vertices; and for rays leaving a hit element, as tracing casts them.

use crate::scene::{Material, Object, Scene, surfaces};
use crate::trace::{BruteForce, Bvh, ElementTest, Hit, Intersector, Ray, TwoLevel};
use glam::{Vec2, Vec3};
use proptest::prelude::*;

/// A height field of `nx x ny` cells over `[min, min + size]`, heights from `heights` (cycled),
/// as triangles (each cell split along the same diagonal) or, for a flat field, quads.
pub(super) fn field(
    nx: u32,
    ny: u32,
    min: Vec2,
    size: Vec2,
    heights: &[f32],
    quads: bool,
) -> Object {
    try_field(nx, ny, min, size, heights, quads).unwrap()
}

pub(super) fn try_field(
    nx: u32,
    ny: u32,
    min: Vec2,
    size: Vec2,
    heights: &[f32],
    quads: bool,
) -> crate::Result<Object> {
    let mut positions = Vec::new();
    for j in 0..=ny {
        for i in 0..=nx {
            let k = (j * (nx + 1) + i) as usize;
            let h = if quads {
                heights[0]
            } else {
                heights[k % heights.len()]
            };
            let x = min.x + size.x * i as f32 / nx as f32;
            let y = min.y + size.y * j as f32 / ny as f32;
            positions.push(Vec3::new(x, y, h));
        }
    }
    let row = nx + 1;
    let mut polygons = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let a = j * row + i;
            let (b, c, d) = (a + 1, a + row + 1, a + row);
            if quads {
                polygons.push(vec![a, b, c, d]);
            } else {
                polygons.push(vec![a, b, c]);
                polygons.push(vec![a, c, d]);
            }
        }
    }
    Object::new(positions, polygons, Material::refractive(1.33).unwrap())
}

/// The vertices and triangles of an `n x n` height field over `[-1, 1]^2` whose inner vertices
/// are moved sideways by up to `shift` of a cell (as Gerstner waves move them), heights
/// `base + amplitude * heights` (cycled), everything offset by `offset`.
pub(super) fn displaced_field(
    n: u32,
    shift: f32,
    heights: &[f32],
    (base, amplitude): (f32, f32),
    offset: Vec3,
) -> (Vec<Vec3>, Vec<Vec<u32>>) {
    let (min, size) = (Vec2::splat(-1.0), Vec2::splat(2.0));
    let cell = size.x / n as f32;
    let mut positions = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let k = (j * (n + 1) + i) as usize;
            let mut p = min + Vec2::new(i as f32, j as f32) * cell;
            if i > 0 && i < n && j > 0 && j < n {
                let a = 1.7 * i as f32 + 0.9 * j as f32;
                p += shift * cell * Vec2::new(a.sin(), (1.3 * a).cos());
            }
            positions.push(p.extend(base + amplitude * heights[k % heights.len()]) + offset);
        }
    }
    let row = n + 1;
    let mut polygons = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let a = j * row + i;
            polygons.push(vec![a, a + 1, a + row + 1]);
            polygons.push(vec![a, a + row + 1, a + row]);
        }
    }
    (positions, polygons)
}

pub(super) fn accelerators(scene: &Scene) -> (TwoLevel, Bvh) {
    (TwoLevel::build(scene), Bvh::build(scene))
}

/// The three intersectors agree on `ray` for both tests, and on the ray leaving the hit (from
/// the hit point, skipping the element hit). Returns the brute-force hits.
pub(super) fn check(
    scene: &Scene,
    two: &TwoLevel,
    bvh: &Bvh,
    ray: &Ray,
) -> std::result::Result<[Option<Hit>; 2], TestCaseError> {
    let mut out = [None, None];
    for (k, test) in [ElementTest::Paper, ElementTest::Watertight]
        .into_iter()
        .enumerate()
    {
        let want = BruteForce.closest_hit_with(scene, ray, None, test);
        prop_assert_eq!(
            two.closest_hit_with(scene, ray, None, test),
            want,
            "two-level {:?} {:?}",
            test,
            ray
        );
        prop_assert_eq!(
            bvh.closest_hit_with(scene, ray, None, test),
            want,
            "bvh {:?} {:?}",
            test,
            ray
        );
        if let Some(h) = want {
            let next = Ray::with_range(h.position, ray.direction, 1e-6, f32::INFINITY);
            let skip = Some((h.object, h.element));
            let want = BruteForce.closest_hit_with(scene, &next, skip, test);
            prop_assert_eq!(
                two.closest_hit_with(scene, &next, skip, test),
                want,
                "two-level leaving {:?}",
                test
            );
            prop_assert_eq!(
                bvh.closest_hit_with(scene, &next, skip, test),
                want,
                "bvh leaving {:?}",
                test
            );
        }
        out[k] = want;
    }
    Ok(out)
}

pub(super) fn unit(v: Vec3) -> Option<Vec3> {
    v.try_normalize()
}

/// Rays of every kind for a field over `[min, min + size]` with `n` cells per side and heights
/// in `[z0, z1]`, drawn from `r` (values in `[0, 1)`).
pub(super) fn rays(
    min: Vec2,
    size: Vec2,
    n: (u32, u32),
    (z0, z1): (f32, f32),
    r: &[f32],
) -> Vec<Ray> {
    let mut out = Vec::new();
    let dz = (z1 - z0).max(1e-3 * size.max_element());
    let mut k = 0;
    let mut next = || {
        k += 1;
        r[k % r.len()]
    };
    for _ in 0..8 {
        // On grid lines and vertices: x, y multiples of the cell size.
        let gx = min.x + size.x * (next() * (n.0 + 1) as f32).floor() / n.0 as f32;
        let gy = min.y + size.y * (next() * (n.1 + 1) as f32).floor() / n.1 as f32;
        let fx = min.x + size.x * (next() * 1.4 - 0.2);
        let fy = min.y + size.y * (next() * 1.4 - 0.2);
        let z_in = z0 + dz * next();
        let above = z1 + dz * (0.5 + next());
        // Vertical, through vertices and along grid lines, from above and from inside.
        out.push(Ray::new(Vec3::new(gx, gy, above), Vec3::NEG_Z));
        out.push(Ray::new(Vec3::new(gx, fy, above), Vec3::NEG_Z));
        out.push(Ray::new(Vec3::new(fx, gy, z_in), Vec3::Z));
        // Horizontal, inside the height range, along grid lines and across.
        let ang = next() * std::f32::consts::TAU;
        out.push(Ray::new(Vec3::new(min.x - 0.1 * size.x, gy, z_in), Vec3::X));
        out.push(Ray::new(
            Vec3::new(gx, min.y + size.y * 1.1, z_in),
            Vec3::NEG_Y,
        ));
        out.push(Ray::new(
            Vec3::new(fx, fy, z_in),
            Vec3::new(ang.cos(), ang.sin(), 0.0),
        ));
        // Tilted: aimed at a random point of the field's box, from above, below or inside.
        let target = Vec3::new(
            min.x + size.x * next(),
            min.y + size.y * next(),
            z0 + dz * next(),
        );
        for origin in [
            Vec3::new(fx, fy, above),
            Vec3::new(fx, fy, z0 - dz * (0.5 + next())),
            Vec3::new(fx, fy, z_in),
        ] {
            if let Some(d) = unit(target - origin) {
                out.push(Ray::new(origin, d));
            }
        }
        // Grazing: nearly horizontal, along a grid line.
        if let Some(d) = unit(Vec3::new(1.0, 0.0, -(next() * 0.05))) {
            out.push(Ray::new(Vec3::new(min.x - 0.2 * size.x, gy, z1), d));
        }
        // In a vertical plane through a grid line, tilted.
        if let Some(d) = unit(Vec3::new(0.0, next() - 0.5, -1.0)) {
            out.push(Ray::new(Vec3::new(gx, fy, above), d));
        }
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(96))]

    /// Random height fields, alone or over a floor, offset and scaled anywhere.
    #[test]
    fn height_fields_match_brute_force(
        nx in 8u32..20, ny in 8u32..20,
        heights in proptest::collection::vec(-1.0f32..1.0, 1..40),
        amplitude in prop_oneof![Just(0.0f32), 0.001f32..0.5, 0.5f32..3.0],
        offset in (-100.0f32..100.0, -100.0f32..100.0, -10.0f32..10.0),
        size in (0.5f32..20.0, 0.5f32..20.0),
        floor in any::<bool>(),
        quads in any::<bool>(),
        r in proptest::collection::vec(0.0f32..1.0, 64),
    ) {
        let min = Vec2::new(offset.0, offset.1);
        let size = Vec2::new(size.0, size.1);
        let heights: Vec<f32> = heights.iter().map(|h| offset.2 + amplitude * h).collect();
        let quads = quads || amplitude == 0.0;
        let object = field(nx, ny, min, size, &heights, quads);
        let b = object.bounds();
        let mut scene = Scene::new();
        scene.add_object(object);
        if floor {
            scene.add_object(
                surfaces::rectangle(min - size * 0.25, min + size * 1.25, b.min.z - 1.0, Material::receiver()).unwrap(),
            );
        }
        let (two, bvh) = accelerators(&scene);
        prop_assert_eq!(two.grid_count(), 1);
        let mut hits = 0;
        for ray in rays(min, size, (nx, ny), (b.min.z, b.max.z), &r) {
            let h = check(&scene, &two, &bvh, &ray)?;
            hits += usize::from(h[1].is_some());
        }
        prop_assert!(hits > 0);
    }

    /// Random triangle soups (one object, so large enough ones are offered the grid) with random
    /// rays.
    #[test]
    fn soups_match_brute_force(
        tris in proptest::collection::vec(
            ((-10.0f32..10.0, -10.0f32..10.0, -10.0f32..10.0), (-2.0f32..2.0, -2.0f32..2.0, -2.0f32..2.0), (-2.0f32..2.0, -2.0f32..2.0, -2.0f32..2.0)),
            1..150,
        ),
        flat in any::<bool>(),
        r in proptest::collection::vec((-12.0f32..12.0, -12.0f32..12.0, -12.0f32..12.0, -1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0), 48),
    ) {
        let mut positions = Vec::new();
        let mut polygons = Vec::new();
        for (c, a, b) in tris {
            let c = Vec3::new(c.0, c.1, c.2);
            let mut a = Vec3::new(a.0, a.1, a.2);
            let mut b = Vec3::new(b.0, b.1, b.2);
            if flat {
                // Nearly a height field: small triangles, small slopes.
                a.z *= 0.05;
                b.z *= 0.05;
            }
            let n = positions.len() as u32;
            positions.extend([c, c + a, c + b]);
            polygons.push([n, n + 1, n + 2]);
        }
        // Degenerate triangles are dropped (the object rejects them).
        let good: Vec<[u32; 3]> = polygons
            .into_iter()
            .filter(|p| Object::new(positions.clone(), [*p], Material::receiver()).is_ok())
            .collect();
        prop_assume!(!good.is_empty());
        let mut scene = Scene::new();
        scene.add_object(Object::new(positions, good, Material::refractive(1.5).unwrap()).unwrap());
        let (two, bvh) = accelerators(&scene);
        for (x, y, z, dx, dy, dz) in r {
            let Some(d) = unit(Vec3::new(dx, dy, dz)) else { continue };
            check(&scene, &two, &bvh, &Ray::new(Vec3::new(x, y, z), d))?;
        }
    }
}

/// Exact ties: a flat field of quads and triangles at a height shared with a floor-sized
/// rectangle placed exactly on it (elements of two objects at the same `t`): the lower
/// (object, element) wins everywhere, as in brute force.
#[test]
fn ties_go_to_the_lowest_object_and_element() {
    for quads in [false, true] {
        let mut scene = Scene::new();
        scene.add_object(field(16, 16, Vec2::ZERO, Vec2::splat(4.0), &[1.0], quads));
        scene.add_object(
            surfaces::rectangle(Vec2::ZERO, Vec2::splat(4.0), 1.0, Material::receiver()).unwrap(),
        );
        // The same field again, as a later object: every hit ties with the first.
        scene.add_object(field(16, 16, Vec2::ZERO, Vec2::splat(4.0), &[1.0], quads));
        let (two, bvh) = accelerators(&scene);
        assert_eq!(two.grid_count(), 2);
        for j in 0..=32 {
            for i in 0..=32 {
                let p = Vec3::new(i as f32 / 8.0, j as f32 / 8.0, 3.0);
                for d in [Vec3::NEG_Z, Vec3::new(0.1, 0.05, -1.0).normalize()] {
                    let ray = Ray::new(p, d);
                    check(&scene, &two, &bvh, &ray).unwrap();
                }
            }
        }
    }
}

/// Objects a grid would serve badly, and extreme coordinates: no panic, and the brute-force hits.
#[test]
fn degenerate_objects_and_extreme_coordinates() {
    let mut scenes: Vec<(&str, Scene)> = Vec::new();
    // A fan of 200 slivers around one point: every element in one cell.
    {
        let mut positions = vec![Vec3::new(0.0, 0.0, 1.0)];
        let n = 200;
        for k in 0..n {
            let a = k as f32 / n as f32 * std::f32::consts::TAU;
            positions.push(Vec3::new(a.cos(), a.sin(), 1.0 + 0.1 * (3.0 * a).sin()));
        }
        let polygons: Vec<[u32; 3]> = (0..n).map(|k| [0, k + 1, (k + 1) % n + 1]).collect();
        let mut s = Scene::new();
        s.add_object(
            Object::new(positions, polygons, Material::refractive(1.33).unwrap()).unwrap(),
        );
        scenes.push(("fan", s));
    }
    // 100 copies of one triangle: all stacked.
    {
        let mut positions = Vec::new();
        let mut polygons = Vec::new();
        for k in 0..100u32 {
            positions
                .extend([Vec3::ZERO, Vec3::X, Vec3::Y].map(|p| p + Vec3::Z * (k as f32 * 1e-3)));
            polygons.push([3 * k, 3 * k + 1, 3 * k + 2]);
        }
        let mut s = Scene::new();
        s.add_object(
            Object::new(positions, polygons, Material::refractive(1.33).unwrap()).unwrap(),
        );
        scenes.push(("stack", s));
    }
    // Vertical walls: a wavy field standing in the x = const and y = const planes.
    for axis in [0usize, 1] {
        let flat = field(
            12,
            12,
            Vec2::ZERO,
            Vec2::splat(3.0),
            &[0.0, 0.05, -0.03, 0.02, 0.07],
            false,
        );
        let positions: Vec<Vec3> = flat
            .positions()
            .iter()
            .map(|p| {
                if axis == 0 {
                    Vec3::new(p.z, p.x, p.y)
                } else {
                    Vec3::new(p.y, p.z, p.x)
                }
            })
            .collect();
        let polygons: Vec<Vec<u32>> = (0..flat.elements().len())
            .map(|e| flat.element_vertices(e).to_vec())
            .collect();
        let mut s = Scene::new();
        s.add_object(
            Object::new(positions, polygons, Material::refractive(1.33).unwrap()).unwrap(),
        );
        scenes.push(("wall", s));
    }
    // A flat field seen edge-on by every other axis; a long thin strip of 1000 x 1 cells.
    {
        let mut s = Scene::new();
        s.add_object(field(10, 10, Vec2::ZERO, Vec2::splat(1.0), &[2.0], true));
        s.add_object(field(
            1000,
            1,
            Vec2::new(-5.0, 3.0),
            Vec2::new(10.0, 0.01),
            &[0.5, 0.52, 0.49],
            false,
        ));
        scenes.push(("strip", s));
    }
    // Huge and tiny coordinates (as large as an object accepts: its normals' squared lengths
    // must stay finite in f32).
    let mut built = 0;
    for scale in [1e18f32, 1e9, 1e6, 1e-12] {
        let heights: Vec<f32> = [0.3f32, -0.2, 0.5, 0.1, -0.4, 0.0, 0.25]
            .map(|h| h * scale)
            .to_vec();
        let Ok(water) = try_field(
            16,
            16,
            Vec2::splat(-scale),
            Vec2::splat(2.0 * scale),
            &heights,
            false,
        ) else {
            continue;
        };
        let mut s = Scene::new();
        s.add_object(water);
        if let Ok(floor) = surfaces::rectangle(
            Vec2::splat(-2.0 * scale),
            Vec2::splat(2.0 * scale),
            -scale,
            Material::receiver(),
        ) {
            s.add_object(floor);
        }
        scenes.push(("scaled", s));
        built += 1;
    }
    assert!(built >= 3);
    // Far from the origin: a small field at 1e9 and one at 1e18 (a flat one, which builds).
    for offset in [1e9f32, 1e18] {
        if let Ok(water) = try_field(
            16,
            16,
            Vec2::splat(offset),
            Vec2::splat(2.0),
            &[offset * 0.0 + 1.0, 1.1, 0.9],
            false,
        ) {
            let mut s = Scene::new();
            s.add_object(water);
            scenes.push(("far", s));
        }
    }
    for (name, scene) in &scenes {
        let (two, bvh) = accelerators(scene);
        let b = scene.bounds();
        let size = b.size();
        let r: Vec<f32> = (0..64).map(|k| (k as f32 * 0.618_034) % 1.0).collect();
        let (min, extent) = (
            Vec2::new(b.min.x, b.min.y),
            Vec2::new(size.x, size.y).max(Vec2::splat(1e-30)),
        );
        let mut hits = 0;
        for ray in rays(min, extent, (16, 16), (b.min.z, b.max.z), &r) {
            let h = check(scene, &two, &bvh, &ray).unwrap_or_else(|e| panic!("{name}: {e}"));
            hits += usize::from(h[1].is_some());
        }
        // Rays along each axis through the middle, both ways.
        for axis in 0..3 {
            for sign in [1.0f32, -1.0] {
                let mut d = Vec3::ZERO;
                d[axis] = sign;
                let o = b.center() - d * (size.max_element() + 1.0) + Vec3::splat(1e-3) * size;
                check(scene, &two, &bvh, &Ray::new(o, d)).unwrap_or_else(|e| panic!("{name}: {e}"));
            }
        }
        assert!(hits > 0, "{name}");
    }
}

/// A vertical ray through a shared vertex of a steep triangle far from the origin: its plane
/// point lies off the corners' box by more than the box test's padding (the rounding of the
/// ray-plane numerator over the small cosine), so the grid's box test must leave the decision to
/// the watertight test, which decides from the corners.
#[test]
fn steep_elements_far_out_keep_their_watertight_hits() {
    let h = [
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        -0.49690884,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        -0.9896958,
        0.0,
        0.0,
        0.0,
        0.6956244,
        -0.976007,
        0.0,
        0.0,
        0.9951661,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
        0.0,
    ];
    let heights: Vec<f32> = h.iter().map(|h| 2.008_788_3 + 2.354_441_6 * h).collect();
    let min = Vec2::new(50.977_684, 99.818_86);
    let object = field(
        19,
        16,
        min,
        Vec2::new(7.447_266, 0.512_731_73),
        &heights,
        false,
    );
    let mut scene = Scene::new();
    scene.add_object(object);
    let (two, bvh) = accelerators(&scene);
    let ray = Ray::new(Vec3::new(56.46514, 99.88296, 7.619_345_7), Vec3::NEG_Z);
    let want = BruteForce.closest_hit_with(&scene, &ray, None, ElementTest::Watertight);
    assert_eq!(want.map(|h| h.element), Some(104));
    for found in [
        two.closest_hit_with(&scene, &ray, None, ElementTest::Watertight),
        bvh.closest_hit_with(&scene, &ray, None, ElementTest::Watertight),
    ] {
        assert_eq!(found, want);
    }
    check(&scene, &two, &bvh, &ray).unwrap();
}
