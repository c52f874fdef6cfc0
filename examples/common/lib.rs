//! What the examples, the benchmark report and the tests share, as the unpublished workspace
//! package `caustics-examples`: the scene of the examples (the paper's Fournier-Reeves water over
//! a sea floor), flag parsing and a progress bar here; a software z-buffer renderer
//! ([`raster`]), the exact floor radiance of faceted water ([`exact`]), log-log plots ([`plot`]
//! with its [`font`]) and closed solids ([`shapes`]) in modules of their own.

pub mod exact;
pub mod font;
pub mod glassware;
pub mod plot;
pub mod raster;
pub mod shapes;

use caustics::scene::water::{Water, WaveTrain};
use caustics::scene::{
    DirectionalLight, Light, Material, ObjectId, Receiver, Scene, surfaces, textures,
};
use glam::{Vec2, Vec3};

/// Half the side of the square pool, m.
pub const HALF: f32 = 5.0;
/// Still water level above the floor, m (also the water's depth).
pub const LEVEL: f32 = 2.0;
/// The sun: 1000 W/m^2, slightly off vertical.
pub const LIGHT_DIRECTION: Vec3 = Vec3::new(0.08, 0.04, -1.0);
pub const IRRADIANCE: f32 = 1000.0;

/// The regular Fournier-Reeves sea of the paper's figures: three Gerstner trains in 2 m of water.
pub fn regular_water() -> Water {
    Water::new(
        LEVEL,
        Some(LEVEL),
        vec![
            WaveTrain::new(Vec2::new(1.0, 0.15), 1.6, 0.050, 0.0),
            WaveTrain::new(Vec2::new(0.45, 1.0), 1.1, 0.035, 1.3),
            WaveTrain::new(Vec2::new(-0.7, 1.0), 0.8, 0.020, 2.1),
        ],
    )
    .expect("the example's trains are below the cusp")
}

/// Irregular water: a Phillips sea for a light 1.5 m/s breeze (`L = V^2 / g` = 0.23 m, waves
/// of 0.24 m to 4.3 m),
/// significant wave height 3 cm.
pub fn irregular_water() -> Water {
    Water::phillips(LEVEL, Vec2::new(1.0, 0.35), 1.5, 0.03, 96, 3).expect("a valid sea")
}

pub struct PoolScene {
    pub scene: Scene,
    pub water: ObjectId,
    pub floor: ObjectId,
    pub triangles: usize,
}

/// `water` at time `t` tessellated with `grid x grid` quads, over a 10 m x 10 m sandy floor,
/// under the sun.
pub fn pool(water: &Water, grid: u32, t: f32, floor_texture: u32) -> caustics::Result<PoolScene> {
    let sun = DirectionalLight::new(LIGHT_DIRECTION, Vec3::splat(IRRADIANCE))?;
    pool_lit(water, grid, t, floor_texture, sun)
}

/// [`pool`] lit by `light` instead of the sun.
pub fn pool_lit(
    water: &Water,
    grid: u32,
    t: f32,
    floor_texture: u32,
    light: impl Into<Light>,
) -> caustics::Result<PoolScene> {
    let mut scene = Scene::new();
    let half = Vec2::splat(HALF);
    let surface = water.mesh(grid, grid, -half, half, t, Material::refractive(1.33)?)?;
    let triangles = surface.elements().len();
    let water = scene.add_object(surface);
    let sand = textures::sand(floor_texture, floor_texture, 12, 5);
    let floor = scene.add_object(surfaces::rectangle(
        -half,
        half,
        0.0,
        Material::Receiver(Receiver::new().with_base_texture(sand)),
    )?);
    scene.add_light(light);
    Ok(PoolScene {
        scene,
        water,
        floor,
        triangles,
    })
}

/// `1234567` as `1,234,567`.
pub fn thousands(n: usize) -> String {
    let s = n.to_string();
    let mut out = String::new();
    for (i, c) in s.chars().enumerate() {
        if i > 0 && (s.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// Parses `--name value` flags into `(name, value)` pairs, or explains the usage.
pub fn flags(usage: &str) -> Result<Vec<(String, String)>, String> {
    let mut out = Vec::new();
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        if flag == "-h" || flag == "--help" {
            return Err(usage.to_string());
        }
        let Some(name) = flag.strip_prefix("--") else {
            return Err(format!("unexpected argument {flag}\n{usage}"));
        };
        let value = it
            .next()
            .ok_or(format!("--{name} needs a value\n{usage}"))?;
        out.push((name.to_string(), value));
    }
    Ok(out)
}

/// Parses one flag's value.
pub fn parse<T: std::str::FromStr>(name: &str, value: &str) -> Result<T, String>
where
    T::Err: std::fmt::Display,
{
    value.parse().map_err(|e| format!("--{name} {value}: {e}"))
}

/// A progress bar on standard error, drawn by a thread polling `progress` (only when standard
/// error is a terminal).
pub struct ProgressBar {
    done: std::sync::Arc<std::sync::atomic::AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

pub fn progress_bar(
    label: &'static str,
    progress: std::sync::Arc<caustics::progress::Progress>,
) -> ProgressBar {
    use std::io::{IsTerminal, Write};
    let done = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let stop = std::sync::Arc::clone(&done);
    let thread = std::io::stderr().is_terminal().then(|| {
        std::thread::spawn(move || {
            while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                let f = progress.fraction();
                let filled = (f * 30.0) as usize;
                eprint!(
                    "\r{label:>8} [{}{}] {:>3.0}%",
                    "#".repeat(filled),
                    " ".repeat(30 - filled),
                    f * 100.0
                );
                let _ = std::io::stderr().flush();
                std::thread::sleep(std::time::Duration::from_millis(100));
            }
            eprint!("\r{}\r", " ".repeat(48));
        })
    });
    ProgressBar { done, thread }
}

impl ProgressBar {
    pub fn finish(mut self) {
        self.done.store(true, std::sync::atomic::Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
