//! The OBJ loader: trimesh's file, and the tests' own.

use caustics::scene::Scene;

use super::*;

#[test]
fn an_obj_scene_has_no_lights() {
    let scene = load::load_scene(data("scene.obj"), &LoadOptions::default()).unwrap();
    assert_eq!(names(&scene.meshes), ["Floor", "GlassBox"]);
    assert!(scene.lights.is_empty());
    let (built, ids) = scene.into_scene();
    assert_eq!((built.objects().len(), ids.len()), (2, 2));
    assert!(built.lights().is_empty());
}

#[test]
fn an_obj_file_s_one_set_is_set_0_and_a_receiver_without_the_set_asked_for_is_an_error() {
    let dir = temp_dir("obj-uv-sets");
    let obj = "o Mapped\nv 0 0 0\nv 1 0 0\nv 0 0 -1\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n\
               o Plain\nv 0 1 0\nv 1 1 0\nv 0 1 -1\nf 4 5 6\n";
    let path = write_obj(&dir, obj, None);
    // By default its `vt` where a mesh has them; a receiver without keeps the extents.
    let meshes = load::load_obj(&path, &LoadOptions::default()).unwrap();
    assert!(mesh(&meshes, "Mapped").uvs.is_some());
    assert!(mesh(&meshes, "Plain").uvs.is_none());
    // Asked for, set 0 must be there on every receiver.
    let e = load::load_obj(&path, &LoadOptions::default().texcoord_set(0)).unwrap_err();
    assert!(
        e.to_string()
            .contains("mesh \"Plain\" is a receiver without texture coordinates (`vt`)"),
        "{e}"
    );
    let e = load::load_obj(&path, &LoadOptions::default().texcoord_set(1)).unwrap_err();
    assert!(
        e.to_string()
            .contains("mesh \"Mapped\" is a receiver without texture coordinate set 1"),
        "{e}"
    );
    // Not a receiver, it may lack them.
    let options = LoadOptions::default()
        .texcoord_set(0)
        .material_override(|name, loaded| {
            if name == "Plain" {
                Material::refractive(1.5)
            } else {
                Ok(loaded)
            }
        });
    let meshes = load::load_obj(&path, &options).unwrap();
    assert!(mesh(&meshes, "Mapped").uvs.is_some());
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_trimesh_obj_loads_its_positions_uvs_and_mtl_materials_in_both_up_axes() {
    for up in [UpAxis::Y, UpAxis::Z] {
        let meshes =
            load::load_obj(data("scene.obj"), &LoadOptions::default().up_axis(up)).unwrap();
        assert_eq!(names(&meshes), ["Floor", "GlassBox"]);
        let floor = mesh(&meshes, "Floor");
        check_floor(floor, up);
        assert_eq!(floor.material_name.as_deref(), Some("FloorMat"));
        // White by default: the lightmap holds the light alone; `Kd` kept when asked.
        assert_eq!(albedo(floor.object.material()), Vec3::ONE);
        let kept = load::load_obj(
            data("scene.obj"),
            &LoadOptions::default().up_axis(up).keep_albedo(true),
        )
        .unwrap();
        assert!(close(
            albedo(mesh(&kept, "Floor").object.material()),
            Vec3::new(0.8, 0.6, 0.4),
            1e-6
        ));
        assert_eq!(floor.object.name(), Some("Floor"));

        let glass = mesh(&meshes, "GlassBox");
        assert_eq!(glass.object.elements().len(), 12);
        assert_eq!(glass.object.positions().len(), 8);
        assert!(glass.uvs.is_none());
        let medium = refractive(glass.object.material());
        assert_eq!(medium.ior(), 1.52);
        assert_eq!(medium.transmittance(), Vec3::new(0.9, 0.95, 1.0));
        // The unit box rests on the floor: y from 0 to 1 in the file.
        let b = glass.object.bounds();
        let (lo, hi) = (
            up.from_y_up(Vec3::new(-0.5, 0.0, -0.5)),
            up.from_y_up(Vec3::new(0.5, 1.0, 0.5)),
        );
        assert!(close(b.min, lo.min(hi), 1e-6) && close(b.max, lo.max(hi), 1e-6));
        // Closed and wound outwards: every face's normal points away from the centre.
        let centre = up.from_y_up(Vec3::new(0.0, 0.5, 0.0));
        for (i, e) in glass.object.elements().iter().enumerate() {
            let corner = glass.object.positions()[glass.object.element_vertices(i)[0] as usize];
            assert!(e.normal().dot(corner - centre) > 0.0, "face {i} faces in");
        }
    }
}

/// An OBJ file of the tests' own, and its MTL.
fn write_obj(dir: &Path, obj: &str, mtl: Option<&str>) -> PathBuf {
    let path = dir.join("scene.obj");
    std::fs::write(&path, obj).unwrap();
    if let Some(mtl) = mtl {
        std::fs::write(dir.join("scene.mtl"), mtl).unwrap();
    }
    path
}

const MTL: &str = "newmtl Water\nNi 1.33\nillum 4\n\nnewmtl Frosted\nTr 0.25\nNi 1.6\n\n\
                   newmtl Wall\nKd 0.5 0.25 0.125\n";

/// A planar quad, a quad off its plane, a planar pentagon, in three objects.
const POLYGONS: &str = "mtllib scene.mtl\n\
    o Pool\nusemtl Water\n\
    v 0 1 0\nv 1 1 0\nv 1 1 -1\nv 0 1 -1\nf 1 2 3 4\n\
    o Bent\nusemtl Frosted\n\
    v 0 2 0\nv 1 2 0\nv 1 2.5 -1\nv 0 2 -1\nf 5 6 7 8\n\
    o Wall\nusemtl Wall\n\
    v 0 0 0\nv 2 0 0\nv 3 1 0\nv 1 2 0\nv -1 1 0\nf 9 10 11 12 13\n";

#[test]
fn planar_polygons_stay_polygons_and_others_become_triangles() {
    let dir = temp_dir("polygons");
    let path = write_obj(&dir, POLYGONS, Some(MTL));
    let options = LoadOptions::default().up_axis(UpAxis::Y).keep_albedo(true);
    let meshes = load::load_obj(&path, &options).unwrap();
    assert_eq!(names(&meshes), ["Pool", "Bent", "Wall"]);
    let pool = &mesh(&meshes, "Pool").object;
    assert_eq!(pool.elements().len(), 1);
    assert_eq!(pool.element_vertices(0), [0, 1, 2, 3]);
    assert_eq!(pool.elements()[0].normal(), Vec3::Y);
    assert_eq!(refractive(pool.material()).ior(), 1.33);
    let bent = &mesh(&meshes, "Bent").object;
    assert_eq!(
        bent.elements().len(),
        2,
        "split into the fan of two triangles"
    );
    assert_eq!(bent.element_vertices(0), [0, 1, 2]);
    assert_eq!(bent.element_vertices(1), [0, 2, 3]);
    assert!(bent.elements().iter().all(|e| e.normal().y > 0.5));
    // `Tr 0.25` is `d 0.75`: transparent, so refractive.
    assert_eq!(refractive(bent.material()).ior(), 1.6);
    let wall = &mesh(&meshes, "Wall").object;
    assert_eq!(wall.elements().len(), 1);
    assert_eq!(wall.elements()[0].normal(), Vec3::Z);
    assert!(close(
        albedo(wall.material()),
        Vec3::new(0.5, 0.25, 0.125),
        0.0
    ));
    // Into Z-up: the pool faces +z, the wall (facing +z in the file) faces -y.
    let meshes = load::load_obj(&path, &LoadOptions::default()).unwrap();
    assert_eq!(mesh(&meshes, "Pool").object.elements()[0].normal(), Vec3::Z);
    assert_eq!(
        mesh(&meshes, "Wall").object.elements()[0].normal(),
        Vec3::NEG_Y
    );
    assert_eq!(
        mesh(&meshes, "Wall").object.positions()[3],
        Vec3::new(1.0, 0.0, 2.0)
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn the_override_chooses_materials_and_the_scene_helper_adds_every_mesh() {
    let dir = temp_dir("override");
    let path = write_obj(&dir, POLYGONS, Some(MTL));
    let options = LoadOptions::default().material_override(|name, loaded| match name {
        "Wall" => Ok(Material::Refractive(caustics::scene::Refractive::new(1.9)?)),
        "Pool" => Ok(Material::receiver()),
        _ => Ok(loaded),
    });
    let meshes = load::load_obj(&path, &options).unwrap();
    assert_eq!(
        refractive(mesh(&meshes, "Wall").object.material()).ior(),
        1.9
    );
    assert!(mesh(&meshes, "Pool").object.material().is_receiver());
    assert_eq!(
        refractive(mesh(&meshes, "Bent").object.material()).ior(),
        1.6
    );
    let mut scene = Scene::new();
    let ids = load::add_to_scene(&mut scene, meshes);
    assert_eq!(scene.objects().len(), 3);
    for (i, (name, id)) in ids.iter().enumerate() {
        assert_eq!(id.index(), i);
        assert_eq!(scene.objects()[i].name(), Some(name.as_str()));
    }
    // An override's error fails the load, naming the mesh.
    let failing = LoadOptions::default().material_override(|_, _| Material::refractive(-1.0));
    let e = load::load_obj(&path, &failing).unwrap_err();
    assert_eq!(e.object_name(), Some("Pool"));
    assert!(
        matches!(e.without_object(), Error::InvalidIor { .. }),
        "{e}"
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_bad_polygon_in_a_file_names_its_mesh_and_element() {
    let dir = temp_dir("degenerate");
    // Element 1 of "Cup" repeats a vertex: no area.
    let obj = "o Cup\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 2 2\nf 1 3 4\n";
    let path = write_obj(&dir, obj, None);
    let e = load::load_obj(&path, &LoadOptions::default()).unwrap_err();
    super::assert_cup_element_1_has_no_area(&e);
    // Asked to, the loader leaves it out.
    let meshes = load::load_obj(&path, &LoadOptions::default().drop_degenerate(true)).unwrap();
    assert_eq!(meshes[0].object.elements().len(), 2);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn bad_obj_files_are_load_errors_naming_the_file() {
    let dir = temp_dir("bad-obj");
    let missing = dir.join("missing.obj");
    let e = load::load_obj(&missing, &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(&e, Error::Load { path, .. } if *path == missing),
        "{e}"
    );
    assert!(e.to_string().contains("cannot be read"), "{e}");

    let path = write_obj(&dir, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n", None);
    let e = load::load_obj(&path, &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(&e, Error::Load { reason, .. } if reason.contains("not a valid OBJ")),
        "{e}"
    );

    let path = write_obj(&dir, "v 0 0 0\nv 1 0 0\n", None);
    let e = load::load_obj(&path, &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(&e, Error::Load { reason, .. } if reason.contains("no faces")),
        "{e}"
    );

    // An MTL file it names and that is not there.
    let path = write_obj(
        &dir,
        "mtllib gone.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n",
        None,
    );
    let e = load::load_obj(&path, &LoadOptions::default()).unwrap_err();
    assert!(
        matches!(&e, Error::Load { path, .. } if path.ends_with("gone.mtl")),
        "{e}"
    );

    // An MTL value the crate refuses, named with its material.
    let obj = "mtllib scene.mtl\nusemtl Bad\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
    let path = write_obj(&dir, obj, Some("newmtl Bad\nillum 7\nNi -2\n"));
    let e = load::load_obj(&path, &LoadOptions::default()).unwrap_err();
    assert!(
        e.to_string()
            .contains("material \"Bad\": index of refraction -2"),
        "{e}"
    );
    let path = write_obj(
        &dir,
        obj,
        Some("newmtl Bad\nd 0.5\nTf spectral glass.rfl\n"),
    );
    let e = load::load_obj(&path, &LoadOptions::default()).unwrap_err();
    assert!(e.to_string().contains("Tf must be"), "{e}");

    // MTL's one-number grey is read; a colour of no number, or two, is an error naming the line.
    let path = write_obj(&dir, obj, Some("newmtl Bad\nKd 0.5\n"));
    let meshes = load::load_obj(&path, &LoadOptions::default().keep_albedo(true)).unwrap();
    assert_eq!(albedo(meshes[0].object.material()), Vec3::splat(0.5));
    let path = write_obj(&dir, obj, Some("newmtl Bad\n\nKs 0.5 0.5\n"));
    let e = load::load_obj(&path, &LoadOptions::default()).unwrap_err();
    assert!(
        e.to_string()
            .contains("line 3: Ks needs one number or three"),
        "{e}"
    );

    // Texture coordinates that tile cannot be a lightmap: an error named by the mesh when
    // strict (the default keeps the extents mapping, see tests/load/hostile.rs).
    let obj = "o Tiled\nv 0 0 0\nv 1 0 0\nv 0 0 -1\nvt 0 0\nvt 4 0\nvt 0 4\nf 1/1 2/2 3/3\n";
    let path = write_obj(&dir, obj, None);
    let strict = LoadOptions::default().strict_uv_lightmaps(true);
    let e = load::load_obj(&path, &strict).unwrap_err();
    assert_eq!(e.object_name(), Some("Tiled"), "{e}");
    let meshes = load::load_obj(&path, &LoadOptions::default().uv_lightmaps(false)).unwrap();
    let mapping = meshes[0].object.surface_mapping().unwrap();
    assert!(format!("{mapping:?}").starts_with("ExtentsMapping"));
    assert_eq!(meshes[0].uvs.as_ref().unwrap()[1], Vec2::new(4.0, 0.0));

    // The extension picks the loader; an unknown one is refused.
    assert!(load::load(&path, &strict.clone().uv_lightmaps(false)).is_ok());
    let e = load::load(dir.join("scene.fbx"), &LoadOptions::default()).unwrap_err();
    assert!(matches!(&e, Error::Load { reason, .. } if reason.contains("unknown extension")));
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_corrupted_or_truncated_obj_is_an_error_or_a_scene_never_a_panic() {
    let dir = temp_dir("obj-corrupt");
    let obj = std::fs::read(data("scene.obj")).unwrap();
    let mtl = std::fs::read(data("scene.mtl")).unwrap();
    std::fs::write(dir.join("scene.mtl"), &mtl).unwrap();
    let path = dir.join("scene.obj");
    let mut outcomes = [0usize; 2];
    let mut try_bytes = |obj: &[u8], mtl: &[u8]| {
        std::fs::write(&path, obj).unwrap();
        std::fs::write(dir.join("scene.mtl"), mtl).unwrap();
        match load::load_obj(&path, &LoadOptions::default()) {
            Ok(_) => outcomes[0] += 1,
            Err(e) => {
                outcomes[1] += 1;
                assert!(!e.to_string().is_empty());
            }
        }
    };
    for i in 0..obj.len() {
        for value in [b'-', b'9', b' ', b'\n', b'/', b'x'] {
            let mut bytes = obj.clone();
            bytes[i] = value;
            try_bytes(&bytes, &mtl);
        }
        try_bytes(&obj[..i], &mtl);
    }
    for i in 0..mtl.len() {
        let mut bytes = mtl.clone();
        bytes[i] = b'-';
        try_bytes(&obj, &bytes);
        try_bytes(&obj, &mtl[..i]);
    }
    assert!(outcomes[0] > 0 && outcomes[1] > 0, "{outcomes:?}");
    std::fs::remove_dir_all(dir).unwrap();
}
