//! The medium a ray travels in: the refractive objects it is inside, innermost last, in a small
//! fixed-size stack carried by the path loop (no allocation per photon), and the Beer-Lambert
//! absorption of a segment travelled in it.
//!
//! Entering an object (`incident . flat normal < 0`) refracts from the index of the medium the
//! ray is in (the top of the stack, or air's 1 for an empty stack) into the object's, and pushes
//! the object with the index it was entered by (its element's `ior_override` or its own).
//! Leaving an object refracts from its index into the index of the medium the ray is in once the
//! object is removed from the stack (wherever it is on it): for objects nested inside one
//! another, the one around it. An object not on the stack (an open surface met from behind, a
//! ray that started inside) is left into the top of the stack, or air. A total internal
//! reflection leaves the stack as it was.
//!
//! A ray inside more than [`MAX_NESTING`] objects at once does not record the deeper ones: it
//! still refracts into and out of them by their own index, but inside them it is taken to be in
//! the innermost recorded medium (its index for what it meets there, its absorption for the
//! segments it travels there).

use glam::Vec3;

use crate::Rgb;
use crate::scene::{Material, ObjectId, Scene};

/// The most objects a ray is known to be inside at once.
pub(crate) const MAX_NESTING: usize = 8;

/// The refractive objects a ray is inside, innermost last, each with the index it was entered
/// by, and which of them absorb (bit `i` for entry `i`, so that a segment in a clear medium
/// looks nothing up).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Media {
    len: u8,
    absorbing: u32,
    inside: [(ObjectId, f32); MAX_NESTING],
}

/// Equal stacks hold the same objects with the same indices and absorption (the slots past the
/// top are not looked at).
impl PartialEq for Media {
    fn eq(&self, other: &Self) -> bool {
        self.absorbing == other.absorbing
            && self.inside[..self.len as usize] == other.inside[..other.len as usize]
    }
}

impl Media {
    /// Air: inside nothing.
    #[inline]
    pub(crate) fn air() -> Self {
        // Zeros (the slots are never read past `len`): the cheapest start for every path.
        Self {
            len: 0,
            absorbing: 0,
            inside: [(ObjectId(0), 0.0); MAX_NESTING],
        }
    }

    /// The medium the ray travels in, and its index: `None` for air.
    #[inline]
    pub(crate) fn top(&self) -> Option<(ObjectId, f32)> {
        self.len.checked_sub(1).map(|i| self.inside[i as usize])
    }

    /// The index of the medium on the far side of an interface of `object`: the ray's medium's
    /// when `entering`, else the medium it is in once `object` is left.
    #[inline]
    pub(crate) fn beyond(&self, object: ObjectId, entering: bool) -> f32 {
        let n = self.len as usize;
        let ior = |i: usize| if i == 0 { 1.0 } else { self.inside[i - 1].1 };
        if entering || n == 0 {
            return ior(n);
        }
        match self.inside[n - 1] {
            (top, _) if top == object => ior(n - 1),
            _ => ior(n),
        }
    }

    /// `true` if `object` is on the stack below its top: the path entered it, then entered
    /// another before leaving it (objects that overlap).
    #[inline]
    pub(crate) fn below_top(&self, object: ObjectId) -> bool {
        let n = self.len as usize;
        n > 1 && self.inside[..n - 1].iter().any(|&(o, _)| o == object)
    }

    /// `true` if the medium the ray travels in absorbs.
    #[inline]
    fn absorbs(&self) -> bool {
        self.len > 0 && (self.absorbing >> (self.len - 1)) & 1 != 0
    }

    /// The stack after crossing an interface of `object` (entered by index `ior` when
    /// `entering`, `absorbing` if its medium absorbs): pushed on entering, removed from wherever
    /// it is on leaving.
    #[inline]
    pub(crate) fn cross(&mut self, object: ObjectId, ior: f32, absorbing: bool, entering: bool) {
        let n = self.len as usize;
        if entering {
            if n < MAX_NESTING {
                self.inside[n] = (object, ior);
                self.absorbing |= u32::from(absorbing) << n;
                self.len += 1;
            }
        } else if let Some(i) = self.inside[..n].iter().rposition(|&(o, _)| o == object) {
            self.inside.copy_within(i + 1..n, i);
            let below = self.absorbing & ((1 << i) - 1);
            self.absorbing = below | ((self.absorbing >> (i + 1)) << i);
            self.len -= 1;
        }
    }
}

