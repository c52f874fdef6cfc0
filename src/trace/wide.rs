//! The traversal core of the element hierarchies: a binary SAH tree collapsed into 8-wide nodes
//! whose child boxes are stored structure-of-arrays, the eight boxes tested against a ray at once
//! (`wide`'s `f32x8`: AVX where the build enables it, two SSE, NEON or SIMD128 vectors where the
//! target has them, plain arrays elsewhere, with the same IEEE operations, so the same bits), and
//! the children visited nearest first.
//!
//! Below `bvh.rs`, which builds the binary tree and owns the leaves' element tests; this file
//! knows boxes and a running closest hit only.

use glam::Vec3;
use wide::f32x8;

use super::packed::Closest;
use crate::geometry::SLAB_WIDENING;
use crate::scene::Aabb;

/// A node of the binary tree the build makes, before [`Wide::collapse`].
#[derive(Clone, Copy, Debug)]
pub(super) struct Binary {
    pub(super) bounds: Aabb,
    /// Interior: index of the left child (the right one follows it). Leaf: first item.
    pub(super) first: u32,
    /// 0 for an interior node, else the number of items in the leaf.
    pub(super) count: u32,
}

impl Binary {
    /// A node not yet built.
    pub(super) const EMPTY: Self = Self {
        bounds: Aabb::EMPTY,
        first: 0,
        count: 0,
    };
}

/// Children of a wide node, at most.
const WIDTH: usize = 8;

/// Entries of the traversal stack kept in place; deeper trees spill into a vector (a tree that
/// deep comes only from degenerate input, see `bvh.rs`'s depth bound).
const STACK: usize = 64;

/// Bit of a child reference marking a leaf: the rest is the leaf's index in the tree's leaves.
/// Without it, the reference is a wide node's index. Both are below `2^31`: a tree has fewer
/// leaves and nodes than items, and the items' own records (72 bytes each in the tree, over 100
/// while it is built) would fill far more memory than a machine has before `2^31` of them.
const LEAF: u32 = 1 << 31;

/// An 8-wide node, four cache lines: its children's boxes as six rows of eight lanes, and per lane
/// a reference to the child (a wide node, or a leaf: [`LEAF`]).
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(super) struct Wide {
    /// Per axis, per lane: the child box's lower corner.
    lo: [[f32; WIDTH]; 3],
    /// Per axis, per lane: its upper corner.
    hi: [[f32; WIDTH]; 3],
    /// Per lane: the traversal's reference to the child.
    refs: [u32; WIDTH],
    /// Lanes in use (2 to 8; the rest hold empty boxes).
    lanes: u32,
}

const _: () = assert!(std::mem::size_of::<Wide>() == 256);

/// The wide tree of a binary one: its nodes (root first) and its leaves' `(first item, count)`.
pub(super) type Collapsed = (Vec<Wide>, Vec<(u32, u32)>);

impl Wide {
    /// A node with no lanes.
    const EMPTY: Self = Self {
        lo: [[f32::INFINITY; WIDTH]; 3],
        hi: [[f32::NEG_INFINITY; WIDTH]; 3],
        refs: [0; WIDTH],
        lanes: 0,
    };

    /// The wide nodes of the binary tree `nodes` (root first, an interior node), each taking
    /// its binary node's two children and opening the child of the largest surface area among
    /// its interior ones until it has eight (or only leaves): a node's boxes are its binary
    /// descendants' own, so a ray meets the same leaves as in the binary tree.
    pub(super) fn collapse(nodes: &[Binary]) -> Collapsed {
        let mut wide = vec![Wide::EMPTY];
        let mut leaves = Vec::new();
        // (binary node, its wide node)
        let mut todo = vec![(0usize, 0usize)];
        while let Some((b, w)) = todo.pop() {
            let first = nodes[b].first as usize;
            let mut kids = [0; WIDTH];
            kids[0] = first;
            kids[1] = first + 1;
            let mut n = 2;
            while n < WIDTH {
                // The interior child of the largest area (the first of equal ones).
                let mut open: Option<(usize, f32)> = None;
                for (i, &k) in kids[..n].iter().enumerate() {
                    let area = half_area(&nodes[k].bounds);
                    if nodes[k].count == 0 && open.is_none_or(|(_, a)| area > a) {
                        open = Some((i, area));
                    }
                }
                let Some((i, _)) = open else { break };
                let left = nodes[kids[i]].first as usize;
                kids.copy_within(i + 1..n, i + 2);
                kids[i] = left;
                kids[i + 1] = left + 1;
                n += 1;
            }
            let mut node = Wide {
                lanes: n as u32,
                ..Wide::EMPTY
            };
            for (lane, &k) in kids[..n].iter().enumerate() {
                let kid = &nodes[k];
                for axis in 0..3 {
                    node.lo[axis][lane] = kid.bounds.min[axis];
                    node.hi[axis][lane] = kid.bounds.max[axis];
                }
                if kid.count > 0 {
                    node.refs[lane] = LEAF | leaves.len() as u32;
                    leaves.push((kid.first, kid.count));
                } else {
                    node.refs[lane] = wide.len() as u32;
                    todo.push((k, wide.len()));
                    wide.push(Wide::EMPTY);
                }
            }
            wide[w] = node;
        }
        (wide, leaves)
    }

