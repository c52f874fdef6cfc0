//! The photons of one receiver: its balanced kd-tree over their positions (2D on an
//! axis-aligned plane, else 3D), their powers, directions and elements beside it, and the
//! queries on it.

use std::num::NonZeroUsize;

use glam::{DVec3, Vec3};
use kiddo::SquaredEuclidean;

use super::rank::{
    Ranked, distance2, from_plane, in_plane, planar_distance2, plane_coords, select, tree_radius2,
};
use crate::scene::ObjectId;
use crate::trace::Photon;

/// Photons per leaf of the trees: four times kiddo's default, which builds faster (fewer levels
/// to partition) and fetches the bake's tiles of candidates as fast, for slower single queries
/// (more photons scanned per leaf visited).
const BUCKET: usize = 128;

/// kiddo's immutable (balanced) tree of `K`-dimensional `f32` points with `u32` items.
pub(crate) type ImmutableKdTree<const K: usize> = kiddo::KdTree<
    f32,
    u32,
    kiddo::Eytzinger,
    kiddo::leaf_strategies::VecOfArenas<f32, u32, K, BUCKET>,
    K,
    BUCKET,
>;

/// The photons' elements on one receiver.
#[derive(Debug)]
pub(crate) enum Elements {
    /// Every photon on the same element (a floor of one polygon): nothing stored per photon.
    One(u32),
    /// Per photon.
    Each(Vec<u32>),
}

/// A receiver's balanced kd-tree, over the photons' positions, items being their indices.
#[derive(Debug)]
pub(crate) enum Tree {
    /// All photons on one axis-aligned plane: a 2D tree of the two other coordinates.
    Planar {
        /// The axis the plane is perpendicular to, and the photons' common coordinate on it.
        axis: usize,
        at: f32,
        tree: ImmutableKdTree<2>,
    },
    Full(ImmutableKdTree<3>),
}

/// The photons of one receiver.
#[derive(Debug)]
pub(crate) struct Group {
    pub(crate) object: ObjectId,
    pub(crate) tree: Tree,
    pub(crate) power: Vec<Vec3>,
    pub(crate) direction: Vec<Vec3>,
    /// On a planar receiver, bit sets of the photons travelling towards `-axis` and towards
    /// `+axis`: which photons face a texel with normal `+-axis`, without reading directions.
    pub(crate) towards: Option<[Vec<u64>; 2]>,
    pub(crate) elements: Elements,
    /// Bounds of the positions.
    pub(crate) lo: Vec3,
    pub(crate) hi: Vec3,
    /// `sqrt(area / (pi n))`, the radius that holds one photon if they were spread evenly over
    /// the bounds' two largest extents: the first guess of a query radius.
    pub(crate) spacing: f64,
    /// Per channel, the largest exponent field of a photon's power less the smallest of a
    /// non-zero one (0 when all are zero).
    pub(crate) power_span: [u32; 3],
}

impl Group {
    pub(crate) fn len(&self) -> usize {
        self.power.len()
    }

    pub(crate) fn photon(&self, item: u32, position: Vec3) -> Photon {
        let i = item as usize;
        Photon {
            position,
            direction: self.direction[i],
            power: self.power[i],
            object: self.object,
            element: match &self.elements {
                Elements::One(e) => *e,
                Elements::Each(v) => v[i],
            },
        }
    }

    /// Calls `f(item, position, d2)` for every photon within `radius` of `q` (inclusive, exact
    /// metric), in the tree's order.
    pub(crate) fn visit_within(&self, q: Vec3, radius: f64, mut f: impl FnMut(u32, Vec3, f64)) {
        if !(radius >= 0.0) || !q.is_finite() {
            return;
        }
        let r2 = radius * radius;
        match &self.tree {
            Tree::Planar { axis, at, tree } => {
                let h = f64::from(q[*axis]) - f64::from(*at);
                let h2 = h * h;
                let q64 = plane_coords(q, *axis);
                planar_candidates(tree, *axis, *at, q, radius, |item, point| {
                    let d2 = planar_distance2(point, q64, h2);
                    if d2 <= r2 {
                        f(item, from_plane(point, *axis, *at), d2);
                    }
                });
            }
            Tree::Full(tree) => {
                let scale = q.abs().max_element();
                tree.query(&q.to_array())
                    .within::<SquaredEuclidean<f32>>(tree_radius2(radius, scale))
                    .unsorted()
                    .with_points()
                    .visit(|r| {
                        let p = Vec3::from_array(r.point);
                        let d2 = distance2(p, q);
                        if d2 <= r2 {
                            f(r.item, p, d2);
                        }
                    });
            }
        }
    }

    /// The distance from `q` to the farthest corner of the bounds: a radius that holds every
    /// photon.
    pub(crate) fn farthest(&self, q: Vec3) -> f64 {
        let (q, lo, hi) = (q.as_dvec3(), self.lo.as_dvec3(), self.hi.as_dvec3());
        (q - lo).abs().max((q - hi).abs()).length()
    }

    /// The distance from `q` to the bounds (0 inside).
    pub(crate) fn nearest_bound(&self, q: Vec3) -> f64 {
        let (q, lo, hi) = (q.as_dvec3(), self.lo.as_dvec3(), self.hi.as_dvec3());
        (lo - q).max(q - hi).max(DVec3::ZERO).length()
    }

