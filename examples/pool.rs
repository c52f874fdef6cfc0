//! The main job: caustics on the floor of a pool under Fournier-Reeves waves.
//!
//! A Fournier-Reeves water surface (three Gerstner wave trains in 2 m of water, 256 x 256 quads
//! split into 131,072 triangles, index 1.33, smooth interpolated normals) lies over a sandy
//! 10 m x 10 m floor, lit by a directional light of 1000 W/m^2 (about the sun's). The light is
//! traced through the water onto the floor as beams, one from each water triangle (cut where the
//! warp of the smooth surface bends it), stored in the photon map, and baked into a 512 x 512
//! caustic texture with no noise: written as an 8-bit PNG, as a linear Radiance HDR file, and
//! lit onto the sand (the paper's textured sea floor). `--estimator knn` runs the paper's method
//! instead: one million photons and their 16 nearest at each texel.
//!
//! ```text
//! cargo run --release --example pool                  # the full job, beams
//! cargo run --release --example pool -- --estimator knn   # the paper's photons and k-NN
//! cargo run --release --example pool -- --photons 50000 --size 64 --grid 32 --out /tmp/pool
//! ```

use caustics_examples as common;

use std::path::PathBuf;
use std::time::Instant;

use std::sync::Arc;

use caustics::bake::{BakeOptions, Baker, CausticTexture, ToneMap};
use caustics::photon_map::PhotonMap;
use caustics::progress::Progress;
use caustics::scene::Material;
use caustics::trace::{
    BeamOptions, BeamTrace, Normals, PhotonTrace, TraceOptions, trace_beams_with_progress,
    trace_photons_with_progress,
};
use glam::Vec3;

const USAGE: &str = "usage: pool [--estimator beams|knn] [--cells N] [--photons N] [--size TEXELS] [--grid QUADS] [--normals smooth|flat] [--out DIR]
  --estimator beams  beams from the water's elements, baked exactly (the default)
  --estimator knn    the paper's photons and their k = 16 nearest at each texel
  --cells N          cells of the light's grid, the largest a beam is (beams; default 10,000)
  --photons N        photons (knn; default 1,000,000)
  --normals flat     the water's flat facets (default smooth: its interpolated normals)";

/// What was traced: beams, or the paper's photons.
enum Traced {
    Beams(BeamTrace),
    Photons(PhotonTrace),
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (mut photons, mut cells, mut size, mut grid, mut out) =
        (1_000_000, 10_000, 512u32, 256u32, PathBuf::from("out/pool"));
    let (mut beams, mut normals) = (true, Normals::Interpolated);
    for (name, value) in common::flags(USAGE)? {
        match name.as_str() {
            "estimator" => match value.as_str() {
                "beams" => beams = true,
                "knn" => beams = false,
                _ => return Err(format!("--estimator beams or knn, not {value}\n{USAGE}").into()),
            },
            "normals" => match value.as_str() {
                "smooth" => normals = Normals::Interpolated,
                "flat" => normals = Normals::Flat,
                _ => return Err(format!("--normals smooth or flat, not {value}\n{USAGE}").into()),
            },
            "photons" => photons = common::parse(&name, &value)?,
            "cells" => cells = common::parse(&name, &value)?,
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
        .normals(normals);
    let progress = Arc::new(Progress::new());
    let bar = common::progress_bar("tracing", Arc::clone(&progress));
    // Beams land as beams, photons as photons: the same photon map holds either.
    let traced = if beams {
        let beams = BeamOptions::default().cells(cells);
        trace_beams_with_progress(&pool.scene, &options, &beams, &progress).map(Traced::Beams)
    } else {
        trace_photons_with_progress(&pool.scene, &options, &progress).map(Traced::Photons)
    };
    bar.finish();
    let traced = traced?;
    let t_trace = t.elapsed();
    let (emitted_power, stored_power, stored, rays) = match &traced {
        Traced::Beams(b) => (
            b.stats.emitted_power,
            b.stats.stored_power,
            b.beams.len() + b.photons.len(),
            b.rays,
        ),
        Traced::Photons(p) => (
            p.stats.emitted_power,
            p.stats.stored_power,
            p.photons.len(),
            p.stats.emitted,
        ),
    };

    let t = Instant::now();
    let map = match traced {
        Traced::Beams(b) => PhotonMap::build_beams(b)?,
        Traced::Photons(p) => PhotonMap::build(p.photons)?,
    };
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
    let what = if beams { "beams " } else { "photons" };
    println!(
        "estimator        {:>10}",
        if beams { "beams" } else { "k-NN, k = 16" }
    );
    println!(
        "{what} stored   {stored:>10}   ({:.1} W of {:.1} W emitted)",
        stored_power.x, emitted_power.x
    );
    println!("rays traced      {rays:>10}");
    println!("texture          {:>10}   ({size} x {size})", size * size);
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
