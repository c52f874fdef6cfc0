//! The photon map: photons in balanced kd-trees, queried for nearest neighbours.
//!
//! Third stage of `scene -> trace -> photon_map -> bake`. It consumes the [`Photon`]s tracing
//! returned. The kd-tree (kiddo's immutable, balanced tree) stays private: radii are radii in this
//! API, and squared distances (`r2`) stay inside.

use std::num::NonZeroUsize;

use glam::Vec3;
use kiddo::{ImmutableKdTree, SquaredEuclidean};

use crate::error::{Error, Result};
use crate::scene::ObjectId;
pub use crate::trace::Photon;

/// One photon found by a query, with its distance from the query point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Neighbour<'a> {
    /// The photon.
    pub photon: &'a Photon,
    /// Its Euclidean distance from the query point.
    pub distance: f32,
}

/// The photons of one receiver, with their balanced kd-tree.
#[derive(Debug)]
struct Group {
    object: ObjectId,
    /// Range of `PhotonMap::photons` holding this object's photons.
    start: usize,
    len: usize,
    tree: Tree,
}

/// A group's balanced kd-tree: in 2D when all its photons lie on one axis-aligned plane (a floor,
/// a wall: the tree then splits only the two coordinates that vary, which is several times faster
/// per query), in 3D otherwise. Both give the same neighbours: on the plane, the distance to a
/// query point is `sqrt(d2^2 + h^2)` with the same `h` for every photon.
#[derive(Debug)]
enum Tree {
    Planar {
        /// The axis the plane is perpendicular to, and the photons' common coordinate on it.
        axis: usize,
        at: f32,
        tree: ImmutableKdTree<f32, 2>,
    },
    Full(ImmutableKdTree<f32, 3>),
}

/// The two coordinates other than `axis`.
#[inline]
fn in_plane(p: Vec3, axis: usize) -> [f32; 2] {
    [p[(axis + 1) % 3], p[(axis + 2) % 3]]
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
    /// Photons sorted by object, stably (emission order within an object).
    photons: Vec<Photon>,
    groups: Vec<Group>,
}

impl PhotonMap {
    /// The largest number of photons a map accepts: 2^26, as
    /// [`TraceOptions::MAX_PHOTONS`](crate::trace::TraceOptions::MAX_PHOTONS). The tree takes about
    /// 12 bytes per photon beside the photons' own 44.
    pub const MAX_PHOTONS: usize = 1 << 26;

    /// The largest magnitude of a photon coordinate a map accepts: 1e18 scene units, so that
    /// squared distances stay finite in the tree's `f32` arithmetic.
    pub const MAX_COORDINATE: f32 = 1e18;

    /// Builds the map: photons are grouped by the receiver they landed on, and each group gets a
    /// balanced kd-tree over the positions. Building an empty map is fine: every query then finds
    /// nothing.
    ///
    /// # Errors
    /// [`Error::TooManyPhotons`] past [`PhotonMap::MAX_PHOTONS`] (checked before the tree is
    /// allocated); [`Error::InvalidPhoton`] for a photon with a non-finite position or one beyond
    /// [`PhotonMap::MAX_COORDINATE`], a direction
    /// that is not finite and non-zero, or a power that is not finite and non-negative (tracing
    /// never makes one; a photon built by hand may).
    pub fn build(mut photons: Vec<Photon>) -> Result<Self> {
        if photons.len() > Self::MAX_PHOTONS {
            return Err(Error::TooManyPhotons {
                requested: photons.len(),
                max: Self::MAX_PHOTONS,
            });
        }
        for (index, p) in photons.iter().enumerate() {
            let reason = if !p.position.is_finite() {
                Some("position not finite")
            } else if p.position.abs().max_element() > Self::MAX_COORDINATE {
                Some("position beyond PhotonMap::MAX_COORDINATE")
            } else if !p.direction.is_finite() || p.direction.length_squared() == 0.0 {
                Some("direction not finite and non-zero")
            } else if !p.power.is_finite() || p.power.min_element() < 0.0 {
                Some("power not finite and non-negative")
            } else {
                None
            };
            if let Some(reason) = reason {
                return Err(Error::InvalidPhoton { index, reason });
            }
        }
        photons.sort_by_key(|p| p.object);
        let mut groups = Vec::new();
        let mut start = 0;
        while start < photons.len() {
            let object = photons[start].object;
            let end = start + photons[start..].partition_point(|p| p.object == object);
            let group = &photons[start..end];
            let first = group[0].position;
            let planar = (0..3)
                .rev()
                .find(|&a| group.iter().all(|p| p.position[a] == first[a]));
            let tree = match planar {
                Some(axis) => {
                    let points: Vec<[f32; 2]> =
                        group.iter().map(|p| in_plane(p.position, axis)).collect();
                    Tree::Planar {
                        axis,
                        at: first[axis],
                        tree: ImmutableKdTree::new_from_slice(&points)
                            .expect("a non-empty slice of finite points builds a tree"),
                    }
                }
                None => {
                    let points: Vec<[f32; 3]> =
                        group.iter().map(|p| p.position.to_array()).collect();
                    Tree::Full(
                        ImmutableKdTree::new_from_slice(&points)
                            .expect("a non-empty slice of finite points builds a tree"),
                    )
                }
            };
            groups.push(Group {
                object,
                start,
                len: end - start,
                tree,
            });
            start = end;
        }
        Ok(Self { photons, groups })
    }

