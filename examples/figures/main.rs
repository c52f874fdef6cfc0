//! Regenerates the counterparts of the paper's figures, and more, into `docs/images/`, and writes
//! `docs/FIGURES.md` with each figure's caption, parameters and measured time.
//!
//! The final rendering uses a small software z-buffer renderer (`examples/common/raster.rs`): depth buffer,
//! perspective-correct texture mapping, the water drawn semi-transparent with its own refraction
//! ignored, as a rasterizer applying the baked textures would.
//!
//! ```text
//! cargo run --release --features internals --example figures                          # full size, into docs/
//! cargo run --release --features internals --example figures -- --preset small --out /tmp/fig --doc /tmp/fig/FIGURES.md
//! ```

mod lights;

use caustics_examples::{self as common, raster};

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use caustics::bake::{BakeOptions, CausticTexture, ToneMap, bake_texture};
use caustics::internals::{Bvh, Intersector, Ray, Refraction, emission_grid, refract};
use caustics::photon_map::PhotonMap;
use caustics::scene::{Material, Object, ObjectId, Scene};
use caustics::trace::{Normals, TraceOptions, trace_photons};
use glam::{Vec2, Vec3};
use raster::{Camera, Target, Vertex};

const USAGE: &str = "usage: figures [--preset full|small] [--out DIR] [--doc FILE]";

struct Preset {
    photons: usize,
    size: u32,
    grid: u32,
    render: (u32, u32),
}

struct Figure {
    file: String,
    title: &'static str,
    paper: &'static str,
    params: String,
    ms: f64,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (mut preset, mut out, mut doc) = (
        "full".to_string(),
        PathBuf::from("docs/images"),
        PathBuf::from("docs/FIGURES.md"),
    );
    for (name, value) in common::flags(USAGE)? {
        match name.as_str() {
            "preset" => preset = value,
            "out" => out = PathBuf::from(value),
            "doc" => doc = PathBuf::from(value),
            _ => return Err(format!("unknown flag --{name}\n{USAGE}").into()),
        }
    }
    let p = match preset.as_str() {
        "full" => Preset {
            photons: 1_000_000,
            size: 512,
            grid: 256,
            render: (800, 500),
        },
        "small" => Preset {
            photons: 30_000,
            size: 64,
            grid: 32,
            render: (160, 100),
        },
        other => return Err(format!("unknown preset {other}\n{USAGE}").into()),
    };
    std::fs::create_dir_all(&out)?;
    if let Some(dir) = doc.parent() {
        std::fs::create_dir_all(dir)?;
    }
    let mut figs = Vec::new();
    let trace_opts = TraceOptions::default()
        .photons(p.photons)
        .seed(1)
        .normals(Normals::Interpolated);

    // The paper's scene: regular Fournier-Reeves water over a sand floor.
    let water = common::regular_water();
    let pool = common::pool(&water, p.grid, 0.0, p.size)?;
    let t = Instant::now();
    let map = PhotonMap::build(trace_photons(&pool.scene, &trace_opts)?.photons)?;
    let t_map = ms(t);
    let t = Instant::now();
    let caustic = bake_texture(
        &pool.scene,
        pool.floor,
        &map,
        &BakeOptions::default().resolution(p.size, p.size),
    )?;
    let t_fig1 = t_map + ms(t);
    let mean = caustic.mean().max_element();
    let exposure = 1.0 / mean;
    save(&caustic, &out, "fig1_caustic_texture.png", exposure)?;
    figs.push(Figure {
        file: "fig1_caustic_texture.png".into(),
        title: "Fig 1",
        paper: "512 x 512 Caustic texture on a Fournier-Reeves surface",
        params: format!("{} x {} texels, {} photons, k = 16, water {} triangles (three Gerstner trains in 2 m of water), interpolated normals", p.size, p.size, p.photons, pool.triangles),
        ms: t_fig1,
    });

    // Fig 3: the scene before caustics: the sand floor under the mean light, and the water.
    let sand = base_texture(&pool.scene, pool.floor);
    let t = Instant::now();
    let uniform = sand_lit(&sand, Vec3::splat(1.1 * mean));
    let img = render(&pool.scene, pool.water, pool.floor, &uniform, p.render, &[])?;
    save_image(&img, &out, "fig3_scene_before_caustics.png", exposure)?;
    figs.push(Figure {
        file: "fig3_scene_before_caustics.png".into(),
        title: "Fig 3",
        paper: "Initial setup before rendering caustics",
        params: format!("{} x {} z-buffer rendering; sand albedo texture under uniform light (1.1 x the mean radiance the water lets through, standing for direct and ambient light), water drawn semi-transparent", p.render.0, p.render.1),
        ms: ms(t),
    });

