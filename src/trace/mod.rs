//! Photon tracing: from the lights through the refractive objects onto the receivers.
//!
//! Second stage of `scene -> trace -> photon_map -> bake`. It reads the scene and returns plain
//! [`Photon`]s; it knows nothing of the photon map built from them.
//!
//! [`trace_photons`] shoots a grid of rays from each light onto the specular objects and returns
//! the photons landing on receivers; [`trace_beams`] sends the same grid as beams, each cell's
//! flux carried by its corner rays to a footprint on a receiver. [`TraceStats`] accounts for the
//! power of every fate.
//!
//! ```
//! use caustics::scene::{surfaces, DirectionalLight, Material, Scene};
//! use caustics::trace::{trace_photons, TraceOptions};
//! use glam::{Vec2, Vec3};
//! # fn main() -> caustics::Result<()> {
//! let mut scene = Scene::new();
//! let (lo, hi) = (Vec2::splat(-1.0), Vec2::splat(1.0));
//! scene.add_object(surfaces::rectangle(lo, hi, 1.0, Material::refractive(1.5)?)?);
//! let floor = scene.add_object(surfaces::rectangle(lo * 2.0, hi * 2.0, 0.0, Material::receiver())?);
//! scene.add_light(DirectionalLight::new(Vec3::new(0.3, 0.0, -1.0), Vec3::splat(100.0))?);
//! let traced = trace_photons(&scene, &TraceOptions::default().photons(10_000).reflections(0))?;
//! // Every photon on the floor travels down, bent towards the normal by the glass.
//! assert!(traced.photons.iter().all(|p| p.object == floor && p.direction.z < 0.0));
//! let stats = &traced.stats;
//! let accounted = stats.accounted_power();
//! assert!((accounted - stats.emitted_power).abs().max_element() <= 1e-3 * stats.emitted_power.x);
//! # Ok(()) }
//! ```

mod beam;
mod brute_force;
mod bvh;
mod direction_grid;
mod driver;
mod emission;
mod first;
mod grid;
mod interface;
mod intersect;
mod layer;
mod medium;
mod offset;
mod onward;
mod optics;
mod options;
mod packed;
mod path;
mod query;
mod roulette;
mod seed;
#[cfg(feature = "serde")]
mod serial;
mod stats;
mod structures;
#[cfg(test)]
mod tests;
mod two_level;
mod wide;

pub use beam::{Beam, BeamCost, BeamTrace, beam_cost, trace_beams, trace_beams_with_progress};
pub(crate) use brute_force::BruteForce;
pub(crate) use bvh::Bvh;
pub use intersect::ElementTest;
#[cfg(test)]
pub(crate) use intersect::Ray;
pub(crate) use intersect::{Hit, RaySpace};
#[cfg(test)]
pub(crate) use intersect::{intersect_element, intersect_element_watertight};
pub use options::{Acceleration, BeamOptions, BeamStart, MAX_SUBDIVISIONS, Normals, TraceOptions};
#[cfg(test)]
pub(crate) use query::Intersector;
pub use stats::TraceStats;
pub(crate) use two_level::TwoLevel;

/// The structures behind [`trace_photons`], for the crate's benchmarks and figures (the
/// `internals` feature): not part of the public API, and without its stability.
#[cfg(feature = "internals")]
pub(crate) mod internals {
    pub use super::brute_force::BruteForce;
    pub use super::bvh::Bvh;
    pub use super::emission::internals::{EmissionGrid, emission_grid};
    pub use super::intersect::{
        Hit, Ray, RaySpace, intersect_element, intersect_element_watertight,
    };
    pub use super::optics::{Refraction, fresnel_transmittance, reflect, refract};
    pub use super::query::Intersector;
    pub use super::two_level::TwoLevel;
}

use glam::Vec3;

use crate::Rgb;
#[cfg(doc)]
use crate::error::Error;
use crate::error::Result;
use crate::geometry::reserve_in_steps;
use crate::progress::Progress;
use crate::scene::{ObjectId, Scene};
use crate::trace::emission::EmissionGrid;
use emission::light_grids;
use interface::Losses;
use path::{Path, Pending, Split, Structures};
use query::Accelerator;
use roulette::Draws;
use stats::Counts;
use structures::{GridWork, SceneLayer, runs};

/// A photon stored on a receiver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Photon {
    /// Where it landed.
    pub position: Vec3,
    /// Its unit direction of travel when it landed (the incident direction, pointing into the
    /// surface).
    pub direction: Vec3,
    /// Its power, W per RGB channel.
    pub power: Rgb,
    /// The receiver it landed on.
    pub object: ObjectId,
    /// The element of that receiver.
    pub element: u32,
}