    /// The number of photons stored.
    #[must_use]
    pub fn len(&self) -> usize {
        self.photons.len()
    }

    /// `true` if no photon is stored.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.photons.is_empty()
    }

    /// Every photon stored, grouped by receiver.
    #[must_use]
    pub fn photons(&self) -> &[Photon] {
        &self.photons
    }

    /// The memory the map holds on the heap, in bytes: the photons and each receiver's tree (its
    /// points, items, leaf table and split values). Divide by [`PhotonMap::len`] for the cost of a
    /// stored photon.
    #[must_use]
    pub fn heap_bytes(&self) -> usize {
        let trees: usize = self
            .groups
            .iter()
            .map(|g| match &g.tree {
                Tree::Planar { tree, .. } => tree_bytes(tree.size(), tree.leaf_count(), 2),
                Tree::Full(tree) => tree_bytes(tree.size(), tree.leaf_count(), 3),
            })
            .sum();
        self.photons.capacity() * std::mem::size_of::<Photon>()
            + self.groups.capacity() * std::mem::size_of::<Group>()
            + trees
    }

    /// The photons stored on receiver `object` (empty if none).
    #[must_use]
    pub fn photons_on(&self, object: ObjectId) -> &[Photon] {
        match self.group(object) {
            Some(g) => &self.photons[g.start..g.start + g.len],
            None => &[],
        }
    }

    fn group(&self, object: ObjectId) -> Option<&Group> {
        self.groups
            .binary_search_by_key(&object, |g| g.object)
            .ok()
            .map(|i| &self.groups[i])
    }

    /// The `k` photons nearest to `point` over all receivers, nearest first, and the distance to
    /// the farthest of them (0 when none is found). Fewer than `k` if the map holds fewer.
    #[must_use]
    pub fn nearest(&self, point: Vec3, k: usize) -> (Vec<Neighbour<'_>>, f32) {
        let mut all = Vec::new();
        for g in &self.groups {
            self.query_group(g, point, k, f32::INFINITY, &mut all);
        }
        finish(all, k)
    }

    /// The `k` photons of receiver `object` nearest to `point` within distance `max_radius`
    /// (inclusive; `f32::INFINITY` for no bound), nearest first, and the distance to the farthest
    /// of them (0 when none is found).
    #[must_use]
    pub fn nearest_on(
        &self,
        object: ObjectId,
        point: Vec3,
        k: usize,
        max_radius: f32,
    ) -> (Vec<Neighbour<'_>>, f32) {
        let mut all = Vec::new();
        if let Some(g) = self.group(object) {
            self.query_group(g, point, k, max_radius, &mut all);
        }
        finish(all, k)
    }

    /// Every photon within distance `radius` of `point` (inclusive), over all receivers, nearest
    /// first.
    #[must_use]
    pub fn within(&self, point: Vec3, radius: f32) -> Vec<Neighbour<'_>> {
        let mut all = Vec::new();
        if !(radius >= 0.0) || !point.is_finite() {
            return all;
        }
        for g in &self.groups {
            let items: Vec<u32> = match &g.tree {
                Tree::Full(tree) => tree
                    .query(&point.to_array())
                    .within::<SquaredEuclidean<f32>>(radius * radius)
                    .execute()
                    .into_iter()
                    .map(|f| f.item)
                    .collect(),
                Tree::Planar { axis, at, tree } => {
                    let h = point[*axis] - at;
                    let r2 = radius * radius - h * h;
                    if !(r2 >= 0.0) {
                        continue;
                    }
                    tree.query(&in_plane(point, *axis))
                        .within::<SquaredEuclidean<f32>>(r2)
                        .execute()
                        .into_iter()
                        .map(|f| f.item)
                        .collect()
                }
            };
            all.extend(
                items
                    .into_iter()
                    .map(|item| self.neighbour(g, item, point))
                    .filter(|n| n.distance <= radius),
            );
        }
        all.sort_by(|a, b| a.distance.total_cmp(&b.distance));
        all
    }

    /// Photon `item` of group `g` with its distance from `point`, computed in `f64`.
    fn neighbour(&self, g: &Group, item: u32, point: Vec3) -> Neighbour<'_> {
        let photon = &self.photons[g.start + item as usize];
        let distance = (photon.position.as_dvec3() - point.as_dvec3()).length() as f32;
        Neighbour { photon, distance }
    }

    fn query_group<'a>(
        &'a self,
        g: &Group,
        point: Vec3,
        k: usize,
        max_radius: f32,
        out: &mut Vec<Neighbour<'a>>,
    ) {
        // More neighbours than photons never helps, and bounds kiddo's result buffer.
        let Some(k) = NonZeroUsize::new(k.min(g.len)) else {
            return;
        };
        if !point.is_finite() || !(max_radius >= 0.0) {
            return;
        }
        let found: Vec<u32> = match &g.tree {
            Tree::Full(tree) => {
                let query = point.to_array();
                let q = tree.query(&query);
                let found = if max_radius.is_finite() {
                    q.nearest_n::<SquaredEuclidean<f32>>(k)
                        .within(max_radius * max_radius)
                        .execute()
                } else {
                    q.nearest_n::<SquaredEuclidean<f32>>(k).execute()
                };
                found.into_iter().map(|f| f.item).collect()
            }
            Tree::Planar { axis, at, tree } => {
                let query = in_plane(point, *axis);
                let q = tree.query(&query);
                let found = if max_radius.is_finite() {
                    let h = point[*axis] - at;
                    let r2 = max_radius * max_radius - h * h;
                    if !(r2 >= 0.0) {
                        return;
                    }
                    q.nearest_n::<SquaredEuclidean<f32>>(k).within(r2).execute()
                } else {
                    q.nearest_n::<SquaredEuclidean<f32>>(k).execute()
                };
                found.into_iter().map(|f| f.item).collect()
            }
        };
        out.extend(
            found
                .into_iter()
                .map(|item| self.neighbour(g, item, point))
                .filter(|n| n.distance <= max_radius),
        );
    }
}

/// Heap bytes of a kiddo immutable tree of `points` points in `dims` dimensions: each point's
/// coordinates and `u32` item, a `(start, end)` extent per leaf, and one split value per stem (as
/// many stems as leaves).
fn tree_bytes(points: usize, leaves: usize, dims: usize) -> usize {
    points * (dims * 4 + 4) + leaves * (2 * std::mem::size_of::<usize>() + 4)
}

fn finish(mut all: Vec<Neighbour<'_>>, k: usize) -> (Vec<Neighbour<'_>>, f32) {
    all.sort_by(|a, b| a.distance.total_cmp(&b.distance));
    all.truncate(k);
    let r = all.last().map_or(0.0, |n| n.distance);
    (all, r)
}
