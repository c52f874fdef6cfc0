//! How close each estimator comes to the exact answer, and at what cost.
//!
//! For scenes whose floor irradiance can be computed exactly (a flat interface at three angles of
//! incidence; a single tilted facet; the faceted pool, 64 x 64 quads of flat triangles, with the light straight down and
//! oblique), each estimator's texture is compared with the exact texel-mean irradiance, at photon
//! counts from 1e4 to 1e7: relative RMS error at full resolution and averaged over 4 x 4 texel
//! blocks, energy (texture integral over the power that landed) and the time of trace + photon
//! map + bake. The exact answer projects each element's refracted beam onto the floor and
//! intersects it with every texel (its own polygon clipping, independent of the crate's). For the
//! pool with interpolated normals, which has no exact answer at hand, each estimator is compared
//! with its own result at the largest count.
//!
//! ```text
//! cargo run --release --example accuracy                # the table; plots into out/accuracy/
//! cargo run --release --example accuracy -- --doc       # also docs/ACCURACY.md and docs/images/
//! cargo run --release --example accuracy -- --small     # small sizes, a few seconds
//! ```

use caustics_examples::{self as common, exact, plot};

use std::fmt::Write as _;

use common::thousands;
use std::path::PathBuf;
use std::time::Instant;

use caustics::bake::{BakeOptions, Estimator, bake_texture};
use caustics::photon_map::PhotonMap;
use caustics::scene::{DirectionalLight, Material, ObjectId, Scene, surfaces};
use caustics::trace::{BeamOptions, Normals, TraceOptions, trace_beams, trace_photons};
use glam::{Vec2, Vec3};

const USAGE: &str = "usage: accuracy [--small] [--doc] [--out DIR] [--case NAME] [--counts N,N..] [--subdivisions N]
  --case NAME        only this case (flat-0, flat-40, flat-70, facet-20, pool-down, pool-oblique,
                     pool-smooth)
  --counts N,N..     these photon counts
  --subdivisions N   BeamOptions::subdivisions of the beams (default 3)
  --small    small sizes, for a quick check
  --doc      also write docs/ACCURACY.md and its plots into docs/images/
  --out DIR  where the plots and a copy of the report go (default out/accuracy)";

const IOR: f32 = 1.33;

/// The most cells beams are traced at: past them a beam trace of these cases passes
/// `TraceOptions::MAX_BEAM_RAYS`, and at them beams are already exact to rounding. The own
/// reference of beams is taken there too.
const BEAM_MOST_CELLS: usize = 1_000_000;

/// `--subdivisions`.
static SUBDIVISIONS: std::sync::atomic::AtomicU32 = std::sync::atomic::AtomicU32::new(3);

/// The estimators compared, with the options each is baked with.
const ESTIMATORS: [(Estimator, &str); 5] = [
    (Estimator::Paper, "paper k-NN (k = 16)"),
    (Estimator::BoundaryCorrected, "corrected k-NN (k = 16)"),
    (Estimator::Auto, "default k-NN (k = 16)"),
    (Estimator::Footprint, "texel footprint"),
    (Estimator::Beams, "beams"),
];

struct Sizes {
    texels: u32,
    counts: Vec<usize>,
    /// The photon count of the smooth pool's reference and of the convergence check.
    top: usize,
}

struct Case {
    name: &'static str,
    what: String,
    scene: Scene,
    floor: ObjectId,
    normals: Normals,
    /// The exact radiance per texel (W/(m^2 sr)), row by row; `None`: the estimator's own
    /// result at the largest count.
    exact: Option<Vec<f64>>,
}