/// The fraction of power, per channel, a segment of length `distance` travelled in the medium
/// `media` keeps, `exp(-sigma distance)`; `None` where nothing is absorbed (air, a medium of zero
/// absorption), so that the power is not multiplied at all.
#[inline]
pub(crate) fn kept(scene: &Scene, media: &Media, distance: f32) -> Option<Rgb> {
    if !media.absorbs() {
        return None;
    }
    let (object, _) = media.top()?;
    let Material::Refractive(medium) = scene.objects()[object.index()].material() else {
        return None;
    };
    let sigma = medium.absorption();
    if sigma == Vec3::ZERO {
        return None;
    }
    // A hit within the band before the ray's origin is at distance zero.
    let d = distance.max(0.0);
    Some(Vec3::new(
        (-sigma.x * d).exp(),
        (-sigma.y * d).exp(),
        (-sigma.z * d).exp(),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    const A: ObjectId = ObjectId(3);
    const B: ObjectId = ObjectId(5);

    #[test]
    fn nested_objects_are_entered_and_left_in_turn() {
        let mut m = Media::air();
        assert_eq!(m.beyond(A, true), 1.0);
        m.cross(A, 1.33, false, true);
        assert_eq!(m.top(), Some((A, 1.33)));
        assert_eq!(m.beyond(B, true), 1.33);
        m.cross(B, 1.5, false, true);
        assert_eq!(m.beyond(B, false), 1.33);
        m.cross(B, 1.5, false, false);
        assert_eq!(m.top(), Some((A, 1.33)));
        assert_eq!(m.beyond(A, false), 1.0);
        m.cross(A, 1.33, false, false);
        assert_eq!(m, Media::air());
    }

    #[test]
    fn an_object_not_on_the_stack_is_left_into_the_top() {
        let mut m = Media::air();
        assert_eq!(m.beyond(A, false), 1.0);
        m.cross(A, 1.33, false, false);
        assert_eq!(m, Media::air());
        m.cross(A, 1.33, false, true);
        assert_eq!(m.beyond(B, false), 1.33);
        m.cross(B, 1.5, false, false);
        assert_eq!(m.top(), Some((A, 1.33)));
    }

    #[test]
    fn an_object_below_the_top_is_removed_from_where_it_is() {
        let mut m = Media::air();
        m.cross(A, 1.33, false, true);
        m.cross(B, 1.5, false, true);
        // Overlapping objects: leaving A while in B keeps the ray in B.
        assert_eq!(m.beyond(A, false), 1.5);
        m.cross(A, 1.33, false, false);
        assert_eq!(m.top(), Some((B, 1.5)));
        assert_eq!(m.beyond(B, false), 1.0);
    }

    #[test]
    fn the_absorbing_media_follow_their_objects() {
        let mut m = Media::air();
        assert!(!m.absorbs());
        m.cross(A, 1.33, true, true);
        assert!(m.absorbs());
        m.cross(B, 1.5, false, true);
        assert!(!m.absorbs());
        m.cross(ObjectId(7), 1.2, true, true);
        assert!(m.absorbs());
        // B removed from the middle: the entries above it move down, with their bits.
        m.cross(B, 1.5, false, false);
        assert_eq!(m.top(), Some((ObjectId(7), 1.2)));
        assert!(m.absorbs());
        m.cross(ObjectId(7), 1.2, true, false);
        assert_eq!(m.top(), Some((A, 1.33)));
        assert!(m.absorbs());
        m.cross(A, 1.33, true, false);
        assert!(!m.absorbs());
        assert_eq!(m, Media::air());
    }

    #[test]
    fn past_the_limit_deeper_objects_are_not_recorded() {
        let mut m = Media::air();
        for i in 0..MAX_NESTING as u32 {
            m.cross(ObjectId(i), 1.0 + i as f32, false, true);
        }
        let full = m;
        m.cross(ObjectId(99), 9.0, false, true);
        assert_eq!(m, full);
        assert_eq!(m.beyond(ObjectId(99), false), MAX_NESTING as f32);
        m.cross(ObjectId(99), 9.0, false, false);
        assert_eq!(m, full);
    }
}
