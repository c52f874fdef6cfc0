//! Embree on the per-ray rows' scenes and rays, through `benches/embree.py` (Python, `embreex`):
//! each scene and its ray sets exported with the crate's `Bvh` hits to a temporary directory,
//! the script run on it, its lines parsed.
//!
//! The export (`.npy` files, version 1.0, little-endian, C order; one directory per scene):
//!
//! - `triangles.npy`: `float32 (n, 3, 3)`, every element of every object as the crate sees it,
//!   objects in order, an element of more than three corners cut into the fan
//!   `(c0, c_i, c_i+1)`;
//! - `elements.npy`: `int32 (n, 2)`, the (object index, element index) of each triangle;
//! - `<set>_rays.npy`: `float32 (m, 8)`, each ray's origin, direction, `t_min`, `t_max`;
//! - `<set>_ids.npy`: `int32 (m, 4)`, the (object, element) the ray leaves (refused by the
//!   crate, -1 -1 for none) and the (object, element) of `Bvh`'s hit (-1 -1 for a miss);
//! - `<set>_t.npy`: `float32 (m,)`, the `t` of `Bvh`'s hit (infinity for a miss).
//!
//! The script prints one JSON object a line per ray set; [`run`] reads the keys it needs.

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use caustics_benches::kernels::{HitId, Query, Setup};

/// The script, relative to the crate's root (where cargo runs the example).
const SCRIPT: &str = "benches/embree.py";

/// What the report says when the comparison cannot run.
pub const UNAVAILABLE: &str = "Embree not available (pip install numpy embreex)";

/// Embree's figures on one ray set.
#[derive(Clone, Debug)]
pub struct EmbreeRun {
    /// The shortest pass over the rays, seconds, one thread.
    pub time: f64,
    pub rays: usize,
    pub hits: usize,
    /// Rays whose Embree hit is not `Bvh`'s (another element, `t` beyond a relative 1e-4, or a
    /// hit against a miss).
    pub mismatches: usize,
    /// Of those, the rays whose Embree hit is another element or a hit against a miss (the
    /// others differ in `t` alone).
    pub element_mismatches: usize,
    /// The start offset given to the rays that leave an element (Embree has no skip).
    pub tnear: f64,
}

