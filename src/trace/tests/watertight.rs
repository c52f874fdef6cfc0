//! Watertight tracing: rays aimed at shared edges and vertices of closed meshes (and random rays)
//! never slip through between elements and are never counted twice: with
//! `ElementTest::Watertight`, every ray enters a convex closed mesh exactly as often as it leaves
//! it, at most once, and exactly once when aimed at its surface from outside.
//!
//! CI runs 100,000 rays per mesh; `cargo test --release --lib watertight -- --ignored` runs the
//! full 10,000,000 per mesh (see docs/RELIABILITY.md).

use std::collections::HashMap;

use crate::sampling::uniform;
use crate::scene::{Material, Object, Scene};
use crate::trace::{
    BruteForce, Bvh, ElementTest, Intersector, Ray, RaySpace, intersect_element,
    intersect_element_watertight,
};
use glam::Vec3;
use rayon::prelude::*;

fn object(positions: Vec<Vec3>, polygons: Vec<Vec<u32>>) -> Object {
    Object::new(positions, polygons, Material::refractive(1.5).unwrap()).unwrap()
}

/// A cube [-1, 1]^3 whose faces are `n x n` grids of quads, or of triangles (each quad split).
/// Vertices on the seams are computed by the same formula on both faces, so they are identical.
pub(super) fn gridded_cube(n: u32, triangles: bool) -> Object {
    let mut positions = Vec::new();
    let mut index = HashMap::new();
    let mut polygons = Vec::new();
    let coord = |i: u32| -1.0 + 2.0 * i as f32 / n as f32;
    // Each face: a fixed axis and sign, and two in-plane axes ordered so the winding faces out.
    for (axis, sign) in [
        (0usize, 1.0f32),
        (0, -1.0),
        (1, 1.0),
        (1, -1.0),
        (2, 1.0),
        (2, -1.0),
    ] {
        let (a, b) = if sign > 0.0 {
            ((axis + 1) % 3, (axis + 2) % 3)
        } else {
            ((axis + 2) % 3, (axis + 1) % 3)
        };
        let mut vertex = |i: u32, j: u32| {
            let mut p = Vec3::ZERO;
            p[axis] = sign;
            p[a] = coord(i);
            p[b] = coord(j);
            let key = p.to_array().map(f32::to_bits);
            *index.entry(key).or_insert_with(|| {
                positions.push(p);
                positions.len() as u32 - 1
            })
        };
        for j in 0..n {
            for i in 0..n {
                let q = [
                    vertex(i, j),
                    vertex(i + 1, j),
                    vertex(i + 1, j + 1),
                    vertex(i, j + 1),
                ];
                if triangles {
                    polygons.push(vec![q[0], q[1], q[2]]);
                    polygons.push(vec![q[0], q[2], q[3]]);
                } else {
                    polygons.push(q.to_vec());
                }
            }
        }
    }
    object(positions, polygons)
}

/// An icosphere: an icosahedron subdivided `levels` times (20 * 4^levels faces) on the unit sphere.
fn icosphere(levels: u32) -> Object {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut positions: Vec<Vec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| Vec3::new(x, y, z).normalize())
    .collect();
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut mid = HashMap::new();
        let mut midpoint = |a: u32, b: u32, positions: &mut Vec<Vec3>| {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                positions.push(((positions[a as usize] + positions[b as usize]) * 0.5).normalize());
                positions.len() as u32 - 1
            })
        };
        let mut next = Vec::with_capacity(faces.len() * 4);
        for [a, b, c] in faces {
            let (ab, bc, ca) = (
                midpoint(a, b, &mut positions),
                midpoint(b, c, &mut positions),
                midpoint(c, a, &mut positions),
            );
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    object(positions, faces.into_iter().map(|f| f.to_vec()).collect())
}

/// Entries and exits of `ray` through `mesh`, over every element.
fn crossings(mesh: &Object, ray: &Ray, test: ElementTest) -> (u32, u32) {
    let space = RaySpace::new(ray);
    let (mut entries, mut exits) = (0, 0);
    for (e, element) in mesh.elements().iter().enumerate() {
        let hit = match test {
            ElementTest::Watertight => intersect_element_watertight(ray, &space, mesh, e),
            _ => intersect_element(ray, mesh, e),
        };
        if hit.is_some() {
            if ray.direction.dot(element.normal()) < 0.0 {
                entries += 1
            } else {
                exits += 1
            }
        }
    }
    (entries, exits)
}