    // Fig 4: a 20 x 20 grid of rays, their refracted paths, and the illumination map they make.
    let t = Instant::now();
    let few = trace_photons(
        &pool.scene,
        &TraceOptions::default()
            .photons(400)
            .jitter(false)
            .normals(Normals::Interpolated),
    )?
    .photons;
    let sparse = bake_texture(
        &pool.scene,
        pool.floor,
        &PhotonMap::build(few)?,
        &BakeOptions::default().resolution(128, 128).neighbours(8),
    )?;
    let paths = ray_paths(&pool.scene, 400);
    let lit = sparse.light_base(
        &caustics::color::resample(&sand, 128, 128),
        Vec3::splat(0.2 * mean),
    )?;
    let img = render(&pool.scene, pool.water, pool.floor, &lit, p.render, &paths)?;
    save_image(&img, &out, "fig4_illumination_map_with_rays.png", exposure)?;
    figs.push(Figure {
        file: "fig4_illumination_map_with_rays.png".into(),
        title: "Fig 4",
        paper: "A photon mapped illumination map with refracted rays",
        params: "400 rays on the paper's 20 x 20 grid (no jitter): incident rays in yellow, refracted rays in cyan; the floor shows the illumination map of those 400 photons (128 x 128 texels, k = 8)".into(),
        ms: ms(t),
    });

    // Fig 5 and 6: low and high attenuation factor, same exposure.
    for (title, file, c, paper) in [
        (
            "Fig 5",
            "fig5_low_attenuation.png",
            0.4f32,
            "A low attenuation factor",
        ),
        (
            "Fig 6",
            "fig6_high_attenuation.png",
            2.5,
            "A high attenuation factor",
        ),
    ] {
        let t = Instant::now();
        let tex = bake_texture(
            &pool.scene,
            pool.floor,
            &map,
            &BakeOptions::default()
                .resolution(p.size / 2, p.size / 2)
                .attenuation(c),
        )?;
        save(&tex, &out, file, exposure)?;
        figs.push(Figure {
            file: file.into(),
            title,
            paper,
            params: format!(
                "attenuation c = {c}, {} x {} texels, the exposure of Fig 1",
                p.size / 2,
                p.size / 2
            ),
            ms: ms(t),
        });
    }

    // Fig 7-9: texture resolution.
    for (title, file, div, paper) in [
        (
            "Fig 7",
            "fig7_resolution_128.png",
            4u32,
            "Texture at 128x128 resolution",
        ),
        ("Fig 8", "fig8_resolution_256.png", 2, "256x256 resolution"),
        ("Fig 9", "fig9_resolution_512.png", 1, "512x512 resolution"),
    ] {
        let s = p.size / div;
        let t = Instant::now();
        let tex = bake_texture(
            &pool.scene,
            pool.floor,
            &map,
            &BakeOptions::default().resolution(s, s),
        )?;
        save(&tex, &out, file, exposure)?;
        figs.push(Figure {
            file: file.into(),
            title,
            paper,
            params: format!("{s} x {s} texels from the photons of Fig 1, k = 16"),
            ms: ms(t),
        });
    }

    // Beyond the paper: irregular water.
    let sea = common::pool(&common::irregular_water(), p.grid, 0.0, p.size)?;
    let t = Instant::now();
    let sea_map = PhotonMap::build(trace_photons(&sea.scene, &trace_opts)?.photons)?;
    let sea_tex = bake_texture(
        &sea.scene,
        sea.floor,
        &sea_map,
        &BakeOptions::default().resolution(p.size, p.size),
    )?;
    save(
        &sea_tex,
        &out,
        "irregular_water.png",
        1.0 / sea_tex.mean().max_element(),
    )?;
    figs.push(Figure {
        file: "irregular_water.png".into(),
        title: "Irregular water",
        paper: "(the paper's future work: \"more irregular water surfaces\")",
        params: format!("a Phillips sea: 96 trains drawn from seed 3 for a 1.5 m/s wind, significant wave height 3 cm; {} x {} texels, {} photons", p.size, p.size, p.photons),
        ms: ms(t),
    });

