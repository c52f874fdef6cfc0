//! What a beam trace costs, known before a ray is traced: the rays of its first pass, the corner
//! rays of every start ([`beam_cost`]), and the refusal of a trace whose first pass alone would
//! pass its budget.

use super::elements::{Piece, lattice_rays, pieces};
use super::shells::hidden_sides_of;
use super::{BAND, Limits};
use crate::error::{Error, Result};
use crate::scene::Scene;
use crate::trace::emission::{EmissionGrid, light_grids};
use crate::trace::{BeamOptions, BeamStart, TraceOptions};

/// The rays a beam trace takes in its first pass, known before it starts ([`beam_cost`]): the
/// corner rays of every start, the lit specular elements' lattices of rays in every grid of a
/// light (one grid for a sun's disc, along its centre) for beams from the elements, the cells'
/// corner rays for beams from the cells. The pieces split where their rays part ways, the
/// subdivisions' rays and the passes of reflections come on top, and are not known before.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub struct BeamCost {
    /// The first pass's rays of each light's beams, in the order of the scene's lights (0 for a
    /// light that sends no power onto the refractive objects).
    pub lights: Vec<usize>,
    /// The first pass's rays of every light's beams.
    pub rays: usize,
    /// The most rays a beam trace may take: [`TraceOptions::MAX_BEAM_RAYS`].
    pub budget: usize,
}

impl BeamCost {
    /// Whether the first pass fits the budget: a trace for which this is `false` is refused
    /// before it starts ([`Error::BeamCost`]); one for which it is `true` may still pass the
    /// budget as its pieces split.
    #[must_use]
    pub fn within_budget(&self) -> bool {
        self.rays <= self.budget
    }

    /// An error naming the light with the most rays where the first pass passes `max` rays.
    pub(super) fn refuse_past(&self, max: usize) -> Result<()> {
        if self.rays <= max {
            return Ok(());
        }
        // The first light of the most rays.
        let (light, light_rays) =
            self.lights
                .iter()
                .copied()
                .enumerate()
                .fold(
                    (0, 0),
                    |most, (i, r)| if r > most.1 { (i, r) } else { most },
                );
        Err(Error::BeamCost {
            light,
            light_rays,
            rays: self.rays,
            max,
        })
    }
}

/// The rays [`trace_beams`](super::trace_beams) would take in its first pass over `scene` with
/// these options, per light and in all, computed from the lights' grids and the elements'
/// polygons alone: no ray is traced. A caller can choose photons
/// ([`trace_photons`](super::super::trace_photons)) where beams would cost more rays than the
/// photons it would send, or lower the cells, before tracing.
///
/// ```
/// use caustics::scene::{surfaces, DirectionalLight, Material, Scene};
/// use caustics::trace::{beam_cost, trace_beams, BeamOptions, TraceOptions};
/// use glam::{Vec2, Vec3};
/// # fn main() -> caustics::Result<()> {
/// let mut scene = Scene::new();
/// scene.add_object(surfaces::rectangle(Vec2::ZERO, Vec2::ONE, 1.0, Material::refractive(1.5)?)?);
/// scene.add_object(surfaces::rectangle(Vec2::splat(-1.0), Vec2::splat(2.0), 0.0, Material::receiver())?);
/// scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::ONE)?);
/// // The transmitted light alone: a Fresnel reflection followed is a pass of its own.
/// let options = TraceOptions::default().reflections(0);
/// let beams = BeamOptions::default().cells(1_000);
/// let cost = beam_cost(&scene, &options, &beams)?;
/// assert!(cost.within_budget());
/// // A flat pane under a parallel light: no piece splits, so the first pass is every ray.
/// assert_eq!(trace_beams(&scene, &options, &beams)?.rays, cost.rays);
/// # Ok(()) }
/// ```
///
/// # Errors
/// As [`trace_beams`](super::trace_beams) before it traces: options out of range, no light, a
/// scene too large, a light's power vanishing or not finite.
pub fn beam_cost(scene: &Scene, options: &TraceOptions, beams: &BeamOptions) -> Result<BeamCost> {
    options.validate_shared()?;
    beams.validate()?;
    let Some(grids) = light_grids(
        scene,
        options,
        (beams.cells, "cells"),
        crate::trace::emission::Discs::Spread,
        None,
    )?
    else {
        return Ok(BeamCost {
            lights: vec![0; scene.lights().len()],
            rays: 0,
            budget: TraceOptions::MAX_BEAM_RAYS,
        });
    };
    Ok(first_pass(scene, beams, &grids, Limits::default()))
}

