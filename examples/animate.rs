//! Moving caustics: the pool's Fournier-Reeves water baked at successive times, written as an
//! animated GIF of the floor, with each frame's time per stage.
//!
//! Caustics must be re-baked whenever the water moves (the paper's "latency in the rendering").
//! Each frame traces the light as beams from the water's triangles and bakes them exactly, so
//! the frames carry no noise to flicker from one to the next. What does not change between frames is kept: the floor, its texel-to-surface mapping and the
//! output buffer live in one `Baker`; only the water is rebuilt, re-traced and re-gathered. The
//! example prints what that reuse saves per frame, and checks that it changes no bit.
//!
//! ```text
//! cargo run --release --example animate
//! cargo run --release --example animate -- --frames 4 --cells 2000 --size 64 --grid 32 --out /tmp/anim
//! ```

use caustics_examples as common;

use std::fs::File;
use std::path::PathBuf;
use std::time::{Duration, Instant};

use caustics::bake::{BakeOptions, Baker, CausticTexture, ToneMap, bake_texture};
use caustics::photon_map::PhotonMap;
use caustics::scene::Material;
use caustics::trace::{BeamOptions, Normals, TraceOptions, trace_beams};
use glam::Vec2;
use image::codecs::gif::{GifEncoder, Repeat};
use image::{Delay, Frame, RgbaImage};

const USAGE: &str =
    "usage: animate [--frames N] [--fps F] [--cells N] [--size TEXELS] [--grid QUADS] [--out DIR]
  --cells N   cells of the light's grid, which bound a beam's size (default 10,000)";

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (mut frames, mut fps, mut photons, mut size, mut grid) =
        (24u32, 12.0f32, 10_000usize, 256u32, 128u32);
    let mut out = PathBuf::from("out/animate");
    for (name, value) in common::flags(USAGE)? {
        match name.as_str() {
            "frames" => frames = common::parse(&name, &value)?,
            "fps" => fps = common::parse(&name, &value)?,
            "cells" => photons = common::parse(&name, &value)?,
            "size" => size = common::parse(&name, &value)?,
            "grid" => grid = common::parse(&name, &value)?,
            "out" => out = PathBuf::from(value),
            _ => return Err(format!("unknown flag --{name}\n{USAGE}").into()),
        }
    }
    if frames == 0 || fps.is_nan() || fps <= 0.0 {
        return Err(format!("--frames and --fps must be positive\n{USAGE}").into());
    }
    std::fs::create_dir_all(&out)?;
    let water = common::regular_water();
    let options = TraceOptions::default()
        .seed(1)
        .normals(Normals::Interpolated);
    let beam_options = BeamOptions::default().cells(photons);
    let bake_options = BakeOptions::default().resolution(size, size);

    // What every frame shares: the scene with the floor, and the baker holding the floor's
    // texel-to-surface mapping and the output buffer.
    let t = Instant::now();
    let mut pool = common::pool(&water, grid, 0.0, 4)?;
    let t_setup_scene = t.elapsed();
    let t = Instant::now();
    let baker = Baker::new(&pool.scene, pool.floor, &bake_options)?;
    let t_mapping = t.elapsed();
    let mut texture = CausticTexture::black(pool.floor, size, size);

    println!(
        "caustics animate: {frames} frames at {fps} fps, beams from the water's elements (cells of at most 1/{photons} of it), {size} x {size} texels, water {} triangles",
        pool.triangles
    );
    println!(
        "setup: scene {:.1} ms, floor mapping (kept by the Baker) {:.1} ms",
        ms(t_setup_scene),
        ms(t_mapping)
    );
    println!("frame      t (s)   water   trace    map    bake   total (ms)   frames/s");
    let mut gif_frames = Vec::with_capacity(frames as usize);
    let mut exposure = None;
    let mut totals = [Duration::ZERO; 4];
    for f in 0..frames {
        let time = f as f32 / fps;
        let t0 = Instant::now();
        let half = Vec2::splat(common::HALF);
        let surface = water.mesh(grid, grid, -half, half, time, Material::refractive(1.33)?)?;
        pool.scene.replace_object(pool.water, surface)?;
        let t1 = Instant::now();
        let beams = trace_beams(&pool.scene, &options, &beam_options)?;
        let t2 = Instant::now();
        let map = PhotonMap::build_beams(beams)?;
        let t3 = Instant::now();
        baker.bake_into(&map, &mut texture)?;
        let t4 = Instant::now();
        let stages = [t1 - t0, t2 - t1, t3 - t2, t4 - t3];
        for (total, s) in totals.iter_mut().zip(stages) {
            *total += s;
        }
        println!(
            "{f:>5} {time:>10.3} {:>7.1} {:>7.1} {:>6.1} {:>7.1} {:>8.1} {:>15.1}",
            ms(stages[0]),
            ms(stages[1]),
            ms(stages[2]),
            ms(stages[3]),
            ms(t4 - t0),
            1.0 / (t4 - t0).as_secs_f64()
        );
        // One exposure for the whole animation, from the first frame.
        let e = *exposure.get_or_insert_with(|| {
            let mean = texture.mean().max_element();
            if mean > 0.0 { 1.0 / mean } else { 1.0 }
        });
        let rgb = texture.to_rgb8(ToneMap::Reinhard { exposure: e });
        let rgba = RgbaImage::from_fn(size, size, |x, y| {
            let p = rgb.get_pixel(x, y).0;
            image::Rgba([p[0], p[1], p[2], 255])
        });
        gif_frames.push(Frame::from_parts(
            rgba,
            0,
            0,
            Delay::from_numer_denom_ms(1_000_000, (fps * 1000.0).round().max(1.0) as u32),
        ));

        if f + 1 == frames {
            // The reuse changes no bit: a fresh bake of the last frame is identical.
            let fresh = bake_texture(&pool.scene, pool.floor, &map, &bake_options)?;
            assert_eq!(fresh.image().as_raw(), texture.image().as_raw());
        }
    }
    // What the reuse saves per frame: building the baker (the floor's texel-to-surface mapping and
    // its buffers), timed as the best of five so the figure is not timing noise.
    let mut t_new = Duration::MAX;
    for _ in 0..5 {
        let t = Instant::now();
        let b = Baker::new(&pool.scene, pool.floor, &bake_options)?;
        t_new = t_new.min(t.elapsed());
        drop(b);
    }
    let mean_bake = ms(totals[3]) / f64::from(frames);
    println!(
        "reuse saves per frame: the floor's mapping and buffers, {:.2} ms ({:.1}% of the mean bake of {:.1} ms); the gather dominates",
        ms(t_new),
        100.0 * ms(t_new) / mean_bake,
        mean_bake
    );
    let n = f64::from(frames);
    println!(
        "mean per frame: water {:.1}, trace {:.1}, map {:.1}, bake {:.1} ms: {:.1} frames/s",
        ms(totals[0]) / n,
        ms(totals[1]) / n,
        ms(totals[2]) / n,
        ms(totals[3]) / n,
        n / totals.iter().map(Duration::as_secs_f64).sum::<f64>()
    );
    let path = out.join("caustics.gif");
    let mut encoder = GifEncoder::new_with_speed(File::create(&path)?, 10);
    encoder.set_repeat(Repeat::Infinite)?;
    encoder.encode_frames(gif_frames)?;
    println!("wrote {}", path.display());
    Ok(())
}
