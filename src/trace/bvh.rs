//! A bounding volume hierarchy over elements (the paper's future work), built by binned SAH.

use glam::Vec3;

use super::intersect::Kernel;
use super::packed::{Closest, Packed, element_bounds, magnitude, ray_pad};
use super::query::{Accelerator, Query};
use super::wide::{Binary as Node, Leaf, Wide, half_area, traverse};
use crate::scene::{Aabb, Scene};

/// Most elements in a leaf: a node with more is always split.
const MAX_LEAF: usize = 8;
/// Bins of the SAH sweep, per axis.
const BINS: usize = 16;
/// Below this depth splits follow the SAH; deeper ones are median splits, so that the depth, and
/// the traversal stack, stay bounded (at most this plus 32 levels) whatever the input.
const SAH_DEPTH: usize = 64;
/// The cost of visiting a node, relative to one element test.
const TRAVERSAL_COST: f32 = 1.0;

/// A BVH over the elements of a [`Scene`], built binary by binned surface-area-heuristic splits
/// (16 bins on each axis; a node is a leaf when no split is estimated cheaper than testing its at
/// most 8 elements) and traversed as 8-wide nodes, eight child boxes tested at once with SIMD,
/// nearest first. Leaves keep the element tests
/// ([`intersect_element`](super::intersect::intersect_element) or its watertight variant), so hits
/// are those of [`BruteForce`](super::BruteForce), ties (equal `t`) included: of hits at equal
/// `t`, a refractive element's before a receiver's, then the lowest (object, element), as every
/// structure offers them to the running closest hit.
#[derive(Clone, Debug)]
pub struct Bvh {
    tree: ElementBvh,
}

impl Bvh {
    /// Builds the hierarchy over every element of `scene`.
    #[must_use]
    pub fn build(scene: &Scene) -> Self {
        let items = scene
            .objects()
            .iter()
            .enumerate()
            .flat_map(|(o, object)| (0..object.elements().len()).map(move |e| (o as u32, e as u32)))
            .collect();
        Self {
            tree: ElementBvh::build(scene, items),
        }
    }
}

impl Accelerator for Bvh {
    #[inline(always)]
    fn offer<K: Kernel>(&self, query: &Query<'_>, best: &mut Closest<'_>) {
        self.tree.offer::<K>(query, best);
    }
}

/// The hierarchy over any set of (object, element) items; [`Bvh`] and the
/// [`TwoLevel`](super::TwoLevel) structure's non-grid part are one.
#[derive(Clone, Debug)]
pub(crate) struct ElementBvh {
    /// The binary tree's root: its bounds, and for a tree of one leaf its items.
    root: Node,
    /// The binary tree collapsed into 8-wide nodes (empty for a tree of one leaf).
    wide: Vec<Wide>,
    /// The wide tree's leaves: `(first slot, count)`.
    leaves: Vec<(u32, u32)>,
    /// (object, element) per leaf slot.
    ids: Vec<(u32, u32)>,
    /// The test data per leaf slot.
    packed: Vec<Packed>,
    /// The largest coordinate magnitude of the bounds.
    scale: f32,
}

/// The scratch of the binned SAH sweep, reused from node to node.
struct Bins {
    /// Per bin: the union of its items' boxes and their count.
    bins: [(Aabb, usize); BINS],
    /// Per bin `b`: the area times the count of bins `b..`.
    right: [f32; BINS],
}

impl Bins {
    /// The best binned SAH split of the node's items `slice`, whose centroids' box is `cb`:
    /// `(cost, axis, bin of the first right-hand item)`, or `None` where no axis has width or no
    /// bin boundary separates items.
    fn best_split(
        &mut self,
        slice: &[u32],
        boxes: &[Aabb],
        centroids: &[Vec3],
        cb: &Aabb,
    ) -> Option<(f32, usize, usize)> {
        let (bins, right) = (&mut self.bins, &mut self.right);
        let extent = cb.size();
        let n = slice.len();
        let mut split: Option<(f32, usize, usize)> = None;
        for axis in 0..3 {
            let width = extent[axis];
            if !(width > 0.0) || !width.is_finite() {
                continue;
            }
            let scale = BINS as f32 / width;
            let bin_of =
                |c: Vec3| -> usize { (((c[axis] - cb.min[axis]) * scale) as usize).min(BINS - 1) };
            bins.fill((Aabb::EMPTY, 0));
            for &i in slice {
                let b = &mut bins[bin_of(centroids[i as usize])];
                b.0 = b.0.union(boxes[i as usize]);
                b.1 += 1;
            }
            // Sweep from the right: area x count of bins b.. .
            let (mut acc, mut count) = (Aabb::EMPTY, 0usize);
            for b in (1..BINS).rev() {
                acc = acc.union(bins[b].0);
                count += bins[b].1;
                right[b] = half_area(&acc) * count as f32;
            }
            let (mut acc, mut count) = (Aabb::EMPTY, 0usize);
            for b in 1..BINS {
                acc = acc.union(bins[b - 1].0);
                count += bins[b - 1].1;
                if count == 0 || count == n {
                    continue;
                }
                let cost = half_area(&acc) * count as f32 + right[b];
                if split.is_none_or(|s| cost < s.0) {
                    split = Some((cost, axis, b));
                }
            }
        }
        split
    }
}

