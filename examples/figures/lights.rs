//! The figures of the lights and materials past the paper's: each a receiver's caustic texture,
//! seen from above, baked from beams (noise-free) where the scene allows.

use std::path::Path;
use std::time::Instant;

use caustics::bake::{BakeOptions, bake_texture};
use caustics::photon_map::PhotonMap;
use caustics::scene::{
    Conductor, DirectionalLight, Dispersion, Material, Object, ObjectId, Refractive, Scene,
    SpotLight, surfaces,
};
use caustics::trace::{BeamOptions, Normals, TraceOptions, trace_beams, trace_photons};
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
    gold_ring(p, out, figs)?;
    prism(p, out, figs)?;
    glass_of_water(p, out, figs)?;
    pool_wall(p, out, figs)
}

/// A receiving wall standing on the floor from `from` to `to`, up to `height`.
fn wall(from: Vec2, to: Vec2, height: f32) -> caustics::Result<Object> {
    Object::new(
        vec![
            from.extend(0.0),
            from.extend(height),
            to.extend(height),
            to.extend(0.0),
        ],
        vec![vec![0, 1, 2, 3]],
        Material::receiver(),
    )
}

/// A pool with walls under the sun's disc: on the far wall, the water's reflection dancing above
/// the water line and its refracted caustic below it, blurred by the sun's size with depth.
fn pool_wall(p: &Preset, out: &Path, figs: &mut Vec<Figure>) -> caustics::Result<()> {
    let t = Instant::now();
    let (half, level, height) = (2.0f32, 1.2f32, 2.4f32);
    let water = Refractive::new(1.33)?.with_absorption(Vec3::new(0.25, 0.06, 0.04))?;
    let mut scene = Scene::new();
    scene.add_object(surfaces::height_field(
        p.grid,
        p.grid,
        Vec2::splat(-half),
        Vec2::splat(half),
        |x, y| {
            level
                + 0.03 * (4.1 * x + 1.3 * y).sin()
                + 0.02 * (2.9 * y - 3.3 * x + 0.7).sin()
                + 0.012 * (7.3 * x - 5.1 * y + 2.0).sin()
        },
        Material::Refractive(water),
    )?);
    scene.add_object(surfaces::rectangle(
        Vec2::splat(-half),
        Vec2::splat(half),
        0.0,
        Material::receiver(),
    )?);
    let corner = |x: f32, y: f32| Vec2::new(x, y) * half;
    let far = scene.add_object(wall(corner(1.0, -1.0), corner(1.0, 1.0), height)?);
    for (from, to) in [
        ((-1.0, -1.0), (-1.0, 1.0)),
        ((1.0, 1.0), (-1.0, 1.0)),
        ((-1.0, -1.0), (1.0, -1.0)),
    ] {
        scene.add_object(wall(corner(from.0, from.1), corner(to.0, to.1), height)?);
    }
    let elevation = 55f32.to_radians();
    let sun = DirectionalLight::new(
        Vec3::new(elevation.cos(), 0.15, -elevation.sin()),
        Vec3::splat(1000.0),
    )?
    .with_angular_diameter(DirectionalLight::SUN_ANGULAR_DIAMETER)?
    .with_disc_directions(32)?;
    scene.add_light(sun);
    let options = TraceOptions::default()
        .photons(p.photons)
        .normals(Normals::Interpolated);
    let map = PhotonMap::build(trace_photons(&scene, &options)?.photons)?;
    let tex = bake_texture(
        &scene,
        far,
        &map,
        &BakeOptions::default().resolution(p.size, p.size / 2),
    )?;
    let file = "pool_wall.png";
    save(&tex, out, file, 0.3 / tex.mean().max_element())?;
    figs.push(Figure {
        file: file.into(),
        title: "A pool's wall",
        paper: "(beyond the paper: reflected and refracted caustics, the sun's disc, absorbing water)",
        params: format!(
            "the far wall (4 m x 2.4 m) of a 4 m x 4 m pool with water 1.2 m deep ({} x {} quads of small waves, interpolated normals, absorption (0.25, 0.06, 0.04) per m), the sun 55 degrees high as a disc of 0.53 degrees (32 directions), one Fresnel reflection followed: above the water line the light the surface reflects, below it the refracted caustic; {} photons, {} x {} texels, k-NN",
            p.grid,
            p.grid,
            p.photons,
            p.size,
            p.size / 2
        ),
        ms: ms(t),
    });
    Ok(())
}

/// A mesh being built: positions, their normals, polygons.
#[derive(Default)]
struct Mesh {
    positions: Vec<Vec3>,
    normals: Vec<Vec3>,
    faces: Vec<Vec<u32>>,
}

impl Mesh {
    fn vertex(&mut self, p: Vec3, n: Vec3) -> u32 {
        self.positions.push(p);
        self.normals.push(n);
        (self.positions.len() - 1) as u32
    }