    // Beyond the paper: flat versus interpolated normals on a coarse tessellation.
    let coarse = (p.grid / 4).max(8);
    let cpool = common::pool(&water, coarse, 0.0, 4)?;
    for (normals, file, name) in [
        (Normals::Flat, "normals_flat.png", "flat element normals"),
        (
            Normals::Interpolated,
            "normals_interpolated.png",
            "interpolated vertex normals",
        ),
    ] {
        let t = Instant::now();
        let m =
            PhotonMap::build(trace_photons(&cpool.scene, &trace_opts.normals(normals))?.photons)?;
        let tex = bake_texture(
            &cpool.scene,
            cpool.floor,
            &m,
            &BakeOptions::default().resolution(p.size / 2, p.size / 2),
        )?;
        save(&tex, &out, file, exposure)?;
        figs.push(Figure {
            file: file.into(),
            title: if normals == Normals::Flat { "Flat normals" } else { "Interpolated normals" },
            paper: "(beyond the paper)",
            params: format!("{name}; the water of Fig 1 tessellated coarsely, {coarse} x {coarse} quads ({} triangles); {} photons", cpool.triangles, p.photons),
            ms: ms(t),
        });
    }

    // The final rendering: the sand lit by the caustic texture, seen through the water.
    let t = Instant::now();
    let floor_lit = caustic.light_base(&sand, Vec3::splat(0.1 * mean))?;
    let img = render(
        &pool.scene,
        pool.water,
        pool.floor,
        &floor_lit,
        p.render,
        &[],
    )?;
    save_image(&img, &out, "final_rendering.png", exposure)?;
    figs.push(Figure {
        file: "final_rendering.png".into(),
        title: "Final rendering",
        paper: "(the paper's method: caustic textures applied by a z-buffer renderer)",
        params: format!("{} x {} z-buffer rendering, perspective camera; floor texture = sand albedo x (caustic of Fig 1 + ambient 0.1 x mean); water semi-transparent, its refraction ignored", p.render.0, p.render.1),
        ms: ms(t),
    });

    lights::figures(&p, &out, &mut figs)?;

