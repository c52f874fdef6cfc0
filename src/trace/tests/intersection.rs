//! The paper's ray-element test against independent ones (proptest): Moeller-Trumbore for
//! triangles, a half-plane test for convex polygons; hit points on the plane; the valid range of t.

use crate::scene::{Material, Object, Scene, surfaces};
use crate::trace::{BruteForce, Bvh, ElementTest, Intersector, Ray, intersect_element};
use glam::{DVec3, Vec2, Vec3};
use proptest::prelude::*;

fn v3() -> impl Strategy<Value = Vec3> {
    (-10.0f32..10.0, -10.0f32..10.0, -10.0f32..10.0).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

/// Moeller-Trumbore in f64: `(t, u, v)` of the hit of the ray with the triangle's plane.
fn moller_trumbore(o: DVec3, d: DVec3, a: DVec3, b: DVec3, c: DVec3) -> Option<(f64, f64, f64)> {
    let (e1, e2) = (b - a, c - a);
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
        return None;
    }
    let s = o - a;
    let u = s.dot(p) / det;
    let q = s.cross(e1);
    let v = d.dot(q) / det;
    let t = e2.dot(q) / det;
    Some((t, u, v))
}

fn triangle(a: Vec3, b: Vec3, c: Vec3) -> Option<Object> {
    Object::new(vec![a, b, c], [[0u32, 1, 2]], Material::receiver()).ok()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4096))]

    #[test]
    fn crossing_count_agrees_with_moller_trumbore(
        a in v3(), b in v3(), c in v3(), origin in v3(),
        wu in -0.3f32..1.3, wv in -0.3f32..1.3,
    ) {
        let Some(tri) = triangle(a, b, c) else { return Ok(()); };
        // Aim at a point of the triangle's plane, inside or outside the triangle.
        let target = a + (b - a) * wu + (c - a) * wv;
        let Some(dir) = (target - origin).try_normalize() else { return Ok(()); };
        let ray = Ray::new(origin, dir);
        let mt = moller_trumbore(origin.as_dvec3(), dir.as_dvec3(), a.as_dvec3(), b.as_dvec3(), c.as_dvec3());
        let ours = intersect_element(&ray, &tri, 0);
        let Some((t, u, v)) = mt else { return Ok(()); };
        // Skip cases within rounding of an edge, or grazing the plane.
        let cos = f64::from(dir.dot(tri.elements()[0].normal())).abs();
        let margin = 1e-4;
        prop_assume!(cos > 1e-2);
        prop_assume!(u.abs() > margin && v.abs() > margin && (1.0 - u - v).abs() > margin && t.abs() > 1e-3);
        let inside = u > 0.0 && v > 0.0 && u + v < 1.0 && t > 0.0;
        prop_assert_eq!(ours.is_some(), inside, "u {} v {} t {}", u, v, t);
        if let Some(t_ours) = ours {
            prop_assert!((f64::from(t_ours) - t).abs() < 1e-4 * t.max(1.0), "{t_ours} vs {t}");
            // The hit point lies on the element's plane.
            let e = &tri.elements()[0];
            let p = ray.at(t_ours);
            prop_assert!((e.normal().dot(p) + e.offset()).abs() < 1e-4 * (1.0 + p.length()));
            // A t outside the valid range is rejected.
            let shorter = Ray::with_range(ray.origin, ray.direction, ray.t_min, t_ours * 0.999);
            prop_assert!(intersect_element(&shorter, &tri, 0).is_none());
            let later = Ray::with_range(ray.origin, ray.direction, t_ours * 1.001, ray.t_max);
            prop_assert!(intersect_element(&later, &tri, 0).is_none());
        }
    }

    #[test]
    fn crossing_count_agrees_with_half_planes_on_convex_polygons(
        n in 4usize..=8,
        angles in proptest::collection::vec(0.0f32..1.0, 8),
        centre in v3(), axis_a in v3(), axis_b in v3(),
        radius in 0.5f32..5.0,
        probe in (-1.5f32..1.5, -1.5f32..1.5),
        height in 0.5f32..10.0,
    ) {
        // A convex polygon: points on a circle at sorted angles, embedded in a random plane.
        let Some(e1) = axis_a.try_normalize() else { return Ok(()); };
        let Some(e2) = (axis_b - e1 * axis_b.dot(e1)).try_normalize() else { return Ok(()); };
        let mut ang: Vec<f32> = angles[..n].iter().map(|a| a * std::f32::consts::TAU).collect();
        ang.sort_by(f32::total_cmp);
        let pts2: Vec<Vec2> = ang.iter().map(|a| Vec2::new(a.cos(), a.sin()) * radius).collect();
        let pts3: Vec<Vec3> = pts2.iter().map(|p| centre + e1 * p.x + e2 * p.y).collect();
        let idx: Vec<u32> = (0..n as u32).collect();
        let Ok(poly) = Object::new(pts3, [idx], Material::receiver()) else { return Ok(()); };
        let normal = poly.elements()[0].normal();
        // Half-plane test in the polygon's own 2D frame, with a distance-to-edge margin.
        let q = Vec2::new(probe.0, probe.1) * radius;
        let mut inside = true;
        let mut near_edge = false;
        for i in 0..n {
            let (p0, p1) = (pts2[i], pts2[(i + 1) % n]);
            let edge = p1 - p0;
            let len = edge.length();
            if len < 1e-3 { return Ok(()); }
            let side = edge.perp_dot(q - p0) / len;
            if side.abs() < 1e-3 * radius { near_edge = true; }
            if side < 0.0 { inside = false; }
        }
        prop_assume!(!near_edge);
        // Shoot from above the plane (either side) straight at the probe point.
        let target = centre + e1 * q.x + e2 * q.y;
        let origin = target + normal * height;
        let ray = Ray::new(origin, -normal);
        let hit = intersect_element(&ray, &poly, 0);
        prop_assert_eq!(hit.is_some(), inside);
        if let Some(t) = hit {
            prop_assert!((t - height).abs() < 1e-3 * height.max(1.0));
        }
    }

    /// The BVH finds exactly the brute-force hit on random scenes of triangles.
    #[test]
    fn bvh_matches_brute_force(
        tris in proptest::collection::vec((v3(), v3(), v3()), 1..60),
        rays in proptest::collection::vec((v3(), v3()), 32),
    ) {
        let mut scene = Scene::new();
        for (a, b, c) in tris {
            if let Some(t) = triangle(a, b, c) { scene.add_object(t); }
        }
        let bvh = Bvh::build(&scene);
        for (o, d) in rays {
            let Some(d) = d.try_normalize() else { continue };
            let ray = Ray::new(o, d);
            for test in [ElementTest::Paper, ElementTest::Watertight] {
                let a = BruteForce.closest_hit_with(&scene, &ray, None, test);
                let b = bvh.closest_hit_with(&scene, &ray, None, test);
                prop_assert_eq!(a, b);
            }
        }
    }
}

