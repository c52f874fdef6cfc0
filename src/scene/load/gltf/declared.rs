//! The sizes a glTF primitive declares, checked before anything of it is read: each accessor it
//! reads of a type glTF allows for it, with one entry per vertex and a sparse block no longer
//! than itself, and the primitive within the caps of an [`Object`].

use std::path::Path;

use ::gltf::Semantic;
use ::gltf::accessor::{DataType, Dimensions};
use ::gltf::mesh::Mode;

use super::{lightmap_set, makes_triangles};
use crate::error::{Error, Result};
use crate::scene::Object;
use crate::scene::load::{LoadOptions, load_error};

/// The most elements and vertices a primitive makes, from the counts its accessors declare,
/// with every accessor it reads checked to be of a type glTF allows for it and within the
/// caps of an [`Object`]: nothing of the primitive is read or allocated yet. Points and lines
/// make none.
pub(super) fn declared_size(
    path: &Path,
    primitive: &::gltf::Primitive<'_>,
    name: &str,
    options: &LoadOptions,
) -> Result<(usize, usize)> {
    let mode = primitive.mode();
    if !makes_triangles(mode) {
        return Ok((0, 0));
    }
    let checks = Checks { path, name };
    let vertices = checks.positions(primitive)?;
    checks.normals(primitive, vertices)?;
    checks.uvs(primitive, vertices, lightmap_set(primitive, options).0)?;
    let corners = checks.corners(primitive, vertices)?;
    let elements = match mode {
        Mode::Triangles => corners / 3,
        _ => corners.saturating_sub(2),
    };
    if elements > Object::MAX_ELEMENTS {
        return Err(checks.too_large("elements", elements, Object::MAX_ELEMENTS));
    }
    Ok((elements, vertices))
}

/// The checks of one primitive's accessors; their errors name the file and the mesh.
struct Checks<'a> {
    path: &'a Path,
    name: &'a str,
}

