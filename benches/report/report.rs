//! The report of one run: the table, the issue's targets judged by the numbers measured, the plots
//! and `PERFORMANCE.md`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use caustics_examples::plot::{self, Plot, Series};
use caustics_examples::thousands;

use crate::bvh_rows::{KernelRow, LargeRun, ROUNDS_PER_REP};
use crate::sizes::{DEFAULT_REPS, Sizes};

/// One size of a sweep and the times measured there, seconds.
pub struct SweepPoint {
    pub x: f64,
    pub times: Vec<f64>,
}

/// Everything measured, times in seconds.
#[derive(Default)]
pub struct Run {
    /// Whether the pool's rows (every field up to `lights`) were measured.
    pub pool: bool,
    pub triangles: usize,
    /// Photons emitted and stored at the main size.
    pub emitted: usize,
    pub stored: usize,
    pub trace: f64,
    pub build: f64,
    pub bake: f64,
    /// The same bake gathering texel by texel (`BakeOptions::coherent(false)`).
    pub bake_per_texel: f64,
    /// The fixed-radius splat estimator at the same size.
    pub bake_splat: f64,
    pub build_bake: f64,
    pub pipeline: f64,
    pub queries: usize,
    pub query_time: f64,
    pub bytes_per_photon: f64,
    pub kd_tree: f64,
    /// Fraction of texels where the baseline matches the bake within 0.1%, and the largest
    /// distance from the texture's border of those where it does not.
    pub kd_tree_agree: (f64, Option<usize>),
    pub scan_texels: usize,
    pub scan_time: f64,
    /// The scan's time scaled linearly to every texel.
    pub scan_scaled: f64,
    pub scan_agree: (f64, Option<usize>),
    pub brute_emitted: usize,
    pub brute_time: f64,
    /// Trace, build, bake against photons emitted.
    pub photons: Vec<SweepPoint>,
    /// Bake, 3D kd-tree against texels.
    pub texels: Vec<SweepPoint>,
    /// BVH trace at the main photon count against triangles.
    pub elements: Vec<SweepPoint>,
    /// Brute-force trace, scaled to the main photon count, against triangles.
    pub brute: Vec<SweepPoint>,
    /// The 1-minute load average before and after the run (`/proc/loadavg`).
    pub load: (Option<String>, Option<String>),
    /// Many lights of few photons each.
    pub lights: Vec<LightsPoint>,
    /// The per-ray rows, one per scene and ray set.
    pub kernels: Vec<KernelRow>,
    /// The 2.1M-triangle row.
    pub large: Option<LargeRun>,
    /// Photon traces through the glass icosphere by how reflections are followed.
    pub sphere_trace: Option<crate::bvh_rows::SphereTrace>,
    /// The main job on beams (`beams.rs`).
    pub beams: Option<crate::beams::BeamsRun>,
}

/// One row of the many-lights measurement.
#[derive(Clone, Copy, Debug, Default)]
pub struct LightsPoint {
    pub lights: usize,
    pub emitted: usize,
    /// The trace alone, and trace + build + bake.
    pub trace: f64,
    pub job: f64,
}

/// The 1-minute load average, if the system reports it.
pub fn load_average() -> Option<String> {
    let s = std::fs::read_to_string("/proc/loadavg").ok()?;
    s.split_whitespace().next().map(str::to_string)
}

pub struct Report<'a> {
    s: &'a Sizes,
    reps: usize,
    run: Run,
}

/// One of the issue's targets: what it asks, what was measured, and whether it is met (`None`
/// when the run's sizes are not the issue's).
struct Target {
    goal: String,
    measured: String,
    met: Option<bool>,
}

/// Least-squares slope of `ln t` against `ln x`: the exponent `a` of `t ~ x^a`.
fn exponent(points: &[SweepPoint], series: usize) -> f64 {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .map(|p| (p.x.ln(), p.times[series].ln()))
        .collect();
    let n = pts.len() as f64;
    let (mx, my) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    sxy / sxx
}

/// Seconds as milliseconds, to about three significant figures.
fn ms(secs: f64) -> String {
    let m = secs * 1e3;
    if m < 10.0 {
        format!("{m:.2} ms")
    } else if m < 1000.0 {
        format!("{m:.1} ms")
    } else if m < 60_000.0 {
        format!("{} ms", thousands(m.round() as usize))
    } else {
        format!(
            "{} ms ({:.1} min)",
            thousands(m.round() as usize),
            m / 60_000.0
        )
    }
}

/// A rate with an SI prefix: `12.3 M photons/s`.
fn rate(per_second: f64, unit: &str) -> String {
    let (v, p) = if per_second >= 1e9 {
        (per_second / 1e9, "G")
    } else if per_second >= 1e6 {
        (per_second / 1e6, "M")
    } else if per_second >= 1e3 {
        (per_second / 1e3, "k")
    } else {
        (per_second, "")
    };
    let digits = if v >= 100.0 {
        0
    } else if v >= 10.0 {
        1
    } else {
        2
    };
    let p = if p.is_empty() {
        String::new()
    } else {
        format!("{p} ")
    };
    format!("{v:.digits$} {p}{unit}/s")
}

fn ratio(r: f64) -> String {
    if r >= 100.0 {
        format!("{}x", thousands(r.round() as usize))
    } else {
        format!("{r:.1}x")
    }
}

