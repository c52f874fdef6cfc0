//! Photon tracing: from the lights through the refractive objects onto the receivers.
//!
//! Second stage of `scene -> trace -> photon_map -> bake`. It reads the scene and returns plain
//! [`Photon`]s; it knows nothing of the photon map built from them.

mod beam;
mod bvh;
mod direction_grid;
mod grid;
mod intersect;
mod offset;
mod onward;
mod optics;
mod packed;
mod two_level;

pub(crate) use beam::invalid_reason as beam_invalid_reason;
pub use beam::{Beam, BeamTrace, MAX_SUBDIVISIONS, trace_beams, trace_beams_with_progress};
pub use bvh::Bvh;
pub use intersect::{
    BruteForce, ElementTest, Hit, Intersector, Ray, RaySpace, intersect_element,
    intersect_element_watertight,
};
pub use optics::{Refraction, fresnel_transmittance, reflect, refract};
pub use two_level::TwoLevel;

use glam::Vec3;
use rayon::prelude::*;

use crate::Rgb;
use crate::error::{Error, Result};
use crate::progress::Progress;
use crate::scene::{EmissionGrid, Material, ObjectId, Refractive, Scene};
use direction_grid::DirectionGrid;
use intersect::Prepared;
use onward::Onward;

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

/// How intersections are found. Every choice gives the same hits (the same elements at the same
/// `t`, bit for bit), so the same photons and beams; they differ in speed alone.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum Acceleration {
    /// The [`TwoLevel`] structure over the scene (the default), built once for all lights: a
    /// uniform 2D grid for each object shaped like a height field (a water surface), one SAH
    /// bounding volume hierarchy over every other element. A directional light whose photons
    /// are many against the scene's elements also gets structures of its own, built when its
    /// photons are traced (as [`Acceleration::PerLight`]); a light of few photons uses the
    /// scene's alone, so that many lights cost about their photons, not a build each.
    /// `docs/PERFORMANCE.md` measures it.
    #[default]
    Auto,
    /// [`Acceleration::Auto`] with every light's own structures built whatever its photon count:
    /// the light's first hits from a grid over its emission plane (each element listed by depth
    /// with its edges as seen along the light, which decide most rays without the element test),
    /// and with [`Normals::Flat`] a photon's second hit without the water's grid where the
    /// element it leaves is clear of the rest of the water along its refracted direction.
    PerLight,
    /// One SAH bounding volume hierarchy over all elements ([`Bvh`]): for scenes without a
    /// height-field-like object, `Auto` is this.
    Bvh,
    /// The paper's every-ray-against-every-element loop ([`BruteForce`]): the reference, slow on
    /// large scenes.
    BruteForce,
}

/// Which normal refracts a photon at a hit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum Normals {
    /// The element's own plane normal (the paper's polygons): exact for faceted objects (a
    /// prism, a cut gem). On a tessellated smooth surface every facet sends a parallel beam, so the
    /// caustic is a mosaic of the facets.
    #[default]
    Flat,
    /// The vertex normals interpolated at the hit
    /// ([`Object::interpolated_normal`](crate::scene::Object::interpolated_normal)): a tessellated
    /// smooth surface (water) refracts as the smooth surface would, giving smooth caustic curves
    /// already at coarse tessellations. Wrong across sharp edges, whose vertex normals are
    /// averages. Where the interpolated normal would send a photon back through the plane it is
    /// crossing, the flat normal is used for that event.
    Interpolated,
}

/// Options of [`trace_photons`], built from [`TraceOptions::default`] by value:
///
/// ```
/// use caustics::trace::TraceOptions;
/// let options = TraceOptions::default().photons(250_000).seed(7).fresnel(false);
/// assert_eq!(options.photon_count(), 250_000);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TraceOptions {
    photons: usize,
    seed: u64,
    jitter: bool,
    fresnel: bool,
    max_depth: u32,
    acceleration: Acceleration,
    normals: Normals,
    element_test: ElementTest,
    beam_subdivisions: u32,
}