/// Ray `i`: three in four aim at a shared edge (a random point along it, or one of its ends: a
/// shared vertex) from a point outside, within 60 degrees of the outward direction there; one in
/// four is a random ray through the mesh's bounding sphere. Also returns the elements around the
/// aimed point.
fn ray<'a>(
    mesh: &Object,
    edges: &'a [(u32, u32, Vec<u32>)],
    around: &'a [Vec<u32>],
    seed: u64,
    i: u64,
) -> (Ray, &'a [u32]) {
    let u = |d| uniform(seed, i, d);
    let p = mesh.positions();
    let dir = |a: f32, b: f32| {
        let z = 2.0 * a - 1.0;
        let r = (1.0 - z * z).max(0.0).sqrt();
        let phi = std::f32::consts::TAU * b;
        Vec3::new(r * phi.cos(), r * phi.sin(), z)
    };
    if i % 4 == 3 {
        // Through a point well inside (radius 0.5, inside every mesh here): must enter once.
        let origin = dir(u(0), u(1)) * 4.0;
        let target = dir(u(2), u(3)) * 0.5 * u(4);
        return (Ray::new(origin, (target - origin).normalize()), INSIDE);
    }
    let (a, b, faces) = &edges[(u(0) * edges.len() as f32) as usize % edges.len()];
    let (pa, pb) = (p[*a as usize], p[*b as usize]);
    let (target, faces) = match i % 4 {
        0 => (pa, around[*a as usize].as_slice()), // a shared vertex
        _ => (pa + (pb - pa) * u(1), faces.as_slice()), // a point on a shared edge
    };
    // Outward: away from the centre (the meshes are centred on the origin and convex).
    let out = target.normalize();
    let mut d = dir(u(2), u(3));
    if d.dot(out) < 0.5 {
        d = (d - out * d.dot(out)).normalize_or_zero() * 0.866 + out * 0.5;
    }
    let origin = target + d.normalize() * 3.0;
    (Ray::new(origin, (target - origin).normalize()), faces)
}

/// Marks a ray aimed inside the mesh: it must enter exactly once.
const INSIDE: &[u32] = &[u32::MAX];

/// An edge `(a, b)`, `a < b`, with the elements sharing it.
type Edge = (u32, u32, Vec<u32>);

/// Every edge with the elements sharing it, and the elements around every vertex.
fn topology(mesh: &Object) -> (Vec<Edge>, Vec<Vec<u32>>) {
    let mut edges: HashMap<(u32, u32), Vec<u32>> = HashMap::new();
    let mut around = vec![Vec::new(); mesh.positions().len()];
    for e in 0..mesh.elements().len() {
        let v = mesh.element_vertices(e);
        for k in 0..v.len() {
            let (a, b) = (v[k], v[(k + 1) % v.len()]);
            edges
                .entry((a.min(b), a.max(b)))
                .or_default()
                .push(e as u32);
            around[a as usize].push(e as u32);
        }
    }
    let mut edges: Vec<_> = edges.into_iter().map(|((a, b), f)| (a, b, f)).collect();
    edges.sort_unstable();
    (edges, around)
}

/// Runs `count` rays through `mesh`; returns the number of rays that slipped through or were
/// counted twice, under `test`. A ray aimed at a surface point travelling strictly into every
/// element around that point must enter exactly once; every ray must leave as often as it enters,
/// at most once (the meshes are convex).
fn failures(mesh: &Object, count: u64, test: ElementTest) -> u64 {
    let (edges, around) = topology(mesh);
    (0..count)
        .into_par_iter()
        .filter(|&i| {
            let (r, faces) = ray(mesh, &edges, &around, 99, i);
            let must_enter = faces == INSIDE
                || (!faces.is_empty()
                    && faces
                        .iter()
                        .all(|&f| r.direction.dot(mesh.elements()[f as usize].normal()) < -1e-3));
            let (entries, exits) = crossings(mesh, &r, test);
            entries != exits || entries > 1 || (must_enter && entries != 1)
        })
        .count() as u64
}

fn meshes() -> Vec<(&'static str, Object)> {
    vec![
        ("cube", gridded_cube(1, false)),
        ("icosphere 1280", icosphere(3)),
        ("gridded cube, triangles", gridded_cube(8, true)),
        ("gridded cube, quads", gridded_cube(8, false)),
    ]
}

