//! Glass on a table before a wall, read from a scene file as a renderer's assets are: the
//! example writes a small Y-up OBJ with its MTL (a glass ball and a glass block resting on a
//! table top, a plaster wall behind, each with lightmap UVs), loads it into the crate's Z-up
//! world with [`load::load_obj`], lights it with a spot lamp above and a low sun through a
//! window, traces the photons once, bakes the table top's and the wall's lightmaps from the one
//! photon map ([`bake_textures`]) and shows them applied by a small z-buffer renderer.
//!
//! It follows the loaders' convention, an engine's: the receivers load white (the file's `Kd`
//! is not baked in), so each lightmap texel is the light alone, `E / pi`, and the renderer
//! multiplies it, once, by the surface's own albedo (here the `Kd` it wrote, as an engine's
//! albedo texture would be).
//!
//! ```text
//! cargo run --release --features obj --example table
//! cargo run --release --features obj --example table -- --photons 100000 --size 96 --out /tmp/table
//! ```

use caustics_examples::{self as common, raster};

use std::f32::consts::{PI, TAU};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use caustics::bake::{BakeOptions, ToneMap, bake_textures};
use caustics::photon_map::PhotonMap;
use caustics::scene::load::{self, LoadOptions};
use caustics::scene::{DirectionalLight, Scene, SpotLight, UpAxis};
use caustics::trace::{Normals, TraceOptions, trace_photons};
use glam::{Vec2, Vec3};
use raster::{Camera, Target, Vertex};

/// The albedos of the table top and the wall: written into the MTL file as their `Kd`, and
/// applied by the renderer, as an engine applies its albedo textures.
const WOOD: Vec3 = Vec3::new(0.62, 0.45, 0.3);
const PLASTER: Vec3 = Vec3::new(0.85, 0.83, 0.8);

const USAGE: &str = "usage: table [--photons N] [--size TEXELS] [--out DIR]";

/// The scene as an OBJ file writes it: Y up, metres, counter-clockwise faces seen from outside.
struct ObjWriter {
    text: String,
    vertices: usize,
    uvs: usize,
}

impl ObjWriter {
    fn object(&mut self, name: &str, material: &str) {
        let _ = writeln!(self.text, "o {name}\nusemtl {material}");
    }

    /// A quad of corners `p` (counter-clockwise from its front) with texture coordinates `uv`.
    fn quad(&mut self, p: [Vec3; 4], uv: [Vec2; 4]) {
        for (p, uv) in p.iter().zip(uv) {
            let _ = writeln!(self.text, "v {} {} {}\nvt {} {}", p.x, p.y, p.z, uv.x, uv.y);
        }
        let (v, t) = (self.vertices, self.uvs);
        let _ = writeln!(
            self.text,
            "f {}/{} {}/{} {}/{} {}/{}",
            v + 1,
            t + 1,
            v + 2,
            t + 2,
            v + 3,
            t + 3,
            v + 4,
            t + 4
        );
        self.vertices += 4;
        self.uvs += 4;
    }

    /// A closed mesh of `positions` and triangles, without texture coordinates.
    fn mesh(&mut self, positions: &[Vec3], triangles: &[[usize; 3]]) {
        for p in positions {
            let _ = writeln!(self.text, "v {} {} {}", p.x, p.y, p.z);
        }
        for t in triangles {
            let v = self.vertices;
            let _ = writeln!(
                self.text,
                "f {} {} {}",
                v + t[0] + 1,
                v + t[1] + 1,
                v + t[2] + 1
            );
        }
        self.vertices += positions.len();
    }
}

/// A sphere of `radius` about `centre`, `segments` around and `rings` from pole to pole, its
/// triangles wound outward.
fn sphere(
    centre: Vec3,
    radius: f32,
    segments: usize,
    rings: usize,
) -> (Vec<Vec3>, Vec<[usize; 3]>) {
    let mut positions = vec![centre + Vec3::Y * radius];
    for j in 1..rings {
        let theta = PI * j as f32 / rings as f32;
        for i in 0..segments {
            let phi = TAU * i as f32 / segments as f32;
            positions.push(
                centre
                    + radius
                        * Vec3::new(
                            theta.sin() * phi.cos(),
                            theta.cos(),
                            theta.sin() * phi.sin(),
                        ),
            );
        }
    }
    positions.push(centre - Vec3::Y * radius);
    let bottom = positions.len() - 1;
    let at = |j: usize, i: usize| 1 + (j - 1) * segments + i % segments;
    let mut triangles = Vec::new();
    for i in 0..segments {
        triangles.push([0, at(1, i), at(1, i + 1)]);
        triangles.push([bottom, at(rings - 1, i + 1), at(rings - 1, i)]);
        for j in 1..rings - 1 {
            triangles.push([at(j, i), at(j + 1, i), at(j + 1, i + 1)]);
            triangles.push([at(j, i), at(j + 1, i + 1), at(j, i + 1)]);
        }
    }
    // Wound outward: each triangle's normal away from the centre.
    for t in &mut triangles {
        let [a, b, c] = t.map(|k| positions[k]);
        if (b - a).cross(c - a).dot(a + b + c - 3.0 * centre) < 0.0 {
            t.swap(1, 2);
        }
    }
    (positions, triangles)
}