fn cpu_model() -> Option<String> {
    let info = std::fs::read_to_string("/proc/cpuinfo").ok()?;
    info.lines()
        .find(|l| l.starts_with("model name"))
        .and_then(|l| l.split_once(':'))
        .map(|(_, v)| v.trim().to_string())
}

impl<'a> Report<'a> {
    pub fn new(s: &'a Sizes, reps: usize, run: Run) -> Self {
        Self { s, reps, run }
    }

    /// Whether the pool's rows were measured (the plots and the report need them).
    pub fn has_pool(&self) -> bool {
        self.run.pool
    }

    /// The table of the run, in Markdown.
    pub fn table(&self) -> String {
        let (s, r) = (self.s, &self.run);
        let texels = (s.texels * s.texels) as usize;
        let tex = format!("{0} x {0}", s.texels);
        let scaled_brute = r.brute_time * r.emitted as f64 / r.brute_emitted as f64;
        let pool_rows: Vec<[String; 5]> = vec![
            [
                "trace (default `Acceleration::Auto`: first hits from a grid over the light's \
                 emission plane, then a grid over the water and an SAH BVH for the rest)"
                    .into(),
                format!(
                    "{} photons ({} stored), {} triangles",
                    thousands(r.emitted),
                    thousands(r.stored),
                    thousands(r.triangles)
                ),
                ms(r.trace),
                rate(r.emitted as f64 / r.trace, "photons"),
                format!("{} vs brute force", ratio(scaled_brute / r.trace)),
            ],
            [
                "trace, brute force (the paper's: every ray against every element)".into(),
                format!(
                    "{} photons timed ({}), **scaled linearly** to {}",
                    thousands(r.brute_emitted),
                    ms(r.brute_time),
                    thousands(r.emitted)
                ),
                ms(scaled_brute),
                rate(r.brute_emitted as f64 / r.brute_time, "photons"),
                "1x".into(),
            ],
            [
                "photon-map build".into(),
                format!("{} photons", thousands(r.stored)),
                ms(r.build),
                rate(r.stored as f64 / r.build, "photons"),
                String::new(),
            ],
            [
                format!("k-NN query, k = {} (`PhotonMap::nearest_on`)", s.k),
                format!("{} texel centres, in parallel", thousands(r.queries)),
                ms(r.query_time),
                format!("{:.0} ns per query", r.query_time * 1e9 / r.queries as f64),
                String::new(),
            ],
            [
                format!("bake {tex}, k = {}", s.k),
                "from the built map".into(),
                ms(r.bake),
                rate(texels as f64 / r.bake, "texels"),
                String::new(),
            ],
            [
                format!("bake {tex}, k = {}, one query per texel (`coherent(false)`)", s.k),
                "from the built map, the same bits".into(),
                ms(r.bake_per_texel),
                rate(texels as f64 / r.bake_per_texel, "texels"),
                format!("tiles {} faster", ratio(r.bake_per_texel / r.bake)),
            ],
            [
                format!("bake {tex}, fixed-radius splat (`Estimator::Splat`)"),
                "from the built map".into(),
                ms(r.bake_splat),
                rate(texels as f64 / r.bake_splat, "texels"),
                String::new(),
            ],
            [
                "**build + bake**".into(),
                format!("{} photons to {tex} texels", thousands(r.stored)),
                ms(r.build_bake),
                rate(texels as f64 / r.build_bake, "texels"),
                format!(
                    "{} vs 3D kd-tree, {} vs linear scan",
                    ratio(r.kd_tree / r.build_bake),
                    ratio(r.scan_scaled / r.build_bake)
                ),
            ],
            [
                "per-texel queries on a 3D kd-tree (kiddo `ImmutableKdTree<f32, 3>`), build + queries"
                    .into(),
                format!("{} photons to {tex} texels", thousands(r.stored)),
                ms(r.kd_tree),
                rate(texels as f64 / r.kd_tree, "texels"),
                "1x".into(),
            ],
            [
                "linear scan (the paper's: every photon for each texel)".into(),
                format!(
                    "{} texels timed ({}), **scaled linearly** to {}",
                    thousands(r.scan_texels),
                    ms(r.scan_time),
                    thousands(texels)
                ),
                ms(r.scan_scaled),
                rate(r.scan_texels as f64 / r.scan_time, "texels"),
                String::new(),
            ],
            [
                "**trace + build + bake**".into(),
                format!("{} photons, {tex} texels", thousands(r.emitted)),
                ms(r.pipeline),
                rate(r.emitted as f64 / r.pipeline, "photons"),
                String::new(),
            ],
            [
                "memory: photon map with its trees (`heap_bytes() / len()`)".into(),
                format!("{} photons", thousands(r.stored)),
                String::new(),
                format!("{:.1} bytes per photon", r.bytes_per_photon),
                String::new(),
            ],
        ];
        let one = r.lights.first().copied().unwrap_or_default();
        let mut rows = if r.pool { pool_rows } else { Vec::new() };
        for l in &r.lights {
            for (what, time, base) in [
                ("trace", l.trace, one.trace),
                ("trace + build + bake", l.job, one.job),
            ] {
                rows.push([
                    format!(
                        "{} light{}, {what}",
                        l.lights,
                        if l.lights == 1 { "" } else { "s" }
                    ),
                    format!(
                        "{} photons ({} per light), {tex}",
                        thousands(l.emitted),
                        thousands(self.s.light_photons)
                    ),
                    ms(time),
                    rate(l.emitted as f64 / time, "photons"),
                    if l.lights == one.lights {
                        String::new()
                    } else {
                        format!("{:.1}x one light", time / base)
                    },
                ]);
            }
        }
        rows.extend(self.kernel_rows());
        rows.extend(self.large_rows());
        rows.extend(self.sphere_trace_rows());
        let mut t = String::from(
            "| measurement | size | time | throughput | speed-up |\n| --- | --- | ---: | ---: | --- |\n",
        );
        for row in rows {
            let _ = writeln!(t, "| {} |", row.join(" | "));
        }
        t
    }

