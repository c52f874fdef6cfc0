//! Serde for the lights and materials (the `serde` feature).
//!
//! Each type is written as a plain record of its settings (vectors and colours as arrays of
//! three numbers) and read back through its own constructors, so what is read is validated as
//! what is built: a negative irradiance or an index of refraction of 0 in a file is a serde
//! error naming it, never an invalid light or material. A receiver's BRDF is written when it is
//! one the crate ships; another BRDF, or a base texture, cannot be written, and saying so is a
//! serde error, not a silent loss.

use std::any::Any;
use std::fmt::Display;

use glam::Vec3;
use serde::de::Error as _;
use serde::ser::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::{
    Conductor, DirectionalLight, Dispersion, Light, Material, PointLight, Receiver, Refractive,
    SpotLight,
};
use crate::brdf::{Irradiance, Lambertian, PaperCosine};

/// A type written as its record `Def`: `Def::write` may refuse what cannot be written, and
/// `Def::read` builds the value through its constructors.
macro_rules! through {
    ($ty:ty, $def:ty, $name:literal) => {
        impl Serialize for $ty {
            fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                <$def>::write(self)
                    .map_err(|e| S::Error::custom(format_args!("{}: {e}", $name)))?
                    .serialize(serializer)
            }
        }

        impl<'de> Deserialize<'de> for $ty {
            fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                <$def>::deserialize(deserializer)?
                    .read()
                    .map_err(|e| D::Error::custom(format_args!("invalid {}: {e}", $name)))
            }
        }
    };
}

fn arr(v: Vec3) -> [f32; 3] {
    v.to_array()
}

fn white() -> [f32; 3] {
    [1.0; 3]
}

/// What reading or writing a record found wrong: the crate's own validation error, or a
/// record that names no valid value.
enum Problem {
    Invalid(crate::Error),
    Message(String),
}

impl Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Invalid(e) => e.fmt(f),
            Self::Message(m) => f.write_str(m),
        }
    }
}

impl From<crate::Error> for Problem {
    fn from(e: crate::Error) -> Self {
        Self::Invalid(e)
    }
}

type Read<T> = Result<T, Problem>;

#[derive(Serialize, Deserialize)]
#[serde(rename = "DirectionalLight", deny_unknown_fields)]
struct DirectionalDef {
    direction: [f32; 3],
    irradiance: [f32; 3],
    #[serde(default)]
    angular_diameter: f32,
    #[serde(default = "disc_directions")]
    disc_directions: u32,
}

fn disc_directions() -> u32 {
    DirectionalLight::DISC_DIRECTIONS
}

impl DirectionalDef {
    fn write(l: &DirectionalLight) -> Read<Self> {
        Ok(Self {
            direction: arr(l.direction()),
            irradiance: arr(l.irradiance()),
            angular_diameter: l.angular_diameter(),
            disc_directions: l.disc_directions(),
        })
    }

    fn read(self) -> Read<DirectionalLight> {
        let direction = Vec3::from_array(self.direction);
        Ok(DirectionalLight::new(direction, self.irradiance)?
            .with_angular_diameter(self.angular_diameter)?
            .with_disc_directions(self.disc_directions)?
            .keeping_unit_direction(direction))
    }
}

through!(DirectionalLight, DirectionalDef, "DirectionalLight");

#[derive(Serialize, Deserialize)]
#[serde(rename = "PointLight", deny_unknown_fields)]
struct PointDef {
    position: [f32; 3],
    intensity: [f32; 3],
}

impl PointDef {
    fn write(l: &PointLight) -> Read<Self> {
        Ok(Self {
            position: arr(l.position()),
            intensity: arr(l.intensity()),
        })
    }

    fn read(self) -> Read<PointLight> {
        Ok(PointLight::new(self.position, self.intensity)?)
    }
}

through!(PointLight, PointDef, "PointLight");

#[derive(Serialize, Deserialize)]
#[serde(rename = "SpotLight", deny_unknown_fields)]
struct SpotDef {
    position: [f32; 3],
    direction: [f32; 3],
    intensity: [f32; 3],
    inner_angle: f32,
    outer_angle: f32,
}

