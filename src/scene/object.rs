//! `Object`: a collection of polygonal elements sharing vertices, and its material.

use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::aabb::Aabb;
use super::element::{Element, project};
use super::mapping::SurfaceMapping;
use super::material::Material;
use crate::Rgb;
use crate::error::{Error, Result, check_ior};

/// An object of the scene: polygonal [`Element`]s that share vertices, with per-vertex normal and
/// colour, and one [`Material`].
///
/// Constructed with [`Object::new`] (`construct.rs`), which validates every vertex and element
/// and computes each element's plane once. Receivers also get a [`SurfaceMapping`] (by default
/// the paper's one non-repeating texture over the object's extents,
/// [`ExtentsMapping`](super::ExtentsMapping)).
///
/// ```
/// use caustics::scene::{Material, Object};
/// use glam::Vec3;
/// # fn main() -> caustics::Result<()> {
/// let quad = Object::new(
///     vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
///     [[0u32, 1, 2, 3]],
///     Material::receiver(),
/// )?;
/// assert_eq!(quad.elements().len(), 1);
/// assert_eq!(quad.elements()[0].normal(), Vec3::Z);
/// # Ok(()) }
/// ```
#[derive(Clone, Debug)]
pub struct Object {
    pub(super) positions: Vec<Vec3>,
    pub(super) normals: Vec<Vec3>,
    /// `None`: every vertex white, nothing stored.
    pub(super) colours: Option<Vec<Rgb>>,
    /// Vertex indices of all elements, one after another.
    pub(super) indices: Vec<u32>,
    /// The corners of every element projected along that element's dominant axis, parallel to
    /// `indices`.
    pub(super) projected: Vec<Vec2>,
    pub(super) elements: Vec<Element>,
    pub(super) material: Material,
    pub(super) bounds: Aabb,
    pub(super) mapping: Option<Arc<dyn SurfaceMapping>>,
    /// The name errors give ([`Object::named`], [`Object::with_name`]: `scene/named.rs`).
    pub(super) name: Option<Arc<str>>,
}

impl Object {
    /// The most vertices an object holds: 2^26.
    pub const MAX_VERTICES: usize = 1 << 26;

    /// The most elements (polygons) an object holds: 2^26.
    pub const MAX_ELEMENTS: usize = 1 << 26;

    /// The most element corners (vertex indices of all its polygons) an object holds: 3 x 2^26,
    /// as many as `MAX_ELEMENTS` triangles. With the other two caps it keeps the largest object
    /// (its vertices, elements and corners, with the polygons handed over) under the 8 GiB bound
    /// of `docs/RELIABILITY.md`.
    pub const MAX_CORNERS: usize = 3 << 26;

    /// Gives element `element` its own index of refraction, overriding the object's.
    ///
    /// # Errors
    /// [`Error::UnknownElement`] or [`Error::InvalidIor`] (inside an [`Error::InObject`] for a
    /// named object).
    pub fn with_element_ior(mut self, element: usize, ior: f32) -> Result<Self> {
        let count = self.elements.len();
        let checked = check_ior(ior).and_then(|()| {
            if element < count {
                Ok(())
            } else {
                Err(Error::UnknownElement { element, count })
            }
        });
        checked.map_err(|e| self.error(e))?;
        self.elements[element].set_ior(Some(ior));
        Ok(self)
    }

    /// Replaces the texture mapping of a receiver (for example with a UV atlas of its own).
    #[must_use]
    pub fn with_mapping(mut self, mapping: Arc<dyn SurfaceMapping>) -> Self {
        self.mapping = Some(mapping);
        self
    }

    /// The vertex positions.
    #[must_use]
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// The unit vertex normals.
    #[must_use]
    pub fn normals(&self) -> &[Vec3] {
        &self.normals
    }

    /// The vertex colours (linear RGB), one per vertex, if set ([`Object::with_colours`]);
    /// `None` means every vertex is white (nothing is stored for them).
    #[must_use]
    pub fn colours(&self) -> Option<&[Rgb]> {
        self.colours.as_deref()
    }

    /// The colour of vertex `vertex` (white unless set), or `None` past the last vertex.
    #[must_use]
    pub fn colour(&self, vertex: usize) -> Option<Rgb> {
        match &self.colours {
            Some(c) => c.get(vertex).copied(),
            None => (vertex < self.positions.len()).then_some(Vec3::ONE),
        }
    }

    /// The elements, in the order given to [`Object::new`].
    #[must_use]
    pub fn elements(&self) -> &[Element] {
        &self.elements
    }

    /// The vertex indices of element `element`.
    ///
    /// # Panics
    /// If `element` is out of range.
    #[must_use]
    pub fn element_vertices(&self, element: usize) -> &[u32] {
        &self.indices[self.elements[element].corner_range()]
    }

    /// The corners of element `element` projected along its dominant axis (the axis dropped,
    /// the two others kept in cyclic order).
    ///
    /// # Panics
    /// If `element` is out of range.
    #[must_use]
    pub fn projected_corners(&self, element: usize) -> &[Vec2] {
        &self.projected[self.elements[element].corner_range()]
    }

