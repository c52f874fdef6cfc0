//! The main job on beams: the pool example's own sizes and the scenes, each traced as
//! beams from the elements and baked exactly, with the photon pipeline beside it, and each
//! result's error against an exact answer or a converged reference.
//!
//! - the pool example's job: its water (256 x 256 quads, smooth normals), a 512 x 512 texture;
//! - the 128 x 128-quad pool with flat normals, against the exact texel-mean irradiance
//!   (`examples/common/exact.rs`), and its landed flux against the exact answer's;
//! - the same pool with smooth normals, against a reference of 16 times as many cells started
//!   from the grid, subdivided 4 times;
//! - the 128 x 128-quad flat pool under a point light, a smooth spot and a hard-edged spot,
//!   against a converged reference (`examples/common/exact.rs`'s `lamp`), with the sun's job at
//!   the same cells beside them;
//! - glass on a table (`examples/common/glassware.rs`: a lathed wine glass and a tumbler of water,
//!   smooth normals, a sun and a spot lamp), the table's lightmap from beams and from photons
//!   against a converged photon reference (each photon counted in its texel), in 8 x 8 blocks
//!   of texels;
//! - the moving pool re-baked frame by frame at `examples/animate`'s sizes;
//! - closed glass spheres of 5,120 and 81,920 triangles (index 1.5, total internal reflection
//!   inside), against their own reference with 2 more subdivisions.

use std::time::Instant;

use caustics::bake::{BakeOptions, Baker, CausticTexture, Estimator, bake_texture};
use caustics::photon_map::PhotonMap;
use caustics::scene::{DirectionalLight, Light, Material, ObjectId, PointLight, Scene, SpotLight};
use caustics::trace::{BeamOptions, BeamStart, Normals, TraceOptions, trace_beams, trace_photons};
use caustics_benches::kernels;
use caustics_examples::{self as common, exact};
use glam::{Vec2, Vec3};

use crate::sizes::Sizes;

/// One measured job: its time by stage (best of the repetitions), what it traced, and its error.
pub struct BeamRow {
    pub what: String,
    pub size: String,
    /// Trace, photon map, bake (s).
    pub stages: [f64; 3],
    pub rays: usize,
    pub stored: usize,
    /// Relative RMS error against `against`, if measured.
    pub rms: Option<f64>,
    pub against: &'static str,
}

impl BeamRow {
    pub fn total(&self) -> f64 {
        self.stages.iter().sum()
    }
}

