//! OBJ files with their MTL materials, through `tobj`.

use std::cell::RefCell;
use std::io::Cursor;
use std::path::{Path, PathBuf};

use glam::{Vec2, Vec3};

use super::build::RawMesh;
use super::files::Files;
use super::materials::Mtl;
use super::{LoadOptions, Mesh, load_error};
use crate::error::{Error, Result};
use crate::scene::Material;

/// Loads the meshes of an OBJ file and the materials of the MTL files it names (`mtllib`,
/// relative to the OBJ file, and only inside its folder or an allowed root: see
/// [`LoadOptions`](LoadOptions#what-a-scene-file-may-reach-and-how-much)), one [`Mesh`] per
/// object or group (`o`, `g`) and material (`usemtl`), in the file's order.
///
/// Polygons are kept as the crate's [`Element`](crate::scene::Element) polygons where they are
/// planar; one of four or more corners off its plane is split into the fan of triangles from
/// its first corner. A vertex that faces use with different texture coordinates or normals
/// becomes one vertex per combination, so that texture coordinates and normals are per vertex.
/// The file is read as Y-up (the convention) and turned into the world of
/// [`LoadOptions::up_axis`]; `vt` is bottom-up already, as the crate's `v` is. Normals (`vn`)
/// are used when every vertex has one. Points and lines are left out. Materials map as the
/// table of [`crate::scene::load`] says; a mesh without one, or naming one the MTL files do not
/// define, is a white Lambertian receiver. The file's one set of texture coordinates (`vt`) is
/// set 0 of [`LoadOptions::texcoord_set`], read as the receivers' lightmaps.
///
/// # Errors
/// [`Error::Load`] if the file or an MTL file it names cannot be read or parsed, an `mtllib`
/// name leads outside the scene file's folder and the allowed roots or to something other than
/// a regular file (naming it), the files come to more than [`LoadOptions::max_bytes`], the
/// meshes to more elements or vertices than [`LoadOptions::max_elements`] or
/// [`LoadOptions::max_vertices`] (the faces, counted before the file is parsed, to more than
/// `max_elements` or their corners to more than four times it), an MTL value is invalid (naming the material), or the file has
/// no faces; errors about a mesh's geometry (past the [`Object`](crate::scene::Object) caps
/// among them) or, with [`LoadOptions::strict_uv_lightmaps`], its lightmap are
/// [`Error::InObject`]s naming it; a receiver without the set [`LoadOptions::texcoord_set`]
/// asks for is an [`Error::Load`] naming it.
pub fn load_obj(path: impl AsRef<Path>, options: &LoadOptions) -> Result<Vec<Mesh>> {
    let path = path.as_ref();
    let files = Files::new(path, options);
    let bytes = files.read_scene()?;
    check_faces(path, &bytes, options)?;
    // tobj's material loader cannot return our error: it is kept here, with its file.
    let mtl_failure: RefCell<Option<Error>> = RefCell::new(None);
    let mtl_files: RefCell<Vec<PathBuf>> = RefCell::new(Vec::new());
    let tobj_options = tobj::LoadOptions {
        single_index: true,
        triangulate: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, materials) = tobj::load_obj_buf(&mut Cursor::new(bytes), &tobj_options, |name| {
        // Confined as every file a scene names is (`Files::resolve`), and within the budget.
        let parsed = files
            .resolve("mtllib", &name.to_string_lossy())
            .and_then(|file| {
                mtl_files.borrow_mut().push(file.clone());
                let text = checked_mtl(&file, files.read_named(&file, None)?)?;
                tobj::load_mtl_buf(&mut Cursor::new(text))
                    .map_err(|e| load_error(&file, format!("not a valid MTL file: {e}")))
            });
        parsed.map_err(|e| {
            mtl_failure.borrow_mut().get_or_insert(e);
            tobj::LoadError::GenericFailure
        })
    })
    .map_err(|e| load_error(path, format!("not a valid OBJ file: {e}")))?;
    if let Some(e) = mtl_failure.into_inner() {
        return Err(e);
    }
    let materials =
        materials.map_err(|e| load_error(path, format!("its materials failed: {e}")))?;
    // The MTL file a material came from, where the OBJ file names one.
    let mtl_files = mtl_files.into_inner();
    let mtl_file = match &mtl_files[..] {
        [one] => one.clone(),
        _ => path.to_path_buf(),
    };
    let mapped = materials
        .iter()
        .map(|m| {
            mtl_material(m)
                .map_err(|e| load_error(&mtl_file, format!("material \"{}\": {e}", m.name)))
        })
        .collect::<Result<Vec<_>>>()?;
    let mut meshes = Vec::with_capacity(models.len());
    for model in models {
        if model.mesh.indices.is_empty() {
            continue;
        }
        let material_id = model.mesh.material_id.filter(|&i| i < mapped.len());
        let raw = raw_mesh(
            path,
            options,
            model,
            material_id.map_or_else(Material::receiver, |i| mapped[i].clone()),
            material_id.map(|i| materials[i].name.clone()),
        )?;
        meshes.push(raw.into_mesh(options, &files)?);
    }
    if meshes.is_empty() {
        return Err(load_error(path, "the file has no faces"));
    }
    Ok(meshes)
}

