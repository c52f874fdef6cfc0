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
fn two_charts_that_touch_do_not_overlap_and_cover_exactly() {
    // Two triangles of one quad, each laid out as its own chart, the second mirrored.
    let floor = floor();
    let uvs = [
        Vec2::new(0.0, 0.0),
        Vec2::new(0.5, 0.0),
        Vec2::new(0.5, 0.5),
        // The second corner list restarts at corner 0: per corner, a fan of (0, 1, 2), (0, 2, 3).
        Vec2::new(0.5, 0.75),
    ];
    let m = UvMapping::per_corner(&floor, uvs).unwrap();
    let cov = m.coverage(8, 8).unwrap();
    let fraction: f64 = cov.iter().flatten().map(|c| f64::from(c.fraction)).sum();
    let area: f64 = cov.iter().flatten().map(|c| f64::from(c.area)).sum();
    // Texture area 0.125 + 0.0625 of 64 texels; surface area 2.
    assert!(
        (fraction - (0.125 + 0.0625) * 64.0).abs() < 1e-4,
        "{fraction}"
    );
    assert!((area - 2.0).abs() < 1e-5, "{area}");
}
