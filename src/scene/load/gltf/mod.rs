//! glTF 2.0 files (`.gltf` with its buffers, `.glb`), through `gltf`.

mod buffers;
mod declared;
mod lights;

use std::path::Path;

use glam::{Mat3, Mat4, Vec2, Vec3};

use super::build::RawMesh;
use super::files::Files;
use super::materials::Pbr;
use super::{LoadOptions, LoadedScene, Mesh, load_error};
use crate::error::{Error, Result};
use crate::scene::Material;
#[cfg(doc)]
use crate::scene::{DirectionalLight, Object, PointLight, SpotLight, load::LoadedLight};
use declared::declared_size;
use lights::{LightInstance, light_name, loaded_lights, too_many_lights};

/// Loads the meshes of a glTF 2.0 file: the [`LoadedScene::meshes`] of
/// [`load_gltf_scene`], which says how they are read; its lights are left out.
///
/// # Errors
/// Those of [`load_gltf_scene`].
pub fn load_gltf(path: impl AsRef<Path>, options: &LoadOptions) -> Result<Vec<Mesh>> {
    load_gltf_scene(path, options).map(|scene| scene.meshes)
}

/// Loads the meshes and the punctual lights of a glTF 2.0 file, `.gltf` (its buffers in `.bin`
/// files beside it, or in its folder or an allowed root, see
/// [`LoadOptions`](LoadOptions#what-a-scene-file-may-reach-and-how-much); or in `data:` URIs)
/// or `.glb`: one [`Mesh`] per node and triangle primitive of the default scene
/// (the first scene if none is the default; every root node if the file has no scene), in
/// world space, each node's transform applied through its parents', and one [`LoadedLight`]
/// per node of that scene with a `KHR_lights_punctual` light, in the same order of nodes.
///
/// The file is Y-up (glTF's specification) and turned into the world of
/// [`LoadOptions::up_axis`]. Triangle strips and fans become triangles; points and lines are
/// left out. A node whose transform mirrors (a negative determinant) has its triangles' windings
/// turned back, as glTF says, so they still face their front. Normals (`NORMAL`) are used when
/// present, carried by the inverse transpose of the node's transform. One set of texture
/// coordinates is read per primitive, the receiver's lightmap: `TEXCOORD_1` where the primitive
/// has it and `TEXCOORD_0` otherwise (engines bake lightmaps into the second set), or the set
/// of [`LoadOptions::texcoord_set`]; with `v` flipped (`1 - v`), glTF's running down from the
/// top and the crate's up from the bottom. Receivers are white unless
/// [`LoadOptions::keep_albedo`] keeps their base colour. Materials map as the table of
/// [`crate::scene::load`] says. Skins and morph targets are not applied: meshes load in their
/// rest pose.
///
/// # Lights
/// glTF's lights are photometric, the crate's radiometric per RGB channel, and the loader
/// converts them by one luminous efficacy, [`LoadOptions::lumens_per_watt`] (default
/// [`LoadOptions::DEFAULT_LUMENS_PER_WATT`], 683 lm/W, the efficacy of light of 555 nm, the
/// definition of the candela). glTF's `color` is linear RGB scaling the photometric intensity
/// per channel, so each channel of the crate's light is `color * intensity / lumens_per_watt`:
///
/// | glTF light | becomes |
/// | --- | --- |
/// | `point`, `intensity` in candela (lm/sr) | [`PointLight`] at the node's origin, radiant intensity `color * intensity / lumens_per_watt` W/sr |
/// | `spot`, in candela | [`SpotLight`] as the point, its axis the node's -Z axis carried by its transform (normalised), its angles `innerConeAngle` and `outerConeAngle` (glTF's defaults 0 and pi/4) |
/// | `directional`, `intensity` in lux (lm/m^2) | [`DirectionalLight`] travelling along the node's -Z axis, irradiance `color * intensity / lumens_per_watt` W/m^2 |
///
/// ```
/// # fn main() -> caustics::Result<()> {
/// use caustics::scene::{Light, load::{self, LoadOptions}};
/// use glam::Vec3;
/// let dir = std::env::temp_dir().join(format!("caustics-lights-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let path = dir.join("lamp.gltf");
/// // A lamp of 1000 cd, orange, 3 m above the origin of a Y-up file.
/// std::fs::write(&path, r#"{"asset": {"version": "2.0"},
///     "extensionsUsed": ["KHR_lights_punctual"],
///     "extensions": {"KHR_lights_punctual": {"lights": [
///         {"name": "Lamp", "type": "point", "intensity": 1000, "color": [1, 0.5, 0.25]}]}},
///     "nodes": [{"translation": [0, 3, 0], "extensions": {"KHR_lights_punctual": {"light": 0}}}]
/// }"#).unwrap();
/// let scene = load::load_gltf_scene(&path, &LoadOptions::default())?;
/// assert_eq!(scene.lights[0].name, "Lamp");
/// let Light::Point(lamp) = scene.lights[0].light else { unreachable!() };
/// // 3 m up in the crate's Z-up world; 1000 cd / 683 lm/W, times the colour, in W/sr.
/// assert_eq!(lamp.position(), Vec3::new(0.0, 0.0, 3.0));
/// let expected = Vec3::new(1.0, 0.5, 0.25) * (1000.0 / 683.0);
/// assert!((lamp.intensity() - expected).abs().max_element() < 1e-6);
/// let (scene, ids) = scene.into_scene();
/// assert_eq!((scene.lights().len(), ids.len()), (1, 0));
/// # std::fs::remove_dir_all(&dir).unwrap();
/// # Ok(()) }
/// ```
///
/// So a white light of 683 cd becomes 1 W/sr in each channel; another
/// [`LoadOptions::lumens_per_watt`] scales every light alike. `range` is ignored: the crate's
/// point and spot lights fall off by the inverse square of the distance, as glTF's do without
/// it. A light used by several nodes gives one light per node. A light is named by its own
/// name, else its node's, else `light N` (its index among the file's lights). A file of more
/// than [`LoadOptions::MAX_LIGHTS`] lights, or using lights in more nodes than that, is refused
/// before any is made.
///
/// The file's declared sizes are checked before any buffer is read: each accessor a primitive
/// reads must be of the type glTF allows for it (`POSITION` and `NORMAL` FLOAT VEC3,
/// `TEXCOORD_n` FLOAT or normalized UNSIGNED_BYTE or UNSIGNED_SHORT VEC2, indices UNSIGNED_BYTE,
/// UNSIGNED_SHORT or UNSIGNED_INT SCALAR), with one entry per vertex and a sparse block no
/// longer than itself; each primitive within the [`Object`] caps, and the whole scene, each
/// mesh counted once per node that uses it, within [`LoadOptions::max_elements`] and
/// [`LoadOptions::max_vertices`].
///
/// # Errors
/// [`Error::Load`] if the file or a buffer cannot be read, the file is not valid glTF 2.0, a
/// buffer URI leads outside the scene file's folder and the allowed roots or to something other
/// than a regular file (naming the URI), a buffer is shorter than declared, the files come to
/// more than [`LoadOptions::max_bytes`], the scene to more elements or vertices than
/// [`LoadOptions::max_elements`] or [`LoadOptions::max_vertices`], an accessor is of a type glTF
/// does not allow for its attribute (naming it), a primitive has no positions, or its indices
/// do not make whole triangles; errors about a mesh's geometry (past the [`Object`] caps among
/// them), material or, with [`LoadOptions::strict_uv_lightmaps`], lightmap are
/// [`Error::InObject`]s naming it; a receiver without the set [`LoadOptions::texcoord_set`] asks
/// for is an [`Error::Load`] naming it. A light the crate cannot take is an [`Error::Load`] naming
/// it (`light "Spot": ...`): a negative or non-finite intensity or colour, a spot's cone out of
/// the range of [`SpotLight::new`] (an outer angle below [`SpotLight::MIN_OUTER_ANGLE`]), a spot
/// or directional light whose node's transform scales its axis to zero, a position past
/// [`PointLight::MAX_COORDINATE`]; more lights than [`LoadOptions::MAX_LIGHTS`] is an
/// [`Error::Load`] too, and a [`LoadOptions::lumens_per_watt`] not finite and positive an
/// [`Error::InvalidOption`].
pub fn load_gltf_scene(path: impl AsRef<Path>, options: &LoadOptions) -> Result<LoadedScene> {
    let path = path.as_ref();
    let files = Files::new(path, options);
    let bytes = files.read_scene()?;
    let invalid = |e: ::gltf::Error| load_error(path, format!("not a valid glTF 2.0 file: {e}"));
    let ::gltf::Gltf { document, blob } =
        ::gltf::Gltf::from_slice_without_validation(&bytes).map_err(invalid)?;
    let root = document.into_json();
    check_positions(path, &root)?;
    let document = ::gltf::Document::from_json(root).map_err(invalid)?;
    drop(bytes);
    let document = &document;
    let declared_lights = document.lights().map_or(0, |l| l.len());
    if declared_lights > LoadOptions::MAX_LIGHTS {
        return Err(too_many_lights(path, "the file declares", declared_lights));
    }
    let Instances {
        meshes: instances,
        lights,
    } = node_instances(path, document)?;
    check_declared(path, &files, document, &instances, options)?;
    let lights = loaded_lights(path, &lights, options)?;
    let buffers = buffers::load_buffers(&files, document, blob)?;
    let mut meshes = Vec::new();
    for (mesh, world, name) in instances {
        let several = mesh.primitives().len() > 1;
        for primitive in mesh.primitives() {
            let name = if several {
                format!("{name}[{}]", primitive.index())
            } else {
                name.clone()
            };
            if let Some(raw) = raw_mesh(path, &buffers, &primitive, world, name, options)? {
                meshes.push(raw.into_mesh(options, &files)?);
            }
        }
    }
    Ok(LoadedScene { meshes, lights })
}

