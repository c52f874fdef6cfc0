//! `UpAxis`: the rotation between Y-up and Z-up worlds, and the `surfaces` helpers facing +y.

use caustics::scene::{Material, Object, UpAxis, surfaces};
use glam::{Vec2, Vec3};

#[test]
fn the_rotation_is_proper_and_the_two_directions_invert_each_other() {
    let points = [
        Vec3::X,
        Vec3::Y,
        Vec3::Z,
        Vec3::new(1.5, -2.25, 3.0),
        Vec3::new(-0.5, 0.125, -7.0),
    ];
    assert_eq!(UpAxis::Z.from_y_up(Vec3::Y), Vec3::Z);
    assert_eq!(
        UpAxis::Z.from_y_up(Vec3::new(1.0, 2.0, 3.0)),
        Vec3::new(1.0, -3.0, 2.0)
    );
    assert_eq!(UpAxis::Y.from_z_up(Vec3::Z), Vec3::Y);
    assert_eq!(UpAxis::Y.up(), Vec3::Y);
    assert_eq!(UpAxis::Z.up(), Vec3::Z);
    assert_eq!(UpAxis::default(), UpAxis::Z);
    for p in points {
        assert_eq!(UpAxis::Y.from_y_up(p), p);
        assert_eq!(UpAxis::Z.from_z_up(p), p);
        assert_eq!(UpAxis::Y.from_z_up(UpAxis::Z.from_y_up(p)), p);
        assert_eq!(UpAxis::Z.from_y_up(UpAxis::Y.from_z_up(p)), p);
    }
    // A proper rotation: it keeps the cross product (so windings and facing), and lengths.
    let r = |v| UpAxis::Z.from_y_up(v);
    for (a, b) in [(Vec3::X, Vec3::Y), (points[3], points[4])] {
        assert!((r(a.cross(b)) - r(a).cross(r(b))).length() < 1e-5);
        assert_eq!(r(a).length(), a.length());
    }
}

/// `y_up` equals `z_up` turned by `from_z_up`: the same vertices in the same order, the same
/// elements, and normals turned (up to the rounding of planes computed in other coordinates).
fn assert_turned(y_up: &Object, z_up: &Object) {
    assert_eq!(y_up.positions().len(), z_up.positions().len());
    for (a, b) in y_up.positions().iter().zip(z_up.positions()) {
        assert_eq!(*a, UpAxis::Y.from_z_up(*b));
    }
    assert_eq!(y_up.elements().len(), z_up.elements().len());
    for e in 0..y_up.elements().len() {
        assert_eq!(y_up.element_vertices(e), z_up.element_vertices(e));
        let turned = UpAxis::Y.from_z_up(z_up.elements()[e].normal());
        assert!((y_up.elements()[e].normal() - turned).length() < 1e-5);
    }
    for (a, b) in y_up.normals().iter().zip(z_up.normals()) {
        assert!((*a - UpAxis::Y.from_z_up(*b)).length() < 1e-5);
    }
}

#[test]
fn a_y_up_rectangle_faces_plus_y_and_is_the_turned_z_up_one() {
    let (min, max) = (Vec2::new(-1.0, 0.5), Vec2::new(2.0, 3.0));
    let y_up = UpAxis::Y
        .rectangle(min, max, 0.75, Material::receiver())
        .unwrap();
    assert_eq!(y_up.elements().len(), 1);
    assert_eq!(y_up.elements()[0].normal(), Vec3::Y);
    // Over x in [min.x, max.x] and z in [min.y, max.y], at y = 0.75.
    let b = y_up.bounds();
    assert_eq!(
        (b.min, b.max),
        (Vec3::new(-1.0, 0.75, 0.5), Vec3::new(2.0, 0.75, 3.0))
    );
    let z_up = surfaces::rectangle(
        Vec2::new(min.x, -max.y),
        Vec2::new(max.x, -min.y),
        0.75,
        Material::receiver(),
    )
    .unwrap();
    assert_turned(&y_up, &z_up);
    // The Z-up method is the helper itself.
    let same = UpAxis::Z
        .rectangle(min, max, 0.75, Material::receiver())
        .unwrap();
    let helper = surfaces::rectangle(min, max, 0.75, Material::receiver()).unwrap();
    assert_eq!(same.positions(), helper.positions());
    assert_eq!(same.elements()[0].normal(), Vec3::Z);
    // Bad extents are refused as the helper refuses them.
    assert!(
        UpAxis::Y
            .rectangle(max, min, 0.0, Material::receiver())
            .is_err()
    );
}

#[test]
fn a_y_up_height_field_faces_plus_y_and_is_the_turned_z_up_one() {
    let height = |x: f32, z: f32| 1.0 + 0.05 * (3.0 * x).sin() * (2.0 * z).cos();
    let (min, max) = (Vec2::new(0.0, -1.0), Vec2::new(2.0, 1.0));
    let y_up = UpAxis::Y
        .height_field(12, 8, min, max, height, Material::receiver())
        .unwrap();
    assert_eq!(y_up.elements().len(), 2 * 12 * 8);
    assert!(y_up.elements().iter().all(|e| e.normal().y > 0.9));
    assert!(y_up.normals().iter().all(|n| n.y > 0.9));
    // Every vertex is on the surface y = height(x, z).
    for p in y_up.positions() {
        assert_eq!(p.y, height(p.x, p.z));
        assert!(p.x >= min.x && p.x <= max.x && p.z >= min.y && p.z <= max.y);
    }
    let z_up = surfaces::height_field(
        12,
        8,
        Vec2::new(min.x, -max.y),
        Vec2::new(max.x, -min.y),
        |x, y| height(x, -y),
        Material::receiver(),
    )
    .unwrap();
    assert_turned(&y_up, &z_up);
    let same = UpAxis::Z
        .height_field(12, 8, min, max, height, Material::receiver())
        .unwrap();
    assert!(same.elements().iter().all(|e| e.normal().z > 0.9));
}

#[test]
fn a_y_up_grid_faces_plus_y_and_is_the_turned_z_up_one() {
    let place = |g: Vec2| Vec3::new(g.x, 0.1 * g.x * g.y, g.y);
    let (min, max) = (Vec2::new(-1.0, -1.0), Vec2::new(1.0, 2.0));
    let y_up = UpAxis::Y
        .grid(4, 6, min, max, place, Material::receiver())
        .unwrap();
    assert!(y_up.elements().iter().all(|e| e.normal().y > 0.9));
    let z_up = surfaces::grid(
        4,
        6,
        Vec2::new(min.x, -max.y),
        Vec2::new(max.x, -min.y),
        |p| UpAxis::Z.from_y_up(place(Vec2::new(p.x, -p.y))),
        Material::receiver(),
    )
    .unwrap();
    assert_turned(&y_up, &z_up);
    assert!(
        UpAxis::Y
            .grid(0, 6, min, max, place, Material::receiver())
            .is_err()
    );
}
