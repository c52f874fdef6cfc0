//! What both loaders share: a file's mesh, read into plain lists, made an object of the world
//! asked for.

use std::ops::Range;
use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::files::Files;
use super::{LoadOptions, Mesh, load_error};
use crate::error::{Error, Result};
use crate::scene::{Element, Material, Object, UvMapping};

/// A mesh as a file gives it, in the file's Y-up world (node transforms applied).
pub(super) struct RawMesh {
    pub name: String,
    pub positions: Vec<Vec3>,
    /// Per vertex, if the file has them.
    pub normals: Option<Vec<Vec3>>,
    /// Per vertex, in the crate's convention (`v` up from the bottom row): the set read as the
    /// lightmap.
    pub uvs: Option<Vec<Vec2>>,
    /// The set asked for by [`LoadOptions::texcoord_set`] as the file names it
    /// (`TEXCOORD_1`), if one was: a receiver without `uvs` is then an error.
    pub asked_set: Option<String>,
    /// The vertex indices of every polygon, one after another.
    pub indices: Vec<u32>,
    /// Each polygon's range in `indices`.
    pub polygons: Vec<Range<usize>>,
    pub material: Material,
    pub material_name: Option<String>,
}

impl RawMesh {
    /// The mesh made an object: turned into the world of `options`, its non-planar polygons
    /// split into the fan of triangles of their corners, degenerate ones left out if asked, its
    /// material overridden if asked, its texture coordinates as a receiver's lightmap if asked
    /// (and if they make one, unless the options are strict). Its elements and vertices are
    /// counted against the load's budget before the object is built. Every error names the
    /// mesh.
    pub fn into_mesh(self, options: &LoadOptions, files: &Files<'_>) -> Result<Mesh> {
        let Self {
            name,
            mut positions,
            mut normals,
            uvs,
            asked_set,
            indices,
            polygons,
            material,
            material_name,
        } = self;
        let named = |e: Error| Error::in_object(Some(&name), e);
        if let Some(uvs) = &uvs
            && uvs.len() != positions.len()
        {
            return Err(named(Error::AttributeCount {
                what: "texture coordinates",
                got: uvs.len(),
                expected: positions.len(),
            }));
        }
        let up = options.up_axis;
        for p in &mut positions {
            *p = up.from_y_up(*p);
        }
        for n in normals.iter_mut().flatten() {
            *n = up.from_y_up(*n);
        }
        let (indices, polygons) =
            planar_polygons(&positions, &indices, &polygons, options.drop_degenerate);
        files.charge_mesh(&name, polygons.len(), positions.len())?;
        // Receivers bake light only unless asked to keep their colours.
        let material = match material {
            Material::Receiver(_) if !options.keep_albedo => Material::receiver(),
            other => other,
        };
        let material = match &options.material_override {
            Some(choose) => choose(&name, material).map_err(named)?,
            None => material,
        };
        let mut object = Object::named(
            name.clone(),
            positions,
            polygons.iter().map(|r| &indices[r.clone()]),
            material,
        )?;
        if let Some(normals) = normals {
            object = object.with_normals(normals)?;
        }
        if let Some(set) = asked_set
            && uvs.is_none()
            && options.uv_lightmaps
            && object.material().is_receiver()
        {
            return Err(load_error(
                files.path(),
                format!(
                    "mesh \"{name}\" is a receiver without {set}, the texture coordinate set \
                     LoadOptions::texcoord_set asks for as its lightmap: ask for a set it has, or \
                     leave the default (TEXCOORD_1 where a mesh has it, else TEXCOORD_0)"
                ),
            ));
        }
        let mut uv_lightmap_refused = None;
        if let Some(uvs) = &uvs
            && options.uv_lightmaps
            && object.material().is_receiver()
        {
            match UvMapping::per_vertex(&object, uvs.iter().copied()) {
                Ok(mapping) => object = object.with_mapping(Arc::new(mapping)),
                // Coordinates laid out for a texture, not a lightmap: the default mapping stays.
                Err(e)
                    if !options.strict_uv_lightmaps
                        && matches!(
                            e.without_object(),
                            Error::InvalidUvs { .. } | Error::OverlappingUvs { .. }
                        ) =>
                {
                    uv_lightmap_refused = Some(e.without_object().to_string());
                }
                Err(e) => return Err(named(e)),
            }
        }
        Ok(Mesh {
            name,
            object,
            uvs,
            material_name,
            uv_lightmap_refused,
        })
    }
}

/// The polygons as the object takes them, as a new list of indices and each one's range in
/// it: each planar one kept, each of four or more corners off its plane ([`Element`]'s
/// planarity) split into the fan of triangles from its first corner, and, if `drop_degenerate`,
/// those of no area left out. Any other fault is kept for [`Object::new`] to report with its
/// element.
fn planar_polygons(
    positions: &[Vec3],
    indices: &[u32],
    polygons: &[Range<usize>],
    drop_degenerate: bool,
) -> (Vec<u32>, Vec<Range<usize>>) {
    let mut out = Vec::with_capacity(indices.len());
    let mut ranges = Vec::with_capacity(polygons.len());
    let mut keep = |out: &mut Vec<u32>, polygon: &[u32]| {
        ranges.push(out.len()..out.len() + polygon.len());
        out.extend_from_slice(polygon);
    };
    let mut corners = Vec::new();
    for range in polygons {
        let polygon = &indices[range.clone()];
        if polygon.len() == 3 && !drop_degenerate {
            keep(&mut out, polygon);
            continue;
        }
        corners.clear();
        corners.extend(polygon.iter().filter_map(|&i| positions.get(i as usize)));
        if corners.len() != polygon.len() {
            keep(&mut out, polygon); // an index out of range: the object reports it
            continue;
        }
        match Element::new(0, 0, &corners) {
            Err(Error::NonPlanarPolygon { .. }) => {
                for k in 1..polygon.len() - 1 {
                    let fan = [polygon[0], polygon[k], polygon[k + 1]];
                    let triangle = fan.map(|i| positions[i as usize]);
                    if !(drop_degenerate && Element::new(0, 0, &triangle).is_err()) {
                        keep(&mut out, &fan);
                    }
                }
            }
            Err(Error::DegeneratePolygon { .. }) if drop_degenerate => {}
            _ => keep(&mut out, polygon),
        }
    }
    (out, ranges)
}