impl TraceOptions {
    /// The largest photon count accepted: 2^26 (67 million). Each stored [`Photon`] takes 44
    /// bytes, and tracing holds them twice at its peak (per-thread lists, then the joined one), so
    /// the cap bounds tracing's memory to about 6 GiB.
    pub const MAX_PHOTONS: usize = 1 << 26;

    /// The number of photons (rays) emitted in all, shared between the lights in proportion to
    /// the power they send onto the refractive objects. Each light's grid has `nu x nv` rays, at
    /// most its share. Default 100,000.
    #[must_use]
    pub fn photons(mut self, photons: usize) -> Self {
        self.photons = photons;
        self
    }

    /// The seed of the jitter. Default 0.
    #[must_use]
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// Whether each ray starts at a random point of its grid cell (stratified sampling, drawn from
    /// the seed and the photon index) rather than at the cell's centre (the paper's grid).
    /// Default `true`: jitter breaks the moire between the grid and regular geometry.
    #[must_use]
    pub fn jitter(mut self, jitter: bool) -> Self {
        self.jitter = jitter;
        self
    }

    /// Whether the exact Fresnel transmittance scales the power at each refraction. Default
    /// `true`; `false` is the paper's behaviour (all power transmitted).
    #[must_use]
    pub fn fresnel(mut self, fresnel: bool) -> Self {
        self.fresnel = fresnel;
        self
    }

    /// The most specular events (refractions and total internal reflections) a photon may
    /// undergo; a photon needing more is dropped. Default 16.
    #[must_use]
    pub fn max_depth(mut self, max_depth: u32) -> Self {
        self.max_depth = max_depth;
        self
    }

    /// How intersections are found. Default [`Acceleration::Auto`]; all give the same hits (the
    /// same elements at the same `t`, bit for bit), so the same photons.
    #[must_use]
    pub fn acceleration(mut self, acceleration: Acceleration) -> Self {
        self.acceleration = acceleration;
        self
    }

    /// Which normal refracts photons. Default [`Normals::Flat`], the paper's.
    #[must_use]
    pub fn normals(mut self, normals: Normals) -> Self {
        self.normals = normals;
        self
    }

    /// Which point-in-polygon test decides hits. Default [`ElementTest::Watertight`], which
    /// guarantees that no photon slips through a closed mesh between elements, nor is counted
    /// twice, even where the surface bends; [`ElementTest::Paper`] is the paper's test exactly.
    #[must_use]
    pub fn element_test(mut self, test: ElementTest) -> Self {
        self.element_test = test;
        self
    }

    /// How many times [`trace_beams`] splits a triangle of a cell whose corner rays part ways
    /// (each split is in four) before tracing what is left as one photon. Default 3: a cell is
    /// resolved down to 1/128 of its area where its corners part ways. At most
    /// [`MAX_SUBDIVISIONS`]; photon tracing ignores it.
    #[must_use]
    pub fn beam_subdivisions(mut self, levels: u32) -> Self {
        self.beam_subdivisions = levels;
        self
    }

    /// The photon count asked for.
    #[must_use]
    pub fn photon_count(&self) -> usize {
        self.photons
    }

    fn validate(&self) -> Result<()> {
        if self.photons == 0 {
            return Err(Error::ZeroPhotons);
        }
        if self.photons > Self::MAX_PHOTONS {
            return Err(Error::TooManyPhotons {
                requested: self.photons,
                max: Self::MAX_PHOTONS,
            });
        }
        if self.beam_subdivisions > MAX_SUBDIVISIONS {
            return Err(Error::InvalidOption {
                name: "beam_subdivisions",
                value: f64::from(self.beam_subdivisions),
                reason: "at most trace::MAX_SUBDIVISIONS (8) splits: 4^8 triangles per cell",
            });
        }
        if self.max_depth == 0 {
            return Err(Error::InvalidOption {
                name: "max_depth",
                value: 0.0,
                reason: "a photon needs at least one specular event to be stored",
            });
        }
        Ok(())
    }
}

impl Default for TraceOptions {
    fn default() -> Self {
        Self {
            photons: 100_000,
            seed: 0,
            jitter: true,
            fresnel: true,
            max_depth: 16,
            acceleration: Acceleration::Auto,
            normals: Normals::Flat,
            element_test: ElementTest::Watertight,
            beam_subdivisions: 3,
        }
    }
}

