//! `LoadOptions`: how a scene file becomes the crate's objects.

use std::fmt;
use std::path::PathBuf;
use std::sync::Arc;

use crate::error::Result;
use crate::scene::{Material, UpAxis};
use crate::trace::TraceOptions;

/// A mesh's material chosen from its name and the material mapped from the file (see
/// [`LoadOptions::material_override`]).
pub type MaterialOverride = dyn Fn(&str, Material) -> Result<Material> + Send + Sync;

/// How the loaders ([`load_obj`](super::load_obj), [`load_gltf`](super::load_gltf),
/// [`load`](super::load)) turn a file's meshes into objects.
///
/// ```
/// use caustics::scene::{Material, UpAxis, load::LoadOptions};
/// let options = LoadOptions::default()
///     .up_axis(UpAxis::Y)
///     .uv_lightmaps(false)
///     .material_override(|name, loaded| {
///         if name.starts_with("Glass") { Material::refractive(1.52) } else { Ok(loaded) }
///     });
/// assert_eq!(options.world_up(), UpAxis::Y);
/// ```
///
/// # Lightmaps: which coordinates, and what they hold
/// By default the loaders follow the engines' conventions: a receiver's lightmap is read from
/// `TEXCOORD_1` where its glTF mesh has that set, else from `TEXCOORD_0` (an OBJ file's `vt`),
/// and no other set is read ([`LoadOptions::texcoord_set`] asks for one instead); and every
/// receiver is white, so its baked texels hold the light alone, `E / pi`, for an engine to
/// multiply by its own albedo texture ([`LoadOptions::keep_albedo`] keeps the file's colours,
/// and the texels then carry the albedo already).
///
/// # What a scene file may reach, and how much
/// A scene file names other files: a glTF file its buffers (URIs, percent-decoded), an OBJ file
/// its MTL files (`mtllib`). Each is resolved in the scene file's folder and read only if it
/// lies inside that folder (or inside a root of [`LoadOptions::allow_root`]) once symbolic
/// links are followed, and is a regular file: an absolute path elsewhere, a `..` that climbs
/// out of the folder, a link that leads out of it, a directory, a device (`/dev/zero`) or a
/// pipe is an [`Error::Load`](crate::Error::Load) naming the URI. A glTF buffer is read no
/// further than its declared `byteLength`.
///
/// A load is bounded as a whole ([`LoadOptions::max_bytes`], [`LoadOptions::max_elements`],
/// [`LoadOptions::max_vertices`]), with defaults that fit the largest scene a trace takes
/// ([`TraceOptions::MAX_SCENE_ELEMENTS`]). Every count a file declares is checked against them
/// and against the [`Object`](crate::scene::Object) caps before anything of that size is
/// allocated; a glTF mesh that several nodes use counts once per node.
#[derive(Clone)]
pub struct LoadOptions {
    pub(super) up_axis: UpAxis,
    pub(super) uv_lightmaps: bool,
    pub(super) strict_uv_lightmaps: bool,
    pub(super) texcoord_set: Option<u32>,
    pub(super) keep_albedo: bool,
    pub(super) drop_degenerate: bool,
    pub(super) material_override: Option<Arc<MaterialOverride>>,
    pub(super) allowed_roots: Vec<PathBuf>,
    pub(super) max_bytes: u64,
    pub(super) max_elements: usize,
    pub(super) max_vertices: usize,
    pub(super) lumens_per_watt: f32,
}

impl Default for LoadOptions {
    /// Into the crate's Z-up world, receivers' texture coordinates as their lightmaps where they
    /// make one, each glTF mesh's `TEXCOORD_1` where it has one and `TEXCOORD_0` otherwise,
    /// receivers white (their files' colours left to the engine's textures), degenerate polygons
    /// reported, the files' other materials as mapped, lights at 683 lm/W; files read only from the scene file's folder, within the default budget
    /// ([`LoadOptions::DEFAULT_MAX_BYTES`], [`LoadOptions::DEFAULT_MAX_ELEMENTS`],
    /// [`LoadOptions::DEFAULT_MAX_VERTICES`]).
    fn default() -> Self {
        Self {
            up_axis: UpAxis::Z,
            uv_lightmaps: true,
            strict_uv_lightmaps: false,
            texcoord_set: None,
            keep_albedo: false,
            drop_degenerate: false,
            material_override: None,
            allowed_roots: Vec::new(),
            max_bytes: Self::DEFAULT_MAX_BYTES,
            max_elements: Self::DEFAULT_MAX_ELEMENTS,
            max_vertices: Self::DEFAULT_MAX_VERTICES,
            lumens_per_watt: Self::DEFAULT_LUMENS_PER_WATT,
        }
    }
}

impl LoadOptions {
    /// The default [`LoadOptions::max_bytes`]: 1 GiB of files read by one load.
    pub const DEFAULT_MAX_BYTES: u64 = 1 << 30;

    /// The default [`LoadOptions::max_elements`]: the most a trace takes,
    /// [`TraceOptions::MAX_SCENE_ELEMENTS`].
    pub const DEFAULT_MAX_ELEMENTS: usize = TraceOptions::MAX_SCENE_ELEMENTS;

