//! Beams: the flux between neighbouring rays of a light, followed as one.
//!
//! A light's beams start from the elements it meets (`elements.rs`): each specular element's
//! polygon as the light sees it, its rays aimed at it. With `BeamStart::Cells` each cell of a
//! light's [`EmissionGrid`] is a beam bounded by four corner rays. Where the four take the
//! same path (meet the same elements in the same order and land on the same element of a
//! receiver), the cell's flux lands on the quadrilateral their landing points span: for flat
//! elements and a directional light every refraction maps the parallel beam affinely, so the
//! footprint is exactly that parallelogram and the flux is spread evenly over it. Cells whose
//! corners part ways are cut into triangles, split exactly at the edges of the elements they
//! straddle where that applies, subdivided otherwise, down to a limit; what is left at the limit
//! is traced as photons.
//!
//! Here: the [`Beam`] and its validation, and [`trace_beams`]'s runs of grids. A grid's pass is
//! set up and its cells traced in `cells.rs`, the tracer (corner rays, cells, subdivision) is
//! `tracer.rs`, the beams from the elements `elements.rs`, what the light sees of each element
//! `visibility.rs` (closed shells: `shells.rs`), the exact split where rays part `split.rs` (its
//! rays carried along known paths plane by plane `carry.rs`), a sun disc's image `disc.rs`, the
//! first pass's cost ([`beam_cost`]) `cost.rs`, the rays and output against their caps
//! `budget.rs`, the progress reported as work is done `share.rs`.

mod budget;
mod carry;
mod cells;
mod cost;
mod disc;
mod elements;
mod share;
mod shells;
mod split;
mod tracer;
mod visibility;
#[cfg(test)]
mod visibility_tests;

use glam::Vec3;

use super::path::Structures;
use super::query::Accelerator;
use super::stats::{Counts, Ended, TraceStats};
use super::{BeamOptions, GridWork, Hit, Photon, SceneLayer, TraceOptions};
use crate::Rgb;

use crate::error::Result;
use crate::progress::Progress;
use crate::scene::{ObjectId, Scene};
use crate::trace::emission::EmissionGrid;

use budget::Budget;
pub(crate) use budget::Limits;
#[cfg(test)]
pub(crate) use cost::first_pass_of;
pub use cost::{BeamCost, beam_cost};

/// The flux of one cell (or part of a cell) of a light's grid of rays, landed on a receiver
/// element and spread evenly over the polygon `corners`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Beam {
    /// The receiver it landed on.
    pub object: ObjectId,
    /// The element of that receiver.
    pub element: u32,
    /// The footprint on the element, corner after corner around it; a triangle repeats its
    /// third corner.
    pub corners: [Vec3; 4],
    /// Its power, W per RGB channel.
    pub power: Rgb,
    /// Its unit direction of travel when it landed (the mean of its corner rays').
    pub direction: Vec3,
    /// The image of a sun's disc about the footprint, on the receiver: the light of the disc's
    /// direction at angle `theta` from its centre and `phi` about it (`rho = sin theta / sin
    /// half-angle` across the disc) lands on the footprint moved by `rho (cos phi spread[0] +
    /// sin phi spread[1])`, to first order in the disc's size. The bake spreads the beam's
    /// flux evenly over those moved footprints. Zero for light of one direction (a parallel
    /// sun, a lamp).
    pub spread: [Vec3; 2],
}

impl Beam {
    /// The footprint's area (of its polygon, in the scene's units squared).
    #[must_use]
    pub fn area(&self) -> f32 {
        let c = &self.corners;
        let twice = (c[1] - c[0]).cross(c[2] - c[0]) + (c[2] - c[0]).cross(c[3] - c[0]);
        0.5 * twice.length()
    }
}

/// What [`trace_beams`] made of the light's flux.
#[derive(Clone, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct BeamTrace {
    /// The beams, in the order they were made: element by element (beams from the elements),
    /// or cell by cell, row by row.
    pub beams: Vec<Beam>,
    /// The photons of the parts of cells still parting ways at the subdivision limit, each
    /// carrying its part's flux, in the same order.
    pub photons: Vec<Photon>,
    /// Cells of the lights' grids.
    pub cells: usize,
    /// Rays traced in all (corners, subdivisions and photons).
    pub rays: usize,
    /// What became of the light, as for photons: the cells emitted, the beams and photons
    /// stored, and the power of every fate, of the pieces that ended so (light that left the
    /// scene, landed directly, went too deep, was absorbed, or was Fresnel reflected and not
    /// followed), with the light no beam started from ([`TraceStats::untraced_power`]). They
    /// add up to the power emitted to within the rounding of each piece's power. A Fresnel
    /// reflection followed ([`TraceOptions::reflections`]) is a pass of its own, which resolves
    /// the reflected light with its own pieces: its power is the reflected part as that pass
    /// resolves it, so with reflections followed the sum holds to within the beams' resolution.
    pub stats: TraceStats,
}

