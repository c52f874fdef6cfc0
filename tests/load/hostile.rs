//! Scene files that try to reach outside their folder or to exhaust memory: confined to their
//! folder (and the allowed roots), read no further than they declare, bounded by the load's
//! budget; their counts checked before anything of that size is allocated.

use super::gltf::{Gltf, primitives};
use super::*;

/// The reason of a [`Error::Load`], or a panic naming what came instead.
fn load_reason(e: &Error) -> &str {
    match e {
        Error::Load { reason, .. } => reason,
        other => panic!("not a load error: {other}"),
    }
}

/// `file`'s JSON with its one buffer at `uri` (of `file.bin`'s length), written as
/// `dir/scene.gltf`.
fn gltf_with_uri(dir: &Path, file: &Gltf, uri: &str) -> PathBuf {
    let path = dir.join("scene.gltf");
    std::fs::write(&path, file.json(uri)).unwrap();
    path
}

#[test]
fn buffer_uris_resolve_only_inside_the_scene_folder_or_an_allowed_root() {
    let dir = temp_dir("confined-gltf");
    let scene = dir.join("scene");
    std::fs::create_dir_all(scene.join("sub")).unwrap();
    let file = primitives();
    // A valid buffer outside the scene's folder: reading it would load the scene.
    let outside = dir.join("outside.bin");
    std::fs::write(&outside, &file.bin).unwrap();
    let options = LoadOptions::default();
    let absolute = outside.to_str().unwrap().to_owned();
    for uri in [
        "../outside.bin",
        "%2e%2e/outside.bin",
        "sub/../../outside.bin",
        "./sub/%2E%2E/%2e%2e/outside.bin",
        absolute.as_str(),
        "/etc/passwd",
        "/dev/zero",
        "../../../../../../../../etc/passwd",
    ] {
        let path = gltf_with_uri(&scene, &file, uri);
        let e = load::load_gltf(&path, &options).unwrap_err();
        let reason = load_reason(&e);
        assert!(
            reason.contains("buffer 0's URI") && reason.contains("outside"),
            "{uri}: {e}"
        );
    }
    // Inside the folder, but not a regular file.
    let path = gltf_with_uri(&scene, &file, "sub");
    let e = load::load_gltf(&path, &options).unwrap_err();
    assert!(
        load_reason(&e).contains("\"sub\" is not a regular file"),
        "{e}"
    );
    #[cfg(unix)]
    {
        // A link inside the folder that leads out of it, to a file and to a device.
        std::os::unix::fs::symlink(&outside, scene.join("link.bin")).unwrap();
        std::os::unix::fs::symlink("/dev/zero", scene.join("zero.bin")).unwrap();
        for uri in ["link.bin", "zero.bin"] {
            let path = gltf_with_uri(&scene, &file, uri);
            let e = load::load_gltf(&path, &options).unwrap_err();
            assert!(load_reason(&e).contains("symbolic link"), "{uri}: {e}");
        }
        // A pipe, which would block a read until something writes to it.
        let fifo = scene.join("pipe.bin");
        let made = std::process::Command::new("mkfifo").arg(&fifo).status();
        if made.is_ok_and(|s| s.success()) {
            let path = gltf_with_uri(&scene, &file, "pipe.bin");
            let e = load::load_gltf(&path, &options).unwrap_err();
            assert!(load_reason(&e).contains("not a regular file"), "{e}");
        }
        // A device inside an allowed root is still no regular file.
        let path = gltf_with_uri(&scene, &file, "/dev/zero");
        let e = load::load_gltf(&path, &options.clone().allow_root("/dev")).unwrap_err();
        assert!(load_reason(&e).contains("not a regular file"), "{e}");
    }
    // The same files load once their folder is allowed, and the file's own folder always is.
    let allowed = LoadOptions::default().allow_root(&dir);
    for uri in ["../outside.bin", "%2e%2e/outside.bin", absolute.as_str()] {
        let path = gltf_with_uri(&scene, &file, uri);
        let meshes = load::load_gltf(&path, &allowed).unwrap();
        assert_eq!(
            names(&meshes),
            ["Mirrored", "Strip[0]", "Strip[1]"],
            "{uri}"
        );
    }
    std::fs::write(scene.join("sub/inside.bin"), &file.bin).unwrap();
    let path = gltf_with_uri(&scene, &file, "sub/./inside.bin");
    assert_eq!(load::load_gltf(&path, &options).unwrap().len(), 3);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn mtllib_names_resolve_only_inside_the_scene_folder_or_an_allowed_root() {
    let dir = temp_dir("confined-obj");
    let scene = dir.join("scene");
    std::fs::create_dir_all(&scene).unwrap();
    std::fs::write(dir.join("outside.mtl"), "newmtl Red\nKd 1 0 0\n").unwrap();
    let obj = |mtllib: &str| {
        let path = scene.join("scene.obj");
        std::fs::write(
            &path,
            format!("mtllib {mtllib}\nusemtl Red\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"),
        )
        .unwrap();
        path
    };
    for mtllib in [
        "/etc/hostname",
        "/dev/zero",
        "../outside.mtl",
        "/etc/passwd",
    ] {
        let e = load::load_obj(obj(mtllib), &LoadOptions::default()).unwrap_err();
        let reason = load_reason(&e);
        assert!(
            reason.contains(&format!("mtllib {mtllib:?}")) && reason.contains("outside"),
            "{mtllib}: {e}"
        );
    }
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink("/dev/zero", scene.join("zero.mtl")).unwrap();
        let e = load::load_obj(obj("zero.mtl"), &LoadOptions::default()).unwrap_err();
        assert!(load_reason(&e).contains("symbolic link"), "{e}");
    }
    let meshes = load::load_obj(
        obj("../outside.mtl"),
        &LoadOptions::default().allow_root(&dir).keep_albedo(true),
    )
    .unwrap();
    assert_eq!(albedo(meshes[0].object.material()), Vec3::X);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_buffer_is_read_no_further_than_its_byte_length_within_the_byte_budget() {
    let dir = temp_dir("bounded-read");
    let file = primitives();
    let path = file.write(&dir, false);
    // The buffer's file runs on for a mebibyte past its declared length.
    let mut long = file.bin.clone();
    long.resize(file.bin.len() + (1 << 20), 0xff);
    std::fs::write(dir.join("scene.bin"), &long).unwrap();
    let json = std::fs::metadata(&path).unwrap().len();
    let exact = json + file.bin.len() as u64;
    // A budget of exactly the scene file and the declared buffer holds: nothing more is read.
    let meshes = load::load_gltf(&path, &LoadOptions::default().max_bytes(exact)).unwrap();
    assert_eq!(meshes.len(), 3);
    // One byte less is over it.
    let e = load::load_gltf(&path, &LoadOptions::default().max_bytes(exact - 1)).unwrap_err();
    assert!(load_reason(&e).contains("LoadOptions::max_bytes"), "{e}");
    assert!(
        matches!(&e, Error::Load { path, .. } if path.ends_with("scene.bin")),
        "{e}"
    );
    // The scene file itself counts, and so does an OBJ file.
    let e = load::load_gltf(&path, &LoadOptions::default().max_bytes(json - 1)).unwrap_err();
    assert!(load_reason(&e).contains("LoadOptions::max_bytes"), "{e}");
    let obj = dir.join("tri.obj");
    std::fs::write(&obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let e = load::load_obj(&obj, &LoadOptions::default().max_bytes(10)).unwrap_err();
    assert!(load_reason(&e).contains("LoadOptions::max_bytes"), "{e}");
    std::fs::remove_dir_all(dir).unwrap();
}

/// A base64 `data:` URI of `bytes`.
fn data_uri(bytes: &[u8]) -> String {
    format!(
        "data:application/octet-stream;base64,{}",
        super::gltf::base64(bytes)
    )
}

/// A glTF file of one triangle primitive whose POSITION is `count` vertices of zeros (no
/// bufferView) but for a sparse block setting vertex 1 to (1, 0, 0) and vertex 2 to (0, 0, -1),
/// glTF's sparse storage; its buffer in a data URI.
fn sparse_positions(count: usize) -> String {
    let mut bin: Vec<u8> = [1u16, 2].iter().flat_map(|i| i.to_le_bytes()).collect();
    bin.extend(
        [1.0f32, 0.0, 0.0, 0.0, 0.0, -1.0]
            .iter()
            .flat_map(|v| v.to_le_bytes()),
    );
    format!(
        r#"{{"asset":{{"version":"2.0"}},
        "buffers":[{{"byteLength":{},"uri":"{}"}}],
        "bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":4}},{{"buffer":0,"byteOffset":4,"byteLength":24}}],
        "accessors":[{{"componentType":5126,"count":{count},"type":"VEC3","min":[0,0,-1],"max":[1,0,0],
            "sparse":{{"count":2,"indices":{{"bufferView":0,"componentType":5123}},"values":{{"bufferView":1}}}}}}],
        "meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],
        "nodes":[{{"name":"Sparse","mesh":0}}]}}"#,
        bin.len(),
        data_uri(&bin)
    )
}