/// What became of the photons of a [`trace_photons_with_stats`] run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TraceStats {
    /// Rays emitted by all lights.
    pub emitted: usize,
    /// Photons stored on receivers.
    pub stored: usize,
    /// Total power emitted, W per channel.
    pub emitted_power: Rgb,
    /// Total power stored on receivers, W per channel.
    pub stored_power: Rgb,
    /// Rays that hit a receiver before any specular event (direct light, not a caustic).
    pub direct: usize,
    /// Photons that left the scene.
    pub escaped: usize,
    /// Photons dropped after [`TraceOptions::max_depth`] specular events.
    pub too_deep: usize,
    /// Photons whose power fell to zero (a black transmittance, grazing incidence).
    pub absorbed: usize,
}

/// Counts of the photons not stored, per block.
#[derive(Default)]
struct Counts {
    direct: usize,
    escaped: usize,
    too_deep: usize,
    absorbed: usize,
}

/// What one traced ray became.
enum Fate {
    Stored(Photon),
    Direct,
    Escaped,
    TooDeep,
    Absorbed,
}

/// Traces photons from every light of `scene` and returns those stored on receivers, in emission
/// order. See [`trace_photons_with_stats`].
///
/// # Errors
/// As [`trace_photons_with_stats`].
pub fn trace_photons(scene: &Scene, options: &TraceOptions) -> Result<Vec<Photon>> {
    trace_photons_with_stats(scene, options).map(|(p, _)| p)
}

/// Traces photons from every light of `scene`, returning the photons stored on receivers (in
/// emission order) and what became of the others.
///
/// Each light sends a grid of rays over the projection of each refractive object's bounds
/// ([`Light::emission_grid`](crate::scene::Light::emission_grid)), one grid for objects whose
/// projections overlap, so no ray is spent on the gaps between objects apart. A ray that hits a refractive
/// element is refracted by Snell's law (entering when it meets the element's front, the side its
/// normal points to, from air of index 1, and leaving into air otherwise), its power scaled by
/// the Fresnel transmittance and, on entering, by the object's transmittance colour; past the
/// critical angle it is totally reflected instead. It goes on through as many interfaces as it
/// meets, up to [`TraceOptions::max_depth`]. It is stored where it lands on a receiver after at
/// least one specular event (the paper's caustic photons) and stops there; direct hits on a
/// receiver are not stored. The power Fresnel reflects at a transmitting interface is not traced.
///
/// A scene with no refractive object (or none the light sees) gives no photons.
///
/// Deterministic: photon `i`'s path depends only on the scene, the options and `i`, so the result
/// is the same bits at any rayon thread count.
///
/// # Errors
/// [`Error::ZeroPhotons`], [`Error::TooManyPhotons`], [`Error::InvalidOption`] for a zero
/// `max_depth`, [`Error::NoLight`] for a scene without lights, [`Error::NonFinitePower`] for a
/// light whose photons' power would overflow.
pub fn trace_photons_with_stats(
    scene: &Scene,
    options: &TraceOptions,
) -> Result<(Vec<Photon>, TraceStats)> {
    trace(scene, options, None)
}

/// [`trace_photons_with_stats`], reporting to `progress` (photons traced of the total) and
/// stopping with [`Error::Cancelled`] soon after [`Progress::cancel`]: no partial result is
/// returned. The photons are the same bits as without a progress.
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
/// let (photons, _) = trace_photons_with_progress(&scene, &TraceOptions::default(), &progress)?;
/// assert_eq!(progress.fraction(), 1.0);
/// progress.cancel();
/// let cancelled = trace_photons_with_progress(&scene, &TraceOptions::default(), &progress);
/// assert!(matches!(cancelled, Err(caustics::Error::Cancelled)));
/// # Ok(()) }
/// ```
///
/// # Errors
/// As [`trace_photons_with_stats`], and [`Error::Cancelled`].
pub fn trace_photons_with_progress(
    scene: &Scene,
    options: &TraceOptions,
    progress: &Progress,
) -> Result<(Vec<Photon>, TraceStats)> {
    trace(scene, options, Some(progress))
}

