//! Emission: every light's grids of rays over its targets (the refractive objects, those whose
//! footprints overlap merged), the photons shared between them in proportion to the power each
//! receives, and each grid's jitter seed. Photons and beams both start here. A grid of rays is
//! an [`EmissionGrid`] (`grid.rs`), built from a light by `lights.rs`.

mod cone;
mod grid;
mod lights;

pub use grid::EmissionGrid;

use super::TraceOptions;
use crate::error::{Error, Result};
use crate::progress::Progress;
use crate::scene::{Material, Scene};
pub(crate) use lights::Discs;
use lights::emission_grids;

/// Every light's emission grid with its jitter seed.
pub(crate) type LightGrids = Vec<(EmissionGrid, u64)>;

/// Every light's emission grids (one per target: see
/// [`Light::emission_targets`](crate::scene::Light::emission_targets)), each with its jitter
/// seed; `None` if no light sends power onto the refractive objects. `rays` is how many rays
/// the grids have in all, and the name of the setting that asked for them (`"photons"` or
/// `"cells"`), for its error; `discs` how a sun's disc is sent. Starts `progress` on the whole job; the options are validated by
/// the caller.
pub(crate) fn light_grids(
    scene: &Scene,
    options: &TraceOptions,
    (rays, name): (usize, &'static str),
    discs: Discs,
    progress: Option<&Progress>,
) -> Result<Option<LightGrids>> {
    let elements: usize = scene.objects().iter().map(|o| o.elements().len()).sum();
    if elements > TraceOptions::MAX_SCENE_ELEMENTS {
        return Err(Error::SceneTooLarge {
            elements,
            max: TraceOptions::MAX_SCENE_ELEMENTS,
        });
    }
    if let Some(p) = progress {
        p.check()?;
    }
    if scene.lights().is_empty() {
        return Err(Error::NoLight);
    }
    let boxes: Vec<_> = scene
        .objects()
        .iter()
        .filter(|o| o.material().is_specular())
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
    let bands = spectral_bands(scene, options, (rays, name))?;
    // The power of all the grids so far, to find the light that takes it past `f32`.
    let mut emitted = glam::DVec3::ZERO;
    for (index, (light, targets)) in scene.lights().iter().zip(&targets).enumerate() {
        for &(target, power) in targets {
            let share = ((rays as f64 * (power / total)).round() as usize).max(1);
            let whole = emission_grids(
                light,
                target,
                bounds,
                (share / bands.len().max(1)).max(1),
                discs,
            );
            if power > 0.0 && whole.iter().any(vanishing) {
                return Err(Error::VanishingPower { light: index });
            }
            let split = whole.iter().flat_map(|grid| {
                let one = bands.is_empty().then_some(*grid);
                let each = bands.iter().map(|b| grid.in_band(b.wavelength, b.weight));
                one.into_iter().chain(each)
            });
            for grid in split {
                let finite = grid.photon_power().is_none_or(|p| p.is_finite());
                emitted += grid.total_power();
                if !finite
                    || !grid.total_power().as_vec3().is_finite()
                    || !emitted.as_vec3().is_finite()
                {
                    return Err(Error::NonFinitePower { light: index });
                }
                grids.push((grid.of_light(index), options.seed.wrapping_add(first_index)));
                first_index += grid.len() as u64;
            }
        }
    }
    if let Some(p) = progress {
        p.start(first_index);
    }
    Ok(Some(grids))
}

/// The bands of the spectrum each light is split into where a medium of `scene` is dispersive
/// (none otherwise), each with its share of the `rays`: an error if there are fewer rays than
/// bands (`name` is the setting that asked for them).
fn spectral_bands(
    scene: &Scene,
    options: &TraceOptions,
    (rays, name): (usize, &'static str),
) -> Result<Vec<crate::spectrum::Band>> {
    // A dispersive medium splits each light into bands of the spectrum, each with its share
    // of the photons.
    let dispersive = scene
        .objects()
        .iter()
        .any(|o| matches!(o.material(), Material::Refractive(m) if m.dispersion().is_some()));
    let bands = if dispersive {
        crate::spectrum::bands(options.spectral_bands as usize)
    } else {
        Vec::new()
    };
    // Every band sends at least one photon: fewer photons than bands would emit more than asked.
    if rays < bands.len() {
        return Err(Error::InvalidOption {
            name,
            value: rays as f64,
            reason: "a dispersive trace sends at least one ray per band: photons (or a beam \
                     trace's cells) must be at least spectral_bands",
        });
    }
    Ok(bands)
}

/// Whether a grid's photons carry, on average, less power than `f32` holds in a normal number:
/// a light too weak for the solid angle or area its target takes, whose photons would land
/// with none (or with a power rounded to a few bits).
fn vanishing(grid: &EmissionGrid) -> bool {
    let mean = match grid.photon_power() {
        Some(p) => p.max_element(),
        None if grid.lit() > 0 => (grid.total_power().max_element() / grid.lit() as f64) as f32,
        None => return false,
    };
    !(mean >= f32::MIN_POSITIVE)
}

/// The emission grids behind tracing, for the crate's benchmarks and figures (the `internals`
/// feature).
#[cfg(feature = "internals")]
pub(crate) mod internals {
    pub use super::EmissionGrid;

    /// The first of the grids of about `photons` rays `light` sends onto `target` (a
    /// directional light's one grid), starting before anything in `scene`.
    #[must_use]
    pub fn emission_grid(
        light: &crate::scene::Light,
        target: crate::scene::Aabb,
        scene: crate::scene::Aabb,
        photons: usize,
    ) -> Option<EmissionGrid> {
        super::emission_grids(light, target, scene, photons, super::Discs::Directions)
            .into_iter()
            .next()
    }
}