#[test]
fn a_sparse_accessor_of_a_huge_declared_count_is_an_error_before_any_allocation() {
    let dir = temp_dir("sparse");
    let path = dir.join("sparse.gltf");
    // A sparse accessor of three vertices, with no bufferView, loads: its base is zeros.
    std::fs::write(&path, sparse_positions(3)).unwrap();
    let meshes = load::load_gltf(&path, &LoadOptions::default().up_axis(UpAxis::Y)).unwrap();
    assert_eq!(
        meshes[0].object.positions(),
        [Vec3::ZERO, Vec3::X, Vec3::NEG_Z]
    );
    // 400 million vertices, from a file of about a kilobyte: past an object's cap.
    let json = sparse_positions(400_000_000);
    assert!(json.len() < 1200, "{}", json.len());
    std::fs::write(&path, json).unwrap();
    let e = load::load_gltf(&path, &LoadOptions::default()).unwrap_err();
    assert_eq!(e.object_name(), Some("Sparse"), "{e}");
    assert!(
        matches!(
            e.without_object(),
            Error::ObjectTooLarge {
                what: "vertices",
                count: 400_000_000,
                ..
            }
        ),
        "{e}"
    );
    // 30 million, under the object's cap, but ten million triangles: past the scene's budget.
    std::fs::write(&path, sparse_positions(30_000_000)).unwrap();
    let e = load::load_gltf(&path, &LoadOptions::default()).unwrap_err();
    let reason = load_reason(&e);
    assert!(
        reason.contains("mesh \"Sparse\"") && reason.contains("LoadOptions::max_elements"),
        "{e}"
    );
    // A sparse block of more entries than its accessor has is refused.
    std::fs::write(&path, sparse_positions(1)).unwrap();
    let e = load::load_gltf(&path, &LoadOptions::default()).unwrap_err();
    assert!(
        load_reason(&e).contains("sparse block of 2 entries for 1"),
        "{e}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

/// A glTF file of one mesh of `triangles` triangles (a strip of quads, each two) used by `nodes`
/// nodes, each moved up by one; its buffer beside it.
fn instanced(dir: &Path, triangles: usize, nodes: usize) -> PathBuf {
    let quads = triangles / 2;
    let mut g = Gltf::default();
    let positions: Vec<[f32; 3]> = (0..=quads)
        .flat_map(|i| [[i as f32, 0.0, 0.0], [i as f32, 0.0, -1.0]])
        .collect();
    let p = g.vec3(&positions);
    let indices: Vec<u8> = (0..quads as u32)
        .flat_map(|q| {
            let [a, b, c, d] = [2 * q, 2 * q + 2, 2 * q + 3, 2 * q + 1];
            [a, b, c, a, c, d]
        })
        .flat_map(u32::to_le_bytes)
        .collect();
    let view = g.view(&indices);
    g.accessors.push(format!(
        r#"{{"bufferView":{view},"componentType":5125,"count":{},"type":"SCALAR"}}"#,
        indices.len() / 4
    ));
    let i = g.accessors.len() - 1;
    g.meshes.push(format!(
        r#"{{"name":"Strip","primitives":[{{"attributes":{{"POSITION":{p}}},"indices":{i}}}]}}"#
    ));
    g.nodes = (0..nodes)
        .map(|n| format!(r#"{{"mesh":0,"translation":[0,{n},0]}}"#))
        .collect();
    g.write(dir, false)
}

#[test]
fn instances_count_against_the_scene_budget_before_any_mesh_is_built() {
    let dir = temp_dir("instances");
    // 20,000 triangles used by 2,000 nodes: forty million elements, past the default budget (the
    // trace's own cap), refused from the declared counts alone.
    let path = instanced(&dir, 20_000, 2_000);
    let e = load::load_gltf(&path, &LoadOptions::default()).unwrap_err();
    let reason = load_reason(&e);
    assert!(
        reason.contains("LoadOptions::max_elements") && reason.contains("once per node"),
        "{e}"
    );
    // Refused before the buffer is read: it need not even be there.
    std::fs::remove_file(dir.join("scene.bin")).unwrap();
    let e = load::load_gltf(&path, &LoadOptions::default()).unwrap_err();
    assert!(load_reason(&e).contains("LoadOptions::max_elements"), "{e}");
    // Four instances of 2,000 triangles load within a budget of 8,000 elements, not of 7,999.
    let path = instanced(&dir, 2_000, 4);
    let fits = LoadOptions::default().max_elements(8_000);
    let meshes = load::load_gltf(&path, &fits).unwrap();
    assert_eq!(meshes.len(), 4);
    assert!(meshes.iter().all(|m| m.object.elements().len() == 2_000));
    let e = load::load_gltf(&path, &fits.clone().max_elements(7_999)).unwrap_err();
    assert!(load_reason(&e).contains("LoadOptions::max_elements"), "{e}");
    // Vertices: 2,002 per instance.
    let e = load::load_gltf(&path, &fits.max_vertices(4 * 2_002 - 1)).unwrap_err();
    assert!(load_reason(&e).contains("LoadOptions::max_vertices"), "{e}");
    // An OBJ file's meshes count too.
    let obj = dir.join("two.obj");
    std::fs::write(
        &obj,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n",
    )
    .unwrap();
    assert!(load::load_obj(&obj, &LoadOptions::default().max_elements(2)).is_ok());
    let e = load::load_obj(&obj, &LoadOptions::default().max_elements(1)).unwrap_err();
    assert!(
        load_reason(&e).contains("2 faces, past the budget of 1 elements"),
        "{e}"
    );
    // Counted before the file is parsed: faces, and their corners (four per element of the
    // budget); the vertices of the meshes as they are built.
    let polygon = dir.join("polygon.obj");
    std::fs::write(
        &polygon,
        "v 0 0 0\nv 2 0 0\nv 3 1 0\nv 2 2 0\nv 1 3 0\nv 0 2 0\nv -1 1 0\nv -1 0.5 0\n\
         v -0.5 0.2 0\nf 1 2 3 4 5 6 7 8 9\n",
    )
    .unwrap();
    let e = load::load_obj(&polygon, &LoadOptions::default().max_elements(2)).unwrap_err();
    assert!(load_reason(&e).contains("9 corners"), "{e}");
    let one = load::load_obj(&polygon, &LoadOptions::default().max_elements(3)).unwrap();
    assert_eq!(one[0].object.elements().len(), 1);
    let e = load::load_obj(&polygon, &LoadOptions::default().max_vertices(8)).unwrap_err();
    assert!(load_reason(&e).contains("LoadOptions::max_vertices"), "{e}");
    std::fs::remove_dir_all(dir).unwrap();
}

/// A triangle primitive whose attribute `semantic` is the accessor `accessor` (JSON, of a
/// bufferView 0 of 36 bytes), beside a valid FLOAT VEC3 POSITION (accessor 1) unless
/// `semantic` is POSITION.
fn typed(semantic: &str, accessor: &str) -> String {
    let bin: Vec<u8> = [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0]
        .iter()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let attributes = if semantic == "POSITION" {
        r#"{"POSITION":0}"#.to_owned()
    } else {
        format!(r#"{{"POSITION":1,"{semantic}":0}}"#)
    };
    format!(
        r#"{{"asset":{{"version":"2.0"}},
        "buffers":[{{"byteLength":36,"uri":"{}"}}],
        "bufferViews":[{{"buffer":0,"byteLength":36}}],
        "accessors":[{accessor},{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,-1],"max":[1,0,0]}}],
        "meshes":[{{"primitives":[{{"attributes":{attributes}}}]}}],
        "nodes":[{{"name":"Typed","mesh":0}}]}}"#,
        data_uri(&bin)
    )
}

#[test]
fn attributes_of_a_type_gltf_does_not_allow_are_errors_naming_the_accessor() {
    let dir = temp_dir("types");
    let path = dir.join("typed.gltf");
    let accessor = |component: u32, kind: &str, normalized: bool| {
        format!(
            r#"{{"bufferView":0,"componentType":{component},"count":3,"type":"{kind}","normalized":{normalized},"min":[0,0,0],"max":[255,255,255]}}"#
        )
    };
    for (semantic, bad) in [
        ("POSITION", accessor(5121, "VEC3", false)),
        ("POSITION", accessor(5126, "SCALAR", false)),
        ("POSITION", accessor(5123, "VEC3", true)),
        ("NORMAL", accessor(5126, "VEC2", false)),
        ("NORMAL", accessor(5120, "VEC3", true)),
        ("TEXCOORD_0", accessor(5121, "VEC2", false)),
        ("TEXCOORD_0", accessor(5126, "VEC3", false)),
        ("TEXCOORD_0", accessor(5125, "VEC2", false)),
    ] {
        std::fs::write(&path, typed(semantic, &bad)).unwrap();
        let e = load::load_gltf(&path, &LoadOptions::default()).unwrap_err();
        let reason = load_reason(&e);
        assert!(
            reason.contains(&format!("mesh \"Typed\": its {semantic} (accessor 0) is"))
                && reason.contains("glTF requires"),
            "{semantic} {bad}: {e}"
        );
    }
    // What glTF allows loads: normalized UNSIGNED_SHORT texture coordinates, from byte 12 of
    // the buffer on (1.0f32, 0.0f32, 0.0f32: the u16 pairs (0, 0x3f80), (0, 0), (0, 0)).
    let uv16 = accessor(5123, "VEC2", true).replace(r#""count""#, r#""byteOffset":12,"count""#);
    std::fs::write(&path, typed("TEXCOORD_0", &uv16)).unwrap();
    let meshes = load::load_gltf(&path, &LoadOptions::default()).unwrap();
    let uvs = meshes[0].uvs.as_ref().unwrap();
    let v = 1.0 - f32::from(0x3f80u16) / 65535.0;
    assert_eq!(
        uvs,
        &[Vec2::new(0.0, v), Vec2::new(0.0, 1.0), Vec2::new(0.0, 1.0)]
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn texture_coordinates_that_are_no_lightmap_leave_the_default_mapping_unless_strict() {
    let dir = temp_dir("uv-fallback");
    // A receiver tiled past [0, 1], one with a triangle of no area in texture space, and one
    // whose two triangles overlap; then one valid lightmap.
    let obj = "o Tiled\nv 0 0 0\nv 1 0 0\nv 0 0 -1\nvt 0 0\nvt 4 0\nvt 0 4\nf 1/1 2/2 3/3\n\
               o Flat\nv 0 1 0\nv 1 1 0\nv 0 1 -1\nvt 0 0\nvt 0.5 0.5\nvt 1 1\nf 4/4 5/5 6/6\n\
               o Folded\nv 0 2 0\nv 1 2 0\nv 1 2 -1\nv 0 2 -1\n\
               vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 7/7 8/8 9/9\nf 7/7 9/9 10/8\n\
               o Good\nv 0 3 0\nv 1 3 0\nv 0 3 -1\nvt 0 0\nvt 1 0\nvt 0 1\nf 11/11 12/12 13/13\n";
    let path = dir.join("uvs.obj");
    std::fs::write(&path, obj).unwrap();
    let meshes = load::load_obj(&path, &LoadOptions::default()).unwrap();
    assert_eq!(names(&meshes), ["Tiled", "Flat", "Folded", "Good"]);
    for (name, why) in [
        ("Tiled", "outside [0, 1]"),
        ("Flat", "no area"),
        ("Folded", "overlap"),
    ] {
        let m = mesh(&meshes, name);
        let mapping = m.object.surface_mapping().unwrap();
        assert!(
            format!("{mapping:?}").starts_with("ExtentsMapping"),
            "{name}: {mapping:?}"
        );
        let refused = m.uv_lightmap_refused.as_deref().unwrap_or_default();
        assert!(refused.contains(why), "{name}: {refused:?}");
        // The coordinates are still there for the user.
        assert!(m.uvs.is_some());
    }
    let good = mesh(&meshes, "Good");
    assert!(format!("{:?}", good.object.surface_mapping().unwrap()).starts_with("UvMapping"));
    assert!(good.uv_lightmap_refused.is_none());
    // Strict: the first such mesh fails the load, named.
    let e = load::load_obj(&path, &LoadOptions::default().strict_uv_lightmaps(true)).unwrap_err();
    assert_eq!(e.object_name(), Some("Tiled"), "{e}");
    assert!(
        matches!(e.without_object(), Error::InvalidUvs { .. }),
        "{e}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}
