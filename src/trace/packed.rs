//! What the accelerated intersectors share: an element's test data copied into one record, the
//! element test of a kernel with its box check for elements off their plane, and the running
//! closest hit with its tie rule.
//!
//! Above `intersect.rs` (the rays and element tests) and below `query.rs` (the accelerator
//! interface, whose structures offer their hits to a [`Closest`]).

use glam::Vec3;

use super::intersect::{
    Hit, Kernel, Leaving, Ray, RaySpace, contains_origin, contains_origin_n, intersect_element,
    intersect_element_watertight,
};
use crate::scene::{Aabb, Object, ObjectId, Scene, point_in_polygon, project};

/// One element's plane and, for a triangle or a quad, its first three corners: everything a
/// triangle's test reads, in one cache line (64 bytes), so that an accelerator's leaf or cell
/// reads one line per triangle rather than the object's element, index and position lists. A
/// quad's fourth corner is read from its object where the test needs it (a rectangle seen along
/// its own axis does not), and the element's box is made from the corners when asked for. The
/// tests computed from it are the object's own (`intersect_element` and
/// `intersect_element_watertight`) operation for operation, so they give the same bits.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub(crate) struct Packed {
    normal: Vec3,
    offset: f32,
    /// The first three corners (a triangle's all).
    corners: [Vec3; 3],
    axis: u8,
    /// 3 or 4; 0 for a polygon of five or more corners, tested through its object.
    corner_count: u8,
    /// For a rectangle whose sides run along two axes, the third axis (its corners' common
    /// coordinate), else 3: see [`Packed::test_as`].
    rect_axis: u8,
    /// `true` if a corner lies off the plane at all: then a hit also needs the ray's segment to
    /// pass through the element's box ([`meets_box`]).
    curved: bool,
    /// How far from its plane, along the plane's normal, a point the watertight test accepts
    /// may be computed, beyond what the ray's origin adds: the largest distance of its corners
    /// from the plane, and the rounding of the plane equation's offset term (rounded up). See
    /// [`Packed::test_boxed_as`].
    slack: f32,
    /// How far the element's box reaches past its corners' box on every side
    /// ([`deviated_bounds`]).
    growth: f32,
}

// One cache line per record.
const _: () = assert!(std::mem::size_of::<Packed>() == 64);

/// `true` if the segment of `ray` up to `t_max` passes through `bounds` grown by
/// [`ray_pad`] of their own magnitude: asked of a hit on an element whose corners are not all on
/// its plane. The watertight test decides by the corners seen along the ray, so a ray leaving
/// such an element near grazing, past a neighbour tilted by its corners' offsets, meets the
/// neighbour's line of sight behind it and its plane ahead, far off the neighbour: no hit, and
/// none that a structure testing only the elements whose boxes the ray passes would find. Every
/// structure and brute force ask it alike, so they keep the same hits.
#[inline]
pub(crate) fn meets_box(bounds: &Aabb, ray: &Ray, t_max: f32) -> bool {
    grown(bounds, ray_pad(ray, magnitude(bounds)))
        .ray_interval(ray.origin, ray.direction.recip(), ray.t_min, t_max)
        .is_some()
}

/// The element test of kernel `K`: the object's own [`intersect_element`] or
/// [`intersect_element_watertight`].
#[inline]
pub(crate) fn test_element<K: Kernel>(
    ray: &Ray,
    space: &RaySpace,
    object: &Object,
    element: usize,
) -> Option<f32> {
    let t = if K::WATERTIGHT {
        intersect_element_watertight(ray, space, object, element)
    } else {
        intersect_element(ray, object, element)
    }?;
    // An element whose corners are not all on its plane: the ray's segment must pass through
    // its box, as in every structure ([`meets_box`]).
    if object.elements()[element].len() > 3 {
        let deviation = element_deviation(object, element);
        if deviation > 0.0 {
            let bounds = deviated_bounds(object, element, deviation);
            if !meets_box(&bounds, ray, ray.t_max) {
                return None;
            }
        }
    }
    Some(t)
}

