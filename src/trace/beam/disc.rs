//! A sun's disc as one grid of beams: each ray's landing point moved by the disc's directions
//! about its centre, so that the bake spreads each beam over the disc's image instead of the
//! trace following a grid per direction.
//!
//! A disc of uniform radiance is the parallel light of every direction within its half-angle
//! `a` of its centre `d`, each with the same irradiance. Light of direction `d'` through the
//! same point of the first element it meets takes the same elements (where the disc is small
//! against the elements) and lands moved by a smooth function of `d' - d`; to first order that
//! is linear, `rho (cos phi s_u + sin phi s_v)` for the direction at `sin theta = rho sin a`,
//! angle `phi` about `d`. The two axes are found by carrying the ray from its first hit along
//! its path's planes (as the path loop redirects it: Snell, Fresnel's branch, the media) with
//! the disc's rim direction along each axis of the emission plane, less where the ray itself
//! landed: behind flat interfaces the tangential part of each refracted direction is linear
//! in the incident one's (Snell), so on a flat receiver the image is exact but for the
//! second-order change of the rays' normal parts.

use glam::Vec3;

use super::tracer::Tracer;
use crate::scene::ObjectId;
use crate::trace::Hit;
use crate::trace::query::Accelerator;

impl<I: Accelerator> Tracer<'_, I> {
    /// The image of the grid's sun disc ([`EmissionGrid::disc`](crate::trace::emission::EmissionGrid::disc))
    /// about `landed`, the landing point of a ray whose specular hits are `path`, on the plane
    /// of the receiver's `element`: the two axes [`Beam::spread`](super::Beam::spread)
    /// averages.
    /// Zero for a grid of one direction, a path of no specular hit, and where a rim
    /// direction's carry meets a plane edge-on or lands at no finite point.
    pub(super) fn disc_spread(
        &self,
        path: &[Hit],
        (object, element): (ObjectId, u32),
        landed: Vec3,
    ) -> [Vec3; 2] {
        let half = self.grid.disc();
        let none = [Vec3::ZERO; 2];
        let (Some(d), Some(first)) = (self.grid.parallel_direction(), path.first()) else {
            return none;
        };
        if half <= 0.0 {
            return none;
        }
        let (_, u, v) = self.grid.frame();
        let (sin, cos) = half.sin_cos();
        let land = |axis: Vec3| {
            let direction = (d * cos + axis * sin).normalize();
            // From one unit before the first hit, so that its plane is met there.
            let start = (first.position - direction, direction);
            self.land_along(start, path, object, element)
        };
        let mut spread = none;
        for (out, axis) in spread.iter_mut().zip([u.normalize(), v.normalize()]) {
            let Some(rim) = land(axis) else {
                return none;
            };
            *out = rim - landed;
            if !out.is_finite() {
                return none;
            }
        }
        spread
    }
}
