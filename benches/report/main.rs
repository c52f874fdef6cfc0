//! The benchmark report: each stage's time and throughput at the sizes of the main job, against
//! the paper's methods and against per-texel queries on a 3D kd-tree, all measured in one run
//! (best of `--reps` repetitions), with sweeps over photons, texels and elements drawn as log-log
//! plots.
//!
//! The scene is the examples' pool: the regular Fournier-Reeves water (three Gerstner trains)
//! tessellated with 128 x 128 quads (32,768 triangles) over a 10 m x 10 m floor; tracing uses
//! the default options (flat normals, the watertight test, Fresnel on, the jittered grid), the
//! bake `BakeOptions::default().resolution(512, 512).neighbours(16)`.
//!
//! Besides the pool, on the crate's structures (`bvh_rows.rs`): the closest-hit cost per ray
//! of its hierarchies against obvhs's and Embree's (`embree.rs` runs `benches/embree.py` when
//! `python3` imports `embreex`; obvhs's stand in otherwise), on the same rays through a
//! closed glass icosphere of 81,920 triangles and a soup of 20,000 glass shards over a floor
//! (`benches/kernels.rs`, shared with `benches/obvhs.rs`); and 1M photons through the pool's water
//! tessellated with 1024 x 1024 quads (2,097,152 triangles), with the time its trace spends
//! building structures.
//!
//! ```text
//! cargo run --release -p caustics-benches --example bench                 # the table; plots into out/bench/
//! cargo run --release -p caustics-benches --example bench -- --doc        # also docs/PERFORMANCE.md and docs/images/
//! cargo run --release -p caustics-benches --example bench -- --small      # small sizes, a few seconds
//! cargo run --release -p caustics-benches --example bench -- --only sphere,soup,large  # some parts; no files
//! ```
//!
//! `--only` measures the parts listed (`pool`: every row on the pool, its sweeps and plots;
//! `beams`: the main job on beams at the pool example's sizes and the issue's beam scenes,
//! `beams.rs`;
//! `sphere`, `soup`: the per-ray rows; `large`: the 2.1M-triangle row) and prints their rows and
//! targets; it writes the report and plots only if `pool` is among them.

mod baseline;
mod beams;
mod bvh_rows;
mod discs;
mod embree;
mod report;
mod sizes;

use std::path::PathBuf;
use std::time::Instant;

use caustics::bake::{BakeOptions, CausticTexture, Estimator, bake_texture};
use caustics::photon_map::{Photon, PhotonMap};
use caustics::trace::{Acceleration, TraceOptions, trace_photons};
use caustics_benches::kernels;
use caustics_examples as common;
use glam::Vec3;
use rayon::prelude::*;

use report::{Report, Run, SweepPoint};
use sizes::{DEFAULT_REPS, Sizes, best, note};

const USAGE: &str = "usage: bench [--reps N] [--small] [--out DIR] [--doc] [--only PARTS]
  --reps N      repetitions of each measurement; the best (shortest) counts (default 3)
  --small       small sizes, for a quick check
  --out DIR     where the plots and a copy of the report go (default out/bench)
  --doc         also write docs/PERFORMANCE.md and the plots into docs/images/
  --only PARTS  measure only these, comma-separated: pool, beams, sphere, soup, large (default all);
                the report and plots are written only with pool";

/// The parts of a run `--only` chooses from.
pub const PARTS: [&str; 5] = ["pool", "beams", "sphere", "soup", "large"];

struct Args {
    reps: usize,
    small: bool,
    out: PathBuf,
    doc: bool,
    /// The parts to measure, from [`PARTS`].
    only: Vec<&'static str>,
}

