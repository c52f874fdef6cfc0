//! What an object is made of: a refractive medium, a specular conductor, or a diffuse receiver
//! of caustics.

use std::fmt;
use std::sync::Arc;

use glam::Vec3;
use image::Rgb32FImage;

use super::{Conductor, Dispersion};
use crate::Rgb;
use crate::brdf::{Brdf, Lambertian};
use crate::error::{Result, check_colour, check_ior};

/// The material of an [`Object`](super::Object).
#[derive(Clone, Debug)]
#[non_exhaustive]
pub enum Material {
    /// A specular dielectric (water, glass) that refracts photons.
    Refractive(Refractive),
    /// A diffuse surface that stores the photons landing on it and gets a caustic texture.
    Receiver(Receiver),
    /// A specular conductor (a mirror, a metal) that reflects photons.
    Conductor(Conductor),
    /// A conductor that also receives: of the light meeting it, the part its specular layer
    /// reflects goes on (as a Fresnel reflection, up to
    /// [`TraceOptions::reflections`](crate::trace::TraceOptions::reflections)), and the rest,
    /// `1 - R` per channel, lands on the diffuse surface beneath, which stores it and gets a
    /// caustic texture as a [`Receiver`] does (a tarnished tray, a brass plate).
    ReceivingConductor(Conductor, Receiver),
}

impl Material {
    /// A refractive material with index of refraction `ior` and white transmittance.
    ///
    /// # Errors
    /// [`Error::InvalidIor`](crate::Error::InvalidIor) if `ior` is not finite or not > 0.
    pub fn refractive(ior: f32) -> Result<Self> {
        Refractive::new(ior).map(Self::Refractive)
    }

    /// A white Lambertian receiver with no base texture.
    #[must_use]
    pub fn receiver() -> Self {
        Self::Receiver(Receiver::default())
    }

    /// `true` for a material that stores photons and gets a caustic texture: a receiver, or a
    /// conductor that also receives.
    #[must_use]
    pub fn is_receiver(&self) -> bool {
        self.receiver_part().is_some()
    }

    /// The receiving part of a receiver or of a conductor that also receives.
    ///
    /// ```
    /// use caustics::scene::{Conductor, Material, Receiver};
    /// let brass = Material::ReceivingConductor(Conductor::copper(), Receiver::new());
    /// assert!(brass.receiver_part().is_some() && brass.is_receiver() && brass.is_specular());
    /// assert!(Material::Conductor(Conductor::gold()).receiver_part().is_none());
    /// ```
    #[must_use]
    pub fn receiver_part(&self) -> Option<&Receiver> {
        match self {
            Self::Receiver(r) | Self::ReceivingConductor(_, r) => Some(r),
            _ => None,
        }
    }

    /// `true` for a material that makes caustics (refractive or conductor): the lights aim
    /// their photons at objects of these.
    #[must_use]
    pub fn is_specular(&self) -> bool {
        matches!(
            self,
            Self::Refractive(_) | Self::Conductor(_) | Self::ReceivingConductor(..)
        )
    }
}

/// A refractive medium.
#[derive(Clone, Debug, PartialEq)]
pub struct Refractive {
    ior: f32,
    transmittance: Rgb,
    dispersion: Option<Dispersion>,
    absorption: Rgb,
}

impl Refractive {
    /// A medium with index of refraction `ior` (1.33 for water, 1.5 for glass) relative to the
    /// surrounding air (1.0), and white transmittance.
    ///
    /// # Errors
    /// [`Error::InvalidIor`](crate::Error::InvalidIor) if `ior` is not finite or not > 0.
    pub fn new(ior: f32) -> Result<Self> {
        check_ior(ior)?;
        Ok(Self {
            ior,
            transmittance: Vec3::ONE,
            dispersion: None,
            absorption: Vec3::ZERO,
        })
    }