impl Checks<'_> {
    /// The error for accessor `accessor` of attribute `what`, not of the `required` type.
    fn wrong(&self, what: &str, accessor: &::gltf::Accessor<'_>, required: &str) -> Error {
        load_error(
            self.path,
            format!(
                "mesh \"{}\": its {what} (accessor {}) {}; glTF requires {required}",
                self.name,
                accessor.index(),
                describe(accessor)
            ),
        )
    }

    /// The error for `count` of `what`, past the cap `max`.
    fn too_large(&self, what: &'static str, count: usize, max: usize) -> Error {
        Error::in_object(Some(self.name), Error::ObjectTooLarge { what, count, max })
    }

    /// A sparse block lists at most as many entries as its accessor has.
    fn sparse_fits(&self, what: &str, accessor: &::gltf::Accessor<'_>) -> Result<()> {
        match accessor.sparse() {
            Some(sparse) if sparse.count() > accessor.count() => Err(load_error(
                self.path,
                format!(
                    "mesh \"{}\": its {what} (accessor {}) has a sparse block of {} entries for \
                     {} elements",
                    self.name,
                    accessor.index(),
                    sparse.count(),
                    accessor.count()
                ),
            )),
            _ => Ok(()),
        }
    }

    /// The attributes read have one entry per vertex, as glTF requires.
    fn same_count(
        &self,
        what: &str,
        accessor: &::gltf::Accessor<'_>,
        vertices: usize,
    ) -> Result<()> {
        if accessor.count() == vertices {
            self.sparse_fits(what, accessor)
        } else {
            Err(load_error(
                self.path,
                format!(
                    "mesh \"{}\": its {what} (accessor {}) has {} entries for {vertices} \
                     vertices",
                    self.name,
                    accessor.index(),
                    accessor.count()
                ),
            ))
        }
    }

    /// The primitive's vertex count, from its `POSITION` accessor: present, FLOAT VEC3, within
    /// [`Object::MAX_VERTICES`].
    fn positions(&self, primitive: &::gltf::Primitive<'_>) -> Result<usize> {
        let Some(positions) = primitive.get(&Semantic::Positions) else {
            return Err(load_error(
                self.path,
                format!("mesh \"{}\" has no positions", self.name),
            ));
        };
        if (positions.data_type(), positions.dimensions()) != (DataType::F32, Dimensions::Vec3)
            || positions.normalized()
        {
            return Err(self.wrong("POSITION", &positions, "FLOAT VEC3"));
        }
        self.sparse_fits("POSITION", &positions)?;
        let vertices = positions.count();
        if vertices > Object::MAX_VERTICES {
            return Err(self.too_large("vertices", vertices, Object::MAX_VERTICES));
        }
        Ok(vertices)
    }

    /// The primitive's `NORMAL`, if any: FLOAT VEC3, one per vertex.
    fn normals(&self, primitive: &::gltf::Primitive<'_>, vertices: usize) -> Result<()> {
        if let Some(normals) = primitive.get(&Semantic::Normals) {
            if (normals.data_type(), normals.dimensions()) != (DataType::F32, Dimensions::Vec3)
                || normals.normalized()
            {
                return Err(self.wrong("NORMAL", &normals, "FLOAT VEC3"));
            }
            self.same_count("NORMAL", &normals, vertices)?;
        }
        Ok(())
    }

    /// The primitive's `TEXCOORD_{set}`, if any: FLOAT, or normalized UNSIGNED_BYTE or
    /// UNSIGNED_SHORT, VEC2, one per vertex.
    fn uvs(&self, primitive: &::gltf::Primitive<'_>, vertices: usize, set: u32) -> Result<()> {
        if let Some(uvs) = primitive.get(&Semantic::TexCoords(set)) {
            let allowed = uvs.dimensions() == Dimensions::Vec2
                && match uvs.data_type() {
                    DataType::F32 => !uvs.normalized(),
                    DataType::U8 | DataType::U16 => uvs.normalized(),
                    _ => false,
                };
            if !allowed {
                return Err(self.wrong(
                    &format!("TEXCOORD_{set}"),
                    &uvs,
                    "FLOAT, or normalized UNSIGNED_BYTE or UNSIGNED_SHORT, VEC2",
                ));
            }
            self.same_count(&format!("TEXCOORD_{set}"), &uvs, vertices)?;
        }
        Ok(())
    }

    /// The primitive's corner count: its indices' (unsigned integer scalars, within
    /// [`Object::MAX_CORNERS`]), or one per vertex without them.
    fn corners(&self, primitive: &::gltf::Primitive<'_>, vertices: usize) -> Result<usize> {
        let Some(indices) = primitive.indices() else {
            return Ok(vertices);
        };
        let allowed = indices.dimensions() == Dimensions::Scalar
            && !indices.normalized()
            && matches!(
                indices.data_type(),
                DataType::U8 | DataType::U16 | DataType::U32
            );
        if !allowed {
            return Err(self.wrong(
                "indices",
                &indices,
                "UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT SCALAR",
            ));
        }
        self.sparse_fits("indices", &indices)?;
        if indices.count() > Object::MAX_CORNERS {
            return Err(self.too_large("element corners", indices.count(), Object::MAX_CORNERS));
        }
        Ok(indices.count())
    }
}

/// An accessor's type as glTF names it: `UNSIGNED_BYTE SCALAR`, `normalized UNSIGNED_SHORT
/// VEC2`.
fn describe(accessor: &::gltf::Accessor<'_>) -> String {
    let component = match accessor.data_type() {
        DataType::I8 => "BYTE",
        DataType::U8 => "UNSIGNED_BYTE",
        DataType::I16 => "SHORT",
        DataType::U16 => "UNSIGNED_SHORT",
        DataType::U32 => "UNSIGNED_INT",
        DataType::F32 => "FLOAT",
    };
    let dimensions = match accessor.dimensions() {
        Dimensions::Scalar => "SCALAR",
        Dimensions::Vec2 => "VEC2",
        Dimensions::Vec3 => "VEC3",
        Dimensions::Vec4 => "VEC4",
        Dimensions::Mat2 => "MAT2",
        Dimensions::Mat3 => "MAT3",
        Dimensions::Mat4 => "MAT4",
    };
    let normalized = if accessor.normalized() {
        "normalized "
    } else {
        ""
    };
    format!("is {normalized}{component} {dimensions}")
}