/// Cell rows traced together: the grain of parallel work.
const BAND: usize = 8;

/// Traces the flux of every light as beams: the beam counterpart of
/// [`trace_photons`](super::trace_photons), for [`Estimator::Beams`](crate::bake::Estimator::Beams).
///
/// Every ray is traced as photons are (Fresnel, the objects' transmittance and absorption, the
/// media they are inside, total internal reflection, [`TraceOptions::normals`], up to
/// [`TraceOptions::max_depth`] events; jitter does not apply). A beam whose rays take the same
/// path onto one receiver element lands on the polygon their landing points span, with its power
/// times the mean of their transmittances.
///
/// Beams start from the elements ([`BeamStart::Elements`](super::BeamStart), the default):
/// each specular element's polygon as the light sees it (along a directional light's rays; from
/// a point or spot light, on each face of its cube of directions, cut to a spot's cone), cut to
/// no more than a cell of the light's grid ([`BeamOptions::cells`] is the number of cells,
/// shared between the lights as photons are), its rays aimed at the element, so the light is cut
/// at the elements' edges exactly; a lamp's piece carries the intensity times its exact solid
/// angle (and a spot's falloff integrated over it). A sun's disc is traced once along its
/// centre with all its light, and each beam is spread by the disc's image where it lands
/// ([`Beam::spread`], from its rays carried along their paths with the disc's rim directions):
/// the trace costs what a parallel sun's does, and the bake moves each footprint over the image.
/// Where another element lies in front of part of it, that part is cut away
/// before a ray is traced (that element's own beam carries the light there), however small
/// the element in front is against the cells. Where its rays part ways
/// at a later element (the far side of a glass ball), it is split exactly there with
/// [`Normals::Flat`](super::Normals::Flat); with interpolated normals it is also cut where the
/// smooth surface's warp bends it, or where the power its rays carry (the Fresnel
/// transmittance or reflectance, which change fast near grazing) is not linear across it.
///
/// With [`BeamStart::Cells`](super::BeamStart) ([`BeamOptions::start`]), each cell of the
/// light's grid is a beam of its four corner rays (a spot's cell across its edge carrying the
/// light inside the cone). A cell whose corners part ways is cut along
/// the diagonal that keeps more of it whole, and a triangle whose corners still part ways is split
/// exactly where it can be: clipped, on the emission plane, by the elements its rays meet first,
/// each piece carried along its element's path onto its exact footprint (with a few more rays to
/// find elements no corner met, and one from each piece's centroid to check its path). The
/// elements the light sees between the triangle's rays are known before it is split, so where
/// its rays met all of them the rest of the triangle is light that misses them, not a piece
/// subdivided down to photons.
///
/// Where neither applies (a path diverging after its first element from a cell, an element in
/// front shadowing another, a footprint over a receiver's edge), the triangle is split in four,
/// up to [`BeamOptions::subdivisions`] times; a triangle left at the limit sends one photon
/// from its centroid with its share of the flux. Light that escapes, is absorbed, or reaches a
/// receiver directly is not stored, as for photons.
///
/// For flat elements and a directional light a beam's footprint and power are exact: the
/// irradiance it deposits is the exact irradiance, provided no element smaller than the beam lies between its rays: a beam
/// from an element starts from what the light sees of it; a cell whose corner rays agree is
/// split and probed where an element lies in front between them (down to the subdivision limit,
/// where a photon samples the rest); past the first element a smaller one can be missed.
/// From a lamp (rays through a flat interface part as they refract) and with interpolated
/// normals, the footprint is the polygon of the rays' landing points, exact as the beams
/// shrink; a lamp's beam carries its exact solid angle's light times its rays' mean
/// transmittance. Through an absorbing medium a beam carries the mean of its rays' powers: exact
/// where its rays travel equal distances inside (parallel faces), and exact as the beams shrink
/// otherwise.
///
/// Deterministic: the same scene and options give the same bits at any thread count.
///
/// Flat water over a floor, light straight down: the floor under the water gets the transmitted
/// irradiance `T E` exactly, its radiance `T E / pi`:
///
/// ```
/// use caustics::bake::{bake_texture, BakeOptions};
/// use caustics::photon_map::PhotonMap;
/// use caustics::scene::{surfaces, DirectionalLight, Material, Scene};
/// use caustics::trace::{trace_beams, BeamOptions, TraceOptions};
/// use glam::{Vec2, Vec3};
/// # fn main() -> caustics::Result<()> {
/// let mut scene = Scene::new();
/// let (lo, hi) = (Vec2::splat(-1.0), Vec2::splat(1.0));
/// scene.add_object(surfaces::rectangle(lo, hi, 1.0, Material::refractive(1.33)?)?);
/// let floor = scene.add_object(surfaces::rectangle(lo, hi, 0.0, Material::receiver())?);
/// scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(1000.0))?);
///
/// let beams = BeamOptions::default().cells(10_000);
/// let traced = trace_beams(&scene, &TraceOptions::default(), &beams)?;
/// let map = PhotonMap::build_beams(traced)?;
/// let texture = bake_texture(&scene, floor, &map, &BakeOptions::default().resolution(32, 32))?;
///
/// // The Fresnel transmittance at normal incidence, 1 - ((1.33 - 1) / (1.33 + 1))^2.
/// let exact = (1.0 - (0.33f32 / 2.33).powi(2)) * 1000.0 / std::f32::consts::PI;
/// let centre = texture.texel(16, 16).x;
/// assert!((centre / exact - 1.0).abs() < 1e-4, "{centre} vs {exact}");
/// # Ok(()) }
/// ```
///
/// The rays of the first pass (every start's corner rays: the lit specular elements' lattices in
/// every grid of a light, or the cells' corners) are
/// known before a ray is traced: [`beam_cost`] gives them per light, so that a caller can
/// choose photons where beams would cost more, and a trace whose first pass alone passes
/// [`TraceOptions::MAX_BEAM_RAYS`] is refused at once, before any progress.
///
/// # Errors
/// As [`trace_photons`](super::trace_photons), with [`Error::InvalidOption`](crate::Error::InvalidOption) for beam options
/// out of range (see [`BeamOptions`]); [`Error::BeamCost`](crate::Error::BeamCost) for a trace whose first pass
/// ([`beam_cost`]) would pass [`TraceOptions::MAX_BEAM_RAYS`], before a ray is traced, naming
/// the light whose beams need the most; [`Error::BeamBudget`](crate::Error::BeamBudget) for one that passes
/// [`TraceOptions::MAX_BEAM_RAYS`] or [`TraceOptions::MAX_BEAM_OUTPUT`] as it goes, cell by cell
/// (element by element), where its pieces split.
pub fn trace_beams(
    scene: &Scene,
    options: &TraceOptions,
    beams: &BeamOptions,
) -> Result<BeamTrace> {
    trace_beams_within(scene, options, beams, None, Limits::default())
}

