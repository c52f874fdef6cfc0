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
use super::offset::{leaving_ray, nearer_start};
use super::onward::Onward;
use super::options::TraceOptions;
use super::query::{Accelerator, Query};
use crate::Rgb;
use crate::scene::{Material, Scene};

/// What one path became, with the power it ended with (W per channel; the stored photon's
/// own).
#[derive(Clone, Copy, Debug)]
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
    /// A beam pass's path that does not exist: its code names a partial reflection it did not
    /// meet.
    NoPath,
    /// A ray of a beam started from an element ([`FirstRay::seed`]) whose first hit is another
    /// element, in front of it: that element's own beams carry the light.
    Elsewhere,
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
    /// The element the ray is aimed at, for beams started from the elements: its first hit is
    /// that element wherever nothing lies in front of it, even where the ray passes exactly
    /// through the element's edge or corner (which the element test gives to either side).
    pub(crate) seed: Option<(crate::scene::ObjectId, u32)>,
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

/// Where a path is between two hits: its ray, its power, the specular events it has had, the
/// element it leaves, the media it is inside, the Fresnel reflections it has followed, and the
/// partial reflections it has met (transmitting interfaces with a reflected part).
#[derive(Clone, Copy)]
pub(crate) struct Path {
    ray: Ray,
    power: Rgb,
    depth: u32,
    skip: Option<(crate::scene::ObjectId, u32)>,
    media: Media,
    reflections: u32,
    partial: u32,
}

impl Path {
    /// A path emitted along `ray` with `power`, from air.
    #[inline(always)]
    pub(crate) fn emitted(ray: Ray, power: Rgb) -> Self {
        Self {
            ray,
            power,
            depth: 0,
            skip: None,
            media: Media::air(),
            reflections: 0,
            partial: 0,
        }
    }
}

/// The most paths split off one photon's that wait to be followed; past it, a part Fresnel
/// reflects is not followed (and counted as reflected power).
pub(crate) const PENDING: usize = 16;

/// The paths split off at Fresnel reflections, waiting to be followed (last in, first out).
pub(crate) struct Pending {
    len: usize,
    paths: [Option<Path>; PENDING],
}

impl Pending {
    pub(crate) fn new() -> Self {
        Self {
            len: 0,
            paths: [None; PENDING],
        }
    }

    /// The next path to follow.
    #[inline]
    pub(crate) fn pop(&mut self) -> Option<Path> {
        self.len = self.len.checked_sub(1)?;
        self.paths[self.len].take()
    }

    /// `false` if full.
    #[inline]
    fn push(&mut self, path: Path) -> bool {
        if self.len == PENDING {
            return false;
        }
        self.paths[self.len] = Some(path);
        self.len += 1;
        true
    }
}

/// What a path does with the part a transmitting interface reflects (Fresnel).
pub(crate) enum Split<'s> {
    /// Photons: the reflected part is a path of its own, pushed onto the pending paths, while
    /// the path has followed fewer than [`TraceOptions::reflections`]; the path goes on with the
    /// transmitted part.
    Push(&'s mut Pending),
    /// Beams, one pass per code: at its `m`-th partial reflection the path takes the reflected
    /// part if bit `m` of the code is set, the transmitted part otherwise. A path that does not
    /// meet every partial reflection its code names does not exist ([`Fate::NoPath`]).
    Code(u32),
}

/// `true` if beam code `code` takes the reflected part at a path's `m`-th partial reflection
/// (a code names the first 32).
#[inline(always)]
pub(crate) fn takes_reflection(code: u32, m: u32) -> bool {
    m < u32::BITS && (code >> m) & 1 != 0
}

