//! The rows on the crate's structures: the closest-hit cost per ray of its hierarchies against
//! obvhs's and Embree's (through `benches/embree.py`, when Python has `embreex`) on the same rays
//! (a glass icosphere, a soup of glass shards), and the share of the structure builds in a trace
//! of 2.1M triangles.

use std::hint::black_box;
use std::time::Instant;

use caustics::trace::{Acceleration, PhotonTrace, TraceOptions, trace_photons};

use caustics_benches::kernels::{Setup, TwoLevel, count, obvhs_hit, our_hit};
use caustics_examples as common;

use crate::embree::{self, EmbreeRun, ExportSet};
use crate::sizes::{Sizes, best, note};

/// Rounds of the per-ray rows per repetition asked for: a pass over one ray set is short, so
/// more of them are needed than of the long measurements for the shortest to be little
/// disturbed by other processes.
pub const ROUNDS_PER_REP: usize = 5;

/// The closest-hit cost of each structure over one ray set of one scene.
pub struct KernelRow {
    pub scene: &'static str,
    /// Triangles of the glass (the floor is one more element).
    pub triangles: usize,
    /// `first` or `refracted`.
    pub set: &'static str,
    pub rays: usize,
    /// Rays that hit something (by `Bvh`; every structure's count is asserted equal).
    pub hits: usize,
    /// Rays whose hit by `TwoLevel`, obvhs `CwBvh`, obvhs `Bvh2` differs from `Bvh`'s.
    pub disagreements: [usize; 3],
    /// The shortest pass over the rays, one thread: `Bvh`, `TwoLevel`, `CwBvh`, `Bvh2`.
    pub times: [f64; 4],
    /// Embree's figures on the same rays, or why there are none.
    pub embree: Result<EmbreeRun, String>,
}

impl KernelRow {
    /// Seconds per ray of structure `i` (the order of `times`).
    pub fn per_ray(&self, i: usize) -> f64 {
        self.times[i] / self.rays as f64
    }

    /// The slower of the crate's two structures against Embree, or against the faster of
    /// obvhs's where Embree did not run.
    pub fn ratio(&self) -> f64 {
        self.times[0].max(self.times[1]) / self.reference_time()
    }

    /// What the crate's structures are judged against: Embree's time, else the faster of
    /// obvhs's.
    pub fn reference_time(&self) -> f64 {
        self.embree
            .as_ref()
            .map_or_else(|_| self.times[2].min(self.times[3]), |e| e.time)
    }
}

/// Photon traces through the glass icosphere on one thread, by how Fresnel reflections are
/// followed: off (`reflections(0)`), the default (one, small ones by roulette) and every one
/// split (`reflection_roulette(0.0)`).
pub struct SphereTrace {
    pub triangles: usize,
    pub emitted: usize,
    /// The shortest trace of each, in that order.
    pub times: [f64; 3],
    /// Paths split off, in that order.
    pub branches: [usize; 3],
}

/// [`SphereTrace`] at `s`'s sizes, the three traces taking turns within each repetition.
pub fn sphere_trace(s: &Sizes, reps: usize) -> caustics::Result<SphereTrace> {
    note("glass icosphere: photon traces on one thread, reflections off, default and split");
    let (scene, ids) = caustics_benches::kernels::icosphere(s.sphere_subdivisions);
    let triangles = scene.objects()[ids[0].index()].elements().len();
    let base = TraceOptions::default().photons(s.sphere_photons);
    let options = [base.reflections(0), base, base.reflection_roulette(0.0)];
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a thread pool of one thread");
    let mut times = [f64::INFINITY; 3];
    let (mut branches, mut emitted) = ([0; 3], 0);
    for _ in 0..reps {
        for (k, o) in options.iter().enumerate() {
            let (t, r) = pool.install(|| {
                best(
                    1,
                    || (),
                    |()| trace_photons(&scene, o).map(PhotonTrace::into_parts),
                )
            });
            let stats = r?.1;
            times[k] = times[k].min(t);
            branches[k] = stats.branches;
            emitted = stats.emitted;
        }
    }
    Ok(SphereTrace {
        triangles,
        emitted,
        times,
        branches,
    })
}

/// The large trace and its builds.
pub struct LargeRun {
    pub quads: u32,
    /// The water's triangles.
    pub triangles: usize,
    /// `TwoLevel::build` alone: the scene structure every trace builds once.
    pub build: f64,
    /// Photons emitted by the trace of few photons and by the full one.
    pub few_emitted: usize,
    pub emitted: usize,
    /// Traces of few and of all the photons, `Acceleration::Auto` and `Acceleration::PerLight`.
    pub auto: [f64; 2],
    pub per_light: [f64; 2],
}