/// A mesh used by a node: the mesh, the node's world transform and the name it loads under.
type Instance<'a> = (::gltf::Mesh<'a>, Mat4, String);

/// The nodes of the default scene (or the first, or every root node) with a mesh and with a
/// light, each depth first, with its world transform and name.
struct Instances<'a> {
    meshes: Vec<Instance<'a>>,
    lights: Vec<LightInstance<'a>>,
}

/// Every node of the default scene (or the first, or every root node) with a mesh or a light,
/// depth first, with its world transform and name.
///
/// # Errors
/// [`Error::Load`] for a node reached twice (glTF's nodes must form trees), or for lights in
/// more than [`LoadOptions::MAX_LIGHTS`] nodes.
fn node_instances<'a>(path: &Path, document: &'a ::gltf::Document) -> Result<Instances<'a>> {
    let roots: Vec<::gltf::Node<'a>> = match document
        .default_scene()
        .or_else(|| document.scenes().next())
    {
        Some(scene) => scene.nodes().collect(),
        None => {
            let mut child = vec![false; document.nodes().len()];
            for node in document.nodes() {
                for c in node.children() {
                    child[c.index()] = true;
                }
            }
            document.nodes().filter(|n| !child[n.index()]).collect()
        }
    };
    // Depth first, without recursion; each node once (a node reached twice would make the
    // hierarchy a graph, which glTF forbids, and could loop).
    let mut seen = vec![false; document.nodes().len()];
    let mut stack: Vec<(::gltf::Node<'a>, Mat4)> = roots
        .into_iter()
        .rev()
        .map(|n| (n, Mat4::IDENTITY))
        .collect();
    // Every node with a mesh, and every one with a light, in that order, with its world
    // transform and name.
    let mut instances = Instances {
        meshes: Vec::new(),
        lights: Vec::new(),
    };
    while let Some((node, parent)) = stack.pop() {
        if std::mem::replace(&mut seen[node.index()], true) {
            return Err(load_error(
                path,
                format!(
                    "node {} is reached twice: glTF's nodes must form trees",
                    node.index()
                ),
            ));
        }
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        if let Some(mesh) = node.mesh() {
            let name = node
                .name()
                .or(mesh.name())
                .map_or_else(|| format!("mesh {}", mesh.index()), str::to_owned);
            instances.meshes.push((mesh, world, name));
        }
        if let Some(light) = node.light() {
            if instances.lights.len() == LoadOptions::MAX_LIGHTS {
                return Err(too_many_lights(
                    path,
                    "the scene's nodes use",
                    instances.lights.len() + 1,
                ));
            }
            let name = light_name(&light, &node);
            instances.lights.push((light, world, name));
        }
        let children: Vec<_> = node.children().collect();
        stack.extend(children.into_iter().rev().map(|c| (c, world)));
    }
    Ok(instances)
}

