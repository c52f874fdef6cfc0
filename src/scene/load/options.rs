//! `LoadOptions`: how a scene file becomes the crate's objects.

use std::fmt;
use std::sync::Arc;

use crate::error::Result;
use crate::scene::{Material, UpAxis};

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
#[derive(Clone)]
pub struct LoadOptions {
    pub(super) up_axis: UpAxis,
    pub(super) uv_lightmaps: bool,
    pub(super) texcoord_set: u32,
    pub(super) drop_degenerate: bool,
    pub(super) material_override: Option<Arc<MaterialOverride>>,
}

impl Default for LoadOptions {
    /// Into the crate's Z-up world, receivers' texture coordinates as their lightmaps, glTF's
    /// `TEXCOORD_0`, degenerate polygons reported, the files' materials as mapped.
    fn default() -> Self {
        Self {
            up_axis: UpAxis::Z,
            uv_lightmaps: true,
            texcoord_set: 0,
            drop_degenerate: false,
            material_override: None,
        }
    }
}

impl LoadOptions {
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
    /// `true`). Its charts must then lie in `[0, 1]^2` without overlapping, as a lightmap's do;
    /// a file whose texture coordinates tile or overlap (a material's texture layout) fails to
    /// load with the mapping's error, named by the mesh: turn this off to keep the default
    /// [`ExtentsMapping`](crate::scene::ExtentsMapping) there, or pick another set
    /// ([`LoadOptions::texcoord_set`]).
    #[must_use]
    pub fn uv_lightmaps(mut self, on: bool) -> Self {
        self.uv_lightmaps = on;
        self
    }

    /// Which glTF texture coordinate set is read: `TEXCOORD_n` (default 0; lightmaps often sit
    /// in set 1). OBJ files have one set.
    #[must_use]
    pub fn texcoord_set(mut self, set: u32) -> Self {
        self.texcoord_set = set;
        self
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
            .field("texcoord_set", &self.texcoord_set)
            .field("drop_degenerate", &self.drop_degenerate)
            .field("material_override", &self.material_override.is_some())
            .finish()
    }
}
