//! Ray-element intersection, the paper's two steps: a ray-plane test whose parameter must fall in
//! the ray's valid range, then the dominant-axis crossing-count point-in-polygon test.
//!
//! The lowest layer of `trace`'s hit finding: the ray and hit types, the element tests and the
//! [`Kernel`] that fixes one of them at compile time. It imports nothing else of `trace`; the
//! element records and the running closest hit (`packed.rs`) build on it, and the accelerator
//! interface (`query.rs`) on both.

use glam::Vec3;

use crate::scene::{Object, ObjectId, point_in_polygon, project};

/// A ray `origin + t * direction`, valid for `t_min < t < t_max`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ray {
    /// Start point.
    pub origin: Vec3,
    /// Unit direction.
    pub direction: Vec3,
    /// Smallest valid parameter (exclusive).
    pub t_min: f32,
    /// Largest valid parameter (exclusive).
    pub t_max: f32,
    /// The object the ray leaves and the parameter up to which that object's hits are refused:
    /// its own surface, met again within the rounding of the point the ray starts from (see
    /// `offset::leaving_ray`). No object for a ray that leaves none.
    pub(crate) leaving: Leaving,
}

/// The object a ray leaves and the band of parameters in which hits are decided by the side
/// they are met from, not by their parameter: within the band, a hit's parameter is rounding.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Leaving {
    /// The object's index, `u32::MAX` for none.
    pub(crate) object: u32,
    /// The object the ray before left, `u32::MAX` for none: where two objects touch, a ray that
    /// crossed from one into the other must not find the first's coincident face again.
    pub(crate) previous: u32,
    /// The band: hits at `t <= self.t` are decided by [`Leaving::refuses`].
    pub(crate) t: f32,
    /// The ray crossed the element it leaves (transmitted) rather than turned back from it.
    pub(crate) crosses: bool,
    /// The ray goes to the front of the element it leaves (`direction . normal > 0`).
    pub(crate) front: bool,
}

impl Leaving {
    /// A ray that leaves no object.
    pub(crate) const NONE: Self = Self {
        object: u32::MAX,
        previous: u32::MAX,
        t: f32::NEG_INFINITY,
        crosses: false,
        front: false,
    };

    /// `true` if a hit at `t` on `object`, met from its front if `meets_front` says so, is a
    /// surface met again within the rounding of the ray's start rather than one the ray reaches.
    ///
    /// Past the band every hit is real. Within it, a surface that meets the one left at an edge
    /// (a lens's rim, a box's corner) is reached from its back if the ray goes to the front of
    /// the element it left, and from its front if it goes to the back: a hit met from the other
    /// side is the surface the ray starts on seen again through rounding, and is refused, on
    /// the object left and, for a ray that turns back, on every object (what touches a surface
    /// lies on the side a reflected ray does not go to). A transmitted ray takes the hits of
    /// other objects within the band (glass resting on a receiver lights it), except the
    /// object it crossed from (two objects' coincident faces), and refuses those of the object
    /// it crossed behind its start (the face crossed before it, at a sharp rim).
    #[inline(always)]
    pub(crate) fn refuses(&self, object: u32, t: f32, meets_front: impl FnOnce() -> bool) -> bool {
        if !(t <= self.t) {
            return false;
        }
        if self.crosses {
            if object != self.object {
                return object == self.previous;
            }
            // A straight ray meets a plane once: behind its start on the object it crossed is
            // the face it crossed before, seen again.
            if !(t > 0.0) {
                return true;
            }
        }
        // A surface at an edge with the one left is met from the side the ray is not on.
        meets_front() != self.front
    }
}

impl Ray {
    /// A ray valid for every `t > 0`.
    #[must_use]
    pub fn new(origin: Vec3, direction: Vec3) -> Self {
        Self::with_range(origin, direction, 0.0, f32::INFINITY)
    }

    /// A ray valid for `t_min < t < t_max`.
    #[must_use]
    pub fn with_range(origin: Vec3, direction: Vec3, t_min: f32, t_max: f32) -> Self {
        Self {
            origin,
            direction,
            t_min,
            t_max,
            leaving: Leaving::NONE,
        }
    }

    /// The point at parameter `t`.
    #[inline]
    #[must_use]
    pub fn at(&self, t: f32) -> Vec3 {
        self.origin + self.direction * t
    }
}

/// Where a ray meets an element.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    /// Ray parameter of the hit.
    pub t: f32,
    /// World position.
    pub position: Vec3,
    /// The object hit.
    pub object: ObjectId,
    /// The element of that object.
    pub element: u32,
}

