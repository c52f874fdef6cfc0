//! The photon map: photons in balanced kd-trees, queried for nearest neighbours.
//!
//! Third stage of `scene -> trace -> photon_map -> bake`. It consumes the [`Photon`]s tracing
//! returned. The kd-trees (kiddo's immutable, balanced trees) stay private: radii are radii in
//! this API, and squared distances stay inside.
//!
//! # Layout
//! One tree per receiver. A receiver whose photons all lie on one axis-aligned plane (a floor, a
//! wall) gets a 2D tree over its two in-plane coordinates, which splits only coordinates that
//! vary and is several times faster per query than a 3D tree; other receivers get a 3D tree.
//! The tree holds the photons' positions; beside it each photon keeps its power and direction
//! (and its element, when its receiver has more than one): 36 bytes and a little more per photon
//! for a planar receiver, tree included (see [`PhotonMap::heap_bytes`]).
//!
//! # Exact neighbours
//! Every query is exact in the same arithmetic: a photon's distance from the query point is
//! computed in `f64` from the `f32` coordinates, the tree only proposes candidates (with a
//! margin for its own `f32` arithmetic), and photons are ranked by `(distance, index)`, the
//! index being the photon's place in emission order on its receiver. So the `k` nearest are one
//! well-defined set, whichever way they are searched for: the bake's tiles of texels, which share
//! candidates, find exactly what independent queries find.

use std::num::NonZeroUsize;

use glam::{DVec3, Vec3};
use kiddo::{Chebyshev, SquaredEuclidean};

/// Photons per leaf of the trees: four times kiddo's default, which builds faster (fewer levels
/// to partition: 3% fewer instructions for the pool's build and bake of 1M photons than 64 per
/// leaf) and fetches the bake's tiles of candidates as fast, for slower single queries (about 15%
/// for `nearest` with `k = 16`).
const BUCKET: usize = 128;

/// kiddo's immutable (balanced) tree of `K`-dimensional `f32` points with `u32` items.
type ImmutableKdTree<const K: usize> = kiddo::KdTree<
    f32,
    u32,
    kiddo::Eytzinger,
    kiddo::leaf_strategies::VecOfArenas<f32, u32, K, BUCKET>,
    K,
    BUCKET,
>;

use crate::error::{Error, Result};
use crate::scene::ObjectId;
use crate::trace::BeamTrace;
pub use crate::trace::{Beam, Photon};

/// One photon found by a query, with its distance from the query point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Neighbour {
    /// The photon.
    pub photon: Photon,
    /// Its Euclidean distance from the query point.
    pub distance: f32,
}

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

/// The photons' elements on one receiver.
#[derive(Debug)]
enum Elements {
    /// Every photon on the same element (a floor of one polygon): nothing stored per photon.
    One(u32),
    /// Per photon.
    Each(Vec<u32>),
}

/// A receiver's balanced kd-tree, over the photons' positions, items being their indices.
#[derive(Debug)]
enum Tree {
    /// All photons on one axis-aligned plane: a 2D tree of the two other coordinates.
    Planar {
        /// The axis the plane is perpendicular to, and the photons' common coordinate on it.
        axis: usize,
        at: f32,
        tree: ImmutableKdTree<2>,
    },
    Full(ImmutableKdTree<3>),
}

/// Each photon's power and direction, as a group keeps them.
type PowersAndDirections = (Vec<Vec3>, Vec<Vec3>);