/// What [`trace_photons`] returns: the photons stored on receivers, in emission order, and what
/// became of the others.
///
/// ```
/// use caustics::photon_map::PhotonMap;
/// use caustics::scene::{surfaces, DirectionalLight, Material, Scene};
/// use caustics::trace::{trace_photons, TraceOptions};
/// use glam::{Vec2, Vec3};
/// # fn main() -> caustics::Result<()> {
/// let mut scene = Scene::new();
/// scene.add_object(surfaces::rectangle(Vec2::ZERO, Vec2::ONE, 1.0, Material::refractive(1.5)?)?);
/// scene.add_object(surfaces::rectangle(Vec2::ZERO, Vec2::ONE, 0.0, Material::receiver())?);
/// scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::ONE)?);
/// let traced = trace_photons(&scene, &TraceOptions::default().photons(1_000))?;
/// assert_eq!(traced.stats.stored, traced.photons.len());
/// // Every ray refracts onto the floor; the part the glass reflects goes back up to the sky.
/// assert_eq!(traced.stats.stored, traced.stats.emitted);
/// assert_eq!(traced.stats.escaped, traced.stats.branches);
/// let map = PhotonMap::build(traced.photons)?;
/// assert!(!map.is_empty());
/// # Ok(()) }
/// ```
#[derive(Clone, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct PhotonTrace {
    /// The photons stored on receivers, in emission order.
    pub photons: Vec<Photon>,
    /// What became of every photon emitted.
    pub stats: TraceStats,
}

impl PhotonTrace {
    /// The photons and the stats, apart.
    #[must_use]
    pub fn into_parts(self) -> (Vec<Photon>, TraceStats) {
        (self.photons, self.stats)
    }
}

impl From<PhotonTrace> for Vec<Photon> {
    fn from(trace: PhotonTrace) -> Self {
        trace.photons
    }
}

/// Traces photons from every light of `scene`, returning the photons stored on receivers (in
/// emission order) and what became of the others.
///
/// Each light sends a grid of rays over each specular object's bounds as it sees them (a cell
/// per photon, as square as the footprint allows), one grid for objects whose footprints
/// overlap, so no ray is spent on the gaps between objects apart: a directional light's
/// parallel rays from a plane across it (a grid per direction of a sun's disc), a point or spot
/// light's rays from its position over each face of the cube of directions around it that sees
/// the object, each carrying the intensity times its cell's solid angle. A ray that hits a
/// refractive element is refracted by Snell's law (entering when it meets the element's front,
/// the side its normal points to, leaving otherwise), its power scaled by the Fresnel
/// transmittance and, on entering, by the object's transmittance colour; past the critical
/// angle it is totally reflected instead. Each ray knows the refractive objects it is inside,
/// innermost last (up to eight at once): it enters an object from the medium it is in (air, of
/// index 1, outside everything) and leaves it into the medium around it, so glass inside water
/// refracts by the pair's indices. Inside an object of [`Refractive::with_absorption`] its power
/// falls by `exp(-sigma d)` over each distance `d` it travels there (Beer-Lambert). A ray that
/// hits a conductor (a mirror, a metal) is reflected, its power scaled by the conductor's
/// reflectance per channel. It goes on through as many events as it meets, up to
/// [`TraceOptions::max_depth`]. It is stored where it lands on a receiver after at least one
/// specular event (the paper's caustic photons) and stops there; direct hits on a receiver are
/// not stored. The power Fresnel reflects at a transmitting interface is followed as a path of
/// its own, up to [`TraceOptions::reflections`] reflections along a path (a small part by an
/// unbiased roulette, [`TraceOptions::reflection_roulette`]); past that, [`TraceStats`] counts
/// it, with the power of every other
/// fate, so that they add up to the power emitted.
///
/// [`Refractive::with_absorption`]: crate::scene::Refractive::with_absorption
///
/// A scene with no refractive object (or none the light sees) gives no photons.
///
/// Deterministic: photon `i`'s path depends only on the scene, the options and `i`, so the result
/// is the same bits at any rayon thread count. [`trace_photons_with_progress`] reports the
/// photons traced as it goes, and stops once cancelled.
///
/// # Errors
/// [`Error::ZeroPhotons`], [`Error::TooManyPhotons`], [`Error::InvalidOption`] for a zero
/// `max_depth` or, in a scene with a dispersive medium, fewer photons than
/// [`TraceOptions::spectral_bands`], [`Error::NoLight`] for a scene without lights,
/// [`Error::NonFinitePower`] for a light whose photons' power (or the lights' together) would
/// overflow, [`Error::VanishingPower`] for one whose photons' power would underflow,
/// [`Error::SceneTooLarge`] past
/// [`TraceOptions::MAX_SCENE_ELEMENTS`].
pub fn trace_photons(scene: &Scene, options: &TraceOptions) -> Result<PhotonTrace> {
    trace(scene, options, None)
}