/// Where the node of items `slice` (within `bounds`, centroids within `cb`) splits: `slice`
/// reordered and the index of its first right-hand item, or `None` for a leaf. By the SAH
/// `split` where there is one, unless a leaf is estimated as cheap; else, past [`MAX_LEAF`]
/// items, at the median along the centroids' longest axis.
fn split_at(
    slice: &mut [u32],
    centroids: &[Vec3],
    cb: &Aabb,
    split: Option<(f32, usize, usize)>,
    bounds: &Aabb,
) -> Option<usize> {
    let n = slice.len();
    let extent = cb.size();
    let parent = half_area(bounds);
    match split {
        Some((cost, axis, b)) => {
            let relative = if parent > 0.0 && parent.is_finite() {
                TRAVERSAL_COST + cost / parent
            } else {
                f32::INFINITY
            };
            if relative >= n as f32 && n <= MAX_LEAF {
                return None;
            }
            let scale = BINS as f32 / extent[axis];
            let mut m = 0;
            for k in 0..n {
                let c = centroids[slice[k] as usize];
                if ((((c[axis] - cb.min[axis]) * scale) as usize).min(BINS - 1)) < b {
                    slice.swap(k, m);
                    m += 1;
                }
            }
            Some(m)
        }
        None => {
            if n <= MAX_LEAF {
                return None;
            }
            // No SAH split (all centroids equal, or too deep): halves along the longest axis of
            // the centroids, ties by index, so the build is deterministic.
            let axis = if extent.x >= extent.y && extent.x >= extent.z {
                0
            } else if extent.y >= extent.z {
                1
            } else {
                2
            };
            let mid = n / 2;
            slice.select_nth_unstable_by(mid, |&a, &b| {
                centroids[a as usize][axis]
                    .total_cmp(&centroids[b as usize][axis])
                    .then(a.cmp(&b))
            });
            Some(mid)
        }
    }
}

impl ElementBvh {
    /// The bounds of everything in the tree ([`Aabb::EMPTY`] when empty).
    pub(crate) fn bounds(&self) -> Aabb {
        self.root.bounds
    }

    /// The largest coordinate magnitude of the bounds.
    pub(crate) fn scale(&self) -> f32 {
        self.scale
    }

    /// `true` for a tree of at most one leaf.
    pub(crate) fn is_leaf(&self) -> bool {
        self.wide.is_empty()
    }