/// The share of [`ray_pad`] that bounds the rounding of the ray-plane numerator `n . o` (at most
/// `gamma(3) sqrt(3) |o|` for a unit normal, under a tenth of the pad's `32` epsilons of `|o|`),
/// with a margin.
const NUMERATOR_SHARE: f32 = 0.125;

/// The axis along which the quad `[a, b, c, d]` is an axis-aligned rectangle: all corners share
/// that coordinate exactly, and in the two other axes `b` and `d` are `a` and `c` with one
/// coordinate swapped. 3 for none.
fn rect_axis([a, b, c, d]: [Vec3; 4]) -> u8 {
    for k in 0..3 {
        let (i, j) = ((k + 1) % 3, (k + 2) % 3);
        let flat = a[k] == b[k] && a[k] == c[k] && a[k] == d[k];
        let corner = |p: Vec3, x: f32, y: f32| p[i] == x && p[j] == y;
        let sides = (corner(b, c[i], a[j]) && corner(d, a[i], c[j]))
            || (corner(b, a[i], c[j]) && corner(d, c[i], a[j]));
        if flat && sides {
            return k as u8;
        }
    }
    3
}

impl Packed {
    /// The record of element `element` of `object`.
    pub(crate) fn new(object: &Object, element: usize) -> Self {
        let e = &object.elements()[element];
        let vertices = object.element_vertices(element);
        let mut corners = [Vec3::ZERO; 4];
        let corner_count = if vertices.len() <= 4 {
            for (c, &v) in corners.iter_mut().zip(vertices) {
                *c = object.positions()[v as usize];
            }
            vertices.len() as u8
        } else {
            0
        };
        let deviation = element_deviation(object, element);
        Self {
            curved: deviation > 0.0,
            normal: e.normal(),
            offset: e.offset(),
            axis: e.dominant_axis() as u8,
            corner_count,
            rect_axis: if corner_count == 4 {
                rect_axis(corners)
            } else {
                3
            },
            corners: [corners[0], corners[1], corners[2]],
            slack: ((deviation + 2.0 * f64::from(f32::EPSILON) * f64::from(e.offset().abs()))
                as f32)
                .next_up(),
            growth: box_growth(deviation),
        }
    }

    /// The fourth corner of a quad, element `element` of `object` (this record's).
    #[inline(always)]
    fn fourth(object: &Object, element: usize) -> Vec3 {
        object.positions()[object.element_vertices(element)[3] as usize]
    }

    /// The element's [`element_bounds`] (element `element` of `object`, this record's), the
    /// same bits: its corners' box grown by [`Packed::growth`]. A rectangle's first three
    /// corners hold every coordinate of its four, so its fourth is not read.
    #[inline(always)]
    pub(crate) fn bounds(&self, object: &Object, element: usize) -> Aabb {
        if self.corner_count == 0 {
            return element_bounds(object, element);
        }
        let [a, b, c] = self.corners;
        let mut boxed = Aabb::EMPTY.grow(a).grow(b).grow(c);
        if self.corner_count == 4 && self.rect_axis == 3 {
            boxed = boxed.grow(Self::fourth(object, element));
        }
        grown(&boxed, self.growth)
    }

    /// The parameter at which `ray` meets this element's plane, as the element tests compute it
    /// (`inf` or NaN for a ray parallel to it).
    #[inline(always)]
    pub(crate) fn plane_t(&self, ray: &Ray) -> f32 {
        plane_t(self.normal, self.offset, ray)
    }

