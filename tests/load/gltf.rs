//! The glTF loader: pygltflib's GLB, and `.gltf` files of the tests' own (buffers beside them
//! or in data URIs), and the shipped table scene (`tests/data/make_table.py`).

use std::f32::consts::FRAC_PI_2;

use caustics::scene::{Conductor, DirectionalLight, Light, PointLight, SpotLight};
use glam::{Mat4, Quat};

use super::*;

/// The corners of trimesh's unit box, in its order.
fn unit_box() -> Vec<Vec3> {
    (0..8)
        .map(|i| {
            let s = |bit: u32| if i & bit != 0 { 0.5 } else { -0.5 };
            Vec3::new(s(4), s(2), s(1))
        })
        .collect()
}

#[test]
fn a_pygltflib_glb_loads_node_transforms_uvs_and_materials_in_both_up_axes() {
    for up in [UpAxis::Y, UpAxis::Z] {
        let meshes =
            load::load_gltf(data("scene.glb"), &LoadOptions::default().up_axis(up)).unwrap();
        // Depth first from the scene's roots; the unnamed node takes its mesh's name.
        assert_eq!(names(&meshes), ["GlassBox", "Floor", "MirrorMesh"]);

        let floor = mesh(&meshes, "Floor");
        check_floor(floor, up);
        // White by default: the lightmap holds the light alone; the base colour kept when asked.
        assert_eq!(albedo(floor.object.material()), Vec3::ONE);
        let kept = load::load_gltf(
            data("scene.glb"),
            &LoadOptions::default().up_axis(up).keep_albedo(true),
        )
        .unwrap();
        assert!(close(
            albedo(mesh(&kept, "Floor").object.material()),
            Vec3::new(0.8, 0.6, 0.4),
            1e-6
        ));
        assert_eq!(floor.material_name.as_deref(), Some("FloorMat"));
        for n in floor.object.normals() {
            assert!(close(*n, up.up(), 1e-6));
        }

        // The box under its parent: the parent's lift, then its own scale, turn and move.
        let glass = mesh(&meshes, "GlassBox");
        let world = Mat4::from_translation(Vec3::new(0.0, 0.5, 0.0))
            * Mat4::from_scale_rotation_translation(
                Vec3::splat(0.5),
                Quat::from_rotation_y(FRAC_PI_2),
                Vec3::new(1.0, 0.25, 0.0),
            );
        assert_eq!(glass.object.positions().len(), 8);
        for (got, corner) in glass.object.positions().iter().zip(unit_box()) {
            let expected = up.from_y_up(world.transform_point3(corner));
            assert!(close(*got, expected, 1e-6), "{got} against {expected}");
        }
        assert_eq!(glass.object.elements().len(), 12);
        let centre = up.from_y_up(Vec3::new(1.0, 0.75, 0.0));
        for (i, e) in glass.object.elements().iter().enumerate() {
            let corner = glass.object.positions()[glass.object.element_vertices(i)[0] as usize];
            assert!(e.normal().dot(corner - centre) > 0.0, "face {i} faces in");
        }
        let medium = refractive(glass.object.material());
        assert_eq!(medium.ior(), 1.45);
        assert!(close(
            medium.transmittance(),
            Vec3::new(0.9, 1.0, 0.8),
            1e-6
        ));
        // Beer-Lambert: 0.5, 0.8 and 1 of the light kept over 2 units.
        let sigma = Vec3::new(-(0.5f32.ln()), -(0.8f32.ln()), 0.0) / 2.0;
        assert!(
            close(medium.absorption(), sigma, 1e-6),
            "{}",
            medium.absorption()
        );
        assert!(glass.uvs.is_none());

        // Metallic 1, roughness 0.05: a conductor reflecting its base colour head on.
        let mirror = mesh(&meshes, "MirrorMesh");
        let Material::Conductor(gold) = mirror.object.material() else {
            panic!("not a conductor: {:?}", mirror.object.material());
        };
        let reflectance: Vec3 = Conductor::reflectance(gold, 1.0);
        assert!(
            close(reflectance, Vec3::new(0.999, 0.766, 0.336), 1e-3),
            "{reflectance}"
        );
        let b = mirror.object.bounds();
        let (lo, hi) = (
            up.from_y_up(Vec3::new(0.0, 0.0, -1.0)),
            up.from_y_up(Vec3::new(0.5, 0.5, -1.0)),
        );
        assert!(close(b.min, lo.min(hi), 1e-6) && close(b.max, lo.max(hi), 1e-6));
        for e in mirror.object.elements() {
            assert!(close(e.normal(), up.from_y_up(Vec3::Z), 1e-6));
        }
    }
}

