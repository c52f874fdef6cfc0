//! The photons of one receiver: its balanced kd-tree over their positions (2D on an
//! axis-aligned plane, else 3D), their powers, directions and elements beside it, and the
//! queries on it.

#[allow(clippy::wildcard_imports)]
use super::*;
use crate::geometry::reserve_in_steps;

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

/// What one pass over a receiver's photons finds: their number, their bounds, the axes on which
/// every photon shares the first one's coordinate, whether they share its element, and the
/// extremes of their powers' bits.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Summary {
    pub(crate) object: ObjectId,
    /// The receiver's first photon in emission order.
    first: Photon,
    len: usize,
    lo: Vec3,
    hi: Vec3,
    /// Per axis, and for the element: shared with `first`.
    shared: [bool; 4],
    /// Per channel, the largest power's bits and the smallest non-zero power's bits less one
    /// (for non-negative floats bits order as values do; a zero, less one, wraps to the largest
    /// `u32` and never counts as the smallest).
    big: glam::UVec3,
    small: glam::UVec3,
}

impl Summary {
    pub(crate) fn new(first: &Photon) -> Self {
        Self {
            object: first.object,
            first: *first,
            len: 0,
            lo: first.position,
            hi: first.position,
            shared: [true; 4],
            big: glam::UVec3::ZERO,
            small: glam::UVec3::MAX,
        }
    }

    pub(crate) fn add(&mut self, p: &Photon) {
        let bits = glam::UVec3::new(
            p.power.x.to_bits(),
            p.power.y.to_bits(),
            p.power.z.to_bits(),
        );
        self.len += 1;
        self.lo = self.lo.min(p.position);
        self.hi = self.hi.max(p.position);
        let first = self.first.position;
        self.shared[0] &= p.position.x == first.x;
        self.shared[1] &= p.position.y == first.y;
        self.shared[2] &= p.position.z == first.z;
        self.shared[3] &= p.element == self.first.element;
        self.big = self.big.max(bits);
        self.small = self.small.min(bits.wrapping_sub(glam::UVec3::ONE));
    }

    /// `self` followed by `next`, the same receiver's photons after them.
    pub(crate) fn then(mut self, next: &Self) -> Self {
        let (a, b) = (self.first.position, next.first.position);
        let same = [
            a.x == b.x,
            a.y == b.y,
            a.z == b.z,
            self.first.element == next.first.element,
        ];
        for ((shared, theirs), same) in self.shared.iter_mut().zip(next.shared).zip(same) {
            *shared &= theirs && same;
        }
        self.len += next.len;
        self.lo = self.lo.min(next.lo);
        self.hi = self.hi.max(next.hi);
        self.big = self.big.max(next.big);
        self.small = self.small.min(next.small);
        self
    }

    /// The axis of the plane all the photons lie on, if they do (the last such axis).
    fn planar(&self) -> Option<usize> {
        (0..3).rev().find(|&a| self.shared[a])
    }

    /// Per channel, the largest exponent field of a photon's power less the smallest of a
    /// non-zero one (0 when all are zero).
    fn power_span(&self) -> [u32; 3] {
        // Subnormals count as the smallest normal exponent.
        let exponent = |b: u32| (b >> 23).max(1);
        [0, 1, 2].map(|c| {
            if self.small[c] == u32::MAX {
                0
            } else {
                exponent(self.big[c]) - exponent(self.small[c] + 1)
            }
        })
    }
}

/// Each receiver's [`Summary`], in the order of their [`ObjectId`]s: one parallel pass over the
/// photons.
pub(crate) fn summarise(photons: &[Photon]) -> Vec<Summary> {
    use rayon::prelude::*;
    /// A chunk's receivers, in the order they first appear (few: a linear search finds one).
    fn chunk(photons: &[Photon]) -> Vec<Summary> {
        let mut out: Vec<Summary> = Vec::new();
        let mut at = 0;
        for p in photons {
            if out.get(at).is_none_or(|s| s.object != p.object) {
                at = out
                    .iter()
                    .position(|s| s.object == p.object)
                    .unwrap_or_else(|| {
                        out.push(Summary::new(p));
                        out.len() - 1
                    });
            }
            out[at].add(p);
        }
        out
    }
    let mut all = photons
        .par_chunks(4096)
        .map(chunk)
        .reduce(Vec::new, |mut a, b| {
            for s in &b {
                match a.iter_mut().find(|t| t.object == s.object) {
                    Some(t) => *t = t.then(s),
                    None => a.push(*s),
                }
            }
            a
        });
    all.sort_by_key(|s| s.object);
    all
}

/// A receiver's tree positions, in the order they are written.
enum Points {
    Planar(usize, Vec<[f32; 2]>),
    Full(Vec<[f32; 3]>),
}

/// A receiver's photons by field, while the map is built.
struct Columns {
    power: Vec<Vec3>,
    direction: Vec<Vec3>,
    points: Points,
    /// Per photon, unless they share one.
    elements: Option<Vec<u32>>,
}

impl Columns {
    fn new(s: &Summary) -> Self {
        Self {
            power: Vec::new(),
            direction: Vec::new(),
            points: match s.planar() {
                Some(axis) => Points::Planar(axis, Vec::new()),
                None => Points::Full(Vec::new()),
            },
            elements: (!s.shared[3]).then(Vec::new),
        }
    }
}

/// Photons moved into the receivers' columns per step, from the end of the photons (whose
/// memory is then given back).
const TAIL: usize = 1 << 16;

