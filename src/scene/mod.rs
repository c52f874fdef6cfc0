//! The scene: objects made of polygonal elements, their materials, and the lights.
//!
//! First stage of the pipeline `scene -> trace -> photon_map -> bake`; it knows none of the later
//! stages.
//!
//! A [`Scene`] holds [`Object`]s (polygonal [`Element`]s of one [`Material`]: refractive,
//! conductor or receiver) and [`Light`]s. A receiver's texture is laid over it by its
//! [`SurfaceMapping`]: the paper's [`ExtentsMapping`] by default, the mesh's own UVs through
//! [`UvMapping`], or one of the user's own (see [`SurfaceMapping`]'s example).
//!
//! ```
//! use caustics::scene::{surfaces, DirectionalLight, Material, Object, Refractive, Scene};
//! use glam::{Vec2, Vec3};
//! # fn main() -> caustics::Result<()> {
//! let mut scene = Scene::new();
//! // A glass wedge (a triangular prism) over a floor, under the noon sun.
//! let glass = Refractive::new(1.5)?.with_absorption(Vec3::new(0.02, 0.01, 0.01))?;
//! let wedge = Object::new(
//!     vec![
//!         Vec3::new(0.0, 0.0, 0.5), Vec3::new(1.0, 0.0, 0.5), Vec3::new(0.0, 0.0, 1.0),
//!         Vec3::new(0.0, 1.0, 0.5), Vec3::new(1.0, 1.0, 0.5), Vec3::new(0.0, 1.0, 1.0),
//!     ],
//!     [vec![0u32, 2, 1], vec![3, 4, 5], vec![0, 1, 4, 3], vec![1, 2, 5, 4], vec![2, 0, 3, 5]],
//!     Material::Refractive(glass),
//! )?;
//! scene.add_object(wedge);
//! let floor = scene.add_object(surfaces::rectangle(Vec2::splat(-1.0), Vec2::splat(2.0), 0.0, Material::receiver())?);
//! scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(1000.0))?.with_angular_diameter(DirectionalLight::SUN_ANGULAR_DIAMETER)?);
//! assert!(scene.object(floor)?.material().is_receiver());
//! assert_eq!(scene.refractive_bounds().max.z, 1.0);
//! # Ok(()) }
//! ```

mod aabb;
mod attributes;
mod conductor;
mod construct;
mod dispersion;
mod element;
mod extents;
mod light;
#[cfg(any(feature = "obj", feature = "gltf"))]
pub mod load;
mod mapping;
mod material;
mod named;
mod object;
#[cfg(feature = "serde")]
mod serial;
pub mod surfaces;
pub mod textures;
mod up_axis;
mod uv;
pub mod water;

pub use aabb::Aabb;
pub use conductor::Conductor;
pub use dispersion::Dispersion;
pub use element::{Element, PLANARITY_TOLERANCE};
pub(crate) use element::{dominant_axis, point_in_polygon, project};
pub use extents::ExtentsMapping;
pub use light::{DirectionalLight, Light, PointLight, SpotLight};
pub(crate) use light::{Face, Falloff, Source, rectangle_solid_angle, triangle_solid_angle};
pub use mapping::{SurfaceMapping, SurfacePoint};
pub use material::{Material, Receiver, Refractive};
pub use object::Object;
pub use up_axis::UpAxis;
pub use uv::UvMapping;
pub(crate) use uv::{EDGE_TOLERANCE, Triangle, inside, uv_box};

use std::fmt;

/// Identifies an object of a [`Scene`]: its index, in the order objects were added.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct ObjectId(pub(crate) u32);

impl ObjectId {
    /// The object's index in [`Scene::objects`].
    #[must_use]
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl fmt::Display for ObjectId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

/// Objects and lights.
///
/// ```
/// use caustics::scene::{surfaces, DirectionalLight, Material, Scene};
/// use glam::{Vec2, Vec3};
/// # fn main() -> caustics::Result<()> {
/// let mut scene = Scene::new();
/// let floor = scene.add_object(surfaces::rectangle(Vec2::splat(-1.0), Vec2::splat(1.0), 0.0, Material::receiver())?);
/// scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(100.0))?);
/// assert_eq!(scene.object(floor)?.elements().len(), 1);
/// # Ok(()) }
/// ```
#[derive(Clone, Debug, Default)]
pub struct Scene {
    objects: Vec<Object>,
    lights: Vec<Light>,
}

impl Scene {
    /// An empty scene.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds an object, returning its id.
    ///
    /// # Panics
    /// If the scene already holds `u32::MAX` objects.
    pub fn add_object(&mut self, object: Object) -> ObjectId {
        let id = ObjectId(u32::try_from(self.objects.len()).expect("fewer than 2^32 objects"));
        self.objects.push(object);
        id
    }

    /// Replaces object `id` (for example the water surface at a new time), returning the old one.
    ///
    /// # Errors
    /// [`Error::UnknownObject`](crate::Error::UnknownObject) if `id` is not from this scene.
    pub fn replace_object(&mut self, id: ObjectId, object: Object) -> crate::Result<Object> {
        let count = self.objects.len();
        let slot = self
            .objects
            .get_mut(id.index())
            .ok_or(crate::Error::UnknownObject {
                object: id.index(),
                count,
            })?;
        Ok(std::mem::replace(slot, object))
    }

    /// Adds a light.
    pub fn add_light(&mut self, light: impl Into<Light>) {
        self.lights.push(light.into());
    }

    /// The objects, indexed by [`ObjectId::index`].
    #[must_use]
    pub fn objects(&self) -> &[Object] {
        &self.objects
    }

    /// The object `id`.
    ///
    /// # Errors
    /// [`Error::UnknownObject`](crate::Error::UnknownObject) if `id` is not from this scene.
    pub fn object(&self, id: ObjectId) -> crate::Result<&Object> {
        self.objects
            .get(id.index())
            .ok_or(crate::Error::UnknownObject {
                object: id.index(),
                count: self.objects.len(),
            })
    }

    /// The lights.
    #[must_use]
    pub fn lights(&self) -> &[Light] {
        &self.lights
    }

    /// The bounds of every object.
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        self.objects
            .iter()
            .fold(Aabb::EMPTY, |b, o| b.union(o.bounds()))
    }

    /// The bounds of all the refractive objects together. The lights aim their photons at each
    /// object's own bounds, merged only where their footprints overlap along the light.
    #[must_use]
    pub fn refractive_bounds(&self) -> Aabb {
        self.objects
            .iter()
            .filter(|o| matches!(o.material(), Material::Refractive(_)))
            .fold(Aabb::EMPTY, |b, o| b.union(o.bounds()))
    }
}

/// The projections behind tracing, for the crate's benchmarks and figures (the `internals`
/// feature).
#[cfg(feature = "internals")]
pub(crate) mod internals {
    pub use super::element::{point_in_polygon, project};
}