/// The photons of one receiver.
#[derive(Debug)]
struct Group {
    object: ObjectId,
    tree: Tree,
    power: Vec<Vec3>,
    direction: Vec<Vec3>,
    /// On a planar receiver, bit sets of the photons travelling towards `-axis` and towards
    /// `+axis`: which photons face a texel with normal `+-axis`, without reading directions.
    towards: Option<[Vec<u64>; 2]>,
    elements: Elements,
    /// Bounds of the positions.
    lo: Vec3,
    hi: Vec3,
    /// `sqrt(area / (pi n))`, the radius that holds one photon if they were spread evenly over
    /// the bounds' two largest extents: the first guess of a query radius.
    spacing: f64,
    /// Per channel, the largest exponent field of a photon's power less the smallest of a
    /// non-zero one (0 when all are zero).
    power_span: [u32; 3],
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
fn tree_radius2(radius: f64, scale: f32) -> f32 {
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
fn tree_half_width(half: f64, scale: f32) -> f32 {
    if !half.is_finite() {
        return f32::INFINITY;
    }
    let r = half * (1.0 + 1e-5) + 1e-6 * (f64::from(scale) + half);
    (r as f32).max(f32::MIN_POSITIVE)
}

impl Group {
    fn len(&self) -> usize {
        self.power.len()
    }

    fn photon(&self, item: u32, position: Vec3) -> Photon {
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
    fn visit_within(&self, q: Vec3, radius: f64, mut f: impl FnMut(u32, Vec3, f64)) {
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
    fn farthest(&self, q: Vec3) -> f64 {
        let (q, lo, hi) = (q.as_dvec3(), self.lo.as_dvec3(), self.hi.as_dvec3());
        (q - lo).abs().max((q - hi).abs()).length()
    }

    /// The distance from `q` to the bounds (0 inside).
    fn nearest_bound(&self, q: Vec3) -> f64 {
        let (q, lo, hi) = (q.as_dvec3(), self.lo.as_dvec3(), self.hi.as_dvec3());
        (lo - q).max(q - hi).max(DVec3::ZERO).length()
    }

    /// The `k` photons nearest to `q` within `reach` (inclusive), ranked, into `out`: a tree
    /// query for the `k` nearest by the tree's own `f32` distances gives the radius that holds
    /// them, and one radius query (with the tree's margin) then finds exactly those within it, by
    /// the exact metric, of which the `k` best are the answer. (Every photon the tree ranks among
    /// its `k` lies within that radius by the exact metric too, so there are at least `k`.)
    fn k_nearest_any(&self, q: Vec3, k: usize, reach: f64, out: &mut Vec<Ranked>) {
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
    fn plane_at(&self) -> f32 {
        match self.tree {
            Tree::Planar { at, .. } => at,
            Tree::Full(_) => 0.0,
        }
    }

    /// The `k` photons nearest to `q` within `reach` (inclusive) among those `keep` accepts,
    /// ranked, into `out` (cleared first): exact, by growing a radius until it holds `k` of them.
    fn k_nearest(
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
fn planar_candidates(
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

/// Photons stored for density estimation: one balanced kd-tree per receiver, built once.
///
/// ```
/// use caustics::photon_map::PhotonMap;
/// use caustics::trace::Photon;
/// use glam::Vec3;
/// # fn main() -> caustics::Result<()> {
/// # let id = {
/// #     let mut s = caustics::scene::Scene::new();
/// #     s.add_object(caustics::scene::surfaces::rectangle(glam::Vec2::ZERO, glam::Vec2::ONE, 0.0, caustics::scene::Material::receiver()).unwrap())
/// # };
/// let photons: Vec<Photon> = (0..100)
///     .map(|i| Photon {
///         position: Vec3::new(i as f32, 0.0, 0.0),
///         direction: Vec3::NEG_Z,
///         power: Vec3::ONE,
///         object: id,
///         element: 0,
///     })
///     .collect();
/// let map = PhotonMap::build(photons)?;
/// let (near, radius) = map.nearest(Vec3::new(10.2, 0.0, 0.0), 3);
/// assert_eq!(near.len(), 3);
/// assert!((radius - 1.2).abs() < 1e-5); // photons at 10, 11, 9
/// assert_eq!(map.within(Vec3::new(10.2, 0.0, 0.0), 1.5).len(), 3);
/// # Ok(()) }
/// ```
#[derive(Debug, Default)]
pub struct PhotonMap {
    /// Sorted by object.
    groups: Vec<Group>,
    len: usize,
    /// Beams (from [`PhotonMap::with_beams`]), sorted by object, in emission order within one.
    beams: Vec<Beam>,
}

impl PhotonMap {
    /// The largest number of photons a map accepts: 2^26, as
    /// [`TraceOptions::MAX_PHOTONS`](crate::trace::TraceOptions::MAX_PHOTONS).
    pub const MAX_PHOTONS: usize = 1 << 26;

    /// The largest magnitude of a photon coordinate a map accepts: 1e18 scene units, so that
    /// squared distances stay finite in the tree's `f32` arithmetic.
    pub const MAX_COORDINATE: f32 = 1e18;

    /// Builds the map: photons are grouped by the receiver they landed on (keeping their order
    /// within one), and each group gets a balanced kd-tree over the positions, built in parallel.
    /// Building an empty map is fine: every query then finds nothing.
    ///
    /// # Errors
    /// [`Error::TooManyPhotons`] past [`PhotonMap::MAX_PHOTONS`] (checked before the tree is
    /// allocated); [`Error::InvalidPhoton`] for a photon with a non-finite position or one beyond
    /// [`PhotonMap::MAX_COORDINATE`], a direction
    /// that is not finite and non-zero, or a power that is not finite and non-negative (tracing
    /// never makes one; a photon built by hand may).
    pub fn build(photons: Vec<Photon>) -> Result<Self> {
        use rayon::prelude::*;
        if photons.len() > Self::MAX_PHOTONS {
            return Err(Error::TooManyPhotons {
                requested: photons.len(),
                max: Self::MAX_PHOTONS,
            });
        }
        // One pass: the first invalid photon, and whether all are on the first one's receiver.
        let Some(first) = photons.first().map(|p| p.object) else {
            return Ok(Self::default());
        };
        const CHUNK: usize = 4096;
        let (bad, single) = photons
            .par_chunks(CHUNK)
            .enumerate()
            .map(|(c, chunk)| {
                let mut single = true;
                let mut all_valid = true;
                for p in chunk {
                    single &= p.object == first;
                    all_valid &= valid(p);
                }
                let bad = (!all_valid)
                    .then(|| c * CHUNK + chunk.iter().position(|p| !valid(p)).unwrap_or(0));
                (bad, single)
            })
            .reduce(
                || (None, true),
                |a, b| {
                    let bad = match (a.0, b.0) {
                        (Some(x), Some(y)) => Some(x.min(y)),
                        (x, y) => x.or(y),
                    };
                    (bad, a.1 && b.1)
                },
            );
        if let Some(index) = bad {
            let reason = invalid_reason(&photons[index]);
            return Err(Error::InvalidPhoton { index, reason });
        }
        let len = photons.len();
        let groups = if single {
            vec![Group::build(first, &photons)]
        } else {
            // Each receiver's photons, in emission order (the sort is stable), one receiver
            // after another.
            let mut sorted = photons;
            sorted.par_sort_by_key(|p| p.object);
            let mut groups = Vec::new();
            let mut start = 0;
            while start < sorted.len() {
                let object = sorted[start].object;
                let end = start + sorted[start..].partition_point(|p| p.object == object);
                groups.push(Group::build(object, &sorted[start..end]));
                start = end;
            }
            groups
        };
        Ok(Self {
            groups,
            len,
            beams: Vec::new(),
        })
    }

    /// The map of a [`trace_beams`](crate::trace::trace_beams) run: its photons in the trees,
    /// its beams beside them ([`PhotonMap::with_beams`]), for
    /// [`Estimator::Beams`](crate::bake::Estimator::Beams).
    ///
    /// # Errors
    /// As [`PhotonMap::build`] and [`PhotonMap::with_beams`].
    pub fn build_beams(traced: BeamTrace) -> Result<Self> {
        Self::build(traced.photons)?.with_beams(traced.beams)
    }

    /// The map with `beams` added, grouped by receiver (keeping their order within one). The
    /// beams are not in the trees: only the bake's [`Estimator::Beams`](crate::bake::Estimator::Beams)
    /// reads them.
    ///
    /// ```
    /// use caustics::photon_map::PhotonMap;
    /// use caustics::scene::ObjectId;
    /// use caustics::trace::Beam;
    /// use glam::Vec3;
    /// # fn main() -> caustics::Result<()> {
    /// # let mut scene = caustics::scene::Scene::new();
    /// # let floor: ObjectId = scene.add_object(caustics::scene::surfaces::rectangle(
    /// #     glam::Vec2::ZERO, glam::Vec2::ONE, 0.0, caustics::scene::Material::receiver())?);
    /// let square = Beam {
    ///     object: floor,
    ///     element: 0,
    ///     corners: [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
    ///     power: Vec3::ONE,
    ///     direction: Vec3::NEG_Z,
    /// };
    /// let map = PhotonMap::default().with_beams(vec![square])?;
    /// assert_eq!(map.beams_on(floor).len(), 1);
    /// // A bow tie goes around no convex polygon.
    /// let bow_tie = Beam { corners: [Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0)], ..square };
    /// assert!(PhotonMap::default().with_beams(vec![bow_tie]).is_err());
    /// # Ok(()) }
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidBeam`] for a beam with a non-finite corner, corners that do not go around a
    /// convex polygon, a power that is not finite and non-negative, or a direction that is not
    /// finite and non-zero; [`Error::TooManyPhotons`]
    /// past [`PhotonMap::MAX_PHOTONS`] beams.
    pub fn with_beams(mut self, mut beams: Vec<Beam>) -> Result<Self> {
        if beams.len() > Self::MAX_PHOTONS {
            return Err(Error::TooManyPhotons {
                requested: beams.len(),
                max: Self::MAX_PHOTONS,
            });
        }
        for (index, beam) in beams.iter().enumerate() {
            if let Some(reason) = crate::trace::beam_invalid_reason(beam) {
                return Err(Error::InvalidBeam { index, reason });
            }
        }
        beams.sort_by_key(|b| b.object);
        self.beams = beams;
        Ok(self)
    }

    /// Every beam of the map, grouped by receiver (in the order of their [`ObjectId`]s).
    #[must_use]
    pub fn beams(&self) -> &[Beam] {
        &self.beams
    }

    /// The beams landed on receiver `object`, in emission order (empty if none).
    #[must_use]
    pub fn beams_on(&self, object: ObjectId) -> &[Beam] {
        let start = self.beams.partition_point(|b| b.object < object);
        let end = self.beams.partition_point(|b| b.object <= object);
        &self.beams[start..end]
    }

    /// The number of photons stored.
    #[must_use]
    pub fn len(&self) -> usize {
        self.len
    }

    /// `true` if no photon is stored.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The memory the map holds on the heap, in bytes: each receiver's tree (the positions, the
    /// items, the leaf table and split values) and each photon's power, direction and, on
    /// receivers of several elements, element. Divide by [`PhotonMap::len`] for the cost of a
    /// stored photon.
    #[must_use]
    pub fn heap_bytes(&self) -> usize {
        self.groups
            .iter()
            .map(|g| {
                let tree = match &g.tree {
                    Tree::Planar { tree, .. } => tree_bytes(tree.size(), tree.leaf_count(), 2),
                    Tree::Full(tree) => tree_bytes(tree.size(), tree.leaf_count(), 3),
                };
                let elements = match &g.elements {
                    Elements::One(_) => 0,
                    Elements::Each(v) => v.capacity() * 4,
                };
                let sides = g
                    .towards
                    .as_ref()
                    .map_or(0, |[a, b]| (a.capacity() + b.capacity()) * 8);
                tree + (g.power.capacity() + g.direction.capacity()) * 12 + elements + sides
            })
            .sum::<usize>()
            + self.groups.capacity() * std::mem::size_of::<Group>()
            + self.beams.capacity() * std::mem::size_of::<Beam>()
    }

    /// A copy of every photon stored, grouped by receiver (in the order of their [`ObjectId`]s),
    /// in emission order within one.
    #[must_use]
    pub fn photons(&self) -> Vec<Photon> {
        self.groups.iter().flat_map(|g| g.photons()).collect()
    }

    /// A copy of the photons stored on receiver `object`, in emission order (empty if none).
    #[must_use]
    pub fn photons_on(&self, object: ObjectId) -> Vec<Photon> {
        self.group(object).map(Group::photons).unwrap_or_default()
    }

    /// The number of photons stored on receiver `object`.
    #[must_use]
    pub fn len_on(&self, object: ObjectId) -> usize {
        self.group(object).map_or(0, Group::len)
    }

    fn group(&self, object: ObjectId) -> Option<&Group> {
        self.groups
            .binary_search_by_key(&object, |g| g.object)
            .ok()
            .map(|i| &self.groups[i])
    }

    /// The `k` photons nearest to `point` over all receivers, nearest first, and the distance to
    /// the farthest of them (0 when none is found). Fewer than `k` if the map holds fewer. Equal
    /// distances are ranked by receiver, then emission order.
    #[must_use]
    pub fn nearest(&self, point: Vec3, k: usize) -> (Vec<Neighbour>, f32) {
        let mut all = Vec::new();
        let mut ranked = Vec::new();
        for g in &self.groups {
            g.k_nearest_any(point, k, f64::INFINITY, &mut ranked);
            all.extend(ranked.iter().map(|r| (g, *r)));
        }
        // Stable: equal distances keep the receivers' order.
        all.sort_by(|a, b| a.1.d2.total_cmp(&b.1.d2));
        all.truncate(k);
        finish(all)
    }

    /// The `k` photons of receiver `object` nearest to `point` within distance `max_radius`
    /// (inclusive; `f32::INFINITY` for no bound), nearest first, and the distance to the farthest
    /// of them (0 when none is found). Equal distances are ranked by emission order.
    #[must_use]
    pub fn nearest_on(
        &self,
        object: ObjectId,
        point: Vec3,
        k: usize,
        max_radius: f32,
    ) -> (Vec<Neighbour>, f32) {
        let mut ranked = Vec::new();
        let Some(g) = self.group(object) else {
            return (Vec::new(), 0.0);
        };
        g.k_nearest_any(point, k, f64::from(max_radius), &mut ranked);
        finish(ranked.into_iter().map(|r| (g, r)).collect())
    }

    /// Every photon within distance `radius` of `point` (inclusive), over all receivers, nearest
    /// first.
    #[must_use]
    pub fn within(&self, point: Vec3, radius: f32) -> Vec<Neighbour> {
        let mut all = Vec::new();
        for g in &self.groups {
            g.visit_within(point, f64::from(radius), |item, position, d2| {
                all.push((d2, g.photon(item, position)));
            });
        }
        all.sort_by(|a, b| a.0.total_cmp(&b.0));
        all.into_iter()
            .map(|(d2, photon)| Neighbour {
                photon,
                distance: d2.sqrt() as f32,
            })
            .collect()
    }

    /// The photons of receiver `object`, for the bake's gathering.
    pub(crate) fn receiver(&self, object: ObjectId) -> Option<ReceiverPhotons<'_>> {
        self.group(object).map(|group| ReceiverPhotons { group })
    }
}

/// The photons of one receiver, as the bake gathers them: by index on the receiver.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ReceiverPhotons<'a> {
    group: &'a Group,
}

impl ReceiverPhotons<'_> {
    pub(crate) fn len(&self) -> usize {
        self.group.len()
    }

    /// Photon `item`'s power.
    #[inline]
    pub(crate) fn power(&self, item: u32) -> Vec3 {
        self.group.power[item as usize]
    }

    /// Per channel, the span of the exponents of the photons' powers: any sum of `n` of them
    /// (each possibly halved) is exact in `f64` when the span, plus one, is at most
    /// `28 - bits(n)`.
    pub(crate) fn power_span(&self) -> [u32; 3] {
        self.group.power_span
    }

    /// The summed power of the receiver's photons, in `f64`: the same bits at any thread count
    /// (fixed chunks, summed in order).
    pub(crate) fn total_power(&self) -> DVec3 {
        use rayon::prelude::*;
        let parts: Vec<DVec3> = self
            .group
            .power
            .par_chunks(4096)
            .map(|c| c.iter().map(|p| p.as_dvec3()).sum::<DVec3>())
            .collect();
        parts.iter().sum()
    }

    /// Photon `item`'s direction.
    #[inline]
    pub(crate) fn direction(&self, item: u32) -> Vec3 {
        self.group.direction[item as usize]
    }

    /// Whether a photon faces a surface of unit normal `n` (arrives at its front:
    /// `direction · n < 0`), as a test of the photon's index. On a planar receiver with `n` along
    /// the plane's axis the product is exactly `direction[axis] * n[axis]` (the other terms are
    /// zeros), so the test reads a bit set instead of the directions.
    pub(crate) fn facing(&self, n: Vec3) -> impl Fn(u32) -> bool + Copy + '_ {
        let group = self.group;
        let side = match (&group.tree, &group.towards) {
            (Tree::Planar { axis, .. }, Some(_))
                if n[(axis + 1) % 3] == 0.0 && n[(axis + 2) % 3] == 0.0 =>
            {
                // Facing a `+axis` normal: travelling towards `-axis`.
                if n[*axis] > 0.0 {
                    Some(0)
                } else if n[*axis] < 0.0 {
                    Some(1)
                } else {
                    None
                }
            }
            _ => None,
        };
        move |item: u32| match (side, &group.towards) {
            (Some(s), Some(bits)) => bits[s][item as usize / 64] >> (item % 64) & 1 == 1,
            _ => group.direction[item as usize].dot(n) < 0.0,
        }
    }

    /// The axis-aligned plane all the photons lie on, as `(axis, coordinate)`, if there is one.
    pub(crate) fn plane(&self) -> Option<(usize, f32)> {
        match self.group.tree {
            Tree::Planar { axis, at, .. } => Some((axis, at)),
            Tree::Full(_) => None,
        }
    }

    /// Calls `f(item, position, d2)` for every photon within `radius` of `q` (inclusive).
    pub(crate) fn visit_within(&self, q: Vec3, radius: f64, f: impl FnMut(u32, Vec3, f64)) {
        self.group.visit_within(q, radius, f);
    }

    /// On a planar receiver, calls `f(item, in-plane coordinates)` for at least every photon
    /// whose in-plane coordinates lie within `half` of `centre` on both axes (a superset: the
    /// tree's own max-norm test with its margin, no exact filter). Does nothing on other
    /// receivers.
    pub(crate) fn visit_candidates_in_square(
        &self,
        centre: [f64; 2],
        half: f64,
        mut f: impl FnMut(u32, [f32; 2]),
    ) {
        if let Tree::Planar { tree, .. } = &self.group.tree
            && half >= 0.0
            && centre[0].is_finite()
            && centre[1].is_finite()
        {
            let q = [centre[0] as f32, centre[1] as f32];
            let scale = q[0].abs().max(q[1].abs());
            tree.query(&q)
                .within::<Chebyshev<f32>>(tree_half_width(half, scale))
                .unsorted()
                .with_points()
                .visit(|r| f(r.item, r.point));
        }
    }

    /// The `k` nearest photons to `q` within `reach` among those `keep` accepts, ranked, into
    /// `out`.
    pub(crate) fn k_nearest(
        &self,
        q: Vec3,
        k: usize,
        reach: f64,
        keep: &impl Fn(u32) -> bool,
        out: &mut Vec<Ranked>,
    ) {
        self.group.k_nearest(q, k, reach, keep, out);
    }
}

impl Group {
    fn build(object: ObjectId, members: &[Photon]) -> Self {
        use rayon::prelude::*;
        let first = members[0];
        // One pass for the bounds, the axes on which every photon shares the first one's
        // coordinate, and whether they share its element.
        // The power's bits: for non-negative floats they order as the values do (a zero, less
        // one, wraps to the largest `u32` and never counts as the smallest).
        let bits = |p: Vec3| glam::UVec3::new(p.x.to_bits(), p.y.to_bits(), p.z.to_bits());
        let (lo, hi, shared, (big, small)) = members
            .par_chunks(4096)
            .map(|chunk| {
                let (mut lo, mut hi) = (first.position, first.position);
                let mut shared = [true; 4];
                let (mut big, mut small) = (glam::UVec3::ZERO, glam::UVec3::MAX);
                for p in chunk {
                    lo = lo.min(p.position);
                    hi = hi.max(p.position);
                    shared[0] &= p.position.x == first.position.x;
                    shared[1] &= p.position.y == first.position.y;
                    shared[2] &= p.position.z == first.position.z;
                    shared[3] &= p.element == first.element;
                    let b = bits(p.power);
                    big = big.max(b);
                    small = small.min(b.wrapping_sub(glam::UVec3::ONE));
                }
                (lo, hi, shared, (big, small))
            })
            .reduce(
                || {
                    (
                        first.position,
                        first.position,
                        [true; 4],
                        (glam::UVec3::ZERO, glam::UVec3::MAX),
                    )
                },
                |a, b| {
                    let s = [
                        a.2[0] & b.2[0],
                        a.2[1] & b.2[1],
                        a.2[2] & b.2[2],
                        a.2[3] & b.2[3],
                    ];
                    (
                        a.0.min(b.0),
                        a.1.max(b.1),
                        s,
                        (a.3.0.max(b.3.0), a.3.1.min(b.3.1)),
                    )
                },
            );
        // Subnormals count as the smallest normal exponent.
        let exponent = |b: u32| (b >> 23).max(1);
        let power_span = [0, 1, 2].map(|c| {
            if small[c] == u32::MAX {
                0
            } else {
                exponent(big[c]) - exponent(small[c] + 1)
            }
        });
        let planar = (0..3).rev().find(|&a| shared[a]);
        // Everything kept per photon beside the tree, built while the tree is (its first
        // partition, of every photon, runs on one thread).
        let rest = || {
            let (power, direction): PowersAndDirections =
                members.par_iter().map(|p| (p.power, p.direction)).unzip();
            let towards = planar.map(|axis| {
                let (below, above): (Vec<u64>, Vec<u64>) = direction
                    .par_chunks(64)
                    .map(|chunk| {
                        chunk
                            .iter()
                            .enumerate()
                            .fold((0u64, 0u64), |(b, a), (i, dir)| {
                                let d = dir[axis];
                                (b | (u64::from(d < 0.0) << i), a | (u64::from(d > 0.0) << i))
                            })
                    })
                    .unzip();
                [below, above]
            });
            let elements = if shared[3] {
                Elements::One(first.element)
            } else {
                Elements::Each(members.par_iter().map(|p| p.element).collect())
            };
            (power, direction, towards, elements)
        };
        // The positions for the tree.
        let (tree, (power, direction, towards, elements)) = match planar {
            Some(axis) => {
                let points: Vec<[f32; 2]> = members
                    .par_iter()
                    .map(|p| in_plane(p.position, axis))
                    .collect();
                rayon::join(
                    || Tree::Planar {
                        axis,
                        at: first.position[axis],
                        tree: ImmutableKdTree::new_from_slice(&points)
                            .expect("a non-empty slice of finite points builds a tree"),
                    },
                    rest,
                )
            }
            None => {
                let points: Vec<[f32; 3]> =
                    members.par_iter().map(|p| p.position.to_array()).collect();
                rayon::join(
                    || {
                        Tree::Full(
                            ImmutableKdTree::new_from_slice(&points)
                                .expect("a non-empty slice of finite points builds a tree"),
                        )
                    },
                    rest,
                )
            }
        };
        let mut extent = (hi.as_dvec3() - lo.as_dvec3()).to_array();
        extent.sort_by(f64::total_cmp);
        let area = extent[1] * extent[2];
        Self {
            object,
            tree,
            power,
            direction,
            towards,
            elements,
            lo,
            hi,
            spacing: (area / (std::f64::consts::PI * members.len() as f64)).sqrt(),
            power_span,
        }
    }

    /// The photons in emission order.
    fn photons(&self) -> Vec<Photon> {
        let mut out = vec![None; self.len()];
        match &self.tree {
            Tree::Planar { axis, at, tree } => {
                for (item, point) in tree.iter() {
                    out[item as usize] = Some(self.photon(item, from_plane(point, *axis, *at)));
                }
            }
            Tree::Full(tree) => {
                for (item, point) in tree.iter() {
                    out[item as usize] = Some(self.photon(item, Vec3::from_array(point)));
                }
            }
        }
        out.into_iter()
            .map(|p| p.expect("the tree holds every photon"))
            .collect()
    }
}

/// [`invalid`] is `None`: written without branches, for the pass over every photon.
#[inline]
fn valid(p: &Photon) -> bool {
    let m = PhotonMap::MAX_COORDINATE;
    let (a, d, w) = (p.position.abs(), p.direction, p.power);
    // Comparisons fail for NaN; `<= MAX` rejects the infinities.
    let position = (a.x <= m) & (a.y <= m) & (a.z <= m);
    let direction = d.is_finite() & (d.length_squared() != 0.0);
    let power = (w.x >= 0.0)
        & (w.x <= f32::MAX)
        & (w.y >= 0.0)
        & (w.y <= f32::MAX)
        & (w.z >= 0.0)
        & (w.z <= f32::MAX);
    position & direction & power
}

fn invalid(p: &Photon) -> Option<&'static str> {
    if !p.position.is_finite() {
        Some("position not finite")
    } else if p.position.abs().max_element() > PhotonMap::MAX_COORDINATE {
        Some("position beyond PhotonMap::MAX_COORDINATE")
    } else if !p.direction.is_finite() || p.direction.length_squared() == 0.0 {
        Some("direction not finite and non-zero")
    } else if !p.power.is_finite() || p.power.min_element() < 0.0 {
        Some("power not finite and non-negative")
    } else {
        None
    }
}

fn invalid_reason(p: &Photon) -> &'static str {
    invalid(p).unwrap_or("invalid")
}

/// Heap bytes of a kiddo immutable tree of `points` points in `dims` dimensions: each point's
/// coordinates and `u32` item, a `(start, end)` extent per leaf, and one split value per stem (as
/// many stems as leaves).
fn tree_bytes(points: usize, leaves: usize, dims: usize) -> usize {
    points * (dims * 4 + 4) + leaves * (2 * std::mem::size_of::<usize>() + 4)
}

/// The neighbours, ranked, and the distance to the last.
fn finish(ranked: Vec<(&Group, Ranked)>) -> (Vec<Neighbour>, f32) {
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