    /// The ray parameter of the hit of `ray` with this element (element `element` of `object`),
    /// accepted only if `ray.t_min < t < t_max`, by kernel `K`'s test (for the watertight one,
    /// `space`'s [`RaySpace::kz`] is `K::KZ`).
    #[inline(always)]
    pub(crate) fn test_as<K: Kernel>(
        &self,
        ray: &Ray,
        space: &RaySpace,
        t_max: f32,
        object: &Object,
        element: usize,
    ) -> Option<f32> {
        if self.corner_count == 0 {
            let r = Ray { t_max, ..*ray };
            return test_element::<K>(&r, space, object, element);
        }
        let t = self.plane_t(ray);
        // The object's tests also ask `t.is_finite()`, which these two comparisons imply: no NaN
        // passes either, `-inf` fails the first and `+inf` the second.
        if !(t > ray.t_min && t < t_max) {
            return None;
        }
        (self.inside_as::<K>(ray, space, t, object, element)
            && (!self.curved || meets_box(&self.bounds(object, element), ray, t_max)))
        .then_some(t)
    }

    /// [`Packed::test_as`] for an element of three or four corners, also refusing a `t` whose
    /// point `ray.at(t)` lies more than `pad` outside the element's box: a hit's computed point
    /// lies within [`ray_pad`] (and the rounding of `ray.at`) of it, the premise of every box
    /// test of the accelerators, so `pad` at least that refuses no hit, and the crossing count
    /// is skipped for most neighbours of a hit.
    #[inline(always)]
    pub(crate) fn test_boxed_as<K: Kernel>(
        &self,
        ray: &Ray,
        space: &RaySpace,
        t_max: f32,
        pad: f32,
        object: &Object,
        element: usize,
    ) -> Option<f32> {
        if self.corner_count == 0 {
            return self.test_as::<K>(ray, space, t_max, object, element);
        }
        let t = self.plane_t(ray);
        // The object's tests also ask `t.is_finite()`, which these two comparisons imply: no NaN
        // passes either, `-inf` fails the first and `+inf` the second.
        if !(t > ray.t_min && t < t_max) {
            return None;
        }
        let p = ray.at(t);
        let b = &self.bounds(object, element);
        let outside = p.x < b.min.x - pad
            || p.y < b.min.y - pad
            || p.z < b.min.z - pad
            || p.x > b.max.x + pad
            || p.y > b.max.y + pad
            || p.z > b.max.z + pad;
        // The watertight test decides from the corners seen along the ray, not from the plane
        // point, so that point may lie off the corners' box along the ray by its distance from
        // the plane over `cos` (the ray's with the plane): the corners' distance from it and the
        // rounding of the numerator of `t` (the offset's, and the origin's, a share of `pad`).
        // Past the box's growth and `pad` only where that exceeds `pad`; there the box decides
        // nothing and the full test runs. The paper's test decides from the plane point itself.
        if outside
            && (!K::WATERTIGHT
                || self.slack <= pad * (self.normal.dot(ray.direction).abs() - NUMERATOR_SHARE))
        {
            return None;
        }
        (self.inside_as::<K>(ray, space, t, object, element)
            && (!self.curved || meets_box(b, ray, t_max)))
        .then_some(t)
    }

