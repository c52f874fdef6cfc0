//! Baking: density estimation of the photon map into one texture per receiver.
//!
//! Last stage of `scene -> trace -> photon_map -> bake`.
//!
//! A receiver's texture comes from its [`SurfaceMapping`](crate::scene::SurfaceMapping): the
//! paper's one texture over the object's extents by default, or the mesh's own UV lightmap
//! ([`UvMapping`](crate::scene::UvMapping)). [`bake_texture`] bakes one receiver,
//! [`bake_textures`] several from one photon map, and a [`Baker`] keeps what does not change
//! between frames of moving water.
//!
//! ```
//! use caustics::bake::{bake_texture, BakeOptions, Estimator};
//! use caustics::photon_map::PhotonMap;
//! use caustics::scene::{surfaces, DirectionalLight, Material, Scene};
//! use caustics::trace::{trace_beams, BeamOptions, TraceOptions};
//! use glam::{Vec2, Vec3};
//! # fn main() -> caustics::Result<()> {
//! let mut scene = Scene::new();
//! let (lo, hi) = (Vec2::splat(-1.0), Vec2::splat(1.0));
//! scene.add_object(surfaces::rectangle(lo, hi, 1.0, Material::refractive(1.33)?)?);
//! let floor = scene.add_object(surfaces::rectangle(lo * 0.5, hi * 0.5, 0.0, Material::receiver())?);
//! scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(1000.0))?);
//! // Beams: the flux of each cell of the light spread exactly over its footprint, no noise.
//! let map = PhotonMap::build_beams(trace_beams(&scene, &TraceOptions::default(), &BeamOptions::default().cells(4096))?)?;
//! let texture = bake_texture(&scene, floor, &map, &BakeOptions::default().resolution(16, 16).estimator(Estimator::Beams))?;
//! // A white Lambertian floor shows the radiance E / pi of the transmitted irradiance.
//! let t = 1.0 - ((1.33f32 - 1.0) / (1.33 + 1.0)).powi(2);
//! assert!((texture.texel(8, 8).x - t * 1000.0 / std::f32::consts::PI).abs() < 0.5);
//! # Ok(()) }
//! ```

mod baker;
mod border;
mod coverage;
mod deposit;
mod disc;
mod energy;
mod estimate;
mod gather;
mod gutter;
mod options;
mod scatter;
#[cfg(feature = "serde")]
mod serial;
mod several;
mod split;
mod texture;

pub use baker::{Baker, bake_texture};
pub use coverage::{TexelCoverage, texel_coverage};
pub use options::{BakeOptions, Estimator};
pub use several::{bake_textures, bake_textures_with_progress};
pub use texture::{CausticTexture, ToneMap, tone_map};