/// The per-ray rows of one scene (`ids` its objects, the glass first; `ior` the glass's index),
/// one per ray set: every structure's pass over the set timed on one thread, the structures
/// taking turns within each of `ROUNDS_PER_REP * reps` rounds so that a change in the machine's
/// load reaches all of them alike; the shortest pass of each counts. Then, if `with_embree`,
/// Embree's passes over the same rays (`embree.rs`), as many, in a process of their own.
pub fn kernel_rows(
    name: &'static str,
    (scene, ids): (caustics::scene::Scene, Vec<caustics::scene::ObjectId>),
    ior: f32,
    rays: usize,
    reps: usize,
    with_embree: bool,
) -> Vec<KernelRow> {
    note(&format!("{name}: build the structures and the rays"));
    let setup = Setup::new(scene, &ids, ior, rays);
    let triangles = setup.scene.objects()[ids[0].index()].elements().len();
    let mut rows = Vec::new();
    let mut references = Vec::new();
    for (set, rays) in setup.sets() {
        note(&format!(
            "{name}, {set} rays: check the hits, then time each structure"
        ));
        let (reference, disagreements) = setup.disagreements(name, rays);
        let hits = reference.iter().filter(|h| h.is_some()).count();
        let s = &setup.scene;
        let passes: [&dyn Fn() -> usize; 4] = [
            &|| count(rays, |q| our_hit(&setup.bvh, s, q)),
            &|| count(rays, |q| our_hit(&setup.two, s, q)),
            &|| count(rays, |q| obvhs_hit(&setup.cw, &setup.elements, s, q)),
            &|| count(rays, |q| obvhs_hit(&setup.b2, &setup.elements, s, q)),
        ];
        let mut times = [f64::INFINITY; 4];
        for _ in 0..ROUNDS_PER_REP * reps {
            for (pass, time) in passes.iter().zip(&mut times) {
                let t = Instant::now();
                let n = black_box(pass());
                *time = time.min(t.elapsed().as_secs_f64());
                assert_eq!(
                    n, hits,
                    "{name}, {set} rays: a structure's hit count differs"
                );
            }
        }
        rows.push(KernelRow {
            scene: name,
            triangles,
            set,
            rays: rays.len(),
            hits,
            disagreements,
            times,
            embree: Err(embree::UNAVAILABLE.into()),
        });
        references.push(reference);
    }
    if with_embree {
        note(&format!(
            "{name}: Embree on the same rays (benches/embree.py)"
        ));
        let sets: Vec<_> = setup
            .sets()
            .into_iter()
            .zip(&references)
            .map(|((set, rays), reference)| (set, rays, reference.as_slice()))
            .collect();
        let runs = embree_runs(name, &setup, &sets, ROUNDS_PER_REP * reps);
        for row in &mut rows {
            row.embree = match &runs {
                Ok(runs) => runs
                    .iter()
                    .find(|(set, _)| set == row.set)
                    .map(|(_, run)| run.clone())
                    .ok_or(format!("benches/embree.py gave no line for {}", row.set)),
                Err(e) => Err(e.clone()),
            };
        }
    }
    rows
}

/// Embree's figures on `sets` of `setup` (`name` its scene), through an export to
/// [`embree::export_dir`].
fn embree_runs(
    name: &str,
    setup: &Setup,
    sets: &[ExportSet],
    passes: usize,
) -> Result<Vec<(String, EmbreeRun)>, String> {
    let (dir, remove) = embree::export_dir(name);
    let result = embree::export(&dir, setup, sets)
        .map_err(|e| format!("exporting to {}: {e}", dir.display()))
        .and_then(|()| embree::run(&dir, passes));
    if remove {
        let _ = std::fs::remove_dir_all(&dir);
    }
    result
}

/// The large row: `s.large_photons` photons through the pool's water tessellated with
/// `s.large_quads` quads a side, and what of it the builds take.
pub fn large(s: &Sizes, reps: usize) -> caustics::Result<LargeRun> {
    note(&format!(
        "{0} x {0} quads: the water and the scene structure",
        s.large_quads
    ));
    let pool = common::pool(&common::regular_water(), s.large_quads, 0.0, 16)?;
    let scene = &pool.scene;
    let (build, _) = best(reps, || (), |()| TwoLevel::build(scene));
    let trace = |photons: usize, acceleration: Acceleration| -> caustics::Result<(f64, usize)> {
        let options = TraceOptions::default()
            .photons(photons)
            .acceleration(acceleration);
        let (t, r) = best(
            reps,
            || (),
            |()| trace_photons(scene, &options).map(PhotonTrace::into_parts),
        );
        Ok((t, r?.1.emitted))
    };
    let mut times = [[0.0; 2]; 2];
    let mut emitted = [0; 2];
    for (a, acceleration) in [Acceleration::Auto, Acceleration::PerLight]
        .into_iter()
        .enumerate()
    {
        for (p, photons) in [s.few_photons, s.large_photons].into_iter().enumerate() {
            note(&format!(
                "{} quads: trace {photons} photons, {acceleration:?}",
                s.large_quads
            ));
            let (t, e) = trace(photons, acceleration)?;
            times[a][p] = t;
            emitted[p] = e;
        }
    }
    Ok(LargeRun {
        quads: s.large_quads,
        triangles: pool.triangles,
        build,
        few_emitted: emitted[0],
        emitted: emitted[1],
        auto: times[0],
        per_light: times[1],
    })
}
