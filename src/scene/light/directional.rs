//! The directional light: parallel rays of uniform irradiance, the paper's light.

use glam::{Vec2, Vec3};

use crate::Rgb;
#[cfg(doc)]
use crate::error::Error;
use crate::error::{Result, check_colour, check_option};
use crate::sampling::GOLDEN_ANGLE;
use crate::scene::Aabb;

/// A directional light: rays along `direction` with `irradiance` (RGB, W/m^2) on a plane
/// perpendicular to the direction.
///
/// By default its rays are parallel (the paper's light, an angular diameter of 0). The sun seen
/// from the earth is a disc about 0.53 degrees across
/// ([`DirectionalLight::SUN_ANGULAR_DIAMETER`]): with
/// [`DirectionalLight::with_angular_diameter`] the light is that disc of uniform radiance, so
/// caustics soften with their distance from the surface that focuses them, with no noise.
/// Photons send it as [`DirectionalLight::disc_directions`] grids of parallel rays over
/// directions spread evenly across it; beams ([`trace_beams`](crate::trace::trace_beams)) trace
/// its centre once and spread each beam over the disc's image where it lands
/// ([`Beam::spread`](crate::trace::Beam::spread)), at the cost of a parallel light's trace.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DirectionalLight {
    direction: Vec3,
    irradiance: Rgb,
    angular_diameter: f32,
    disc_directions: u32,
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
    pub fn new(direction: impl Into<Vec3>, irradiance: impl Into<Rgb>) -> Result<Self> {
        let direction: Vec3 = direction.into();
        let irradiance: Rgb = irradiance.into();
        let d = super::unit_direction(direction)?;
        check_colour("irradiance", irradiance)?;
        Ok(Self {
            direction: d,
            irradiance,
            angular_diameter: 0.0,
            disc_directions: Self::DISC_DIRECTIONS,
        })
    }

    /// The light with `direction` as its unit direction where that is already of unit length
    /// to `f32` rounding (a light read back as it was written), not normalised a second time:
    /// so a light written and read back keeps its bits. `direction` was validated by the
    /// constructor.
    #[cfg(feature = "serde")]
    pub(crate) fn keeping_unit_direction(mut self, direction: Vec3) -> Self {
        if (direction.length_squared() - 1.0).abs() <= 4.0 * f32::EPSILON {
            self.direction = direction;
        }
        self
    }

    /// The sun's mean angular diameter seen from the earth, in radians (0.53 degrees).
    pub const SUN_ANGULAR_DIAMETER: f32 = 0.53 * std::f32::consts::PI / 180.0;

    /// The default number of directions a disc is sent over.
    pub const DISC_DIRECTIONS: u32 = 128;

    /// The most directions a disc is sent over: 4,096, a ramp far finer than a blurred edge
    /// shows. Each direction is a grid of its own, and [`trace_beams`](crate::trace::trace_beams)
    /// starts beams from every element the light meets in each, so its work grows with the
    /// directions times the elements; this bound keeps it within
    /// [`TraceOptions::MAX_BEAM_RAYS`](crate::trace::TraceOptions::MAX_BEAM_RAYS) for scenes of
    /// a few hundred elements at the default cell counts.
    pub const MAX_DISC_DIRECTIONS: u32 = 4096;

    /// The light as a disc of uniform radiance `diameter` radians across (0, the default, for
    /// parallel rays), its irradiance unchanged: a caustic's edge is blurred over its distance
    /// from the focusing surface times the disc's diameter as refracted there.
    ///
    /// ```
    /// use caustics::scene::DirectionalLight;
    /// use glam::Vec3;
    /// let sun = DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(1000.0))?
    ///     .with_angular_diameter(DirectionalLight::SUN_ANGULAR_DIAMETER)?;
    /// assert_eq!(sun.angular_diameter(), DirectionalLight::SUN_ANGULAR_DIAMETER);
    /// # Ok::<(), caustics::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidOption`] unless `0 <= diameter < pi / 2`.
    pub fn with_angular_diameter(mut self, diameter: f32) -> Result<Self> {
        check_option(
            (0.0..std::f32::consts::FRAC_PI_2).contains(&diameter),
            "angular_diameter",
            f64::from(diameter),
            "it must be finite, >= 0 and < pi/2 (radians)",
        )?;
        self.angular_diameter = diameter;
        Ok(self)
    }

    /// Sets how many directions a disc ([`DirectionalLight::with_angular_diameter`]) is sent
    /// over by photons ([`DirectionalLight::DISC_DIRECTIONS`] by default): each is a grid of
    /// parallel rays with its share of the photons, so a blurred edge is a ramp of that many
    /// steps. Beams do not trace the disc per direction: see [`DirectionalLight`].
    ///
    /// ```
    /// use caustics::scene::DirectionalLight;
    /// use glam::Vec3;
    /// let sun = DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(1000.0))?;
    /// assert!(sun.with_disc_directions(DirectionalLight::MAX_DISC_DIRECTIONS).is_ok());
    /// assert!(sun.with_disc_directions(DirectionalLight::MAX_DISC_DIRECTIONS + 1).is_err());
    /// # Ok::<(), caustics::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidOption`] for 0 or more than [`DirectionalLight::MAX_DISC_DIRECTIONS`].
    pub fn with_disc_directions(mut self, directions: u32) -> Result<Self> {
        check_option(
            directions != 0,
            "disc_directions",
            0.0,
            "a disc needs at least 1 direction",
        )?;
        check_option(
            directions <= Self::MAX_DISC_DIRECTIONS,
            "disc_directions",
            f64::from(directions),
            "at most DirectionalLight::MAX_DISC_DIRECTIONS (4096) directions",
        )?;
        self.disc_directions = directions;
        Ok(self)
    }

    /// The angular diameter of the light's disc, radians (0 for parallel rays).
    #[must_use]
    pub fn angular_diameter(&self) -> f32 {
        self.angular_diameter
    }

    /// The number of directions a disc is sent over.
    #[must_use]
    pub fn disc_directions(&self) -> u32 {
        self.disc_directions
    }

    /// The parallel lights a disc is sent as, at most `photons` of them: directions spread
    /// evenly (in solid angle) over the cap of the disc's half-angle, on a sunflower spiral,
    /// each with the same irradiance across itself (uniform radiance), together the light's on
    /// the plane across its axis. The light itself for parallel rays.
    pub(crate) fn directions(&self, photons: usize) -> Vec<Self> {
        let n = (self.disc_directions as usize).min(photons.max(1));
        if self.angular_diameter == 0.0 {
            return vec![*self];
        }
        let (u, v) = self.basis();
        let cos_rim = (0.5 * self.angular_diameter).cos();
        let cosines: Vec<f32> = (0..n)
            .map(|k| 1.0 - (k as f32 + 0.5) / n as f32 * (1.0 - cos_rim))
            .collect();
        // A disc of uniform radiance: every direction (each an equal solid angle) the same
        // irradiance across itself, together `E0` on the plane across the axis.
        let across: f32 = cosines.iter().sum();
        cosines
            .iter()
            .enumerate()
            .map(|(k, &cos)| {
                let sin = (1.0 - cos * cos).max(0.0).sqrt();
                let phi = k as f32 * GOLDEN_ANGLE;
                let d = self.direction * cos + (u * phi.cos() + v * phi.sin()) * sin;
                Self {
                    direction: d.normalize(),
                    irradiance: self.irradiance / across,
                    angular_diameter: 0.0,
                    disc_directions: 1,
                }
            })
            .collect()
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
    pub(crate) fn basis(&self) -> (Vec3, Vec3) {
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
    pub(crate) fn footprint(&self, target: Aabb) -> (Vec2, Vec2, f32) {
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::Error;

    #[test]
    fn disc_directions_are_bounded() {
        let sun = DirectionalLight::new(Vec3::NEG_Z, Vec3::ONE).unwrap();
        for many in [DirectionalLight::MAX_DISC_DIRECTIONS + 1, 100_000, u32::MAX] {
            let got = sun.with_disc_directions(many);
            assert!(
                matches!(got, Err(Error::InvalidOption { name: "disc_directions", value, .. }) if value == f64::from(many)),
                "{many}: {got:?}"
            );
        }
        let most = sun
            .with_disc_directions(DirectionalLight::MAX_DISC_DIRECTIONS)
            .unwrap();
        assert_eq!(
            most.disc_directions(),
            DirectionalLight::MAX_DISC_DIRECTIONS
        );
    }
}
