//! Building an [`Object`]: its vertices and polygons validated, each element's plane computed
//! once, its vertex normals estimated, and a receiver given the default mapping
//! ([`ExtentsMapping`]).

use std::sync::Arc;

use glam::Vec3;

use super::aabb::Aabb;
use super::attributes::vertex_normals;
use super::element::{Element, project};
use super::extents::ExtentsMapping;
use super::material::Material;
use super::object::{Object, exact_len};
use crate::error::{Error, Result, check_finite3};

impl Object {
    /// Builds an object from vertex `positions`, `polygons` (each a list of 3 or more indices into
    /// `positions`, counter-clockwise as seen from the side the normal should face) and a
    /// `material`.
    ///
    /// Vertex normals default to the estimate of the smooth surface the polygons tessellate by
    /// Max's weights (each corner's edge cross product over the squared lengths of its two
    /// edges; exact where a vertex's neighbours lie on a sphere, and second-order accurate on a
    /// regular grid, where area-weighted normals are not), or the area-weighted mean of the
    /// elements' normals where those weights cancel; vertex colours default to white. Set them with [`Object::with_normals`] and
    /// [`Object::with_colours`].
    ///
    /// # Errors
    /// [`Error::EmptyObject`], [`Error::NonFiniteVertex`], [`Error::TooFewVertices`],
    /// [`Error::VertexIndexOutOfRange`], [`Error::DegeneratePolygon`] or
    /// [`Error::NonPlanarPolygon`], naming the vertex or element; [`Error::ObjectTooLarge`] past
    /// [`Object::MAX_VERTICES`], [`Object::MAX_ELEMENTS`] or [`Object::MAX_CORNERS`] (checked
    /// before the object's own buffers grow past them).
    pub fn new<P: AsRef<[u32]>>(
        positions: impl IntoIterator<Item = impl Into<Vec3>>,
        polygons: impl IntoIterator<Item = P>,
        material: Material,
    ) -> Result<Self> {
        let positions = positions.into_iter();
        let too_many = |count| Error::ObjectTooLarge {
            what: "vertices",
            count,
            max: Self::MAX_VERTICES,
        };
        let announced = exact_len(&positions);
        if let Some(n) = announced.filter(|&n| n > Self::MAX_VERTICES) {
            return Err(too_many(n));
        }
        // At most one past the cap is taken, so an endless list fails rather than fills memory;
        // a `Vec` of glam or mint vectors is converted in place.
        let positions: Vec<Vec3> = positions
            .take(Self::MAX_VERTICES.saturating_add(1))
            .map(Into::into)
            .collect();
        if positions.is_empty() {
            return Err(Error::EmptyObject { what: "vertices" });
        }
        if positions.len() > Self::MAX_VERTICES {
            return Err(too_many(positions.len()));
        }
        for (index, &p) in positions.iter().enumerate() {
            check_finite3(p, || Error::NonFiniteVertex {
                what: "position",
                index,
                value: p.to_array(),
            })?;
        }
        let polygons = polygons.into_iter();
        // Sized for the polygons announced (as triangles): the buffers grow once, not by
        // doubling, for a mesh handed over as a `Vec`.
        let announced = polygons.size_hint().0.min(Self::MAX_ELEMENTS);
        let mut indices = Vec::with_capacity(3 * announced);
        let mut projected = Vec::with_capacity(3 * announced);
        let mut elements = Vec::with_capacity(announced);
        let mut corners = Vec::new();
        for (element, polygon) in polygons.enumerate() {
            let polygon = polygon.as_ref();
            if element >= Self::MAX_ELEMENTS {
                return Err(Error::ObjectTooLarge {
                    what: "elements",
                    count: element + 1,
                    max: Self::MAX_ELEMENTS,
                });
            }
            if indices.len() + polygon.len() > Self::MAX_CORNERS {
                return Err(Error::ObjectTooLarge {
                    what: "element corners",
                    count: indices.len() + polygon.len(),
                    max: Self::MAX_CORNERS,
                });
            }
            corners.clear();
            for &index in polygon {
                let p = positions
                    .get(index as usize)
                    .ok_or(Error::VertexIndexOutOfRange {
                        element,
                        index,
                        vertex_count: positions.len(),
                    })?;
                corners.push(*p);
            }
            let start = u32::try_from(indices.len()).expect("MAX_CORNERS < 2^32");
            let e = Element::new(element, start, &corners)?;
            let axis = e.dominant_axis();
            indices.extend_from_slice(polygon);
            projected.extend(corners.iter().map(|&c| project(c, axis)));
            elements.push(e);
        }
        if elements.is_empty() {
            return Err(Error::EmptyObject { what: "elements" });
        }
        let normals = vertex_normals(&positions, &indices, &elements);
        let bounds = Aabb::from_points(positions.iter().copied());
        let mut object = Self {
            positions,
            normals,
            colours: None,
            indices,
            projected,
            elements,
            material,
            bounds,
            mapping: None,
            name: None,
        };
        if object.material.is_receiver() {
            object.mapping = Some(Arc::new(ExtentsMapping::new(&object)));
        }
        Ok(object)
    }
}
