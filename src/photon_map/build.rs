//! The build of the photon map's groups: each receiver's summary in one parallel pass, then the
//! photons consumed from their end into every receiver's columns (their memory given back tail by
//! tail), the columns turned around into emission order, and each receiver's tree built from its
//! positions.

use glam::Vec3;

use super::group::{Elements, Group, ImmutableKdTree, Tree};
use super::rank::{from_plane, in_plane};
use crate::geometry::reserve_in_steps;
use crate::scene::ObjectId;
use crate::trace::Photon;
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