    /// The per-ray rows: one per scene and ray set, the crate's `Bvh` timed, the others
    /// against it.
    fn kernel_rows(&self) -> Vec<[String; 5]> {
        let ns = |secs: f64| format!("{:.0} ns", secs * 1e9);
        self.run
            .kernels
            .iter()
            .flat_map(|k| {
                let set = if k.set == "first" {
                    "the light's first rays"
                } else {
                    "those rays refracted at their first hit"
                };
                let differ = if k.disagreements == [0; 3] {
                    "every structure's hits the same".to_string()
                } else {
                    format!(
                        "**hits differing from `Bvh`'s: `TwoLevel` {}, `CwBvh` {}, `Bvh2` {}**",
                        k.disagreements[0], k.disagreements[1], k.disagreements[2]
                    )
                };
                let ours = [
                    format!(
                        "closest hit, {}, {set}: `Bvh` (`TwoLevel`: {} per ray), one thread",
                        k.scene,
                        ns(k.per_ray(1))
                    ),
                    format!(
                        "{} rays ({} hit), {} glass triangles over a floor; {differ}",
                        thousands(k.rays),
                        thousands(k.hits),
                        thousands(k.triangles)
                    ),
                    ms(k.times[0]),
                    format!("{} per ray", ns(k.per_ray(0))),
                    format!(
                        "obvhs `CwBvh` {} per ray ({} ours), `Bvh2` {} ({})",
                        ns(k.per_ray(2)),
                        ratio(k.times[2] / k.times[0]),
                        ns(k.per_ray(3)),
                        ratio(k.times[3] / k.times[0])
                    ),
                ];
                let embree = k.embree.as_ref().ok().map(|e| {
                    let offset = if k.set == "first" {
                        String::new()
                    } else {
                        format!(", each started {:e} m along its direction", e.tnear)
                    };
                    [
                        format!(
                            "closest hit, {}, {set}: Embree (embreex, robust), one thread",
                            k.scene
                        ),
                        format!(
                            "the same {} rays ({} hit{offset}); hits differing from `Bvh`'s \
                             (element, or `t` beyond 1e-4 relative): {} ({} in element)",
                            thousands(e.rays),
                            thousands(e.hits),
                            e.mismatches,
                            e.element_mismatches
                        ),
                        ms(e.time),
                        format!("{} per ray", ns(e.time / e.rays as f64)),
                        format!(
                            "`Bvh` takes {:.2}x Embree's time, `TwoLevel` {:.2}x",
                            k.times[0] / e.time,
                            k.times[1] / e.time
                        ),
                    ]
                });
                std::iter::once(ours).chain(embree)
            })
            .collect()
    }

    /// The rows of the photon traces through the glass icosphere: reflections off, the default
    /// and every reflection split, each against the first.
    fn sphere_trace_rows(&self) -> Vec<[String; 5]> {
        let Some(t) = &self.run.sphere_trace else {
            return Vec::new();
        };
        let names = [
            "reflections off (`reflections(0)`)",
            "the default (one Fresnel reflection followed, small ones by roulette)",
            "every reflection split (`reflection_roulette(0.0)`)",
        ];
        names
            .iter()
            .enumerate()
            .map(|(k, name)| {
                [
                    format!("`trace_photons` through the glass icosphere, one thread: {name}"),
                    format!(
                        "{} photons, {} glass triangles over a floor; {} paths split off",
                        thousands(t.emitted),
                        thousands(t.triangles),
                        thousands(t.branches[k])
                    ),
                    ms(t.times[k]),
                    rate(t.emitted as f64 / t.times[k], "photons"),
                    if k == 0 {
                        String::new()
                    } else {
                        format!(
                            "{:.2}x the trace with reflections off",
                            t.times[k] / t.times[0]
                        )
                    },
                ]
            })
            .collect()
    }

