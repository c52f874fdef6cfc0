//! Texture mappings: from texture coordinates to points on a receiver's surface, the trait a
//! user implements to lay a texture over a surface.
//!
//! The mapping belongs to the surface, not to the bake: the bake asks it where each texel lies,
//! and works out from it what each texel covers and where a beam's footprint lands
//! (`bake/coverage.rs`, `bake/split.rs`).

use std::any::Any;
use std::fmt::Debug;

use glam::{Vec2, Vec3};

/// A point on a surface, as a texel sees it: what a [`SurfaceMapping`] returns, built with
/// [`SurfacePoint::new`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct SurfacePoint {
    /// World position.
    pub position: Vec3,
    /// Unit normal of the surface's front side there.
    pub normal: Vec3,
    /// Index of the element of the object the point lies on.
    pub element: u32,
}

impl SurfacePoint {
    /// The point at `position`, on element `element`, where the surface's front faces along
    /// the unit `normal`.
    ///
    /// ```
    /// use caustics::scene::SurfacePoint;
    /// use glam::Vec3;
    /// let p = SurfacePoint::new(Vec3::new(0.5, 0.5, 0.0), Vec3::Z, 0);
    /// assert_eq!((p.normal, p.element), (Vec3::Z, 0));
    /// ```
    #[must_use]
    pub fn new(position: impl Into<Vec3>, normal: impl Into<Vec3>, element: u32) -> Self {
        Self {
            position: position.into(),
            normal: normal.into(),
            element,
        }
    }
}

/// Maps texture coordinates `uv` in `[0, 1]^2` to points of a surface: where each texel lies
/// ([`SurfaceMapping::surface_point`]), and optionally the inverse and the surface area a unit of
/// texture covers. The crate's mappings are [`ExtentsMapping`](super::ExtentsMapping) and
/// [`UvMapping`](super::UvMapping); the bake knows a [`UvMapping`](super::UvMapping)'s charts and
/// bakes each texel cut by a chart's edge over the area it covers
/// ([`texel_coverage`](crate::bake::texel_coverage)); a mapping is [`Any`] (owns its data, as
/// one shared by an `Arc` does) so that the bake can tell a [`UvMapping`](super::UvMapping)
/// from the others.
///
/// Texture coordinate conventions (shared by every mapping and by
/// [`bake_texture`](crate::bake::bake_texture)): `u` grows with the texel column, `v` with
/// the distance from the *bottom* row, so row 0 of an image is `v = 1`; texel `(column i, row j)`
/// of a `W x H` texture has its centre at `u = (i + 0.5) / W`, `v = 1 - (j + 0.5) / H`.
///
/// A mapping of one's own: a faceted cylinder wall unwrapped by angle and height, `u` around
/// and `v` up. With its inverse and area the deposit estimators can use it too.
///
/// ```
/// use caustics::bake::{BakeOptions, Baker};
/// use caustics::scene::{Material, Object, Scene, SurfaceMapping, SurfacePoint};
/// use glam::{Vec2, Vec3};
/// use std::f32::consts::TAU;
/// use std::sync::Arc;
///
/// /// `n` flat facets around the z axis, of radius `r` at their corners and height `h`.
/// #[derive(Debug)]
/// struct Unwrapped { n: u32, r: f32, h: f32 }
///
/// impl Unwrapped {
///     fn corner(&self, i: u32) -> Vec3 {
///         let phi = TAU * i as f32 / self.n as f32;
///         Vec3::new(self.r * phi.cos(), self.r * phi.sin(), 0.0)
///     }
///     fn object(&self) -> caustics::Result<Object> {
///         let mut positions = Vec::new();
///         for i in 0..self.n {
///             positions.push(self.corner(i));
///             positions.push(self.corner(i) + Vec3::Z * self.h);
///         }
///         let quads = (0..self.n).map(|i| {
///             let j = (i + 1) % self.n;
///             [2 * i, 2 * j, 2 * j + 1, 2 * i + 1] // counter-clockwise seen from outside
///         });
///         Object::new(positions, quads, Material::receiver())
///     }
/// }
///
/// impl SurfaceMapping for Unwrapped {
///     fn surface_point(&self, uv: Vec2) -> Option<SurfacePoint> {
///         let s = uv.x.clamp(0.0, 1.0) * self.n as f32;
///         let i = (s as u32).min(self.n - 1);
///         let (a, b) = (self.corner(i), self.corner(i + 1));
///         let position = a.lerp(b, s - i as f32) + Vec3::Z * (uv.y.clamp(0.0, 1.0) * self.h);
///         let normal = (a + b).with_z(0.0).normalize();
///         Some(SurfacePoint::new(position, normal, i))
///     }
///     fn texture_coordinates(&self, p: Vec3, element: u32) -> Option<Vec2> {
///         let (a, b) = (self.corner(element), self.corner(element + 1));
///         let t = (p - a).dot(b - a) / (b - a).length_squared();
///         Some(Vec2::new((element as f32 + t) / self.n as f32, p.z / self.h))
///     }
///     fn area_per_uv(&self, _: &SurfacePoint) -> Option<f32> {
///         let width = (self.corner(1) - self.corner(0)).length();
///         Some(width * self.h * self.n as f32)
///     }
/// }
///
/// # fn main() -> caustics::Result<()> {
/// let wall = Unwrapped { n: 32, r: 1.0, h: 0.5 };
/// let object = wall.object()?.with_mapping(Arc::new(Unwrapped { ..wall }));
/// let mut scene = Scene::new();
/// let id = scene.add_object(object);
/// let baker = Baker::new(&scene, id, &BakeOptions::default().resolution(64, 16))?;
/// // The whole texture is on the wall: every texel covers it.
/// assert!(baker.coverage().iter().all(|&c| c == 1.0));
/// let m = scene.object(id)?.surface_mapping().unwrap();
/// let p = m.surface_point(Vec2::new(0.3, 0.5)).unwrap();
/// assert!((m.texture_coordinates(p.position, p.element).unwrap() - Vec2::new(0.3, 0.5)).length() < 1e-5);
/// # Ok(()) }
/// ```
pub trait SurfaceMapping: Any + Send + Sync + Debug {
    /// The surface point at `uv`, or `None` where the texture covers no surface: a finite
    /// position, a unit normal and an element of the receiver (else the bake is
    /// [`Error::InvalidMapping`](crate::Error::InvalidMapping)).
    fn surface_point(&self, uv: Vec2) -> Option<SurfacePoint>;

    /// The inverse of [`SurfaceMapping::surface_point`]: the texture coordinates of `point`, a
    /// point of the surface's element `element`, or `None` where the mapping has no inverse
    /// there. The estimators that deposit flux into the texture rather than gathering it at
    /// texel centres ([`Estimator::Footprint`](crate::bake::Estimator::Footprint),
    /// [`Estimator::Beams`](crate::bake::Estimator::Beams)) need it, with
    /// [`SurfaceMapping::area_per_uv`]. The default has none.
    fn texture_coordinates(&self, point: Vec3, element: u32) -> Option<Vec2> {
        let _ = (point, element);
        None
    }

    /// The surface area that a unit area of texture coordinates covers at `point` (the
    /// Jacobian of the mapping), or `None` if unknown: with it a flux deposited in texture space
    /// becomes an irradiance. Mappings with [`SurfaceMapping::texture_coordinates`] give it too.
    fn area_per_uv(&self, point: &SurfacePoint) -> Option<f32> {
        let _ = point;
        None
    }
}
