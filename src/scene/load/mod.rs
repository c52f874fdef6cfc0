//! Scene files in: OBJ with its MTL (feature `obj`) and glTF 2.0, `.gltf` with its buffers or
//! `.glb` (feature `gltf`).
//!
//! A loader reads a file's meshes into [`Mesh`]es: each a named [`Object`] in world space (node
//! transforms applied, turned into the world of [`LoadOptions::up_axis`]), with its per-vertex
//! texture coordinates when the file has them and the file's material mapped to the crate's
//! [`Material`](super::Material)s:
//!
//! | file says | becomes |
//! | --- | --- |
//! | glTF `KHR_materials_transmission` > 0 | [`Material::Refractive`](super::Material::Refractive): index from `KHR_materials_ior` (1.5 without it), transmittance the base colour times the transmission, Beer-Lambert absorption `-ln(attenuationColor) / attenuationDistance` from `KHR_materials_volume` |
//! | glTF metallic 1, roughness at most [`MIRROR_ROUGHNESS`] | [`Material::Conductor`](super::Material::Conductor) reflecting the base colour at normal incidence |
//! | any other glTF material | a white Lambertian [`Receiver`](super::Receiver) (albedo 1); with [`LoadOptions::keep_albedo`], of the base colour's albedo |
//! | MTL `illum` 4, 6 or 7, or `d` < 1 | [`Material::Refractive`](super::Material::Refractive): index `Ni` (1.5 without it), transmittance `Tf` |
//! | any other MTL material | a white Lambertian receiver; with [`LoadOptions::keep_albedo`], of albedo `Kd` |
//! | no material | a white Lambertian receiver |
//! | glTF `KHR_lights_punctual` point, spot, directional (candela, lux) | [`PointLight`](super::PointLight), [`SpotLight`](super::SpotLight), [`DirectionalLight`](super::DirectionalLight) in W/sr and W/m^2, `color * intensity /` [`LoadOptions::lumens_per_watt`] per channel ([`load_gltf_scene`](load_gltf_scene#lights)) |
//! | receiver's lightmap | glTF `TEXCOORD_1` where the mesh has it, else `TEXCOORD_0`; OBJ `vt`; [`LoadOptions::texcoord_set`] asks for one set |
//!
//! Receivers bake light only: white, each texel of their lightmap is `E / pi`, the radiance a
//! white surface reflects under the caustic's irradiance `E`, which an engine multiplies by its
//! own albedo texture as it does its other light (with [`LoadOptions::keep_albedo`] the texels
//! carry the file's albedo already, and must not be multiplied by it again).
//!
//! Files often mark glass badly: [`LoadOptions::material_override`] decides each mesh's
//! material from its name and the mapped one. A receiver with texture coordinates gets them as
//! its lightmap ([`UvMapping`](super::UvMapping), unless [`LoadOptions::uv_lightmaps`] is off)
//! where they make one: by default, per glTF mesh, `TEXCOORD_1` where it has that set (engines
//! bake lightmaps into it: Unity's uv2, Godot's UV2) and `TEXCOORD_0` otherwise, so a table's
//! tiling material coordinates in set 0 are never read; a set asked for with
//! [`LoadOptions::texcoord_set`] that a receiver lacks is an error naming it. Where the set read
//! makes no lightmap (it tiles, overlaps, or folds a triangle flat), the receiver keeps the
//! default [`ExtentsMapping`](super::ExtentsMapping) and [`Mesh::uv_lightmap_refused`] says why
//! ([`LoadOptions::strict_uv_lightmaps`] makes that an error). Every error about a mesh
//! names it (`object "Cup": element 3 ...`, [`Error::InObject`]); a file that cannot be read or
//! parsed is an [`Error::Load`].
//!
//! Scene files are untrusted input, and a load is confined and bounded (see
//! [`LoadOptions`](LoadOptions#what-a-scene-file-may-reach-and-how-much)):
//!
//! | what | bound |
//! | --- | --- |
//! | files a scene names (glTF buffer URIs, percent-decoded; OBJ `mtllib`) | inside the scene file's folder, or a root of [`LoadOptions::allow_root`], once symbolic links are followed; regular files only |
//! | a glTF buffer's file | read no further than its declared `byteLength`; shorter is an error |
//! | bytes read (the scene file, its buffers and MTL files, `data:` URIs) | [`LoadOptions::max_bytes`], default 1 GiB |
//! | elements, vertices of all meshes (a glTF mesh once per node using it) | [`LoadOptions::max_elements`], default the trace's own cap [`TraceOptions::MAX_SCENE_ELEMENTS`](crate::trace::TraceOptions::MAX_SCENE_ELEMENTS); [`LoadOptions::max_vertices`], four per element |
//! | one mesh | the [`Object`] caps (`MAX_VERTICES`, `MAX_ELEMENTS`, `MAX_CORNERS`) |
//!
//! A glTF file's counts (accessors, sparse blocks, instances) are checked from what it declares
//! before any buffer is read or anything of that size allocated, and its accessors' types
//! against what glTF allows for each attribute.
//!
//! ```
//! # #[cfg(feature = "obj")]
//! # fn main() -> caustics::Result<()> {
//! use caustics::scene::{Scene, UpAxis, load::{self, LoadOptions}};
//! let dir = std::env::temp_dir().join(format!("caustics-load-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&dir).unwrap();
//! let path = dir.join("floor.obj");
//! // A Y-up floor, 2 x 2, with its texture coordinates.
//! std::fs::write(&path, "o Floor\nv -1 0 1\nv 1 0 1\nv 1 0 -1\nv -1 0 -1\n\
//!     vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3 4/4\n").unwrap();
//! let meshes = load::load_obj(&path, &LoadOptions::default())?;
//! assert_eq!(meshes[0].name, "Floor");
//! // Turned into the crate's Z-up world: the floor faces +z.
//! assert_eq!(meshes[0].object.elements()[0].normal(), glam::Vec3::Z);
//! let mut scene = Scene::new();
//! let ids = load::add_to_scene(&mut scene, meshes);
//! assert_eq!(ids[0].0, "Floor");
//! # std::fs::remove_dir_all(&dir).unwrap();
//! # Ok(()) }
//! # #[cfg(not(feature = "obj"))]
//! # fn main() {}
//! ```