/// Axis-aligned rays starting on vertex coordinates (so exactly on BVH box faces): the BVH must
/// find the brute-force hit, on a tessellated wavy surface and a flat one.
#[test]
fn bvh_matches_brute_force_on_axis_aligned_rays_through_vertices() {
    for amplitude in [0.0f32, 0.05] {
        let mut scene = Scene::new();
        scene.add_object(
            surfaces::height_field(
                16,
                16,
                Vec2::ZERO,
                Vec2::splat(4.0),
                |x, y| 1.0 + amplitude * (3.0 * x).sin() * (2.0 * y).cos(),
                Material::receiver(),
            )
            .unwrap(),
        );
        let bvh = Bvh::build(&scene);
        let mut hits = 0;
        for j in 0..=64 {
            for i in 0..=64 {
                // Every vertex line and the half-way lines between them.
                let p = Vec3::new(i as f32 / 16.0, j as f32 / 16.0, 3.0);
                let ray = Ray::new(p, Vec3::NEG_Z);
                let a = BruteForce.closest_hit(&scene, &ray, None);
                let b = bvh.closest_hit(&scene, &ray, None);
                assert_eq!(a, b, "ray from {p}");
                hits += usize::from(a.is_some());
            }
        }
        // Only the far edges x = 4 or y = 4 lie outside the half-open cells.
        assert!(hits >= 64 * 64, "{hits} hits");
    }
}

/// A ray through a shared edge or vertex of a flat tiling hits exactly one element.
#[test]
fn shared_edges_and_vertices_are_hit_once() {
    let grid = surfaces::height_field(
        8,
        8,
        Vec2::ZERO,
        Vec2::splat(8.0),
        |_, _| 0.0,
        Material::receiver(),
    )
    .unwrap();
    let mut hits_total = 0;
    for j in 0..=48 {
        for i in 0..=48 {
            // Multiples of 1/8 in [1, 7]: grid lines, cell diagonals (i = j mod 8) and vertices
            // among them, all exact in binary.
            let p = Vec3::new(1.0 + i as f32 / 8.0, 1.0 + j as f32 / 8.0, 0.0);
            let ray = Ray::new(p + Vec3::Z, Vec3::NEG_Z);
            let n = (0..grid.elements().len())
                .filter(|&e| intersect_element(&ray, &grid, e).is_some())
                .count();
            assert_eq!(n, 1, "point {p}");
            hits_total += n;
        }
    }
    assert_eq!(hits_total, 49 * 49);
}