#[derive(Clone)]
struct Row {
    case: &'static str,
    estimator: usize,
    photons: usize,
    seconds: f64,
    rms: f64,
    rms_blocks: f64,
    energy: f64,
    /// The texture's integral over the exact answer's (the exact flux on the floor), where the
    /// case has one.
    exact_energy: Option<f64>,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut small = false;
    let mut doc = false;
    let mut out = PathBuf::from("out/accuracy");
    let mut only: Option<String> = None;
    let mut counts: Option<Vec<usize>> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--small" => small = true,
            "--doc" => doc = true,
            "--out" => out = PathBuf::from(args.next().ok_or(USAGE)?),
            "--case" => only = Some(args.next().ok_or(USAGE)?),
            "--counts" => {
                let list = args.next().ok_or(USAGE)?;
                counts = Some(
                    list.split(',')
                        .map(|c| c.trim().parse::<usize>())
                        .collect::<Result<_, _>>()
                        .map_err(|e| format!("--counts {list}: {e}"))?,
                );
            }
            "--subdivisions" => {
                let n = args.next().ok_or(USAGE)?;
                let n = n
                    .parse::<u32>()
                    .map_err(|e| format!("--subdivisions {n}: {e}"))?;
                SUBDIVISIONS.store(n, std::sync::atomic::Ordering::Relaxed);
            }
            _ => return Err(USAGE.into()),
        }
    }
    let sizes = if small {
        Sizes {
            texels: 64,
            counts: vec![10_000, 100_000],
            top: 400_000,
        }
    } else {
        Sizes {
            texels: 256,
            counts: vec![10_000, 100_000, 1_000_000, 10_000_000],
            top: 16_000_000,
        }
    };
    let mut sizes = sizes;
    let custom = counts.is_some();
    if let Some(c) = counts {
        sizes.counts = c;
    }
    std::fs::create_dir_all(&out)?;
    let threads = rayon::current_num_threads();
    println!(
        "accuracy: {} x {} texels, {threads} threads",
        sizes.texels, sizes.texels
    );
    let mut rows = Vec::new();
    let mut cases = Vec::new();
    for case in cases_for(&sizes)? {
        if only.as_ref().is_some_and(|o| o != case.name) {
            continue;
        }
        println!("\n{}: {}", case.name, case.what);
        let reference = match &case.exact {
            Some(e) => e.clone(),
            None => Vec::new(),
        };
        let mut own_reference: Vec<Option<Vec<f64>>> = vec![None; ESTIMATORS.len()];
        if case.exact.is_none() {
            for (e, _) in ESTIMATORS.iter().enumerate() {
                let top = if ESTIMATORS[e].0 == Estimator::Beams {
                    sizes.top.min(BEAM_MOST_CELLS)
                } else {
                    sizes.top
                };
                own_reference[e] = Some(run(&case, e, top, sizes.texels)?.0);
            }
        }
        let mut counts = sizes.counts.clone();
        if !custom && case.exact.is_some() && case.name == "pool-down" {
            counts.push(sizes.top);
        }
        for &n in &counts {
            for (e, (estimator, label)) in ESTIMATORS.iter().enumerate() {
                // Beams stop at their most cells; against their own reference, below it.
                let most = if case.exact.is_some() {
                    BEAM_MOST_CELLS
                } else {
                    BEAM_MOST_CELLS - 1
                };
                if *estimator == Estimator::Beams && n > most {
                    continue;
                }
                let (texture, seconds, energy) = run(&case, e, n, sizes.texels)?;
                let exact = own_reference[e].as_ref().unwrap_or(&reference);
                let rms = relative_rms(&texture, exact);
                let rms_blocks = relative_rms(
                    &blocks(&texture, sizes.texels as usize),
                    &blocks(exact, sizes.texels as usize),
                );
                let exact_energy = case
                    .exact
                    .as_ref()
                    .map(|x| texture.iter().sum::<f64>() / x.iter().sum::<f64>());
                println!(
                    "  {label:<24} {n:>10} photons {:>9.1} ms  rms {:>9}  4x4 {:>9}  energy {:.5}  vs exact {}",
                    seconds * 1e3,
                    percent(rms),
                    percent(rms_blocks),
                    energy,
                    exact_energy.map_or("-".to_string(), |x| format!("{x:.5}"))
                );
                rows.push(Row {
                    case: case.name,
                    estimator: e,
                    photons: n,
                    seconds,
                    rms,
                    rms_blocks,
                    energy,
                    exact_energy,
                });
            }
        }
        cases.push((case.name, case.what.clone(), case.exact.is_some()));
    }
    let report = report(&sizes, &rows, &cases, threads);
    std::fs::write(out.join("ACCURACY.md"), &report)?;
    plots(&rows, &cases, &out)?;
    if doc {
        std::fs::write("docs/ACCURACY.md", &report)?;
        plots(&rows, &cases, std::path::Path::new("docs/images"))?;
        println!("\nwrote docs/ACCURACY.md and docs/images/accuracy_*.png");
    }
    println!("\n{}", verdict(&rows, &sizes));
    Ok(())
}