    write_doc(&doc, &out, &figs, &preset)?;
    for f in &figs {
        println!(
            "{:<22} {:>9.1} ms  {}",
            f.title,
            f.ms,
            out.join(&f.file).display()
        );
    }
    println!("wrote {}", doc.display());
    Ok(())
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

fn save(tex: &CausticTexture, dir: &Path, file: &str, exposure: f32) -> caustics::Result<()> {
    tex.save_png(dir.join(file), ToneMap::Reinhard { exposure })
}

fn save_image(
    img: &image::Rgb32FImage,
    dir: &Path,
    file: &str,
    exposure: f32,
) -> caustics::Result<()> {
    let rgb = caustics::bake::tone_map(img, ToneMap::Reinhard { exposure });
    let path = dir.join(file);
    rgb.save(&path)
        .map_err(|source| caustics::Error::Image { path, source })
}

fn base_texture(scene: &Scene, floor: ObjectId) -> image::Rgb32FImage {
    match scene.object(floor).map(Object::material) {
        Ok(Material::Receiver(r)) => r
            .base_texture()
            .cloned()
            .expect("the pool's floor has sand"),
        _ => unreachable!("the floor is a receiver"),
    }
}

/// Albedo times a uniform radiance.
fn sand_lit(sand: &image::Rgb32FImage, radiance: Vec3) -> image::Rgb32FImage {
    image::Rgb32FImage::from_fn(sand.width(), sand.height(), |x, y| {
        image::Rgb((Vec3::from_array(sand.get_pixel(x, y).0) * radiance).to_array())
    })
}

/// The first two segments of `n` rays of the light's grid: to the water, then refracted to the
/// floor (the paper's Fig 4), traced with the crate's accelerator (the `internals` feature).
fn ray_paths(scene: &Scene, n: usize) -> Vec<(Vec3, Vec3, Vec3)> {
    let bvh = Bvh::build(scene);
    let Some(grid) = emission_grid(
        &scene.lights()[0],
        scene.refractive_bounds(),
        scene.bounds(),
        n,
    ) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for i in 0..grid.len() {
        let (o, d) = grid.ray(i, None);
        let Some(hit) = bvh.closest_hit(scene, &Ray::new(o, d), None) else {
            continue;
        };
        let object = &scene.objects()[hit.object.index()];
        let normal = object.interpolated_normal(hit.element as usize, hit.position);
        let Refraction::Transmitted { direction, .. } = refract(d, normal, 1.0, 1.33) else {
            continue;
        };
        let ray = Ray::with_range(hit.position, direction, 1e-4, f32::INFINITY);
        if let Some(floor) = bvh.closest_hit(scene, &ray, Some((hit.object, hit.element))) {
            out.push((hit.position - d * 2.5, hit.position, floor.position));
        }
    }
    out
}

/// Renders the pool: the floor with `floor_texture` (linear radiance), the water semi-transparent
/// over it, and optional ray paths.
fn render(
    scene: &Scene,
    water: ObjectId,
    floor: ObjectId,
    floor_texture: &image::Rgb32FImage,
    size: (u32, u32),
    paths: &[(Vec3, Vec3, Vec3)],
) -> caustics::Result<image::Rgb32FImage> {
    let sky = Vec3::new(0.55, 0.7, 0.9) * 300.0;
    let mut target = Target::new(size.0, size.1, sky);
    let cam = Camera::look_at(
        Vec3::new(-8.5, -11.0, 7.5),
        Vec3::new(0.0, 0.5, 0.3),
        42.0,
        size.0 as f32 / size.1 as f32,
    );
    // The floor: textured through its extents mapping (uv = x, y over its bounds).
    let floor_obj = scene.object(floor)?;
    let b = floor_obj.bounds();
    let corners = [
        Vec2::new(b.min.x, b.min.y),
        Vec2::new(b.max.x, b.min.y),
        Vec2::new(b.max.x, b.max.y),
        Vec2::new(b.min.x, b.max.y),
    ];
    let verts: Vec<Vertex> = corners
        .iter()
        .map(|c| Vertex {
            position: c.extend(b.min.z),
            uv: (*c - b.min.truncate()) / (b.max - b.min).truncate(),
            colour: Vec3::ONE,
        })
        .collect();
    target.draw(
        &cam,
        &verts,
        &[[0, 1, 2], [0, 2, 3]],
        &raster::Material {
            texture: Some(floor_texture),
            alpha: 1.0,
        },
    );
    // Rays under the water surface first, then the water, then the rays above it.
    for &(_, at, end) in paths {
        target.line(&cam, at, end, Vec3::new(0.2, 0.9, 1.0) * 400.0, 0.9);
    }
    let w = scene.object(water)?;
    let light = -common::LIGHT_DIRECTION.normalize();
    let verts: Vec<Vertex> = w
        .positions()
        .iter()
        .zip(w.normals())
        .map(|(p, n)| {
            let shade = 0.55 + 0.45 * n.dot(light).max(0.0).powf(8.0);
            Vertex {
                position: *p,
                uv: Vec2::ZERO,
                colour: Vec3::new(0.15, 0.4, 0.55) * 300.0 * shade,
            }
        })
        .collect();
    let tris: Vec<[u32; 3]> = (0..w.elements().len())
        .map(|e| {
            let v = w.element_vertices(e);
            [v[0], v[1], v[2]]
        })
        .collect();
    target.draw(
        &cam,
        &verts,
        &tris,
        &raster::Material {
            texture: None,
            alpha: 0.35,
        },
    );
    for &(start, at, _) in paths {
        target.line(&cam, start, at, Vec3::new(1.0, 0.9, 0.3) * 400.0, 0.9);
    }
    Ok(target.image())
}

fn write_doc(doc: &Path, images: &Path, figs: &[Figure], preset: &str) -> std::io::Result<()> {
    let rel = pathdiff(images, doc.parent().unwrap_or(Path::new(".")));
    let mut s = String::new();
    let _ = writeln!(s, "# Figures\n");
    let _ = writeln!(
        s,
        "The counterparts of the figures of *Fast Rendering of Caustics using Photon Mapping and Texture Maps*, and what goes past them, regenerated by\n\n```sh\ncargo run --release --features internals --example figures\n```\n\n(preset `{preset}`; times measured in that run with {} rayon threads; the photons of Fig 1 are traced once and reused by Figs 5-9). The paper's images are not reproduced here; each figure stands beside the paper's caption. The scene: a 10 m x 10 m sand floor under 2 m of water, index 1.33, lit by a 1000 W/m² directional light slightly off vertical; textures show reflected radiance, tone-mapped (Reinhard) at the exposure of Fig 1 (the irregular sea at its own, from its mean).\n",
        rayon::current_num_threads()
    );
    for f in figs {
        let _ = writeln!(
            s,
            "## {}\n\n*Paper:* {}\n\n![{}]({}/{})\n\n*Parameters:* {}.\n\n*Time:* {:.1} ms.\n",
            f.title, f.paper, f.title, rel, f.file, f.params, f.ms
        );
    }
    std::fs::write(doc, s)
}

/// `images` relative to `base`, for the links in the document (same folder or a subfolder).
fn pathdiff(images: &Path, base: &Path) -> String {
    match images.strip_prefix(base) {
        Ok(p) if p.as_os_str().is_empty() => ".".into(),
        Ok(p) => p.display().to_string(),
        Err(_) => images.display().to_string(),
    }
}