/// The paper's intersection of `ray` with element `element` of `object`: the ray parameter `t`
/// of the hit, or `None`.
///
/// 1. Ray-plane: `t = -(n · o + d) / (n · dir)`; the element is discarded unless
///    `t_min < t < t_max` (a ray parallel to the plane never hits).
/// 2. The hit point and the element are projected along the dominant axis of the normal, and the
///    crossing-count test ([`point_in_polygon`]) decides, with its half-open edge rule.
///
/// # Panics
/// If `element` is out of range.
#[inline]
#[must_use]
pub fn intersect_element(ray: &Ray, object: &Object, element: usize) -> Option<f32> {
    let e = &object.elements()[element];
    let n = e.normal();
    let denom = n.dot(ray.direction);
    let t = -(n.dot(ray.origin) + e.offset()) / denom;
    // Written so that NaN (a ray in the plane) and +-inf (parallel) fail.
    if !(t > ray.t_min && t < ray.t_max && t.is_finite()) {
        return None;
    }
    let p = project(ray.at(t), e.dominant_axis());
    point_in_polygon(p, object.projected_corners(element)).then_some(t)
}

/// Which point-in-polygon test decides a ray-element hit (the ray-plane step is the same).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum ElementTest {
    /// The paper's: the hit point and the element projected along the dominant axis of the
    /// element's normal, then the crossing count. Consistent across shared
    /// edges of coplanar elements; across an edge where the surface bends, the two elements decide
    /// in different projections, so a ray exactly through that edge may hit both or neither.
    Paper,
    /// Watertight: the element projected along the *ray* (Woop, Benthin and Wald, "Watertight
    /// Ray/Triangle Intersection", JCGT 2013: a permutation and shear that make the ray the `+z`
    /// axis), then the same crossing count with its half-open edge rule, of the ray's own point,
    /// its edge decisions made with exact signs. Every vertex
    /// is projected by the same arithmetic in every element that shares it, and the decisions are
    /// exact, so the elements of a closed mesh tile the projected plane exactly: a ray through a
    /// shared edge or vertex enters exactly once and leaves exactly once. The default: it costs
    /// about as much as the paper's test.
    #[default]
    Watertight,
}

/// An element test fixed at compile time.
pub(crate) trait Kernel {
    /// `true` for the watertight test.
    const WATERTIGHT: bool;
    /// For the watertight test, the axis the ray space permutes to `z` (the ray's largest
    /// component, [`RaySpace::kz`]); unused by the paper's.
    const KZ: usize;
}

/// The paper's test ([`ElementTest::Paper`]).
pub(crate) enum Paper {}

impl Kernel for Paper {
    const WATERTIGHT: bool = false;
    const KZ: usize = 2;
}

/// The watertight test ([`ElementTest::Watertight`]) for rays whose largest component is along
/// axis `KZ`.
pub(crate) enum Watertight<const KZ: usize> {}

impl<const AXIS: usize> Kernel for Watertight<AXIS> {
    const WATERTIGHT: bool = true;
    const KZ: usize = AXIS;
}

/// The per-ray projection of [`ElementTest::Watertight`]: axes permuted so the ray's largest
/// component is `z`, then sheared so the ray is the `z` axis through the origin.
#[derive(Clone, Copy, Debug)]
pub struct RaySpace {
    origin: Vec3,
    kx: usize,
    ky: usize,
    kz: usize,
    sx: f32,
    sy: f32,
}

impl RaySpace {
    /// The projection for `ray`.
    #[must_use]
    pub fn new(ray: &Ray) -> Self {
        let d = ray.direction;
        let a = d.abs();
        let kz = if a.x >= a.y && a.x >= a.z {
            0
        } else if a.y >= a.z {
            1
        } else {
            2
        };
        let (kx, ky) = ((kz + 1) % 3, (kz + 2) % 3);
        Self {
            origin: ray.origin,
            kx,
            ky,
            kz,
            sx: d[kx] / d[kz],
            sy: d[ky] / d[kz],
        }
    }

    /// The projection for a ray of the same direction from `origin`: the same bits as
    /// [`RaySpace::new`] of that ray, without its divisions.
    #[inline]
    pub(crate) fn moved_to(&self, origin: Vec3) -> Self {
        Self { origin, ..*self }
    }

    /// The axis permuted to `z`: the ray's largest component.
    #[inline]
    pub(crate) fn kz(&self) -> usize {
        self.kz
    }

    /// [`RaySpace::project`] for a space whose [`RaySpace::kz`] is kernel `K`'s, its permutation
    /// fixed at compile time: the same arithmetic, so the same bits.
    #[inline(always)]
    pub(crate) fn project_along<K: Kernel>(&self, p: Vec3) -> glam::Vec2 {
        debug_assert_eq!(K::KZ, self.kz);
        let q = p - self.origin;
        let (x, y, z) = match K::KZ {
            0 => (q.y, q.z, q.x),
            1 => (q.z, q.x, q.y),
            _ => (q.x, q.y, q.z),
        };
        glam::Vec2::new(x - self.sx * z, y - self.sy * z)
    }