/// [`trace_beams`], reporting the cells traced of the whole job to `progress` as it goes, cell
/// by cell (piece by piece of the elements), and stopping with [`Error::Cancelled`](crate::Error::Cancelled) soon after
/// [`Progress::cancel`]: no partial result is returned. The result is the same bits as without
/// a progress.
///
/// The job is every grid's cells, counted twice where Fresnel reflections are followed
/// ([`TraceOptions::reflections`] at least 1, with [`TraceOptions::fresnel`]): once for the
/// pass of the transmitted light, once shared between the passes of the reflections, so the
/// progress reaches its total when the trace is done. (A grid none of whose rays met a partial
/// reflection has no pass of them: its share is reported at once.)
///
/// ```
/// use caustics::progress::Progress;
/// use caustics::scene::{surfaces, DirectionalLight, Material, Scene};
/// use caustics::trace::{trace_beams_with_progress, BeamOptions, TraceOptions};
/// use glam::{Vec2, Vec3};
/// # fn main() -> caustics::Result<()> {
/// let mut scene = Scene::new();
/// scene.add_object(surfaces::rectangle(Vec2::ZERO, Vec2::ONE, 1.0, Material::refractive(1.33)?)?);
/// scene.add_object(surfaces::rectangle(Vec2::ZERO, Vec2::ONE, 0.0, Material::receiver())?);
/// scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::ONE)?);
/// let (options, beams) = (TraceOptions::default(), BeamOptions::default().cells(1_000));
/// let progress = Progress::new();
/// let traced = trace_beams_with_progress(&scene, &options, &beams, &progress)?;
/// assert_eq!(progress.fraction(), 1.0);
/// assert!(!traced.beams.is_empty());
/// progress.cancel();
/// let cancelled = trace_beams_with_progress(&scene, &options, &beams, &progress);
/// assert!(matches!(cancelled, Err(caustics::Error::Cancelled)));
/// # Ok(()) }
/// ```
///
/// # Errors
/// As [`trace_beams`]; [`Error::Cancelled`](crate::Error::Cancelled) once `progress` is cancelled.
pub fn trace_beams_with_progress(
    scene: &Scene,
    options: &TraceOptions,
    beams: &BeamOptions,
    progress: &Progress,
) -> Result<BeamTrace> {
    trace_beams_within(scene, options, beams, Some(progress), Limits::default())
}

