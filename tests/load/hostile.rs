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
        &LoadOptions::default().allow_root(&dir),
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
