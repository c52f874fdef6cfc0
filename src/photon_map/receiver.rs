//! A receiver's photons as the bake gathers them: by index on the receiver.

use std::ops::Deref;

use glam::{DVec3, Vec3};
use kiddo::Chebyshev;

use super::group::{Elements, Group, Tree};
use super::rank::tree_half_width;

/// The photons of one receiver, as the bake gathers them: by index on the receiver.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ReceiverPhotons<'a> {
    pub(crate) group: &'a Group,
}

/// The receiver's group itself: its number of photons, the photons within a radius and the `k`
/// nearest ([`Group::len`], [`Group::visit_within`], [`Group::k_nearest`]).
impl Deref for ReceiverPhotons<'_> {
    type Target = Group;

    fn deref(&self) -> &Group {
        self.group
    }
}

impl ReceiverPhotons<'_> {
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

    /// The element of the receiver photon `item` landed on.
    #[inline]
    pub(crate) fn element(&self, item: u32) -> u32 {
        match &self.group.elements {
            Elements::One(e) => *e,
            Elements::Each(v) => v[item as usize],
        }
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
}