    /// A cylinder's wall of radius `r` from `z0` to `z1`, facing out (`out`) or in, with the
    /// smooth cylinder's normals.
    fn wall(&mut self, segments: u32, r: f32, z0: f32, z1: f32, out: bool) {
        let start = self.positions.len() as u32;
        for k in 0..segments {
            let a = k as f32 / segments as f32 * std::f32::consts::TAU;
            let radial = Vec3::new(a.cos(), a.sin(), 0.0);
            let n = if out { radial } else { -radial };
            self.vertex(radial * r + Vec3::Z * z0, n);
            self.vertex(radial * r + Vec3::Z * z1, n);
        }
        for k in 0..segments {
            let (a, b) = (start + 2 * k, start + 2 * ((k + 1) % segments));
            self.faces.push(if out {
                vec![a, b, b + 1, a + 1]
            } else {
                vec![a, a + 1, b + 1, b]
            });
        }
    }

    /// A flat ring between radii `r0 < r1` (a disc for `r0 = 0`) at height `z`, facing up or
    /// down.
    fn ring(&mut self, segments: u32, r0: f32, r1: f32, z: f32, up: bool) {
        let n = if up { Vec3::Z } else { Vec3::NEG_Z };
        let at = |r: f32, k: u32| {
            let a = k as f32 / segments as f32 * std::f32::consts::TAU;
            Vec3::new(r * a.cos(), r * a.sin(), z)
        };
        if r0 == 0.0 {
            let mut face: Vec<u32> = (0..segments).map(|k| self.vertex(at(r1, k), n)).collect();
            if !up {
                face.reverse();
            }
            self.faces.push(face);
            return;
        }
        let start = self.positions.len() as u32;
        for k in 0..segments {
            self.vertex(at(r0, k), n);
            self.vertex(at(r1, k), n);
        }
        for k in 0..segments {
            let (a, b) = (start + 2 * k, start + 2 * ((k + 1) % segments));
            self.faces.push(if up {
                vec![a, a + 1, b + 1, b]
            } else {
                vec![a, b, b + 1, a + 1]
            });
        }
    }

    fn object(self, material: Material) -> caustics::Result<Object> {
        Object::new(self.positions, self.faces, material)?.with_normals(self.normals)
    }
}

/// A glass of water on a table under a spot light: the glass a closed thick-walled cup, the
/// water a column filling it (reaching a hair into the glass, so that no film of air is left
/// between them: a path is in the medium it entered last).
fn glass_of_water(p: &Preset, out: &Path, figs: &mut Vec<Figure>) -> caustics::Result<()> {
    let t = Instant::now();
    let (segments, outer, inner, height, bottom, level) = (96, 0.04, 0.036, 0.12, 0.008, 0.09);
    let mut cup = Mesh::default();
    cup.wall(segments, outer, 0.0, height, true);
    cup.ring(segments, inner, outer, height, true);
    cup.wall(segments, inner, bottom, height, false);
    cup.ring(segments, 0.0, inner, bottom, true);
    cup.ring(segments, 0.0, outer, 0.0, false);
    let overlap = 1e-4;
    let mut water = Mesh::default();
    water.wall(segments, inner + overlap, bottom - overlap, level, true);
    water.ring(segments, 0.0, inner + overlap, level, true);
    water.ring(segments, 0.0, inner + overlap, bottom - overlap, false);
    let mut scene = Scene::new();
    scene.add_object(cup.object(Material::refractive(1.5)?)?);
    scene.add_object(water.object(Material::refractive(1.33)?)?);
    let half = 0.25;
    let table = scene.add_object(surfaces::rectangle(
        Vec2::new(-0.5 * half, -half),
        Vec2::new(1.5 * half, half),
        0.0,
        Material::receiver(),
    )?);
    let lamp = Vec3::new(-0.25, 0.0, 0.35);
    scene.add_light(SpotLight::new(
        lamp,
        Vec3::new(0.0, 0.0, 0.05) - lamp,
        Vec3::splat(20.0),
        0.12,
        0.2,
    )?);
    let options = TraceOptions::default()
        .photons(p.photons)
        .normals(Normals::Interpolated);
    let map = PhotonMap::build(trace_photons(&scene, &options)?.photons)?;
    let tex = bake_texture(
        &scene,
        table,
        &map,
        &BakeOptions::default().resolution(p.size, p.size),
    )?;
    let file = "glass_of_water.png";
    save(&tex, out, file, 0.5 / tex.mean().max_element())?;
    figs.push(Figure {
        file: file.into(),
        title: "A glass of water",
        paper: "(beyond the paper: a spot light, nested media)",
        params: format!(
            "a glass (index 1.5, 8 cm across, 4 mm walls, 8 mm base, {segments} facets with the smooth cylinder's normals) three quarters full of water (index 1.33), on a table, under a spot light 35 cm up and 25 cm to the side (20 W/sr, full to 0.12 rad, none past 0.2 rad); {} photons, the table's {:.2} m x {:.2} m at {} x {} texels, k-NN",
            p.photons,
            2.0 * half,
            2.0 * half,
            p.size,
            p.size
        ),
        ms: ms(t),
    });
    Ok(())
}