/// Photons of one emission grid per element of the scene from which
/// [`Acceleration::Auto`] builds that grid's own structures (the first-hit grid over its
/// emission plane and the second-hit shortcut). Their build visits every element of the scene
/// and costs, per element, several times what they save per photon; below this many photons a
/// grid's photons take the scene's structure alone, built once for all lights, so that many
/// lights of few photons each cost about their photons, not a build each. Every structure gives
/// the same hits, so the photons do not depend on it.
const LIGHT_STRUCTURES_PAY: usize = 8;

/// Photons traced per block: the grain of parallel work, progress and cancellation.
const BLOCK: usize = 4096;

fn trace(
    scene: &Scene,
    options: &TraceOptions,
    progress: Option<&Progress>,
) -> Result<(Vec<Photon>, TraceStats)> {
    let mut stats = TraceStats::default();
    let mut photons = Vec::new();
    let Some(grids) = light_grids(scene, options, progress)? else {
        return Ok((photons, stats));
    };
    let mut emitted_power = glam::DVec3::ZERO;
    let elements: usize = scene.objects().iter().map(|o| o.elements().len()).sum();
    // Whether a grid gets structures of its own (see `LIGHT_STRUCTURES_PAY`).
    let own = |grid: &EmissionGrid| match options.acceleration {
        Acceleration::PerLight => true,
        Acceleration::Auto => grid.len() >= LIGHT_STRUCTURES_PAY * elements,
        _ => false,
    };
    // Built at the first grid: a scene whose lights see nothing needs none.
    let (mut bvh, mut two_level) = (None, None);
    let mut rest = &grids[..];
    while !rest.is_empty() {
        // A grid with structures of its own is traced alone; the grids up to the next such one
        // are traced together, their blocks in one parallel pass, so that lights of few photons
        // each keep both threads busy.
        let n = if own(&rest[0].0) {
            1
        } else {
            rest.iter().position(|g| own(&g.0)).unwrap_or(rest.len())
        };
        let (run, tail) = rest.split_at(n);
        rest = tail;
        let chunks = match options.acceleration {
            Acceleration::Auto | Acceleration::PerLight => {
                if let Some(p) = progress {
                    p.check()?;
                }
                // The light's first-hit grid does not need the scene's structure: both are built
                // at once, each filling the other's serial parts.
                let single = own(&run[0].0).then_some(&run[0].0);
                let (built, first) = rayon::join(
                    || two_level.is_none().then(|| TwoLevel::build(scene)),
                    || single.and_then(|grid| DirectionGrid::build(scene, grid)),
                );
                let two_level: &TwoLevel = match built {
                    Some(built) => two_level.insert(built),
                    None => two_level.get_or_insert_with(|| TwoLevel::build(scene)),
                };
                let onward = match (options.normals, single) {
                    (Normals::Flat, Some(grid)) => Onward::build(scene, two_level, grid, options),
                    _ => None,
                };
                let parts = (two_level, first.as_ref(), onward.as_ref());
                trace_grids(scene, parts, options, run, progress)?
            }
            Acceleration::Bvh => {
                let bvh = bvh.get_or_insert_with(|| Bvh::build(scene));
                trace_grids(scene, (&*bvh, None, None), options, run, progress)?
            }
            Acceleration::BruteForce => {
                trace_grids(scene, (&BruteForce, None, None), options, run, progress)?
            }
        };
        for (grid, _) in run {
            stats.emitted += grid.len();
            emitted_power += grid.photon_power().as_dvec3() * grid.len() as f64;
        }
        join_blocks(&mut photons, &chunks);
        for (_, counts) in chunks {
            stats.direct += counts.direct;
            stats.escaped += counts.escaped;
            stats.too_deep += counts.too_deep;
            stats.absorbed += counts.absorbed;
        }
    }
    stats.emitted_power = emitted_power.as_vec3();
    stats.stored = photons.len();
    // Summed in f64: a float sum of millions of equal f32 powers drifts by percents.
    stats.stored_power = photons
        .iter()
        .map(|p| p.power.as_dvec3())
        .sum::<glam::DVec3>()
        .as_vec3();
    Ok((photons, stats))
}