/// The scenes of the study.
fn cases_for(s: &Sizes) -> caustics::Result<Vec<Case>> {
    let mut cases = Vec::new();
    for (name, degrees) in [("flat-0", 0.0f32), ("flat-40", 40.0), ("flat-70", 70.0)] {
        let d = light_direction(degrees);
        let mut scene = Scene::new();
        let half = Vec2::splat(common::HALF);
        let water = scene.add_object(surfaces::rectangle(
            -half,
            half,
            common::LEVEL,
            Material::refractive(IOR)?,
        )?);
        let floor = scene.add_object(surfaces::rectangle(-half, half, 0.0, Material::receiver())?);
        scene.add_light(DirectionalLight::new(d, Vec3::splat(common::IRRADIANCE))?);
        let exact = exact::exact(&scene, water, floor, d, IOR, s.texels);
        cases.push(Case {
            name,
            what: format!("flat water 2 m over the floor, light {degrees} degrees from vertical"),
            scene,
            floor,
            normals: Normals::Flat,
            exact: Some(exact),
        });
    }
    {
        // One facet tilted 20 degrees about the y axis, 4 m x 4 m around 2 m above the floor,
        // light straight down: its refracted beam leans, and its footprint is the facet
        // projected along it.
        let tilt = 20.0f32.to_radians().tan();
        let z = |x: f32| common::LEVEL + x * tilt;
        let facet = caustics::scene::Object::new(
            vec![
                Vec3::new(-2.0, -2.0, z(-2.0)),
                Vec3::new(2.0, -2.0, z(2.0)),
                Vec3::new(2.0, 2.0, z(2.0)),
                Vec3::new(-2.0, 2.0, z(-2.0)),
            ],
            [[0u32, 1, 2, 3]],
            Material::refractive(IOR)?,
        )?;
        let mut scene = Scene::new();
        let water = scene.add_object(facet);
        let half = Vec2::splat(common::HALF);
        let floor = scene.add_object(surfaces::rectangle(-half, half, 0.0, Material::receiver())?);
        let d = light_direction(0.0);
        scene.add_light(DirectionalLight::new(d, Vec3::splat(common::IRRADIANCE))?);
        let exact = exact::exact(&scene, water, floor, d, IOR, s.texels);
        cases.push(Case {
            name: "facet-20",
            what: "a single 4 m x 4 m facet tilted 20 degrees, 2 m over the floor, light straight \
                   down: the refracted beam leans and lands on the facet's projection along it"
                .to_string(),
            scene,
            floor,
            normals: Normals::Flat,
            exact: Some(exact),
        });
    }
    for (name, degrees, normals) in [
        ("pool-down", 0.0f32, Normals::Flat),
        ("pool-oblique", 30.0, Normals::Flat),
        ("pool-smooth", 0.0, Normals::Interpolated),
    ] {
        let mut scene = Scene::new();
        let half = Vec2::splat(common::HALF);
        let surface =
            common::regular_water().mesh(64, 64, -half, half, 0.0, Material::refractive(IOR)?)?;
        let water = scene.add_object(surface);
        let floor = scene.add_object(surfaces::rectangle(-half, half, 0.0, Material::receiver())?);
        let d = light_direction(degrees);
        scene.add_light(DirectionalLight::new(d, Vec3::splat(common::IRRADIANCE))?);
        let exact = (normals == Normals::Flat)
            .then(|| exact::exact(&scene, water, floor, d, IOR, s.texels));
        cases.push(Case {
            name,
            what: match normals {
                Normals::Flat => format!(
                    "the faceted pool (64 x 64 quads, 8,192 flat triangles of the examples' \
                     Fournier-Reeves sea), light {degrees} degrees from vertical"
                ),
                _ => "the same pool with interpolated normals, light straight down; against \
                      each estimator's own result at the largest count"
                    .to_string(),
            },
            scene,
            floor,
            normals,
            exact,
        });
    }
    Ok(cases)
}

/// The light `degrees` from straight down, tilted towards +x.
fn light_direction(degrees: f32) -> Vec3 {
    let a = degrees.to_radians();
    Vec3::new(a.sin(), 0.0, -a.cos())
}

