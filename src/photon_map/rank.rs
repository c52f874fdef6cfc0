//! The exact ranking every query shares: candidates' squared distances computed in `f64` from
//! the `f32` coordinates, ranked by `(distance, index on the receiver)`, the `k` best selected;
//! and the margins that make the `f32` trees propose every candidate.

#[allow(clippy::wildcard_imports)]
use super::*;

/// A candidate photon of a receiver: its squared distance from the query point (in `f64`), its
/// index on the receiver and its position. Ranked by distance, then index: the order of every
/// query.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ranked {
    pub(crate) d2: f64,
    pub(crate) item: u32,
    pub(crate) position: Vec3,
}

impl Ranked {
    #[inline]
    pub(crate) fn rank(&self, other: &Self) -> std::cmp::Ordering {
        self.d2
            .total_cmp(&other.d2)
            .then(self.item.cmp(&other.item))
    }
}

/// The two coordinates other than `axis`.
#[inline]
pub(crate) fn in_plane(p: Vec3, axis: usize) -> [f32; 2] {
    [p[(axis + 1) % 3], p[(axis + 2) % 3]]
}

/// The point of plane `axis = at` with in-plane coordinates `c`.
#[inline]
pub(crate) fn from_plane(c: [f32; 2], axis: usize, at: f32) -> Vec3 {
    let mut p = Vec3::ZERO;
    p[axis] = at;
    p[(axis + 1) % 3] = c[0];
    p[(axis + 2) % 3] = c[1];
    p
}

/// Squared distance in `f64`: the metric of every query on a receiver with a 3D tree.
#[inline]
pub(crate) fn distance2(a: Vec3, b: Vec3) -> f64 {
    (a.as_dvec3() - b.as_dvec3()).length_squared()
}

/// Squared distance in `f64` from a photon at in-plane coordinates `c` of a planar receiver to a
/// query point at in-plane coordinates `q` and squared height `h2` above the plane: the metric of
/// every query on a receiver with a 2D tree, `(du^2 + dv^2) + h^2`, evaluated in this order.
#[inline]
pub(crate) fn planar_distance2(c: [f32; 2], q: [f64; 2], h2: f64) -> f64 {
    let du = f64::from(c[0]) - q[0];
    let dv = f64::from(c[1]) - q[1];
    du * du + dv * dv + h2
}

/// The in-plane coordinates of `p` for plane axis `axis`, in `f64`.
#[inline]
pub(crate) fn plane_coords(p: Vec3, axis: usize) -> [f64; 2] {
    [f64::from(p[(axis + 1) % 3]), f64::from(p[(axis + 2) % 3])]
}

/// The radius to ask the `f32` tree for so that it proposes every photon within `radius` (exact
/// `f64` metric) of a query point whose coordinates are at most `scale` in magnitude: the tree's
/// differences of coordinates round by up to an ulp of the larger.
#[inline]
pub(crate) fn tree_radius2(radius: f64, scale: f32) -> f32 {
    if !radius.is_finite() {
        return f32::INFINITY;
    }
    let r = radius * (1.0 + 1e-5) + 1e-6 * (f64::from(scale) + radius);
    // Never zero: the tree's test may be strict, and a photon at distance 0 must be found.
    ((r * r) as f32).max(f32::MIN_POSITIVE)
}

/// The half-width to ask the `f32` tree's Chebyshev (max-norm) query for so that it proposes every
/// photon within `half` of a query point on every axis (exact arithmetic), for a query point whose
/// coordinates are at most `scale` in magnitude and were rounded to `f32`: as [`tree_radius2`].
#[inline]
pub(crate) fn tree_half_width(half: f64, scale: f32) -> f32 {
    if !half.is_finite() {
        return f32::INFINITY;
    }
    let r = half * (1.0 + 1e-5) + 1e-6 * (f64::from(scale) + half);
    (r as f32).max(f32::MIN_POSITIVE)
}

/// Keeps the `k` best of `ranked`, in rank order.
pub(crate) fn select(ranked: &mut Vec<Ranked>, k: usize) {
    let key = Ranked::rank;
    if ranked.len() > k {
        if k == 0 {
            ranked.clear();
            return;
        }
        ranked.select_nth_unstable_by(k - 1, key);
        ranked.truncate(k);
    }
    ranked.sort_unstable_by(key);
}

/// The neighbours, ranked, and the distance to the last.
pub(crate) fn finish(ranked: Vec<(&Group, Ranked)>) -> (Vec<Neighbour>, f32) {
    let near: Vec<Neighbour> = ranked
        .into_iter()
        .map(|(g, r)| Neighbour {
            photon: g.photon(r.item, r.position),
            distance: r.d2.sqrt() as f32,
        })
        .collect();
    let r = near.last().map_or(0.0, |n| n.distance);
    (near, r)
}