/// Every light's emission grid with its jitter seed.
type LightGrids = Vec<(EmissionGrid, u64)>;

/// Every light's emission grids (one per target: see
/// [`Light::emission_targets`](crate::scene::Light::emission_targets)), each with its jitter
/// seed; `None` if no light sends power onto the refractive objects. Validates the options and starts
/// `progress` on the whole job.
fn light_grids(
    scene: &Scene,
    options: &TraceOptions,
    progress: Option<&Progress>,
) -> Result<Option<LightGrids>> {
    options.validate()?;
    if let Some(p) = progress {
        p.check()?;
    }
    if scene.lights().is_empty() {
        return Err(Error::NoLight);
    }
    let boxes: Vec<_> = scene
        .objects()
        .iter()
        .filter(|o| matches!(o.material(), Material::Refractive(_)))
        .map(crate::scene::Object::bounds)
        .collect();
    let bounds = scene.bounds();
    // Each light's targets (the refractive objects, those whose footprints overlap merged) and
    // the power it sends onto each.
    let targets: Vec<Vec<(crate::scene::Aabb, f64)>> = scene
        .lights()
        .iter()
        .map(|l| {
            l.emission_targets(&boxes)
                .into_iter()
                .map(|t| (t, l.power_onto(t)))
                .collect()
        })
        .collect();
    let total: f64 = targets.iter().flatten().map(|t| t.1).sum();
    if total.is_nan() || total <= 0.0 {
        return Ok(None);
    }
    // Every grid first, so that the progress knows the whole job.
    let mut grids = Vec::new();
    let mut first_index = 0u64;
    for (index, (light, targets)) in scene.lights().iter().zip(&targets).enumerate() {
        for &(target, power) in targets {
            let share = ((options.photons as f64 * (power / total)).round() as usize).max(1);
            let Some(grid) = light.emission_grid(target, bounds, share) else {
                continue;
            };
            let light_power = grid.photon_power().as_dvec3() * grid.len() as f64;
            if !grid.photon_power().is_finite() || !light_power.as_vec3().is_finite() {
                return Err(Error::NonFinitePower { light: index });
            }
            grids.push((grid, options.seed.wrapping_add(first_index)));
            first_index += grid.len() as u64;
        }
    }
    if let Some(p) = progress {
        p.start(first_index);
    }
    Ok(Some(grids))
}