/// Traces, builds and bakes `case` with estimator `e` from `photons` photons (or beam cells): the
/// texture's radiance per texel, the seconds it took and the energy ratio.
fn run(
    case: &Case,
    e: usize,
    photons: usize,
    texels: u32,
) -> caustics::Result<(Vec<f64>, f64, f64)> {
    let estimator = ESTIMATORS[e].0;
    let options = TraceOptions::default()
        .photons(photons)
        .normals(case.normals);
    let beam_options = BeamOptions::default()
        .cells(photons)
        .subdivisions(SUBDIVISIONS.load(std::sync::atomic::Ordering::Relaxed));
    let bake = BakeOptions::default()
        .resolution(texels, texels)
        .estimator(estimator);
    let t = Instant::now();
    let (map, landed) = if estimator == Estimator::Beams {
        let traced = trace_beams(&case.scene, &options, &beam_options)?;
        let landed = f64::from(traced.stats.stored_power.x);
        (PhotonMap::build_beams(traced)?, landed)
    } else {
        let (photons, stats) = trace_photons(&case.scene, &options)?.into_parts();
        (PhotonMap::build(photons)?, f64::from(stats.stored_power.x))
    };
    let texture = bake_texture(&case.scene, case.floor, &map, &bake)?;
    let seconds = t.elapsed().as_secs_f64();
    let values: Vec<f64> = texture
        .image()
        .pixels()
        .map(|p| f64::from(p.0[0]))
        .collect();
    // The texture's integral: radiance x pi x texel area.
    let texel_area = (2.0 * f64::from(common::HALF)).powi(2) / f64::from(texels * texels);
    let integral: f64 = values.iter().sum::<f64>() * std::f64::consts::PI * texel_area;
    let energy = if landed > 0.0 { integral / landed } else { 0.0 };
    Ok((values, seconds, energy))
}

/// `sqrt(sum (a - b)^2 / sum b^2)`.
fn relative_rms(a: &[f64], b: &[f64]) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        num += (x - y) * (x - y);
        den += y * y;
    }
    (num / den.max(f64::MIN_POSITIVE)).sqrt()
}

/// The means of 4 x 4 blocks of an `n x n` texture.
fn blocks(t: &[f64], n: usize) -> Vec<f64> {
    let m = n / 4;
    let mut out = vec![0.0; m * m];
    for row in 0..m * 4 {
        for col in 0..m * 4 {
            out[(row / 4) * m + col / 4] += t[row * n + col] / 16.0;
        }
    }
    out
}