    /// The 2.1M-triangle rows: the scene structure's build, and traces of few and of all the
    /// photons by both accelerations that build structures.
    fn large_rows(&self) -> Vec<[String; 5]> {
        let Some(l) = &self.run.large else {
            return Vec::new();
        };
        let size = |photons: usize| {
            format!(
                "{} photons, water of {2} x {2} quads ({} triangles)",
                thousands(photons),
                thousands(l.triangles),
                l.quads
            )
        };
        let mut rows = vec![[
            "scene structure build (`TwoLevel::build`: the water's grid, a BVH over the floor)"
                .into(),
            format!("{} triangles", thousands(l.triangles)),
            ms(l.build),
            rate(l.triangles as f64 / l.build, "triangles"),
            format!("{:.0}% of the default trace", 100.0 * l.build / l.auto[1]),
        ]];
        for (name, times) in [
            ("default `Acceleration::Auto`", l.auto),
            (
                "`Acceleration::PerLight` (the light's own structures too)",
                l.per_light,
            ),
        ] {
            rows.push([
                format!("trace, {name}, few photons: about its builds alone"),
                size(l.few_emitted),
                ms(times[0]),
                String::new(),
                format!("{:.0}% of its full trace", 100.0 * times[0] / times[1]),
            ]);
            rows.push([
                format!("trace, {name}"),
                size(l.emitted),
                ms(times[1]),
                rate(l.emitted as f64 / times[1], "photons"),
                if times[1] == l.auto[1] {
                    String::new()
                } else {
                    format!("{:.1}x the default's time", times[1] / l.auto[1])
                },
            ]);
        }
        rows
    }

    /// The targets of the rows on the crate's structures.
    fn structure_targets(&self) -> Vec<Target> {
        let (s, r) = (self.s, &self.run);
        let judge = |ok: bool| s.is_full().then_some(ok);
        let worst = r
            .kernels
            .iter()
            .max_by(|a, b| a.ratio().total_cmp(&b.ratio()));
        let with_embree = !r.kernels.is_empty() && r.kernels.iter().all(|k| k.embree.is_ok());
        let against = if with_embree {
            "here Embree itself, through embreex with the robust flag, on the same rays".to_string()
        } else {
            let why = r
                .kernels
                .iter()
                .find_map(|k| k.embree.as_ref().err())
                .map_or(crate::embree::UNAVAILABLE, String::as_str);
            format!("{why}: here the faster of obvhs's `CwBvh` and `Bvh2`")
        };
        let (mismatches, in_element) = r
            .kernels
            .iter()
            .filter_map(|k| k.embree.as_ref().ok())
            .fold((0, 0), |(m, e), k| {
                (m + k.mismatches, e + k.element_mismatches)
            });
        let kernels = Target {
            goal: format!(
                "closest hit per ray, glass icosphere of 81,920 triangles and 20,000 glass \
                 shards, first and refracted rays: the crate's `Bvh` and `TwoLevel` within 1.3x \
                 of a state-of-the-art kernel (Embree's robust one; {against})"
            ),
            measured: worst.map_or_else(
                || "not run".into(),
                |k| {
                    let all: Vec<String> = r
                        .kernels
                        .iter()
                        .map(|k| format!("{} {} {:.2}x", k.scene, k.set, k.ratio()))
                        .collect();
                    let embree = if with_embree {
                        format!(
                            "; Embree's hits differing from `Bvh`'s: {mismatches} \
                             ({in_element} in element)"
                        )
                    } else {
                        String::new()
                    };
                    format!(
                        "worst {:.2}x ({}, {} rays); {}{embree}",
                        k.ratio(),
                        k.scene,
                        k.set,
                        all.join(", ")
                    )
                },
            ),
            // Judged with both scenes' both sets only.
            met: (r.kernels.len() == 4)
                .then(|| {
                    judge(
                        r.kernels
                            .iter()
                            .all(|k| k.ratio() <= 1.3 && k.disagreements == [0; 3]),
                    )
                })
                .flatten(),
        };
        let large = Target {
            goal: "1M photons through 2.1M triangles: the structure builds (a trace of few \
                   photons) under 30% of the trace"
                .into(),
            measured: r.large.as_ref().map_or_else(
                || "not run".into(),
                |l| {
                    format!(
                        "{:.0}% ({} of {}; `TwoLevel::build` alone {})",
                        100.0 * l.auto[0] / l.auto[1],
                        ms(l.auto[0]),
                        ms(l.auto[1]),
                        ms(l.build)
                    )
                },
            ),
            met: r
                .large
                .as_ref()
                .and_then(|l| judge(l.auto[0] < 0.3 * l.auto[1])),
        };
        let reflected = Target {
            goal: "1M photons through the glass icosphere, one thread: the default trace (one \
                   Fresnel reflection followed) at most 1.15x the same trace with reflections off"
                .into(),
            measured: r.sphere_trace.as_ref().map_or_else(
                || "not run".into(),
                |t| {
                    format!(
                        "{:.2}x ({} against {}; every reflection split: {:.2}x)",
                        t.times[1] / t.times[0],
                        ms(t.times[1]),
                        ms(t.times[0]),
                        t.times[2] / t.times[0]
                    )
                },
            ),
            met: r
                .sphere_trace
                .as_ref()
                .and_then(|t| judge(t.times[1] <= 1.15 * t.times[0])),
        };
        vec![kernels, large, reflected]
    }

    fn targets(&self) -> Vec<Target> {
        let mut targets = if self.run.pool {
            self.pool_targets()
        } else {
            Vec::new()
        };
        targets.extend(self.structure_targets());
        if let Some(b) = &self.run.beams {
            targets.extend(
                b.targets(self.s.is_full())
                    .into_iter()
                    .map(|(goal, measured, met)| Target {
                        goal,
                        measured,
                        met,
                    }),
            );
        }
        targets
    }