    /// [`RaySpace::project_along`] of the points `(x, y)` in the two axes other than `K::KZ` (in
    /// the permuted order) and `z` along it, each coordinate of the result from its own axis:
    /// the same arithmetic, so the same bits as projecting such a point.
    #[inline(always)]
    pub(crate) fn project_split<K: Kernel>(&self, x: f32, y: f32, z: f32) -> (f32, f32) {
        debug_assert_eq!(K::KZ, self.kz);
        let (ox, oy, oz) = match K::KZ {
            0 => (self.origin.y, self.origin.z, self.origin.x),
            1 => (self.origin.z, self.origin.x, self.origin.y),
            _ => (self.origin.x, self.origin.y, self.origin.z),
        };
        let z = z - oz;
        ((x - ox) - self.sx * z, (y - oy) - self.sy * z)
    }

    /// `p` in ray space, dropping the coordinate along the ray: the ray itself is the origin.
    #[inline]
    #[must_use]
    pub fn project(&self, p: Vec3) -> glam::Vec2 {
        let q = p - self.origin;
        glam::Vec2::new(
            q[self.kx] - self.sx * q[self.kz],
            q[self.ky] - self.sy * q[self.kz],
        )
    }
}

/// The watertight test ([`ElementTest::Watertight`]) of `ray` against element `element` of
/// `object`: the ray parameter of the hit, or `None`. `space` is [`RaySpace::new`] of `ray`.
///
/// # Panics
/// If `element` is out of range.
#[must_use]
pub fn intersect_element_watertight(
    ray: &Ray,
    space: &RaySpace,
    object: &Object,
    element: usize,
) -> Option<f32> {
    let e = &object.elements()[element];
    let n = e.normal();
    let t = -(n.dot(ray.origin) + e.offset()) / n.dot(ray.direction);
    if !(t > ray.t_min && t < ray.t_max && t.is_finite()) {
        return None;
    }
    // At most a few corners: projected on the stack for the usual sizes.
    let vertices = object.element_vertices(element);
    let positions = object.positions();
    let mut buf = [glam::Vec2::ZERO; 8];
    let inside = if vertices.len() <= buf.len() {
        for (b, &v) in buf.iter_mut().zip(vertices) {
            *b = space.project(positions[v as usize]);
        }
        contains_origin(&buf[..vertices.len()])
    } else {
        let poly: Vec<glam::Vec2> = vertices
            .iter()
            .map(|&v| space.project(positions[v as usize]))
            .collect();
        contains_origin(&poly)
    };
    inside.then_some(t)
}

/// The crossing-count test of [`point_in_polygon`] for the point `(0, 0)`, with its half-open
/// rule, decided exactly: an edge `(lo, hi)` (ordered by `y`) with `lo.y <= 0 < hi.y` is crossed to
/// the right of the origin iff `lo.x hi.y - hi.x lo.y > 0`, a determinant of `f32` values whose
/// products are exact in `f64`, so its sign is exact. The division of the general test would round,
/// and near a shared vertex rounding can make three elements of a fan claim the point; exact signs
/// make the elements of a tiling claim every point exactly once.
#[inline]
pub(crate) fn contains_origin(polygon: &[glam::Vec2]) -> bool {
    let mut inside = false;
    let Some(&last) = polygon.last() else {
        return false;
    };
    let mut prev = last;
    for &cur in polygon {
        let (lo, hi) = if prev.y <= cur.y {
            (prev, cur)
        } else {
            (cur, prev)
        };
        if lo.y <= 0.0 && 0.0 < hi.y {
            let det = f64::from(lo.x) * f64::from(hi.y) - f64::from(hi.x) * f64::from(lo.y);
            if det > 0.0 {
                inside = !inside;
            }
        }
        prev = cur;
    }
    inside
}

/// [`contains_origin`] for a polygon of `N` corners, each edge's crossing and side decided
/// without ordering its ends: an edge `(p, q)` is crossed iff one end has `y <= 0` and the other
/// `0 < y` (NaN has neither), and the ordered determinant is `D = p.x q.y - q.x p.y` when `p` is
/// the lower end, `-D` (the same rounding, negated) when it is `q`. The same decisions.
#[inline(always)]
pub(crate) fn contains_origin_n<const N: usize>(polygon: &[glam::Vec2; N]) -> bool {
    let mut inside = false;
    let mut prev = polygon[N - 1];
    for &cur in polygon {
        let (p_low, p_high) = (prev.y <= 0.0, 0.0 < prev.y);
        let (q_low, q_high) = (cur.y <= 0.0, 0.0 < cur.y);
        let up = p_low && q_high;
        let down = q_low && p_high;
        if up || down {
            let det = f64::from(prev.x) * f64::from(cur.y) - f64::from(cur.x) * f64::from(prev.y);
            if (up && det > 0.0) || (down && det < 0.0) {
                inside = !inside;
            }
        }
        prev = cur;
    }
    inside
}