    /// The ray's entry parameter into each lane's box grown by `pad`, and the lanes whose box
    /// it meets within `t_min..=t_max` as the low eight bits of a mask: per lane,
    /// [`Aabb::ray_interval`] of [`grown`](super::packed::grown) bounds, operation for operation
    /// (where that takes the smaller of two slab parameters, or the larger, either is this
    /// one's; only a signed zero could differ, and no comparison tells them apart).
    ///
    /// With `PARALLEL` false the ray's reciprocal direction is finite, so no slab parameter is
    /// NaN (a finite difference times a finite factor) and the NaN lanes are not looked for.
    #[inline(always)]
    fn enter<const PARALLEL: bool>(
        &self,
        origin: Vec3,
        inv: Vec3,
        pad: f32,
        t_min: f32,
        t_max: f32,
    ) -> ([f32; WIDTH], u32) {
        let pad = f32x8::splat(pad);
        let mut near = f32x8::splat(f32::NEG_INFINITY);
        let mut far = f32x8::splat(f32::INFINITY);
        for axis in 0..3 {
            let (o, d) = (f32x8::splat(origin[axis]), f32x8::splat(inv[axis]));
            let ta = ((f32x8::from_array(self.lo[axis]) - pad) - o) * d;
            let tb = ((f32x8::from_array(self.hi[axis]) + pad) - o) * d;
            // A ray parallel to a slab and starting in one of its planes gives 0 * inf = NaN:
            // that axis puts no bound on t (as `ray_interval`). Past that no lane is NaN, so
            // the fast (NaN-blind) minimum and maximum are the exact ones.
            let (lo, hi) = if PARALLEL {
                let nan = ta.is_nan() | tb.is_nan();
                (
                    nan.select(f32x8::splat(f32::NEG_INFINITY), ta.fast_min(tb)),
                    nan.select(f32x8::splat(f32::INFINITY), ta.fast_max(tb)),
                )
            } else {
                (ta.fast_min(tb), ta.fast_max(tb))
            };
            near = near.fast_max(lo);
            far = far.fast_min(hi);
        }
        // Widened as `ray_interval` widens, so no box a ray truly touches is culled.
        let widening = f32x8::splat(SLAB_WIDENING);
        let near = near.is_finite().select(near - near.abs() * widening, near);
        let far = far.is_finite().select(far + far.abs() * widening, far);
        let t0 = near.fast_max(f32x8::splat(t_min));
        let t1 = far.fast_min(f32x8::splat(t_max));
        let met = t0.simd_le(t1).to_bitmask() & ((1 << self.lanes) - 1);
        (t0.to_array(), met)
    }
}

/// Half the surface area of a box (0 for an empty one).
pub(super) fn half_area(b: &Aabb) -> f32 {
    let s = b.size();
    s.x * s.y + s.y * s.z + s.z * s.x
}

/// The traversal stack: [`STACK`] entries in place, the rest in a vector that allocates only
/// if a tree is that deep.
struct Stack {
    near: [(u32, f32); STACK],
    top: usize,
    spill: Vec<(u32, f32)>,
}

impl Stack {
    #[inline(always)]
    fn push(&mut self, e: (u32, f32)) {
        if self.top < STACK {
            self.near[self.top] = e;
            self.top += 1;
        } else {
            self.spill.push(e);
        }
    }

    #[inline(always)]
    fn pop(&mut self) -> Option<(u32, f32)> {
        if let Some(e) = self.spill.pop() {
            return Some(e);
        }
        if self.top == 0 {
            return None;
        }
        self.top -= 1;
        Some(self.near[self.top])
    }
}

/// What a traversal does at a leaf: offers the closest hit the leaf's items' hits.
pub(super) trait Leaf<'s> {
    /// Offers `best` the hits of the `count` items from slot `first` on.
    fn offer(&self, first: u32, count: u32, best: &mut Closest<'s>);
}