/// The rays of the first pass of a beam trace of `grids` within `limits`
/// ([`BeamCost`]): for a grid whose beams start from the elements, every piece's lattice
/// ([`Tracer::cut`](super::tracer::Tracer)); otherwise every piece of cells' corner rays, a
/// piece's last row and column traced again by the next.
pub(super) fn first_pass(
    scene: &Scene,
    beams: &BeamOptions,
    grids: &[(EmissionGrid, u64)],
    limits: Limits,
) -> BeamCost {
    first_pass_over(scene, grids, &grid_pieces(scene, beams, grids), limits)
}

/// The pieces of each of `grids` whose beams start from the elements
/// ([`pieces`]), `None` for one traced from its cells.
pub(super) fn grid_pieces(
    scene: &Scene,
    beams: &BeamOptions,
    grids: &[(EmissionGrid, u64)],
) -> Vec<Option<Vec<Piece>>> {
    let mut hidden = None;
    grids
        .iter()
        .map(|(grid, _)| {
            (beams.start == BeamStart::Elements).then(|| {
                let hidden = hidden.get_or_insert_with(|| hidden_sides_of(scene));
                pieces(scene, grid, hidden)
            })
        })
        .collect()
}

/// [`first_pass`] with each grid's pieces known ([`grid_pieces`]).
pub(super) fn first_pass_over(
    scene: &Scene,
    grids: &[(EmissionGrid, u64)],
    pieces: &[Option<Vec<Piece>>],
    limits: Limits,
) -> BeamCost {
    let mut lights = vec![0usize; scene.lights().len()];
    for ((grid, _), pieces) in grids.iter().zip(pieces) {
        let rays = match pieces {
            Some(pieces) => pieces.iter().fold(0usize, |rays, piece| {
                rays.saturating_add(lattice_rays(&piece.t))
            }),
            None => corner_rays(grid.dims(), limits.wide),
        };
        if let Some(light) = lights.get_mut(grid.light()) {
            *light = light.saturating_add(rays);
        }
    }
    BeamCost {
        rays: lights.iter().fold(0, |a, &r| a.saturating_add(r)),
        lights,
        budget: limits.rays,
    }
}

/// The corner rays of a grid of `nu x nv` cells traced in pieces as the tracer cuts it: bands
/// of [`BAND`] rows, or on a grid wider than `wide` cells rows cut in runs of `wide` cells.
fn corner_rays((nu, nv): (usize, usize), wide: usize) -> usize {
    let (rows_per, cols_per) = if nu > wide { (1, wide) } else { (BAND, nu) };
    // The points of `n` cells in pieces of `per`: each piece's cells and one more.
    let points = |n: usize, per: usize| {
        let per = per.max(1);
        let rest = n % per;
        (n / per).saturating_mul(per + 1) + if rest > 0 { rest + 1 } else { 0 }
    };
    points(nv, rows_per).saturating_mul(points(nu, cols_per))
}

/// The first pass's rays of a beam trace of `scene` within `limits` ([`first_pass`]).
#[cfg(test)]
pub(crate) fn first_pass_of(
    scene: &Scene,
    options: &TraceOptions,
    beams: &BeamOptions,
    limits: Limits,
) -> BeamCost {
    match crate::trace::emission::light_grids(
        scene,
        options,
        (beams.cells, "cells"),
        crate::trace::emission::Discs::Spread,
        None,
    ) {
        Ok(Some(grids)) => first_pass(scene, beams, &grids, limits),
        _ => BeamCost::default(),
    }
}