/// Standard base64 with padding, for data URIs.
pub(super) fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let n = u32::from(b[0]) << 16 | u32::from(b[1]) << 8 | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[(n >> (18 - 6 * k) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// A glTF file of the tests' own: accessors into one buffer, meshes and nodes as JSON.
#[derive(Default)]
pub(super) struct Gltf {
    pub(super) bin: Vec<u8>,
    pub(super) views: Vec<String>,
    pub(super) accessors: Vec<String>,
    pub(super) meshes: Vec<String>,
    pub(super) nodes: Vec<String>,
    /// `KHR_lights_punctual`'s lights, as JSON.
    pub(super) lights: Vec<String>,
}

impl Gltf {
    pub(super) fn view(&mut self, bytes: &[u8]) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        self.views.push(format!(
            r#"{{"buffer":0,"byteOffset":{},"byteLength":{}}}"#,
            self.bin.len(),
            bytes.len()
        ));
        self.bin.extend_from_slice(bytes);
        self.views.len() - 1
    }

    pub(super) fn vec3(&mut self, values: &[[f32; 3]]) -> usize {
        let bytes: Vec<u8> = values
            .iter()
            .flatten()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let view = self.view(&bytes);
        let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
        for v in values {
            lo = lo.min(Vec3::from_array(*v));
            hi = hi.max(Vec3::from_array(*v));
        }
        self.accessors.push(format!(
            r#"{{"bufferView":{view},"componentType":5126,"count":{},"type":"VEC3","min":{:?},"max":{:?}}}"#,
            values.len(),
            lo.to_array(),
            hi.to_array()
        ));
        self.accessors.len() - 1
    }

    pub(super) fn vec2(&mut self, values: &[[f32; 2]]) -> usize {
        let bytes: Vec<u8> = values
            .iter()
            .flatten()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let view = self.view(&bytes);
        self.accessors.push(format!(
            r#"{{"bufferView":{view},"componentType":5126,"count":{},"type":"VEC2"}}"#,
            values.len()
        ));
        self.accessors.len() - 1
    }

    pub(super) fn indices(&mut self, values: &[u16]) -> usize {
        let bytes: Vec<u8> = values.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes);
        self.accessors.push(format!(
            r#"{{"bufferView":{view},"componentType":5123,"count":{},"type":"SCALAR"}}"#,
            values.len()
        ));
        self.accessors.len() - 1
    }

    /// The JSON with its buffer at `uri`.
    pub(super) fn json(&self, uri: &str) -> String {
        let lights = if self.lights.is_empty() {
            String::new()
        } else {
            format!(
                r#","extensionsUsed":["KHR_lights_punctual"],"extensions":{{"KHR_lights_punctual":{{"lights":[{}]}}}}"#,
                self.lights.join(",")
            )
        };
        format!(
            r#"{{"asset":{{"version":"2.0"}},"buffers":[{{"byteLength":{},"uri":"{uri}"}}],"bufferViews":[{}],"accessors":[{}],"meshes":[{}],"nodes":[{}]{lights}}}"#,
            self.bin.len(),
            self.views.join(","),
            self.accessors.join(","),
            self.meshes.join(","),
            self.nodes.join(",")
        )
    }

    /// Written as `dir/scene.gltf` with `dir/scene.bin`, or with a data URI if `embed`.
    pub(super) fn write(&self, dir: &Path, embed: bool) -> PathBuf {
        let path = dir.join("scene.gltf");
        let json = if embed {
            self.json(&format!(
                "data:application/octet-stream;base64,{}",
                base64(&self.bin)
            ))
        } else {
            std::fs::write(dir.join("scene.bin"), &self.bin).unwrap();
            self.json("scene.bin")
        };
        std::fs::write(&path, json).unwrap();
        path
    }
}

/// A Y-up unit quad facing +y, counter-clockwise from above.
const QUAD: [[f32; 3]; 4] = [
    [0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0],
    [1.0, 0.0, -1.0],
    [0.0, 0.0, -1.0],
];

