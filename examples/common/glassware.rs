//! Glass on a table before a wall, the scene users bring to caustics: a lathed wine glass and a
//! tumbler of water (a glass shell with water inside), smooth normals, on a white table top
//! before a white wall, lit by a parallel sun through a window and a spot lamp above. The
//! benchmark report bakes the table's lightmap from it.

use caustics::scene::{DirectionalLight, Material, Object, ObjectId, Scene, SpotLight, surfaces};
use glam::{Vec2, Vec3};

/// The glasses' index, and the water's.
const GLASS: f32 = 1.5;
const WATER: f32 = 1.33;

/// The scene and its table top's id.
pub struct GlassTable {
    pub scene: Scene,
    pub table: ObjectId,
}

/// A closed solid of revolution about the vertical axis through `centre`: `profile` is its
/// outline as `(radius, height)` from a point on the axis round to another point on the axis,
/// turned in `segments` steps; each vertex takes the normal of the profile at it (the mean of
/// its two segments' outward normals), so the solid is smooth around and along the profile,
/// but where the profile turns sharply (the rim, the foot's edge) the normal is the mean there.
/// Wound counter-clockwise from outside where the profile runs from the bottom outwards.
pub fn lathe(profile: &[(f32, f32)], segments: u32, centre: Vec3, material: Material) -> Object {
    let n = profile.len();
    assert!(n >= 3, "a profile of three points at least");
    // The outward normal of each profile segment in the (radius, height) plane.
    let segment_normal = |k: usize| {
        let (r0, z0) = profile[k];
        let (r1, z1) = profile[k + 1];
        Vec2::new(z1 - z0, r0 - r1).normalize_or_zero()
    };
    let profile_normal: Vec<Vec2> = (0..n)
        .map(|k| {
            let before = if k > 0 {
                segment_normal(k - 1)
            } else {
                Vec2::ZERO
            };
            let after = if k + 1 < n {
                segment_normal(k)
            } else {
                Vec2::ZERO
            };
            (before + after).normalize_or_zero()
        })
        .collect();
    // The two ends lie on the axis: one vertex each; the rest a ring of `segments` vertices.
    let mut positions = vec![centre + Vec3::Z * profile[0].1];
    let mut normals = vec![Vec3::new(0.0, 0.0, profile_normal[0].y.signum())];
    for k in 1..n - 1 {
        let (r, z) = profile[k];
        for s in 0..segments {
            let a = std::f32::consts::TAU * s as f32 / segments as f32;
            let (sin, cos) = a.sin_cos();
            positions.push(centre + Vec3::new(r * cos, r * sin, z));
            let m = profile_normal[k];
            normals.push(Vec3::new(m.x * cos, m.x * sin, m.y).normalize_or(Vec3::Z));
        }
    }
    positions.push(centre + Vec3::Z * profile[n - 1].1);
    normals.push(Vec3::new(0.0, 0.0, profile_normal[n - 1].y.signum()));
    let last = positions.len() as u32 - 1;
    let ring = |k: usize, s: u32| 1 + (k as u32 - 1) * segments + s % segments;
    let mut faces: Vec<Vec<u32>> = Vec::new();
    for s in 0..segments {
        // The fan round the first point, the strips between rings, the fan round the last.
        faces.push(vec![0, ring(1, s + 1), ring(1, s)]);
        for k in 1..n - 2 {
            faces.push(vec![ring(k, s), ring(k, s + 1), ring(k + 1, s + 1)]);
            faces.push(vec![ring(k, s), ring(k + 1, s + 1), ring(k + 1, s)]);
        }
        faces.push(vec![ring(n - 2, s), ring(n - 2, s + 1), last]);
    }
    Object::new(positions, faces, material)
        .and_then(|o| o.with_normals(normals))
        .expect("a valid solid of revolution")
}

/// The wine glass's outline: foot, stem, the bowl's outside up to the rim, its inside down.
const WINE_GLASS: [(f32, f32); 14] = [
    (0.0, 0.0),
    (0.035, 0.0),
    (0.036, 0.004),
    (0.006, 0.008),
    (0.004, 0.06),
    (0.012, 0.075),
    (0.035, 0.095),
    (0.043, 0.125),
    (0.040, 0.165),
    (0.037, 0.18),
    (0.034, 0.178),
    (0.038, 0.125),
    (0.030, 0.095),
    (0.0, 0.080),
];

/// The tumbler's glass: base, outer wall, rim, inner wall, the inside of the base.
const TUMBLER: [(f32, f32); 7] = [
    (0.0, 0.0),
    (0.032, 0.0),
    (0.036, 0.10),
    (0.033, 0.10),
    (0.0295, 0.012),
    (0.025, 0.010),
    (0.0, 0.010),
];

/// The water inside the tumbler, a hair inside its glass: bottom, side, surface.
const TUMBLER_WATER: [(f32, f32); 5] = [
    (0.0, 0.0105),
    (0.0245, 0.0105),
    (0.0291, 0.0125),
    (0.0316, 0.075),
    (0.0, 0.075),
];

/// The glass-on-table scene at `segments` steps round each solid (48 for the report's).
pub fn glass_table(segments: u32) -> caustics::Result<GlassTable> {
    let mut scene = Scene::new();
    let table = scene.add_object(surfaces::rectangle(
        Vec2::new(-0.4, -0.3),
        Vec2::new(0.4, 0.3),
        0.0,
        Material::receiver(),
    )?);
    // The wall behind, facing the room (-y).
    let wall = Object::new(
        vec![
            Vec3::new(-0.4, 0.3, 0.0),
            Vec3::new(0.4, 0.3, 0.0),
            Vec3::new(0.4, 0.3, 0.6),
            Vec3::new(-0.4, 0.3, 0.6),
        ],
        [[0u32, 1, 2, 3]],
        Material::receiver(),
    )?;
    scene.add_object(wall);
    let glass = Material::refractive(GLASS)?;
    scene.add_object(lathe(
        &WINE_GLASS,
        segments,
        Vec3::new(-0.08, 0.05, 0.0),
        glass.clone(),
    ));
    scene.add_object(lathe(&TUMBLER, segments, Vec3::new(0.09, 0.08, 0.0), glass));
    scene.add_object(lathe(
        &TUMBLER_WATER,
        segments,
        Vec3::new(0.09, 0.08, 0.0),
        Material::refractive(WATER)?,
    ));
    // A low sun through a window, from the front left, and a lamp above the glasses.
    scene.add_light(DirectionalLight::new(
        Vec3::new(0.35, 0.55, -0.6),
        Vec3::splat(800.0),
    )?);
    scene.add_light(SpotLight::new(
        Vec3::new(-0.05, -0.15, 0.7),
        Vec3::new(0.05, 0.25, -0.7),
        Vec3::splat(60.0),
        0.35,
        0.5,
    )?);
    Ok(GlassTable { scene, table })
}