/// Every receiver's group, in the order of `summaries` (each receiver's, from [`summaries`]).
///
/// The photons are consumed from their end: a tail of them is written into each receiver's
/// columns (backwards), then cut off the vector and its memory given back, so that the photons
/// and their columns are never both held whole. The columns are then turned around (emission
/// order), and each receiver's tree built from its positions, dropped once it is built.
pub(crate) fn build_groups(mut photons: Vec<Photon>, summaries: &[Summary]) -> Vec<Group> {
    let mut columns: Vec<Columns> = summaries.iter().map(Columns::new).collect();
    let index = |p: &Photon| {
        if summaries.len() == 1 {
            0
        } else {
            summaries
                .binary_search_by_key(&p.object, |s| s.object)
                .expect("every photon's receiver has a summary")
        }
    };
    {
        // Fields written by one thread, positions and elements by the other.
        let (mut fields, mut places): (Vec<_>, Vec<_>) = columns
            .iter_mut()
            .map(|c| {
                (
                    (&mut c.power, &mut c.direction),
                    (&mut c.points, &mut c.elements),
                )
            })
            .unzip();
        while !photons.is_empty() {
            let start = photons.len().saturating_sub(TAIL);
            let tail = &photons[start..];
            // Each receiver's photons in the tail, for room in its columns.
            let mut counts = vec![0; summaries.len()];
            if summaries.len() == 1 {
                counts[0] = tail.len();
            } else {
                tail.iter().for_each(|p| counts[index(p)] += 1);
            }
            rayon::join(
                || {
                    for ((power, direction), (&more, s)) in
                        fields.iter_mut().zip(counts.iter().zip(summaries))
                    {
                        reserve_in_steps(power, more, s.len);
                        reserve_in_steps(direction, more, s.len);
                    }
                    for p in tail.iter().rev() {
                        let (power, direction) = &mut fields[index(p)];
                        power.push(p.power);
                        direction.push(p.direction);
                    }
                },
                || {
                    for ((points, elements), (&more, s)) in
                        places.iter_mut().zip(counts.iter().zip(summaries))
                    {
                        match points {
                            Points::Planar(_, v) => reserve_in_steps(v, more, s.len),
                            Points::Full(v) => reserve_in_steps(v, more, s.len),
                        }
                        if let Some(e) = elements {
                            reserve_in_steps(e, more, s.len);
                        }
                    }
                    for p in tail.iter().rev() {
                        let (points, elements) = &mut places[index(p)];
                        match points {
                            Points::Planar(axis, v) => v.push(in_plane(p.position, *axis)),
                            Points::Full(v) => v.push(p.position.to_array()),
                        }
                        if let Some(e) = elements {
                            e.push(p.element);
                        }
                    }
                },
            );
            photons.truncate(start);
            photons.shrink_to_fit();
        }
    }
    columns
        .into_iter()
        .zip(summaries)
        .map(|(c, s)| Group::from_columns(c, s))
        .collect()
}

/// Reverses `v` in place, in parallel.
fn reverse<T: Send>(v: &mut [T]) {
    use rayon::prelude::*;
    let half = v.len() / 2;
    let (front, rest) = v.split_at_mut(half);
    let skip = rest.len() - half;
    let back = &mut rest[skip..];
    front
        .par_chunks_mut(TAIL)
        .zip(back.par_rchunks_mut(TAIL))
        .for_each(|(f, b)| {
            for (x, y) in f.iter_mut().zip(b.iter_mut().rev()) {
                std::mem::swap(x, y);
            }
        });
}

impl Group {
    /// A receiver's group from its columns (written backwards) and its summary.
    fn from_columns(c: Columns, s: &Summary) -> Self {
        let Columns {
            mut power,
            mut direction,
            points,
            elements,
        } = c;
        let first = s.first;
        let planar = s.planar();
        // Everything kept per photon beside the tree, turned around while the tree is built
        // (its first partition, of every photon, runs on one thread).
        let rest = || {
            rayon::join(|| reverse(&mut power), || reverse(&mut direction));
            let towards = planar.map(|axis| {
                use rayon::prelude::*;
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
            let elements = match elements {
                None => Elements::One(first.element),
                Some(mut v) => {
                    reverse(&mut v);
                    Elements::Each(v)
                }
            };
            (power, direction, towards, elements)
        };
        let (tree, (power, direction, towards, elements)) = match points {
            Points::Planar(axis, mut points) => {
                reverse(&mut points);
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
            Points::Full(mut points) => {
                reverse(&mut points);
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
        let mut extent = (s.hi.as_dvec3() - s.lo.as_dvec3()).to_array();
        extent.sort_by(f64::total_cmp);
        let area = extent[1] * extent[2];
        Self {
            object: s.object,
            tree,
            power,
            direction,
            towards,
            elements,
            lo: s.lo,
            hi: s.hi,
            spacing: (area / (std::f64::consts::PI * s.len as f64)).sqrt(),
            power_span: s.power_span(),
        }
    }

    /// The photons in emission order.
    pub(crate) fn photons(&self) -> Vec<Photon> {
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

/// Heap bytes of a kiddo immutable tree of `points` points in `dims` dimensions: each point's
/// coordinates and `u32` item, a `(start, end)` extent per leaf, and one split value per stem (as
/// many stems as leaves).
pub(crate) fn tree_bytes(points: usize, leaves: usize, dims: usize) -> usize {
    points * (dims * 4 + 4) + leaves * (2 * std::mem::size_of::<usize>() + 4)
}
