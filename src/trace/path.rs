//! The one path loop: a ray followed from a light through the refractive interfaces it meets to
//! a receiver, for photons and beams alike, with each path's fate as data.
//!
//! The loop asks the structures it is given for each hit, as a [`Query`]: a light's first-hit
//! grid for the first ray where the light has one, the scene's structure otherwise (told by the
//! second-hit shortcut, where the light has one, which object the second ray cannot hit). It
//! takes each event from [`interface`](super::interface::interface) (or the first event memoised
//! per element), keeps the stack of media it is inside ([`Media`]) for the indices and the
//! Beer-Lambert absorption of each segment, and starts each new ray by
//! [`leaving_ray`](super::offset::leaving_ray). An [`Observer`] sees every hit: beams hash the
//! elements a corner ray meets and keep its refractive hits; photons observe nothing.

use glam::Vec3;

use super::Photon;
use super::direction_grid::DirectionGrid;
use super::interface::{FirstEvents, Losses, interface, mirror};
use super::intersect::{Hit, Ray, RaySpace};
use super::medium::{Media, kept};
use super::offset::leaving_ray;
use super::onward::Onward;
use super::options::TraceOptions;
use super::query::{Accelerator, Query};
use crate::Rgb;
use crate::scene::{Material, Scene};

/// What one path became, with the power it ended with (W per channel; the stored photon's
/// own).
pub(crate) enum Fate {
    /// Landed on a receiver after at least one specular event.
    Stored(Photon),
    /// Hit a receiver before any specular event (direct light, not a caustic).
    Direct(Rgb),
    /// Left the scene.
    Escaped(Rgb),
    /// Needed more than [`TraceOptions::max_depth`] specular events.
    TooDeep(Rgb),
    /// Its power fell to zero.
    Absorbed,
}

/// The structures a path's hits are found with: the scene's, and a light's own where it has
/// them.
pub(crate) struct Structures<'a, I> {
    pub(crate) scene: &'a I,
    /// The light's first hits over its emission plane.
    pub(crate) first_hits: Option<&'a DirectionGrid>,
    /// The light's second-hit shortcut (flat normals).
    pub(crate) onward: Option<&'a Onward>,
    /// The light's first events, memoised per element (flat normals).
    pub(crate) first_events: Option<&'a FirstEvents>,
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
}

/// What a path's caller sees of it besides its fate.
pub(crate) trait Observer {
    /// Every hit found, before its material is looked at.
    fn hit(&mut self, _hit: &Hit) {}
    /// Every specular hit (refractive or conductor) the path goes on from (after the depth
    /// check).
    fn specular(&mut self, _hit: &Hit) {}
}

/// A path observed by nobody: photons.
impl Observer for () {}

/// The fate of a path emitted along `ray` with `power` from air; `first` is what is known of
/// `ray`. What the path lost on the way (Fresnel reflections, absorption) is added to `losses`,
/// so that the power it ends with and those losses add up to `power`.
///
/// The path knows the refractive objects it is inside ([`Media`]): each refraction is between
/// the medium it is in and the one beyond the interface, and each segment it travels inside a
/// medium keeps `exp(-sigma d)` of its power ([`kept`]), up to the receiver it lands on.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn follow<I: Accelerator, O: Observer>(
    scene: &Scene,
    structures: Structures<'_, I>,
    options: &TraceOptions,
    mut ray: Ray,
    first: FirstRay,
    mut power: Rgb,
    losses: &mut Losses,
    observer: &mut O,
) -> Fate {
    let test = options.element_test;
    let mut depth = 0u32;
    let mut skip = None;
    let mut media = Media::air();
    loop {
        let found = if depth == 0 {
            let query = Query::prepared(scene, &ray, (first.space, first.inv), skip, test);
            match structures.first_hits {
                Some(grid) => grid.closest(&query, first.grid_coordinates),
                None => structures.scene.closest(&query),
            }
        } else {
            let query = Query::new(scene, &ray, skip, test);
            let excluded = match (depth, structures.onward) {
                (1, Some(onward)) => onward.excluded(&query),
                _ => None,
            };
            match excluded {
                Some(object) => structures.scene.closest_excluding(&query, object),
                None => structures.scene.closest(&query),
            }
        };
        let Some(hit) = found else {
            return Fate::Escaped(power);
        };
        observer.hit(&hit);
        // Beer-Lambert over the segment just travelled, in the medium it travelled in.
        if let Some(kept) = kept(scene, &media, hit.t) {
            let before = power;
            power *= kept;
            losses.absorbed += before - power;
            if power.max_element() <= 0.0 {
                return Fate::Absorbed;
            }
        }
        let object = &scene.objects()[hit.object.index()];
        let element = &object.elements()[hit.element as usize];
        match object.material() {
            Material::Receiver(_) => {
                if depth == 0 {
                    return Fate::Direct(power);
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
                    return Fate::TooDeep(power);
                }
                observer.specular(&hit);
                // A directional light's paths all meet an element's first hit alike: its event
                // is known from the element.
                let known = match (depth, structures.first_events) {
                    (0, Some(events)) => events.get(&hit),
                    _ => None,
                };
                depth += 1;
                let event = match known {
                    Some(event) => event,
                    None => interface(
                        object,
                        hit,
                        ray.direction,
                        medium,
                        first.wavelength,
                        options,
                        &media,
                    ),
                };
                event.apply(medium, &mut power, losses);
                if power.max_element() <= 0.0 {
                    return Fate::Absorbed;
                }
                if event.transmitted {
                    let absorbing = medium.absorption() != Rgb::ZERO;
                    media.cross(hit.object, event.ior, absorbing, event.entering);
                }
                ray = leaving_ray(&hit, element, &ray, event.direction);
                skip = Some((hit.object, hit.element));
            }
            Material::Conductor(metal) => {
                if depth == options.max_depth {
                    return Fate::TooDeep(power);
                }
                observer.specular(&hit);
                depth += 1;
                let (direction, reflectance) =
                    mirror(object, hit, ray.direction, metal, options, &media);
                let before = power;
                power *= reflectance;
                losses.absorbed += before - power;
                if power.max_element() <= 0.0 {
                    return Fate::Absorbed;
                }
                ray = leaving_ray(&hit, element, &ray, direction);
                skip = Some((hit.object, hit.element));
            }
        }
    }
}

/// `p` with its coordinate across an axis-aligned element set exactly on the element's plane
/// (the rest is rounding of the ray parameter), so that the photons of a floor or wall share that
/// coordinate bit for bit and the photon map can index them in 2D. Other elements: `p` unchanged.
pub(crate) fn on_axis_plane(mut p: Vec3, element: &crate::scene::Element) -> Vec3 {
    let n = element.normal();
    let axis = element.dominant_axis();
    if n[(axis + 1) % 3] == 0.0 && n[(axis + 2) % 3] == 0.0 {
        p[axis] = -element.offset() / n[axis];
    }
    p
}