    /// The point-in-polygon step of [`Packed::test_as`] for the hit at `t` of an element of
    /// three or four corners (element `element` of `object`, for a quad's fourth corner).
    #[inline(always)]
    fn inside_as<K: Kernel>(
        &self,
        ray: &Ray,
        space: &RaySpace,
        t: f32,
        object: &Object,
        element: usize,
    ) -> bool {
        if self.corner_count == 3 {
            let [a, b, c] = self.corners;
            if K::WATERTIGHT {
                contains_origin_n(&[a, b, c].map(|v| space.project_along::<K>(v)))
            } else {
                let axis = usize::from(self.axis);
                let p = project(ray.at(t), axis);
                point_in_polygon(p, &[project(a, axis), project(b, axis), project(c, axis)])
            }
        } else {
            let [a, b, c] = self.corners;
            if K::WATERTIGHT && usize::from(self.rect_axis) == K::KZ {
                // The rectangle seen along its own axis: every corner's coordinate along the ray
                // is the same, so each projected coordinate depends on one world coordinate, and
                // the projection is a rectangle with sides `x0, x1` (of `a` and `c`) and
                // `y0, y1`. Of its edges only the two at `x0` and `x1` may cross `y = 0`, both iff
                // `min(y0, y1) <= 0 < max(y0, y1)`, and such an edge's exact determinant has the
                // sign of its `x`: the crossing count's decision. Infinite or NaN projections go
                // the general way, whose products would not follow these signs.
                let (i, j) = ((K::KZ + 1) % 3, (K::KZ + 2) % 3);
                let (x0, y0) = space.project_split::<K>(a[i], a[j], a[K::KZ]);
                let (x1, y1) = space.project_split::<K>(c[i], c[j], c[K::KZ]);
                if x0.is_finite() && x1.is_finite() && y0.is_finite() && y1.is_finite() {
                    // Finite: plain comparisons order them as `min` and `max` would (a signed
                    // zero either way compares the same with 0).
                    let (lo, hi) = if y0 < y1 { (y0, y1) } else { (y1, y0) };
                    lo <= 0.0 && 0.0 < hi && ((x0 > 0.0) != (x1 > 0.0))
                } else {
                    let d = Self::fourth(object, element);
                    contains_origin(&[a, b, c, d].map(|v| space.project_along::<K>(v)))
                }
            } else if K::WATERTIGHT {
                let d = Self::fourth(object, element);
                contains_origin_n(&[a, b, c, d].map(|v| space.project_along::<K>(v)))
            } else {
                let d = Self::fourth(object, element);
                let axis = usize::from(self.axis);
                let p = project(ray.at(t), axis);
                point_in_polygon(p, &[a, b, c, d].map(|v| project(v, axis)))
            }
        }
    }
}

/// The bounding box of element `element` of `object`, grown by the distance of its corners from
/// its plane: a hit is a point of the plane (inside the corners' projection), so a corner off the
/// plane (rounding, or a polygon within the planarity tolerance) may put it outside the corners'
/// box, by at most that distance along the projection axis.
pub(crate) fn element_bounds(object: &Object, element: usize) -> Aabb {
    deviated_bounds(object, element, element_deviation(object, element))
}

/// [`element_bounds`] given the element's [`element_deviation`].
pub(crate) fn deviated_bounds(object: &Object, element: usize, deviation: f64) -> Aabb {
    let mut b = Aabb::EMPTY;
    for &v in object.element_vertices(element) {
        b = b.grow(object.positions()[v as usize]);
    }
    grown(&b, box_growth(deviation))
}

/// How far [`deviated_bounds`] grows a box for an element whose corners lie at most `deviation`
/// from its plane: along the dominant axis the plane point moves by at most
/// `deviation / |n_axis| <= sqrt(3) deviation`; twice that, rounded up.
fn box_growth(deviation: f64) -> f32 {
    (4.0 * deviation) as f32
}

/// The parameter at which `ray` meets the plane `n . p + offset = 0`, as every element test
/// computes it (`inf` or NaN for a ray parallel to it).
#[inline(always)]
pub(crate) fn plane_t(n: Vec3, offset: f32, ray: &Ray) -> f32 {
    let denom = n.dot(ray.direction);
    -(n.dot(ray.origin) + offset) / denom
}

/// The largest distance of element `element`'s corners from its plane, in `f64`.
pub(crate) fn element_deviation(object: &Object, element: usize) -> f64 {
    let e = &object.elements()[element];
    let (n, d) = (e.normal().as_dvec3(), f64::from(e.offset()));
    object
        .element_vertices(element)
        .iter()
        .map(|&v| (n.dot(object.positions()[v as usize].as_dvec3()) + d).abs())
        .fold(0.0, f64::max)
}

