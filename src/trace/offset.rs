//! Where a ray leaving a surface starts and which parameters it accepts: from a bound on the
//! rounding of its hit point, not from the scene's size.
//!
//! A hit point computed as `origin + t * direction` in `f32` lies off the element's plane by the
//! rounding of `t` and of the sum, which grows with the ray's origin and length. The leaving ray
//! starts from that point put back on the plane (its distance computed in `f64`), so its
//! distance from the plane is a few units in the last place of its own coordinates, whatever
//! the previous ray's origin was. Any plane through the point (the element's own, a neighbour's
//! at a shared edge, a receiver the object rests on) is then met by the new ray within
//! `ERROR_ULPS` units of the point's magnitude, divided by the cosine between the ray and the
//! plane (the band, [`leaving_ray`]):
//!
//! - every hit is accepted from the band's far side, `-band`, and past the band every hit is
//!   real; inside it a hit's parameter is rounding, and the side a surface is met from decides
//!   ([`Leaving::refuses`](super::intersect::Leaving)): a surface meeting the one left at an edge
//!   (the far face at a lens's sharp rim, the next wall at a mirror box's corner) is met from
//!   its back when the ray goes to the front of the element left and from its front when the
//!   ray goes to its back; met from the other side, it is the surface left seen again through
//!   rounding, and refused;
//! - a ray that crosses the surface (transmitted) takes other objects' hits in the band whatever
//!   side they are met from: a receiver touching the object there (glass resting on a table)
//!   lies on the side the ray goes to, so the light that leaves the object lands on it; it
//!   refuses the object it crossed from before (two objects' coincident faces), and its own
//!   object's hits behind its start (a straight ray meets a plane once: the face it crossed
//!   before, at a rim);
//! - a ray that turns back (reflected) refuses, on every object, what is met from the side the
//!   ray does not go to: what touches the surface lies there.
//!
//! Neither rule refuses a surface the ray reaches however near the edge it leaves from, so a
//! closed object's far side is never stepped over: a closed lens lets no light out after one
//! crossing, a closed box of mirrors none at all.
//!
//! A first ray that starts far from what it hits (a light's rays over a huge floor) is found
//! again from just before its hit ([`nearer_start`]): its parameters round relative to its
//! origin's coordinates, by more than a thin slab's thickness, and found again they round
//! relative to the hit point's own.
//!
//! Thin objects refract at both faces at any scene scale as long as they are thicker than the
//! band, which is relative to their own coordinates.

use glam::Vec3;

use super::intersect::{Hit, Leaving, Ray};
use crate::scene::Element;

/// The bound, in `f32` epsilons of the point's largest coordinate, on the distance from the
/// leaving point at which a plane through it is met: the ray-plane parameter's numerator
/// `n . o + d` rounds by at most about 7 epsilons of `|o|` for a plane through `o`, the point's
/// rounding to `f32` adds one, the plane's own rounded normal and offset about two; doubled.
pub(crate) const ERROR_ULPS: f32 = 16.0;

/// The smallest cosine between the leaving ray and the element's plane used to turn the band's
/// distance into a parameter: a ray grazing the plane keeps a band of at most 64 distances.
const MIN_COSINE: f32 = 1.0 / 64.0;

/// The ray that leaves `element` at `hit`, having arrived along `previous`, along `direction`
/// (a unit vector): it starts at the hit point put back on the element's plane and accepts hits
/// past `-band`, those within the band decided by the side they are met from, where `band`
/// bounds the rounding of the point (see the module's documentation).
#[inline]
pub(crate) fn leaving_ray(hit: &Hit, element: &Element, previous: &Ray, direction: Vec3) -> Ray {
    let incident = previous.direction;
    let n = element.normal();
    let origin = onto_plane(hit.position, n, element.offset());
    let distance = ERROR_ULPS * f32::EPSILON * origin.abs().max_element();
    let cosine = direction.dot(n).abs().max(MIN_COSINE);
    // Never zero: at the world's origin a touching receiver at `t = 0` is still accepted.
    let band = (distance / cosine).max(f32::MIN_POSITIVE);
    let crosses = (incident.dot(n) < 0.0) == (direction.dot(n) < 0.0);
    Ray {
        origin,
        direction,
        t_min: -band,
        t_max: f32::INFINITY,
        leaving: Leaving {
            object: hit.object.0,
            previous: previous.leaving.object,
            t: band,
            crosses,
            front: direction.dot(n) > 0.0,
        },
    }
}