impl SpotDef {
    fn write(l: &SpotLight) -> Read<Self> {
        let (inner_angle, outer_angle) = l.angles();
        Ok(Self {
            position: arr(l.position()),
            direction: arr(l.direction()),
            intensity: arr(l.intensity()),
            inner_angle,
            outer_angle,
        })
    }

    fn read(self) -> Read<SpotLight> {
        let direction = Vec3::from_array(self.direction);
        let spot = SpotLight::new(
            self.position,
            direction,
            self.intensity,
            self.inner_angle,
            self.outer_angle,
        )?;
        Ok(spot.keeping_unit_direction(direction))
    }
}

through!(SpotLight, SpotDef, "SpotLight");

#[derive(Serialize, Deserialize)]
#[serde(rename = "Light")]
enum LightDef {
    Directional(DirectionalLight),
    Point(PointLight),
    Spot(SpotLight),
}

impl LightDef {
    fn write(l: &Light) -> Read<Self> {
        Ok(match *l {
            Light::Directional(l) => Self::Directional(l),
            Light::Point(l) => Self::Point(l),
            Light::Spot(l) => Self::Spot(l),
        })
    }

    fn read(self) -> Read<Light> {
        Ok(match self {
            Self::Directional(l) => l.into(),
            Self::Point(l) => l.into(),
            Self::Spot(l) => l.into(),
        })
    }
}

through!(Light, LightDef, "Light");

#[derive(Serialize, Deserialize)]
#[serde(rename = "Dispersion")]
enum DispersionDef {
    Cauchy { a: f32, b: f32 },
    Sellmeier { b: [f32; 3], c: [f32; 3] },
}

impl DispersionDef {
    fn write(d: &Dispersion) -> Read<Self> {
        Ok(match *d {
            Dispersion::Cauchy { a, b } => Self::Cauchy { a, b },
            Dispersion::Sellmeier { b, c } => Self::Sellmeier { b, c },
        })
    }

    fn read(self) -> Read<Dispersion> {
        let d = match self {
            Self::Cauchy { a, b } => Dispersion::Cauchy { a, b },
            Self::Sellmeier { b, c } => Dispersion::Sellmeier { b, c },
        };
        d.validate()?;
        Ok(d)
    }
}

through!(Dispersion, DispersionDef, "Dispersion");

/// A medium: its index, or (for a dispersive one) its dispersion, whose index at the sodium D
/// line is its index, so the two are never both written.
#[derive(Serialize, Deserialize)]
#[serde(rename = "Refractive", deny_unknown_fields)]
struct RefractiveDef {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    ior: Option<f32>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    dispersion: Option<Dispersion>,
    #[serde(default = "white")]
    transmittance: [f32; 3],
    #[serde(default)]
    absorption: [f32; 3],
}

impl RefractiveDef {
    fn write(r: &Refractive) -> Read<Self> {
        let dispersion = r.dispersion();
        Ok(Self {
            ior: dispersion.is_none().then_some(r.ior()),
            dispersion,
            transmittance: arr(r.transmittance()),
            absorption: arr(r.absorption()),
        })
    }

    fn read(self) -> Read<Refractive> {
        let medium = match (self.ior, self.dispersion) {
            (Some(ior), None) => Refractive::new(ior)?,
            (None, Some(d)) => Refractive::dispersive(d)?,
            (None, None) => {
                return Err(Problem::Message(
                    "a refractive medium needs `ior` or `dispersion`".into(),
                ));
            }
            (Some(_), Some(_)) => {
                return Err(Problem::Message(
                    "give `ior` or `dispersion`, not both: a dispersive medium's index is its \
                     dispersion's at 589.3 nm"
                        .into(),
                ));
            }
        };
        Ok(medium
            .with_transmittance(self.transmittance)?
            .with_absorption(self.absorption)?)
    }
}

through!(Refractive, RefractiveDef, "Refractive");