/// The padding against rounding of box tests for `ray` among coordinates of magnitude up to
/// `scale`: a computed hit point lies within a few `f32` epsilons of these magnitudes of its
/// element (the ray-plane parameter is a difference of such magnitudes), however small the
/// element or the scene's extent.
#[inline]
pub(crate) fn ray_pad(ray: &Ray, scale: f32) -> f32 {
    32.0 * f32::EPSILON * (ray.origin.abs().max_element() + scale)
}

/// `b` grown by `pad` on every side.
#[inline]
pub(crate) fn grown(b: &Aabb, pad: f32) -> Aabb {
    Aabb {
        min: b.min - Vec3::splat(pad),
        max: b.max + Vec3::splat(pad),
    }
}

/// The largest coordinate magnitude of a non-empty box (0 for an empty one).
pub(crate) fn magnitude(b: &Aabb) -> f32 {
    if b.is_empty() {
        0.0
    } else {
        b.min.abs().max(b.max.abs()).max_element()
    }
}

/// The closest hit found so far.
///
/// The tie rule, shared by every structure and brute force: of hits at equal `t`, a refractive
/// element's wins over a receiver's (a path reaching a surface where a receiver touches it, glass
/// resting on a table, meets the surface first, whatever the objects' order), then the lowest
/// (object, element). Structures test in any order, so they accept a hit at the current `t` too
/// ([`Closest::t_max`] is just above it) and let [`Closest::offer`] apply the rule.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Closest<'s> {
    /// The nearest hit's parameter (the ray's `t_max` while there is none).
    pub(crate) t: f32,
    /// Its (object, element), `None` while there is none.
    pub(crate) id: Option<(u32, u32)>,
    /// [`Closest::t_max`], kept up to date by [`Closest::offer`].
    bound: f32,
    /// The ray's own surface, whose hits within rounding [`Closest::offer`] refuses.
    leaving: Leaving,
    /// The ray's direction, for the side a hit within that rounding is met from.
    direction: glam::Vec3,
    /// The scene, for the materials of tied hits.
    scene: &'s Scene,
}

impl<'s> Closest<'s> {
    /// No hit yet for `ray` in `scene`.
    pub(crate) fn new(ray: &Ray, scene: &'s Scene) -> Self {
        Self {
            t: ray.t_max,
            id: None,
            bound: ray.t_max,
            leaving: ray.leaving,
            direction: ray.direction,
            scene,
        }
    }

    /// The bound an element's `t` must stay strictly under to be offered: just above the current
    /// hit, so that a tie is offered too.
    #[inline]
    pub(crate) fn t_max(&self) -> f32 {
        self.bound
    }

    /// The nearest hit of `ray` found, if any.
    #[inline]
    pub(crate) fn hit(&self, ray: &Ray) -> Option<Hit> {
        self.id.map(|(o, e)| Hit {
            t: self.t,
            position: ray.at(self.t),
            object: ObjectId(o),
            element: e,
        })
    }

    /// Takes the hit `(t, id)` if it is nearer, or as near and first by the tie rule, and is not
    /// the ray's own surface met again within rounding.
    #[inline]
    pub(crate) fn offer(&mut self, t: f32, id: (u32, u32)) {
        let meets_front = || {
            let object = &self.scene.objects()[id.0 as usize];
            object.elements()[id.1 as usize]
                .normal()
                .dot(self.direction)
                < 0.0
        };
        if self.leaving.refuses(id.0, t, meets_front) {
            return;
        }
        let better = match self.id {
            None => true,
            Some(best) => t < self.t || (t == self.t && self.first_of_tie(id, best)),
        };
        if better {
            self.t = t;
            self.id = Some(id);
            self.bound = t.next_up();
        }
    }

    /// `true` if `a` goes before `b` among hits at one `t`.
    #[cold]
    fn first_of_tie(&self, a: (u32, u32), b: (u32, u32)) -> bool {
        let receiver = |o: u32| self.scene.objects()[o as usize].material().is_receiver();
        (receiver(a.0), a) < (receiver(b.0), b)
    }
}
