//! Specular optics: Snell refraction, mirror reflection, and Fresnel transmittance.

use glam::Vec3;

/// What happens to a ray at an interface between two dielectrics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Refraction {
    /// The ray passes into the second medium along this unit direction.
    Transmitted {
        /// Unit direction in the second medium.
        direction: Vec3,
        /// Cosine of the angle of incidence (in `[0, 1]`).
        cos_incident: f32,
        /// Cosine of the angle of refraction (in `[0, 1]`).
        cos_transmitted: f32,
    },
    /// Beyond the critical angle: no light is transmitted, and the ray is reflected along this
    /// unit direction.
    TotalInternalReflection {
        /// Unit mirror direction.
        reflected: Vec3,
    },
}

/// The mirror reflection of unit `direction` about the plane of unit `normal` (either side).
#[inline]
#[must_use]
pub fn reflect(direction: impl Into<Vec3>, normal: impl Into<Vec3>) -> Vec3 {
    let direction: Vec3 = direction.into();
    let normal: Vec3 = normal.into();
    (direction - 2.0 * direction.dot(normal) * normal).normalize()
}

/// Refracts unit `direction` through an interface of unit `normal` (either orientation: it is
/// turned to face the incoming ray), from a medium of index `n1` into one of index `n2`, by Snell's
/// law `n1 sin(t1) = n2 sin(t2)`.
///
/// Never returns a zero or NaN direction: past the critical angle it says
/// [`Refraction::TotalInternalReflection`] and gives the mirror direction (unlike
/// `glam::Vec3::refract`, which returns zero there).
///
/// ```
/// use caustics::trace::{refract, Refraction};
/// use glam::Vec3;
/// let d = Vec3::new(0.6, 0.0, -0.8); // 36.87 degrees from the normal
/// match refract(d, Vec3::Z, 1.0, 1.33) {
///     Refraction::Transmitted { direction, .. } => {
///         let sin_t = direction.x; // n1 sin t1 = n2 sin t2
///         assert!((1.0 * 0.6 - 1.33 * sin_t).abs() < 1e-6);
///     }
///     Refraction::TotalInternalReflection { .. } => unreachable!(),
/// }
/// // From water into air at 60 degrees: past the critical angle (48.8 degrees).
/// let steep = Vec3::new(0.866, 0.0, 0.5);
/// assert!(matches!(refract(steep, Vec3::Z, 1.33, 1.0), Refraction::TotalInternalReflection { .. }));
/// ```
#[inline]
#[must_use]
pub fn refract(
    direction: impl Into<Vec3>,
    normal: impl Into<Vec3>,
    n1: f32,
    n2: f32,
) -> Refraction {
    let direction: Vec3 = direction.into();
    let normal: Vec3 = normal.into();
    // Normal facing the incoming ray: cos_i >= 0.
    let n = if direction.dot(normal) > 0.0 {
        -normal
    } else {
        normal
    };
    let cos_i = (-direction.dot(n)).clamp(0.0, 1.0);
    let eta = n1 / n2;
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
    if sin2_t >= 1.0 {
        return Refraction::TotalInternalReflection {
            reflected: reflect(direction, n),
        };
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let t = eta * direction + (eta * cos_i - cos_t) * n;
    Refraction::Transmitted {
        direction: t.normalize(),
        cos_incident: cos_i,
        cos_transmitted: cos_t,
    }
}

/// The exact Fresnel transmittance (fraction of power transmitted) of unpolarised light at a
/// smooth dielectric interface, from the cosines of the angles of incidence and refraction:
/// `T = 1 - (Rs + Rp) / 2`, with
/// `Rs = ((n1 cos_i - n2 cos_t) / (n1 cos_i + n2 cos_t))^2` and
/// `Rp = ((n2 cos_i - n1 cos_t) / (n2 cos_i + n1 cos_t))^2`.
///
/// This is the fraction of *power* (flux) carried on by a photon; no `(n2/n1)^2` radiance factor
/// applies to photons.
///
/// ```
/// use caustics::trace::fresnel_transmittance;
/// // Normal incidence, air to water: 1 - ((1.33 - 1) / (1.33 + 1))^2.
/// let t = fresnel_transmittance(1.0, 1.0, 1.0, 1.33);
/// assert!((t - (1.0 - (0.33f32 / 2.33).powi(2))).abs() < 1e-6);
/// ```
#[inline]
#[must_use]
pub fn fresnel_transmittance(cos_i: f32, cos_t: f32, n1: f32, n2: f32) -> f32 {
    let rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    let rp = (n2 * cos_i - n1 * cos_t) / (n2 * cos_i + n1 * cos_t);
    let r = 0.5 * (rs * rs + rp * rp);
    if r.is_finite() {
        (1.0 - r).clamp(0.0, 1.0)
    } else {
        0.0
    }
}