    /// The default [`LoadOptions::max_vertices`]: four per element of
    /// [`LoadOptions::DEFAULT_MAX_ELEMENTS`] (a scene of quads that share no vertex).
    pub const DEFAULT_MAX_VERTICES: usize = 4 * TraceOptions::MAX_SCENE_ELEMENTS;

    /// The default [`LoadOptions::lumens_per_watt`]: 683 lm/W, the luminous efficacy of light
    /// of 555 nm (the definition of the candela), so that a white glTF light of 683 cd becomes
    /// 1 W/sr in each RGB channel.
    pub const DEFAULT_LUMENS_PER_WATT: f32 = 683.0;

    /// The most lights one load makes: a glTF file declaring more `KHR_lights_punctual` lights,
    /// or using lights in more nodes, is an [`Error::Load`](crate::Error::Load), checked from
    /// what it declares before any light is made. Each light is a trace's emission of its own,
    /// so a real scene has a few.
    pub const MAX_LIGHTS: usize = 1024;

    /// The luminous efficacy, in lm/W, that turns a file's photometric lights into the crate's
    /// radiometric ones (default [`LoadOptions::DEFAULT_LUMENS_PER_WATT`]): a glTF light of
    /// `intensity` candela (point, spot) or lux (directional) and linear RGB `color` becomes
    /// `color * intensity / lumens_per_watt` W/sr or W/m^2 in each channel (see
    /// [`load_gltf_scene`](super::load_gltf_scene#lights)). It must be finite and positive,
    /// else a load of a file with lights is an
    /// [`Error::InvalidOption`](crate::Error::InvalidOption).
    #[must_use]
    pub fn lumens_per_watt(mut self, lumens_per_watt: f32) -> Self {
        self.lumens_per_watt = lumens_per_watt;
        self
    }

    /// Another folder whose files a scene file may name (its buffers, its MTL files), beside its
    /// own folder (see [the type's docs](LoadOptions#what-a-scene-file-may-reach-and-how-much)):
    /// a shared folder of buffers or materials, named absolutely or with `..` in the file. Each
    /// call adds one; a relative `root` is taken against the working directory.
    #[must_use]
    pub fn allow_root(mut self, root: impl Into<PathBuf>) -> Self {
        self.allowed_roots.push(root.into());
        self
    }

    /// The most bytes one load reads from files: the scene file, its buffers and MTL files, and
    /// the data of its `data:` URIs (default [`LoadOptions::DEFAULT_MAX_BYTES`]). A load that
    /// would read more stops with an [`Error::Load`](crate::Error::Load) saying so, before it
    /// reads past the budget.
    #[must_use]
    pub fn max_bytes(mut self, bytes: u64) -> Self {
        self.max_bytes = bytes;
        self
    }

    /// The most elements (polygons) of all the loaded meshes together, a glTF mesh counted once
    /// per node that uses it (default [`LoadOptions::DEFAULT_MAX_ELEMENTS`], the most a trace
    /// takes). A glTF file is checked against it from its declared counts before any buffer is
    /// read, an OBJ file's faces (and their corners, at most four per element of the budget)
    /// before the file is parsed; passing it is an [`Error::Load`](crate::Error::Load) naming
    /// the budget.
    #[must_use]
    pub fn max_elements(mut self, elements: usize) -> Self {
        self.max_elements = elements;
        self
    }

    /// The most vertices of all the loaded meshes together, counted as
    /// [`LoadOptions::max_elements`] counts elements (default
    /// [`LoadOptions::DEFAULT_MAX_VERTICES`]).
    #[must_use]
    pub fn max_vertices(mut self, vertices: usize) -> Self {
        self.max_vertices = vertices;
        self
    }

    /// The world to load into. Files are Y-up (glTF by its specification, OBJ by convention):
    /// [`UpAxis::Z`] (the default) turns them into the crate's Z-up world by the rotation
    /// `(x, y, z) -> (x, -z, y)` of [`UpAxis::from_y_up`] (positions and normals; windings and
    /// facing are kept), [`UpAxis::Y`] keeps the file's axes.
    #[must_use]
    pub fn up_axis(mut self, up_axis: UpAxis) -> Self {
        self.up_axis = up_axis;
        self
    }

    /// Whether a receiver with texture coordinates gets them as its lightmap: an
    /// [`UvMapping::per_vertex`](crate::scene::UvMapping::per_vertex) of the mesh (default
    /// `true`).
    ///
    /// A lightmap's charts lie in `[0, 1]^2`, with no triangle of zero area and none
    /// overlapping another. Texture coordinates laid out for a material's texture often are not
    /// (they tile past 1, or fold several faces onto one patch): such a receiver keeps the
    /// default [`ExtentsMapping`](crate::scene::ExtentsMapping), and its
    /// [`Mesh::uv_lightmap_refused`](super::Mesh::uv_lightmap_refused) says why the coordinates
    /// were not used; the rest of the file loads as usual. [`LoadOptions::strict_uv_lightmaps`]
    /// makes that an error instead. Which set is read is [`LoadOptions::texcoord_set`]'s:
    /// `TEXCOORD_1` where a glTF mesh has it, so a table's tiling `TEXCOORD_0` is never read.
    #[must_use]
    pub fn uv_lightmaps(mut self, on: bool) -> Self {
        self.uv_lightmaps = on;
        self
    }

