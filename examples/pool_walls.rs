//! A pool with a floor and four walls, one lightmap for all five: the floor in the middle of the
//! atlas and each wall unfolded beside it (a cross), baked through the mesh's own texture
//! coordinates ([`UvMapping`]) with beams through the water's smooth (interpolated) normals, and shown by a small z-buffer renderer with the
//! lightmap applied.
//!
//! Fournier-Reeves water (the regular sea of the other examples) fills a 4 m x 4 m pool 1 m
//! deep, its walls 1.6 m high, under a sun 35 degrees from the vertical. Below the water line
//! the floor and the walls facing the sun take the refracted caustic; above it the wall facing
//! away from the sun takes the water's reflection, followed as a Fresnel reflection.
//!
//! ```text
//! cargo run --release --example pool_walls
//! cargo run --release --example pool_walls -- --cells 20000 --size 96 --grid 32 --out /tmp/walls
//! ```

use caustics_examples::{self as common, raster};

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

use caustics::bake::{BakeOptions, Baker, Estimator, ToneMap};
use caustics::photon_map::PhotonMap;
use caustics::scene::{DirectionalLight, Material, Object, Scene, UvMapping};
use caustics::trace::{BeamOptions, Normals, TraceOptions, trace_beams};
use glam::{Vec2, Vec3};
use raster::{Camera, Target, Vertex};

const USAGE: &str = "usage: pool_walls [--cells N] [--size TEXELS] [--grid QUADS] [--out DIR]";

/// Half the pool's side, its water level and its walls' height, m.
const HALF: f32 = 2.0;
const LEVEL: f32 = 1.0;
const HEIGHT: f32 = 1.6;
/// Texture units per metre: the floor's 4 m take the middle half of the atlas.
const SCALE: f32 = 0.5 / (2.0 * HALF);

