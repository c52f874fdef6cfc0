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
    try_field((nx, ny), (min, size), heights, quads).unwrap()
}

/// [`field`] of `cells` over `(min, size)`, or the error of an object the crate refuses.
pub(super) fn try_field(
    (nx, ny): (u32, u32),
    (min, size): (Vec2, Vec2),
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
