//! The first hit of a ray of a beam started from an element
//! ([`BeamStart::Elements`](super::BeamStart)): the element it is aimed at, unless another is
//! hit in front of it.

use super::intersect::{Hit, Ray};
use crate::scene::Scene;

/// How much nearer than the seed element's plane (a fraction of the ray's distance to it)
/// another element must be hit for it to shadow the seed: elements sharing the seed's edges are
/// crossed at the same distance, within rounding.
const SHADOWING: f32 = 1e-5;

/// The first hit of a ray aimed at element `seed` ([`FirstRay::seed`](super::path::FirstRay)), given the closest hit
/// the structures `found`: the seed where nothing is hit in front of its plane, `None` where
/// another element shadows it (or the ray runs along the seed's plane).
#[inline]
pub(crate) fn seeded(
    scene: &Scene,
    ray: &Ray,
    (object, element): (crate::scene::ObjectId, u32),
    found: Option<Hit>,
) -> Option<Hit> {
    if let Some(hit) = found
        && hit.object == object
        && hit.element == element
    {
        return Some(hit);
    }
    let hit = plane_hit(scene, ray, (object, element))?;
    if found.is_some_and(|found| found.t < hit.t * (1.0 - SHADOWING)) {
        return None;
    }
    Some(hit)
}

/// Where `ray` crosses the plane of element `(object, element)` in front of its start, as a
/// hit of that element; `None` where it runs along the plane or crosses it behind.
#[inline]
pub(crate) fn plane_hit(
    scene: &Scene,
    ray: &Ray,
    (object, element): (crate::scene::ObjectId, u32),
) -> Option<Hit> {
    let e = &scene.objects()[object.index()].elements()[element as usize];
    let (t, position) = e.plane_crossing(ray.origin, ray.direction)?;
    (t > 0.0).then_some(Hit {
        t,
        position,
        object,
        element,
    })
}
