//! Polygons on the surface cut by the charts' triangles: a beam's footprint spanning an edge
//! between charts lands in each chart as the piece of it on that chart.

use std::collections::{HashMap, HashSet};

use glam::{DVec2, Vec2, Vec3};

use super::{EDGE_TOLERANCE, Triangle, UvMapping, inside};
use crate::geometry::{clip_convex, twice_area};
use crate::scene::project;

/// Triangles whose planes' normals agree this closely (cosine) are one plane for a polygon.
const COPLANAR_COSINE: f64 = 1.0 - 1e-6;

/// A corner's position as a key: its bits, with `-0.0` taken as `0.0`.
fn key(p: Vec3) -> [u32; 3] {
    (p + Vec3::ZERO).to_array().map(f32::to_bits)
}

/// Each triangle's neighbours: the triangles sharing an edge with it (two corners' positions, by
/// bits, so a seam's duplicated vertices join their charts), as `start[t]..start[t + 1]` into
/// `list`. Linear in the triangles: each edge is looked up once per triangle that has it.
pub(super) fn neighbours(triangles: &[Triangle]) -> (Vec<u32>, Vec<u32>) {
    let mut ids: HashMap<[u32; 3], u32> = HashMap::new();
    let mut edges: HashMap<(u32, u32), Vec<u32>> = HashMap::new();
    let mut corner_ids = Vec::with_capacity(triangles.len());
    for (t, tri) in triangles.iter().enumerate() {
        let c = tri.position.map(|p| {
            let next = ids.len() as u32;
            *ids.entry(key(p)).or_insert(next)
        });
        for (a, b) in [(c[0], c[1]), (c[1], c[2]), (c[2], c[0])] {
            edges
                .entry((a.min(b), a.max(b)))
                .or_default()
                .push(t as u32);
        }
        corner_ids.push(c);
    }
    let mut start = Vec::with_capacity(triangles.len() + 1);
    let mut list = Vec::new();
    for (t, c) in corner_ids.iter().enumerate() {
        start.push(list.len() as u32);
        let from = list.len();
        for (a, b) in [(c[0], c[1]), (c[1], c[2]), (c[2], c[0])] {
            for &n in &edges[&(a.min(b), a.max(b))] {
                if n as usize != t && !list[from..].contains(&n) {
                    list.push(n);
                }
            }
        }
    }
    start.push(list.len() as u32);
    (start, list)
}

/// A polygon's corners projected along its plane's dominant axis, and twice its area there.
struct Flat {
    axis: usize,
    corners: Vec<DVec2>,
    total: f64,
}

impl UvMapping {
    /// [`SurfaceMapping::split_polygon`](crate::scene::SurfaceMapping::split_polygon): the
    /// polygon whole where one triangle of `element` holds all its corners, else clipped by
    /// each triangle of its plane it meets, found from `element`'s triangles through their
    /// neighbours across edges. The pieces' shares are those of the polygon's area on the
    /// triangles found, scaled to sum to one, so a footprint reaching past the surface's edge
    /// keeps its flux on the surface; a polygon of no area lands whole where its centre is.
    pub(super) fn split(
        &self,
        polygon: &[Vec3; 4],
        element: u32,
        pieces: &mut Vec<([Vec2; 4], f32)>,
    ) -> bool {
        let Some((&lo, &hi)) = self
            .first
            .get(element as usize)
            .zip(self.first.get(element as usize + 1))
        else {
            return false;
        };
        let own = lo as usize..hi as usize;
        let corners = polygon.map(|p| p.as_dvec3());
        for t in &self.triangles[own.clone()] {
            if corners
                .iter()
                .all(|&c| inside(t.barycentric_3d(c)) >= -EDGE_TOLERANCE)
            {
                let uv = corners.map(|c| t.uv_at(t.barycentric_3d(c)).as_vec2());
                pieces.push((uv, 1.0));
                return true;
            }
        }
        let normal = self.normals[element as usize];
        let axis = usize::from(crate::scene::element::dominant_axis(normal));
        let flat: Vec<DVec2> = polygon
            .iter()
            .map(|&p| project(p, axis).as_dvec2())
            .collect();
        let total = twice_area(&flat).abs();
        if !(total > 0.0) {
            // No area: its flux lands whole at its centre, through the triangle holding that.
            let centre = polygon.iter().copied().sum::<Vec3>() / 4.0;
            let Some((t, w)) = self.triangle_at(centre, element) else {
                return false;
            };
            let uv = t.uv_at(w).as_vec2();
            pieces.push(([uv; 4], 1.0));
            return true;
        }
        let first_piece = pieces.len();
        let flat = Flat {
            axis,
            corners: flat,
            total,
        };
        let queue: Vec<u32> = own.map(|t| t as u32).collect();
        self.clip_from(&flat, normal, queue, pieces);
        rescale(&mut pieces[first_piece..]) || {
            pieces.truncate(first_piece);
            false
        }
    }

    /// Pushes the pieces of `flat` on the triangles of its plane (whose normal is `normal`),
    /// searched breadth first from those of `queue` across their edges: only a triangle the
    /// polygon meets leads on to its neighbours.
    fn clip_from(
        &self,
        flat: &Flat,
        normal: Vec3,
        mut queue: Vec<u32>,
        pieces: &mut Vec<([Vec2; 4], f32)>,
    ) {
        let axis = flat.axis;
        let (mut out, mut spare) = (Vec::new(), Vec::new());
        let mut seen: HashSet<u32> = queue.iter().copied().collect();
        let mut next = 0;
        while next < queue.len() {
            let index = queue[next] as usize;
            next += 1;
            let t = &self.triangles[index];
            if f64::from(self.normals[t.element as usize].dot(normal)) < COPLANAR_COSINE {
                continue;
            }
            let clip: Vec<DVec2> = t
                .position
                .iter()
                .map(|&p| project(p, axis).as_dvec2())
                .collect();
            if !clip_convex(&flat.corners, &clip, &mut out, &mut spare) || out.len() < 3 {
                continue;
            }
            if !(twice_area(&out).abs() > 0.0) {
                continue;
            }
            push_fan(t, &clip, &out, flat.total, pieces);
            for &n in &self.adjacent
                [self.adjacent_start[index] as usize..self.adjacent_start[index + 1] as usize]
            {
                if seen.insert(n) {
                    queue.push(n);
                }
            }
        }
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

/// Scales the shares of `pieces` to sum to one; `false` (unchanged) if they sum to none.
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