/// [`trace_photons`], reporting the photons traced of the whole job to `progress` as it goes
/// and stopping with [`Error::Cancelled`] soon after [`Progress::cancel`] (another thread
/// polling and cancelling): no partial result is returned. The result is the same bits as
/// without a progress.
///
/// ```
/// use caustics::progress::Progress;
/// use caustics::scene::{surfaces, DirectionalLight, Material, Scene};
/// use caustics::trace::{trace_photons_with_progress, TraceOptions};
/// use glam::{Vec2, Vec3};
/// # fn main() -> caustics::Result<()> {
/// let mut scene = Scene::new();
/// scene.add_object(surfaces::rectangle(Vec2::ZERO, Vec2::ONE, 1.0, Material::refractive(1.33)?)?);
/// scene.add_object(surfaces::rectangle(Vec2::ZERO, Vec2::ONE, 0.0, Material::receiver())?);
/// scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::ONE)?);
/// let progress = Progress::new();
/// let options = TraceOptions::default();
/// let traced = trace_photons_with_progress(&scene, &options, &progress)?;
/// assert_eq!(progress.fraction(), 1.0);
/// progress.cancel();
/// let cancelled = trace_photons_with_progress(&scene, &options, &progress);
/// assert!(matches!(cancelled, Err(caustics::Error::Cancelled)));
/// # Ok(()) }
/// ```
///
/// # Errors
/// As [`trace_photons`]; [`Error::Cancelled`] once `progress` is cancelled.
pub fn trace_photons_with_progress(
    scene: &Scene,
    options: &TraceOptions,
    progress: &Progress,
) -> Result<PhotonTrace> {
    trace(scene, options, Some(progress))
}

/// Photons traced per block: the grain of parallel work, progress and cancellation.
const BLOCK: usize = 4096;

fn trace(
    scene: &Scene,
    options: &TraceOptions,
    progress: Option<&Progress>,
) -> Result<PhotonTrace> {
    let mut photons = Vec::new();
    options.validate()?;
    let Some(grids) = light_grids(
        scene,
        options,
        (options.photons, "photons"),
        emission::Discs::Directions,
        progress,
    )?
    else {
        return Ok(PhotonTrace {
            photons,
            stats: TraceStats::default(),
        });
    };
    let (mut emitted, mut emitted_power) = (0, glam::DVec3::ZERO);
    let mut fates = Counts::default();
    let mut layer = SceneLayer::default();
    for (run, single) in runs(scene, options, &grids) {
        if let Some(p) = progress {
            p.check()?;
        }
        let counts = layer.with(
            scene,
            options,
            single,
            PhotonWork {
                scene,
                options,
                run,
                progress,
                photons: &mut photons,
            },
        )?;
        for (grid, _) in run {
            emitted += grid.lit();
            emitted_power += grid.total_power();
        }
        fates.add(&counts);
    }
    photons.shrink_to_fit();
    // Summed in f64: a float sum of millions of equal f32 powers drifts by percents.
    let stored_power = photons.iter().map(|p| p.power.as_dvec3()).sum();
    let stats = fates.stats(emitted, emitted_power, photons.len(), stored_power);
    Ok(PhotonTrace { photons, stats })
}

/// Tracing the photons of a run of grids.
struct PhotonWork<'a> {
    scene: &'a Scene,
    options: &'a TraceOptions,
    run: &'a [(EmissionGrid, u64)],
    progress: Option<&'a Progress>,
    /// Where the run's photons are appended.
    photons: &'a mut Vec<Photon>,
}

impl GridWork for PhotonWork<'_> {
    type Output = Result<Counts>;

    fn run<I: Accelerator>(self, structures: Structures<'_, I>) -> Self::Output {
        trace_grids(
            self.scene,
            structures,
            self.options,
            self.run,
            self.progress,
            self.photons,
        )
    }
}