mod build;
#[cfg_attr(not(any(feature = "obj", feature = "gltf")), allow(dead_code))]
mod files;
#[cfg(feature = "gltf")]
mod gltf;
mod materials;
#[cfg(feature = "obj")]
mod obj;
mod options;

use std::path::Path;

use glam::Vec2;

use super::{Light, Object, ObjectId, Scene};
use crate::error::{Error, Result};

#[cfg(feature = "gltf")]
pub use self::gltf::{load_gltf, load_gltf_scene};
pub use materials::MIRROR_ROUGHNESS;
#[cfg(feature = "obj")]
pub use obj::load_obj;
pub use options::{LoadOptions, MaterialOverride};

/// One mesh of a scene file: its name, its object, its texture coordinates.
///
/// A glTF file gives one per node and primitive (named by the node, else by its mesh, else
/// `mesh N`; with `[i]` after the name for primitive `i` of a mesh of several), an OBJ file one
/// per object or group and material (named as the file names them, `unnamed` where it does
/// not). Names can repeat.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct Mesh {
    /// The mesh's name in the file, which its errors carry too ([`Object::name`]).
    pub name: String,
    /// The mesh in world space, with the mapped material (or the one
    /// [`LoadOptions::material_override`] chose), named `name`.
    pub object: Object,
    /// Texture coordinates per vertex ([`Object::positions`]) in the crate's convention (`v` up
    /// from the bottom row, see [`SurfaceMapping`](super::SurfaceMapping)): the set used as the
    /// mesh's lightmap ([`LoadOptions::texcoord_set`]: by default glTF's `TEXCOORD_1` where the
    /// mesh has it, else `TEXCOORD_0`), with `v` flipped (`1 - v`); OBJ's `vt` as they are.
    /// `None` if the mesh has not that set. The mesh's other sets are not read.
    pub uvs: Option<Vec<Vec2>>,
    /// The name of the file's material for this mesh, if it has one.
    pub material_name: Option<String>,
    /// Why the mesh's texture coordinates were not made its lightmap, where it is a receiver
    /// whose coordinates are not a valid one (they tile past `[0, 1]`, overlap, or fold a
    /// triangle to no area; the mapping's error, e.g. `element 3's texture coordinates are
    /// invalid: ...`): it keeps the default [`ExtentsMapping`](super::ExtentsMapping). `None`
    /// otherwise. See [`LoadOptions::uv_lightmaps`].
    pub uv_lightmap_refused: Option<String>,
}