#[test]
fn meshes_are_closed_and_as_described() {
    let m = meshes();
    assert_eq!(m[0].1.elements().len(), 6);
    assert_eq!(m[1].1.elements().len(), 1280);
    assert_eq!(m[2].1.elements().len(), 6 * 64 * 2);
    assert_eq!(m[3].1.elements().len(), 6 * 64);
    // Closed: every edge is shared by exactly two elements, once in each direction.
    for (name, mesh) in &m {
        let mut directed = HashMap::new();
        for e in 0..mesh.elements().len() {
            let v = mesh.element_vertices(e);
            for k in 0..v.len() {
                *directed.entry((v[k], v[(k + 1) % v.len()])).or_insert(0) += 1;
            }
        }
        for (&(a, b), &n) in &directed {
            assert_eq!(n, 1, "{name}");
            assert_eq!(
                directed.get(&(b, a)),
                Some(&1),
                "{name}: edge {a}-{b} is open"
            );
        }
    }
}

/// `rays` rays at shared edges and vertices of every mesh: the watertight test lets none slip
/// through nor count twice.
fn every_mesh_is_watertight(rays: u64) {
    for (name, mesh) in meshes() {
        let bad = failures(&mesh, rays, ElementTest::Watertight);
        println!("{name}: {bad} of {rays} rays failed");
        assert_eq!(bad, 0, "{name}");
    }
}

#[test]
fn watertight_test_never_slips_nor_double_counts() {
    every_mesh_is_watertight(100_000);
}

/// The paper's test decides each element in its own dominant-axis projection: where a closed
/// surface bends, rays exactly through a shared edge or vertex can slip through or count twice.
/// Recorded, not required (docs/RELIABILITY.md).
#[test]
fn paper_test_is_not_watertight_where_the_surface_bends() {
    let bad = failures(&icosphere(3), 100_000, ElementTest::Paper);
    println!("paper test, icosphere 1280: {bad} of 100000 rays failed");
    assert!(bad > 0);
}

#[test]
#[ignore = "10,000,000 rays per mesh: minutes; run with --release -- --ignored"]
fn ten_million_rays_per_mesh() {
    every_mesh_is_watertight(10_000_000);
}

/// Through the intersectors too: the BVH and the brute-force loop (object boxes, then elements)
/// find the same first hit as a scan of every element, for rays at shared edges and vertices.
#[test]
fn intersectors_keep_the_watertight_hits() {
    for (name, mesh) in meshes() {
        let (edges, around) = topology(&mesh);
        let mut scene = Scene::new();
        scene.add_object(mesh.clone());
        let bvh = Bvh::build(&scene);
        for i in 0..20_000u64 {
            let (r, _) = ray(&mesh, &edges, &around, 7, i);
            let space = RaySpace::new(&r);
            let scan = (0..mesh.elements().len())
                .filter_map(|e| {
                    intersect_element_watertight(&r, &space, &mesh, e).map(|t| (t, e as u32))
                })
                .min_by(|a, b| a.0.total_cmp(&b.0));
            for (who, hit) in [
                (
                    "bvh",
                    bvh.closest_hit_with(&scene, &r, None, ElementTest::Watertight),
                ),
                (
                    "brute force",
                    BruteForce.closest_hit_with(&scene, &r, None, ElementTest::Watertight),
                ),
            ] {
                // The same first crossing (where a ray grazes a corner, entering and leaving at
                // one point, the element may differ between equal t).
                assert_eq!(
                    hit.map(|h| h.t),
                    scan.map(|s| s.0),
                    "{name}, {who}, ray {i}"
                );
            }
        }
    }
}

/// Exact ties: axis-aligned rays through the vertices, edges and cell centres of a gridded cube's
/// faces (coordinates multiples of 1/16, exact in binary), and rays lying in a face's plane.
#[test]
fn exact_ties_on_grid_lines() {
    for triangles in [false, true] {
        let mesh = gridded_cube(8, triangles);
        for axis in 0..3 {
            for sign in [1.0f32, -1.0] {
                for j in -20..=20 {
                    for i in -20..=20 {
                        let (a, b) = (i as f32 / 16.0, j as f32 / 16.0);
                        let mut o = Vec3::ZERO;
                        o[axis] = 3.0 * sign;
                        o[(axis + 1) % 3] = a;
                        o[(axis + 2) % 3] = b;
                        let mut d = Vec3::ZERO;
                        d[axis] = -sign;
                        let r = Ray::new(o, d);
                        let (entries, exits) = crossings(&mesh, &r, ElementTest::Watertight);
                        let inside = a.abs() < 1.0 && b.abs() < 1.0;
                        let on_boundary = a.abs() == 1.0 || b.abs() == 1.0;
                        assert_eq!(entries, exits, "{triangles} axis {axis} ray {o}");
                        assert!(entries <= 1, "{triangles} axis {axis} ray {o}");
                        if !on_boundary {
                            assert_eq!(
                                entries,
                                u32::from(inside),
                                "{triangles} axis {axis} ray {o}"
                            );
                        }
                    }
                }
            }
        }
    }
}
