//! Specular optics: Snell refraction, mirror reflection, and Fresnel transmittance.
//!
//! The crate's own physics, behind the materials' events; not part of the public API (the
//! `internals` feature reaches it for the crate's benchmarks and figures).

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

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use glam::DVec3;
    use proptest::prelude::*;

    #[test]
    fn snells_law_at_a_known_angle() {
        let d = Vec3::new(0.6, 0.0, -0.8); // 36.87 degrees from the normal
        let Refraction::Transmitted { direction, .. } = refract(d, Vec3::Z, 1.0, 1.33) else {
            panic!("transmitted below the critical angle");
        };
        // n1 sin t1 = n2 sin t2.
        assert!((1.0 * 0.6 - 1.33 * direction.x).abs() < 1e-6);
        // From water into air at 60 degrees: past the critical angle (48.8 degrees).
        let steep = Vec3::new(0.866, 0.0, 0.5);
        assert!(matches!(
            refract(steep, Vec3::Z, 1.33, 1.0),
            Refraction::TotalInternalReflection { .. }
        ));
        // Normal incidence, air to water: 1 - ((1.33 - 1) / (1.33 + 1))^2.
        let t = fresnel_transmittance(1.0, 1.0, 1.0, 1.33);
        assert!((t - (1.0 - (0.33f32 / 2.33).powi(2))).abs() < 1e-6);
    }

    /// A unit vector from two uniforms (uniform on the sphere).
    fn unit(a: f64, b: f64) -> Vec3 {
        let z = 2.0 * a - 1.0;
        let r = (1.0 - z * z).max(0.0).sqrt();
        let phi = std::f64::consts::TAU * b;
        DVec3::new(r * phi.cos(), r * phi.sin(), z)
            .as_vec3()
            .normalize()
    }

    fn sin_between(a: Vec3, n: Vec3) -> f64 {
        a.as_dvec3().cross(n.as_dvec3()).length()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4096))]

        #[test]
        fn snell_holds_and_refraction_is_reversible(
            a in 0.0f64..1.0, b in 0.0f64..1.0, c in 0.0f64..1.0, e in 0.0f64..1.0,
            n1 in 1.0f32..2.5, n2 in 1.0f32..2.5,
        ) {
            let d = unit(a, b);
            let normal = unit(c, e);
            let cos_i = f64::from(d.dot(normal)).abs();
            prop_assume!(cos_i > 1e-3); // not grazing
            let sin_i = sin_between(d, normal);
            let critical = f64::from(n1) * sin_i / f64::from(n2); // sin of the refraction angle
            match refract(d, normal, n1, n2) {
                Refraction::Transmitted { direction: t, cos_incident, cos_transmitted } => {
                    // TIR exactly beyond the critical angle: transmitted only below it.
                    prop_assert!(critical <= 1.0 + 1e-5, "transmitted past the critical angle: {critical}");
                    prop_assert!((t.length() - 1.0).abs() < 1e-5);
                    // Snell: n1 sin t1 = n2 sin t2.
                    let lhs = f64::from(n1) * sin_i;
                    let rhs = f64::from(n2) * sin_between(t, normal);
                    prop_assert!((lhs - rhs).abs() < 1e-5, "{lhs} vs {rhs}");
                    // Coplanar with the incident direction and the normal.
                    let plane = d.as_dvec3().cross(normal.as_dvec3());
                    prop_assert!(t.as_dvec3().dot(plane).abs() < 1e-5);
                    // Goes on through the interface, to the side the ray was heading to.
                    prop_assert!(t.dot(normal).signum() == d.dot(normal).signum());
                    prop_assert!((f64::from(cos_incident) - cos_i).abs() < 1e-5);
                    prop_assert!((0.0..=1.0).contains(&cos_transmitted));
                    // Refracting back with the indices swapped returns the original direction. Near
                    // grazing incidence the way back magnifies rounding by n2 cos(t2) / (n1 cos(t1)),
                    // so the tolerance is f32 rounding times that factor.
                    let magnify = f64::from(n2) * f64::from(cos_transmitted) / (f64::from(n1) * cos_i);
                    match refract(-t, normal, n2, n1) {
                        Refraction::Transmitted { direction: back, .. } => {
                            let err = f64::from((back + d).length());
                            prop_assert!(err < 1e-5 * magnify.max(1.0), "{back} vs {}: {err}, magnify {magnify}", -d);
                        }
                        Refraction::TotalInternalReflection { .. } => {
                            // Only possible right at the critical angle.
                            prop_assert!(critical > 1.0 - 1e-4);
                        }
                    }
                    let t_f = fresnel_transmittance(cos_incident, cos_transmitted, n1, n2);
                    prop_assert!((0.0..=1.0).contains(&t_f));
                }
                Refraction::TotalInternalReflection { reflected } => {
                    prop_assert!(critical >= 1.0 - 1e-5, "TIR below the critical angle: {critical}");
                    prop_assert!((reflected.length() - 1.0).abs() < 1e-5);
                    // Mirror: same angle, back to the side it came from.
                    prop_assert!((reflected.dot(normal) + d.dot(normal)).abs() < 1e-5);
                    prop_assert!((reflected - d).cross(normal).length() < 1e-5);
                }
            }
        }

        #[test]
        fn fresnel_is_symmetric_and_bounded(c in 0.05f64..1.0, n1 in 1.0f32..2.5, n2 in 1.0f32..2.5) {
            // The transmittance is the same both ways through an interface (Stokes relations).
            let d = unit(c * 0.5 + 0.5, 0.25); // pointing up, into +z
            let d = -d; // travelling down
            prop_assume!(d.z < -1e-3);
            if let Refraction::Transmitted { direction, cos_incident, cos_transmitted } = refract(d, Vec3::Z, n1, n2) {
                let forward = fresnel_transmittance(cos_incident, cos_transmitted, n1, n2);
                if let Refraction::Transmitted { cos_incident: ci, cos_transmitted: ct, .. } = refract(-direction, Vec3::Z, n2, n1) {
                    let backward = fresnel_transmittance(ci, ct, n2, n1);
                    prop_assert!((forward - backward).abs() < 1e-4, "{forward} vs {backward}");
                }
            }
        }
    }

    #[test]
    fn fresnel_known_values() {
        // Normal incidence: T = 4 n1 n2 / (n1 + n2)^2.
        assert_abs_diff_eq!(
            fresnel_transmittance(1.0, 1.0, 1.0, 1.5),
            0.96,
            epsilon = 1e-6
        );
        // Brewster's angle for glass (56.31 degrees): Rp = 0, so T = 1 - Rs / 2.
        let theta = 1.5f64.atan();
        let ci = theta.cos() as f32;
        let ct = ((1.0 - (theta.sin() / 1.5).powi(2)).sqrt()) as f32;
        let rs = ((ci - 1.5 * ct) / (ci + 1.5 * ct)).powi(2);
        assert_abs_diff_eq!(
            fresnel_transmittance(ci, ct, 1.0, 1.5),
            1.0 - rs / 2.0,
            epsilon = 1e-6
        );
        // Grazing incidence transmits nothing.
        assert_eq!(fresnel_transmittance(0.0, 0.6, 1.0, 1.33), 0.0);
    }

    #[test]
    fn critical_angle_of_water() {
        // sin(theta_c) = 1 / 1.33: just below transmits, just above is reflected.
        let theta_c = (1.0f64 / 1.33).asin();
        for (delta, tir) in [(-1e-3, false), (1e-3, true)] {
            let th = theta_c + delta;
            let d = Vec3::new(th.sin() as f32, 0.0, th.cos() as f32); // going up, out of the water
            let r = refract(d, Vec3::Z, 1.33, 1.0);
            assert_eq!(
                matches!(r, Refraction::TotalInternalReflection { .. }),
                tir,
                "{delta}"
            );
        }
    }
}