/// An equilateral prism, its cross-section in the x-z plane turned by `turn` radians about its
/// centre at `centre`, `length` long along y.
fn prism_object(
    centre: Vec3,
    turn: f32,
    side: f32,
    length: f32,
    material: Material,
) -> caustics::Result<Object> {
    let (s, c) = turn.sin_cos();
    let h = side * 0.75f32.sqrt();
    let corners = [
        (-0.5 * side, -h / 3.0),
        (0.5 * side, -h / 3.0),
        (0.0, 2.0 * h / 3.0),
    ];
    let mut positions = Vec::new();
    for y in [-0.5 * length, 0.5 * length] {
        for (x, z) in corners {
            positions.push(centre + Vec3::new(x * c - z * s, y, x * s + z * c));
        }
    }
    let faces = vec![
        vec![0, 3, 4, 1],
        vec![1, 4, 5, 2],
        vec![2, 5, 3, 0],
        vec![0, 1, 2],
        vec![3, 5, 4],
    ];
    Object::new(positions, faces, material)
}

/// A flint glass prism under a white sun casts a spectrum on the table below.
fn prism(p: &Preset, out: &Path, figs: &mut Vec<Figure>) -> caustics::Result<()> {
    let t = Instant::now();
    let glass = Material::Refractive(Refractive::dispersive(Dispersion::FLINT)?);
    let light = DirectionalLight::new(Vec3::new(1.0, 0.0, -0.35), Vec3::splat(1000.0))?;
    let scene_with = |table: Option<(Vec2, Vec2)>| -> caustics::Result<(Scene, Option<ObjectId>)> {
        let mut scene = Scene::new();
        scene.add_object(prism_object(
            Vec3::new(0.0, 0.0, 4.0),
            -38f32.to_radians(),
            0.1,
            0.1,
            glass.clone(),
        )?);
        let id = match table {
            Some((lo, hi)) => {
                Some(scene.add_object(surfaces::rectangle(lo, hi, 0.0, Material::receiver())?))
            }
            None => {
                scene.add_object(surfaces::rectangle(
                    Vec2::splat(-20.0),
                    Vec2::splat(20.0),
                    0.0,
                    Material::receiver(),
                )?);
                None
            }
        };
        scene.add_light(light);
        Ok((scene, id))
    };
    // Where the dispersed light lands, from a few photons: the table's texture is laid over it.
    let (probe, _) = scene_with(None)?;
    let options = TraceOptions::default().fresnel(false);
    let landed = trace_photons(&probe, &options.photons(20_000))?.photons;
    // The spectrum's extent: the photons between the 1st and 99th percentiles along each axis
    // (a few reach the table by other paths), padded.
    let quantiles = |axis: usize| {
        let mut v: Vec<f32> = landed.iter().map(|q| q.position[axis]).collect();
        v.sort_by(f32::total_cmp);
        (v[v.len() / 100], v[v.len() * 99 / 100])
    };
    let ((x0, x1), (y0, y1)) = (quantiles(0), quantiles(1));
    let pad = 0.15 * (x1 - x0).max(y1 - y0);
    let (lo, hi) = (Vec2::new(x0, y0) - pad, Vec2::new(x1, y1) + pad);
    let (scene, table) = scene_with(Some((lo, hi)))?;
    let table = table.expect("the table was added");
    let bands = TraceOptions::MAX_SPECTRAL_BANDS;
    let map = PhotonMap::build_beams(trace_beams(
        &scene,
        &TraceOptions::default().spectral_bands(bands),
        &BeamOptions::default().cells(p.photons),
    )?)?;
    let size = hi - lo;
    let (w, h) = (p.size, ((p.size as f32 * size.y / size.x) as u32).max(8));
    let tex = bake_texture(
        &scene,
        table,
        &map,
        &BakeOptions::default().resolution(w, h),
    )?;
    let file = "prism_spectrum.png";
    save(&tex, out, file, 0.5 / tex.mean().max_element())?;
    figs.push(Figure {
        file: file.into(),
        title: "A prism's spectrum",
        paper: "(beyond the paper: dispersion)",
        params: format!(
            "an equilateral prism of flint glass (Dispersion::FLINT, Sellmeier), 0.1 m sides, 4 m above a table, under a 1000 W/m² white sun 19 degrees above the horizon; {bands} spectral bands coloured by the CIE 1931 matching functions, {} beam cells; the table's {:.2} m x {:.2} m under the spectrum at {w} x {h} texels (Estimator::Beams)",
            p.photons, size.x, size.y
        ),
        ms: ms(t),
    });
    Ok(())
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
        .normals(Normals::Interpolated)
        .max_depth(2);
    let beam_options = BeamOptions::default().cells(cells);
    let map = PhotonMap::build_beams(trace_beams(&scene, &options, &beam_options)?)?;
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
