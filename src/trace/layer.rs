//! The light layer: what a path asks for its next hit and for an event known in advance. The
//! scene's structure finds every hit; a light's own speed-ups, where it has them, serve the rays
//! they know: its first-hit grid over its emission plane and the memo of its first events serve
//! a path's first ray, its second-hit shortcut the second ray of a path that has followed no
//! reflection. A first ray from far away has its hit found again from just before it
//! ([`nearer_start`]), and a ray of a beam aimed at an element ([`FirstRay::seed`]) hits that
//! element unless another shadows it ([`seeded`]); where the light is known to see the element
//! there ([`Seed::seen`]: the beam's piece is what nothing lies in front of), the element's plane
//! is its hit without a search. Every structure gives the same hits, so a path does not depend
//! on which ones it is given.

use glam::Vec3;
use rayon::iter::{
    IndexedParallelIterator, IntoParallelIterator, ParallelExtend, ParallelIterator,
};

use super::direction_grid::DirectionGrid;
use super::emission::EmissionGrid;
use super::interface::{Event, Meeting, event};
use super::intersect::{ElementTest, Hit, Ray, RaySpace};
use super::medium::Media;
use super::offset::nearer_start;
use super::onward::Onward;
use super::options::{Normals, TraceOptions};
use super::query::{Accelerator, Query};
use super::seed::{plane_hit, seeded};
use crate::scene::{ObjectId, Scene};

/// The structures a path's hits are found with: the scene's, and a light's own where it has
/// them.
pub(crate) struct Structures<'a, I> {
    pub(crate) scene: &'a I,
    /// The light's first hits over its emission plane.
    pub(crate) first_hits: Option<&'a DirectionGrid>,
    /// The light's second-hit shortcut (flat normals).
    pub(crate) onward: Option<&'a Onward>,
    /// The light's first events, memoised per element (flat normals).
    pub(crate) first_events: Option<&'a FirstEvents<'a>>,
}

impl<'a, I> Structures<'a, I> {
    /// The scene's structure alone.
    pub(crate) fn scene(scene: &'a I) -> Self {
        Self {
            scene,
            first_hits: None,
            onward: None,
            first_events: None,
        }
    }

    /// `true` if a light's own structures are among these.
    pub(crate) fn has_light_structures(&self) -> bool {
        self.first_hits.is_some() || self.onward.is_some() || self.first_events.is_some()
    }

    /// The event of the hit of a path's first ray (`depth` 0) where the light's memo knows it,
    /// `None` otherwise: computed then as for any hit.
    #[inline(always)]
    pub(crate) fn known_event(&self, depth: u32, hit: &Hit) -> Option<Event<'a>> {
        match (depth, self.first_events) {
            (0, Some(events)) => events.get(hit),
            _ => None,
        }
    }
}

impl<I> Clone for Structures<'_, I> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<I> Copy for Structures<'_, I> {}

/// What is known of a path's first ray, a ray of a light's emission grid: its ray space and
/// reciprocal direction (computed once per grid) and its coordinates on the grid.
#[derive(Clone, Copy)]
pub(crate) struct FirstRay {
    pub(crate) space: RaySpace,
    pub(crate) inv: Vec3,
    pub(crate) grid_coordinates: (f32, f32),
    /// The wavelength (nm) of the path's light, for a band of a dispersive trace.
    pub(crate) wavelength: Option<f32>,
    /// The element the ray is aimed at, for beams started from the elements: its first hit is
    /// that element wherever nothing lies in front of it, even where the ray passes exactly
    /// through the element's edge or corner (which the element test gives to either side).
    pub(crate) seed: Option<Seed>,
}

/// The element a ray of a beam from the elements is aimed at ([`FirstRay::seed`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Seed {
    pub(crate) element: (ObjectId, u32),
    /// The light is known to see the element where the ray meets it (the beam's piece is what
    /// nothing lies in front of): its first hit is the element's plane, found without a search.
    pub(crate) seen: bool,
}

/// What a path's ray meets next.
pub(crate) enum Next {
    /// The closest hit.
    Hit(Hit),
    /// Nothing: the path leaves the scene.
    Escaped,
    /// A ray aimed at an element ([`FirstRay::seed`]) hits another in front of it (given, if
    /// any hit was found): that element's own beams carry the light.
    Elsewhere(Option<Hit>),
}

