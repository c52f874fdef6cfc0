//! Scene files in: OBJ with MTL (feature `obj`) and glTF 2.0 (feature `gltf`), from files the
//! tests write and from files written by independent tools (`tests/data/make_data.py`: trimesh
//! and pygltflib), in both up axes, and the table scene with its lights
//! (`tests/data/make_table.py`, the standard library only).
#![cfg(any(feature = "obj", feature = "gltf"))]

#[cfg(feature = "gltf")]
mod gltf;
#[cfg(all(feature = "obj", feature = "gltf"))]
mod hostile;
#[cfg(feature = "obj")]
mod obj;

use std::path::{Path, PathBuf};

use caustics::Error;
use caustics::scene::load::{self, LoadOptions, Mesh};
use caustics::scene::{Material, UpAxis};
use glam::{Vec2, Vec3};

/// The shipped file `name` of `tests/data`.
fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(name)
}

/// A fresh directory of this test's own under the system's temporary one.
fn temp_dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("caustics-load-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn mesh<'a>(meshes: &'a [Mesh], name: &str) -> &'a Mesh {
    meshes
        .iter()
        .find(|m| m.name == name)
        .unwrap_or_else(|| panic!("no mesh {name:?} in {:?}", names(meshes)))
}

fn names(meshes: &[Mesh]) -> Vec<&str> {
    meshes.iter().map(|m| m.name.as_str()).collect()
}

fn close(a: Vec3, b: Vec3, tolerance: f32) -> bool {
    (a - b).length() <= tolerance
}

/// The receiver's albedo (its Lambertian BRDF times pi).
fn albedo(material: &Material) -> Vec3 {
    let receiver = material.receiver_part().expect("a receiver");
    receiver.brdf().constant().expect("a Lambertian BRDF") * std::f32::consts::PI
}

fn refractive(material: &Material) -> &caustics::scene::Refractive {
    match material {
        Material::Refractive(r) => r,
        other => panic!("not refractive: {other:?}"),
    }
}

/// The shipped floor (both files): Y-up, 4 x 4 at y = 0, with these texture coordinates (the
/// crate's convention, v up).
const FLOOR: [[f32; 3]; 4] = [
    [-2.0, 0.0, 2.0],
    [2.0, 0.0, 2.0],
    [2.0, 0.0, -2.0],
    [-2.0, 0.0, -2.0],
];
const FLOOR_UVS: [[f32; 2]; 4] = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];

/// The shipped floor's checks in the world of `up`: positions, UVs, element facing, and the
/// lightmap made from its UVs mapping a texel to where the UVs put it.
fn check_floor(floor: &Mesh, up: UpAxis) {
    let positions: Vec<Vec3> = floor.object.positions().to_vec();
    let expected: Vec<Vec3> = FLOOR
        .iter()
        .map(|&p| up.from_y_up(Vec3::from_array(p)))
        .collect();
    assert_eq!(positions, expected);
    let uvs = floor
        .uvs
        .as_ref()
        .expect("the floor has texture coordinates");
    assert_eq!(uvs, &FLOOR_UVS.map(Vec2::from_array));
    assert_eq!(floor.object.elements().len(), 2);
    for e in floor.object.elements() {
        assert!(close(e.normal(), up.up(), 1e-6), "{:?}", e.normal());
    }
    // The UV lightmap: (u, v) = (0.25, 0.75) lies at x = -1 and, v growing towards -z, z = -1.
    let mapping = floor
        .object
        .surface_mapping()
        .expect("a receiver's mapping");
    assert!(
        format!("{mapping:?}").starts_with("UvMapping"),
        "{mapping:?}"
    );
    let point = mapping.surface_point(Vec2::new(0.25, 0.75)).unwrap();
    assert!(close(
        point.position,
        up.from_y_up(Vec3::new(-1.0, 0.0, -1.0)),
        1e-5
    ));
    assert!(close(point.normal, up.up(), 1e-6));
}

/// Checks that `e` is the error of element 1 of mesh "Cup" having no area, named by its mesh.
fn assert_cup_element_1_has_no_area(e: &Error) {
    assert!(
        e.to_string()
            .starts_with("object \"Cup\": element 1 has zero or vanishing area"),
        "{e}"
    );
    assert!(matches!(
        e.without_object(),
        Error::DegeneratePolygon { element: 1 }
    ));
}
