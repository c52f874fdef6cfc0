//! The main job: caustics on the floor of a pool of wavy water.
//!
//! A water surface (a sum of sine waves, 256 x 256 quads split into 131,072 triangles, index
//! 1.33) lies 2 m above a flat 10 m x 10 m floor, lit by a directional light of 1000 W/m^2
//! (about the sun's). One million photons are traced through the water onto the floor, stored in
//! the photon map, and baked into a 512 x 512 caustic texture, written as an 8-bit PNG and as a
//! linear Radiance HDR file.
//!
//! ```text
//! cargo run --release --example pool                  # the full job
//! cargo run --release --example pool -- --photons 50000 --size 64 --grid 64 --out /tmp/pool
//! ```

use std::path::PathBuf;
use std::time::Instant;

use caustics::bake::{BakeOptions, ToneMap, bake_texture};
use caustics::photon_map::PhotonMap;
use caustics::scene::{DirectionalLight, Material, Scene, surfaces};
use caustics::trace::{TraceOptions, trace_photons_with_stats};
use glam::{Vec2, Vec3};

/// Water height above the floor (m) at (x, y): a still level of 2 m and four sine waves.
fn water_height(x: f32, y: f32) -> f32 {
    // (amplitude m, wavelength m, direction angle rad, phase rad)
    const WAVES: [(f32, f32, f32, f32); 4] = [
        (0.030, 1.6, 0.3, 0.0),
        (0.022, 1.1, 1.9, 1.3),
        (0.015, 0.8, 4.0, 2.1),
        (0.010, 0.55, 2.6, 0.7),
    ];
    2.0 + WAVES
        .iter()
        .map(|&(a, l, dir, phase)| {
            let k = std::f32::consts::TAU / l;
            a * (k * (x * dir.cos() + y * dir.sin()) + phase).sin()
        })
        .sum::<f32>()
}

struct Args {
    photons: usize,
    size: u32,
    grid: u32,
    out: PathBuf,
}

fn parse_args() -> Result<Args, String> {
    let mut a = Args {
        photons: 1_000_000,
        size: 512,
        grid: 256,
        out: PathBuf::from("out/pool"),
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or(format!("{flag} needs a value"));
        match flag.as_str() {
            "--photons" => a.photons = value()?.parse().map_err(|e| format!("--photons: {e}"))?,
            "--size" => a.size = value()?.parse().map_err(|e| format!("--size: {e}"))?,
            "--grid" => a.grid = value()?.parse().map_err(|e| format!("--grid: {e}"))?,
            "--out" => a.out = PathBuf::from(value()?),
            "-h" | "--help" => {
                return Err(
                    "usage: pool [--photons N] [--size TEXELS] [--grid QUADS] [--out DIR]".into(),
                );
            }
            other => return Err(format!("unknown argument {other}; try --help")),
        }
    }
    Ok(a)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = parse_args()?;
    std::fs::create_dir_all(&args.out)?;

    let t = Instant::now();
    let mut scene = Scene::new();
    let half = Vec2::splat(5.0);
    let water = surfaces::height_field(
        args.grid,
        args.grid,
        -half,
        half,
        water_height,
        Material::refractive(1.33)?,
    )?;
    let triangles = water.elements().len();
    scene.add_object(water);
    let floor = scene.add_object(surfaces::rectangle(-half, half, 0.0, Material::receiver())?);
    scene.add_light(DirectionalLight::new(
        Vec3::new(0.08, 0.04, -1.0),
        Vec3::splat(1000.0),
    )?);
    let t_scene = t.elapsed();

    let t = Instant::now();
    let options = TraceOptions::default().photons(args.photons).seed(1);
    let (photons, stats) = trace_photons_with_stats(&scene, &options)?;
    let t_trace = t.elapsed();

    let t = Instant::now();
    let map = PhotonMap::build(photons);
    let t_build = t.elapsed();

    let t = Instant::now();
    let texture = bake_texture(
        &scene,
        floor,
        &map,
        &BakeOptions::default().resolution(args.size, args.size),
    )?;
    let t_bake = t.elapsed();

    let png = args.out.join("pool_caustics.png");
    let hdr = args.out.join("pool_caustics.hdr");
    // Expose so that the still-water level (mean) sits at mid grey, caustic lines above it.
    let mean = texture.mean().max_element();
    let exposure = if mean > 0.0 { 1.0 / mean } else { 1.0 };
    texture.save_png(&png, ToneMap::Reinhard { exposure })?;
    texture.save_hdr(&hdr)?;

    let threads = rayon::current_num_threads();
    println!(
        "caustics pool: water {} triangles, floor 10 m x 10 m, light 1000 W/m^2",
        triangles
    );
    println!("photons emitted  {:>10}", stats.emitted);
    println!(
        "photons stored   {:>10}   ({:.1} W of {:.1} W emitted)",
        stats.stored, stats.stored_power.x, stats.emitted_power.x
    );
    println!(
        "texture          {:>10}   ({} x {}, k = 16)",
        args.size * args.size,
        args.size,
        args.size
    );
    println!("mean radiance    {:>10.2}   W/(m^2 sr) on the floor", mean);
    println!("stage            time (ms, {threads} threads)");
    for (name, d) in [
        ("scene", t_scene),
        ("trace", t_trace),
        ("photon map", t_build),
        ("bake", t_bake),
    ] {
        println!("  {name:<14} {:>9.1}", d.as_secs_f64() * 1e3);
    }
    println!(
        "  {:<14} {:>9.1}",
        "trace+map+bake",
        (t_trace + t_build + t_bake).as_secs_f64() * 1e3
    );
    println!("wrote {}", png.display());
    println!("wrote {}", hdr.display());
    Ok(())
}