    fn pool_targets(&self) -> Vec<Target> {
        let (s, r) = (self.s, &self.run);
        let judge = |ok: bool| s.is_full().then_some(ok);
        let e_trace = exponent(&r.photons, 0);
        let e_build = exponent(&r.photons, 1);
        let e_bake_photons = exponent(&r.photons, 2);
        let e_texels = exponent(&r.texels, 0);
        let e_elements = exponent(&r.elements, 0);
        let e_brute = exponent(&r.brute, 0);
        let speedup = r.kd_tree / r.build_bake;
        vec![
            Target {
                goal: "trace 1M photons through 32,768 triangles <= 100 ms".into(),
                measured: ms(r.trace),
                met: judge(r.trace <= 0.100),
            },
            Target {
                goal: "bake 512 x 512, k = 16, over 1M photons, tree build included, <= 150 ms"
                    .into(),
                measured: ms(r.build_bake),
                met: judge(r.build_bake <= 0.150),
            },
            Target {
                goal: "... and >= 5x faster than per-texel 3D kd-tree queries in the same run"
                    .into(),
                measured: format!(
                    "{} ({} against {})",
                    ratio(speedup),
                    ms(r.build_bake),
                    ms(r.kd_tree)
                ),
                met: judge(speedup >= 5.0),
            },
            Target {
                goal: "trace + build + bake <= 300 ms".into(),
                measured: ms(r.pipeline),
                met: judge(r.pipeline <= 0.300),
            },
            Target {
                goal: "100 lights x 10k photons, trace + build + bake, <= 20x one light".into(),
                measured: r
                    .lights
                    .iter()
                    .find(|l| l.lights == 100)
                    .zip(r.lights.first())
                    .map_or_else(
                        || "not run".into(),
                        |(l, one)| {
                            format!(
                                "{:.1}x ({} against {})",
                                l.job / one.job,
                                ms(l.job),
                                ms(one.job)
                            )
                        },
                    ),
                met: judge(
                    r.lights
                        .iter()
                        .find(|l| l.lights == 100)
                        .zip(r.lights.first())
                        .is_some_and(|(l, one)| l.job <= 20.0 * one.job),
                ),
            },
            Target {
                goal: "<= 40 bytes per stored photon, tree included".into(),
                measured: format!("{:.1} bytes", r.bytes_per_photon),
                met: judge(r.bytes_per_photon <= 40.0),
            },
            Target {
                goal: "time about linear in photons (fitted exponent of trace and build <= 1.15)"
                    .into(),
                measured: format!(
                    "trace {e_trace:.2}, build {e_build:.2} (bake at fixed texels {e_bake_photons:.2})"
                ),
                met: judge(e_trace <= 1.15 && e_build <= 1.15),
            },
            Target {
                goal: "time about linear in texels (fitted exponent of the bake <= 1.15)".into(),
                measured: format!("bake {e_texels:.2}"),
                met: judge(e_texels <= 1.15),
            },
            Target {
                goal:
                    "time far slower than linear in elements (fitted exponent of the trace <= 0.5)"
                        .into(),
                measured: format!("trace {e_elements:.2} (brute force {e_brute:.2})"),
                met: judge(e_elements <= 0.5),
            },
        ]
    }

    /// The beam rows, if measured.
    pub fn beams(&self) -> Option<&crate::beams::BeamsRun> {
        self.run.beams.as_ref()
    }

    /// One line per target, for the terminal.
    pub fn verdicts(&self) -> Vec<String> {
        self.targets()
            .into_iter()
            .map(|t| format!("{}: {} {}", verdict(t.met), t.goal, t.measured))
            .collect()
    }

    fn plots(&self) -> Vec<(&'static str, Plot)> {
        let r = &self.run;
        let series = |label: String, pts: &[SweepPoint], i: usize| Series {
            label,
            points: pts.iter().map(|p| (p.x, p.times[i])).collect(),
        };
        let tex = format!("{0}x{0}", self.s.texels);
        let photons = plot::si(self.s.photons as f64);
        vec![
            (
                "perf_photons.png",
                Plot {
                    title: format!(
                        "Time against photons ({} triangles)",
                        thousands(r.triangles)
                    ),
                    x_label: "photons emitted".into(),
                    y_label: "time (s)".into(),
                    series: vec![
                        series("trace".into(), &r.photons, 0),
                        series("photon-map build".into(), &r.photons, 1),
                        series(format!("bake {tex}"), &r.photons, 2),
                    ],
                    linear_guide: true,
                },
            ),
            (
                "perf_texels.png",
                Plot {
                    title: format!("Time against texels ({photons} photons, k = {})", self.s.k),
                    x_label: "texels".into(),
                    y_label: "time (s)".into(),
                    series: vec![
                        series("bake".into(), &r.texels, 0),
                        series(
                            "3D kd-tree per texel (build + queries)".into(),
                            &r.texels,
                            1,
                        ),
                    ],
                    linear_guide: true,
                },
            ),
            (
                "perf_elements.png",
                Plot {
                    title: format!("Tracing {photons} photons against elements"),
                    x_label: "triangles".into(),
                    y_label: "time (s)".into(),
                    series: vec![
                        series("BVH".into(), &r.elements, 0),
                        series(format!("brute force (scaled to {photons})"), &r.brute, 0),
                    ],
                    linear_guide: true,
                },
            ),
        ]
    }

