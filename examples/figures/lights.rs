//! The figures of the lights and materials past the paper's: each a receiver's caustic texture,
//! seen from above, baked from beams (noise-free) where the scene allows.

use std::path::Path;
use std::time::Instant;

use caustics::bake::{BakeOptions, bake_texture};
use caustics::photon_map::PhotonMap;
use caustics::scene::{Conductor, DirectionalLight, Material, Object, Scene, surfaces};
use caustics::trace::{Normals, TraceOptions, trace_beams};
use glam::{Vec2, Vec3};

use crate::{Figure, Preset, ms, save};

/// A cylinder of `segments` quads, radius `radius`, from z = 0 to `height`, open at both ends.
pub fn cylinder(
    segments: u32,
    radius: f32,
    height: f32,
    material: Material,
) -> caustics::Result<Object> {
    let mut positions = Vec::new();
    for k in 0..segments {
        let a = k as f32 / segments as f32 * std::f32::consts::TAU;
        let (s, c) = a.sin_cos();
        positions.push(Vec3::new(radius * c, radius * s, 0.0));
        positions.push(Vec3::new(radius * c, radius * s, height));
    }
    let faces: Vec<Vec<u32>> = (0..segments)
        .map(|k| {
            let (a, b) = (2 * k, 2 * ((k + 1) % segments));
            vec![a, b, b + 1, a + 1]
        })
        .collect();
    Object::new(positions, faces, material)
}

/// Adds the figures of lights and materials to `figs`.
pub fn figures(p: &Preset, out: &Path, figs: &mut Vec<Figure>) -> caustics::Result<()> {
    gold_ring(p, out, figs)
}

/// A gold ring on a table under a low sun: inside, the nephroid (the coffee cup's caustic),
/// outside, the light the ring throws back, both in gold's colour.
fn gold_ring(p: &Preset, out: &Path, figs: &mut Vec<Figure>) -> caustics::Result<()> {
    let t = Instant::now();
    let mut scene = Scene::new();
    scene.add_object(cylinder(
        256,
        1.0,
        0.4,
        Material::Conductor(Conductor::gold()),
    )?);
    let table = scene.add_object(surfaces::rectangle(
        Vec2::splat(-2.0),
        Vec2::splat(2.0),
        0.0,
        Material::receiver(),
    )?);
    let elevation = 10f32.to_radians();
    scene.add_light(DirectionalLight::new(
        Vec3::new(elevation.cos(), 0.0, -elevation.sin()),
        Vec3::splat(1000.0),
    )?);
    let cells = p.photons;
    let options = TraceOptions::default()
        .photons(cells)
        .normals(Normals::Interpolated)
        .max_depth(2);
    let map = PhotonMap::build_beams(trace_beams(&scene, &options)?)?;
    let tex = bake_texture(
        &scene,
        table,
        &map,
        &BakeOptions::default().resolution(p.size, p.size),
    )?;
    let file = "gold_ring.png";
    save(&tex, out, file, 0.5 / tex.mean().max_element())?;
    figs.push(Figure {
        file: file.into(),
        title: "A gold ring",
        paper: "(beyond the paper: reflection caustics from a metal)",
        params: format!(
            "a gold ring (Conductor::gold, complex index per RGB channel), radius 1 m, 0.4 m tall, 256 facets with interpolated normals, on a 4 m x 4 m table; sun 10 degrees above the horizon, 1000 W/m²; up to 2 reflections; {cells} beam cells, {} x {} texels (Estimator::Beams)",
            p.size, p.size
        ),
        ms: ms(t),
    });
    Ok(())
}
