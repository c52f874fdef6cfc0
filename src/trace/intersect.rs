//! Ray-element intersection, the paper's two steps: a ray-plane test whose parameter must fall in
//! the ray's valid range, then the dominant-axis crossing-count point-in-polygon test.

use glam::Vec3;

use crate::scene::{Object, ObjectId, Scene, point_in_polygon, project};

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
}

impl Ray {
    /// A ray valid for every `t > 0`.
    #[must_use]
    pub fn new(origin: Vec3, direction: Vec3) -> Self {
        Self {
            origin,
            direction,
            t_min: 0.0,
            t_max: f32::INFINITY,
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

/// Finds the nearest hit of a ray in a scene.
pub trait Intersector: Send + Sync {
    /// The nearest hit of `ray` among all elements, ignoring element `skip` (the one the ray
    /// leaves), or `None`.
    fn closest_hit(&self, scene: &Scene, ray: &Ray, skip: Option<(ObjectId, u32)>) -> Option<Hit>;
}

/// The paper's method: every ray tested against every element (after a cheap test against each
/// object's bounding box). The reference the faster [`Bvh`](super::Bvh) is checked against.
#[derive(Clone, Copy, Debug, Default)]
pub struct BruteForce;

impl Intersector for BruteForce {
    fn closest_hit(&self, scene: &Scene, ray: &Ray, skip: Option<(ObjectId, u32)>) -> Option<Hit> {
        let inv = ray.direction.recip();
        let mut best: Option<(f32, ObjectId, u32)> = None;
        for (oi, object) in scene.objects().iter().enumerate() {
            let id = ObjectId(oi as u32);
            let t_max = best.map_or(ray.t_max, |b| b.0);
            if object
                .bounds()
                .ray_interval(ray.origin, inv, ray.t_min, t_max)
                .is_none()
            {
                continue;
            }
            for ei in 0..object.elements().len() {
                if skip == Some((id, ei as u32)) {
                    continue;
                }
                let r = Ray {
                    t_max: best.map_or(ray.t_max, |b| b.0),
                    ..*ray
                };
                if let Some(t) = intersect_element(&r, object, ei) {
                    best = Some((t, id, ei as u32));
                }
            }
        }
        best.map(|(t, object, element)| Hit {
            t,
            position: ray.at(t),
            object,
            element,
        })
    }
}