    /// Writes the plots into `images` and the report to `doc`, linking the plots relative to it;
    /// returns the files written.
    pub fn write(&self, images: &Path, doc: &Path) -> std::io::Result<Vec<PathBuf>> {
        let mut written = Vec::new();
        for (file, p) in self.plots() {
            let path = images.join(file);
            plot::draw(&p)
                .save(&path)
                .map_err(|e| std::io::Error::other(format!("{}: {e}", path.display())))?;
            written.push(path);
        }
        if let Some(dir) = doc.parent() {
            std::fs::create_dir_all(dir)?;
        }
        let rel = relative(images, doc.parent().unwrap_or(Path::new(".")));
        std::fs::write(doc, self.markdown(&rel))?;
        written.push(doc.to_path_buf());
        Ok(written)
    }

    fn markdown(&self, images: &str) -> String {
        let (s, r) = (self.s, &self.run);
        let mut m = String::new();
        let mut command =
            String::from("cargo run --release -p caustics-benches --example bench -- --doc");
        if !s.is_full() {
            let _ = write!(command, " --{}", s.name);
        }
        if self.reps != DEFAULT_REPS {
            let _ = write!(command, " --reps {}", self.reps);
        }
        let _ = writeln!(m, "# Performance\n");
        let _ = writeln!(
            m,
            "Each stage's time at the sizes of the main job, against the paper's methods and against \
             per-texel queries on a 3D kd-tree, all measured in one run of `benches/report` \
             (sizes `{}`, best of {} repetitions). Regenerate this page and its plots with\n\n\
             ```sh\n{command}\n```\n",
            s.name, self.reps
        );
        if !s.is_full() {
            let _ = writeln!(
                m,
                "**These are the small sizes of a quick check, not the issue's**: the targets are \
                 not judged.\n"
            );
        }
        let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
        let _ = writeln!(m, "## Machine\n");
        let _ = writeln!(
            m,
            "- CPU: {}\n- cores available: {cores}\n- rayon threads: {}\n- load average (1 min) \
             before and after the run: {} and {}\n\nThe times are those of this machine as it was \
             during the run: other processes sharing its cores lengthen them, and best-of-{} only \
             partly removes that.\n",
            cpu_model().unwrap_or_else(|| "unknown (no /proc/cpuinfo)".into()),
            rayon::current_num_threads(),
            self.run.load.0.as_deref().unwrap_or("unknown"),
            self.run.load.1.as_deref().unwrap_or("unknown"),
            self.reps
        );
        let _ = writeln!(m, "## Results\n");
        let _ = writeln!(
            m,
            "The scene: the examples' pool, the regular Fournier-Reeves water (three Gerstner \
             trains) tessellated with {q} x {q} quads ({tri} triangles), index 1.33, 2 m over a \
             10 m x 10 m floor, a directional light of 1000 W/m² slightly off vertical. Tracing uses \
             `TraceOptions::default().photons({p})` (jittered grid, flat normals, the watertight \
             test, Fresnel on, the default accelerator: the light's first hits from a grid over its \
             emission plane, second hits past the water where its elements allow, a grid over the \
             water and an SAH BVH for the rest, all built inside the timed trace), the bake `BakeOptions::default().resolution({t}, {t})\
             .neighbours({k})`.\n",
            q = s.quads,
            tri = thousands(r.triangles),
            p = s.photons,
            t = s.texels,
            k = s.k
        );
        m.push_str(&self.table());
        let _ = write!(
            m,
            "\n- Times are wall-clock, the shortest of {reps} repetitions, with {threads} rayon \
             threads. A build is timed on a fresh copy of the photons (the copy is not timed).\n\
             - **Brute force** is the library's `Acceleration::BruteForce`, timed on {bp} photons \
             through the same {tri} triangles and scaled linearly to {p} photons (its cost per \
             photon does not depend on the photon count).\n\
             - **Linear scan**: for each of {st} texels spread evenly over the texture, every \
             photon of the floor is scanned for the {k} nearest; scaled linearly to all {texels} \
             texels. It gives the bake's estimate (the {k} photons' power, the farthest counted \
             half, times the Lambertian 1/π, over π r²), and matches the bake within 0.1% at \
             {sa}.\n\
             - **3D kd-tree**: one kiddo `ImmutableKdTree<f32, 3>` over all the photons' positions, \
             built and then queried (`nearest_n`, k = {k}) at each texel centre in parallel with \
             rayon, with the same estimate; it matches the bake within 0.1% at {ka}. The texel \
             centres are computed before timing; the bake's time includes its own.\n\
             - **k-NN query**: `PhotonMap::nearest_on(floor, x, {k}, f32::INFINITY)` at every \
             texel centre, in parallel; ns per query is the wall time divided by the queries.\n\
             - **Memory**: `PhotonMap::heap_bytes() / PhotonMap::len()`.\n",
            reps = self.reps,
            threads = rayon::current_num_threads(),
            bp = thousands(r.brute_emitted),
            tri = thousands(r.triangles),
            p = thousands(r.emitted),
            st = thousands(r.scan_texels),
            k = s.k,
            texels = thousands((s.texels * s.texels) as usize),
            sa = matching(r.scan_agree, "of the texels timed"),
            ka = matching(r.kd_tree_agree, "of the texels"),
        );
        m.push_str(&self.structure_notes());
        m.push('\n');
        if let Some(b) = &self.run.beams {
            m.push_str(&b.markdown());
            m.push('\n');
        }
        let _ = writeln!(m, "## Targets\n");
        let _ = writeln!(m, "| target | measured | met |\n| --- | --- | --- |");
        for t in self.targets() {
            let _ = writeln!(m, "| {} | {} | {} |", t.goal, t.measured, verdict(t.met));
        }
        let _ = writeln!(
            m,
            "\nThe exponents are least-squares slopes of log time against log size over the \
             sweeps below (1 is linear).\n"
        );
        let _ = writeln!(m, "## Scaling\n");
        let _ = writeln!(
            m,
            "![Time against photons]({images}/perf_photons.png)\n\n*Trace, build and bake \
             ({0} x {0} texels) at {1} photons through {2} triangles; the dashed line is linear.*\n",
            s.texels,
            list(
                &s.photon_sweep
                    .iter()
                    .map(|&n| thousands(n))
                    .collect::<Vec<_>>()
            ),
            thousands(r.triangles)
        );
        let _ = writeln!(
            m,
            "![Time against texels]({images}/perf_texels.png)\n\n*The bake and the 3D kd-tree \
             baseline at {} texels from the same {} photons.*\n",
            list(
                &s.texel_sweep
                    .iter()
                    .map(|&t| format!("{t}²"))
                    .collect::<Vec<_>>()
            ),
            thousands(r.stored)
        );
        let _ = writeln!(
            m,
            "![Time against elements]({images}/perf_elements.png)\n\n*Tracing {} photons through \
             water of {} quads with the BVH; brute force at {} quads, timed on fewer photons and \
             scaled linearly.*\n",
            thousands(r.emitted),
            list(
                &s.quad_sweep
                    .iter()
                    .map(|&q| format!("{q}²"))
                    .collect::<Vec<_>>()
            ),
            list(
                &s.brute_quads
                    .iter()
                    .map(|&q| format!("{q}²"))
                    .collect::<Vec<_>>()
            ),
        );
        let _ = writeln!(m, "The plotted times:\n");
        let sweep = |m: &mut String, head: &str, pts: &[SweepPoint], x: &dyn Fn(f64) -> String| {
            let cols = head.matches('|').count() - 1;
            let _ = writeln!(m, "{head}\n|{}", " ---: |".repeat(cols));
            for p in pts {
                let times: Vec<String> = p.times.iter().map(|&t| ms(t)).collect();
                let _ = writeln!(m, "| {} | {} |", x(p.x), times.join(" | "));
            }
            m.push('\n');
        };
        let count = |x: f64| thousands(x.round() as usize);
        sweep(
            &mut m,
            &format!(
                "| photons emitted | trace | build | bake {0} x {0} |",
                s.texels
            ),
            &r.photons,
            &count,
        );
        sweep(
            &mut m,
            "| texels | bake | 3D kd-tree (build + queries) |",
            &r.texels,
            &count,
        );
        sweep(&mut m, "| triangles | trace (BVH) |", &r.elements, &count);
        sweep(
            &mut m,
            &format!(
                "| triangles | trace (brute force, scaled to {} photons) |",
                thousands(r.emitted)
            ),
            &r.brute,
            &count,
        );
        let _ = writeln!(m, "## Reproduce\n");
        let _ = writeln!(
            m,
            "```sh\n\
             cargo run --release -p caustics-benches --example bench -- --doc     # this page and its plots\n\
             cargo run --release -p caustics-benches --example bench              # the table; plots into out/bench/\n\
             cargo run --release -p caustics-benches --example bench -- --reps 5  # best of 5\n\
             cargo run --release -p caustics-benches --example bench -- --small   # small sizes, seconds\n\
             cargo run --release -p caustics-benches --example bench -- --only sphere,soup,large  # those rows, printed\n\
             cargo bench -p caustics-benches                  # criterion, per stage and end to end\n\
             ```\n\n\
             The criterion benches (`benches/trace.rs`, `photon_map.rs`, `bake.rs`, \
             `pipeline.rs`) measure the same stages on the benches' own wavy height field, with \
             throughput per photon or texel."
        );
        m
    }
}

