//! Polygons on the surface cut by the charts' triangles: a beam's footprint spanning an edge
//! between charts lands in each chart as the piece of it on that chart.

use std::collections::HashMap;

use glam::{DVec2, Vec2, Vec3};

use super::{EDGE_TOLERANCE, Triangle, UvMapping, inside};
use crate::geometry::clip_convex;
use crate::scene::project;

/// Triangles whose planes' normals agree this closely (cosine) are one plane for a polygon.
const COPLANAR_COSINE: f64 = 1.0 - 1e-6;

/// Each triangle's neighbours: the triangles sharing a corner's position with it (by bits, so a
/// seam's duplicated vertices join their charts), as `start[t]..start[t + 1]` into `list`.
pub(super) fn neighbours(triangles: &[Triangle]) -> (Vec<u32>, Vec<u32>) {
    let mut ids: HashMap<[u32; 3], u32> = HashMap::new();
    let corner_ids: Vec<[u32; 3]> = triangles
        .iter()
        .map(|t| {
            t.position.map(|p| {
                let next = ids.len() as u32;
                *ids.entry(p.to_array().map(f32::to_bits)).or_insert(next)
            })
        })
        .collect();
    let (starts, by_vertex) = crate::geometry::counting_sort(ids.len(), triangles.len(), |t| {
        corner_ids[t].map(|v| v as usize)
    });
    let mut start = Vec::with_capacity(triangles.len() + 1);
    let mut list = Vec::new();
    for (t, corners) in corner_ids.iter().enumerate() {
        start.push(list.len() as u32);
        let from = list.len();
        for &v in corners {
            for &n in &by_vertex[starts[v as usize]..starts[v as usize + 1]] {
                if n as usize != t && !list[from..].contains(&n) {
                    list.push(n);
                }
            }
        }
    }
    start.push(list.len() as u32);
    (start, list)
}

impl UvMapping {
    /// [`SurfaceMapping::split_polygon`](crate::scene::SurfaceMapping::split_polygon): the
    /// polygon whole where one triangle of `element` holds all its corners, else clipped by
    /// each triangle of its plane it meets, found from `element`'s triangles through their
    /// neighbours.
    pub(super) fn split(
        &self,
        polygon: &[Vec3; 4],
        element: u32,
        pieces: &mut Vec<([Vec2; 4], f32)>,
    ) -> bool {
        let Some(range) = self
            .first
            .get(element as usize)
            .zip(self.first.get(element as usize + 1))
        else {
            return false;
        };
        let own = *range.0 as usize..*range.1 as usize;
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
        let total = crate::geometry::twice_area(&flat).abs();
        if !(total > 0.0) {
            return false;
        }
        let (mut out, mut spare) = (Vec::new(), Vec::new());
        let mut queue: Vec<u32> = own.map(|t| t as u32).collect();
        let mut seen = queue.clone();
        let mut next = 0;
        while next < queue.len() {
            let t = &self.triangles[queue[next] as usize];
            let from_own = next < (*range.1 - *range.0) as usize;
            next += 1;
            let n = self.normals[t.element as usize];
            if f64::from(n.dot(normal)) < COPLANAR_COSINE {
                continue;
            }
            let clip: Vec<DVec2> = t
                .position
                .iter()
                .map(|&p| project(p, axis).as_dvec2())
                .collect();
            if !clip_convex(&flat, &clip, &mut out, &mut spare) || out.len() < 3 {
                if !from_own {
                    continue;
                }
            } else {
                let a = crate::geometry::twice_area(&out).abs();
                if a > 0.0 {
                    // The piece's corners in texture space, by their barycentric coordinates in
                    // the triangle's projection.
                    let to_uv = |p: DVec2| {
                        let [a, b, c] = [clip[0], clip[1], clip[2]];
                        let d = (b - a).perp_dot(c - a);
                        let s = (p - a).perp_dot(c - a) / d;
                        let r = (b - a).perp_dot(p - a) / d;
                        t.uv_at([1.0 - s - r, s, r]).as_vec2()
                    };
                    let uv: Vec<Vec2> = out.iter().map(|&p| to_uv(p)).collect();
                    // A fan of at most four corners each.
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
                        let share = crate::geometry::twice_area(&fan).abs() / total;
                        pieces.push((piece, share as f32));
                        k = end;
                    }
                } else if !from_own {
                    continue;
                }
            }
            let t = queue[next - 1] as usize;
            for &n in
                &self.adjacent[self.adjacent_start[t] as usize..self.adjacent_start[t + 1] as usize]
            {
                if !seen.contains(&n) {
                    seen.push(n);
                    queue.push(n);
                }
            }
        }
        true
    }
}