fn report(s: &Sizes, rows: &[Row], cases: &[(&str, String, bool)], threads: usize) -> String {
    let mut r = String::new();
    let _ = writeln!(r, "# Accuracy\n");
    let _ = writeln!(
        r,
        "Written by `cargo run --release --example accuracy -- --doc` ({threads} threads, \
         {t} x {t} texels). Each estimator's caustic texture of the floor is compared with the \
         exact texel-mean irradiance (as radiance of a white Lambertian floor): relative RMS \
         error `sqrt(sum (estimate - exact)^2 / sum exact^2)` over all texels, and over the means \
         of 4 x 4 texel blocks; energy is the texture's integral over the power that landed on \
         the floor (as traced), exact flux the texture's integral over the exact answer's (the \
         flux that truly lands: a trace that loses flux shows here, not in the energy); time is trace + photon map + bake, one run each. The photon count of `beams` \
         is the number of cells of the light's grid; beams stop at {most} cells (their own \
         reference, where a case has no exact answer, is taken there), past which a beam trace \
         of these cases passes `TraceOptions::MAX_BEAM_RAYS`.\n",
        t = s.texels,
        most = si_count(BEAM_MOST_CELLS),
    );
    let _ = writeln!(
        r,
        "The exact answer projects each water element's refracted beam (flux `E cos i A T`) onto the floor and clips it against every texel, with its own clipping code (`examples/accuracy.rs`).\n"
    );
    for (name, what, exact) in cases {
        let _ = writeln!(
            r,
            "## {name}\n\n{what}.{}\n",
            if *exact {
                ""
            } else {
                " No exact answer: the reference of each estimator is its own texture at the largest count."
            }
        );
        let _ = writeln!(
            r,
            "![relative RMS error against photons, {name}](images/accuracy_{name}.png)\n\n\
             ![the same over 4 x 4 texel blocks](images/accuracy_{name}_4x4.png)\n\n\
             ![relative RMS error against time](images/accuracy_{name}_time.png)\n"
        );
        let _ = writeln!(
            r,
            "| estimator | photons | time (ms) | RMS | RMS 4x4 | energy | exact flux |"
        );
        let _ = writeln!(r, "|---|---:|---:|---:|---:|---:|---:|");
        for row in rows.iter().filter(|x| x.case == *name) {
            let _ = writeln!(
                r,
                "| {} | {} | {:.1} | {} | {} | {:.5} | {} |",
                ESTIMATORS[row.estimator].1,
                thousands(row.photons),
                row.seconds * 1e3,
                percent(row.rms),
                percent(row.rms_blocks),
                row.energy,
                row.exact_energy
                    .map_or("-".to_string(), |x| format!("{x:.5}"))
            );
        }
        let _ = writeln!(r);
    }
    let _ = writeln!(r, "## Verdict\n\n{}", verdict(rows, s));
    let _ = writeln!(
        r,
        "\n## Reading it\n\n\
         - **Beams** are the least error for the time by a wide margin, on every case: each beam's \
           footprint is exact for flat elements, so the error is only what could not be split \
           exactly (the rim of the lit area), and it falls about tenfold per tenfold more cells. \
           `Estimator::Auto`, the default, therefore bakes beams wherever the photon map holds \
           them (`trace_beams`, `PhotonMap::build_beams`); for a map of photons alone it bakes the \
           k nearest with the farthest not counted, over the disc's area on the receiver, scaled \
           to the landed power: the paper's look at the paper's cost, unbiased in flux.\n\
         - **Fixed-k k-NN** (the paper's, the corrected one and the default) does not converge: \
           its error stays near 20% on the faceted pool from 1M to 16M photons, the noise of \
           `k = 16` photons and the blur of the disc across sharp caustic edges. The paper's and \
           the corrected one do not conserve energy either (the dim side of each edge gathers \
           from the bright side); the default is scaled to the landed power. On the smooth pool \
           an estimate at each texel's centre moves away from the texel mean as its disc \
           shrinks, where fold caustics run through texels; the footprint and the beams converge \
           to the mean.\n\
         - **Texel footprint** is unbiased for the texel mean, so it converges at the rate of \
           photon counting, `1 / sqrt(photons per texel)`; it conserves energy exactly and costs \
           one pass over the photons.\n"
    );
    r
}

