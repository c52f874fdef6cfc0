//! Peak memory of every entry point at the largest input it accepts: the table of
//! docs/RELIABILITY.md.
//!
//! Each case runs in a child process of its own (this program, started again with `--run CASE`),
//! so that no case's memory masks another's; the child reads its peak resident set (`VmHWM` of
//! `/proc/self/status`, Linux) once the entry point returns. The table gives it beside the case's
//! bound, marked `**over**` past it (CI fails on that, and on `**failed**`). A bound is a fixed
//! base (the process, the small inputs) plus bytes per unit of the inputs that grow (vertices,
//! elements, photons, cells, texels) times their count, so it scales with `--scale`; at the caps
//! every bound is within the crate's 8 GiB (`BOUND`). Inputs are at the crate's caps (`--scale`
//! shrinks them, for a quick check), the other inputs of a case small: where several caps are
//! reached at once, the peaks add.
//!
//! ```text
//! cargo run --release --example limits              # every case at the caps (several minutes)
//! cargo run --release --example limits -- --small   # 1/256 of the caps, seconds
//! cargo run --release --example limits -- --case grid
//! ```

use std::process::Command;
use std::time::Instant;

use caustics::bake::{BakeOptions, Estimator, bake_texture};
use caustics::photon_map::PhotonMap;
use caustics::scene::{DirectionalLight, Material, ObjectId, Scene, surfaces};
use caustics::trace::{BeamOptions, Photon, TraceOptions, trace_beams, trace_photons};
use glam::{Vec2, Vec3};

const USAGE: &str = "usage: limits [--small] [--scale F] [--case NAME]
  --case NAME   only this case (grid, trace, beams, map-planar, map-3d, bake-knn, bake-beams)
  --scale F     inputs at F times the caps (default 1)
  --small       --scale 1/256";

/// The bound the caps keep every entry point under: 8 GiB.
const BOUND: u64 = 8 << 30;

/// A mebibyte.
const MIB: f64 = 1048576.0;

/// Each case's bound: a base (the process, the inputs that stay small) and bytes per unit of
/// each input that grows with the caps, a margin over the peaks measured at the caps and at
/// `--small` (docs/RELIABILITY.md). At the caps each is within [`BOUND`].
mod bounds {
    use super::MIB;

    /// The grid, per vertex: its object (a position and a normal, two triangles of three
    /// indices, three projected corners and an element each: 160 bytes) and its normals'
    /// transient buffers.
    pub const GRID: (f64, f64) = (16.0 * MIB, 208.0);
    /// The trace, per scene element (the object and the structures that find hits) and per
    /// photon emitted (a stored photon of 44 bytes, and the result's growth by a sixteenth).
    pub const TRACE: (f64, f64, f64) = (16.0 * MIB, 540.0, 50.0);
    /// The beam trace, per beam or photon it holds: two a cell on flat water, at most
    /// `MAX_BEAM_OUTPUT` (where the trace stops).
    pub const BEAMS: (f64, f64) = (16.0 * MIB, 96.0);
    /// The photon map on a floor, per photon (the photons handed over and the map).
    pub const MAP_PLANAR: (f64, f64) = (16.0 * MIB, 52.0);
    /// The photon map on a curved receiver, per photon.
    pub const MAP_3D: (f64, f64) = (16.0 * MIB, 60.0);
    /// The k-NN bake: a base holding the million photons traced and their map, per texel.
    pub const BAKE_KNN: (f64, f64) = (64.0 * MIB, 52.0);
    /// The beams bake: a base holding the hundred thousand cells' beams, per texel.
    pub const BAKE_BEAMS: (f64, f64) = (48.0 * MIB, 56.0);
}

