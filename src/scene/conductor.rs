//! Mirrors and metals: specular conductors, reflecting by the conductor Fresnel equations per
//! RGB channel.

use crate::Rgb;
use crate::error::{Result, check_colour};
use glam::Vec3;

/// A specular conductor (a mirror, a polished metal) of complex index of refraction
/// `eta + i k` per RGB channel, relative to air: a photon meeting it is reflected about its
/// normal with its power scaled by the conductor's Fresnel reflectance per channel (the rest is
/// absorbed). Both sides of its elements reflect.
///
/// The presets are the optical constants of the pure metals at 650, 550 and 450 nm (red, green,
/// blue).
///
/// ```
/// use caustics::scene::{Conductor, Material};
/// let gold = Conductor::gold();
/// // At normal incidence gold reflects red far more than blue.
/// let r = gold.reflectance(1.0);
/// assert!(r.x > 0.9 && r.z < 0.45);
/// let mirror = Material::Conductor(Conductor::perfect());
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conductor {
    eta: Rgb,
    k: Rgb,
    perfect: bool,
}

impl Conductor {
    /// A conductor of complex index `eta + i k` per RGB channel.
    ///
    /// # Errors
    /// [`Error::InvalidColour`](crate::Error::InvalidColour) if a channel of `eta` or `k` is
    /// negative or not finite, or a channel of `eta` is 0 with `k` 0 (no medium).
    pub fn new(eta: impl Into<Rgb>, k: impl Into<Rgb>) -> Result<Self> {
        let eta: Rgb = eta.into();
        let k: Rgb = k.into();
        check_colour("conductor eta", eta)?;
        check_colour("conductor k", k)?;
        if (eta + k).min_element() <= 0.0 {
            return Err(crate::Error::InvalidColour {
                what: "conductor eta + k",
                value: (eta + k).to_array(),
            });
        }
        Ok(Self {
            eta,
            k,
            perfect: false,
        })
    }

    /// An ideal mirror: every photon reflected with all its power.
    #[must_use]
    pub fn perfect() -> Self {
        Self {
            eta: Vec3::ONE,
            k: Vec3::ZERO,
            perfect: true,
        }
    }

    /// Silver.
    #[must_use]
    pub fn silver() -> Self {
        Self::preset([0.162_62, 0.145_12, 0.135_50], [4.0728, 3.1900, 2.1997])
    }

    /// Gold.
    #[must_use]
    pub fn gold() -> Self {
        Self::preset([0.182_99, 0.421_08, 1.3734], [3.4242, 2.3459, 1.7704])
    }

    /// Copper.
    #[must_use]
    pub fn copper() -> Self {
        Self::preset([0.271_05, 0.676_93, 1.3164], [3.6092, 2.6248, 2.2921])
    }

    /// Aluminium.
    #[must_use]
    pub fn aluminium() -> Self {
        Self::preset([1.5196, 0.965_65, 0.531_24], [7.6635, 6.4581, 5.0699])
    }

    fn preset(eta: [f32; 3], k: [f32; 3]) -> Self {
        Self {
            eta: Vec3::from_array(eta),
            k: Vec3::from_array(k),
            perfect: false,
        }
    }

    /// The real part of the index, per channel.
    #[must_use]
    pub fn eta(&self) -> Rgb {
        self.eta
    }

    /// The extinction coefficient (the imaginary part of the index), per channel.
    #[must_use]
    pub fn k(&self) -> Rgb {
        self.k
    }

    /// The fraction of power reflected per channel for unpolarised light meeting the conductor
    /// from air at an angle of cosine `cos_incident`, by the exact conductor Fresnel equations
    /// (pbrt's `FrConductor`); one for [`Conductor::perfect`]. At normal incidence a channel
    /// reflects `((eta - 1)² + k²) / ((eta + 1)² + k²)`; with `k = 0` that is the dielectric
    /// reflectance `1 - T`.
    #[must_use]
    pub fn reflectance(&self, cos_incident: f32) -> Rgb {
        self.reflectance_from(cos_incident, 1.0)
    }

    /// [`Conductor::reflectance`] from a medium of index `outside` (a mirror under water).
    #[must_use]
    pub fn reflectance_from(&self, cos_incident: f32, outside: f32) -> Rgb {
        if self.perfect {
            return Vec3::ONE;
        }
        let eta = self.eta / outside;
        let k = self.k / outside;
        Vec3::new(
            conductor_reflectance(cos_incident, eta.x, k.x),
            conductor_reflectance(cos_incident, eta.y, k.y),
            conductor_reflectance(cos_incident, eta.z, k.z),
        )
    }
}

/// The exact Fresnel reflectance of unpolarised light at a smooth conductor of relative
/// complex index `eta + i k`, at an angle of incidence of cosine `cos_i` (pbrt's `FrConductor`):
///
/// ```text
/// a² + b² = sqrt((eta² - k² - sin²)² + 4 eta² k²)
/// a       = sqrt((a² + b² + eta² - k² - sin²) / 2)
/// Rs      = (a² + b² + cos² - 2 a cos) / (a² + b² + cos² + 2 a cos)
/// Rp      = Rs (cos² (a² + b²) + sin⁴ - 2 a cos sin²) / (cos² (a² + b²) + sin⁴ + 2 a cos sin²)
/// R       = (Rs + Rp) / 2
/// ```
///
/// At normal incidence `R = ((eta - 1)² + k²) / ((eta + 1)² + k²)`; with `k = 0` it is the
/// dielectric reflectance `1 - T`.
#[must_use]
fn conductor_reflectance(cos_i: f32, eta: f32, k: f32) -> f32 {
    // In f64: the terms cancel at grazing incidence.
    let c = f64::from(cos_i.clamp(0.0, 1.0));
    let (eta, k) = (f64::from(eta), f64::from(k));
    let c2 = c * c;
    let s2 = 1.0 - c2;
    let t0 = eta * eta - k * k - s2;
    let a2b2 = (t0 * t0 + 4.0 * eta * eta * k * k).sqrt();
    let a = (0.5 * (a2b2 + t0)).max(0.0).sqrt();
    let t1 = a2b2 + c2;
    let t2 = 2.0 * a * c;
    let rs = (t1 - t2) / (t1 + t2);
    let t3 = c2 * a2b2 + s2 * s2;
    let t4 = t2 * s2;
    let rp = rs * (t3 - t4) / (t3 + t4);
    let r = 0.5 * (rs + rp);
    if r.is_finite() {
        r.clamp(0.0, 1.0) as f32
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reflectance_at_normal_and_grazing_incidence() {
        let (eta, k) = (0.42108, 2.3459); // gold, green
        let normal = ((eta - 1.0f32).powi(2) + k * k) / ((eta + 1.0f32).powi(2) + k * k);
        assert!((conductor_reflectance(1.0, eta, k) - normal).abs() < 1e-6);
        assert!((conductor_reflectance(0.0, eta, k) - 1.0).abs() < 1e-6); // grazing
        assert_eq!(
            Conductor::gold().reflectance(1.0).y,
            conductor_reflectance(1.0, eta, k)
        );
    }
}