/// [`trace_beams`] within `limits`, reporting to `progress`.
pub(crate) fn trace_beams_within(
    scene: &Scene,
    options: &TraceOptions,
    beams: &BeamOptions,
    progress: Option<&Progress>,
    limits: Limits,
) -> Result<BeamTrace> {
    options.validate_shared()?;
    beams.validate()?;
    let Some(grids) = super::emission::light_grids(
        scene,
        options,
        (beams.cells, "cells"),
        crate::trace::emission::Discs::Spread,
        progress,
    )?
    else {
        return Ok(BeamTrace::default());
    };
    if let Some(p) = progress {
        p.start(share::job(options, grids.iter().map(|(grid, _)| grid)));
    }
    let mut out = BeamTrace::default();
    let mut layer = SceneLayer::default();
    let mut emitted = glam::DVec3::ZERO;
    // Each grid's pieces of elements, found once for the cost (the rays of the first pass,
    // known before a ray is traced) and every pass.
    let pieces = cost::grid_pieces(scene, beams, &grids);
    cost::first_pass_over(scene, &grids, &pieces, limits).refuse_past(limits.rays)?;
    let budget = Budget::new(limits);
    // The fates of every band's pieces, and the power they started with, summed in order.
    let (mut fates, mut started, mut carried) =
        (Counts::default(), glam::DVec3::ZERO, glam::DVec3::ZERO);
    let mut index = 0; // the grid's in `grids`, which the runs cut in order
    for (run, single) in super::runs(scene, options, &grids) {
        if let Some(p) = progress {
            p.check()?;
        }
        for (grid, _) in run {
            let work = BeamWork {
                scene,
                options,
                beams,
                grid,
                pieces: pieces[index].as_deref(),
                progress,
                budget: &budget,
            };
            index += 1;
            // A grid with structures of its own is a run of one: it is the one they serve.
            let bands = layer.with(scene, options, single, work)?;
            out.cells += grid.len();
            emitted += grid.beam_power();
            // Joined at their exact sizes, each band freed once copied: the output is held
            // once, plus one band.
            out.beams
                .reserve_exact(bands.iter().map(|b| b.beams.len()).sum());
            out.photons
                .reserve_exact(bands.iter().map(|b| b.photons.len()).sum());
            for band in bands {
                out.beams.extend_from_slice(&band.beams);
                out.photons.extend_from_slice(&band.photons);
                out.rays += band.rays;
                fates.add(&band.counts);
                started += band.input;
                carried += band.carried;
            }
        }
    }
    // Summed in f64, as for photons.
    let stored = out
        .beams
        .iter()
        .map(|b| b.power.as_dvec3())
        .sum::<glam::DVec3>()
        + out
            .photons
            .iter()
            .map(|p| p.power.as_dvec3())
            .sum::<glam::DVec3>();
    // What the passes of the reflections carry on is not lost: the pass of code 0 counted it
    // as reflected.
    fates.reflected_power = (fates.reflected_power - carried).max(glam::DVec3::ZERO);
    out.stats = fates.stats(
        out.cells,
        emitted,
        out.beams.len() + out.photons.len(),
        stored,
    );
    out.stats.untraced_power = (emitted - started).max(glam::DVec3::ZERO).as_vec3();
    Ok(out)
}

