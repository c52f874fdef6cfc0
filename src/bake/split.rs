//! A beam's footprint in texture space: mapped corner by corner through the receiver's
//! mapping, or, on a [`UvMapping`]'s charts, cut by the charts' triangles, so that a footprint
//! spanning an edge between charts lands in each chart as the piece of it on that chart.

use std::any::Any;
use std::collections::HashSet;

use glam::{DVec2, Vec2, Vec3};

use crate::geometry::{clip_convex, twice_area};
use crate::scene::{
    EDGE_TOLERANCE, SurfaceMapping, Triangle, UvMapping, dominant_axis, inside, project,
};

/// `polygon`, a convex polygon on the surface at element `element` of a receiver of `mapping`
/// (a beam's footprint, corner after corner; a triangle repeats its third), in texture
/// coordinates, cut where the mapping is not one affine map across it (an edge between charts,
/// a seam): pieces of up to four corners each, a triangle repeating its third, with the fraction
/// of the polygon's area each holds, appended to `pieces`. Returns `false` where the polygon is
/// not cut (a mapping other than a [`UvMapping`], or nothing found): the bake then maps the
/// corners one by one through [`SurfaceMapping::texture_coordinates`], right for a mapping
/// affine across each polygon.
pub(crate) fn split_polygon(
    mapping: &dyn SurfaceMapping,
    polygon: &[Vec3; 4],
    element: u32,
    pieces: &mut Vec<([Vec2; 4], f32)>,
) -> bool {
    match (mapping as &dyn Any).downcast_ref::<UvMapping>() {
        Some(charts) => split(charts, polygon, element, pieces),
        None => false,
    }
}

/// Triangles whose planes' normals agree this closely (cosine) are one plane for a polygon.
const COPLANAR_COSINE: f64 = 1.0 - 1e-6;

/// [`split_polygon`] on a [`UvMapping`]'s charts: the polygon whole where one triangle of
/// `element` holds all its corners, else clipped by each triangle of its plane it meets, found
/// from `element`'s triangles through their neighbours across edges. The pieces' shares are
/// those of the polygon's area on the triangles found, scaled to sum to one, so a footprint
/// reaching past the surface's edge keeps its flux on the surface; a polygon of no area lands
/// whole where its centre is.
fn split(
    charts: &UvMapping,
    polygon: &[Vec3; 4],
    element: u32,
    pieces: &mut Vec<([Vec2; 4], f32)>,
) -> bool {
    let Some((&lo, &hi)) = charts
        .first
        .get(element as usize)
        .zip(charts.first.get(element as usize + 1))
    else {
        return false;
    };
    let own = lo as usize..hi as usize;
    let corners = polygon.map(|p| p.as_dvec3());
    for t in &charts.triangles[own.clone()] {
        if corners
            .iter()
            .all(|&c| inside(t.barycentric_3d(c)) >= -EDGE_TOLERANCE)
        {
            let uv = corners.map(|c| t.uv_at(t.barycentric_3d(c)).as_vec2());
            pieces.push((uv, 1.0));
            return true;
        }
    }
    let normal = charts.normals[element as usize];
    let axis = usize::from(dominant_axis(normal));
    let flat: Vec<DVec2> = polygon
        .iter()
        .map(|&p| project(p, axis).as_dvec2())
        .collect();
    let total = twice_area(&flat).abs();
    if !(total > 0.0) {
        // No area: its flux lands whole at its centre, through the triangle holding that.
        let centre = polygon.iter().copied().sum::<Vec3>() / 4.0;
        let Some((t, w)) = charts.triangle_at(centre, element) else {
            return false;
        };
        let uv = t.uv_at(w).as_vec2();
        pieces.push(([uv; 4], 1.0));
        return true;
    }
    let first_piece = pieces.len();
    let (mut out, mut spare) = (Vec::new(), Vec::new());
    let mut queue: Vec<u32> = own.map(|t| t as u32).collect();
    let mut seen: HashSet<u32> = queue.iter().copied().collect();
    let mut next = 0;
    while next < queue.len() {
        let index = queue[next] as usize;
        next += 1;
        let t = &charts.triangles[index];
        if f64::from(charts.normals[t.element as usize].dot(normal)) < COPLANAR_COSINE {
            continue;
        }
        let clip: Vec<DVec2> = t
            .position
            .iter()
            .map(|&p| project(p, axis).as_dvec2())
            .collect();
        if !clip_convex(&flat, &clip, &mut out, &mut spare) || out.len() < 3 {
            continue;
        }
        if !(twice_area(&out).abs() > 0.0) {
            continue;
        }
        push_fan(t, &clip, &out, total, pieces);
        // Only a triangle the polygon meets leads on to its neighbours.
        for &n in &charts.adjacent
            [charts.adjacent_start[index] as usize..charts.adjacent_start[index + 1] as usize]
        {
            if seen.insert(n) {
                queue.push(n);
            }
        }
    }
    rescale(&mut pieces[first_piece..]) || {
        pieces.truncate(first_piece);
        false
    }
}

/// Pushes the piece `out` of a polygon of twice the area `total` on triangle `t` (projected as
/// `clip`), as a fan of pieces of at most four corners each, their corners in texture space by
/// their barycentric coordinates in the triangle's projection, each with its share of `total`.
fn push_fan(
    t: &Triangle,
    clip: &[DVec2],
    out: &[DVec2],
    total: f64,
    pieces: &mut Vec<([Vec2; 4], f32)>,
) {
    let to_uv = |p: DVec2| {
        let [a, b, c] = [clip[0], clip[1], clip[2]];
        let d = (b - a).perp_dot(c - a);
        let s = (p - a).perp_dot(c - a) / d;
        let r = (b - a).perp_dot(p - a) / d;
        t.uv_at([1.0 - s - r, s, r]).as_vec2()
    };
    let uv: Vec<Vec2> = out.iter().map(|&p| to_uv(p)).collect();
    let mut k = 1;
    while k + 1 < uv.len() {
        let end = (k + 2).min(uv.len() - 1);
        let fan: Vec<DVec2> = std::iter::once(out[0])
            .chain(out[k..=end].iter().copied())
            .collect();
        let piece = if end == k + 2 {
            [uv[0], uv[k], uv[k + 1], uv[k + 2]]
        } else {
            [uv[0], uv[k], uv[k + 1], uv[k + 1]]
        };
        pieces.push((piece, (twice_area(&fan).abs() / total) as f32));
        k = end;
    }
}

/// Scales the shares of `pieces` to sum to one: `false` (nothing scaled) if they sum to none.
fn rescale(pieces: &mut [([Vec2; 4], f32)]) -> bool {
    let found: f64 = pieces.iter().map(|&(_, s)| f64::from(s)).sum();
    if !(found > 0.0) {
        return false;
    }
    for piece in pieces {
        piece.1 = (f64::from(piece.1) / found) as f32;
    }
    true
}
