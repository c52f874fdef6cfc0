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

#[test]
fn concave_elements_and_corners_on_a_side_map_whole() {
    // An L-shaped element of area 3 and a rectangle with a corner on its side, from every start.
    let l = [(0., 0.), (2., 0.), (2., 1.), (1., 1.), (1., 2.), (0., 2.)];
    let t = [(0., 0.), (1., 0.), (2., 0.), (2., 1.), (0., 1.)];
    for (shape, area) in [(&l[..], 3.0), (&t[..], 2.0)] {
        for start in 0..shape.len() {
            let positions: Vec<Vec3> = (0..shape.len())
                .map(|i| {
                    let (x, y) = shape[(i + start) % shape.len()];
                    Vec3::new(x, y, 0.0)
                })
                .collect();
            let uvs: Vec<Vec2> = positions.iter().map(|p| p.truncate() / 2.5).collect();
            let polygon: Vec<u32> = (0..shape.len() as u32).collect();
            let object = Object::new(positions, [polygon], Material::receiver()).unwrap();
            let m = UvMapping::per_vertex(&object, uvs).unwrap();
            let cov = m.coverage(32, 32).unwrap();
            let got: f64 = cov.iter().flatten().map(|c| f64::from(c.area)).sum();
            assert!(
                (got - area).abs() < 1e-5,
                "start {start}: {got} against {area}"
            );
        }
    }
}

#[test]
fn charts_touching_within_rounding_do_not_overlap_and_empty_textures_cover_nothing() {
    // Two triangles sharing a diagonal, one shared corner moved by one f32 step.
    let object = Object::new(
        vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
        [[0u32, 1, 2], [0, 2, 3]],
        Material::receiver(),
    )
    .unwrap();
    let step = f32::from_bits(0.5f32.to_bits() + 1);
    let uvs = [
        Vec2::ZERO,
        Vec2::new(0.5, 0.0),
        Vec2::splat(0.5),
        Vec2::ZERO,
        Vec2::new(step, 0.5),
        Vec2::new(0.0, 0.5),
    ];
    let m = UvMapping::per_corner(&object, uvs).unwrap();
    assert_eq!(m.coverage(0, 0), Some(Vec::new()));
    assert_eq!(m.coverage(4, 0), Some(Vec::new()));
    assert_eq!(m.coverage(1 << 14, 1 << 13), None);
}

#[test]
fn errors_of_a_named_object_name_it() {
    let floor = floor().with_name("Floor");
    let e = UvMapping::per_vertex(&floor, [Vec2::ZERO]).unwrap_err();
    assert_eq!(e.object_name(), Some("Floor"));
}
