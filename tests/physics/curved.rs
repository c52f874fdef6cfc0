//! Beams through smooth curved glass against photons: a solid glass cylinder with interpolated
//! normals on a table under a low sun, the Fresnel reflections followed. Along its wall the
//! interpolated normal turns from the base's to the top's, so the reflectance changes from
//! near 1 to a few percent across one element: beams must cut where the power their rays carry
//! is not linear, not only where their footprint bends.

use caustics::bake::{BakeOptions, Estimator, bake_texture};
use caustics::photon_map::PhotonMap;
use caustics::scene::{DirectionalLight, Material, ObjectId, Scene, surfaces};
use caustics::trace::{BeamOptions, Normals, TraceOptions, trace_beams, trace_photons};
use caustics_examples::glassware::lathe;
use glam::{Vec2, Vec3};

use crate::common::relative_rms;

/// Texels per side of the table's texture, and of the blocks the textures are compared in.
const TEXELS: u32 = 128;
const BLOCK: usize = 8;

/// A glass cylinder (radius 0.032 at its base, 0.036 at its top, 0.1 tall, 48 segments round)
/// standing 0.01 above a 0.8 x 0.6 table, a sun low from the front left: the scene and the table.
fn cylinder_on_a_table() -> (Scene, ObjectId) {
    let mut scene = Scene::new();
    let table = scene.add_object(
        surfaces::rectangle(
            Vec2::new(-0.4, -0.3),
            Vec2::new(0.4, 0.3),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    let profile = [(0.0, 0.01), (0.032, 0.01), (0.036, 0.11), (0.0, 0.11)];
    scene.add_object(lathe(
        &profile,
        48,
        Vec3::new(0.09, 0.08, 0.0),
        Material::refractive(1.5).unwrap(),
    ));
    scene
        .add_light(DirectionalLight::new(Vec3::new(0.35, 0.55, -0.6), Vec3::splat(800.0)).unwrap());
    (scene, table)
}

/// The texture's radiances summed in blocks of [`BLOCK`] x [`BLOCK`] texels.
fn blocks(texture: &caustics::bake::CausticTexture) -> Vec<f64> {
    let n = TEXELS as usize;
    let m = n / BLOCK;
    let mut out = vec![0.0; m * m];
    for (k, p) in texture.image().pixels().enumerate() {
        out[(k / n / BLOCK) * m + (k % n) / BLOCK] += f64::from(p.0[0]);
    }
    out
}

#[test]
fn beams_through_a_smooth_glass_cylinder_store_and_place_what_photons_do() {
    // 800k photons, each counted in its texel (a histogram: it converges, with no blur),
    // against beams from the elements at 300 cells, coarser than the cylinder's wall elements
    // are tall. Beams that carried their corners' mean power over a whole wall element lost
    // part of the reflected light and put the rest in the wrong places, by several times these
    // bounds (CHANGELOG.md has the figures).
    let (scene, table) = cylinder_on_a_table();
    let smooth = TraceOptions::default().normals(Normals::Interpolated);
    let bake = BakeOptions::default().resolution(TEXELS, TEXELS);
    let photons = trace_photons(&scene, &smooth.photons(800_000)).unwrap();
    let stored_by_photons = f64::from(photons.stats.stored_power.x);
    let map = PhotonMap::build(photons.photons).unwrap();
    let reference =
        bake_texture(&scene, table, &map, &bake.estimator(Estimator::Footprint)).unwrap();
    let beams = trace_beams(&scene, &smooth, &BeamOptions::default().cells(300)).unwrap();
    let stored_by_beams = f64::from(beams.stats.stored_power.x);
    let map = PhotonMap::build_beams(beams).unwrap();
    let texture = bake_texture(&scene, table, &map, &bake).unwrap();
    let stored = stored_by_beams / stored_by_photons - 1.0;
    let off = relative_rms(&blocks(&texture), &blocks(&reference));
    println!("stored {stored:+.5}, blocks {off:.5}");
    assert!(
        stored.abs() < 0.01,
        "beams store {stored_by_beams}, photons {stored_by_photons}"
    );
    assert!(off < 0.02, "beams {off} off photons in 8 x 8 blocks");
}