impl Report<'_> {
    /// How Embree was run on the per-ray rows' rays, or why it was not, and what the ratio
    /// judged compares.
    fn embree_note(&self) -> String {
        let r = &self.run;
        let failed = r.kernels.iter().find_map(|k| k.embree.as_ref().err());
        if let Some(why) = failed {
            return format!(
                "Embree: {why}; the ratio judged is the slower of ours against the faster of \
                 obvhs's."
            );
        }
        let tnear = r
            .kernels
            .iter()
            .filter_map(|k| k.embree.as_ref().ok())
            .map(|e| e.tnear)
            .fold(0.0, f64::max);
        format!(
            "Embree (embreex, `benches/embree.py`): one scene of every element of both \
             objects (the floor's quad as two triangles), built once with the robust flag \
             (`RTC_SCENE_FLAG_ROBUST`, `EmbreeScene(robust=True)`), untimed; embreex's `run` is \
             one sequential loop of `rtcIntersect1` over the rays (one thread), its own Python \
             process, after the crate's and obvhs's rounds, as many passes, the shortest \
             counting. Embree decides hits by its own triangle test, so its hits are compared \
             with `Bvh`'s (the same element, `t` within a relative 1e-4) and the differing ones \
             counted. `run` starts every ray at `tnear` 0 and Embree has no counterpart to the \
             crate's refusal of the element a ray leaves, so each refracted ray starts {tnear:e} m \
             along its direction (its `tfar` shortened alike, the offset added back to its \
             `t`). The ratio judged is the slower of ours against Embree."
        )
    }

    /// The notes on the rows on the crate's structures, as Markdown list items (empty if none
    /// was measured).
    fn structure_notes(&self) -> String {
        let (s, r) = (self.s, &self.run);
        let mut m = String::new();
        if !r.kernels.is_empty() {
            let _ = writeln!(
                m,
                "- **Closest hit per ray** (`benches/kernels.rs`, shared with \
                 `benches/obvhs.rs`): a closed glass icosphere (an icosahedron subdivided {sub} \
                 times, radius 1 m, index 1.5) and a soup of {shards} random glass shards \
                 (triangles with sides up to 0.3 m in a 4 m x 4 m x 2 m box, index 1.5), each over \
                 a 6 m x 6 m floor, lit obliquely. The rays: the light's jittered emission grid \
                 onto the glass (at most {rays}, the photons' first rays), and those refracted at \
                 their first hit on the glass (starting on it). Every structure decides hits by \
                 the crate's watertight element test with the crate's tie rule; before timing, \
                 each structure's hits are compared with `Bvh`'s (the same element, the same `t` \
                 bit for bit). Each structure's pass over a set runs on one thread, the \
                 structures taking turns within each of {rounds} rounds; the shortest pass counts, \
                 divided by the rays. Ours: `Bvh` (binned SAH, traversed as 8-wide nodes) and `TwoLevel` (the \
                 default's; one BVH here, no object being a height field). obvhs 0.4: `CwBvh` \
                 (compressed 8-wide) and `Bvh2`, both built by PLOC with reinsertion \
                 (`BvhBuildParams::medium_build`), their boxes padded as `Bvh` pads its box \
                 tests. Their leaves call the public `intersect_element_watertight`, which \
                 reads the object's element, index and position lists where ours read a packed \
                 per-element copy, so their element tests cost more than ours: that comparison \
                 favours the crate. {embree}",
                sub = s.sphere_subdivisions,
                shards = thousands(s.shards),
                rays = thousands(s.kernel_rays),
                rounds = ROUNDS_PER_REP * self.reps,
                embree = self.embree_note(),
            );
        }
        if let Some(t) = &r.sphere_trace {
            let _ = writeln!(
                m,
                "- **Photons through the glass icosphere**: `trace_photons` of {p} photons \
                 through the same icosphere on a pool of one thread, the structures built inside \
                 each trace; with reflections off, with the default (one Fresnel reflection \
                 followed, a part under half the photon's power by roulette, \
                 `TraceOptions::reflection_roulette`), and with every reflection split \
                 (`reflection_roulette(0.0)`), taking turns within each of {reps} repetitions, \
                 the shortest counting.",
                p = thousands(t.emitted),
                reps = self.reps,
            );
        }
        if let Some(l) = &r.large {
            let _ = writeln!(
                m,
                "- **{tri} triangles**: the pool above with its water tessellated with \
                 {q} x {q} quads. A trace builds its structures inside the timed call: the \
                 scene's `TwoLevel` once, and for a directional light whose photons are many \
                 against the scene's elements (always, with `Acceleration::PerLight`) the \
                 light's own first-hit grid and second-hit shortcut. The public API times no \
                 build apart, so the builds are measured as a trace of {few} photons (its \
                 tracing is a small part of it) and `TwoLevel::build` on its own; the target \
                 compares the default's trace of {few} photons with its trace of {p}.",
                tri = thousands(l.triangles),
                q = l.quads,
                few = thousands(l.few_emitted),
                p = thousands(l.emitted),
            );
        }
        m
    }
}