/// What the beam rows measured.
#[derive(Default)]
pub struct BeamsRun {
    pub rows: Vec<BeamRow>,
    /// The 128-quad flat pool's landed flux over the exact answer's, by cell count.
    pub flux: Vec<(usize, f64)>,
    /// Frames of the moving pool re-baked, and their mean time (s).
    pub frames: (usize, f64),
    /// Each lamp's reference: the relative RMS between its `k` and `k / 2` versions.
    pub lamp_references: Vec<(&'static str, f64)>,
    /// The glass-on-table reference's photons, and its difference (8 x 8 blocks) from one of
    /// half as many photons of another seed.
    pub glass_reference: Option<(usize, f64)>,
    /// Each sun disc's reference (by its diameter, degrees): the relative RMS between it and
    /// one of half as many directions.
    pub disc_references: Vec<(f32, f64)>,
}

pub(crate) fn relative_rms(a: &[f64], b: &[f64]) -> f64 {
    let num: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    let den: f64 = b.iter().map(|y| y * y).sum();
    (num / den).sqrt()
}

fn values(texture: &CausticTexture) -> Vec<f64> {
    texture
        .image()
        .pixels()
        .map(|p| f64::from(p.0[0]))
        .collect()
}

/// Beams or photons through `scene` onto `floor`, traced, mapped and baked at `texels`, best
/// of `reps`: the row (without its error) and the last texture's radiances.
pub(crate) fn job(
    scene: &Scene,
    floor: ObjectId,
    options: TraceOptions,
    beams: Option<BeamOptions>,
    texels: u32,
    reps: usize,
) -> caustics::Result<(BeamRow, Vec<f64>)> {
    let bake = BakeOptions::default().resolution(texels, texels);
    job_baked(scene, floor, options, beams, &bake, reps)
}

/// [`job`] baked with `bake`.
fn job_baked(
    scene: &Scene,
    floor: ObjectId,
    options: TraceOptions,
    beams: Option<BeamOptions>,
    bake: &BakeOptions,
    reps: usize,
) -> caustics::Result<(BeamRow, Vec<f64>)> {
    let mut stages = [f64::INFINITY; 3];
    let (mut rays, mut stored, mut last) = (0, 0, Vec::new());
    for _ in 0..reps {
        let t0 = Instant::now();
        let map = if let Some(beams) = &beams {
            let traced = trace_beams(scene, &options, beams)?;
            (rays, stored) = (traced.rays, traced.beams.len() + traced.photons.len());
            let t1 = Instant::now();
            let map = PhotonMap::build_beams(traced)?;
            stages[0] = stages[0].min((t1 - t0).as_secs_f64());
            stages[1] = stages[1].min(t1.elapsed().as_secs_f64());
            map
        } else {
            let traced = trace_photons(scene, &options)?;
            (rays, stored) = (traced.stats.emitted, traced.photons.len());
            let t1 = Instant::now();
            let map = PhotonMap::build(traced.photons)?;
            stages[0] = stages[0].min((t1 - t0).as_secs_f64());
            stages[1] = stages[1].min(t1.elapsed().as_secs_f64());
            map
        };
        let t2 = Instant::now();
        let texture = bake_texture(scene, floor, &map, bake)?;
        stages[2] = stages[2].min(t2.elapsed().as_secs_f64());
        last = values(&texture);
    }
    let row = BeamRow {
        what: String::new(),
        size: String::new(),
        stages,
        rays,
        stored,
        rms: None,
        against: "",
    };
    Ok((row, last))
}

/// A reference for smooth normals: 16 times as many cells as `triangles`, started from the
/// grid, subdivided 4 times.
fn smooth_reference(
    scene: &Scene,
    floor: ObjectId,
    triangles: usize,
    texels: u32,
) -> caustics::Result<Vec<f64>> {
    let options = TraceOptions::default().normals(Normals::Interpolated);
    let beams = BeamOptions::default()
        .cells(16 * triangles)
        .start(BeamStart::Cells)
        .subdivisions(4);
    Ok(job(scene, floor, options, Some(beams), texels, 1)?.1)
}

/// Every beam row, at `s`'s sizes.
pub fn measure(s: &Sizes, reps: usize) -> caustics::Result<BeamsRun> {
    let mut run = BeamsRun::default();
    let water = common::regular_water();
    let cells = BeamOptions::default().cells(s.beam_cells);
    let flat = TraceOptions::default();
    let smooth = flat.normals(Normals::Interpolated);
    // The pool example's own job, and the paper's beside it.
    let pool = common::pool(&water, s.example_quads, 0.0, 4)?;
    let triangles = pool.triangles;
    let reference = smooth_reference(&pool.scene, pool.floor, triangles, s.texels)?;
    let size = format!(
        "{} triangles, smooth normals, {t} x {t} texels",
        common::thousands(triangles),
        t = s.texels
    );
    let (mut row, v) = job(&pool.scene, pool.floor, smooth, Some(cells), s.texels, reps)?;
    row.what = format!(
        "`examples/pool`: beams from the elements ({} cells)",
        common::thousands(s.beam_cells)
    );
    row.size = size.clone();
    row.rms = Some(relative_rms(&v, &reference));
    row.against = "16x finer reference";
    run.rows.push(row);
    let photons = TraceOptions::default()
        .photons(s.photons)
        .seed(1)
        .normals(Normals::Interpolated);
    let (mut row, v) = job(&pool.scene, pool.floor, photons, None, s.texels, reps)?;
    row.what = format!(
        "`examples/pool --estimator knn`: {} photons, k = 16",
        common::thousands(s.photons)
    );
    row.size = size;
    row.rms = Some(relative_rms(&v, &reference));
    row.against = "16x finer reference";
    run.rows.push(row);

    // The 128-quad pool, flat normals, against the exact answer.
    let pool = common::pool(&water, s.quads, 0.0, 4)?;
    let exact = exact::exact(
        &pool.scene,
        pool.water,
        pool.floor,
        common::LIGHT_DIRECTION,
        1.33,
        s.texels,
    );
    let size = format!(
        "{} triangles, flat normals, {t} x {t} texels",
        common::thousands(pool.triangles),
        t = s.texels
    );
    let (mut row, v) = job(&pool.scene, pool.floor, flat, Some(cells), s.texels, reps)?;
    row.what = format!(
        "whole job, beams from the elements ({} cells)",
        common::thousands(s.beam_cells)
    );
    row.size = size.clone();
    row.rms = Some(relative_rms(&v, &exact));
    row.against = "exact texel mean";
    run.rows.push(row);
    let (mut row, v) = job(
        &pool.scene,
        pool.floor,
        TraceOptions::default().photons(s.photons),
        None,
        s.texels,
        reps,
    )?;
    row.what = format!(
        "whole job, {} photons, k = 16",
        common::thousands(s.photons)
    );
    row.size = size;
    row.rms = Some(relative_rms(&v, &exact));
    row.against = "exact texel mean";
    run.rows.push(row);
    let exact_sum: f64 = exact.iter().sum();
    for cells in s.flux_cells.clone() {
        let (_, v) = job(
            &pool.scene,
            pool.floor,
            TraceOptions::default(),
            Some(BeamOptions::default().cells(cells)),
            s.texels,
            1,
        )?;
        run.flux.push((cells, v.iter().sum::<f64>() / exact_sum));
    }

    lamps(s, reps, &water, &mut run)?;
    crate::discs::discs(s, reps, &water, &mut run)?;
    glass(s, &mut run)?;

    // The same pool, smooth normals.
    let reference = smooth_reference(&pool.scene, pool.floor, pool.triangles, s.texels)?;
    let (mut row, v) = job(&pool.scene, pool.floor, smooth, Some(cells), s.texels, reps)?;
    row.what = format!(
        "whole job, smooth normals, beams from the elements ({} cells)",
        common::thousands(s.beam_cells)
    );
    row.size = format!(
        "{} triangles, smooth normals, {t} x {t} texels",
        common::thousands(pool.triangles),
        t = s.texels
    );
    row.rms = Some(relative_rms(&v, &reference));
    row.against = "16x finer reference";
    run.rows.push(row);

    // The moving pool, frame by frame, at `examples/animate`'s sizes.
    let mut pool = common::pool(&water, s.quads, 0.0, 4)?;
    let texels = s.texels / 2;
    let baker = Baker::new(
        &pool.scene,
        pool.floor,
        &BakeOptions::default().resolution(texels, texels),
    )?;
    let mut texture = CausticTexture::black(pool.floor, texels, texels);
    let frames = 8;
    let started = Instant::now();
    for f in 0..frames {
        let half = Vec2::splat(common::HALF);
        let surface = water.mesh(
            s.quads,
            s.quads,
            -half,
            half,
            f as f32 / 12.0,
            Material::refractive(1.33)?,
        )?;
        pool.scene.replace_object(pool.water, surface)?;
        let traced = trace_beams(&pool.scene, &smooth, &cells)?;
        baker.bake_into(&PhotonMap::build_beams(traced)?, &mut texture)?;
    }
    run.frames = (frames, started.elapsed().as_secs_f64() / frames as f64);

    // Closed glass spheres.
    for subdivisions in s.beam_spheres.clone() {
        let (scene, ids) = kernels::icosphere(subdivisions);
        let triangles = scene.objects()[ids[0].index()].elements().len();
        let floor = ids[1];
        let sphere = BeamOptions::default().cells(s.beam_cells);
        let reference = job(
            &scene,
            floor,
            TraceOptions::default(),
            Some(sphere.subdivisions(5)),
            s.sphere_texels,
            1,
        )?
        .1;
        // The default subdivisions, and the fewest that stay within the target's error.
        for subdivisions in [3, 1] {
            let beams = Some(sphere.subdivisions(subdivisions));
            let (mut row, v) = job(
                &scene,
                floor,
                TraceOptions::default(),
                beams,
                s.sphere_texels,
                reps,
            )?;
            row.what = format!(
                "closed glass sphere, beams from the elements ({} cells, {subdivisions} subdivisions)",
                common::thousands(s.beam_cells)
            );
            row.size = format!(
                "{} triangles, index 1.5, {t} x {t} texels",
                common::thousands(triangles),
                t = s.sphere_texels
            );
            row.rms = Some(relative_rms(&v, &reference));
            row.against = "its own reference, 5 subdivisions";
            run.rows.push(row);
        }
    }
    Ok(run)
}

/// Texels per side of the blocks the glass-on-table rows are compared in.
const BLOCK: usize = 8;

/// `v` (a square texture of side `n`) summed in blocks of [`BLOCK`] x [`BLOCK`] texels.
fn blocks(v: &[f64], n: usize) -> Vec<f64> {
    let m = n / BLOCK;
    let mut out = vec![0.0; m * m];
    for (k, x) in v.iter().enumerate() {
        let (row, col) = (k / n, k % n);
        if row / BLOCK < m && col / BLOCK < m {
            out[(row / BLOCK) * m + col / BLOCK] += x;
        }
    }
    out
}

/// Glass on a table: the table's lightmap from beams from the elements and from photons, each
/// against a converged photon reference (a histogram: each photon counted in the texel it lands
/// in) in blocks of [`BLOCK`] x [`BLOCK`] texels, once each.
fn glass(s: &Sizes, run: &mut BeamsRun) -> caustics::Result<()> {
    let g = common::glassware::glass_table(48)?;
    let smooth = TraceOptions::default().normals(Normals::Interpolated);
    let n = s.texels as usize;
    // Each photon counted in the texel it lands in: a histogram, which converges to the texel
    // means (the default estimate's k nearest photons blur the caustics' edges).
    let histogram = BakeOptions::default()
        .resolution(s.texels, s.texels)
        .estimator(Estimator::Footprint);
    let converged = |photons: TraceOptions| {
        job_baked(&g.scene, g.table, photons, None, &histogram, 1).map(|(_, v)| blocks(&v, n))
    };
    let reference = converged(smooth.photons(s.glass_reference))?;
    let half = converged(smooth.photons(s.glass_reference / 2).seed(7))?;
    run.glass_reference = Some((s.glass_reference, relative_rms(&half, &reference)));
    let triangles: usize = g
        .scene
        .objects()
        .iter()
        .filter(|o| o.material().is_specular())
        .map(|o| o.elements().len())
        .sum();
    let size = format!(
        "{} glass and water triangles, smooth normals, the table at {t} x {t} texels",
        common::thousands(triangles),
        t = s.texels
    );
    let (mut row, v) = job(
        &g.scene,
        g.table,
        smooth.photons(s.glass_photons),
        None,
        s.texels,
        1,
    )?;
    row.what = format!(
        "glass on a table: {} photons",
        common::thousands(s.glass_photons)
    );
    row.size = size.clone();
    row.rms = Some(relative_rms(&blocks(&v, n), &reference));
    row.against = "converged photons, 8 x 8 blocks";
    run.rows.push(row);
    let beams = BeamOptions::default().cells(s.glass_cells);
    let (mut row, v) = job(&g.scene, g.table, smooth, Some(beams), s.texels, 1)?;
    row.what = format!(
        "glass on a table: beams from the elements ({} cells)",
        common::thousands(s.glass_cells)
    );
    row.size = size;
    row.rms = Some(relative_rms(&blocks(&v, n), &reference));
    row.against = "converged photons, 8 x 8 blocks";
    run.rows.push(row);
    Ok(())
}

/// Cuts of the water's elements per side in the lamps' reference, and in its check.
const LAMP_CUTS: usize = 16;

/// The flat pool under a lamp: a point light, a smooth spot and a hard-edged spot 6 m above the
/// floor, each traced as beams from the elements at [`Sizes::lamp_cells`] against its converged
/// reference, and the sun's job at the same cells as the time to compare with.
fn lamps(
    s: &Sizes,
    reps: usize,
    water: &caustics::scene::water::Water,
    run: &mut BeamsRun,
) -> caustics::Result<()> {
    let position = Vec3::new(0.6, 0.3, 6.0);
    let axis = Vec3::new(-0.05, 0.02, -1.0);
    let intensity = 4000.0;
    let lamp = |cone: Option<(f64, f64)>| exact::Lamp {
        position: position.as_dvec3(),
        intensity: f64::from(intensity),
        cone: cone.map(|(inner, outer)| (axis.normalize().as_dvec3(), inner, outer)),
    };
    let lamps: [(&'static str, Light, exact::Lamp); 3] = [
        (
            "point light",
            PointLight::new(position, Vec3::splat(intensity))?.into(),
            lamp(None),
        ),
        (
            "spot, 20 to 31.5 degrees",
            SpotLight::new(position, axis, Vec3::splat(intensity), 0.35, 0.55)?.into(),
            lamp(Some((0.35, 0.55))),
        ),
        (
            "spot, hard edge at 25.8 degrees",
            SpotLight::new(position, axis, Vec3::splat(intensity), 0.45, 0.45)?.into(),
            lamp(Some((0.45, 0.45))),
        ),
    ];
    let cells = BeamOptions::default().cells(s.lamp_cells);
    let sun = DirectionalLight::new(common::LIGHT_DIRECTION, Vec3::splat(common::IRRADIANCE))?;
    let pool = common::pool_lit(water, s.quads, 0.0, 4, sun)?;
    let size = format!(
        "{} triangles, flat normals, {t} x {t} texels",
        common::thousands(pool.triangles),
        t = s.texels
    );
    let beams = |pool: &common::PoolScene| {
        job(
            &pool.scene,
            pool.floor,
            TraceOptions::default(),
            Some(cells),
            s.texels,
            reps,
        )
    };
    let (mut row, _) = beams(&pool)?;
    row.what = format!(
        "lamps' base: the sun, beams from the elements ({} cells)",
        common::thousands(s.lamp_cells)
    );
    row.size = size.clone();
    run.rows.push(row);
    for (name, light, lamp) in lamps {
        let pool = common::pool_lit(water, s.quads, 0.0, 4, light)?;
        let converged = |cuts| {
            exact::lamp(
                &pool.scene,
                pool.water,
                pool.floor,
                &lamp,
                1.33,
                s.texels,
                cuts,
            )
        };
        let reference = converged(LAMP_CUTS);
        run.lamp_references
            .push((name, relative_rms(&converged(LAMP_CUTS / 2), &reference)));
        let (mut row, v) = beams(&pool)?;
        row.what = format!(
            "lamp: {name}, beams from the elements ({} cells)",
            common::thousands(s.lamp_cells)
        );
        row.size = size.clone();
        row.rms = Some(relative_rms(&v, &reference));
        row.against = "converged lamp reference";
        run.rows.push(row);
    }
    Ok(())
}

/// Each row of `rows` (its name after `prefix`, up to its beams) with its time, its error and
/// its time against `base`'s (named `base_name`), joined.
fn against_base(rows: &[&BeamRow], prefix: &str, base: &BeamRow, base_name: &str) -> String {
    rows.iter()
        .map(|r| {
            let name = r.what.trim_start_matches(prefix);
            let name = name.split(", beams").next().unwrap_or(name);
            format!(
                "{name}: {} at {}, {:.2}x {base_name} {}",
                ms(r.total()),
                pct(r.rms.unwrap_or(f64::NAN)),
                r.total() / base.total(),
                ms(base.total())
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

fn ms(secs: f64) -> String {
    let ms = secs * 1e3;
    if ms < 10.0 {
        format!("{ms:.2} ms")
    } else {
        format!("{ms:.1} ms")
    }
}

fn pct(x: f64) -> String {
    format!("{:.3}%", 100.0 * x)
}

impl BeamsRun {
    /// The section of the report: the rows, the landed flux and the frame rate.
    pub fn markdown(&self) -> String {
        use std::fmt::Write as _;
        let mut m = String::from("## The main job on beams\n\n");
        m.push_str(
            "Each job traced, mapped and baked with `trace_beams` (beams from the elements, \
             `BeamStart::Elements`; `BeamOptions::cells` is the cells of the light's grid, \
             which bound a beam's size) and `Estimator::Beams` (the default for a map of \
             beams), the photon pipeline beside it where the example offers it. Times are the \
             best of the repetitions, structures built inside the timed trace.\n\n\
             | job | size | trace | map | bake | total | rays | beams and photons | relative RMS | against |\n\
             | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | --- |\n",
        );
        for r in &self.rows {
            let _ = writeln!(
                m,
                "| {} | {} | {} | {} | {} | **{}** | {} | {} | {} | {} |",
                r.what,
                r.size,
                ms(r.stages[0]),
                ms(r.stages[1]),
                ms(r.stages[2]),
                ms(r.total()),
                common::thousands(r.rays),
                common::thousands(r.stored),
                r.rms.map_or("-".into(), pct),
                r.against
            );
        }
        let _ = writeln!(
            m,
            "\n- **Landed flux** of the flat pool above against the exact answer's (the \
             texture's integral over the exact texture's), by cells of the light's grid: {}.\n\
             - **Moving pool**: {} frames of the pool above with smooth normals, each \
             the water rebuilt, traced as beams, mapped and baked into a kept `Baker` at half \
             the texture side (`examples/animate`'s sizes): {} a frame, {:.1} frames a second.\n\
             - **References**: the exact texel-mean irradiance of the faceted water \
             (`examples/common/exact.rs`, its own clipping); for smooth normals, beams from 16 \
             times as many cells of the light's grid as the water has triangles \
             (`BeamStart::Cells`, 4 subdivisions); for the spheres, the same beams with 5 \
             subdivisions; for the lamps, each water element cut into {cuts} x {cuts} \
             triangles, each carrying the lamp's intensity times its exact solid angle, falloff \
             and Fresnel transmittance onto its corners' refracted landing points (a hard edge's \
             rim triangles cut 6 times more), its own optics and clipping; that reference \
             differs from the same at {half} x {half} by {lamp_check}; for the glass on a \
             table, {glass} photons, each counted in the texel it lands in \
             (`Estimator::Footprint`, a histogram of the texel means, without the default \
             estimate's blur), compared in sums over 8 x 8 texels, which differ from half as many photons of another seed by {glass_check}; \
             for a sun's disc, the exact texel mean of the faceted water summed over {dirs} \
             directions of the disc (a sunflower spiral, each an equal solid angle), which \
             differs from the same over half as many by {disc_check}.\n",
            self.flux
                .iter()
                .map(|(c, f)| format!("{} cells {:.5}", common::thousands(*c), f))
                .collect::<Vec<_>>()
                .join(", "),
            self.frames.0,
            ms(self.frames.1),
            1.0 / self.frames.1,
            cuts = LAMP_CUTS,
            glass = self
                .glass_reference
                .map_or("-".into(), |(p, _)| common::thousands(p)),
            glass_check = self.glass_reference.map_or("-".into(), |(_, d)| pct(d)),
            half = LAMP_CUTS / 2,
            dirs = crate::discs::DISC_REFERENCE_DIRECTIONS,
            disc_check = self
                .disc_references
                .iter()
                .map(|(deg, d)| format!("{} ({deg} degrees)", pct(*d)))
                .collect::<Vec<_>>()
                .join(", "),
            lamp_check = self
                .lamp_references
                .iter()
                .map(|(name, d)| format!("{} ({name})", pct(*d)))
                .collect::<Vec<_>>()
                .join(", "),
        );
        m
    }

    /// The targets for beams: (goal, measured, met), judged at the full sizes only.
    pub fn targets(&self, full: bool) -> Vec<(String, String, Option<bool>)> {
        let judge = |ok: bool| full.then_some(ok);
        let find = |prefix: &str, size: &str| {
            self.rows
                .iter()
                .find(|r| r.what.starts_with(prefix) && r.size.contains(size))
        };
        let mut out = Vec::new();
        if let Some(r) = find("whole job, beams", "flat") {
            let rms = r.rms.unwrap_or(f64::NAN);
            out.push((
                "the examples' 128² pool (32,768 triangles, flat normals) at 512 x 512: the whole \
                 job in 20 ms or less at 0.5% relative RMS or less against the exact texel mean"
                    .into(),
                format!("{} at {}", ms(r.total()), pct(rms)),
                judge(r.total() <= 0.020 && rms <= 0.005),
            ));
        }
        if let Some(r) = find("whole job, smooth", "smooth") {
            let rms = r.rms.unwrap_or(f64::NAN);
            out.push((
                "... with interpolated normals, 1% or less against a 16x finer reference in 30 ms \
                 or less"
                    .into(),
                format!("{} at {}", ms(r.total()), pct(rms)),
                judge(r.total() <= 0.030 && rms <= 0.01),
            ));
        }
        out.push((
            "the moving 128² pool re-baked at 30 frames a second or more".into(),
            format!("{:.1} frames a second", 1.0 / self.frames.1),
            judge(1.0 / self.frames.1 >= 30.0),
        ));
        let spheres: Vec<&BeamRow> = self
            .rows
            .iter()
            .filter(|r| r.what.starts_with("closed glass sphere"))
            .collect();
        if !spheres.is_empty() {
            out.push((
                "closed glass spheres of 4k and 80k triangles: 1% or less against their own \
                 converged reference in 1 s or less"
                    .into(),
                spheres
                    .iter()
                    .map(|r| {
                        format!(
                            "{} ({}): {} at {}",
                            r.size,
                            r.what
                                .rsplit(", ")
                                .next()
                                .unwrap_or("")
                                .trim_end_matches(')'),
                            ms(r.total()),
                            pct(r.rms.unwrap_or(f64::NAN))
                        )
                    })
                    .collect::<Vec<_>>()
                    .join("; "),
                // Each sphere within the target at one of its settings.
                judge(spheres.iter().all(|r| {
                    spheres.iter().any(|q| {
                        q.size == r.size && q.total() <= 1.0 && q.rms.is_some_and(|e| e <= 0.01)
                    })
                })),
            ));
        }
        let base = find("lamps' base", "flat");
        let lamps: Vec<&BeamRow> = self
            .rows
            .iter()
            .filter(|r| r.what.starts_with("lamp:"))
            .collect();
        if let Some(base) = base
            && !lamps.is_empty()
        {
            out.push((
                "point and spot lights over the faceted pool: beams from the elements within \
                 0.5% of the exact answer at 100k cells, in at most 2x a directional light's \
                 time"
                    .into(),
                against_base(&lamps, "lamp: ", base, "the sun's"),
                judge(
                    lamps.iter().all(|r| {
                        r.rms.is_some_and(|e| e <= 0.005) && r.total() <= 2.0 * base.total()
                    }),
                ),
            ));
        }
        let discs: Vec<&BeamRow> = self
            .rows
            .iter()
            .filter(|r| r.what.starts_with("sun disc"))
            .collect();
        if let Some(base) = find("whole job, beams", "flat")
            && !discs.is_empty()
        {
            out.push((
                "a sun disc of 0.53 and 5 degrees over the pool: beams within 1.5x the parallel \
                 sun's time, within 0.5% of a finely sampled reference"
                    .into(),
                against_base(&discs, "sun disc ", base, "the parallel sun's"),
                judge(
                    discs.iter().all(|r| {
                        r.rms.is_some_and(|e| e <= 0.005) && r.total() <= 1.5 * base.total()
                    }),
                ),
            ));
        }
        if let (Some(photons), Some(beams)) = (
            self.rows
                .iter()
                .find(|r| r.what.starts_with("glass on a table:") && r.what.ends_with("photons")),
            self.rows
                .iter()
                .find(|r| r.what.starts_with("glass on a table: beams")),
        ) {
            let rms = beams.rms.unwrap_or(f64::NAN);
            out.push((
                "glass on a table (a wine glass and a tumbler of water, smooth normals, a sun and \
                 a spot lamp), the table's lightmap at 512 x 512: beams within 1% of a converged \
                 photon reference in 8 x 8 blocks, in no more time than 2M photons"
                    .into(),
                format!(
                    "beams {} at {}; {} at {}",
                    ms(beams.total()),
                    pct(rms),
                    photons.what.trim_start_matches("glass on a table: "),
                    ms(photons.total())
                ),
                judge(rms <= 0.01 && beams.total() <= photons.total()),
            ));
        }
        let worst = self
            .flux
            .iter()
            .map(|(_, f)| (f - 1.0).abs())
            .fold(0.0, f64::max);
        out.push((
            "landed flux within 0.05% of the exact answer's at every cell count from 10k up".into(),
            format!("worst {}", pct(worst)),
            judge(worst <= 5e-4),
        ));
        out
    }
}
