//! The files' materials mapped to the crate's: glTF's metallic-roughness with its transmission,
//! index and volume extensions, and MTL's illumination models.

use glam::Vec3;

use crate::Rgb;
use crate::brdf::Lambertian;
use crate::error::{Result, check_colour};
#[cfg(feature = "gltf")]
use crate::scene::Conductor;
use crate::scene::{Material, Receiver, Refractive};

/// The roughest glTF metal (metallic 1) still loaded as a specular
/// [`Conductor`](crate::scene::Conductor) that throws caustics; a rougher one is a receiver.
pub const MIRROR_ROUGHNESS: f32 = 0.1;

/// The index of refraction of glass, where a file marks a medium without one (glTF's default
/// for `KHR_materials_ior`).
const DEFAULT_IOR: f32 = 1.5;

/// What a glTF material says, as plain numbers.
#[cfg(feature = "gltf")]
pub(super) struct Pbr {
    pub base_colour: Rgb,
    pub metallic: f32,
    pub roughness: f32,
    /// `KHR_materials_transmission`'s factor, if present.
    pub transmission: Option<f32>,
    /// `KHR_materials_ior`, if present.
    pub ior: Option<f32>,
    /// `KHR_materials_volume`'s attenuation colour and distance, if present.
    pub attenuation: Option<(Rgb, f32)>,
}

#[cfg(feature = "gltf")]
impl Pbr {
    /// The crate's material for it (see the table of [`crate::scene::load`]).
    pub fn material(&self) -> Result<Material> {
        if let Some(t) = self.transmission.filter(|&t| t > 0.0) {
            let mut medium = Refractive::new(self.ior.unwrap_or(DEFAULT_IOR))?
                .with_transmittance(self.base_colour * t.min(1.0))?;
            if let Some((colour, distance)) = self.attenuation {
                medium = medium.with_absorption(absorption(colour, distance))?;
            }
            Ok(Material::Refractive(medium))
        } else if self.metallic >= 1.0 && self.roughness <= MIRROR_ROUGHNESS {
            Ok(Material::Conductor(conductor_of(self.base_colour)?))
        } else {
            lambertian(self.base_colour)
        }
    }
}

/// Beer-Lambert's `sigma` from glTF's volume: light keeps `colour` over `distance`, so
/// `sigma = -ln(colour) / distance` per channel (no absorption for an infinite distance, glTF's
/// default; a channel of 0 absorbs as much as an `f32` channel of `1e-30` would).
#[cfg(feature = "gltf")]
fn absorption(colour: Rgb, distance: f32) -> Rgb {
    if distance.is_finite() && distance > 0.0 {
        let kept = colour.clamp(Vec3::splat(1e-30), Vec3::ONE);
        Vec3::new(-kept.x.ln(), -kept.y.ln(), -kept.z.ln()) / distance
    } else {
        Vec3::ZERO
    }
}

/// A metal reflecting `colour` (glTF's base colour of a metal: its reflectance at normal
/// incidence) as a complex index per channel, by Gulbrandsen's fit ("Artist friendly metallic
/// Fresnel", JCGT 2014) with the edge tint equal to the colour: `n` and `k` whose Fresnel
/// reflectance at normal incidence is `colour`.
#[cfg(feature = "gltf")]
fn conductor_of(colour: Rgb) -> Result<Conductor> {
    let channel = |r: f32| {
        let r = r.clamp(0.0, 0.999);
        let g = r;
        let sr = r.sqrt();
        let n = g * (1.0 - r) / (1.0 + r) + (1.0 - g) * (1.0 + sr) / (1.0 - sr);
        let k2 = (r * (n + 1.0).powi(2) - (n - 1.0).powi(2)) / (1.0 - r);
        (n, k2.max(0.0).sqrt())
    };
    let [r, g, b] = [channel(colour.x), channel(colour.y), channel(colour.z)];
    Conductor::new(Vec3::new(r.0, g.0, b.0), Vec3::new(r.1, g.1, b.1))
}

/// What an MTL material says, as plain numbers.
#[cfg(feature = "obj")]
pub(super) struct Mtl {
    /// `Kd`.
    pub diffuse: Option<Rgb>,
    /// `Ni`.
    pub ior: Option<f32>,
    /// `illum`.
    pub illum: Option<u8>,
    /// `d` (dissolve: 1 opaque).
    pub dissolve: Option<f32>,
    /// `Tf`.
    pub transmission_filter: Option<Rgb>,
}

#[cfg(feature = "obj")]
impl Mtl {
    /// The crate's material for it: refractive for `illum` 4, 6 or 7 (glass, refraction) or
    /// `d` < 1, else a Lambertian receiver of albedo `Kd`.
    pub fn material(&self) -> Result<Material> {
        let transparent =
            matches!(self.illum, Some(4 | 6 | 7)) || self.dissolve.is_some_and(|d| d < 1.0);
        if transparent {
            let medium = Refractive::new(self.ior.unwrap_or(DEFAULT_IOR))?
                .with_transmittance(self.transmission_filter.unwrap_or(Vec3::ONE))?;
            Ok(Material::Refractive(medium))
        } else {
            lambertian(self.diffuse.unwrap_or(Vec3::ONE))
        }
    }
}

/// A Lambertian receiver of `albedo`, validated as colours are.
fn lambertian(albedo: Rgb) -> Result<Material> {
    check_colour("albedo", albedo)?;
    Ok(Material::Receiver(
        Receiver::new().with_brdf(Lambertian::new(albedo)),
    ))
}