/// How many `f32` epsilons of the magnitudes in a ray-plane parameter (the origin's coordinates
/// and the distance travelled) a first hit found from a far origin is moved back from before
/// it is searched for again: the parameter's rounding, and the new origin's, with room to spare.
const FAR_ULPS: f32 = 64.0;

/// A ray along `ray` that starts just before its first `hit`, where `ray` starts so far from it
/// that the rounding of its parameters (relative to the origin's coordinates and the distance,
/// not to the hit point's) could order two surfaces closer than that rounding the wrong way: a
/// thin slab's two faces, under a light whose rays start far out over a huge floor. Its hits,
/// found again, are ordered within the rounding of the hit point's own coordinates. `None` where
/// the origin is near enough.
///
/// Nothing lies on `ray` before the returned ray's start: `hit` is the nearest hit, and the start
/// is moved back from it by more than the parameters' rounding. Nor can the nearest hit found
/// again lie far past `hit`: only surfaces within that rounding of it can have been ordered
/// wrongly, so the returned ray's `t_max` reaches a few times the move back and no further, and
/// its search is short (set `t_max` back before the ray goes on).
#[inline]
pub(crate) fn nearer_start(ray: &Ray, hit: &Hit) -> Option<Ray> {
    let far = ray.origin.abs().max_element() + hit.t.abs();
    let near = hit.position.abs().max_element();
    let margin = FAR_ULPS * f32::EPSILON * far;
    if !(far > 4.0 * near && hit.t > 4.0 * margin && far.is_finite()) {
        return None;
    }
    Some(Ray {
        origin: ray.at(hit.t - margin),
        t_min: 0.0,
        t_max: 4.0 * margin,
        ..*ray
    })
}

