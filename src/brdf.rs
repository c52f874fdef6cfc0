//! The [`Brdf`] trait that weights each photon in the density estimate, and the BRDFs we ship.
//!
//! A leaf module: `scene` (a receiver's material) and `bake` (the estimate) both name it,
//! and it depends on neither.
//!
//! A receiver's BRDF decides what its texels hold: [`Lambertian`] (white by default) the
//! radiance it reflects, `albedo * E / pi`; [`Irradiance`] the irradiance `E` itself, for a
//! renderer that applies its own BRDF; [`PaperCosine`] the paper's weighting. Two halves of a
//! floor under the same water, one of each of the first two:
//!
//! ```
//! use caustics::bake::{bake_textures, BakeOptions, Estimator};
//! use caustics::brdf::{Irradiance, Lambertian};
//! use caustics::photon_map::PhotonMap;
//! use caustics::scene::{surfaces, DirectionalLight, Material, Receiver, Scene};
//! use caustics::trace::{trace_beams, BeamOptions, TraceOptions};
//! # fn main() -> caustics::Result<()> {
//! let mut scene = Scene::new();
//! scene.add_object(surfaces::rectangle((-1.0, -1.0), (1.0, 1.0), 1.0, Material::refractive(1.33)?)?);
//! let radiance = Material::Receiver(Receiver::new().with_brdf(Lambertian::default()));
//! let irradiance = Material::Receiver(Receiver::new().with_brdf(Irradiance));
//! let left = scene.add_object(surfaces::rectangle((-1.0, -1.0), (0.0, 1.0), 0.0, radiance)?);
//! let right = scene.add_object(surfaces::rectangle((0.0, -1.0), (1.0, 1.0), 0.0, irradiance)?);
//! scene.add_light(DirectionalLight::new([0.0, 0.0, -1.0], [1000.0; 3])?);
//!
//! let map = PhotonMap::build_beams(trace_beams(&scene, &TraceOptions::default(), &BeamOptions::default().cells(1024))?)?;
//! let options = BakeOptions::default().resolution(4, 4).estimator(Estimator::Beams);
//! let baked = bake_textures(&scene, &map, &[(left, options), (right, options)])?;
//! // The water's Fresnel transmittance at normal incidence, of the sun's 1000 W/m^2.
//! let e = (1.0 - ((1.33f32 - 1.0) / (1.33 + 1.0)).powi(2)) * 1000.0;
//! let (l, e_baked) = (baked[0].texel(1, 1).x, baked[1].texel(1, 1).x);
//! assert!((e_baked - e).abs() < 1e-3 * e, "{e_baked} W/m^2");
//! assert!((l - e / std::f32::consts::PI).abs() < 1e-3 * l, "{l} W/(m^2 sr)");
//! # Ok(()) }
//! ```

use glam::Vec3;

use crate::Rgb;

/// A bidirectional reflectance distribution function, as the density estimate uses it.
///
/// The caustic texture is view independent, so the estimate asks for the light reflected
/// towards no particular direction: `f(incident, normal)` is the factor, per RGB channel, that
/// turns a photon's power into the texel's value. For a physical diffuse BRDF the texel value is
/// then the reflected radiance in W/(m^2 sr), in the light's units.
///
/// Implementations must return finite, non-negative values for unit `incident` and `normal`.
/// A BRDF is `Any` (every `'static` type is) so that the crate can tell its own BRDFs from
/// others, for example to serialize a receiver's (`serde` feature).
///
/// ```
/// use caustics::brdf::{Brdf, Lambertian};
/// use glam::Vec3;
/// let f = Lambertian::new(Vec3::ONE).eval(Vec3::NEG_Z, Vec3::Z);
/// assert!((f.x - 1.0 / std::f32::consts::PI).abs() < 1e-7);
/// ```
pub trait Brdf: Send + Sync + std::fmt::Debug + std::any::Any {
    /// The BRDF value for a photon arriving along `incident` (its direction of travel, unit
    /// length) at a surface with unit `normal` (on the side the photon arrives from).
    fn eval(&self, incident: Vec3, normal: Vec3) -> Rgb;

    /// The value, if it is the same for every direction (a diffuse BRDF): the bake then sums the
    /// photons' powers once and applies it, instead of evaluating it per photon. Default `None`.
    /// An implementation returning `Some(f)` must return `f` from every [`Brdf::eval`].
    fn constant(&self) -> Option<Rgb> {
        None
    }
}

/// The physical diffuse BRDF, `albedo / pi`: the texel holds reflected radiance `albedo * E / pi`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lambertian {
    /// Fraction of the incident power reflected, per RGB channel, in `[0, 1]`.
    pub albedo: Rgb,
}

impl Lambertian {
    /// A Lambertian surface with the given `albedo`.
    #[must_use]
    pub fn new(albedo: impl Into<Rgb>) -> Self {
        let albedo: Rgb = albedo.into();
        Self { albedo }
    }
}

impl Default for Lambertian {
    /// A white surface, albedo 1: the texel is `E / pi`.
    fn default() -> Self {
        Self { albedo: Vec3::ONE }
    }
}

impl Brdf for Lambertian {
    #[inline]
    fn eval(&self, _incident: Vec3, _normal: Vec3) -> Rgb {
        self.albedo * std::f32::consts::FRAC_1_PI
    }

    fn constant(&self) -> Option<Rgb> {
        Some(self.albedo * std::f32::consts::FRAC_1_PI)
    }
}

/// The paper's weighting, `f = cos(photon direction, normal)`, for reproducing its figures.
///
/// Not physical: the photon density already carries the cosine of the incidence angle (an
/// oblique beam spreads its photons over a larger area), so this weights it a second time.
/// See `docs/PHYSICS.md`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PaperCosine;

impl Brdf for PaperCosine {
    #[inline]
    fn eval(&self, incident: Vec3, normal: Vec3) -> Rgb {
        Vec3::splat((-incident.dot(normal)).max(0.0))
    }
}

/// Not a BRDF but a unit weight, `f = 1`: the texture then holds irradiance `E` in W/m^2
/// (the power per area landing on the surface) instead of radiance. Useful to check energy
/// or to feed a renderer that applies its own BRDF.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Irradiance;

impl Brdf for Irradiance {
    #[inline]
    fn eval(&self, _incident: Vec3, _normal: Vec3) -> Rgb {
        Vec3::ONE
    }

    fn constant(&self) -> Option<Rgb> {
        Some(Vec3::ONE)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_cosine_is_the_cosine_of_incidence() {
        let d = Vec3::new(0.0, 0.6, -0.8);
        assert!((PaperCosine.eval(d, Vec3::Z).x - 0.8).abs() < 1e-6);
        // A photon from behind gets no weight.
        assert_eq!(PaperCosine.eval(-d, Vec3::Z), Vec3::ZERO);
    }

    #[test]
    fn lambertian_scales_with_albedo() {
        let f = Lambertian::new(Vec3::new(0.5, 0.25, 0.0)).eval(Vec3::NEG_Z, Vec3::Z);
        assert!((f - Vec3::new(0.5, 0.25, 0.0) / std::f32::consts::PI).length() < 1e-7);
    }
}