/// The file's faces (`f` lines of three corners or more) within the budget of elements, and
/// their corners within four per element of it, counted in the text before `tobj` parses it
/// (and allocates for every face and corner). Each face makes one element at least, so a file
/// refused here could not load.
fn check_faces(path: &Path, bytes: &[u8], options: &LoadOptions) -> Result<()> {
    let (mut faces, mut corners) = (0usize, 0usize);
    for line in bytes.split(|&b| b == b'\n') {
        let mut words = line
            .split(u8::is_ascii_whitespace)
            .filter(|w| !w.is_empty());
        if words.next() == Some(b"f") {
            let count = words.count();
            if count >= 3 {
                faces += 1;
                corners += count;
            }
        }
    }
    let max = options.max_elements;
    if faces > max {
        return Err(load_error(
            path,
            format!(
                "the file has {faces} faces, past the budget of {max} elements \
                 (LoadOptions::max_elements)"
            ),
        ));
    }
    if corners > max.saturating_mul(4) {
        return Err(load_error(
            path,
            format!(
                "the file's faces have {corners} corners, past four per element of the budget \
                 of {max} elements (LoadOptions::max_elements)"
            ),
        ));
    }
    Ok(())
}

/// A `tobj` model as plain lists.
fn raw_mesh(
    path: &Path,
    options: &LoadOptions,
    model: tobj::Model,
    material: Material,
    material_name: Option<String>,
) -> Result<RawMesh> {
    let mesh = model.mesh;
    let name = if model.name.is_empty() || model.name == "unnamed_object" {
        "unnamed".to_owned()
    } else {
        model.name
    };
    let vertices = mesh.positions.len() / 3;
    let positions: Vec<Vec3> = mesh
        .positions
        .chunks_exact(3)
        .map(Vec3::from_slice)
        .collect();
    let normals = (mesh.normals.len() == 3 * vertices)
        .then(|| mesh.normals.chunks_exact(3).map(Vec3::from_slice).collect());
    // The file's one set, `vt`, is set 0: another asked for is one the file lacks.
    let (set, asked) = options.lightmap_set(|n| n == 0 && !mesh.texcoords.is_empty());
    let asked_set = asked.then(|| match set {
        0 => "texture coordinates (`vt`)".to_owned(),
        n => format!("texture coordinate set {n} (an OBJ file has one, set 0: its `vt`)"),
    });
    let uvs = match mesh.texcoords.len() {
        _ if set != 0 => None,
        0 => None,
        n if n == 2 * vertices => Some(
            mesh.texcoords
                .chunks_exact(2)
                .map(Vec2::from_slice)
                .collect(),
        ),
        n => {
            return Err(load_error(
                path,
                format!(
                    "mesh \"{name}\" has {} texture coordinates for {vertices} vertices: some \
                     faces have them and some do not",
                    n / 2
                ),
            ));
        }
    };
    let mut polygons = Vec::new();
    if mesh.face_arities.is_empty() {
        polygons.extend((0..mesh.indices.len() / 3).map(|t| 3 * t..3 * t + 3));
    } else {
        let mut start = 0;
        for &arity in &mesh.face_arities {
            polygons.push(start..start + arity as usize);
            start += arity as usize;
        }
    }
    Ok(RawMesh {
        name,
        positions,
        normals,
        uvs,
        asked_set,
        indices: mesh.indices,
        polygons,
        material,
        material_name,
    })
}

/// An MTL material mapped (see [`Mtl::material`]).
fn mtl_material(m: &tobj::Material) -> Result<Material> {
    let transmission_filter = match m.unknown_param.get("Tf") {
        None => None,
        Some(text) => Some(parse_colour(text).ok_or_else(|| Error::InvalidOption {
            name: "Tf",
            value: f64::NAN,
            reason: "Tf must be one number or three (r g b); spectral and CIE XYZ forms are not read",
        })?),
    };
    // `Tr` is the transparency some exporters write instead of `d`: `d = 1 - Tr`.
    let transparency = match m.unknown_param.get("Tr") {
        None => None,
        Some(text) => Some(
            text.trim()
                .parse::<f32>()
                .map_err(|_| Error::InvalidOption {
                    name: "Tr",
                    value: f64::NAN,
                    reason: "Tr must be one number",
                })?,
        ),
    };
    Mtl {
        diffuse: m.diffuse.map(Vec3::from_array),
        ior: m.optical_density,
        illum: m.illumination_model,
        dissolve: m.dissolve.or(transparency.map(|t| 1.0 - t)),
        transmission_filter,
    }
    .material()
}

/// The MTL text with its colours (`Ka`, `Kd`, `Ks`, `Ke`) in the three-number form `tobj`
/// reads: one number is a grey (`Kd 0.5`, which MTL allows) written three times; none or two is
/// an error naming the line (`tobj` itself would panic on them).
fn checked_mtl(path: &Path, bytes: Vec<u8>) -> Result<Vec<u8>> {
    let text = String::from_utf8(bytes).map_err(|_| load_error(path, "not UTF-8 text"))?;
    let mut out = String::with_capacity(text.len() + 64);
    for (number, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        let key = words.next();
        let rest: Vec<&str> = words.collect();
        let numbers = rest.iter().all(|w| w.parse::<f32>().is_ok());
        match key {
            Some(key @ ("Ka" | "Kd" | "Ks" | "Ke")) if numbers => match rest[..] {
                [grey] => out.push_str(&format!("{key} {grey} {grey} {grey}")),
                [_, _, _, ..] => out.push_str(line),
                _ => {
                    return Err(load_error(
                        path,
                        format!(
                            "line {}: {key} needs one number or three (r g b)",
                            number + 1
                        ),
                    ));
                }
            },
            _ => out.push_str(line),
        }
        out.push('\n');
    }
    Ok(out.into_bytes())
}

/// One number (grey) or three, as MTL colours are written.
fn parse_colour(text: &str) -> Option<Vec3> {
    let values: Vec<f32> = text
        .split_whitespace()
        .map(str::parse)
        .collect::<std::result::Result<_, _>>()
        .ok()?;
    match values[..] {
        [grey] => Some(Vec3::splat(grey)),
        [r, g, b] => Some(Vec3::new(r, g, b)),
        _ => None,
    }
}