const CASES: [(&str, &str); 7] = [
    ("grid", "`surfaces::height_field` at `MAX_GRID_VERTICES`"),
    (
        "trace",
        "`trace_photons`, `MAX_PHOTONS` photons through a pool of `MAX_SCENE_ELEMENTS` triangles",
    ),
    (
        "beams",
        "`trace_beams`, `MAX_PHOTONS` cells on flat water (refused past `MAX_BEAM_RAYS` before it starts)",
    ),
    (
        "map-planar",
        "`PhotonMap::build`, `MAX_PHOTONS` photons on a floor",
    ),
    (
        "map-3d",
        "`PhotonMap::build`, `MAX_PHOTONS` photons on a curved receiver",
    ),
    (
        "bake-knn",
        "`bake_texture` (k-NN) at `MAX_TEXELS`, 1M photons",
    ),
    (
        "bake-beams",
        "`bake_texture` (beams) at `MAX_TEXELS`, 100k cells",
    ),
];

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut scale = 1.0f64;
    let mut only = None;
    let mut run = None;
    let mut i = 0;
    while i < args.len() {
        match args[i].as_str() {
            "--small" => scale = 1.0 / 256.0,
            "--scale" => {
                i += 1;
                scale = args.get(i).and_then(|s| s.parse().ok()).unwrap_or_else(|| {
                    eprintln!("{USAGE}");
                    std::process::exit(2)
                });
            }
            "--case" => {
                i += 1;
                only = args.get(i).cloned();
            }
            "--run" => {
                i += 1;
                run = args.get(i).cloned();
            }
            _ => {
                eprintln!("{USAGE}");
                std::process::exit(2);
            }
        }
        i += 1;
    }
    if let Some(case) = run {
        child(&case, scale);
        return;
    }
    println!("| entry point at its largest input | input | result | time | peak RSS | bound |");
    println!("| --- | --- | --- | --- | --- | --- |");
    let exe = std::env::current_exe().expect("the program's path");
    for (case, title) in CASES {
        if only.as_deref().is_some_and(|o| o != case) {
            continue;
        }
        let out = Command::new(&exe)
            .args(["--run", case, "--scale", &scale.to_string()])
            .output()
            .expect("run a case");
        let stdout = String::from_utf8_lossy(&out.stdout);
        let line = stdout.lines().last().unwrap_or("").to_string();
        let fields: Vec<&str> = line.split('\t').collect();
        if !out.status.success() || fields.len() != 5 {
            println!(
                "| {title} | | **failed**: {} | | | |",
                String::from_utf8_lossy(&out.stderr)
                    .lines()
                    .last()
                    .unwrap_or("")
            );
            continue;
        }
        let peak: u64 = fields[3].parse().unwrap_or(0);
        let bound: u64 = fields[4].parse().unwrap_or(0);
        // No peak read (no `/proc`) cannot show a case within its bound.
        let within = if peak > 0 && peak <= bound && bound <= BOUND {
            ""
        } else {
            " **over**"
        };
        println!(
            "| {title} | {} | {} | {} | {}{within} | {} |",
            fields[0],
            fields[1],
            fields[2],
            bytes(peak),
            bytes(bound)
        );
    }
}

/// `b` bytes in GiB from 1 GiB, in MiB below.
fn bytes(b: u64) -> String {
    let gib = f64::from(1u32 << 30);
    if b as f64 >= gib {
        format!("{:.2} GiB", b as f64 / gib)
    } else {
        format!("{:.0} MiB", b as f64 / MIB)
    }
}

/// The bound `base + per unit x units` of a case, bytes.
fn bound(base: f64, terms: &[(f64, usize)]) -> u64 {
    (base + terms.iter().map(|&(per, n)| per * n as f64).sum::<f64>()) as u64
}

/// The peak resident set of this process so far, bytes (0 where `/proc` does not tell).
fn peak_rss() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1))
                .and_then(|kb| kb.parse::<u64>().ok())
        })
        .map_or(0, |kb| kb * 1024)
}

fn scaled(n: usize, scale: f64) -> usize {
    ((n as f64 * scale) as usize).max(1)
}

fn pool(n: u32) -> (Scene, ObjectId) {
    let mut scene = Scene::new();
    let (lo, hi) = (Vec2::splat(-1.0), Vec2::splat(1.0));
    scene.add_object(
        surfaces::height_field(
            n,
            n,
            lo,
            hi,
            |x, y| 1.0 + 0.02 * (9.0 * x).sin() * (7.0 * y).cos(),
            Material::refractive(1.33).expect("an index"),
        )
        .expect("water"),
    );
    let floor = scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-2.0),
            Vec2::splat(2.0),
            0.0,
            Material::receiver(),
        )
        .expect("a floor"),
    );
    scene.add_light(
        DirectionalLight::new(Vec3::new(0.1, 0.05, -1.0), Vec3::splat(100.0)).expect("a light"),
    );
    (scene, floor)
}

/// Photons from a hash of their index, on the floor's plane or off it.
fn photons(n: usize, object: ObjectId, planar: bool) -> Vec<Photon> {
    (0..n as u64)
        .map(|i| {
            let h = |s: u64| {
                let mut z = i.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(s);
                z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
                z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
                ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
            };
            let (x, y) = (4.0 * h(1) - 2.0, 4.0 * h(2) - 2.0);
            let z = if planar { 0.0 } else { 0.1 * (x * x + y * y) };
            Photon {
                position: Vec3::new(x, y, z),
                direction: Vec3::new(0.1, 0.0, -1.0).normalize(),
                power: Vec3::splat(1e-6),
                object,
                element: 0,
            }
        })
        .collect()
}