/// The fate of `path` (see [`Path::emitted`]), and the partial reflections it met (for a beam
/// pass, which codes are worth a pass); `first` is what is known of the emitted ray, and of the
/// light's wavelength. What the path lost on the way (Fresnel reflections not
/// followed, absorption) is added to `losses`, so that the power it ends with, those losses and
/// the power of the paths it splits off add up to its power.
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
    path: Path,
    first: FirstRay,
    losses: &mut Losses,
    split: &mut Split<'_>,
    observer: &mut O,
) -> (Fate, u32) {
    let (fate, partial) = walk(
        scene, structures, options, path, first, losses, split, observer,
    );
    match split {
        // A code naming partial reflections the path did not meet: no such path.
        Split::Code(code) if partial < u32::BITS && *code >> partial != 0 => {
            (Fate::NoPath, partial)
        }
        _ => (fate, partial),
    }
}

/// [`follow`], with the partial reflections the path met.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn walk<I: Accelerator, O: Observer>(
    scene: &Scene,
    structures: Structures<'_, I>,
    options: &TraceOptions,
    path: Path,
    first: FirstRay,
    losses: &mut Losses,
    split: &mut Split<'_>,
    observer: &mut O,
) -> (Fate, u32) {
    let test = options.element_test;
    let Path {
        mut ray,
        mut power,
        mut depth,
        mut skip,
        mut media,
        mut reflections,
        mut partial,
    } = path;
    loop {
        let found = if depth == 0 {
            let query = Query::prepared(scene, &ray, (first.space, first.inv), skip, test);
            let mut found = match structures.first_hits {
                Some(grid) => grid.closest(&query, first.grid_coordinates),
                None => structures.scene.closest(&query),
            };
            // A first ray from far away: its hits found again from just before the first, at
            // the rounding of their own coordinates.
            // The search is short (the nearer ray reaches just past the hit); should rounding
            // find nothing there, the first search's hit stands.
            if let Some(nearer) = found.and_then(|hit| nearer_start(&ray, &hit))
                && let Some(again) = structures
                    .scene
                    .closest(&Query::new(scene, &nearer, skip, test))
            {
                ray = Ray {
                    t_max: ray.t_max,
                    ..nearer
                };
                found = Some(again);
            }
            match first.seed {
                None => found,
                Some(seed) => match super::seed::seeded(scene, &ray, seed, found) {
                    Some(hit) => Some(hit),
                    None => {
                        // What shadows it is part of its path: rays shadowed by different
                        // elements do not take the same path.
                        if let Some(hit) = found {
                            observer.hit(&hit);
                        }
                        return (Fate::Elsewhere, partial);
                    }
                },
            }
        } else {
            let query = Query::new(scene, &ray, skip, test);
            // The shortcut knows the second ray of a path that has followed no reflection.
            let excluded = match (depth, reflections, structures.onward) {
                (1, 0, Some(onward)) => onward.excluded(&query),
                _ => None,
            };
            match excluded {
                Some(object) => structures.scene.closest_excluding(&query, object),
                None => structures.scene.closest(&query),
            }
        };
        let Some(hit) = found else {
            return (Fate::Escaped(power), partial);
        };
        observer.hit(&hit);
        // Beer-Lambert over the segment just travelled, in the medium it travelled in.
        if let Some(kept) = kept(scene, &media, hit.t) {
            let before = power;
            power *= kept;
            losses.absorbed += before - power;
            if power.max_element() <= 0.0 {
                return (Fate::Absorbed, partial);
            }
        }
        let object = &scene.objects()[hit.object.index()];
        let element = &object.elements()[hit.element as usize];
        match object.material() {
            Material::Receiver(_) => {
                if depth == 0 {
                    return (Fate::Direct(power), partial);
                }
                let photon = Photon {
                    position: on_axis_plane(hit.position, element),
                    direction: ray.direction,
                    power,
                    object: hit.object,
                    element: hit.element,
                };
                return (Fate::Stored(photon), partial);
            }
            Material::Refractive(medium) => {
                if depth == options.max_depth {
                    return (Fate::TooDeep(power), partial);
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
                let reflectance = event.reflectance();
                let mut take_reflection = false;
                let mut followed = false;
                if reflectance > 0.0 {
                    let m = partial;
                    partial += 1;
                    match split {
                        Split::Code(code) => take_reflection = takes_reflection(*code, m),
                        Split::Push(pending) => {
                            if reflections < options.reflections {
                                let branch = Path {
                                    ray: leaving_ray(&hit, element, &ray, event.reflected),
                                    power: power * reflectance,
                                    depth,
                                    skip: Some((hit.object, hit.element)),
                                    media,
                                    reflections: reflections + 1,
                                    partial,
                                };
                                followed = pending.push(branch);
                            }
                        }
                    }
                }
                if take_reflection {
                    // The pass of this code carries the reflected part on from here; what the
                    // path lost before is the pass of code 0's to count.
                    *losses = Losses::default();
                    power *= reflectance;
                    reflections += 1;
                    if power.max_element() <= 0.0 {
                        return (Fate::Absorbed, partial);
                    }
                    ray = leaving_ray(&hit, element, &ray, event.reflected);
                } else {
                    event.apply(medium, &mut power, losses, followed);
                    if power.max_element() <= 0.0 {
                        return (Fate::Absorbed, partial);
                    }
                    if event.transmitted {
                        let absorbing = medium.absorption() != Rgb::ZERO;
                        media.cross(hit.object, event.ior, absorbing, event.entering);
                    }
                    ray = leaving_ray(&hit, element, &ray, event.direction);
                }
                skip = Some((hit.object, hit.element));
            }
            Material::ReceivingConductor(metal, _) => {
                // The part the surface beneath receives ends here (stored after a specular
                // event, direct light before one); the part it reflects is split off as a
                // Fresnel reflection is.
                let (direction, reflectance) =
                    mirror(object, hit, ray.direction, metal, options, &media);
                let received = power * (Rgb::ONE - reflectance);
                let reflected = power * reflectance;
                let m = partial;
                partial += 1;
                let goes_on = depth < options.max_depth && reflected.max_element() > 0.0;
                let follow_reflection = match split {
                    Split::Code(code) => {
                        let taken = takes_reflection(*code, m);
                        if taken {
                            *losses = Losses::default();
                        } else {
                            losses.reflected += reflected;
                        }
                        taken
                    }
                    Split::Push(pending) => {
                        let pushed = goes_on
                            && reflections < options.reflections
                            && pending.push(Path {
                                ray: leaving_ray(&hit, element, &ray, direction),
                                power: reflected,
                                depth: depth + 1,
                                skip: Some((hit.object, hit.element)),
                                media,
                                reflections: reflections + 1,
                                partial,
                            });
                        if !pushed {
                            losses.reflected += reflected;
                        }
                        false
                    }
                };
                if follow_reflection {
                    if !goes_on {
                        return (Fate::TooDeep(reflected), partial);
                    }
                    observer.specular(&hit);
                    depth += 1;
                    reflections += 1;
                    power = reflected;
                    ray = leaving_ray(&hit, element, &ray, direction);
                    skip = Some((hit.object, hit.element));
                    continue;
                }
                if depth == 0 {
                    return (Fate::Direct(received), partial);
                }
                let photon = Photon {
                    position: on_axis_plane(hit.position, element),
                    direction: ray.direction,
                    power: received,
                    object: hit.object,
                    element: hit.element,
                };
                return (Fate::Stored(photon), partial);
            }
            Material::Conductor(metal) => {
                if depth == options.max_depth {
                    return (Fate::TooDeep(power), partial);
                }
                observer.specular(&hit);
                depth += 1;
                let (direction, reflectance) =
                    mirror(object, hit, ray.direction, metal, options, &media);
                let before = power;
                power *= reflectance;
                losses.absorbed += before - power;
                if power.max_element() <= 0.0 {
                    return (Fate::Absorbed, partial);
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