#[derive(Serialize, Deserialize)]
#[serde(rename = "Conductor")]
enum ConductorDef {
    /// [`Conductor::perfect`]: every photon reflected with all its power.
    Perfect,
    /// A complex index `eta + i k` per RGB channel.
    Complex { eta: [f32; 3], k: [f32; 3] },
}

impl ConductorDef {
    fn write(c: &Conductor) -> Read<Self> {
        Ok(if *c == Conductor::perfect() {
            Self::Perfect
        } else {
            Self::Complex {
                eta: arr(c.eta()),
                k: arr(c.k()),
            }
        })
    }

    fn read(self) -> Read<Conductor> {
        Ok(match self {
            Self::Perfect => Conductor::perfect(),
            Self::Complex { eta, k } => Conductor::new(eta, k)?,
        })
    }
}

through!(Conductor, ConductorDef, "Conductor");

/// The BRDFs the crate ships, the ones a receiver can be written with.
#[derive(Serialize, Deserialize)]
#[serde(rename = "Brdf")]
enum BrdfDef {
    Lambertian { albedo: [f32; 3] },
    PaperCosine,
    Irradiance,
}

impl Default for BrdfDef {
    fn default() -> Self {
        Self::Lambertian { albedo: white() }
    }
}

#[derive(Serialize, Deserialize)]
#[serde(rename = "Receiver", deny_unknown_fields)]
struct ReceiverDef {
    #[serde(default)]
    brdf: BrdfDef,
}

impl ReceiverDef {
    fn write(r: &Receiver) -> Read<Self> {
        if let Some(base) = r.base_texture() {
            let (w, h) = base.dimensions();
            return Err(Problem::Message(format!(
                "its base texture ({w} x {h} texels) is an image, not a setting, and is not \
                 serialized: write the receiver without it and set it again after reading"
            )));
        }
        let brdf: &dyn Any = r.brdf();
        let brdf = if let Some(l) = brdf.downcast_ref::<Lambertian>() {
            BrdfDef::Lambertian {
                albedo: arr(l.albedo),
            }
        } else if brdf.is::<PaperCosine>() {
            BrdfDef::PaperCosine
        } else if brdf.is::<Irradiance>() {
            BrdfDef::Irradiance
        } else {
            return Err(Problem::Message(format!(
                "its BRDF {:?} is not one the crate ships (Lambertian, PaperCosine, Irradiance), \
                 so it cannot be serialized",
                r.brdf()
            )));
        };
        Ok(Self { brdf })
    }

    fn read(self) -> Read<Receiver> {
        let receiver = Receiver::new();
        Ok(match self.brdf {
            BrdfDef::Lambertian { albedo } => {
                let albedo = Vec3::from_array(albedo);
                crate::error::check_colour("albedo", albedo)?;
                receiver.with_brdf(Lambertian::new(albedo))
            }
            BrdfDef::PaperCosine => receiver.with_brdf(PaperCosine),
            BrdfDef::Irradiance => receiver.with_brdf(Irradiance),
        })
    }
}

through!(Receiver, ReceiverDef, "Receiver");

#[derive(Serialize, Deserialize)]
#[serde(rename = "Material")]
enum MaterialDef {
    Refractive(Refractive),
    Receiver(Receiver),
    Conductor(Conductor),
    ReceivingConductor(Conductor, Receiver),
}

impl MaterialDef {
    fn write(m: &Material) -> Read<Self> {
        Ok(match m {
            Material::Refractive(r) => Self::Refractive(r.clone()),
            Material::Receiver(r) => Self::Receiver(r.clone()),
            Material::Conductor(c) => Self::Conductor(*c),
            Material::ReceivingConductor(c, r) => Self::ReceivingConductor(*c, r.clone()),
        })
    }

    fn read(self) -> Read<Material> {
        Ok(match self {
            Self::Refractive(r) => Material::Refractive(r),
            Self::Receiver(r) => Material::Receiver(r),
            Self::Conductor(c) => Material::Conductor(c),
            Self::ReceivingConductor(c, r) => Material::ReceivingConductor(c, r),
        })
    }
}

through!(Material, MaterialDef, "Material");