fn args() -> Result<Args, String> {
    let mut a = Args {
        reps: DEFAULT_REPS,
        small: false,
        out: PathBuf::from("out/bench"),
        doc: false,
        only: PARTS.to_vec(),
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        match flag.as_str() {
            "--small" => a.small = true,
            "--doc" => a.doc = true,
            "--reps" | "--out" | "--only" => {
                let value = it.next().ok_or(format!("{flag} needs a value\n{USAGE}"))?;
                if flag == "--only" {
                    a.only = value
                        .split(',')
                        .map(|p| {
                            PARTS
                                .into_iter()
                                .find(|&q| q == p)
                                .ok_or(format!("--only: unknown part {p}\n{USAGE}"))
                        })
                        .collect::<Result<_, _>>()?;
                } else if flag == "--reps" {
                    a.reps = common::parse("reps", &value)?;
                    if a.reps == 0 {
                        return Err(format!("--reps must be at least 1\n{USAGE}"));
                    }
                } else {
                    a.out = PathBuf::from(value);
                }
            }
            "-h" | "--help" => return Err(USAGE.into()),
            other => return Err(format!("unexpected argument {other}\n{USAGE}")),
        }
    }
    if a.doc && !a.only.contains(&"pool") {
        return Err(format!("--doc needs the pool part\n{USAGE}"));
    }
    Ok(a)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a = args()?;
    let s = if a.small {
        Sizes::small()
    } else {
        Sizes::full()
    };
    let started = Instant::now();
    let load_before = report::load_average();
    let mut run = if a.only.contains(&"pool") {
        measure(&s, a.reps)?
    } else {
        Run::default()
    };
    // Embree's rows run only with the per-ray rows, and only where Python has embreex.
    let per_ray = ["sphere", "soup"].iter().any(|p| a.only.contains(p));
    let with_embree = per_ray && embree::available();
    if per_ray && !with_embree {
        note(embree::UNAVAILABLE);
    }
    for (part, scene, ior) in [
        ("sphere", "glass icosphere", 1.5),
        ("soup", "glass shards", 1.5),
    ] {
        if a.only.contains(&part) {
            let built = if part == "sphere" {
                kernels::icosphere(s.sphere_subdivisions)
            } else {
                kernels::shards(s.shards)
            };
            if part == "sphere" {
                run.sphere_trace = Some(bvh_rows::sphere_trace(&s, a.reps)?);
            }
            run.kernels.extend(bvh_rows::kernel_rows(
                scene,
                built,
                ior,
                s.kernel_rays,
                a.reps,
                with_embree,
            ));
        }
    }
    if a.only.contains(&"large") {
        run.large = Some(bvh_rows::large(&s, a.reps)?);
    }
    if a.only.contains(&"beams") {
        run.beams = Some(beams::measure(&s, a.reps)?);
    }
    run.load = (load_before, report::load_average());
    let report = Report::new(&s, a.reps, run);

    println!("{}", report.table());
    if let Some(b) = report.beams() {
        println!("{}", b.markdown());
    }
    for line in report.verdicts() {
        println!("{line}");
    }
    if !report.has_pool() {
        println!("measured in {:.1} s", started.elapsed().as_secs_f64());
        return Ok(());
    }
    std::fs::create_dir_all(&a.out)?;
    let mut written = report.write(&a.out, &a.out.join("PERFORMANCE.md"))?;
    if a.doc {
        let images = PathBuf::from("docs/images");
        std::fs::create_dir_all(&images)?;
        written.extend(report.write(&images, &PathBuf::from("docs/PERFORMANCE.md"))?);
    }
    for f in written {
        println!("wrote {}", f.display());
    }
    println!("measured in {:.1} s", started.elapsed().as_secs_f64());
    Ok(())
}