    /// A dispersive medium: its index varies with wavelength as `dispersion` says (its
    /// [`Refractive::ior`] is the index at the sodium D line, 589.3 nm), so a trace splits white
    /// light into [`TraceOptions::spectral_bands`](crate::trace::TraceOptions::spectral_bands)
    /// bands of the spectrum, each refracted by its own index.
    ///
    /// ```
    /// use caustics::scene::{Dispersion, Refractive};
    /// let glass = Refractive::dispersive(Dispersion::FLINT)?;
    /// assert!((glass.ior() - 1.620).abs() < 1e-3);
    /// assert!(glass.ior_at(Some(450.0)) > glass.ior_at(Some(650.0)));
    /// # Ok::<(), caustics::Error>(())
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidIor`](crate::Error::InvalidIor) if the index is not finite and > 0
    /// over the visible spectrum.
    pub fn dispersive(dispersion: Dispersion) -> Result<Self> {
        dispersion.validate()?;
        let mut medium = Self::new(dispersion.index(589.3))?;
        medium.dispersion = Some(dispersion);
        Ok(medium)
    }

    /// How the index varies with wavelength, if it does.
    #[must_use]
    pub fn dispersion(&self) -> Option<Dispersion> {
        self.dispersion
    }

    /// The index at `wavelength` nm (a band's centre), or [`Refractive::ior`] without a
    /// wavelength or without dispersion.
    #[must_use]
    #[inline]
    pub fn ior_at(&self, wavelength: Option<f32>) -> f32 {
        match (self.dispersion, wavelength) {
            (Some(d), Some(w)) => d.index(w),
            _ => self.ior,
        }
    }

    /// Sets the transmittance colour: the fraction of power, per RGB channel, that passes each
    /// time a photon enters the object (a coloured filter at its surface). A passive medium
    /// passes at most all the light it gets, so each channel lies in `[0, 1]`.
    ///
    /// ```
    /// use caustics::scene::Refractive;
    /// use glam::Vec3;
    /// # fn main() -> caustics::Result<()> {
    /// let amber = Refractive::new(1.5)?.with_transmittance(Vec3::new(1.0, 0.7, 0.3))?;
    /// assert_eq!(amber.transmittance().y, 0.7);
    /// assert!(Refractive::new(1.5)?.with_transmittance(Vec3::new(1.2, 1.0, 1.0)).is_err());
    /// # Ok(()) }
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidColour`](crate::Error::InvalidColour) if a channel is negative or not
    /// finite; [`Error::InvalidOption`](crate::Error::InvalidOption) (named `"transmittance"`)
    /// if one is above 1 (a gain, which no passive medium has).
    pub fn with_transmittance(mut self, transmittance: impl Into<Rgb>) -> Result<Self> {
        let transmittance: Rgb = transmittance.into();
        check_colour("transmittance", transmittance)?;
        if transmittance.max_element() > 1.0 {
            return Err(crate::Error::InvalidOption {
                name: "transmittance",
                value: f64::from(transmittance.max_element()),
                reason: "a passive medium passes at most all the light: each channel must lie in \
                         [0, 1]",
            });
        }
        self.transmittance = transmittance;
        Ok(self)
    }

    /// Sets the absorption coefficient `sigma`, per RGB channel, in 1/scene-unit: a photon
    /// travelling a distance `d` inside the medium keeps `exp(-sigma d)` of its power in each
    /// channel (Beer-Lambert), on every segment it travels inside, up to the receiver it lands on
    /// there (a pool's floor under the water). Zero (the default) absorbs nothing. It adds to
    /// [`with_transmittance`](Self::with_transmittance), which filters at the surface.
    ///
    /// ```
    /// use caustics::scene::Refractive;
    /// use glam::Vec3;
    /// # fn main() -> caustics::Result<()> {
    /// // Water absorbs red most: about 0.45 per metre, green 0.07, blue 0.02.
    /// let water = Refractive::new(1.33)?.with_absorption(Vec3::new(0.45, 0.07, 0.02))?;
    /// assert_eq!(water.absorption().x, 0.45);
    /// assert!(Refractive::new(1.33)?.with_absorption(Vec3::new(-1.0, 0.0, 0.0)).is_err());
    /// # Ok(()) }
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidColour`](crate::Error::InvalidColour) (named `"absorption"`) if a channel
    /// is negative or not finite.
    pub fn with_absorption(mut self, sigma: impl Into<Rgb>) -> Result<Self> {
        let sigma: Rgb = sigma.into();
        check_colour("absorption", sigma)?;
        self.absorption = sigma;
        Ok(self)
    }

    /// The index of refraction.
    #[must_use]
    pub fn ior(&self) -> f32 {
        self.ior
    }

    /// The transmittance colour.
    #[must_use]
    pub fn transmittance(&self) -> Rgb {
        self.transmittance
    }

    /// The absorption coefficient, 1/scene-unit per RGB channel.
    #[must_use]
    pub fn absorption(&self) -> Rgb {
        self.absorption
    }
}

/// A diffuse surface that receives caustics.
#[derive(Clone)]
pub struct Receiver {
    brdf: Arc<dyn Brdf>,
    base_texture: Option<Arc<Rgb32FImage>>,
}

impl Receiver {
    /// A white Lambertian receiver (albedo 1), with no base texture.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets the BRDF that weights photons in the density estimate.
    #[must_use]
    pub fn with_brdf(mut self, brdf: impl Brdf + 'static) -> Self {
        self.brdf = Arc::new(brdf);
        self
    }

    /// Sets a base texture (linear RGB, for example from [`crate::color::decode_srgb`]) over the
    /// same texture mapping as the caustic texture; see
    /// [`CausticTexture::add_to_base`](crate::bake::CausticTexture::add_to_base).
    #[must_use]
    pub fn with_base_texture(mut self, base: Rgb32FImage) -> Self {
        self.base_texture = Some(Arc::new(base));
        self
    }

    /// The BRDF.
    #[must_use]
    pub fn brdf(&self) -> &dyn Brdf {
        &*self.brdf
    }

    /// The base texture, if one was set.
    #[must_use]
    pub fn base_texture(&self) -> Option<&Rgb32FImage> {
        self.base_texture.as_deref()
    }
}

impl Default for Receiver {
    fn default() -> Self {
        Self {
            brdf: Arc::new(Lambertian::default()),
            base_texture: None,
        }
    }
}

impl fmt::Debug for Receiver {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Receiver")
            .field("brdf", &self.brdf)
            .field(
                "base_texture",
                &self.base_texture.as_ref().map(|t| t.dimensions()),
            )
            .finish()
    }
}