    /// Builds the tree over `items`, elements of `scene`'s objects: nodes split top-down, each by
    /// the best binned SAH split ([`Bins::best_split`]) above [`SAH_DEPTH`] and by the median
    /// below it ([`split_at`]), until a split is estimated dearer than a leaf.
    pub(crate) fn build(scene: &Scene, items: Vec<(u32, u32)>) -> Self {
        let objects = scene.objects();
        let boxes: Vec<Aabb> = items
            .iter()
            .map(|&(o, e)| element_bounds(&objects[o as usize], e as usize))
            .collect();
        let centroids: Vec<Vec3> = boxes.iter().map(Aabb::center).collect();
        let mut order: Vec<u32> = (0..items.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * items.len().div_ceil(2) + 1);
        nodes.push(Node::EMPTY);
        // (node index, range in `order`, depth)
        let mut stack = vec![(0usize, 0usize, order.len(), 0usize)];
        let mut bins = Bins {
            bins: [(Aabb::EMPTY, 0usize); BINS],
            right: [0.0f32; BINS],
        };
        while let Some((node, lo, hi, depth)) = stack.pop() {
            let slice = &mut order[lo..hi];
            let bounds = slice
                .iter()
                .fold(Aabb::EMPTY, |b, &i| b.union(boxes[i as usize]));
            nodes[node].bounds = bounds;
            let n = slice.len();
            let mid = if n <= 1 {
                None
            } else {
                let cb = Aabb::from_points(slice.iter().map(|&i| centroids[i as usize]));
                let split = if depth < SAH_DEPTH {
                    bins.best_split(slice, &boxes, &centroids, &cb)
                } else {
                    None
                };
                split_at(slice, &centroids, &cb, split, &bounds)
            };
            let Some(mid) = mid else {
                nodes[node].first = lo as u32;
                nodes[node].count = n as u32;
                continue;
            };
            let left = nodes.len();
            nodes.extend([Node::EMPTY; 2]);
            nodes[node].first = left as u32;
            stack.push((left, lo, lo + mid, depth + 1));
            stack.push((left + 1, lo + mid, hi, depth + 1));
        }
        let ids: Vec<(u32, u32)> = order.iter().map(|&i| items[i as usize]).collect();
        let packed = ids
            .iter()
            .map(|&(o, e)| Packed::new(&objects[o as usize], e as usize))
            .collect();
        let scale = magnitude(&nodes[0].bounds);
        let (wide, leaves) = if nodes[0].count > 0 || items.is_empty() {
            (Vec::new(), Vec::new())
        } else {
            Wide::collapse(&nodes)
        };
        Self {
            root: nodes[0],
            wide,
            leaves,
            ids,
            packed,
            scale,
        }
    }

    /// Offers `best` the hits of the elements of the root, a leaf (`self.is_leaf()`, and not
    /// empty): [`ElementBvh::offer`] of a one-leaf tree.
    #[inline(always)]
    pub(crate) fn offer_root_leaf<K: Kernel>(&self, query: &Query<'_>, best: &mut Closest<'_>) {
        self.leaf::<K>(query, self.root.first, self.root.count, best);
    }

    /// Offers `best` the hits of the `count` elements from leaf slot `first` on.
    #[inline(always)]
    fn leaf<K: Kernel>(&self, query: &Query<'_>, first: u32, count: u32, best: &mut Closest<'_>) {
        let objects = query.scene.objects();
        let range = first as usize..(first + count) as usize;
        for (&id, p) in self.ids[range.clone()].iter().zip(&self.packed[range]) {
            if query.skip == Some(id) {
                continue;
            }
            let object = &objects[id.0 as usize];
            let t_max = best.t_max();
            if let Some(t) = p.test_as::<K>(query.ray, &query.space, t_max, object, id.1 as usize) {
                best.offer(t, id);
            }
        }
    }

    /// [`ElementBvh::offer`] as a function of its own: the traversal keeps its registers when
    /// a larger structure (the two-level one, with its grid walks) calls it.
    #[inline(never)]
    pub(crate) fn offer_apart<K: Kernel>(&self, query: &Query<'_>, best: &mut Closest<'_>) {
        self.offer::<K>(query, best);
    }

    /// Offers `best` every hit of `query` in the tree nearer than (or as near as) its current
    /// one, by kernel `K` ([`Packed::test_as`]), the 8-wide nodes' children nearest first
    /// ([`traverse`]). The root's box is not tested: the caller has.
    #[inline(always)]
    pub(crate) fn offer<K: Kernel>(&self, query: &Query<'_>, best: &mut Closest<'_>) {
        if self.ids.is_empty() {
            return;
        }
        if self.wide.is_empty() {
            // A tree of one leaf (a floor, a few elements): no stack.
            self.offer_root_leaf::<K>(query, best);
            return;
        }
        let ray = query.ray;
        let pad = ray_pad(ray, self.scale);
        traverse(
            (&self.wide, &self.leaves),
            (ray.origin, query.inv, pad, ray.t_min),
            best,
            &Leaves::<K> {
                tree: self,
                query,
                kernel: std::marker::PhantomData,
            },
        );
    }
}

/// The leaves' element tests of a traversal of an [`ElementBvh`] by kernel `K`.
struct Leaves<'a, K> {
    tree: &'a ElementBvh,
    query: &'a Query<'a>,
    kernel: std::marker::PhantomData<K>,
}

impl<'s, K: Kernel> Leaf<'s> for Leaves<'_, K> {
    #[inline(always)]
    fn offer(&self, first: u32, count: u32, best: &mut Closest<'s>) {
        self.tree.leaf::<K>(self.query, first, count, best);
    }
}