/// Every measurement of the report.
fn measure(s: &Sizes, reps: usize) -> caustics::Result<Run> {
    let water = common::regular_water();
    let pool = common::pool(&water, s.quads, 0.0, 16)?;
    let (scene, floor) = (&pool.scene, pool.floor);
    let bake_options = BakeOptions::default()
        .resolution(s.texels, s.texels)
        .neighbours(s.k);
    let mut run = Run {
        pool: true,
        triangles: pool.triangles,
        ..Run::default()
    };

    // Photons: trace, build and bake at each count; everything else at the main count.
    for &n in &s.photon_sweep {
        note(&format!("{n} photons: trace, build, bake"));
        let options = TraceOptions::default().photons(n);
        let (t_trace, traced) = best(
            reps,
            || (),
            |()| trace_photons(scene, &options).map(caustics::trace::PhotonTrace::into_parts),
        );
        let (photons, stats) = traced?;
        let (t_build, map) = best(reps, || photons.clone(), PhotonMap::build);
        let map = map?;
        let (t_bake, texture) = best(
            reps,
            || (),
            |()| bake_texture(scene, floor, &map, &bake_options),
        );
        let texture = texture?;
        run.photons.push(SweepPoint {
            x: stats.emitted as f64,
            times: vec![t_trace, t_build, t_bake],
        });
        if n == s.photons {
            run.emitted = stats.emitted;
            run.stored = map.len();
            run.trace = t_trace;
            run.build = t_build;
            run.bake = t_bake;
            at_main_size(s, reps, &pool, &photons, &map, &texture, &mut run)?;
        }
    }

    // Many lights of few photons each: the trace alone and the whole job.
    for &n in &s.light_counts {
        note(&format!(
            "{n} lights x {} photons: trace, build, bake",
            s.light_photons
        ));
        let mut lit = caustics::scene::Scene::new();
        for o in scene.objects() {
            lit.add_object(o.clone());
        }
        for i in 0..n {
            // Directions spread over a cone about the vertical, the irradiance shared.
            let (a, r) = (
                i as f32 * 2.399_963,
                0.3 * ((i as f32 + 0.5) / n as f32).sqrt(),
            );
            let d = Vec3::new(r * a.cos(), r * a.sin(), -1.0);
            lit.add_light(caustics::scene::DirectionalLight::new(
                d,
                Vec3::splat(1000.0 / n as f32),
            )?);
        }
        let options = TraceOptions::default().photons(n * s.light_photons);
        let (t_trace, traced) = best(
            reps,
            || (),
            |()| trace_photons(&lit, &options).map(caustics::trace::PhotonTrace::into_parts),
        );
        let (_, stats) = traced?;
        let (t_job, r) = best(
            reps,
            || (),
            |()| -> caustics::Result<CausticTexture> {
                let p = caustics::trace::trace_photons(&lit, &options)?.photons;
                let m = PhotonMap::build(p)?;
                bake_texture(&lit, floor, &m, &bake_options)
            },
        );
        r?;
        run.lights.push(report::LightsPoint {
            lights: n,
            emitted: stats.emitted,
            trace: t_trace,
            job: t_job,
        });
    }

    // Elements: the BVH at the main photon count, brute force on fewer and scaled to it.
    for &q in &s.quad_sweep {
        let t = if q == s.quads {
            run.trace
        } else {
            note(&format!("{q}^2 quads: trace"));
            let p = common::pool(&water, q, 0.0, 16)?;
            let options = TraceOptions::default().photons(s.photons);
            let (t, r) = best(
                reps,
                || (),
                |()| {
                    trace_photons(&p.scene, &options).map(caustics::trace::PhotonTrace::into_parts)
                },
            );
            r?;
            t
        };
        run.elements.push(SweepPoint {
            x: f64::from(2 * q * q),
            times: vec![t],
        });
    }
    for &q in &s.brute_quads {
        let n = (s.brute_photons * (s.quads as usize / q as usize).pow(2)).min(s.photons);
        note(&format!("{q}^2 quads: brute force, {n} photons"));
        let p = common::pool(&water, q, 0.0, 16)?;
        let options = TraceOptions::default()
            .photons(n)
            .acceleration(Acceleration::BruteForce);
        let (t, r) = best(
            reps,
            || (),
            |()| trace_photons(&p.scene, &options).map(caustics::trace::PhotonTrace::into_parts),
        );
        let (_, stats) = r?;
        let scaled = t * run.emitted as f64 / stats.emitted as f64;
        run.brute.push(SweepPoint {
            x: f64::from(2 * q * q),
            times: vec![scaled],
        });
        if q == s.quads {
            run.brute_emitted = stats.emitted;
            run.brute_time = t;
        }
    }
    Ok(run)
}