/// The whole scene's declared size, each mesh counted once per node that uses it, against
/// the budget of `files` before any buffer is read or any mesh built.
fn check_declared(
    path: &Path,
    files: &Files<'_>,
    document: &::gltf::Document,
    instances: &[Instance<'_>],
    options: &LoadOptions,
) -> Result<()> {
    let mut declared: Vec<Option<(usize, usize)>> = vec![None; document.meshes().len()];
    let (mut elements, mut vertices) = (0usize, 0usize);
    for (mesh, _, name) in instances {
        let size = match declared[mesh.index()] {
            Some(size) => size,
            None => {
                let mut size = (0usize, 0usize);
                for primitive in mesh.primitives() {
                    let (e, v) = declared_size(path, &primitive, name, options)?;
                    size = (size.0.saturating_add(e), size.1.saturating_add(v));
                }
                *declared[mesh.index()].insert(size)
            }
        };
        elements = elements.saturating_add(size.0);
        vertices = vertices.saturating_add(size.1);
        files.check_budget(
            &format!("mesh \"{name}\", counted once per node that uses it"),
            elements,
            vertices,
        )?;
    }
    Ok(())
}

/// Every primitive's `POSITION` names an accessor the file has: `gltf`'s validation indexes it
/// unchecked (and would panic), so this runs before it.
fn check_positions(path: &Path, root: &::gltf::json::Root) -> Result<()> {
    use ::gltf::json::mesh::Semantic;
    use ::gltf::json::validation::Checked;
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            if let Some(index) = primitive
                .attributes
                .get(&Checked::Valid(Semantic::Positions))
                && index.value() >= root.accessors.len()
            {
                return Err(load_error(
                    path,
                    format!(
                        "mesh {m}, primitive {p}: POSITION is accessor {}, but the file has {}",
                        index.value(),
                        root.accessors.len()
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// The texture coordinate set read as `primitive`'s lightmap ([`LoadOptions::texcoord_set`]),
/// and whether it was asked for.
fn lightmap_set(primitive: &::gltf::Primitive<'_>, options: &LoadOptions) -> (u32, bool) {
    options.lightmap_set(|n| primitive.get(&::gltf::Semantic::TexCoords(n)).is_some())
}

/// `true` for the modes that make triangles: lists, strips and fans (not points and lines).
fn makes_triangles(mode: ::gltf::mesh::Mode) -> bool {
    use ::gltf::mesh::Mode;
    matches!(
        mode,
        Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
    )
}

/// A triangle primitive as plain lists in world space (`None` for points and lines).
fn raw_mesh(
    path: &Path,
    buffers: &[Vec<u8>],
    primitive: &::gltf::Primitive<'_>,
    world: Mat4,
    name: String,
    options: &LoadOptions,
) -> Result<Option<RawMesh>> {
    let mode = primitive.mode();
    if !makes_triangles(mode) {
        return Ok(None);
    }
    use ::gltf::Semantic;
    let reader = primitive.reader(|b| buffers.get(b.index()).map(Vec::as_slice));
    // An attribute the primitive names but whose data the reader cannot reach (outside its
    // buffer, of a type glTF does not allow) is an error, not an attribute the file lacks.
    let unreadable = |what: &str| {
        load_error(
            path,
            format!(
                "mesh \"{name}\": its {what} cannot be read (data outside its buffer, or of a type glTF does not allow)"
            ),
        )
    };
    let named = |semantic: Semantic| primitive.get(&semantic).is_some();
    if !named(Semantic::Positions) {
        return Err(load_error(
            path,
            format!("mesh \"{name}\" has no positions"),
        ));
    }
    let positions: Vec<Vec3> = reader
        .read_positions()
        .ok_or_else(|| unreadable("positions"))?
        .map(|p| world.transform_point3(Vec3::from_array(p)))
        .collect();
    let normal_matrix = Mat3::from_mat4(world).inverse().transpose();
    let normals = match reader.read_normals() {
        Some(normals) => Some(
            normals
                .map(|n| (normal_matrix * Vec3::from_array(n)).normalize_or_zero())
                .collect::<Vec<_>>(),
        ),
        None if named(Semantic::Normals) => return Err(unreadable("normals")),
        None => None,
    };
    let (set, asked) = lightmap_set(primitive, options);
    let uvs = match reader.read_tex_coords(set) {
        Some(t) => Some(t.into_f32().map(|[u, v]| Vec2::new(u, 1.0 - v)).collect()),
        None if named(Semantic::TexCoords(set)) => return Err(unreadable("texture coordinates")),
        None => None,
    };
    let corners: Vec<u32> = match reader.read_indices() {
        Some(indices) => indices.into_u32().collect(),
        None if primitive.indices().is_some() => return Err(unreadable("indices")),
        None => (0..u32::try_from(positions.len()).unwrap_or(u32::MAX)).collect(),
    };
    let triangles = world_triangles(path, &name, mode, &corners, world)?;
    let material = primitive.material();
    let mapped = pbr_material(&material).map_err(|e| Error::in_object(Some(&name), e))?;
    let polygons = (0..triangles.len() / 3).map(|t| 3 * t..3 * t + 3).collect();
    Ok(Some(RawMesh {
        name,
        positions,
        normals,
        uvs,
        asked_set: asked.then(|| format!("TEXCOORD_{set}")),
        indices: triangles,
        polygons,
        material: mapped,
        material_name: material.name().map(str::to_owned),
    }))
}

/// The triangles of a primitive of `mode` with `corners`, wound to face their front in the
/// world of the node's transform `world` (turned back where it mirrors, as glTF says).
fn world_triangles(
    path: &Path,
    name: &str,
    mode: ::gltf::mesh::Mode,
    corners: &[u32],
    world: Mat4,
) -> Result<Vec<u32>> {
    let mut triangles = triangles_of(mode, corners).ok_or_else(|| {
        load_error(
            path,
            format!(
                "mesh \"{name}\" has {} indices, which make no whole triangles",
                corners.len()
            ),
        )
    })?;
    if world.determinant() < 0.0 {
        for t in triangles.chunks_exact_mut(3) {
            t.swap(1, 2);
        }
    }
    Ok(triangles)
}

/// The crate's material for a glTF material: its metallic-roughness factors and the
/// transmission, IOR and volume extensions, mapped as [`Pbr::material`] says.
fn pbr_material(material: &::gltf::Material<'_>) -> Result<Material> {
    let pbr = material.pbr_metallic_roughness();
    let base = pbr.base_color_factor();
    Pbr {
        base_colour: Vec3::new(base[0], base[1], base[2]),
        metallic: pbr.metallic_factor(),
        roughness: pbr.roughness_factor(),
        transmission: material.transmission().map(|t| t.transmission_factor()),
        ior: material.ior(),
        attenuation: material.volume().map(|v| {
            (
                Vec3::from_array(v.attenuation_color()),
                v.attenuation_distance(),
            )
        }),
    }
    .material()
}

/// The corners of a primitive's triangles, three by three: a list of triangles as it is, a
/// strip's and a fan's made into triangles (each strip triangle turned to its strip's winding).
/// `None` for a list that is not a whole number of triangles.
fn triangles_of(mode: ::gltf::mesh::Mode, corners: &[u32]) -> Option<Vec<u32>> {
    use ::gltf::mesh::Mode;
    match mode {
        Mode::Triangles => corners.len().is_multiple_of(3).then(|| corners.to_vec()),
        Mode::TriangleStrip => Some(
            (0..corners.len().saturating_sub(2))
                .flat_map(|i| {
                    let [a, b, c] = [corners[i], corners[i + 1], corners[i + 2]];
                    if i.is_multiple_of(2) {
                        [a, b, c]
                    } else {
                        [b, a, c]
                    }
                })
                .collect(),
        ),
        Mode::TriangleFan => Some(
            (1..corners.len().saturating_sub(1))
                .flat_map(|i| [corners[0], corners[i], corners[i + 1]])
                .collect(),
        ),
        _ => Some(Vec::new()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ::gltf::mesh::Mode;

    #[test]
    fn strips_and_fans_become_triangles_of_their_winding() {
        assert_eq!(
            triangles_of(Mode::TriangleStrip, &[0, 1, 2, 3, 4]).unwrap(),
            [0, 1, 2, 2, 1, 3, 2, 3, 4]
        );
        assert_eq!(
            triangles_of(Mode::TriangleFan, &[0, 1, 2, 3]).unwrap(),
            [0, 1, 2, 0, 2, 3]
        );
        assert_eq!(
            triangles_of(Mode::Triangles, &[0, 1, 2]).unwrap(),
            [0, 1, 2]
        );
        assert!(triangles_of(Mode::Triangles, &[0, 1]).is_none());
        assert!(
            triangles_of(Mode::TriangleStrip, &[0, 1])
                .unwrap()
                .is_empty()
        );
    }
}
