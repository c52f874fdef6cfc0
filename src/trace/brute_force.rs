//! The paper's method, every ray against every element: the reference the faster structures are
//! checked against.

use glam::Vec3;

use super::intersect::{Kernel, Ray};
use super::packed::{Closest, test_element};
use super::query::{Accelerator, Query};
use crate::scene::{Aabb, PLANARITY_TOLERANCE};

/// The paper's method: every ray tested against every element (after a cheap test against each
/// object's bounding box), by the objects' own element tests. The reference the faster
/// [`Bvh`](super::Bvh) and [`TwoLevel`](super::TwoLevel) are checked against.
#[derive(Clone, Copy, Debug, Default)]
pub struct BruteForce;

impl Accelerator for BruteForce {
    fn offer<K: Kernel>(&self, query: &Query<'_>, best: &mut Closest<'_>) {
        let ray = query.ray;
        for (oi, object) in query.scene.objects().iter().enumerate() {
            // The box grown so it holds every hit point the element tests can return: points of
            // the elements' planes (whose corners may lie off them by the planarity tolerance),
            // and the rounding of the ray-plane parameter among coordinates this large.
            let b = object.bounds();
            let scale = b.min.abs().max(b.max.abs()).max_element();
            let pad = 4.0 * PLANARITY_TOLERANCE * b.size().length()
                + 32.0 * f32::EPSILON * (ray.origin.abs().max_element() + scale);
            let grown = Aabb {
                min: b.min - Vec3::splat(pad),
                max: b.max + Vec3::splat(pad),
            };
            if grown
                .ray_interval(ray.origin, query.inv, ray.t_min, best.t_max())
                .is_none()
            {
                continue;
            }
            for ei in 0..object.elements().len() {
                let id = (oi as u32, ei as u32);
                if query.skip == Some(id) {
                    continue;
                }
                let r = Ray {
                    t_max: best.t_max(),
                    ..*ray
                };
                if let Some(t) = test_element::<K>(&r, &query.space, object, ei) {
                    best.offer(t, id);
                }
            }
        }
    }
}