/// The measurements made on the main photon map: queries, the bake with its build, end to end,
/// memory, the baselines and the texel sweep.
fn at_main_size(
    s: &Sizes,
    reps: usize,
    pool: &common::PoolScene,
    photons: &[Photon],
    map: &PhotonMap,
    texture: &CausticTexture,
    run: &mut Run,
) -> caustics::Result<()> {
    let (scene, floor) = (&pool.scene, pool.floor);
    let k = s.k;
    let bake_options = BakeOptions::default()
        .resolution(s.texels, s.texels)
        .neighbours(k);
    run.bytes_per_photon = map.heap_bytes() as f64 / map.len() as f64;

    note("k-NN queries at the texel centres");
    let centres = baseline::texel_centres(scene, floor, s.texels)?;
    let points: Vec<Vec3> = centres.iter().flatten().copied().collect();
    let (t, _) = best(
        reps,
        || (),
        |()| {
            points
                .par_iter()
                .map(|&x| f64::from(map.nearest_on(floor, x, k, f32::INFINITY).1))
                .sum::<f64>()
        },
    );
    run.queries = points.len();
    run.query_time = t;

    note("bake texel by texel, and the splat");
    let per_texel = bake_options.coherent(false);
    let (t, r) = best(
        reps,
        || (),
        |()| bake_texture(scene, floor, map, &per_texel),
    );
    let alone = r?;
    assert!(
        alone
            .image()
            .as_raw()
            .iter()
            .zip(texture.image().as_raw())
            .all(|(a, b)| a.to_bits() == b.to_bits()),
        "per-texel and tiled bakes differ"
    );
    run.bake_per_texel = t;
    let splat = bake_options.estimator(Estimator::Splat);
    let (t, r) = best(reps, || (), |()| bake_texture(scene, floor, map, &splat));
    r?;
    run.bake_splat = t;

    note("build + bake, and trace + build + bake");
    let (t, r) = best(
        reps,
        || photons.to_vec(),
        |p| -> caustics::Result<CausticTexture> {
            let m = PhotonMap::build(p)?;
            bake_texture(scene, floor, &m, &bake_options)
        },
    );
    r?;
    run.build_bake = t;
    let trace_options = TraceOptions::default().photons(s.photons);
    let (t, r) = best(
        reps,
        || (),
        |()| -> caustics::Result<CausticTexture> {
            let p = caustics::trace::trace_photons(scene, &trace_options)?.photons;
            let m = PhotonMap::build(p)?;
            bake_texture(scene, floor, &m, &bake_options)
        },
    );
    r?;
    run.pipeline = t;

    note("3D kd-tree per texel");
    let all_photons = map.photons();
    let (t, values) = best(
        reps,
        || (),
        |()| baseline::kd_tree_3d(&all_photons, &centres, k),
    );
    run.kd_tree = t;
    run.kd_tree_agree = agreement(texture, (0..values.len()).zip(values.iter().copied()));

    note("linear scan on a subset of texels");
    let total = centres.len();
    // A g x g grid of texels at the centres of g x g blocks of the texture.
    let (g, w) = ((s.scan_texels as f64).sqrt() as usize, s.texels as usize);
    let subset: Vec<(usize, Vec3)> = (0..g * g)
        .map(|i| ((i % g) * w + w / 2) / g + ((i / g) * w + w / 2) / g * w)
        .filter_map(|t| centres[t].map(|x| (t, x)))
        .collect();
    let xs: Vec<Vec3> = subset.iter().map(|&(_, x)| x).collect();
    let floor_photons = map.photons_on(floor);
    let (t, values) = best(
        reps,
        || (),
        |()| baseline::linear_scan(&floor_photons, &xs, k),
    );
    run.scan_texels = xs.len();
    run.scan_time = t;
    run.scan_scaled = t * total as f64 / xs.len() as f64;
    run.scan_agree = agreement(
        texture,
        subset.iter().map(|&(t, _)| t).zip(values.iter().copied()),
    );

    // Texels: the bake and the 3D kd-tree at each size, from the same photons.
    for &size in &s.texel_sweep {
        let (t_bake, t_kd) = if size == s.texels {
            (run.bake, run.kd_tree)
        } else {
            note(&format!("{size}^2 texels: bake, 3D kd-tree"));
            let options = BakeOptions::default().resolution(size, size).neighbours(k);
            let (t_bake, r) = best(reps, || (), |()| bake_texture(scene, floor, map, &options));
            r?;
            let centres = baseline::texel_centres(scene, floor, size)?;
            let (t_kd, _) = best(
                reps,
                || (),
                |()| baseline::kd_tree_3d(&all_photons, &centres, k),
            );
            (t_bake, t_kd)
        };
        run.texels.push(SweepPoint {
            x: f64::from(size * size),
            times: vec![t_bake, t_kd],
        });
    }
    Ok(())
}

/// How well `values` (texel index, estimate) match the texture: the fraction within 0.1% of the
/// texture's texel, over the texels where either is non-zero, and the largest distance from the
/// texture's border (in texels, 0 for the outermost ring) of those that do not (`None` if all do).
fn agreement(
    texture: &CausticTexture,
    values: impl Iterator<Item = (usize, Vec3)>,
) -> (f64, Option<usize>) {
    let (w, h) = (texture.width() as usize, texture.height() as usize);
    let (mut n, mut close, mut worst) = (0usize, 0usize, None);
    for (t, v) in values {
        let (x, y) = (t % w, t / w);
        let b = texture.texel(x as u32, y as u32);
        let scale = b.abs().max_element().max(v.abs().max_element());
        if scale == 0.0 {
            continue;
        }
        n += 1;
        if (v - b).abs().max_element() <= 1e-3 * scale {
            close += 1;
        } else {
            let border = x.min(y).min(w - 1 - x).min(h - 1 - y);
            worst = Some(worst.map_or(border, |d: usize| d.max(border)));
        }
    }
    let fraction = if n == 0 { 1.0 } else { close as f64 / n as f64 };
    (fraction, worst)
}