    /// The vertex normals of element `element` interpolated at `point` (a point on the element):
    /// barycentric weights over the triangle of the element's fan (from its first vertex) that
    /// holds `point`, computed in the element's dominant-axis projection. The result is unit
    /// length and on the same side as the element's normal; where the interpolation degenerates
    /// (opposite vertex normals cancelling) it is the element's normal.
    ///
    /// # Panics
    /// If `element` is out of range.
    #[must_use]
    pub fn interpolated_normal(&self, element: usize, point: impl Into<Vec3>) -> Vec3 {
        let point: Vec3 = point.into();
        let e = &self.elements[element];
        let corners = &self.projected[e.corner_range()];
        let vertices = &self.indices[e.corner_range()];
        let p = project(point, e.dominant_axis());
        let mut best = (f32::NEG_INFINITY, 1usize, [1.0f32, 0.0, 0.0]);
        for i in 1..corners.len() - 1 {
            let (a, b, c) = (corners[0], corners[i], corners[i + 1]);
            let area = (b - a).perp_dot(c - a);
            if area == 0.0 {
                continue;
            }
            let wb = (p - a).perp_dot(c - a) / area;
            let wc = (b - a).perp_dot(p - a) / area;
            let w = [1.0 - wb - wc, wb, wc];
            let worst = w[0].min(w[1]).min(w[2]);
            if worst > best.0 {
                best = (worst, i, w);
            }
            if worst >= 0.0 {
                break;
            }
        }
        let (_, i, w) = best;
        let w = w.map(|x| x.clamp(0.0, 1.0));
        let n = self.normals[vertices[0] as usize] * w[0]
            + self.normals[vertices[i] as usize] * w[1]
            + self.normals[vertices[i + 1] as usize] * w[2];
        match n.try_normalize() {
            Some(n) if n.dot(e.normal()) >= 0.0 => n,
            Some(n) => -n,
            None => e.normal(),
        }
    }

    /// The object's material.
    #[must_use]
    pub fn material(&self) -> &Material {
        &self.material
    }

    /// The bounding box of the vertices.
    #[must_use]
    pub fn bounds(&self) -> Aabb {
        self.bounds
    }

    /// The total area of the elements.
    #[must_use]
    pub fn area(&self) -> f32 {
        self.elements.iter().map(Element::area).sum()
    }

    /// The texture mapping, shared.
    pub(crate) fn surface_mapping_arc(&self) -> Option<std::sync::Arc<dyn SurfaceMapping>> {
        self.mapping.clone()
    }

    /// The texture mapping of a receiver (`None` for a refractive object unless one was set).
    #[must_use]
    pub fn surface_mapping(&self) -> Option<&dyn SurfaceMapping> {
        self.mapping.as_deref()
    }
}

/// The length of a list that announces it exactly (a `Vec`, an array, a mapped range).
pub(super) fn exact_len(list: &impl Iterator) -> Option<usize> {
    match list.size_hint() {
        (lo, Some(hi)) if lo == hi => Some(lo),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn quad() -> Vec<Vec3> {
        vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y]
    }

    #[test]
    fn validates_input() {
        let r = Material::receiver;
        assert!(matches!(
            Object::new(Vec::<Vec3>::new(), [[0u32, 1, 2]], r()),
            Err(Error::EmptyObject { .. })
        ));
        assert!(matches!(
            Object::new(quad(), Vec::<[u32; 3]>::new(), r()),
            Err(Error::EmptyObject { .. })
        ));
        let mut bad = quad();
        bad[2].y = f32::NAN;
        assert!(matches!(
            Object::new(bad, [[0u32, 1, 2]], r()),
            Err(Error::NonFiniteVertex { index: 2, .. })
        ));
        assert!(matches!(
            Object::new(quad(), [[0u32, 1, 7]], r()),
            Err(Error::VertexIndexOutOfRange {
                element: 0,
                index: 7,
                ..
            })
        ));
        let obj = Object::new(quad(), [[0u32, 1, 2, 3]], r()).unwrap();
        assert!(matches!(
            obj.clone().with_normals(vec![Vec3::Z; 3]),
            Err(Error::AttributeCount { .. })
        ));
        assert!(matches!(
            obj.clone()
                .with_normals(vec![Vec3::Z, Vec3::Z, Vec3::ZERO, Vec3::Z]),
            Err(Error::ZeroNormal { index: 2 })
        ));
        assert!(matches!(
            obj.clone().with_element_ior(0, f32::NAN),
            Err(Error::InvalidIor { .. })
        ));
        assert!(matches!(
            obj.with_element_ior(3, 1.5),
            Err(Error::UnknownElement { .. })
        ));
    }

    #[test]
    fn attribute_lists_of_any_length_are_counted_not_stored() {
        let obj = Object::new(quad(), [[0u32, 1, 2, 3]], Material::receiver()).unwrap();
        // A list longer than the vertices, announced: its length is reported.
        let long = obj.clone().with_colours(vec![[0.5f32; 3]; 9]);
        assert!(matches!(
            long,
            Err(Error::AttributeCount {
                got: 9,
                expected: 4,
                ..
            })
        ));
        // A list that never ends: an error after one value past the vertices, not a hang.
        let endless = obj.clone().with_normals(std::iter::repeat(Vec3::Z));
        assert!(matches!(
            endless,
            Err(Error::AttributeCount {
                got: 5,
                expected: 4,
                ..
            })
        ));
        // Arrays and tuples convert, element by element.
        let obj = obj.with_normals([(0.0, 0.0, 2.0); 4]).unwrap();
        assert_eq!(obj.normals(), &[Vec3::Z; 4]);
    }

    #[test]
    fn vertex_normals_default_to_element_normals() {
        let obj = Object::new(quad(), [[0u32, 1, 2], [0, 2, 3]], Material::receiver()).unwrap();
        for n in obj.normals() {
            assert!((*n - Vec3::Z).length() < 1e-6);
        }
        assert!((obj.area() - 1.0).abs() < 1e-6);
    }
}
