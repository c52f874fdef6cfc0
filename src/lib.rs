//! # caustics
//!
//! Caustics baked into textures, by photon mapping: photons from a light are refracted by specular
//! polygonal objects (water, glass), stored in balanced kd-trees, and turned by density
//! estimation into one texture per receiving surface. Caustics depend only on the light and the
//! objects, not on the camera, so a texture is baked once and any z-buffer renderer (a game
//! engine, a rasterizer, a GPU pipeline) simply applies it, from any viewpoint.
//!
//! The method is that of *Fast Rendering of Caustics using Photon Mapping and Texture Maps*
//! (Brooks, 2002), checked against physics: values come out in the light's units.
//!
//! ## From a glTF file to lightmaps
//!
//! A renderer's usual job, the caustics of a scene's glass, water and mirrors baked into the
//! lightmaps of its other surfaces, takes five steps; with the features `gltf` (glTF 2.0 files;
//! `obj` reads OBJ files the same way) and `exr` (OpenEXR output), that is
//! `caustics = { version = "0.1", features = ["gltf", "exr"] }`:
//!
//! 1. **Load**: [`scene::load::load`][load] reads a `.gltf`, `.glb` or `.obj` file into named
//!    meshes in the crate's Z-up world (from glTF's Y-up), each with its material mapped (glass,
//!    mirrors and metals, receivers) and the receivers' texture coordinates taken as their
//!    lightmaps; [`add_to_scene`][add_to_scene] puts them in a [`Scene`](scene::Scene) (see
//!    [`scene::load`][load_module] for what a file may say).
//! 2. **Light**: add the lights in the crate's units: a
//!    [`DirectionalLight`](scene::DirectionalLight) in W/m^2, a
//!    [`PointLight`](scene::PointLight) or [`SpotLight`](scene::SpotLight) in W/sr.
//! 3. **Trace once**: [`trace_photons`](trace::trace_photons) and
//!    [`PhotonMap::build`](photon_map::PhotonMap::build), or
//!    [`trace_beams`](trace::trace_beams) and
//!    [`PhotonMap::build_beams`](photon_map::PhotonMap::build_beams).
//! 4. **Bake every receiver**: [`bake_textures`](bake::bake_textures) bakes them all from the
//!    one map, each at its own resolution; a [`Baker`](bake::Baker) keeps one receiver's setup
//!    to bake it again as the water moves.
//! 5. **Save**: [`CausticTexture::save_exr`][save_exr] (feature `exr`) or
//!    [`save_hdr`](bake::CausticTexture::save_hdr) keep the linear values,
//!    [`save_png`](bake::CausticTexture::save_png) tone-maps them to 8-bit sRGB.
//!
//! ```
//! # #[cfg(feature = "gltf")]
//! # fn main() -> caustics::Result<()> {
//! use caustics::bake::{bake_textures, BakeOptions};
//! use caustics::photon_map::PhotonMap;
//! use caustics::scene::load::{self, LoadOptions};
//! use caustics::scene::{DirectionalLight, Scene};
//! use caustics::trace::{trace_photons, TraceOptions};
//!
//! // A floor 4 m square with lightmap UVs, a glass box half a metre above it, a gold mirror.
//! let path = std::path::Path::new("scene.glb");
//! # let path = &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(path);
//! let mut scene = Scene::new();
//! let objects = load::add_to_scene(&mut scene, load::load(path, &LoadOptions::default())?);
//! scene.add_light(DirectionalLight::new([0.0, 0.0, -1.0], [1000.0; 3])?); // the sun, overhead
//!
//! let map = PhotonMap::build(trace_photons(&scene, &TraceOptions::default().photons(20_000))?.photons)?;
//! let mut receivers = Vec::new();
//! for (name, id) in &objects {
//!     if scene.object(*id)?.material().is_receiver() {
//!         receivers.push((*id, BakeOptions::default().resolution(64, 64)));
//!         assert_eq!(name, "Floor");
//!     }
//! }
//! let lightmaps = bake_textures(&scene, &map, &receivers)?;
//! # let dir = std::env::temp_dir().join(format!("caustics-front-{}", std::process::id()));
//! # std::fs::create_dir_all(&dir).unwrap();
//! lightmaps[0].save_hdr(dir.join("Floor.hdr"))?; // or save_exr, with the `exr` feature
//! # std::fs::remove_dir_all(&dir).unwrap();
//!
//! // Light only where it came through the glass. Under the box (its centre at u = 0.75,
//! // v = 0.5), the white floor's E / pi of the sun's light that the box's top and bottom
//! // transmit, about 0.92 of it at normal incidence (the mean of 8 x 8 texels, within the
//! // estimate's noise); none in a far corner.
//! let texels = (44..52).flat_map(|i| (28..36).map(move |j| (i, j)));
//! let under = texels.map(|(i, j)| lightmaps[0].texel(i, j).y).sum::<f32>() / 64.0;
//! let through = 0.92 * 1000.0 / std::f32::consts::PI;
//! assert!((under / through - 1.0).abs() < 0.15, "{under} against {through}");
//! assert_eq!(lightmaps[0].texel(2, 2).y, 0.0);
//! # Ok(()) }
//! # #[cfg(not(feature = "gltf"))]
//! # fn main() {}
//! ```
//!
//! From the repository, `cargo run --release --features gltf,exr --example gltf -- scene.glb`
//! does the same with a file of one's own, writing each receiver's lightmap as EXR.
//!
//! ## What the texture holds
//!
//! A [`CausticTexture`](bake::CausticTexture) holds caustic light only: the light that reached
//! the receiver through or off the specular objects (refracted by water and glass, reflected by
//! mirrors and metals, and the Fresnel reflections off water and glass, one per path by
//! default: [`TraceOptions::reflections`](trace::TraceOptions::reflections)). Light that reaches
//! a receiver straight from a light is not in it (the lights aim their photons at the specular
//! objects, and one that lands on a receiver first is counted in
//! [`direct_power`](trace::TraceStats::direct_power), not stored), and neither are shadows: the
//! texture adds light, it never darkens.
//!
//! A texel is the radiance the receiver reflects, `f * E` per RGB channel, with `E` the caustic
//! irradiance there and `f` the receiver's [`Brdf`](brdf::Brdf): W/(m^2 sr) for lights in W/m^2
//! and W/sr and lengths in metres, and in general the lights' own units, since everything is
//! linear (give a sun as the engine's 100,000 lux and the texels come in the engine's matching
//! luminance). For the default white [`Lambertian`](brdf::Lambertian) (albedo 1), a texel is
//! `E / pi`: what a white diffuse surface shows under that light, and `pi` times the texel is
//! the irradiance.
//!
//! To light a surface in an engine:
//!
//! - **Add** the texture to the direct lighting the engine computes from its own lights, with
//!   the glass and water casting full shadows there: the light they let through is the
//!   texture's.
//! - **Multiply** it by the surface's albedo (its albedo texture), as the engine's diffuse term
//!   does, when the receiver was baked white. The loaders bake receivers white by default;
//!   `LoadOptions::keep_albedo` bakes the file's colour in, and the texel must then not be
//!   multiplied again. [`CausticTexture::light_base`](bake::CausticTexture::light_base) is this
//!   product, with an ambient term.
//! - An engine whose lightmaps hold irradiance rather than the radiance of a white surface
//!   takes `pi` times the texel, or bakes its receivers with the
//!   [`Irradiance`](brdf::Irradiance) weight, whose texels are `E`.
//!
//! ## The pipeline
//!
//! Data flows one way, one module per stage:
//!
//! 1. [`scene`]: a [`Scene`](scene::Scene) of objects made of polygonal
//!    [`Element`](scene::Element)s, each object [refractive](scene::Material::Refractive) or a
//!    [receiver](scene::Material::Receiver), and lights: a
//!    [`DirectionalLight`](scene::DirectionalLight) (irradiance in W/m^2, parallel or the sun's
//!    disc), a [`PointLight`](scene::PointLight) or a [`SpotLight`](scene::SpotLight) (intensity
//!    in W/sr).
//! 2. [`trace`]: [`trace_photons`](trace::trace_photons) shoots a grid of rays, intersects them with
//!    the paper's ray-plane and crossing-count tests, refracts them by Snell's law with Fresnel
//!    transmittance, and returns the [`Photon`](trace::Photon)s that land on receivers.
//! 3. [`photon_map`]: [`PhotonMap::build`](photon_map::PhotonMap::build) puts them in balanced
//!    kd-trees for nearest-neighbour queries.
//! 4. [`bake`]: [`bake_texture`](bake::bake_texture) estimates, for each texel, the light reflected
//!    by the receiver's [`Brdf`](brdf::Brdf), into a [`CausticTexture`](bake::CausticTexture) of
//!    linear float RGB, saved as PNG or Radiance HDR.
//!
//! ## Example
//!
//! A flat pool of water (index 1.33) over a floor, lit straight down by 1000 W/m^2. The floor
//! receives the light the water transmits: the Fresnel transmittance at normal incidence,
//! `1 - ((1.33 - 1) / (1.33 + 1))^2 = 0.98`, so with a white Lambertian floor each texel is the
//! radiance `0.98 * 1000 / pi = 311.9 W/(m^2 sr)`.
//!
//! ```
//! use caustics::bake::{bake_texture, BakeOptions};
//! use caustics::photon_map::PhotonMap;
//! use caustics::scene::{surfaces, DirectionalLight, Material, Scene};
//! use caustics::trace::{trace_photons, TraceOptions};
//! use glam::{Vec2, Vec3};
//!
//! # fn main() -> caustics::Result<()> {
//! let mut scene = Scene::new();
//! let (lo, hi) = (Vec2::splat(-1.0), Vec2::splat(1.0));
//! scene.add_object(surfaces::rectangle(lo, hi, 1.0, Material::refractive(1.33)?)?);
//! let floor = scene.add_object(surfaces::rectangle(lo, hi, 0.0, Material::receiver())?);
//! scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(1000.0))?);
//!
//! let photons = trace_photons(&scene, &TraceOptions::default().photons(200_000))?.photons;
//! let map = PhotonMap::build(photons)?;
//! let options = BakeOptions::default().resolution(32, 32).neighbours(64);
//! let texture = bake_texture(&scene, floor, &map, &options)?;
//!
//! let centre = texture.texel(16, 16).x;
//! assert!((centre - 311.9).abs() < 0.03 * 311.9, "{centre}");
//! # Ok(()) }
//! ```
//!
//! `docs/PHYSICS.md` derives this and the oblique case; `docs/ARCHITECTURE.md` says which file owns
//! what.
//!
//! ## Engine math types
//!
//! The API returns glam 0.34's `Vec2` and `Vec3` (and [`Rgb`], a `Vec3`), but every function and
//! constructor that takes one takes anything that converts into it (`impl Into<Vec3>`, and for
//! lists any iterator of such): glam's own vectors, arrays `[f32; 3]`, tuples, and with the
//! `mint` feature [`mint`](https://docs.rs/mint)'s `Vector2` and `Vector3`. A game engine's
//! glam is often another version than the crate's (its `Vec3` is then another type, and the
//! compiler says "expected `glam::Vec3`, found a different `glam::Vec3`"); every glam converts
//! to and from mint, so its vectors pass straight in through `mint::Vector3::from(v)`, and
//! results come back through `mint::Vector3::from(v).into()`. Traits the user implements
//! ([`SurfaceMapping`](scene::SurfaceMapping), [`Brdf`](brdf::Brdf)) and public fields keep
//! glam's types.
//!
//! ```
//! use caustics::scene::{surfaces, DirectionalLight, Material, Object};
//! # fn main() -> caustics::Result<()> {
//! // Arrays and tuples, no glam needed:
//! let sun = DirectionalLight::new([0.0, 0.0, -1.0], [1000.0; 3])?;
//! let floor = surfaces::rectangle((-1.0, -1.0), (1.0, 1.0), 0.0, Material::receiver())?;
//! let quad = Object::new(
//!     [[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [1.0, 1.0, 1.0], [0.0, 1.0, 1.0]],
//!     [[0u32, 1, 2, 3]],
//!     Material::refractive(1.33)?,
//! )?;
//! assert_eq!(sun.direction(), glam::Vec3::NEG_Z);
//! # let _ = (floor, quad);
//! # #[cfg(feature = "mint")]
//! # {
//! // With the `mint` feature, mint's vectors (an engine's glam through `mint::Vector3::from`):
//! use caustics::mint;
//! let down = mint::Vector3 { x: 0.0, y: 0.0, z: -1.0 };
//! let same = DirectionalLight::new(down, mint::Vector3::from([1000.0; 3]))?;
//! assert_eq!(same, sun);
//! let lo = mint::Vector2 { x: -1.0, y: -1.0 };
//! let floor = surfaces::rectangle(lo, mint::Vector2 { x: 1.0, y: 1.0 }, 0.0, Material::receiver())?;
//! let centre: mint::Vector3<f32> = floor.bounds().center().into();
//! assert_eq!((centre.x, centre.y), (0.0, 0.0));
//! # }
//! # Ok(()) }
//! ```
//!
//! ## Cargo features
//!
//! - `mint`: mint's vectors wherever the API takes a `Vec2` or `Vec3` (above); re-exports
//!   [`mint`](https://docs.rs/mint) as `caustics::mint`.
//! - `serde`: `Serialize` and `Deserialize` for the options
//!   ([`TraceOptions`](trace::TraceOptions), [`BakeOptions`](bake::BakeOptions) and the enums
//!   they hold), the lights ([`Light`](scene::Light) and each kind) and the materials
//!   ([`Material`](scene::Material), [`Refractive`](scene::Refractive),
//!   [`Conductor`](scene::Conductor), [`Dispersion`](scene::Dispersion),
//!   [`Receiver`](scene::Receiver)). Each is written as a record of its settings and read back
//!   through its constructors, so a value read is validated as one built: a negative
//!   irradiance or an index of refraction of 0 in a file is a serde error naming it. What is
//!   not a setting is not written, and trying is a serde error rather than a silent loss: a
//!   receiver's base texture, a BRDF the crate does not ship, a
//!   [`Progress`](progress::Progress) attached to trace options.
//! - `obj`, `gltf`: the scene files of [`scene::load`][load_module], OBJ with its MTL and glTF
//!   2.0 (`.gltf` with its buffers, `.glb`).
//! - `exr`: [`CausticTexture::save_exr`][save_exr], linear float OpenEXR output.
//! - `internals`: the crate's accelerators and rays for its own benchmarks and figures; not
//!   public API.
//!
// The links to what a feature adds: into these docs when it is on, to docs.rs when it is off.
#![cfg_attr(
    any(feature = "obj", feature = "gltf"),
    doc = "[load]: scene::load::load\n[add_to_scene]: scene::load::add_to_scene\n[load_module]: scene::load"
)]
#![cfg_attr(
    not(any(feature = "obj", feature = "gltf")),
    doc = "[load]: https://docs.rs/caustics/latest/caustics/scene/load/fn.load.html\n[add_to_scene]: https://docs.rs/caustics/latest/caustics/scene/load/fn.add_to_scene.html\n[load_module]: https://docs.rs/caustics/latest/caustics/scene/load/index.html"
)]
#![cfg_attr(feature = "exr", doc = "[save_exr]: bake::CausticTexture::save_exr")]
#![cfg_attr(
    not(feature = "exr"),
    doc = "[save_exr]: https://docs.rs/caustics/latest/caustics/bake/struct.CausticTexture.html#method.save_exr"
)]
#![forbid(unsafe_code)]
#![cfg_attr(docsrs, feature(doc_cfg))]
#![warn(missing_docs)]
#![warn(rustdoc::broken_intra_doc_links)]
// `!(x > 0.0)` is how this crate rejects NaN along with the out-of-range values: deliberate.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod bake;
pub mod brdf;
pub mod color;
mod error;
mod geometry;
pub mod photon_map;
pub mod progress;
mod sampling;
pub mod scene;
#[cfg(feature = "serde")]
mod serial;
pub mod spectrum;
pub mod trace;

pub use error::{Error, Result};

/// The [`mint`](https://docs.rs/mint) crate, whose `Vector2` and `Vector3` the API takes
/// wherever it takes a `Vec2` or `Vec3` (see the crate docs): re-exported so that a user names
/// the same mint the crate converts from.
#[cfg(feature = "mint")]
pub use mint;

/// The crate's internal structures (accelerators, rays, element tests, emission grids), for its
/// own benchmarks and figure examples: enabled by the `internals` feature, not part of the public
/// API, and without its stability.
#[cfg(feature = "internals")]
#[doc(hidden)]
pub mod internals {
    pub use crate::scene::internals::*;
    pub use crate::trace::internals::*;
}

/// A linear RGB triple: power in W, irradiance in W/m^2 or radiance in W/(m^2 sr) per channel.
pub type Rgb = glam::Vec3;

/// The README's example, compiled (not run) with the doc tests so that it stays true.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeExample;