/// The issue's targets judged from the rows.
fn verdict(rows: &[Row], s: &Sizes) -> String {
    let mut v = String::new();
    let million = s
        .counts
        .iter()
        .copied()
        .find(|&c| c >= 1_000_000)
        .unwrap_or(s.counts[s.counts.len() - 1]);
    let pct = |x: f64| {
        if x.is_finite() {
            percent(x)
        } else {
            "none in time".to_string()
        }
    };
    let _ = writeln!(
        v,
        "Time budget T: the paper's k-NN (k = 16) tracing and baking {} photons, in the same run.\n",
        thousands(million)
    );
    let _ = writeln!(v, "| case | estimator | best RMS within T | within 4 T |");
    let _ = writeln!(v, "|---|---|---:|---:|");
    for case in ["pool-down", "pool-oblique"] {
        let Some(budget) = rows
            .iter()
            .find(|r| r.case == case && r.estimator == 0 && r.photons == million)
            .map(|r| r.seconds)
        else {
            continue;
        };
        for (e, (_, label)) in ESTIMATORS.iter().enumerate() {
            let best_within = |limit: f64| {
                rows.iter()
                    .filter(|r| r.case == case && r.estimator == e && r.seconds <= limit)
                    .map(|r| r.rms)
                    .fold(f64::INFINITY, f64::min)
            };
            let _ = writeln!(
                v,
                "| {case} (T = {:.0} ms) | {label} | {} | {} |",
                budget * 1e3,
                pct(best_within(budget)),
                pct(best_within(4.0 * budget))
            );
        }
    }
    let _ = writeln!(
        v,
        "\n| estimator | worst energy error, all cases | worst exact-flux error, all cases | pool-down RMS by photon count | smooth pool: {} against the largest count |",
        thousands(million)
    );
    let _ = writeln!(v, "|---|---:|---:|---|---:|");
    for (e, (_, label)) in ESTIMATORS.iter().enumerate() {
        let energy = rows
            .iter()
            .filter(|r| r.estimator == e)
            .map(|r| (r.energy - 1.0).abs())
            .fold(0.0, f64::max);
        let exact_energy = rows
            .iter()
            .filter(|r| r.estimator == e)
            .filter_map(|r| r.exact_energy)
            .map(|x| (x - 1.0).abs())
            .fold(0.0, f64::max);
        let falling: Vec<String> = rows
            .iter()
            .filter(|r| r.case == "pool-down" && r.estimator == e)
            .map(|r| format!("{} {}", si_count(r.photons), pct(r.rms)))
            .collect();
        // Beams, whose own reference is at their most cells, at the most below it.
        let smooth = rows
            .iter()
            .filter(|r| r.case == "pool-smooth" && r.estimator == e && r.photons <= million)
            .max_by_key(|r| r.photons)
            .map_or("none in time".to_string(), |r| {
                if r.photons == million {
                    pct(r.rms)
                } else {
                    format!(
                        "{} ({} against {})",
                        pct(r.rms),
                        si_count(r.photons),
                        si_count(BEAM_MOST_CELLS)
                    )
                }
            });
        let _ = writeln!(
            v,
            "| {label} | {} | {} | {} | {} |",
            pct(energy),
            pct(exact_energy),
            falling.join(", "),
            smooth
        );
    }
    v
}

/// A fraction as a percentage with three significant digits (at least two decimals).
fn percent(x: f64) -> String {
    let p = x * 100.0;
    let decimals = if p > 0.0 {
        (2.0 - p.log10().floor()).clamp(2.0, 6.0) as usize
    } else {
        2
    };
    format!("{p:.decimals$}%")
}

/// `1e4` as `10k`, `1.6e7` as `16M`.
fn si_count(n: usize) -> String {
    if n >= 1_000_000 {
        format!("{}M", n as f64 / 1e6)
    } else {
        format!("{}k", n as f64 / 1e3)
    }
}

fn plots(
    rows: &[Row],
    cases: &[(&str, String, bool)],
    dir: &std::path::Path,
) -> Result<(), Box<dyn std::error::Error>> {
    std::fs::create_dir_all(dir)?;
    for (name, _, _) in cases {
        for blocks in [false, true] {
            let series = ESTIMATORS
                .iter()
                .enumerate()
                .map(|(e, (_, label))| plot::Series {
                    label: label.to_string(),
                    points: rows
                        .iter()
                        .filter(|r| r.case == *name && r.estimator == e)
                        .map(|r| (r.photons as f64, if blocks { r.rms_blocks } else { r.rms }))
                        .filter(|p| p.1 > 0.0)
                        .collect(),
                })
                .collect();
            let image = plot::draw(&plot::Plot {
                title: format!(
                    "Relative RMS error against photons: {name}{}",
                    if blocks { ", 4 x 4 texel blocks" } else { "" }
                ),
                x_label: "photons (beams: cells)".into(),
                y_label: "relative RMS error".into(),
                series,
                linear_guide: false,
            });
            let suffix = if blocks { "_4x4" } else { "" };
            image.save(dir.join(format!("accuracy_{name}{suffix}.png")))?;
        }
        let series = ESTIMATORS
            .iter()
            .enumerate()
            .map(|(e, (_, label))| plot::Series {
                label: label.to_string(),
                points: rows
                    .iter()
                    .filter(|r| r.case == *name && r.estimator == e && r.rms > 0.0)
                    .map(|r| (r.seconds, r.rms))
                    .collect(),
            })
            .collect();
        let image = plot::draw(&plot::Plot {
            title: format!("Relative RMS error against time: {name}"),
            x_label: "trace + photon map + bake (s)".into(),
            y_label: "relative RMS error".into(),
            series,
            linear_guide: false,
        });
        image.save(dir.join(format!("accuracy_{name}_time.png")))?;
    }
    Ok(())
}