/// Adds every mesh's object to `scene`, in order, and returns each one's name and
/// [`ObjectId`].
#[must_use = "the ids are how the scene's objects are found again"]
pub fn add_to_scene(
    scene: &mut Scene,
    meshes: impl IntoIterator<Item = Mesh>,
) -> Vec<(String, ObjectId)> {
    meshes
        .into_iter()
        .map(|mesh| {
            let id = scene.add_object(mesh.object);
            (mesh.name, id)
        })
        .collect()
}

/// What a scene file holds that the crate takes: its meshes and its lights
/// ([`load_scene`], [`load_gltf_scene`](load_gltf_scene#lights)).
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct LoadedScene {
    /// The meshes, as [`load`] returns them.
    pub meshes: Vec<Mesh>,
    /// The lights: a glTF file's `KHR_lights_punctual` lights, one per node that uses one,
    /// converted to the crate's units as [`load_gltf_scene`](load_gltf_scene#lights) says; none from an
    /// OBJ file, which has no lights.
    pub lights: Vec<LoadedLight>,
}

/// A light of a scene file, made the crate's.
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct LoadedLight {
    /// The light's name in the file, else its node's, else `light N` (its index among the
    /// file's lights). Names can repeat.
    pub name: String,
    /// The light in the world of [`LoadOptions::up_axis`], in the crate's radiometric units.
    pub light: Light,
}

impl LoadedScene {
    /// A scene of every mesh's object and every light, in order, with each object's name and
    /// [`ObjectId`] (as [`add_to_scene`] returns them).
    #[must_use = "the ids are how the scene's objects are found again"]
    pub fn into_scene(self) -> (Scene, Vec<(String, ObjectId)>) {
        let mut scene = Scene::new();
        let ids = add_to_scene(&mut scene, self.meshes);
        for light in self.lights {
            scene.add_light(light.light);
        }
        (scene, ids)
    }
}

/// Loads a scene file's meshes by its extension: `.obj` through [`load_obj`] (feature `obj`),
/// `.gltf` and `.glb` through [`load_gltf`] (feature `gltf`). The meshes of [`load_scene`].
///
/// # Errors
/// Those of [`load_scene`].
pub fn load(path: impl AsRef<Path>, options: &LoadOptions) -> Result<Vec<Mesh>> {
    load_scene(path, options).map(|scene| scene.meshes)
}

/// Loads a scene file's meshes and lights by its extension: `.obj` through [`load_obj`]
/// (feature `obj`; no lights), `.gltf` and `.glb` through [`load_gltf_scene`] (feature `gltf`).
///
/// # Errors
/// [`Error::Load`] for another extension, or one whose feature is off; those of the loader.
pub fn load_scene(path: impl AsRef<Path>, options: &LoadOptions) -> Result<LoadedScene> {
    let path = path.as_ref();
    let extension = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let unsupported = |reason: &str| Error::Load {
        path: path.to_path_buf(),
        reason: reason.to_owned(),
    };
    match extension.as_deref() {
        #[cfg(feature = "obj")]
        Some("obj") => Ok(LoadedScene {
            meshes: load_obj(path, options)?,
            lights: Vec::new(),
        }),
        #[cfg(not(feature = "obj"))]
        Some("obj") => Err(unsupported(
            "OBJ files need the crate's `obj` cargo feature",
        )),
        #[cfg(feature = "gltf")]
        Some("gltf" | "glb") => load_gltf_scene(path, options),
        #[cfg(not(feature = "gltf"))]
        Some("gltf" | "glb") => Err(unsupported(
            "glTF files need the crate's `gltf` cargo feature",
        )),
        _ => Err(unsupported(
            "unknown extension: the loaders read .obj, .gltf and .glb files",
        )),
    }
}

/// A [`Load`](Error::Load) error for `path`.
fn load_error(path: &Path, reason: impl Into<String>) -> Error {
    Error::Load {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}