/// Runs one case and prints `input \t result \t time \t peak bytes \t bound bytes`.
fn child(case: &str, scale: f64) {
    let started = Instant::now();
    let (input, result, bound) = match case {
        "grid" => {
            let side = ((scaled(surfaces::MAX_GRID_VERTICES as usize, scale) as f64).sqrt() as u32)
                .max(2)
                - 1;
            let r = surfaces::height_field(
                side,
                side,
                Vec2::splat(-1.0),
                Vec2::splat(1.0),
                |x, y| 0.01 * (x * 40.0).sin() * (y * 30.0).cos(),
                Material::refractive(1.33).expect("an index"),
            );
            let vertices = (side as usize + 1).pow(2);
            (
                format!("{side} x {side} cells"),
                r.map(|o| format!("{} triangles", o.elements().len())),
                bound(bounds::GRID.0, &[(bounds::GRID.1, vertices)]),
            )
        }
        "trace" => {
            // Two triangles a cell, and the floor's one element.
            let elements = scaled(TraceOptions::MAX_SCENE_ELEMENTS, scale) - 1;
            let side = ((elements / 2) as f64).sqrt() as u32;
            let (scene, _) = pool(side);
            let n = scaled(TraceOptions::MAX_PHOTONS, scale);
            let r = trace_photons(&scene, &TraceOptions::default().photons(n));
            let (base, per_element, per_photon) = bounds::TRACE;
            (
                format!("{n} photons, {side} x {side} cells"),
                r.map(|t| format!("{} stored", t.photons.len())),
                bound(
                    base,
                    &[
                        (per_element, 2 * side as usize * side as usize + 1),
                        (per_photon, n),
                    ],
                ),
            )
        }
        "beams" => {
            let mut scene = Scene::new();
            let (lo, hi) = (Vec2::splat(-1.0), Vec2::splat(1.0));
            scene.add_object(
                surfaces::rectangle(lo, hi, 1.0, Material::refractive(1.33).expect("an index"))
                    .expect("water"),
            );
            scene.add_object(
                surfaces::rectangle(
                    Vec2::splat(-2.0),
                    Vec2::splat(2.0),
                    0.0,
                    Material::receiver(),
                )
                .expect("a floor"),
            );
            scene.add_light(
                DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(100.0)).expect("a light"),
            );
            let n = scaled(TraceOptions::MAX_PHOTONS, scale);
            let r = trace_beams(
                &scene,
                &TraceOptions::default(),
                &BeamOptions::default().cells(n),
            );
            (
                format!("{n} cells"),
                r.map(|t| format!("{} beams", t.beams.len())),
                bound(
                    bounds::BEAMS.0,
                    &[(bounds::BEAMS.1, (2 * n).min(TraceOptions::MAX_BEAM_OUTPUT))],
                ),
            )
        }
        "map-planar" | "map-3d" => {
            let (_, floor) = pool(4);
            let n = scaled(PhotonMap::MAX_PHOTONS, scale);
            let r = PhotonMap::build(photons(n, floor, case == "map-planar"));
            let (base, per) = if case == "map-planar" {
                bounds::MAP_PLANAR
            } else {
                bounds::MAP_3D
            };
            (
                format!("{n} photons"),
                r.map(|m| format!("{} photons", m.len())),
                bound(base, &[(per, n)]),
            )
        }
        "bake-knn" | "bake-beams" => {
            let (scene, floor) = pool(64);
            let side = (scaled(BakeOptions::MAX_TEXELS as usize, scale) as f64).sqrt() as u32;
            let (map, estimator) = if case == "bake-knn" {
                let traced = trace_photons(&scene, &TraceOptions::default().photons(1_000_000))
                    .expect("a trace");
                (
                    PhotonMap::build(traced.photons).expect("a map"),
                    Estimator::Paper,
                )
            } else {
                let traced = trace_beams(
                    &scene,
                    &TraceOptions::default(),
                    &BeamOptions::default().cells(100_000),
                )
                .expect("a trace");
                (
                    PhotonMap::build_beams(traced).expect("a map"),
                    Estimator::Beams,
                )
            };
            let r = bake_texture(
                &scene,
                floor,
                &map,
                &BakeOptions::default()
                    .resolution(side, side)
                    .estimator(estimator),
            );
            let (base, per) = if case == "bake-knn" {
                bounds::BAKE_KNN
            } else {
                bounds::BAKE_BEAMS
            };
            (
                format!("{side} x {side} texels"),
                r.map(|t| format!("mean {:.3e}", t.mean().x)),
                bound(base, &[(per, side as usize * side as usize)]),
            )
        }
        _ => {
            eprintln!("{USAGE}");
            std::process::exit(2);
        }
    };
    let result = match result {
        Ok(s) => format!("Ok: {s}"),
        Err(e) => format!("Err: {e}"),
    };
    println!(
        "{input}\t{result}\t{:.1} s\t{}\t{bound}",
        started.elapsed().as_secs_f64(),
        peak_rss()
    );
}
