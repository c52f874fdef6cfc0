use super::*;
use crate::scene::{Material, surfaces};

fn floor() -> Object {
    surfaces::rectangle(Vec2::ZERO, Vec2::new(2.0, 1.0), 0.0, Material::receiver()).unwrap()
}

#[test]
fn a_rectangle_maps_through_its_uvs_and_back() {
    let floor = floor();
    let uvs: Vec<Vec2> = floor
        .positions()
        .iter()
        .map(|p| Vec2::new(0.1 + 0.4 * p.x, 0.2 + 0.5 * p.y))
        .collect();
    let m = UvMapping::per_vertex(&floor, uvs).unwrap();
    let sp = m.surface_point(Vec2::new(0.5, 0.45)).unwrap();
    assert!((sp.position - Vec3::new(1.0, 0.5, 0.0)).length() < 1e-6);
    assert_eq!(sp.normal, Vec3::Z);
    let back = m.texture_coordinates(sp.position, sp.element).unwrap();
    assert!((back - Vec2::new(0.5, 0.45)).length() < 1e-6);
    // Area 2 over a texture area of 0.8 x 0.5.
    assert!((m.area_per_uv(&sp).unwrap() - 2.0 / 0.4).abs() < 1e-5);
    assert!(m.surface_point(Vec2::new(0.05, 0.5)).is_none());
}

#[test]
fn overlapping_and_degenerate_charts_are_refused() {
    let floor = floor();
    // Both halves of the quad's fan onto one triangle of texture space: they overlap.
    let folded = [
        Vec2::new(0.0, 0.0),
        Vec2::new(1.0, 0.0),
        Vec2::new(1.0, 1.0),
        Vec2::new(1.0, 0.5),
    ];
    assert!(matches!(
        UvMapping::per_corner(&floor, folded),
        Err(Error::OverlappingUvs { elements: (0, 0) })
    ));
    let flat = [
        Vec2::ZERO,
        Vec2::new(1.0, 0.0),
        Vec2::new(0.5, 0.0),
        Vec2::ONE,
    ];
    assert!(matches!(
        UvMapping::per_corner(&floor, flat),
        Err(Error::InvalidUvs { element: 0, .. })
    ));
    let outside = [Vec2::ZERO, Vec2::new(1.5, 0.0), Vec2::ONE, Vec2::Y];
    assert!(matches!(
        UvMapping::per_corner(&floor, outside),
        Err(Error::InvalidUvs { element: 0, .. })
    ));
    assert!(matches!(
        UvMapping::per_vertex(&floor, [Vec2::ZERO]),
        Err(Error::AttributeCount { .. })
    ));
}

#[test]
fn errors_of_a_named_object_name_it() {
    let floor = floor().with_name("Floor");
    let e = UvMapping::per_vertex(&floor, [Vec2::ZERO]).unwrap_err();
    assert_eq!(e.object_name(), Some("Floor"));
}
