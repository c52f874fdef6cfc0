//! Which structures find a grid's hits: the scene's, built once for every light
//! ([`SceneLayer`]), and a light's own (its first-hit grid and second-hit shortcut) where its
//! photons pay for them; and the runs of grids traced together.

use super::direction_grid::DirectionGrid;
use super::layer::FirstEvents;
use super::onward::Onward;
use super::path::Structures;
use super::query::Accelerator;
use super::{Acceleration, BruteForce, Bvh, Normals, TraceOptions, TwoLevel};
use crate::scene::Scene;
use crate::trace::emission::EmissionGrid;

/// Photons of one emission grid per element of the scene from which
/// [`Acceleration::Auto`] builds that grid's own structures (the first-hit grid over its
/// emission plane and the second-hit shortcut). Their build visits every element of the scene
/// and costs, per element, several times what they save per photon; below this many photons a
/// grid's photons take the scene's structure alone, built once for all lights, so that many
/// lights of few photons each cost about their photons, not a build each. Every structure gives
/// the same hits, so the photons do not depend on it.
pub(crate) const LIGHT_STRUCTURES_PAY: usize = 8;

/// The runs of `grids` traced together, each with the grid that gets structures of its own
/// (see [`LIGHT_STRUCTURES_PAY`]): such a grid alone, else the grids up to the next such one,
/// whose blocks are traced in one parallel pass so that lights of few photons each keep every
/// thread busy. In grid order.
pub(crate) fn runs<'g>(
    scene: &Scene,
    options: &TraceOptions,
    grids: &'g [(EmissionGrid, u64)],
) -> impl Iterator<Item = (&'g [(EmissionGrid, u64)], Option<&'g EmissionGrid>)> {
    let elements: usize = scene.objects().iter().map(|o| o.elements().len()).sum();
    let acceleration = options.acceleration;
    // Only a parallel grid's rays share the direction its structures are built along.
    let own = move |grid: &EmissionGrid| {
        grid.parallel_direction().is_some()
            && match acceleration {
                Acceleration::PerLight => true,
                Acceleration::Auto => grid.len() >= LIGHT_STRUCTURES_PAY * elements,
                _ => false,
            }
    };
    let mut rest = grids;
    std::iter::from_fn(move || {
        let first = rest.first()?;
        let n = if own(&first.0) {
            1
        } else {
            rest.iter().position(|g| own(&g.0)).unwrap_or(rest.len())
        };
        let (run, tail) = rest.split_at(n);
        rest = tail;
        Some((run, own(&first.0).then_some(&first.0)))
    })
}

/// Work done over some grids with the structures chosen for them.
pub(crate) trait GridWork {
    type Output;
    /// The work, its hits found by `structures`.
    fn run<I: Accelerator>(self, structures: Structures<'_, I>) -> Self::Output;
}

/// The scene's structures, built at the first grid that needs them and kept for the others: a
/// scene whose lights see nothing needs none.
#[derive(Default)]
pub(crate) struct SceneLayer {
    bvh: Option<Bvh>,
    two_level: Option<TwoLevel>,
}

impl SceneLayer {
    /// `work` done with the structures [`TraceOptions::acceleration`] chooses, `single` being
    /// the grid that gets structures of its own, if any (built here, alongside the scene's
    /// where those are not built yet, each filling the other's serial parts).
    pub(crate) fn with<W: GridWork>(
        &mut self,
        scene: &Scene,
        options: &TraceOptions,
        single: Option<&EmissionGrid>,
        work: W,
    ) -> W::Output {
        match options.acceleration {
            Acceleration::Auto | Acceleration::PerLight => {
                let missing = self.two_level.is_none();
                let (built, first_hits) = rayon::join(
                    || missing.then(|| TwoLevel::build(scene)),
                    || single.and_then(|grid| DirectionGrid::build(scene, grid)),
                );
                let two_level: &TwoLevel = match built {
                    Some(built) => self.two_level.insert(built),
                    None => self.two_level.get_or_insert_with(|| TwoLevel::build(scene)),
                };
                let (onward, first_events) = match (options.normals, single) {
                    (Normals::Flat, Some(grid)) => rayon::join(
                        || Onward::build(scene, two_level.grids(), grid),
                        || FirstEvents::build(scene, grid, options),
                    ),
                    _ => (None, None),
                };
                work.run(Structures {
                    scene: two_level,
                    first_hits: first_hits.as_ref(),
                    onward: onward.as_ref(),
                    first_events: first_events.as_ref(),
                })
            }
            Acceleration::Bvh => {
                let bvh: &Bvh = self.bvh.get_or_insert_with(|| Bvh::build(scene));
                work.run(Structures::scene(bvh))
            }
            Acceleration::BruteForce => work.run(Structures::scene(&BruteForce)),
        }
    }
}