/// One band's beams, photons and ray count, and scratch buffers.
#[derive(Default)]
struct Band {
    beams: Vec<Beam>,
    photons: Vec<Photon>,
    rays: usize,
    clip: Vec<glam::DVec2>,
    piece: Vec<glam::DVec2>,
    spare: Vec<glam::DVec2>,
    /// The refractive hits of every ray of the band, each ray's in a range.
    arena: Vec<Hit>,
    /// The factor of the current cell's beams and photons ([`EmissionGrid::cell_factor`]).
    factor: Rgb,
    /// The element the current beam started from ([`BeamStart::Elements`]), whose rays must
    /// meet it first; `None` for a cell of the grid.
    seed: Option<crate::trace::layer::Seed>,
    /// The fates of the pieces made so far, and the power their rays started with, W per
    /// channel.
    counts: Counts,
    input: glam::DVec3,
    /// The power a ray of the grid starts with ([`EmissionGrid::corner_power`]).
    ray_power: Rgb,
    /// The band is of a reflection's pass (a code other than 0): its light is the part the
    /// pass of code 0 counted as reflected at that interface.
    reflection: bool,
    /// In a reflection's pass, the power its pieces carry from their reflection on: what the
    /// pass of code 0 counted as reflected and this pass follows, W per channel.
    carried: glam::DVec3,
    /// The most partial reflections a ray of the current piece met so far
    /// ([`Tracer::corner_in`](tracer::Tracer)), and that of each piece of the band done
    /// (beams from the elements), in order: the passes of the reflections a piece can have.
    partial: u32,
    partials: Vec<u32>,
}

impl Band {
    /// Accounts for a piece of `fraction` of a cell (or of the cells' area) of the band's
    /// current factor, whose rays ended as `ends`: each ray's fate and losses, in its share of
    /// the piece, and the power the piece started with. A piece whose rays meet another element
    /// first ([`Fate::Elsewhere`](super::path::Fate)) carries nothing: that element's beams
    /// carry its light.
    fn account(&mut self, ends: &[tracer::End], fraction: f32) {
        let weight = self.factor * (fraction / ends.len() as f32);
        self.counts
            .piece(ends.iter().map(|e| (e.ended, e.power, &e.losses)), weight);
        let started = ends.iter().filter(|e| e.ended != Ended::Nothing);
        if self.reflection {
            // Each ray's power after its reflection: the power it ended with and what it lost
            // from there on.
            for e in started {
                self.carried +=
                    ((e.power + e.losses.absorbed + e.losses.reflected) * weight).as_dvec3();
            }
        } else {
            self.input += (self.ray_power * weight).as_dvec3() * started.count() as f64;
        }
    }
}

/// Tracing the beams of one grid: what every pass of it shares.
#[derive(Clone, Copy)]
struct BeamWork<'a> {
    scene: &'a Scene,
    options: &'a TraceOptions,
    beams: &'a BeamOptions,
    grid: &'a EmissionGrid,
    /// The grid's pieces of elements, where its beams start from them.
    pieces: Option<&'a [elements::Piece]>,
    progress: Option<&'a Progress>,
    budget: &'a Budget,
}

impl GridWork for BeamWork<'_> {
    type Output = Result<Vec<Band>>;

    /// The grid's passes, one per code ([`Split::Code`](super::path::Split)), in order: code
    /// 0 (the transmitted light and total internal reflections), then, with
    /// [`TraceOptions::reflections`] at least 1, the code of each single partial reflection
    /// up to the most its pass met (no ray of the pass could take a reflection further on).
    /// Beams follow one Fresnel reflection at most.
    fn run<I: Accelerator>(self, structures: Structures<'_, I>) -> Self::Output {
        // From the cells, the elements as the grid sees them, for all its passes.
        let occluders = self.pieces.is_none().then(|| {
            visibility::Occluders::new(self.scene, self.grid, &shells::hidden_sides_of(self.scene))
        });
        let pass = |code: u32, reach: Option<&[u32]>, worth: u64| {
            cells::trace_grid(&self, structures, occluders.as_ref(), (code, reach), worth)
        };
        let (mut bands, partial) = pass(0, None, self.grid.len() as u64)?;
        // Beams from the elements: the partial reflections each piece's rays met, in order.
        let every = self.budget.limits.every_piece;
        let reach: Option<Vec<u32>> = self.pieces.filter(|_| !every).map(|_| {
            bands
                .iter()
                .flat_map(|b| b.partials.iter().copied())
                .collect()
        });
        // The passes of the reflections share what the job set aside for them.
        let reserved = share::reflection_reserve(self.options, self.grid);
        let passes = if self.options.reflections > 0 {
            partial.min(u32::BITS)
        } else {
            0
        };
        // None runs where no ray met a partial reflection: nothing of theirs is left to do.
        if passes == 0
            && let Some(p) = self.progress
        {
            p.advance(reserved);
        }
        for m in 0..passes {
            let worth = share::reflection_share(reserved, m, passes);
            bands.extend(pass(1 << m, reach.as_deref(), worth)?.0);
        }
        Ok(bands)
    }
}