/// `p` moved along the unit normal `n` onto the plane `n . x + offset = 0`: its signed distance
/// is computed in `f64` (the products of `f32` values are exact there), and the move in `f32`
/// rounds once more at the point's own magnitude, so the result lies within about an ulp of its
/// coordinates from the plane. `n` is unit to within `f32` rounding, which changes the tiny
/// distance moved by a relative `f32` epsilon, far below that ulp.
#[inline]
fn onto_plane(p: Vec3, n: Vec3, offset: f32) -> Vec3 {
    let s = f64::from(n.x) * f64::from(p.x)
        + f64::from(n.y) * f64::from(p.y)
        + f64::from(n.z) * f64::from(p.z)
        + f64::from(offset);
    let q = p - n * (s as f32);
    // A point that is not finite (no hit has one) stays as it is rather than becoming NaN.
    if q.is_finite() { q } else { p }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::ObjectId;

    fn along(d: Vec3) -> Ray {
        Ray::new(Vec3::ZERO, d)
    }

    fn hit_at(p: Vec3) -> Hit {
        Hit {
            t: 1.0,
            position: p,
            object: ObjectId(0),
            element: 0,
        }
    }

    /// A square element of the plane `n . x + offset = 0` (`n` a unit vector), its corners
    /// counter-clockwise about `n`.
    fn plane(n: Vec3, offset: f32) -> Element {
        let (u, v) = n.any_orthonormal_pair();
        let c = -n * offset;
        let corners = [c - u - v, c + u - v, c + u + v, c - u + v];
        Element::new(0, 0, &corners).unwrap()
    }

    #[test]
    fn an_axis_plane_point_lands_exactly_on_it() {
        let e = plane(Vec3::NEG_Z, 0.0);
        let p = Vec3::new(0.3, -0.7, 1.0e-7);
        let r = leaving_ray(&hit_at(p), &e, &along(Vec3::NEG_Z), Vec3::NEG_Z);
        assert_eq!(r.origin.z, 0.0);
        assert_eq!(r.origin.x, 0.3);
        // Transmitted: other objects from below zero, its own from above.
        assert!(r.t_min < 0.0 && r.leaving.t > 0.0);
        assert_eq!(r.t_min, -r.leaving.t);
    }

    #[test]
    fn a_reflected_ray_decides_the_band_by_the_side_hits_are_met_from() {
        let e = plane(Vec3::Z, -1.0);
        let r = leaving_ray(
            &hit_at(Vec3::new(0.0, 0.0, 1.0)),
            &e,
            &along(Vec3::NEG_Z),
            Vec3::Z,
        );
        assert_eq!(r.t_min, -r.leaving.t);
        assert!(!r.leaving.crosses && r.leaving.front);
        // Within the band, a surface met from its front (the side the ray is on, as a
        // neighbour at a box's corner is) is taken on any object; one met from behind (the
        // surface left, or what touches it) is not. Past the band, everything is.
        let band = r.leaving.t;
        for object in [0, 1] {
            assert!(!r.leaving.refuses(object, band / 2.0, || true));
            assert!(r.leaving.refuses(object, band / 2.0, || false));
            assert!(!r.leaving.refuses(object, 2.0 * band, || false));
        }
    }

    #[test]
    fn a_transmitted_ray_refuses_its_object_behind_its_start() {
        let e = plane(Vec3::Z, -1.0);
        let r = leaving_ray(
            &hit_at(Vec3::new(0.0, 0.0, 1.0)),
            &e,
            &along(Vec3::NEG_Z),
            Vec3::NEG_Z,
        );
        assert!(r.leaving.crosses && !r.leaving.front);
        let band = r.leaving.t;
        // The far face of a sharp rim, met from behind: taken; behind the start: refused.
        assert!(!r.leaving.refuses(0, band / 2.0, || false));
        assert!(r.leaving.refuses(0, -band / 2.0, || false));
        assert!(r.leaving.refuses(0, band / 2.0, || true));
        // Other objects (a receiver the glass rests on): taken from the band's far side.
        assert!(!r.leaving.refuses(1, -band / 2.0, || true));
    }

    #[test]
    fn the_band_is_relative_to_the_point_not_to_any_scene() {
        let e = plane(Vec3::Z, 0.0);
        let near = leaving_ray(
            &hit_at(Vec3::new(1.0, 0.0, 0.0)),
            &e,
            &along(Vec3::NEG_Z),
            Vec3::NEG_Z,
        );
        let far = leaving_ray(
            &hit_at(Vec3::new(1e4, 0.0, 0.0)),
            &e,
            &along(Vec3::NEG_Z),
            Vec3::NEG_Z,
        );
        assert_eq!(near.leaving.t, ERROR_ULPS * f32::EPSILON);
        assert_eq!(far.leaving.t, ERROR_ULPS * f32::EPSILON * 1e4);
    }

    #[test]
    fn a_tilted_plane_point_is_within_rounding_of_it() {
        let e = plane(Vec3::new(0.3, -0.4, 1.0).normalize(), -2.5);
        let (n, offset) = (e.normal(), e.offset());
        let p = Vec3::new(10.0, 3.0, 0.0);
        let p = p - n * (n.dot(p) + offset) + Vec3::splat(1e-4);
        let r = leaving_ray(&hit_at(p), &e, &along(-n), -n);
        let d = n.as_dvec3().dot(r.origin.as_dvec3()) + f64::from(offset);
        let magnitude = f64::from(r.origin.abs().max_element());
        assert!(d.abs() <= f64::from(f32::EPSILON) * magnitude, "{d}");
    }
}