/// A Y-up quad facing +y with two texture coordinate sets, a mesh of strip, fan and lines, and
/// no scene: every root node is loaded.
pub(super) fn primitives() -> Gltf {
    let mut g = Gltf::default();
    let quad = g.vec3(&QUAD);
    let uv0 = g.vec2(&[[0.0, 1.0], [0.5, 1.0], [0.5, 0.5], [0.0, 0.5]]);
    let uv1 = g.vec2(&[[0.5, 1.0], [1.0, 1.0], [1.0, 0.0], [0.5, 0.0]]);
    let quad_indices = g.indices(&[0, 1, 2, 0, 2, 3]);
    g.meshes.push(format!(
        r#"{{"name":"Quad","primitives":[{{"attributes":{{"POSITION":{quad},"TEXCOORD_0":{uv0},"TEXCOORD_1":{uv1}}},"indices":{quad_indices}}}]}}"#
    ));
    // A strip of 4 vertices (2 triangles), a fan of 5 (3 triangles), lines (left out).
    let strip = g.vec3(&[
        [0.0, 1.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, -1.0],
        [1.0, 1.0, -1.0],
    ]);
    let fan = g.vec3(&[
        [0.0, 2.0, 0.0],
        [1.0, 2.0, 0.0],
        [1.0, 2.0, -1.0],
        [0.0, 2.0, -1.5],
        [-1.0, 2.0, -1.0],
    ]);
    g.meshes.push(format!(
        r#"{{"name":"Strip","primitives":[{{"attributes":{{"POSITION":{strip}}},"mode":5}},{{"attributes":{{"POSITION":{fan}}},"mode":6}},{{"attributes":{{"POSITION":{strip}}},"mode":1}}]}}"#
    ));
    // The quad mirrored in x: its windings are turned back so that it still faces +y.
    g.nodes
        .push(r#"{"name":"Mirrored","mesh":0,"scale":[-1,1,1],"children":[1]}"#.into());
    // A child of the mirrored node, by a matrix (column-major): moved up by 3.
    g.nodes
        .push(r#"{"mesh":1,"matrix":[1,0,0,0, 0,1,0,0, 0,0,1,0, 0,3,0,1]}"#.into());
    g
}

#[test]
fn gltf_files_with_their_buffers_beside_or_embedded_load_alike() {
    let dir = temp_dir("gltf-primitives");
    let file = primitives();
    for embed in [false, true] {
        let path = file.write(&dir, embed);
        let meshes = load::load_gltf(&path, &LoadOptions::default().up_axis(UpAxis::Y)).unwrap();
        assert_eq!(names(&meshes), ["Mirrored", "Strip[0]", "Strip[1]"]);
        let quad = &mesh(&meshes, "Mirrored").object;
        assert_eq!(quad.positions()[1], Vec3::new(-1.0, 0.0, 0.0));
        assert_eq!(quad.elements().len(), 2);
        assert!(quad.elements().iter().all(|e| e.normal() == Vec3::Y));
        // TEXCOORD_1, the lightmap set by default, with v flipped: glTF's v runs down.
        let uvs = mesh(&meshes, "Mirrored").uvs.clone().unwrap();
        assert_eq!(
            uvs,
            [[0.5, 0.0], [1.0, 0.0], [1.0, 1.0], [0.5, 1.0]].map(Vec2::from_array)
        );
        let strip = &mesh(&meshes, "Strip[0]").object;
        assert_eq!(strip.elements().len(), 2);
        // The child under the mirror: x mirrored, then up by 3 of its own.
        assert_eq!(strip.positions()[1], Vec3::new(-1.0, 4.0, 0.0));
        assert!(
            strip.elements().iter().all(|e| e.normal() == Vec3::Y),
            "the strip's windings"
        );
        let fan = &mesh(&meshes, "Strip[1]").object;
        assert_eq!(fan.elements().len(), 3);
        assert!(fan.elements().iter().all(|e| e.normal() == Vec3::Y));
    }
    // The first set, asked for.
    let path = file.write(&dir, false);
    let options = LoadOptions::default().texcoord_set(0).uv_lightmaps(false);
    let meshes = load::load_gltf(&path, &options).unwrap();
    let uvs = mesh(&meshes, "Mirrored").uvs.clone().unwrap();
    assert_eq!(
        uvs,
        [[0.0, 0.0], [0.5, 0.0], [0.5, 0.5], [0.0, 0.5]].map(Vec2::from_array)
    );
    // Z-up: the quad faces +z, its vertex (-1, 0, -1) at (-1, 1, 0).
    let quad = &mesh(&meshes, "Mirrored").object;
    assert!(quad.elements().iter().all(|e| e.normal() == Vec3::Z));
    assert_eq!(quad.positions()[2], Vec3::new(-1.0, 1.0, 0.0));
    // A set the receivers lack: an error naming the first.
    let e = load::load_gltf(&path, &LoadOptions::default().texcoord_set(3)).unwrap_err();
    assert!(
        e.to_string()
            .contains("mesh \"Mirrored\" is a receiver without TEXCOORD_3"),
        "{e}"
    );
    // `load` picks the loader by the extension.
    assert_eq!(load::load(&path, &LoadOptions::default()).unwrap().len(), 3);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn bad_gltf_files_are_load_errors_and_bad_meshes_are_named() {
    let dir = temp_dir("gltf-bad");
    let path = dir.join("scene.gltf");
    std::fs::write(&path, "{ not json").unwrap();
    let e = load::load_gltf(&path, &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(&e, Error::Load { reason, .. } if reason.contains("not a valid glTF")),
        "{e}"
    );
    let e = load::load_gltf(dir.join("none.glb"), &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(&e, Error::Load { reason, .. } if reason.contains("cannot be read")),
        "{e}"
    );

    // Its buffer missing, then shorter than it says.
    let file = primitives();
    let path = file.write(&dir, false);
    std::fs::remove_file(dir.join("scene.bin")).unwrap();
    let e = load::load_gltf(&path, &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(&e, Error::Load { path, .. } if path.ends_with("scene.bin")),
        "{e}"
    );
    std::fs::write(dir.join("scene.bin"), &file.bin[..file.bin.len() / 2]).unwrap();
    let e = load::load_gltf(&path, &LoadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("the scene file says"), "{e}");

    // Indices that make no whole triangles.
    let mut g = Gltf::default();
    let p = g.vec3(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]]);
    let i = g.indices(&[0, 1, 2, 0]);
    g.meshes.push(format!(
        r#"{{"name":"Torn","primitives":[{{"attributes":{{"POSITION":{p}}},"indices":{i}}}]}}"#
    ));
    g.nodes.push(r#"{"mesh":0}"#.into());
    let e = load::load_gltf(g.write(&dir, false), &LoadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("mesh \"Torn\" has 4 indices"), "{e}");

    // POSITION naming an accessor the file does not have.
    let mut g = Gltf::default();
    g.meshes
        .push(r#"{"primitives":[{"attributes":{"POSITION":7}}]}"#.into());
    g.nodes.push(r#"{"mesh":0}"#.into());
    let e = load::load_gltf(g.write(&dir, true), &LoadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("POSITION is accessor 7"), "{e}");

    // A degenerate triangle: the error names the mesh and the element.
    let mut g = Gltf::default();
    let p = g.vec3(&[
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 0.0, -1.0],
        [2.0, 0.0, 0.0],
    ]);
    let i = g.indices(&[0, 1, 2, 0, 1, 3]);
    g.meshes.push(format!(
        r#"{{"primitives":[{{"attributes":{{"POSITION":{p}}},"indices":{i}}}]}}"#
    ));
    g.nodes.push(r#"{"name":"Cup","mesh":0}"#.into());
    let path = g.write(&dir, true);
    let e = load::load_gltf(&path, &LoadOptions::default()).unwrap_err();
    super::assert_cup_element_1_has_no_area(&e);
    let meshes = load::load_gltf(&path, &LoadOptions::default().drop_degenerate(true)).unwrap();
    assert_eq!(meshes[0].object.elements().len(), 1);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_corrupted_or_truncated_glb_is_an_error_or_a_scene_never_a_panic() {
    let dir = temp_dir("gltf-corrupt");
    let original = std::fs::read(data("scene.glb")).unwrap();
    let path = dir.join("corrupt.glb");
    let options = LoadOptions::default().uv_lightmaps(false);
    let mut outcomes = [0usize; 2];
    let mut try_bytes = |bytes: &[u8]| {
        std::fs::write(&path, bytes).unwrap();
        match load::load_gltf(&path, &options) {
            Ok(meshes) => {
                outcomes[0] += 1;
                for m in meshes {
                    assert!(m.object.positions().iter().all(|p| p.is_finite()));
                }
            }
            Err(e) => {
                outcomes[1] += 1;
                assert!(!e.to_string().is_empty());
            }
        }
    };
    for i in (0..original.len()).step_by(3) {
        for value in [0x00, 0xff, original[i] ^ 0x55, b'9'] {
            let mut bytes = original.clone();
            bytes[i] = value;
            try_bytes(&bytes);
        }
    }
    for end in (0..original.len()).step_by(16) {
        try_bytes(&original[..end]);
    }
    // Some changes break the file, and some (in the binary data) leave a scene.
    assert!(outcomes[0] > 0 && outcomes[1] > 0, "{outcomes:?}");
    std::fs::remove_dir_all(dir).unwrap();
}

/// A node using light `light` of the file, with the rest of the node's JSON.
fn light_node(light: usize, rest: &str) -> String {
    format!(r#"{{{rest}"extensions":{{"KHR_lights_punctual":{{"light":{light}}}}}}}"#)
}

/// The primitives' file with four lights in five nodes: a point light in two nodes, a spot
/// under a turned and scaled parent, a directional sun, and a spot of glTF's default cone.
fn lit() -> Gltf {
    let mut g = primitives();
    g.lights = vec![
        r#"{"name":"Bulb","type":"point","intensity":1000,"color":[1,0.5,0.25],"range":5}"#.into(),
        r#"{"type":"spot","intensity":683,"spot":{"innerConeAngle":0.2,"outerConeAngle":0.5}}"#
            .into(),
        r#"{"name":"Sun","type":"directional","intensity":100000,"color":[1,0.9,0.8]}"#.into(),
        r#"{"type":"spot","intensity":1366,"spot":{}}"#.into(),
    ];
    // Nodes 0 and 1 are the primitives' meshes; these are roots after them.
    g.nodes
        .push(light_node(0, r#""name":"Lamp","translation":[1,2,3],"#));
    // Turned by -45 degrees about x (the quaternion of half that angle), scaled by 2, lifted.
    let (s, c) = (-std::f32::consts::FRAC_PI_8).sin_cos();
    g.nodes.push(format!(
        r#"{{"name":"Rig","translation":[0,4,0],"rotation":[{s},0,0,{c}],"scale":[2,2,2],"children":[{}]}}"#,
        g.nodes.len() + 1
    ));
    g.nodes.push(light_node(1, r#""translation":[1,0,0],"#));
    // Turned by -90 degrees about x: its -z axis points down.
    let (s, c) = (-std::f32::consts::FRAC_PI_4).sin_cos();
    g.nodes.push(light_node(
        2,
        &format!(r#""name":"SunNode","rotation":[{s},0,0,{c}],"#),
    ));
    g.nodes
        .push(light_node(0, r#""name":"Lamp2","translation":[-1,2,3],"#));
    g.nodes.push(light_node(3, r#""name":"DefaultCone","#));
    g
}

#[test]
fn punctual_lights_load_in_radiometric_units_through_their_nodes_in_both_up_axes() {
    let dir = temp_dir("gltf-lights");
    let path = lit().write(&dir, false);
    let half = std::f32::consts::FRAC_1_SQRT_2;
    for up in [UpAxis::Y, UpAxis::Z] {
        let options = LoadOptions::default().up_axis(up);
        let scene = load::load_gltf_scene(&path, &options).unwrap();
        assert_eq!(names(&scene.meshes), ["Mirrored", "Strip[0]", "Strip[1]"]);
        let light_names: Vec<&str> = scene.lights.iter().map(|l| l.name.as_str()).collect();
        // The light's name, else its node's, else its index; one per node using it.
        assert_eq!(
            light_names,
            ["Bulb", "light 1", "Sun", "Bulb", "DefaultCone"]
        );

        // 1000 cd of colour (1, 0.5, 0.25): 1000 / 683 W/sr times the colour.
        let bulb = point_light(&scene, 0, "Bulb");
        assert_close(
            bulb.intensity(),
            Vec3::new(1.0, 0.5, 0.25) * (1000.0 / 683.0),
            1e-6,
        );
        assert_eq!(bulb.position(), up.from_y_up(Vec3::new(1.0, 2.0, 3.0)));
        let bulb2 = point_light(&scene, 3, "Bulb");
        assert_eq!(bulb2.position(), up.from_y_up(Vec3::new(-1.0, 2.0, 3.0)));

        // 683 cd of white: 1 W/sr. At x = 1 under the rig: scaled to 2, lifted by 4; its -z
        // turned by -45 degrees about x, to (0, -1, -1) / sqrt 2 in the file's world.
        let spot = spot_light(&scene, 1, "light 1");
        assert_close(spot.intensity(), Vec3::splat(683.0 / 683.0), 1e-6);
        assert_close(
            spot.position(),
            up.from_y_up(Vec3::new(2.0, 4.0, 0.0)),
            1e-5,
        );
        assert_close(
            spot.direction(),
            up.from_y_up(Vec3::new(0.0, -half, -half)),
            1e-6,
        );
        assert_eq!(spot.angles(), (0.2, 0.5));

        // 100000 lux of (1, 0.9, 0.8), travelling down its node's -z: straight down.
        let sun = directional_light(&scene, 2, "Sun");
        assert_close(
            sun.irradiance(),
            Vec3::new(1.0, 0.9, 0.8) * (100_000.0 / 683.0),
            1e-2,
        );
        assert_close(sun.direction(), -up.up(), 1e-6);

        // glTF's default cone: 0 to pi/4, along -z; 1366 cd is 2 W/sr.
        let cone = spot_light(&scene, 4, "DefaultCone");
        assert_eq!(cone.angles(), (0.0, std::f32::consts::FRAC_PI_4));
        assert_eq!(cone.direction(), up.from_y_up(Vec3::NEG_Z));
        assert_close(cone.intensity(), Vec3::splat(1366.0 / 683.0), 1e-6);

        let (built, ids) = scene.into_scene();
        assert_eq!(ids.len(), 3);
        assert_eq!(built.objects().len(), 3);
        assert_eq!(built.lights().len(), 5);
    }
    // Another efficacy scales every light alike.
    let options = LoadOptions::default().lumens_per_watt(100.0);
    let scene = load::load_scene(&path, &options).unwrap();
    let bulb = point_light(&scene, 0, "Bulb");
    assert_close(bulb.intensity(), Vec3::new(10.0, 5.0, 2.5), 1e-5);
    // The meshes alone, as before.
    assert_eq!(load::load_gltf(&path, &options).unwrap().len(), 3);
    let e = load::load_gltf_scene(&path, &LoadOptions::default().lumens_per_watt(0.0));
    assert!(
        matches!(
            e,
            Err(Error::InvalidOption {
                name: "lumens_per_watt",
                ..
            })
        ),
        "{e:?}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_light_the_crate_cannot_take_is_an_error_naming_it() {
    let dir = temp_dir("gltf-bad-lights");
    let cases = [
        (
            r#"{"name":"Narrow","type":"spot","spot":{"outerConeAngle":0.005}}"#,
            "",
            "light \"Narrow\": spot cone angles 0 and 0.005",
        ),
        (
            r#"{"name":"Dark","type":"point","intensity":-1}"#,
            "",
            "light \"Dark\": its intensity -1 is invalid",
        ),
        (
            r#"{"type":"directional","color":[1,-0.5,1]}"#,
            r#""name":"Tinted","#,
            "light \"Tinted\": its color [1.0, -0.5, 1.0] is invalid",
        ),
        (
            r#"{"name":"Flat","type":"directional"}"#,
            r#""scale":[0,0,0],"#,
            "light \"Flat\": its node's transform takes the light's -Z axis to",
        ),
    ];
    for (light, node, message) in cases {
        let mut g = primitives();
        g.lights = vec![light.into()];
        g.nodes.push(light_node(0, node));
        let e = load::load_gltf_scene(g.write(&dir, true), &LoadOptions::default()).unwrap_err();
        assert!(matches!(e, Error::Load { .. }), "{e:?}");
        assert!(e.to_string().contains(message), "{e}");
        // The meshes alone fail too: the file is one load.
        assert!(load::load_gltf(g.write(&dir, true), &LoadOptions::default()).is_err());
    }
    // A point light's node may scale to zero: only its position counts.
    let mut g = primitives();
    g.lights = vec![r#"{"type":"point"}"#.into()];
    g.nodes
        .push(light_node(0, r#""scale":[0,0,0],"translation":[0,1,0],"#));
    let scene = load::load_gltf_scene(g.write(&dir, true), &LoadOptions::default()).unwrap();
    assert_eq!(scene.lights.len(), 1);

    // More lights than a load takes, refused from the declared count.
    let mut g = primitives();
    g.lights = vec![r#"{"type":"point"}"#.to_owned(); LoadOptions::MAX_LIGHTS + 1];
    let e = load::load_gltf_scene(g.write(&dir, true), &LoadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("LoadOptions::MAX_LIGHTS"), "{e}");
    // One light in more nodes than that.
    let mut g = primitives();
    g.lights = vec![r#"{"type":"point"}"#.into()];
    for _ in 0..=LoadOptions::MAX_LIGHTS {
        g.nodes.push(light_node(0, ""));
    }
    let e = load::load_gltf_scene(g.write(&dir, true), &LoadOptions::default()).unwrap_err();
    assert!(
        e.to_string().contains("the scene's nodes use 1025 lights"),
        "{e}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn the_lightmap_set_is_texcoord_1_where_a_mesh_has_it_else_texcoord_0_or_the_one_asked_for() {
    let dir = temp_dir("gltf-uv-sets");
    let mut g = Gltf::default();
    let quad = g.vec3(&QUAD);
    let indices = g.indices(&[0, 1, 2, 0, 2, 3]);
    let tiling = g.vec2(&[[0.0, 4.0], [4.0, 4.0], [4.0, 0.0], [0.0, 0.0]]);
    let lightmap = g.vec2(&[[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]]);
    // A set 0 of a type glTF does not allow: read, it would fail the load.
    let unreadable = g.vec3(&[[0.0; 3]; 4]);
    let attributes = |uvs: &str| format!(r#"{{"POSITION":{quad}{uvs}}}"#);
    for (name, uvs) in [
        // Wood that tiles four times in set 0, its lightmap in set 1.
        (
            "Table",
            format!(r#","TEXCOORD_0":{tiling},"TEXCOORD_1":{lightmap}"#),
        ),
        ("Floor", format!(r#","TEXCOORD_0":{lightmap}"#)),
        (
            "Odd",
            format!(r#","TEXCOORD_0":{unreadable},"TEXCOORD_1":{lightmap}"#),
        ),
        ("Glass", String::new()),
    ] {
        g.meshes.push(format!(
            r#"{{"name":"{name}","primitives":[{{"attributes":{},"indices":{indices}}}]}}"#,
            attributes(&uvs)
        ));
        g.nodes
            .push(format!(r#"{{"mesh":{}}}"#, g.meshes.len() - 1));
    }
    let path = g.write(&dir, true);
    let glass = |options: LoadOptions| {
        options.material_override(|name, loaded| {
            if name == "Glass" {
                Material::refractive(1.5)
            } else {
                Ok(loaded)
            }
        })
    };
    let is_uv_mapped =
        |m: &Mesh| format!("{:?}", m.object.surface_mapping().unwrap()).starts_with("UvMapping");
    // By default, strict or not: set 1 where a mesh has it, set 0 otherwise; set 0 of the
    // table is never read, nor the odd one's.
    for strict in [false, true] {
        let options = glass(LoadOptions::default().strict_uv_lightmaps(strict));
        let meshes = load::load_gltf(&path, &options).unwrap();
        assert_eq!(names(&meshes), ["Table", "Floor", "Odd", "Glass"]);
        let v_flipped = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]].map(Vec2::from_array);
        for name in ["Table", "Floor", "Odd"] {
            let m = mesh(&meshes, name);
            assert_eq!(m.uvs.as_deref(), Some(&v_flipped[..]), "{name}");
            assert!(is_uv_mapped(m), "{name}");
            assert!(m.uv_lightmap_refused.is_none(), "{name}");
        }
        assert!(mesh(&meshes, "Glass").uvs.is_none());
    }
    // Without the glass made glass, a receiver without coordinates keeps the extents mapping.
    let meshes = load::load_gltf(&path, &LoadOptions::default()).unwrap();
    assert!(!is_uv_mapped(mesh(&meshes, "Glass")));

    // Set 0 asked for: the odd set fails the load, named; without it, the table's tiling set
    // is refused as a lightmap (strict: an error naming the table).
    let e = load::load_gltf(&path, &glass(LoadOptions::default().texcoord_set(0))).unwrap_err();
    assert!(
        e.to_string().contains("mesh \"Odd\": its TEXCOORD_0"),
        "{e}"
    );
    let mut g2 = g;
    g2.meshes.remove(2);
    g2.nodes.pop();
    let path = g2.write(&dir, true);
    let options = glass(LoadOptions::default().texcoord_set(0));
    let meshes = load::load_gltf(&path, &options).unwrap();
    let table = mesh(&meshes, "Table");
    assert_eq!(table.uvs.as_ref().unwrap()[1], Vec2::new(4.0, -3.0));
    assert!(!is_uv_mapped(table));
    let refused = table.uv_lightmap_refused.as_deref().unwrap();
    assert!(refused.contains("outside [0, 1]"), "{refused}");
    let e = load::load_gltf(&path, &options.clone().strict_uv_lightmaps(true)).unwrap_err();
    assert_eq!(e.object_name(), Some("Table"), "{e}");

    // Set 1 asked for: the floor, a receiver without it, is an error naming it, with the fix.
    let e = load::load_gltf(&path, &glass(LoadOptions::default().texcoord_set(1))).unwrap_err();
    assert!(matches!(e, Error::Load { .. }), "{e:?}");
    let message = e.to_string();
    assert!(
        message.contains("mesh \"Floor\" is a receiver without TEXCOORD_1")
            && message.contains("LoadOptions::texcoord_set"),
        "{message}"
    );
    // The glass may lack it: only receivers need a lightmap.
    let meshes = load::load_gltf(
        &path,
        &glass(LoadOptions::default().texcoord_set(1)).uv_lightmaps(false),
    )
    .unwrap();
    assert!(mesh(&meshes, "Glass").uvs.is_none());
    std::fs::remove_dir_all(dir).unwrap();
}

/// Light `i` of `scene`, checked to be named `name`.
fn named_light(scene: &load::LoadedScene, i: usize, name: &str) -> Light {
    assert_eq!(scene.lights[i].name, name);
    scene.lights[i].light
}

fn point_light(scene: &load::LoadedScene, i: usize, name: &str) -> PointLight {
    match named_light(scene, i, name) {
        Light::Point(l) => l,
        other => panic!("not a point light: {other:?}"),
    }
}

fn spot_light(scene: &load::LoadedScene, i: usize, name: &str) -> SpotLight {
    match named_light(scene, i, name) {
        Light::Spot(l) => l,
        other => panic!("not a spot: {other:?}"),
    }
}

fn directional_light(scene: &load::LoadedScene, i: usize, name: &str) -> DirectionalLight {
    match named_light(scene, i, name) {
        Light::Directional(l) => l,
        other => panic!("not a directional light: {other:?}"),
    }
}

fn assert_close(got: Vec3, expected: Vec3, tolerance: f32) {
    assert!(close(got, expected, tolerance), "{got} against {expected}");
}

#[test]
fn the_shipped_table_scene_loads_its_glass_lights_and_lightmap_set() {
    let scene = load::load_scene(data("table.gltf"), &LoadOptions::default()).unwrap();
    assert_eq!(names(&scene.meshes), ["Table", "Glass"]);

    // The table's lightmap is its TEXCOORD_1 (v flipped), not the tiling TEXCOORD_0.
    let table = mesh(&scene.meshes, "Table");
    assert_eq!(
        table.uvs.as_deref(),
        Some(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]].map(Vec2::from_array)[..])
    );
    let mapping = table.object.surface_mapping().unwrap();
    assert!(
        format!("{mapping:?}").starts_with("UvMapping"),
        "{mapping:?}"
    );
    assert!(table.uv_lightmap_refused.is_none());
    // Lightmap (0.75, 0.25) lies at x = 0.5 and, v growing towards -z in the file, z = 0.5:
    // (0.5, -0.5, 0) in the crate's Z-up world.
    let point = mapping.surface_point(Vec2::new(0.75, 0.25)).unwrap();
    assert!(close(point.position, Vec3::new(0.5, -0.5, 0.0), 1e-6));
    assert!(close(point.normal, Vec3::Z, 1e-6));
    assert_eq!(
        albedo(table.object.material()),
        Vec3::ONE,
        "white by default"
    );
    assert_eq!(table.material_name.as_deref(), Some("Wood"));

    // The glass: refractive of index 1.5, a few hundred triangles with smooth normals.
    let glass = mesh(&scene.meshes, "Glass");
    assert_eq!(refractive(glass.object.material()).ior(), 1.5);
    assert_eq!(glass.object.elements().len(), 192);
    assert_eq!(glass.object.normals().len(), glass.object.positions().len());
    let b = glass.object.bounds();
    assert!(close(b.min, Vec3::new(-0.12, -0.12, 0.0), 1e-6), "{b:?}");
    assert!(close(b.max, Vec3::new(0.12, 0.12, 0.22), 1e-6), "{b:?}");

    // The sun: 100000 lux of (1, 0.96, 0.9) at 683 lm/W, travelling along (0.4, -1, 0.3) in
    // the file's Y-up world, (0.4, -0.3, -1) in the crate's.
    assert_eq!(scene.lights.len(), 2);
    let sun = directional_light(&scene, 0, "Sun");
    let irradiance = Vec3::new(1.0, 0.96, 0.9) * (100_000.0 / 683.0);
    assert_close(sun.irradiance(), irradiance, 1e-3);
    let travel = Vec3::new(0.4, -0.3, -1.0).normalize();
    assert_close(sun.direction(), travel, 1e-5);

    // The lamp: 800 cd of (1, 0.9, 0.75), at (-0.5, 1.2, 0.4) in the file, aimed at the
    // glass's middle (0, 0.11, 0).
    let lamp = spot_light(&scene, 1, "Lamp");
    assert_close(
        lamp.intensity(),
        Vec3::new(1.0, 0.9, 0.75) * (800.0 / 683.0),
        1e-5,
    );
    assert_close(lamp.position(), Vec3::new(-0.5, -0.4, 1.2), 1e-6);
    let aim = (Vec3::new(0.0, 0.0, 0.11) - Vec3::new(-0.5, -0.4, 1.2)).normalize();
    assert_close(lamp.direction(), aim, 1e-5);
    assert_eq!(lamp.angles(), (0.25, 0.45));
    // Both aim through the glass onto the table: their rays from the light through the
    // glass's middle meet the table's plane z = 0 inside its 2 x 2 top.
    let middle = Vec3::new(0.0, 0.0, 0.11);
    for (from, d) in [(middle - travel, travel), (lamp.position(), aim)] {
        let t = -from.z / d.z;
        let hit = from + t * d;
        assert!(hit.x.abs() < 1.0 && hit.y.abs() < 1.0, "{hit}");
    }

    let lights: Vec<Light> = scene.lights.iter().map(|l| l.light).collect();
    let (built, ids) = scene.into_scene();
    assert_eq!(
        ids.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>(),
        ["Table", "Glass"]
    );
    assert_eq!(built.lights(), &lights[..]);
    // Each light alone throws a caustic onto the table: photons through the glass land there.
    for light in lights {
        let mut one = caustics::scene::Scene::new();
        for object in built.objects() {
            one.add_object(object.clone());
        }
        one.add_light(light);
        let options = caustics::trace::TraceOptions::default()
            .photons(20_000)
            .seed(1);
        let traced = caustics::trace::trace_photons(&one, &options).unwrap();
        assert!(
            traced.photons.len() > 100,
            "{light:?}: {}",
            traced.photons.len()
        );
        assert!(traced.photons.iter().all(|p| p.object == ids[0].1));
    }
}
