//! The directional light: parallel rays of uniform irradiance, the paper's light.

use glam::{Vec2, Vec3};

use super::EmissionGrid;
use crate::Rgb;
#[cfg(doc)]
use crate::error::Error;
use crate::error::{Result, check_colour};
use crate::scene::Aabb;

/// A directional light: rays along `direction` with `irradiance` (RGB, W/m^2) on a plane
/// perpendicular to the direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DirectionalLight {
    direction: Vec3,
    irradiance: Rgb,
}

impl DirectionalLight {
    /// A light travelling along `direction` (any non-zero length; it is normalised), with
    /// `irradiance` in W/m^2 per RGB channel on a plane perpendicular to it.
    ///
    /// ```
    /// use caustics::scene::DirectionalLight;
    /// use glam::Vec3;
    /// let sun = DirectionalLight::new(Vec3::new(0.0, 0.0, -2.0), Vec3::splat(1000.0)).unwrap();
    /// assert_eq!(sun.direction(), Vec3::NEG_Z);
    /// assert!(DirectionalLight::new(Vec3::ZERO, Vec3::ONE).is_err());
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidLightDirection`] for a zero or non-finite direction,
    /// [`Error::InvalidColour`] for a negative or non-finite irradiance.
    pub fn new(direction: Vec3, irradiance: Rgb) -> Result<Self> {
        let d = super::unit_direction(direction)?;
        check_colour("irradiance", irradiance)?;
        Ok(Self {
            direction: d,
            irradiance,
        })
    }

    /// The unit direction of travel.
    #[must_use]
    pub fn direction(&self) -> Vec3 {
        self.direction
    }

    /// The irradiance on a plane perpendicular to the direction, W/m^2 per RGB channel.
    #[must_use]
    pub fn irradiance(&self) -> Rgb {
        self.irradiance
    }

    /// The basis `(u, v)` of the emission plane, perpendicular to the direction: `u` is the world
    /// axis least aligned with the light, projected on the plane, so that for a light tilted in one
    /// coordinate plane the footprint of an axis-aligned box is exactly its shadow's rectangle.
    fn basis(&self) -> (Vec3, Vec3) {
        let d = self.direction;
        let a = d.abs();
        let axis = if a.x <= a.y && a.x <= a.z {
            Vec3::X
        } else if a.y <= a.z {
            Vec3::Y
        } else {
            Vec3::Z
        };
        let u = (axis - d * axis.dot(d)).normalize();
        (u, d.cross(u))
    }

    /// `target`'s bounds projected on the emission plane, and its nearest depth along the light.
    pub(super) fn footprint(&self, target: Aabb) -> (Vec2, Vec2, f32) {
        let (u, v) = self.basis();
        let mut lo = Vec2::INFINITY;
        let mut hi = Vec2::NEG_INFINITY;
        let mut near = f32::INFINITY;
        if !target.is_empty() {
            for c in target.corners() {
                let p = Vec2::new(c.dot(u), c.dot(v));
                lo = lo.min(p);
                hi = hi.max(p);
                near = near.min(c.dot(self.direction));
            }
        }
        (lo, hi, near)
    }

    /// The grid of rays covering `target`'s bounds as projected on a plane perpendicular to the
    /// light, with origins on such a plane before everything in `scene`.
    ///
    /// The grid has `nu x nv <= photons` cells, as square as the footprint allows; each ray carries
    /// `irradiance x cell area`.
    #[must_use]
    pub(crate) fn emission_grid(
        &self,
        target: Aabb,
        scene: Aabb,
        photons: usize,
    ) -> Option<EmissionGrid> {
        let (lo, hi, _) = self.footprint(target);
        let size = hi - lo;
        let area = size.x * size.y;
        if photons == 0 || !(area > 0.0) || !area.is_finite() {
            return None;
        }
        let (_, _, near) = self.footprint(scene.union(target));
        let depth = scene.union(target).size().length().max(1e-3);
        let cell = (area / photons as f32).sqrt();
        let nu = ((size.x / cell).round() as usize).clamp(1, photons);
        let nv = (photons / nu).max(1);
        let (u, v) = self.basis();
        let du = size.x / nu as f32;
        let dv = size.y / nv as f32;
        Some(EmissionGrid::parallel(
            (
                u * lo.x + v * lo.y + self.direction * (near - 0.01 * depth),
                u * du,
                v * dv,
            ),
            (nu, nv),
            self.direction,
            self.irradiance * (du * dv),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_covers_target_with_conserved_power() {
        let l = DirectionalLight::new(Vec3::new(0.3, 0.0, -1.0), Vec3::splat(2.0)).unwrap();
        let target = Aabb::from_points([Vec3::new(-1.0, -1.0, 1.0), Vec3::new(1.0, 1.0, 1.0)]);
        let g = l.emission_grid(target, target, 10_000).unwrap();
        assert!(g.len() <= 10_000 && g.len() > 9_000);
        // Total power = irradiance x projected area of the target's box.
        let projected = 4.0 * l.direction().z.abs();
        let total = g.photon_power().unwrap().x * g.len() as f32;
        assert!((total - 2.0 * projected).abs() < 1e-3 * total, "{total}");
        // Every ray passes through the target's plane inside its square.
        for i in [0, 77, g.len() - 1] {
            let (o, d) = g.ray(i, Some(3));
            let t = (1.0 - o.z) / d.z;
            let p = o + d * t;
            assert!(p.x.abs() <= 1.0 + 1e-4 && p.y.abs() <= 1.0 + 1e-4, "{p}");
        }
    }

    #[test]
    fn edge_on_target_emits_nothing() {
        let l = DirectionalLight::new(Vec3::NEG_X, Vec3::ONE).unwrap();
        let flat = Aabb::from_points([Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0)]);
        assert!(l.emission_grid(flat, flat, 100).is_none());
    }
}