/// The pool's inside: the floor and four walls as quads facing into the pool, each corner with
/// its place in the atlas. The walls unfold about the floor's edges, so each meets the floor's
/// chart along the edge they share; the seams are at the pool's four vertical corners.
fn pool_inside() -> caustics::Result<(Object, Vec<Vec2>)> {
    let c = |x: f32, y: f32, z: f32| Vec3::new(x * HALF, y * HALF, z);
    let floor_uv = |p: Vec3| Vec2::new(0.5 + p.x * SCALE, 0.5 + p.y * SCALE);
    let mut positions = Vec::new();
    let mut quads = Vec::new();
    let mut uvs = Vec::new();
    let mut quad = |corners: [Vec3; 4], uv: &dyn Fn(Vec3) -> Vec2| {
        let start = positions.len() as u32;
        positions.extend(corners);
        uvs.extend(corners.map(uv));
        quads.push([start, start + 1, start + 2, start + 3]);
    };
    // The floor, facing up.
    quad(
        [
            c(-1., -1., 0.),
            c(1., -1., 0.),
            c(1., 1., 0.),
            c(-1., 1., 0.),
        ],
        &floor_uv,
    );
    // Each wall, facing in, unfolded outward from the floor's edge by its height.
    let edge = 0.5 + HALF * SCALE;
    quad(
        [
            c(1., -1., 0.),
            c(1., -1., HEIGHT),
            c(1., 1., HEIGHT),
            c(1., 1., 0.),
        ],
        &|p| Vec2::new(edge + p.z * SCALE, 0.5 + p.y * SCALE),
    );
    quad(
        [
            c(-1., 1., 0.),
            c(-1., 1., HEIGHT),
            c(-1., -1., HEIGHT),
            c(-1., -1., 0.),
        ],
        &|p| Vec2::new(1.0 - edge - p.z * SCALE, 0.5 + p.y * SCALE),
    );
    quad(
        [
            c(1., 1., 0.),
            c(1., 1., HEIGHT),
            c(-1., 1., HEIGHT),
            c(-1., 1., 0.),
        ],
        &|p| Vec2::new(0.5 + p.x * SCALE, edge + p.z * SCALE),
    );
    quad(
        [
            c(-1., -1., 0.),
            c(-1., -1., HEIGHT),
            c(1., -1., HEIGHT),
            c(1., -1., 0.),
        ],
        &|p| Vec2::new(0.5 + p.x * SCALE, 1.0 - edge - p.z * SCALE),
    );
    let object = Object::new(positions, quads, Material::receiver())?;
    let mapping = UvMapping::per_corner(&object, uvs.iter().copied())?;
    Ok((object.with_mapping(Arc::new(mapping)), uvs))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (mut cells, mut size, mut grid, mut out) = (
        400_000usize,
        512u32,
        128u32,
        PathBuf::from("out/pool_walls"),
    );
    for (name, value) in common::flags(USAGE)? {
        match name.as_str() {
            "cells" => cells = common::parse(&name, &value)?,
            "size" => size = common::parse(&name, &value)?,
            "grid" => grid = common::parse(&name, &value)?,
            "out" => out = PathBuf::from(value),
            _ => return Err(format!("unknown flag --{name}\n{USAGE}").into()),
        }
    }
    std::fs::create_dir_all(&out)?;

    let t = Instant::now();
    let mut scene = Scene::new();
    let water = caustics::scene::water::Water::new(
        LEVEL,
        Some(LEVEL),
        common::regular_water().trains().cloned().collect(),
    )?;
    let half = Vec2::splat(HALF);
    let surface = water.mesh(grid, grid, -half, half, 0.0, Material::refractive(1.33)?)?;
    let water_id = scene.add_object(surface);
    let (inside, uvs) = pool_inside()?;
    let pool = scene.add_object(inside);
    let tilt = 35f32.to_radians();
    let sun = Vec3::new(tilt.sin(), 0.3 * tilt.sin(), -tilt.cos());
    scene.add_light(DirectionalLight::new(sun, Vec3::splat(1000.0))?);
    let t_scene = t.elapsed();

    let t = Instant::now();
    let options = TraceOptions::default()
        .seed(1)
        .normals(Normals::Interpolated);
    let beam_options = BeamOptions::default().cells(cells);
    let traced = trace_beams(&scene, &options, &beam_options)?;
    let (beams, photons) = (traced.beams.len(), traced.photons.len());
    let landed = traced.stats.stored_power;
    let map = PhotonMap::build_beams(traced)?;
    let t_trace = t.elapsed();

    let t = Instant::now();
    let options = BakeOptions::default()
        .resolution(size, size)
        .estimator(Estimator::Beams);
    let baker = Baker::new(&scene, pool, &options)?;
    let lightmap = baker.bake(&map)?;
    let t_bake = t.elapsed();
    let covered = baker.coverage().iter().filter(|&&c| c > 0.0).count();

    let mean = lightmap.mean().max_element();
    let exposure = if mean > 0.0 { 0.5 / mean } else { 1.0 };
    let atlas = out.join("pool_walls_lightmap.png");
    lightmap.save_png(&atlas, ToneMap::Reinhard { exposure })?;
    lightmap.save_hdr(out.join("pool_walls_lightmap.hdr"))?;

    // The pool seen from above a corner: the lightmap on the floor and walls (plus a little sky
    // light), the water drawn over it, half transparent.
    let t = Instant::now();
    let (w, h) = (size * 2, size * 3 / 2);
    let eye = Vec3::new(-2.2 * HALF, -1.7 * HALF, 3.2 * HEIGHT);
    let camera = Camera::look_at(
        eye,
        Vec3::new(0.2 * HALF, 0.2 * HALF, 0.3 * HEIGHT),
        45.0,
        w as f32 / h as f32,
    );
    let mut target = Target::new(w, h, Vec3::new(40.0, 60.0, 90.0));
    let lit = lightmap.light_base(
        &image::Rgb32FImage::from_pixel(size, size, image::Rgb([0.85, 0.88, 0.9])),
        Vec3::splat(0.25 * mean),
    )?;
    let object = scene.object(pool)?;
    let vertices: Vec<Vertex> = object
        .positions()
        .iter()
        .zip(&uvs)
        .map(|(&position, &uv)| Vertex {
            position,
            uv,
            colour: Vec3::ONE,
        })
        .collect();
    // The walls seen from behind (the two nearest the camera) are left out, to look in.
    let triangles: Vec<[u32; 3]> = (0..object.elements().len() as u32)
        .filter(|&e| {
            let element = &object.elements()[e as usize];
            let p = object.positions()[4 * e as usize];
            element.normal().dot(eye - p) > 0.0
        })
        .flat_map(|e| [[4 * e, 4 * e + 1, 4 * e + 2], [4 * e, 4 * e + 2, 4 * e + 3]])
        .collect();
    target.draw(
        &camera,
        &vertices,
        &triangles,
        &raster::Material {
            texture: Some(&lit),
            alpha: 1.0,
        },
    );
    let surface = scene.object(water_id)?;
    let vertices: Vec<Vertex> = surface
        .positions()
        .iter()
        .map(|&position| Vertex {
            position,
            uv: Vec2::ZERO,
            colour: Vec3::new(0.1, 0.35, 0.45) * 2.0 * mean,
        })
        .collect();
    let triangles: Vec<[u32; 3]> = (0..surface.elements().len())
        .map(|e| {
            let v = surface.element_vertices(e);
            [v[0], v[1], v[2]]
        })
        .collect();
    target.draw(
        &camera,
        &vertices,
        &triangles,
        &raster::Material {
            texture: None,
            alpha: 0.3,
        },
    );
    let render = out.join("pool_walls.png");
    caustics::bake::CausticTexture::from_image(target.image(), pool)
        .save_png(&render, ToneMap::Reinhard { exposure })?;
    let t_render = t.elapsed();

    println!(
        "caustics pool_walls: a 4 m pool of Fournier-Reeves water, {} triangles, sun 35 degrees off vertical",
        surface.elements().len()
    );
    println!(
        "cells            {:>10}   ({beams} beams, {photons} photons at the subdivision limit)",
        common::thousands(cells)
    );
    println!(
        "landed           {:>10.1}   W on the floor and walls",
        landed.x
    );
    println!(
        "lightmap         {:>10}   ({size} x {size}, {covered} texels on the charts, gutter {} texels)",
        size * size,
        options.gutter_texels()
    );
    println!("stage            time (ms)");
    for (name, d) in [
        ("scene", t_scene),
        ("trace + map", t_trace),
        ("bake", t_bake),
        ("render", t_render),
    ] {
        println!("  {name:<14} {:>9.1}", d.as_secs_f64() * 1e3);
    }
    for p in [&atlas, &render] {
        println!("wrote {}", p.display());
    }
    Ok(())
}
