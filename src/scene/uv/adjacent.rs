//! Which of a [`UvMapping`](super::UvMapping)'s triangles touch: the bake follows them to cut a
//! beam's footprint spanning an edge between charts (`bake/split.rs`).

use std::collections::HashMap;

use glam::Vec3;

use super::Triangle;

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