/// Whether `python3` runs and imports `numpy` and `embreex`.
pub fn available() -> bool {
    Command::new("python3")
        .args(["-c", "import numpy, embreex.rtcore_scene"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// A `.npy` file (version 1.0) of `dtype` (`<f4` or `<i4`) and `shape` holding `data`, four
/// bytes per item.
fn write_npy(path: &Path, dtype: &str, shape: &[usize], data: &[[u8; 4]]) -> std::io::Result<()> {
    assert_eq!(shape.iter().product::<usize>(), data.len(), "{path:?}");
    let dims: Vec<String> = shape.iter().map(usize::to_string).collect();
    let shape = if dims.len() == 1 {
        format!("({},)", dims[0])
    } else {
        format!("({})", dims.join(", "))
    };
    let mut header = format!("{{'descr': '{dtype}', 'fortran_order': False, 'shape': {shape}, }}");
    // Magic (6) + version (2) + length (2) + header + newline, a multiple of 64 bytes.
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = Vec::with_capacity(10 + header.len() + 4 * data.len());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend(data.iter().flatten());
    std::fs::File::create(path)?.write_all(&out)
}

fn f32s(values: impl IntoIterator<Item = f32>) -> Vec<[u8; 4]> {
    values.into_iter().map(f32::to_le_bytes).collect()
}

fn i32s(values: impl IntoIterator<Item = i32>) -> Vec<[u8; 4]> {
    values.into_iter().map(i32::to_le_bytes).collect()
}

/// An (object, element) as two `int32`, -1 -1 for none.
fn pair(id: Option<(caustics::scene::ObjectId, u32)>) -> [i32; 2] {
    id.map_or([-1, -1], |(o, e)| [o.index() as i32, e as i32])
}

/// One ray set to export: its name, its rays, `Bvh`'s hits.
pub type ExportSet<'a> = (&'a str, &'a [Query], &'a [Option<HitId>]);

/// Writes `setup`'s scene and `sets` into `dir`.
pub fn export(dir: &Path, setup: &Setup, sets: &[ExportSet]) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let scene = &setup.scene;
    let (mut corners, mut ids) = (Vec::new(), Vec::new());
    for &(o, e) in &setup.elements {
        let object = &scene.objects()[o.index()];
        let v = object.element_vertices(e as usize);
        for i in 1..v.len() - 1 {
            for c in [v[0], v[i], v[i + 1]] {
                corners.extend(object.positions()[c as usize].to_array());
            }
            ids.extend([o.index() as i32, e as i32]);
        }
    }
    let n = ids.len() / 2;
    write_npy(
        &dir.join("triangles.npy"),
        "<f4",
        &[n, 3, 3],
        &f32s(corners),
    )?;
    write_npy(&dir.join("elements.npy"), "<i4", &[n, 2], &i32s(ids))?;
    for &(set, rays, hits) in sets {
        let m = rays.len();
        let r = rays.iter().flat_map(|(ray, _)| {
            let (o, d) = (ray.origin, ray.direction);
            [o.x, o.y, o.z, d.x, d.y, d.z, ray.t_min, ray.t_max]
        });
        write_npy(
            &dir.join(format!("{set}_rays.npy")),
            "<f4",
            &[m, 8],
            &f32s(r),
        )?;
        let ids = rays.iter().zip(hits).flat_map(|((_, skip), hit)| {
            let [a, b] = pair(*skip);
            let [c, d] = pair(hit.map(|(o, e, _)| (o, e)));
            [a, b, c, d]
        });
        write_npy(
            &dir.join(format!("{set}_ids.npy")),
            "<i4",
            &[m, 4],
            &i32s(ids),
        )?;
        let t = hits.iter().map(|h| h.map_or(f32::INFINITY, |h| h.2));
        write_npy(&dir.join(format!("{set}_t.npy")), "<f4", &[m], &f32s(t))?;
    }
    Ok(())
}

/// The number after `"key":` in a JSON line of the script's (flat objects, no nesting).
fn field(line: &str, key: &str) -> Option<f64> {
    let rest = &line[line.find(&format!("\"{key}\":"))? + key.len() + 3..];
    let end = rest.find([',', '}']).unwrap_or(rest.len());
    rest[..end].trim().parse().ok()
}

/// The string after `"key":` in a JSON line of the script's.
fn text_field<'a>(line: &'a str, key: &str) -> Option<&'a str> {
    let rest = &line[line.find(&format!("\"{key}\":"))? + key.len() + 3..];
    let rest = &rest[rest.find('"')? + 1..];
    Some(&rest[..rest.find('"')?])
}

/// The directory of one scene's export, and whether to remove it afterwards: under
/// `$CAUSTICS_EMBREE_DIR` if set (kept, to run the script on by hand), else a fresh temporary
/// one.
pub fn export_dir(scene: &str) -> (PathBuf, bool) {
    let scene = scene.replace(' ', "-");
    match std::env::var_os("CAUSTICS_EMBREE_DIR") {
        Some(dir) => (PathBuf::from(dir).join(scene), false),
        None => (
            std::env::temp_dir().join(format!("caustics-embree-{}-{scene}", std::process::id())),
            true,
        ),
    }
}

/// Runs the script on `dir` (one scene's export) with `passes` timed passes per set, and
/// returns its figures by set name.
pub fn run(dir: &Path, passes: usize) -> Result<Vec<(String, EmbreeRun)>, String> {
    let out = Command::new("python3")
        .arg(SCRIPT)
        .arg(dir)
        .args(["--passes", &passes.to_string()])
        .output()
        .map_err(|e| format!("python3 {SCRIPT}: {e}"))?;
    if !out.status.success() {
        // The whole error on the terminal, its last line (a Python exception's message) in
        // the report.
        let stderr = String::from_utf8_lossy(&out.stderr);
        eprintln!("{stderr}");
        let last = stderr.lines().last().unwrap_or("no message");
        return Err(format!("python3 {SCRIPT} failed: {last}"));
    }
    let stdout = String::from_utf8_lossy(&out.stdout);
    let mut runs = Vec::new();
    for line in stdout.lines().filter(|l| l.trim_start().starts_with('{')) {
        let get = |key: &str| field(line, key).ok_or(format!("{SCRIPT}: no {key} in {line}"));
        let set = text_field(line, "set").ok_or(format!("{SCRIPT}: no set in {line}"))?;
        runs.push((
            set.to_string(),
            EmbreeRun {
                time: get("best_s")?,
                rays: get("rays")? as usize,
                hits: get("hits")? as usize,
                mismatches: get("mismatches")? as usize,
                element_mismatches: get("element_mismatches")? as usize,
                tnear: get("tnear")?,
            },
        ));
    }
    Ok(runs)
}