/// The photons of `grids` (each with its jitter seed), in blocks traced in parallel, appended
/// to `photons` in index order (grid by grid, each block's in emission order), so the result
/// does not depend on the scheduling; the rest are counted. Cancellation is checked before each
/// block. A grid's own structures are given only with a single grid.
///
/// The blocks are handed out in index order and each one traced is appended as soon as those
/// before it are, so the photons are written once into `photons` and only the few blocks
/// finished out of order wait beside it.
fn trace_grids<I: Accelerator>(
    scene: &Scene,
    structures: Structures<'_, I>,
    options: &TraceOptions,
    grids: &[(EmissionGrid, u64)],
    progress: Option<&Progress>,
    photons: &mut Vec<Photon>,
) -> Result<Counts> {
    debug_assert!(grids.len() == 1 || !structures.has_light_structures());
    // Every ray of a parallel grid has the same direction: its ray space and reciprocal are
    // computed once per grid, the ray space moved to each origin.
    let prepared: Vec<_> = grids
        .iter()
        .map(|(grid, seed)| {
            let hash = crate::sampling::hash_seed(*seed);
            (first::parallel_space(grid), hash)
        })
        .collect();
    let blocks: Vec<(usize, usize)> = grids
        .iter()
        .enumerate()
        .flat_map(|(g, (grid, _))| (0..grid.len().div_ceil(BLOCK)).map(move |b| (g, b)))
        .collect();
    let trace_block = |(g, b): (usize, usize)| {
        let grid = &grids[g].0;
        // The grid's seed hash: the rays' jitter (where on) and the roulette's draws.
        let (parallel, hash) = prepared[g];
        let seed_hash = options.jitter.then_some(hash);
        let range = b * BLOCK..((b + 1) * BLOCK).min(grid.len());
        let mut block = PhotonBlock {
            photons: Vec::with_capacity(BLOCK),
            counts: Counts::default(),
            rays: range.len(),
        };
        // The ray's cell, stepped along the rows rather than divided out per ray.
        let mut cell = grid.cell_of(range.start);
        // The paths split off a ray, waiting: empty again once each ray's are followed.
        let mut pending = Pending::new();
        for i in range {
            let here = cell;
            cell[0] += 1;
            if cell[0] == grid.row_len() {
                cell = [0, cell[1] + 1];
            }
            // A spot's cells outside its cone send no ray.
            let Some(power) = grid.cell_power(here) else {
                continue;
            };
            let ab = grid.coordinates_in_cell(i, here, seed_hash);
            let (ray, first) = first::emitted_ray(grid, ab, parallel, None);
            let mut losses = Losses::default();
            let mut next = Some(Path::emitted(ray, power));
            let mut draws = Draws::new(hash, i as u64);
            // The emitted path, then the paths split off it at Fresnel reflections, last first.
            while let Some(path) = next {
                let mut split = Split::Push(&mut pending, &mut draws);
                let (fate, _) = path::follow(
                    scene,
                    structures,
                    options,
                    path,
                    first,
                    &mut losses,
                    &mut split,
                    &mut (),
                );
                block.counts.record(fate, &mut block.photons);
                next = pending.pop();
                block.counts.branches += usize::from(next.is_some());
            }
            block.counts.lost(&losses);
        }
        Ok(block)
    };
    let mut joined = Joined {
        photons,
        rays_left: grids.iter().map(|(grid, _)| grid.len()).sum(),
        counts: Counts::default(),
    };
    let units = |b: usize| {
        let (g, b) = blocks[b];
        (((b + 1) * BLOCK).min(grids[g].0.len()) - b * BLOCK) as u64
    };
    driver::drive(
        driver::Blocks {
            count: blocks.len(),
            progress,
            units,
        },
        |b| trace_block(blocks[b]),
        |block| joined.append(block),
    )?;
    // In block order: the powers' sums are the same bits at any thread count.
    Ok(joined.counts)
}

/// The photons one block stored, the fates of the rest, and its rays.
struct PhotonBlock {
    photons: Vec<Photon>,
    counts: Counts,
    rays: usize,
}

/// The photons and counts of the blocks traced so far, joined in block order.
struct Joined<'a> {
    photons: &'a mut Vec<Photon>,
    /// The rays of the blocks not appended yet.
    rays_left: usize,
    /// The counts of the blocks joined, summed in block order.
    counts: Counts,
}

impl Joined<'_> {
    /// Appends the next block's photons, the buffer grown in steps (not doubled) and never
    /// past a photon for each ray left to trace, unless paths split off at reflections store
    /// more (then in steps alone).
    fn append(&mut self, block: PhotonBlock) {
        let bound = if block.photons.len() > block.rays {
            usize::MAX
        } else {
            self.photons.len() + self.rays_left
        };
        self.rays_left -= block.rays;
        reserve_in_steps(self.photons, block.photons.len(), bound);
        self.photons.extend_from_slice(&block.photons);
        self.counts.add(&block.counts);
    }
}
