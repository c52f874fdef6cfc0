//! The photon map: photons in balanced kd-trees, queried for nearest neighbours.
//!
//! Third stage of `scene -> trace -> photon_map -> bake`. It consumes the [`Photon`]s tracing
//! returned. The kd-trees (kiddo's immutable, balanced trees) stay private: radii are radii in
//! this API, and squared distances stay inside.
//!
//! ```
//! use caustics::photon_map::PhotonMap;
//! use caustics::scene::ObjectId;
//! use caustics::trace::Photon;
//! use glam::Vec3;
//! # fn main() -> caustics::Result<()> {
//! # let mut scene = caustics::scene::Scene::new();
//! # let floor: ObjectId = scene.add_object(caustics::scene::surfaces::rectangle(glam::Vec2::ZERO, glam::Vec2::ONE, 0.0, caustics::scene::Material::receiver())?);
//! // Photons on a floor at z = 0, in a row along x.
//! let photons: Vec<Photon> = (0..10)
//!     .map(|i| Photon { position: Vec3::new(i as f32 * 0.1, 0.5, 0.0), direction: Vec3::NEG_Z, power: Vec3::splat(1.0), object: floor, element: 0 })
//!     .collect();
//! let map = PhotonMap::build(photons)?;
//! let (nearest, radius) = map.nearest(Vec3::new(0.42, 0.5, 0.0), 2);
//! assert_eq!(nearest.len(), 2);
//! assert!((radius - 0.08).abs() < 1e-5); // the photons at x = 0.4 and 0.5
//! assert_eq!(map.within(Vec3::new(0.0, 0.5, 0.0), 0.25).len(), 3);
//! # Ok(()) }
//! ```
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

use glam::Vec3;

mod build;
mod group;
mod rank;
mod receiver;
mod validate;

use build::{Summary, build_groups, summarise};
use group::{Elements, Group, Tree, tree_bytes};
pub(crate) use rank::{Rank, Ranked, Ranking, planar_distance2, plane_coords, select_k_into};
pub(crate) use receiver::ReceiverPhotons;
use validate::{beam_invalid_reason, invalid_reason, valid};

use crate::error::{Error, Result};
use crate::scene::ObjectId;
use crate::trace::BeamTrace;
pub use crate::trace::{Beam, Photon};

/// One photon found by a query, with its distance from the query point.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct Neighbour {
    /// The photon.
    pub photon: Photon,
    /// Its Euclidean distance from the query point.
    pub distance: f32,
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
    pub const MAX_COORDINATE: f32 = validate::MAX_COORDINATE;

    /// Builds the map: photons are grouped by the receiver they landed on (keeping their order
    /// within one), and each group gets a balanced kd-tree over the positions, built in parallel.
    /// Building an empty map is fine: every query then finds nothing.
    ///
    /// The photons are consumed as the map is built: moved, a tail at a time from their end,
    /// into the map's own layout (each field apart), the memory of each tail given back as soon
    /// as it is moved, so that the photons and the map are never both held whole. Pass the
    /// vector itself (as [`PhotonTrace::into_parts`](crate::trace::PhotonTrace::into_parts)
    /// gives it), not a copy, to keep the peak memory of a trace and a build near the map's own.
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
        let summaries = if single {
            // One receiver: its summary over every photon, without looking up receivers.
            let summary = photons
                .par_chunks(CHUNK)
                .map(|chunk| {
                    let mut s = Summary::new(&chunk[0]);
                    chunk.iter().for_each(|p| s.add(p));
                    s
                })
                .reduce_with(|a, b| a.then(&b))
                .expect("photons");
            vec![summary]
        } else {
            summarise(&photons)
        };
        let groups = build_groups(photons, &summaries);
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
    ///     spread: [Vec3::ZERO; 2],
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
    /// convex polygon, a power that is not finite and non-negative, a direction that is not
    /// finite and non-zero, or a spread that is not finite; [`Error::TooManyPhotons`]
    /// past [`PhotonMap::MAX_PHOTONS`] beams.
    pub fn with_beams(mut self, mut beams: Vec<Beam>) -> Result<Self> {
        if beams.len() > Self::MAX_PHOTONS {
            return Err(Error::TooManyPhotons {
                requested: beams.len(),
                max: Self::MAX_PHOTONS,
            });
        }
        for (index, beam) in beams.iter().enumerate() {
            if let Some(reason) = beam_invalid_reason(beam) {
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
    pub fn nearest(&self, point: impl Into<Vec3>, k: usize) -> (Vec<Neighbour>, f32) {
        let point: Vec3 = point.into();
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
        point: impl Into<Vec3>,
        k: usize,
        max_radius: f32,
    ) -> (Vec<Neighbour>, f32) {
        let point: Vec3 = point.into();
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
    pub fn within(&self, point: impl Into<Vec3>, radius: f32) -> Vec<Neighbour> {
        let point: Vec3 = point.into();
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