/// A box of half-extents `half` about `centre`, turned by `angle` about the vertical.
fn block(centre: Vec3, half: Vec3, angle: f32) -> (Vec<Vec3>, Vec<[usize; 3]>) {
    let turn = glam::Quat::from_rotation_y(angle);
    let corner = |i: usize| {
        let s = Vec3::new(
            if i & 1 == 0 { -1.0 } else { 1.0 },
            if i & 2 == 0 { -1.0 } else { 1.0 },
            if i & 4 == 0 { -1.0 } else { 1.0 },
        );
        centre + turn * (s * half)
    };
    let positions: Vec<Vec3> = (0..8).map(corner).collect();
    let faces = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    let mut triangles = Vec::new();
    for f in faces {
        for t in [[f[0], f[1], f[2]], [f[0], f[2], f[3]]] {
            let [a, b, c] = t.map(|k| positions[k]);
            let outward = (b - a).cross(c - a).dot(a + b + c - 3.0 * centre) >= 0.0;
            triangles.push(if outward { t } else { [t[0], t[2], t[1]] });
        }
    }
    (positions, triangles)
}

/// Writes the scene's OBJ and MTL into `dir`, returning the OBJ's path.
fn write_scene(dir: &Path) -> std::io::Result<PathBuf> {
    let top = 0.75;
    let mut obj = ObjWriter {
        text: "mtllib table.mtl\n".into(),
        vertices: 0,
        uvs: 0,
    };
    let uv = [Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y];
    obj.object("TableTop", "Wood");
    obj.quad(
        [
            Vec3::new(-0.8, top, 0.5),
            Vec3::new(0.8, top, 0.5),
            Vec3::new(0.8, top, -0.5),
            Vec3::new(-0.8, top, -0.5),
        ],
        uv,
    );
    obj.object("Wall", "Plaster");
    obj.quad(
        [
            Vec3::new(-1.2, 0.0, -0.7),
            Vec3::new(1.2, 0.0, -0.7),
            Vec3::new(1.2, 1.8, -0.7),
            Vec3::new(-1.2, 1.8, -0.7),
        ],
        uv,
    );
    obj.object("GlassBall", "Glass");
    let (p, t) = sphere(Vec3::new(-0.15, top + 0.161, 0.05), 0.16, 48, 24);
    obj.mesh(&p, &t);
    obj.object("GlassBlock", "Glass");
    let (p, t) = block(
        Vec3::new(0.35, top + 0.101, -0.1),
        Vec3::new(0.12, 0.1, 0.08),
        0.5,
    );
    obj.mesh(&p, &t);
    let mtl = format!(
        "newmtl Wood\nKd {} {} {}\n\nnewmtl Plaster\nKd {} {} {}\n\n\
         newmtl Glass\nillum 7\nNi 1.5\nTf 0.96 0.98 0.97\nKd 0 0 0\n",
        WOOD.x, WOOD.y, WOOD.z, PLASTER.x, PLASTER.y, PLASTER.z
    );
    std::fs::write(dir.join("table.mtl"), mtl)?;
    let path = dir.join("table.obj");
    std::fs::write(&path, obj.text)?;
    Ok(path)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (mut photons, mut size, mut out) = (2_000_000usize, 512u32, PathBuf::from("out/table"));
    for (name, value) in common::flags(USAGE)? {
        match name.as_str() {
            "photons" => photons = common::parse(&name, &value)?,
            "size" => size = common::parse(&name, &value)?,
            "out" => out = PathBuf::from(value),
            _ => return Err(format!("unknown flag --{name}\n{USAGE}").into()),
        }
    }
    std::fs::create_dir_all(&out)?;

    let t = Instant::now();
    let path = write_scene(&out)?;
    // Into the crate's Z-up world; the receivers take their UVs as lightmaps and load white
    // (the default), so that their lightmaps hold the light without the albedo.
    let meshes = load::load_obj(&path, &LoadOptions::default().up_axis(UpAxis::Z))?;
    let mut drawn = Vec::new();
    for mesh in &meshes {
        drawn.push((mesh.name.clone(), mesh.object.clone(), mesh.uvs.clone()));
    }
    let mut scene = Scene::new();
    let ids = load::add_to_scene(&mut scene, meshes);
    let id = |name: &str| {
        ids.iter()
            .find(|(n, _)| n == name)
            .map(|(_, id)| *id)
            .ok_or(format!("no {name} in the file"))
    };
    let (table, wall) = (id("TableTop")?, id("Wall")?);
    // A lamp above the table, aimed at the ball, and a low sun from a window behind the camera.
    let ball = Vec3::new(-0.15, -0.05, 0.911);
    let lamp = Vec3::new(-0.45, -0.55, 1.9);
    scene.add_light(SpotLight::new(
        lamp,
        ball - lamp,
        Vec3::new(60.0, 55.0, 45.0),
        0.25,
        0.4,
    )?);
    scene.add_light(DirectionalLight::new(
        Vec3::new(0.3, 0.9, -0.32),
        Vec3::new(500.0, 480.0, 440.0),
    )?);
    let t_load = t.elapsed();

    let t = Instant::now();
    // The glass's vertex normals interpolated: the smooth ball the facets stand for.
    let options = TraceOptions::default()
        .photons(photons)
        .seed(3)
        .normals(Normals::Interpolated);
    let traced = trace_photons(&scene, &options)?;
    let stored = traced.photons.len();
    let map = PhotonMap::build(traced.photons)?;
    let t_trace = t.elapsed();

    let t = Instant::now();
    let options = BakeOptions::default().neighbours(48);
    let textures = bake_textures(
        &scene,
        &map,
        &[
            (table, options.resolution(size, size * 5 / 8)),
            (wall, options.resolution(size, size * 3 / 4)),
        ],
    )?;
    let t_bake = t.elapsed();

    // The lightmaps (white receivers': the light alone) lit onto their surfaces' albedo, once,
    // with an ambient of the room's other light.
    let ambient = Vec3::splat(3.0);
    let mut lit = Vec::new();
    for (texture, id) in textures.iter().zip([table, wall]) {
        let albedo = if id == table { WOOD } else { PLASTER };
        let base = image::Rgb32FImage::from_pixel(
            texture.width(),
            texture.height(),
            image::Rgb(albedo.to_array()),
        );
        lit.push(texture.light_base(&base, ambient)?);
        let name = if id == table {
            "table_lightmap.png"
        } else {
            "wall_lightmap.png"
        };
        let mean = texture.mean().max_element().max(1e-6);
        texture.save_png(
            out.join(name),
            ToneMap::Reinhard {
                exposure: 0.5 / mean,
            },
        )?;
    }

    let t = Instant::now();
    let (w, h) = (size * 2, size * 3 / 2);
    let eye = Vec3::new(0.35, -2.3, 1.75);
    let camera = Camera::look_at(eye, Vec3::new(0.0, 0.15, 0.85), 38.0, w as f32 / h as f32);
    let mut target = Target::new(w, h, Vec3::splat(6.0));
    let glass: Vec<&(String, caustics::scene::Object, Option<Vec<Vec2>>)> = drawn
        .iter()
        .filter(|(n, _, _)| n.starts_with("Glass"))
        .collect();
    for (name, object, uvs) in &drawn {
        let texture = match name.as_str() {
            "TableTop" => &lit[0],
            "Wall" => &lit[1],
            _ => continue,
        };
        let uvs = uvs.as_ref().ok_or("a receiver without UVs")?;
        let vertices: Vec<Vertex> = object
            .positions()
            .iter()
            .zip(uvs)
            .map(|(&position, &uv)| Vertex {
                position,
                uv,
                colour: Vec3::ONE,
            })
            .collect();
        let triangles = fan(object);
        target.draw(
            &camera,
            &vertices,
            &triangles,
            &raster::Material {
                texture: Some(texture),
                alpha: 1.0,
            },
        );
    }
    for (_, object, _) in glass {
        let vertices: Vec<Vertex> = object
            .positions()
            .iter()
            .map(|&position| Vertex {
                position,
                uv: Vec2::ZERO,
                colour: Vec3::new(60.0, 70.0, 75.0),
            })
            .collect();
        target.draw(
            &camera,
            &vertices,
            &fan(object),
            &raster::Material {
                texture: None,
                alpha: 0.25,
            },
        );
    }
    let render = out.join("table.png");
    let mean = textures[0].mean().max_element().max(1e-6);
    caustics::bake::CausticTexture::from_image(target.image(), table).save_png(
        &render,
        ToneMap::Reinhard {
            exposure: 0.5 / mean,
        },
    )?;
    let t_render = t.elapsed();

    println!(
        "caustics table: {} meshes read from {}, a spot lamp and a low sun",
        ids.len(),
        path.display()
    );
    println!("photons emitted  {:>10}", common::thousands(photons));
    println!(
        "photons stored   {:>10}   on the table top and the wall",
        common::thousands(stored)
    );
    println!("stage            time (ms)");
    for (name, d) in [
        ("write + load", t_load),
        ("trace + map", t_trace),
        ("bake (two)", t_bake),
        ("render", t_render),
    ] {
        println!("  {name:<14} {:>9.1}", d.as_secs_f64() * 1e3);
    }
    for p in ["table_lightmap.png", "wall_lightmap.png", "table.png"] {
        println!("wrote {}", out.join(p).display());
    }
    Ok(())
}

/// An object's elements as triangles (each a fan of its corners).
fn fan(object: &caustics::scene::Object) -> Vec<[u32; 3]> {
    (0..object.elements().len())
        .flat_map(|e| {
            let v = object.element_vertices(e);
            (1..v.len() - 1).map(move |k| [v[0], v[k], v[k + 1]])
        })
        .collect()
}