impl<I: Accelerator> Structures<'_, I> {
    /// What `ray` meets next in `scene`, skipping element `skip` (the one it leaves), by `test`:
    /// `depth` and `reflections` (the specular events and the Fresnel reflections its path has
    /// had) say which of the light's structures know it, and `first` is what is known of the
    /// path's first ray. A first ray may be moved to start nearer its hit (its direction and
    /// `t_max` kept).
    #[inline(always)]
    pub(crate) fn next_hit(
        &self,
        scene: &Scene,
        ray: &mut Ray,
        skip: Option<(ObjectId, u32)>,
        (depth, reflections): (u32, u32),
        first: &FirstRay,
        test: ElementTest,
    ) -> Next {
        if depth == 0 {
            return self.first_hit(scene, ray, skip, first, test);
        }
        let query = Query::new(scene, ray, skip, test);
        // The shortcut knows the second ray of a path that has followed no reflection.
        let excluded = match (depth, reflections, self.onward) {
            (1, 0, Some(onward)) => onward.excluded(&query),
            _ => None,
        };
        let found = match excluded {
            Some(object) => self.scene.closest_excluding(&query, object),
            None => self.scene.closest(&query),
        };
        found.map_or(Next::Escaped, Next::Hit)
    }

    /// [`Structures::next_hit`] for a path's first ray, a ray of the light's grid.
    #[inline(always)]
    fn first_hit(
        &self,
        scene: &Scene,
        ray: &mut Ray,
        skip: Option<(ObjectId, u32)>,
        first: &FirstRay,
        test: ElementTest,
    ) -> Next {
        if let Some(Seed {
            element,
            seen: true,
        }) = first.seed
        {
            return seen_hit(scene, ray, element);
        }
        let query = Query::prepared(scene, ray, (first.space, first.inv), skip, test);
        let mut found = match self.first_hits {
            Some(grid) => grid.closest(&query, first.grid_coordinates),
            None => self.scene.closest(&query),
        };
        // A first ray from far away: its hits found again from just before the first, at the
        // rounding of their own coordinates. The search is short (the nearer ray reaches just
        // past the hit); should rounding find nothing there, the first search's hit stands.
        if let Some(nearer) = found.and_then(|hit| nearer_start(ray, &hit))
            && let Some(again) = self.scene.closest(&Query::new(scene, &nearer, skip, test))
        {
            *ray = Ray {
                t_max: ray.t_max,
                ..nearer
            };
            found = Some(again);
        }
        match first.seed {
            None => found.map_or(Next::Escaped, Next::Hit),
            Some(seed) => match seeded(scene, ray, seed.element, found) {
                Some(hit) => Next::Hit(hit),
                // What shadows it is part of its path: rays shadowed by different elements do
                // not take the same path.
                None => Next::Elsewhere(found),
            },
        }
    }
}

/// The first hit of `ray`, aimed at `element`, which the light sees there ([`Seed::seen`]): its
/// plane's crossing, found again from just before it for a ray from far away (moving `ray`
/// there, as a search would), at the rounding of its own coordinates. Nothing where the ray
/// runs along the plane or meets it behind its start.
fn seen_hit(scene: &Scene, ray: &mut Ray, element: (ObjectId, u32)) -> Next {
    let hit = |ray: &Ray| plane_hit(scene, ray, element);
    let Some(found) = hit(ray) else {
        return Next::Elsewhere(None);
    };
    if let Some(nearer) = nearer_start(ray, &found)
        && let Some(again) = hit(&nearer)
    {
        *ray = Ray {
            t_max: ray.t_max,
            ..nearer
        };
        return Next::Hit(again);
    }
    Next::Hit(found)
}

/// The first event of every photon of one directional emission grid, per element of a
/// specular object: the grid's photons all arrive along one direction from air, and with flat
/// normals the hit's position enters no event, so each element's event is computed once, by
/// [`event`] itself, and read back with the same bits (its power applied as any event's is). It
/// serves whatever structure finds the hits.
#[derive(Debug)]
pub(crate) struct FirstEvents<'s> {
    /// Per object, where its elements' events start in `events` (`u32::MAX` for a receiver,
    /// whose event stores the path wherever it is met).
    starts: Vec<u32>,
    /// The event, per element of a specular object.
    events: Vec<Event<'s>>,
}

impl<'s> FirstEvents<'s> {
    /// The events of `grid`'s photons in `scene`, or `None` unless the normals are flat.
    pub(crate) fn build(
        scene: &'s Scene,
        grid: &EmissionGrid,
        options: &TraceOptions,
    ) -> Option<Self> {
        if !matches!(options.normals, Normals::Flat) {
            return None;
        }
        let incident = grid.parallel_direction()?;
        let wavelength = grid.wavelength();
        let air = Media::air();
        let mut starts = Vec::with_capacity(scene.objects().len());
        let mut events = Vec::new();
        for (o, object) in scene.objects().iter().enumerate() {
            if !object.material().is_specular() {
                starts.push(u32::MAX);
                continue;
            }
            starts.push(u32::try_from(events.len()).ok()?);
            let n = object.elements().len();
            events.par_extend((0..n).into_par_iter().with_min_len(1024).map(|e| {
                let hit = Hit {
                    t: 0.0,
                    position: Vec3::ZERO,
                    object: ObjectId(o as u32),
                    element: e as u32,
                };
                let at = Meeting {
                    object,
                    hit,
                    incident,
                    wavelength,
                    options,
                    media: &air,
                };
                event(object.material(), &at)
            }));
        }
        Some(Self { starts, events })
    }

    /// The event of a photon of the grid at its first hit, `hit` (`None` for a receiver's).
    #[inline]
    pub(crate) fn get(&self, hit: &Hit) -> Option<Event<'s>> {
        let start = self.starts[hit.object.index()];
        (start != u32::MAX).then(|| self.events[start as usize + hit.element as usize])
    }
}