    /// The `k` photons nearest to `q` within `reach` (inclusive), ranked, into `out`: a tree
    /// query for the `k` nearest by the tree's own `f32` distances gives the radius that holds
    /// them, and one radius query (with the tree's margin) then finds exactly those within it, by
    /// the exact metric, of which the `k` best are the answer. (Every photon the tree ranks among
    /// its `k` lies within that radius by the exact metric too, so there are at least `k`.)
    pub(crate) fn k_nearest_any(&self, q: Vec3, k: usize, reach: f64, out: &mut Vec<Ranked>) {
        out.clear();
        let k = k.min(self.len());
        if k == 0 || !q.is_finite() || !(reach >= 0.0) {
            return;
        }
        let want = NonZeroUsize::new(k).expect("k > 0");
        let (farthest, scale) = match &self.tree {
            Tree::Planar { axis, tree, .. } => {
                let qp = in_plane(q, *axis);
                let found = tree
                    .query(&qp)
                    .nearest_n::<SquaredEuclidean<f32>>(want)
                    .execute();
                let far = found.iter().map(|r| r.distance).fold(0.0f32, f32::max);
                // In the plane: the height above it is the same for every photon.
                let h = f64::from(q[*axis]) - f64::from(self.plane_at());
                (
                    (f64::from(far) + h * h).sqrt(),
                    qp[0].abs().max(qp[1].abs()),
                )
            }
            Tree::Full(tree) => {
                let found = tree
                    .query(&q.to_array())
                    .nearest_n::<SquaredEuclidean<f32>>(want)
                    .execute();
                let far = found.iter().map(|r| r.distance).fold(0.0f32, f32::max);
                (f64::from(far).sqrt(), q.abs().max_element())
            }
        };
        // The tree's distances err by well under `1e-6 (scale + d) + 1e-5 d`.
        let margin = 4.0 * (1e-6 * (f64::from(scale) + farthest) + 1e-5 * farthest);
        let radius = (farthest + margin).min(reach);
        if !radius.is_finite() {
            self.k_nearest(q, k, reach, &|_| true, out);
            return;
        }
        self.visit_within(q, radius, |item, position, d2| {
            out.push(Ranked { d2, item, position });
        });
        if out.len() < k && radius < reach {
            // Never expected; the exact search is the fallback.
            self.k_nearest(q, k, reach, &|_| true, out);
            return;
        }
        select(out, k);
    }

    /// The photons' common coordinate on the plane of a planar group (0 otherwise).
    pub(crate) fn plane_at(&self) -> f32 {
        match self.tree {
            Tree::Planar { at, .. } => at,
            Tree::Full(_) => 0.0,
        }
    }

    /// The `k` photons nearest to `q` within `reach` (inclusive) among those `keep` accepts,
    /// ranked, into `out` (cleared first): exact, by growing a radius until it holds `k` of them.
    pub(crate) fn k_nearest(
        &self,
        q: Vec3,
        k: usize,
        reach: f64,
        keep: &impl Fn(u32) -> bool,
        out: &mut Vec<Ranked>,
    ) {
        out.clear();
        let k = k.min(self.len());
        if k == 0 || !q.is_finite() || !(reach >= 0.0) {
            return;
        }
        // Past rounding: a radius of `far` holds every photon, by the exact metric too.
        let far = self.farthest(q) * (1.0 + 1e-9) + 1e-300;
        let guess = self.nearest_bound(q) + 1.5 * self.spacing * (k as f64).sqrt();
        let tiny = 1e-7 * f64::from(q.abs().max_element()).max(1e-30);
        let mut radius = guess.max(tiny).min(reach);
        loop {
            out.clear();
            self.visit_within(q, radius, |item, position, d2| {
                if keep(item) {
                    out.push(Ranked { d2, item, position });
                }
            });
            let everything = radius >= reach || radius >= far;
            if out.len() >= k || everything {
                select(out, k);
                return;
            }
            radius = (radius * 2.0).min(reach).min(far);
        }
    }
}

/// Calls `f(item, in-plane coordinates)` for at least every photon of the planar tree `tree`
/// (plane `axis = at`) within `radius` of `q`: the tree's own test, with its margin.
pub(crate) fn planar_candidates(
    tree: &ImmutableKdTree<2>,
    axis: usize,
    at: f32,
    q: Vec3,
    radius: f64,
    mut f: impl FnMut(u32, [f32; 2]),
) {
    let h = f64::from(q[axis]) - f64::from(at);
    let rp2 = radius * radius - h * h;
    if !(rp2 >= 0.0) {
        return;
    }
    let qp = in_plane(q, axis);
    let scale = qp[0].abs().max(qp[1].abs());
    tree.query(&qp)
        .within::<SquaredEuclidean<f32>>(tree_radius2(rp2.sqrt(), scale))
        .unsorted()
        .with_points()
        .visit(|r| f(r.item, r.point));
}

/// Heap bytes of a kiddo immutable tree of `points` points in `dims` dimensions: each point's
/// coordinates and `u32` item, a `(start, end)` extent per leaf, and one split value per stem (as
/// many stems as leaves).
pub(crate) fn tree_bytes(points: usize, leaves: usize, dims: usize) -> usize {
    points * (dims * 4 + 4) + leaves * (2 * std::mem::size_of::<usize>() + 4)
}