    /// Whether a receiver's texture coordinates that are not a valid lightmap (see
    /// [`LoadOptions::uv_lightmaps`]) fail the load, with the mapping's error
    /// ([`Error::InvalidUvs`](crate::Error::InvalidUvs),
    /// [`Error::OverlappingUvs`](crate::Error::OverlappingUvs)) named by the mesh, instead of
    /// leaving that receiver its default mapping (default `false`).
    #[must_use]
    pub fn strict_uv_lightmaps(mut self, on: bool) -> Self {
        self.strict_uv_lightmaps = on;
        self
    }

    /// Which texture coordinate set is read as every receiver's lightmap, `TEXCOORD_n` of a
    /// glTF file (an OBJ file has one set, 0: its `vt`), instead of the engines' convention, the
    /// default: per glTF mesh (primitive), `TEXCOORD_1` where it has one (Unity's uv2, Godot's
    /// UV2, the set engines bake lightmaps into) and `TEXCOORD_0` otherwise; an OBJ file's `vt`.
    ///
    /// Only that set is read ([`Mesh::uvs`](super::Mesh::uvs)): another set, however it tiles
    /// or overlaps (a material's texture coordinates), is never read, so never fails the load.
    /// With a set asked for here, a receiver that lacks it is an
    /// [`Error::Load`](crate::Error::Load) naming the mesh, never a receiver silently left the
    /// default [`ExtentsMapping`](crate::scene::ExtentsMapping) (while
    /// [`LoadOptions::uv_lightmaps`] is on; objects that are no receivers may lack it).
    #[must_use]
    pub fn texcoord_set(mut self, set: u32) -> Self {
        self.texcoord_set = Some(set);
        self
    }

    /// Whether receivers keep their files' colours as their albedo: glTF's base colour, MTL's
    /// `Kd` (default `false`).
    ///
    /// By default every receiver the loaders make is a white Lambertian (albedo 1), so that its
    /// lightmap holds the light alone: each texel is `E / pi` (the radiance a white surface
    /// reflects under the caustic's irradiance `E`), which an engine multiplies by its own
    /// albedo texture, as it does its other light. With `true`, a receiver is a Lambertian of
    /// its file's colour, and its texels are `albedo * E / pi`, the light it reflects: an engine
    /// must not multiply them by the albedo again. Glass and metals keep their colours either
    /// way; [`LoadOptions::material_override`] sees the receiver as this makes it.
    #[must_use]
    pub fn keep_albedo(mut self, on: bool) -> Self {
        self.keep_albedo = on;
        self
    }

    /// The texture coordinate set a mesh's lightmap is read from ([`LoadOptions::texcoord_set`]),
    /// where `has(n)` says whether the mesh has set `n`, and whether it was asked for.
    pub(super) fn lightmap_set(&self, has: impl Fn(u32) -> bool) -> (u32, bool) {
        match self.texcoord_set {
            Some(set) => (set, true),
            None if has(1) => (1, false),
            None => (0, false),
        }
    }

    /// Whether polygons of no area (repeated or collinear vertices, which exporters leave in
    /// meshes) are left out of the objects instead of being reported as
    /// [`Error::DegeneratePolygon`](crate::Error::DegeneratePolygon) (default `false`: reported).
    #[must_use]
    pub fn drop_degenerate(mut self, on: bool) -> Self {
        self.drop_degenerate = on;
        self
    }

    /// Chooses each mesh's material from its name and the material mapped from the file (files
    /// often mark glass badly); an error it returns fails the load, inside an
    /// [`Error::InObject`](crate::Error::InObject) naming the mesh. It runs before the lightmap
    /// is made, so a mesh made a receiver here gets its texture coordinates' mapping.
    #[must_use]
    pub fn material_override(
        mut self,
        choose: impl Fn(&str, Material) -> Result<Material> + Send + Sync + 'static,
    ) -> Self {
        self.material_override = Some(Arc::new(choose));
        self
    }

    /// The world loaded into ([`LoadOptions::up_axis`]).
    #[must_use]
    pub fn world_up(&self) -> UpAxis {
        self.up_axis
    }
}

impl fmt::Debug for LoadOptions {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("LoadOptions")
            .field("up_axis", &self.up_axis)
            .field("uv_lightmaps", &self.uv_lightmaps)
            .field("strict_uv_lightmaps", &self.strict_uv_lightmaps)
            .field("texcoord_set", &self.texcoord_set)
            .field("keep_albedo", &self.keep_albedo)
            .field("drop_degenerate", &self.drop_degenerate)
            .field("material_override", &self.material_override.is_some())
            .field("allowed_roots", &self.allowed_roots)
            .field("max_bytes", &self.max_bytes)
            .field("max_elements", &self.max_elements)
            .field("max_vertices", &self.max_vertices)
            .field("lumens_per_watt", &self.lumens_per_watt)
            .finish()
    }
}