/// Visits the leaves of the wide tree `wide` (not empty) that a ray from `origin` with
/// reciprocal direction `inv` meets within `t_min` to the closest hit `best` (boxes grown by
/// `pad`), nearest box first: `leaf.offer(first, count, best)` offers `best` a leaf's items. Boxes the
/// ray enters only past the closest hit are skipped (one entered at it is still visited: an
/// equal `t` may win the tie).
#[inline(always)]
pub(super) fn traverse<'s>(
    (wide, leaves): (&[Wide], &[(u32, u32)]),
    ray: (Vec3, Vec3, f32, f32),
    best: &mut Closest<'s>,
    leaf: &impl Leaf<'s>,
) {
    if ray.1.is_finite() {
        walk::<false>((wide, leaves), ray, best, leaf);
    } else {
        walk::<true>((wide, leaves), ray, best, leaf);
    }
}

/// [`traverse`] for a ray whose reciprocal direction is finite (`PARALLEL` false) or not.
#[inline(always)]
fn walk<'s, const PARALLEL: bool>(
    (wide, leaves): (&[Wide], &[(u32, u32)]),
    (origin, inv, pad, t_min): (Vec3, Vec3, f32, f32),
    best: &mut Closest<'s>,
    leaf: &impl Leaf<'s>,
) {
    let mut stack = Stack {
        near: [(0, 0.0); STACK],
        top: 0,
        spill: Vec::new(),
    };
    let mut current = 0u32;
    loop {
        if current & LEAF != 0 {
            let (first, count) = leaves[(current & !LEAF) as usize];
            leaf.offer(first, count, best);
        } else {
            let node = &wide[current as usize];
            let (enter, mut lanes) = node.enter::<PARALLEL>(origin, inv, pad, t_min, best.t);
            if lanes != 0 {
                // One lane met (the usual case deep in the tree), or two: no sort.
                let a = lanes.trailing_zeros() as usize;
                lanes &= lanes - 1;
                if lanes == 0 {
                    current = node.refs[a];
                    continue;
                }
                let b = lanes.trailing_zeros() as usize;
                if lanes & (lanes - 1) == 0 {
                    let (near, far) = if enter[b] < enter[a] { (b, a) } else { (a, b) };
                    stack.push((node.refs[far], enter[far]));
                    current = node.refs[near];
                    continue;
                }
                lanes |= 1 << a;
            }
            // The lanes met, nearest first (insertion sort of at most eight).
            let mut met = [(0u32, 0f32); WIDTH];
            let mut n = 0;
            while lanes != 0 {
                let l = lanes.trailing_zeros() as usize;
                lanes &= lanes - 1;
                let (r, e) = (node.refs[l], enter[l]);
                let mut i = n;
                while i > 0 && met[i - 1].1 > e {
                    met[i] = met[i - 1];
                    i -= 1;
                }
                met[i] = (r, e);
                n += 1;
            }
            if n > 0 {
                for &e in met[1..n].iter().rev() {
                    stack.push(e);
                }
                current = met[0].0;
                continue;
            }
        }
        // The next node still worth visiting: one the ray enters before the nearest hit (or at
        // it).
        let bound = best.t;
        loop {
            match stack.pop() {
                Some((r, e)) if e <= bound => {
                    current = r;
                    break;
                }
                Some(_) => {}
                None => return,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec3;
    use proptest::prelude::*;

    use super::{Binary, LEAF, WIDTH, Wide};
    use crate::scene::Aabb;
    use crate::trace::packed::grown;

    /// A coordinate: mostly small integers and halves, so that rays start on slab planes and
    /// run along them, with the occasional awkward value.
    fn coordinate() -> impl Strategy<Value = f32> {
        prop_oneof![
            (-4i32..=4).prop_map(|k| k as f32 * 0.5),
            -10.0f32..10.0,
            Just(0.0f32),
            Just(-0.0f32),
        ]
    }

    fn point() -> impl Strategy<Value = Vec3> {
        (coordinate(), coordinate(), coordinate()).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    fn aabb() -> impl Strategy<Value = Aabb> {
        (point(), point()).prop_map(|(a, b)| Aabb {
            min: a.min(b),
            max: a.max(b),
        })
    }

    /// A direction with components often exactly zero (rays parallel to slabs).
    fn direction() -> impl Strategy<Value = Vec3> {
        (coordinate(), coordinate(), coordinate())
            .prop_map(|(x, y, z)| Vec3::new(x, y, z))
            .prop_filter("not zero", |d| d != &Vec3::ZERO)
    }

    /// A balanced binary tree over leaves of the given boxes (a power of two of them), the
    /// leaves last: collapsed, one wide node with a lane per box, in order.
    fn balanced(boxes: &[Aabb]) -> Vec<Binary> {
        let mut nodes = vec![Binary::EMPTY];
        let mut todo = vec![(0usize, 0usize, boxes.len())];
        while let Some((n, lo, hi)) = todo.pop() {
            nodes[n].bounds = boxes[lo..hi].iter().fold(Aabb::EMPTY, |u, b| u.union(*b));
            if hi - lo == 1 {
                nodes[n].first = lo as u32;
                nodes[n].count = 1;
                continue;
            }
            let left = nodes.len();
            nodes.extend([Binary::EMPTY; 2]);
            nodes[n].first = left as u32;
            let mid = (lo + hi) / 2;
            todo.push((left + 1, mid, hi));
            todo.push((left, lo, mid));
        }
        nodes
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        /// The eight box tests at once agree lane by lane with `Aabb::ray_interval` of the
        /// grown box: met or not, and at the same entry parameter.
        #[test]
        fn lanes_agree_with_the_box_test(
            boxes in proptest::collection::vec(aabb(), WIDTH..=WIDTH),
            origin in point(),
            dir in direction(),
            pad in prop_oneof![Just(0.0f32), 0.0f32..0.01],
            t_min in prop_oneof![Just(0.0f32), 0.0f32..1.0],
            t_max in prop_oneof![Just(f32::INFINITY), 1.0f32..20.0],
        ) {
            let (wide, leaves) = Wide::collapse(&balanced(&boxes));
            prop_assert_eq!(wide.len(), 1);
            prop_assert_eq!(wide[0].lanes, WIDTH as u32);
            // Each lane holds its leaf: lane l, box l.
            let order: Vec<u32> = wide[0].refs.iter().map(|r| leaves[(r & !LEAF) as usize].0).collect();
            prop_assert_eq!(order, (0..WIDTH as u32).collect::<Vec<_>>());
            let inv = dir.recip();
            let (enter, met) = wide[0].enter::<true>(origin, inv, pad, t_min, t_max);
            if inv.is_finite() {
                // Without the NaN lanes looked for: the same where none can be NaN.
                let fast = wide[0].enter::<false>(origin, inv, pad, t_min, t_max);
                prop_assert_eq!(fast.1, met);
                for (l, (&f, &e)) in fast.0.iter().zip(&enter).enumerate() {
                    if met & (1 << l) != 0 {
                        prop_assert_eq!(f, e);
                    }
                }
            }
            for (l, b) in boxes.iter().enumerate() {
                let scalar = grown(b, pad).ray_interval(origin, inv, t_min, t_max);
                prop_assert_eq!(met & (1 << l) != 0, scalar.is_some(), "lane {}", l);
                if let Some((t0, _)) = scalar {
                    prop_assert_eq!(enter[l], t0, "lane {}", l);
                }
            }
        }
    }

    /// Collapsing keeps every leaf of the binary tree exactly once, with its box, and gives every
    /// wide node two to eight lanes.
    #[test]
    fn collapse_keeps_every_leaf_once() {
        // A binary tree over 10 leaves, built as a chain and a balanced part.
        let mut nodes = vec![Binary::EMPTY];
        let mut todo = vec![(0usize, 0u32, 10u32)];
        while let Some((n, lo, hi)) = todo.pop() {
            let b = Aabb {
                min: Vec3::splat(lo as f32),
                max: Vec3::splat(hi as f32),
            };
            nodes[n].bounds = b;
            if hi - lo == 1 {
                nodes[n].first = lo;
                nodes[n].count = 1;
                continue;
            }
            let mid = if lo == 0 { 1 } else { (lo + hi) / 2 };
            let left = nodes.len();
            nodes.extend([Binary::EMPTY; 2]);
            nodes[n].first = left as u32;
            todo.push((left, lo, mid));
            todo.push((left + 1, mid, hi));
        }
        let (wide, items) = Wide::collapse(&nodes);
        let mut leaves = Vec::new();
        let mut interior = 0;
        for w in &wide {
            assert!((2..=WIDTH as u32).contains(&w.lanes));
            for l in 0..w.lanes as usize {
                if w.refs[l] & LEAF != 0 {
                    let (first, count) = items[(w.refs[l] & !LEAF) as usize];
                    assert_eq!(count, 1);
                    leaves.push((first, w.lo[0][l], w.hi[0][l]));
                } else {
                    interior += 1;
                }
            }
        }
        assert_eq!(leaves.len(), items.len());
        assert_eq!(
            interior,
            wide.len() - 1,
            "each wide node but the root is one lane's child"
        );
        leaves.sort_by_key(|l| l.0);
        let expected: Vec<_> = (0..10u32).map(|k| (k, k as f32, (k + 1) as f32)).collect();
        assert_eq!(leaves, expected);
    }
}
