//! The main job: caustics on the floor of a pool under Fournier-Reeves waves.
//!
//! A Fournier-Reeves water surface (three Gerstner wave trains in 2 m of water, 256 x 256 quads
//! split into 131,072 triangles, index 1.33, smooth interpolated normals) lies over a sandy
//! 10 m x 10 m floor, lit by a directional light of 1000 W/m^2 (about the sun's). One million
//! photons are traced through the water onto the floor, stored in the photon map, and baked into a
//! 512 x 512 caustic texture, written as an 8-bit PNG, as a linear Radiance HDR file, and lit onto
//! the sand (the paper's textured sea floor).
//!
//! ```text
//! cargo run --release --example pool                  # the full job
//! cargo run --release --example pool -- --photons 50000 --size 64 --grid 32 --out /tmp/pool
//! ```

#[path = "common/mod.rs"]
mod common;

use std::path::PathBuf;
use std::time::Instant;

use std::sync::Arc;

use caustics::bake::{BakeOptions, Baker, CausticTexture, ToneMap};
use caustics::photon_map::PhotonMap;
use caustics::progress::Progress;
use caustics::scene::Material;
use caustics::trace::{Normals, TraceOptions, trace_photons};
use glam::Vec3;

const USAGE: &str = "usage: pool [--photons N] [--size TEXELS] [--grid QUADS] [--out DIR]";

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (mut photons, mut size, mut grid, mut out) =
        (1_000_000usize, 512u32, 256u32, PathBuf::from("out/pool"));
    for (name, value) in common::flags(USAGE)? {
        match name.as_str() {
            "photons" => photons = common::parse(&name, &value)?,
            "size" => size = common::parse(&name, &value)?,
            "grid" => grid = common::parse(&name, &value)?,
            "out" => out = PathBuf::from(value),
            _ => return Err(format!("unknown flag --{name}\n{USAGE}").into()),
        }
    }
    std::fs::create_dir_all(&out)?;

    let t = Instant::now();
    let pool = common::pool(&common::regular_water(), grid, 0.0, size)?;
    let t_scene = t.elapsed();

    let t = Instant::now();
    let options = TraceOptions::default()
        .photons(photons)
        .seed(1)
        .normals(Normals::Interpolated);
    let progress = Arc::new(Progress::new());
    let bar = common::progress_bar("tracing", Arc::clone(&progress));
    let traced = trace_photons(&pool.scene, &options.progress(&progress));
    bar.finish();
    let (stored, stats) = traced?.into_parts();
    let t_trace = t.elapsed();

    let t = Instant::now();
    let map = PhotonMap::build(stored)?;
    let t_build = t.elapsed();

    let t = Instant::now();
    let baker = Baker::new(
        &pool.scene,
        pool.floor,
        &BakeOptions::default().resolution(size, size),
    )?;
    let mut texture = CausticTexture::black(pool.floor, size, size);
    let bar = common::progress_bar("baking", Arc::clone(&progress));
    let baked = baker.bake_with_progress(&map, &mut texture, &progress);
    bar.finish();
    baked?;
    let t_bake = t.elapsed();

    // Expose so that the still-water level (mean) sits at mid grey, caustic lines above it.
    let mean = texture.mean().max_element();
    let exposure = if mean > 0.0 { 1.0 / mean } else { 1.0 };
    let png = out.join("pool_caustics.png");
    let hdr = out.join("pool_caustics.hdr");
    let lit = out.join("pool_floor.png");
    texture.save_png(&png, ToneMap::Reinhard { exposure })?;
    texture.save_hdr(&hdr)?;
    // The sand lit by the caustic and a sky ambient of a tenth of the mean caustic light.
    if let Material::Receiver(floor) = pool.scene.object(pool.floor)?.material()
        && let Some(sand) = floor.base_texture()
    {
        let floor_lit = texture.light_base(sand, Vec3::splat(0.1 * mean))?;
        caustics::bake::CausticTexture::from_image(floor_lit, pool.floor).save_png(
            &lit,
            ToneMap::Reinhard {
                exposure: 1.5 * exposure,
            },
        )?;
    }

    let threads = rayon::current_num_threads();
    println!(
        "caustics pool: Fournier-Reeves water, {} triangles, over a 10 m x 10 m floor, light 1000 W/m^2",
        pool.triangles
    );
    println!("photons emitted  {:>10}", stats.emitted);
    println!(
        "photons stored   {:>10}   ({:.1} W of {:.1} W emitted)",
        stats.stored, stats.stored_power.x, stats.emitted_power.x
    );
    println!(
        "texture          {:>10}   ({size} x {size}, k = 16)",
        size * size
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
    for p in [&png, &hdr, &lit] {
        println!("wrote {}", p.display());
    }
    Ok(())
}