/// `99.2% of the texels (the others at most 2 texels in from the texture's border)`.
fn matching((fraction, worst): (f64, Option<usize>), of: &str) -> String {
    let mut s = format!("{:.1}% {of}", fraction * 100.0);
    match worst {
        None => {}
        Some(0) => s.push_str(" (the others all on the texture's outermost texels)"),
        Some(d) => {
            let _ = write!(
                s,
                " (the others at most {d} texel{} in from the texture's border, where fewer \
                 than k photons lie within the bake's reach, `BakeOptions::max_radius`, which \
                 the baseline does not apply)",
                if d == 1 { "" } else { "s" }
            );
        }
    }
    s
}

fn verdict(met: Option<bool>) -> &'static str {
    match met {
        Some(true) => "met",
        Some(false) => "**not met**",
        None => "not judged",
    }
}

/// `a, b and c`.
fn list(items: &[String]) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => format!("{} and {last}", init.join(", ")),
    }
}

/// `images` relative to `base`, for the links in the report (same folder or a subfolder).
fn relative(images: &Path, base: &Path) -> String {
    match images.strip_prefix(base) {
        Ok(p) if p.as_os_str().is_empty() => ".".into(),
        Ok(p) => p.display().to_string(),
        Err(_) => images.display().to_string(),
    }
}