/// The photons of `grids` (each with its jitter seed), in blocks traced in parallel, each
/// keeping its photons in emission order and counting the rest; the blocks are returned in
/// index order (grid by grid), so the result does not depend on the scheduling. Cancellation is
/// checked before each block. `first_hits` and `onward`, a grid's own structures, are given
/// only with a single grid.
fn trace_grids<I: Prepared>(
    scene: &Scene,
    (intersector, first_hits, onward): (&I, Option<&DirectionGrid>, Option<&Onward<'_>>),
    options: &TraceOptions,
    grids: &[(EmissionGrid, u64)],
    progress: Option<&Progress>,
) -> Result<Vec<(Vec<Photon>, Counts)>> {
    debug_assert!(grids.len() == 1 || (first_hits.is_none() && onward.is_none()));
    // Every ray of a grid has the same direction: its ray space and reciprocal are computed
    // once per grid, the ray space moved to each origin.
    let prepared: Vec<(RaySpace, Vec3, Option<u64>)> = grids
        .iter()
        .map(|(grid, seed)| {
            let (origin, direction) = grid.ray(0, None);
            let seed_hash = options.jitter.then(|| crate::sampling::hash_seed(*seed));
            (
                RaySpace::new(&Ray::new(origin, direction)),
                direction.recip(),
                seed_hash,
            )
        })
        .collect();
    let blocks: Vec<(usize, usize)> = grids
        .iter()
        .enumerate()
        .flat_map(|(g, (grid, _))| (0..grid.len().div_ceil(BLOCK)).map(move |b| (g, b)))
        .collect();
    blocks
        .into_par_iter()
        .map(|(g, b)| {
            if let Some(p) = progress {
                p.check()?;
            }
            let grid = &grids[g].0;
            let (space, inv, seed_hash) = prepared[g];
            let range = b * BLOCK..((b + 1) * BLOCK).min(grid.len());
            let n = range.len() as u64;
            let mut stored = Vec::with_capacity(range.len());
            let mut counts = Counts::default();
            // The ray's cell, stepped along the rows rather than divided out per ray.
            let mut cell = grid.cell_of(range.start);
            for i in range {
                let ab = grid.coordinates_in_cell(i, cell, seed_hash);
                let (origin, direction) = (grid.point(ab.0, ab.1), grid.direction());
                cell[0] += 1;
                if cell[0] == grid.row_len() {
                    cell = [0, cell[1] + 1];
                }
                let ray = Ray::new(origin, direction);
                let first = FirstRay {
                    space: space.moved_to(origin),
                    inv,
                    grid: first_hits.map(|g| (g, ab)),
                    onward,
                };
                match trace_one(scene, intersector, options, ray, first, grid.photon_power()) {
                    Fate::Stored(p) => stored.push(p),
                    Fate::Direct => counts.direct += 1,
                    Fate::Escaped => counts.escaped += 1,
                    Fate::TooDeep => counts.too_deep += 1,
                    Fate::Absorbed => counts.absorbed += 1,
                }
            }
            if let Some(p) = progress {
                p.advance(n);
            }
            Ok((stored, counts))
        })
        .collect()
}

/// Appends the blocks' photons to `photons` in block order, copying the blocks in parallel
/// (each into its own slice of the output).
fn join_blocks(photons: &mut Vec<Photon>, blocks: &[(Vec<Photon>, Counts)]) {
    let start = photons.len();
    let added: usize = blocks.iter().map(|b| b.0.len()).sum();
    // Filled in parallel first, so the fresh memory is touched by both threads.
    photons.par_extend(rayon::iter::repeat_n(EMPTY_PHOTON, added));
    let mut rest = &mut photons[start..];
    let mut slices = Vec::with_capacity(blocks.len());
    for (stored, _) in blocks {
        let (slice, tail) = rest.split_at_mut(stored.len());
        slices.push((slice, stored));
        rest = tail;
    }
    slices
        .into_par_iter()
        .for_each(|(slice, stored)| slice.copy_from_slice(stored));
}

/// A placeholder overwritten by [`join_blocks`].
const EMPTY_PHOTON: Photon = Photon {
    position: Vec3::ZERO,
    direction: Vec3::ZERO,
    power: Vec3::ZERO,
    object: ObjectId(0),
    element: 0,
};

/// The ray space and reciprocal direction of a photon's first ray, the grid of its light's
/// first hits with the ray's coordinates on it, and the shortcut of its second hits, where they
/// exist.
struct FirstRay<'a> {
    space: RaySpace,
    inv: Vec3,
    grid: Option<(&'a DirectionGrid, (f32, f32))>,
    onward: Option<&'a Onward<'a>>,
}

/// The fate of one photon emitted along `ray` with `power`; `first` is what is known of `ray`.
#[inline]
fn trace_one<I: Prepared>(
    scene: &Scene,
    intersector: &I,
    options: &TraceOptions,
    mut ray: Ray,
    first: FirstRay<'_>,
    mut power: Rgb,
) -> Fate {
    let mut depth = 0u32;
    let mut skip = None;
    loop {
        let found = if depth == 0 {
            let FirstRay {
                space, inv, grid, ..
            } = &first;
            match grid {
                Some((grid, ab)) => grid.closest(scene, &ray, space, *ab, options.element_test),
                None => intersector.closest_hit_prepared(
                    scene,
                    &ray,
                    space,
                    *inv,
                    skip,
                    options.element_test,
                ),
            }
        } else {
            let shortcut = match (depth, first.onward, skip) {
                (1, Some(onward), Some(left)) => {
                    onward.closest(scene, &ray, left, options.element_test)
                }
                _ => None,
            };
            shortcut.unwrap_or_else(|| {
                intersector.closest_hit_with(scene, &ray, skip, options.element_test)
            })
        };
        let Some(hit) = found else {
            return Fate::Escaped;
        };
        let object = &scene.objects()[hit.object.index()];
        let element = &object.elements()[hit.element as usize];
        match object.material() {
            Material::Receiver(_) => {
                if depth == 0 {
                    return Fate::Direct;
                }
                return Fate::Stored(Photon {
                    position: on_axis_plane(hit.position, element),
                    direction: ray.direction,
                    power,
                    object: hit.object,
                    element: hit.element,
                });
            }
            Material::Refractive(medium) => {
                if depth == options.max_depth {
                    return Fate::TooDeep;
                }
                // A directional light's photons all meet an element's first hit alike: its
                // event is known from the element.
                let known = match (depth, first.onward) {
                    (0, Some(onward)) => onward.first_event(&hit),
                    _ => None,
                };
                depth += 1;
                let direction = match known {
                    Some((direction, after)) => {
                        power = after;
                        direction
                    }
                    None => interface(object, hit, ray.direction, medium, options, &mut power),
                };
                if power.max_element() <= 0.0 {
                    return Fate::Absorbed;
                }
                ray = offset::leaving_ray(&hit, element, ray.direction, direction);
                skip = Some((hit.object, hit.element));
            }
        }
    }
}

/// What the refractive `hit` of `object` (of `medium`) does to a photon travelling along
/// `incident` with `power`: its new direction, `power` scaled by the Fresnel transmittance and,
/// on entering, by the medium's transmittance (unchanged by a total internal reflection).
#[inline]
pub(crate) fn interface(
    object: &crate::scene::Object,
    hit: Hit,
    incident: Vec3,
    medium: &Refractive,
    options: &TraceOptions,
    power: &mut Rgb,
) -> Vec3 {
    let element = &object.elements()[hit.element as usize];
    let ior = element.ior_override().unwrap_or(medium.ior());
    let flat = element.normal();
    let entering = incident.dot(flat) < 0.0;
    let (n1, n2) = if entering { (1.0, ior) } else { (ior, 1.0) };
    let event = match options.normals {
        Normals::Flat => refract(incident, flat, n1, n2),
        Normals::Interpolated => {
            let smooth = object.interpolated_normal(hit.element as usize, hit.position);
            let event = refract(incident, smooth, n1, n2);
            if crosses_as_it_should(&event, incident, flat) {
                event
            } else {
                refract(incident, flat, n1, n2)
            }
        }
    };
    match event {
        Refraction::Transmitted {
            direction,
            cos_incident,
            cos_transmitted,
        } => {
            if options.fresnel {
                *power *= fresnel_transmittance(cos_incident, cos_transmitted, n1, n2);
            }
            if entering {
                *power *= medium.transmittance();
            }
            direction
        }
        Refraction::TotalInternalReflection { reflected } => reflected,
    }
}

/// `true` if `event` at a plane of normal `flat` sends a transmitted photon on through the plane
/// and a reflected one back, as a shading normal may fail to.
fn crosses_as_it_should(event: &Refraction, incident: Vec3, flat: Vec3) -> bool {
    let side = incident.dot(flat);
    match event {
        Refraction::Transmitted { direction, .. } => direction.dot(flat) * side > 0.0,
        Refraction::TotalInternalReflection { reflected } => reflected.dot(flat) * side < 0.0,
    }
}

/// `p` with its coordinate across an axis-aligned element set exactly on the element's plane
/// (the rest is rounding of the ray parameter), so that the photons of a floor or wall share that
/// coordinate bit for bit and the photon map can index them in 2D. Other elements: `p` unchanged.
fn on_axis_plane(mut p: Vec3, element: &crate::scene::Element) -> Vec3 {
    let n = element.normal();
    let axis = element.dominant_axis();
    if n[(axis + 1) % 3] == 0.0 && n[(axis + 2) % 3] == 0.0 {
        p[axis] = -element.offset() / n[axis];
    }
    p
}
