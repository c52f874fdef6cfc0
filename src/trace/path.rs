//! The one path loop: a ray followed from a light through the specular surfaces it meets to a
//! receiver, for photons and beams alike, with each path's fate as data.
//!
//! The loop asks the light layer ([`Structures`]) for each hit, and for the event of a hit where
//! the light knows it in advance; it takes every other event from its material
//! ([`event`](super::interface::event)) and follows what the event says: transmit, reflect,
//! split a part off, absorb, store. It keeps the stack of media the path is inside ([`Media`])
//! for the indices and the Beer-Lambert absorption of each segment, and starts each new ray by
//! [`leaving_ray`](super::offset::leaving_ray). An [`Observer`] sees every hit: beams hash the
//! elements a corner ray meets and keep its specular hits; photons observe nothing.

use std::ops::ControlFlow::{self, Break, Continue};

use glam::Vec3;

use super::Photon;
use super::interface::{Crossing, Event, Losses, Meeting, event, takes_reflection};
use super::intersect::{Hit, Ray};
use super::layer::Next;
pub(crate) use super::layer::{FirstRay, Structures};
use super::medium::{Media, kept};
use super::offset::leaving_ray;
use super::options::TraceOptions;
use super::query::Accelerator;
use super::roulette::{Draws, roulette};
use crate::Rgb;
use crate::scene::{Element, ObjectId, Refractive, Scene};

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
    skip: Option<(ObjectId, u32)>,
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

    /// `true` if no path can be pushed.
    #[inline]
    fn is_full(&self) -> bool {
        self.len == PENDING
    }

    /// Pushes `path`; the caller has checked there is room ([`Pending::is_full`]).
    #[inline]
    fn push(&mut self, path: Path) {
        self.paths[self.len] = Some(path);
        self.len += 1;
    }
}

/// What a path does with the part a transmitting interface reflects (Fresnel).
pub(crate) enum Split<'s> {
    /// Photons: the reflected part is a path of its own, pushed onto the pending paths, while
    /// the path has followed fewer than [`TraceOptions::reflections`] (a part smaller than
    /// [`TraceOptions::reflection_roulette`] of the path's power by chance, drawn from the
    /// photon's [`Draws`]); the path goes on with the transmitted part.
    Push(&'s mut Pending, &'s mut Draws),
    /// Beams, one pass per code: at its `m`-th partial reflection the path takes the reflected
    /// part if bit `m` of the code is set, the transmitted part otherwise. A path that does not
    /// meet every partial reflection its code names does not exist ([`Fate::NoPath`]).
    Code(u32),
}

/// The fate of `path` (see [`Path::emitted`]), and the partial reflections it met (for a beam
/// pass, which codes are worth a pass); `first` is what is known of the emitted ray, and of the
/// light's wavelength. What the path lost on the way (Fresnel reflections not
/// followed, absorption) is added to `losses`, so that the power it ends with, those losses and
/// the power of the paths it splits off add up to its power; a reflection the roulette leaves
/// is not a loss (the ones it follows carry it, scaled), so with the roulette they add up to it
/// on average.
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
    let walk = Walk {
        scene,
        structures,
        options,
        first,
        losses,
        split: &mut *split,
        observer,
    };
    let (fate, partial) = walk.walk(path);
    match split {
        // A code naming partial reflections the path did not meet: no such path.
        Split::Code(code) if partial < u32::BITS && *code >> partial != 0 => {
            (Fate::NoPath, partial)
        }
        _ => (fate, partial),
    }
}

/// What became of the part split off at a partial reflection (a Fresnel reflection at a
/// transmitting interface, the reflection of a receiving conductor).
#[derive(Clone, Copy, PartialEq, Eq)]
enum Parted {
    /// The path takes it, leaving the other part: its beam code's bit is set.
    Taken,
    /// The path leaves it for the other part: its beam code's bit is clear.
    Left,
    /// Pushed onto the pending paths, a path of its own.
    Pushed,
    /// Not followed (too deep, too many reflections followed already, the pending paths full):
    /// its power is counted as reflected.
    Dropped,
    /// Not followed by the roulette ([`TraceOptions::reflection_roulette`]): the parts that are
    /// followed carry its power on average, so none is counted as lost.
    Rouletted,
}

/// One path's walk: what stays the same along it (the scene, the light layer, the options, its
/// first ray) and what it adds to (its losses, the paths it splits off, its observer).
struct Walk<'w, 'p, I, O> {
    scene: &'w Scene,
    structures: Structures<'w, I>,
    options: &'w TraceOptions,
    first: FirstRay,
    losses: &'w mut Losses,
    split: &'w mut Split<'p>,
    observer: &'w mut O,
}

impl<I: Accelerator, O: Observer> Walk<'_, '_, I, O> {
    /// [`follow`], with the partial reflections the path met: hit by hit until the path ends.
    #[inline(always)]
    fn walk(mut self, mut path: Path) -> (Fate, u32) {
        loop {
            if let Break(fate) = self.step(&mut path) {
                return (fate, path.partial);
            }
        }
    }

    /// The path's next hit and what its event does to it: [`Break`] with its fate where it
    /// ends there.
    #[inline(always)]
    fn step(&mut self, path: &mut Path) -> ControlFlow<Fate> {
        let hit = match self.structures.next_hit(
            self.scene,
            &mut path.ray,
            path.skip,
            (path.depth, path.reflections),
            &self.first,
            self.options.element_test,
        ) {
            Next::Hit(hit) => hit,
            Next::Escaped => return Break(Fate::Escaped(path.power)),
            Next::Elsewhere(shadow) => {
                if let Some(hit) = shadow {
                    self.observer.hit(&hit);
                }
                return Break(Fate::Elsewhere);
            }
        };
        self.observer.hit(&hit);
        // Beer-Lambert over the segment just travelled, in the medium it travelled in.
        if let Some(kept) = kept(self.scene, &path.media, hit.t) {
            path.absorb(kept, self.losses)?;
        }
        let object = &self.scene.objects()[hit.object.index()];
        let element = &object.elements()[hit.element as usize];
        let event = match self.structures.known_event(path.depth, &hit) {
            Some(event) => event,
            None => {
                let at = Meeting {
                    object,
                    hit,
                    incident: path.ray.direction,
                    wavelength: self.first.wavelength,
                    options: self.options,
                    media: &path.media,
                };
                event(object.material(), &at)
            }
        };
        match event {
            Event::Store => Break(path.landed(&hit, element, path.power)),
            Event::Transmit(crossing, medium) => {
                self.transmit(path, &hit, element, &crossing, medium)
            }
            Event::Reflect {
                direction,
                reflectance,
            } => {
                self.specular(path, &hit)?;
                path.absorb(reflectance, self.losses)?;
                path.go_on(&hit, element, direction);
                Continue(())
            }
            Event::StoreAndReflect {
                direction,
                reflectance,
            } => self.store_and_reflect(path, &hit, element, direction, reflectance),
        }
    }

    /// A path going on from specular `hit` whole: too deep past
    /// [`TraceOptions::max_depth`] specular events, else seen by the observer.
    #[inline(always)]
    fn specular(&mut self, path: &Path, hit: &Hit) -> ControlFlow<Fate> {
        if path.depth == self.options.max_depth {
            return Break(Fate::TooDeep(path.power));
        }
        self.observer.specular(hit);
        Continue(())
    }

    /// [`Event::Transmit`]: the part Fresnel reflects split off, the path going on with the
    /// transmitted part (or, where its beam code takes it, the reflected one), into or out of
    /// the medium.
    #[inline(always)]
    fn transmit(
        &mut self,
        path: &mut Path,
        hit: &Hit,
        element: &Element,
        crossing: &Crossing,
        medium: &Refractive,
    ) -> ControlFlow<Fate> {
        self.specular(path, hit)?;
        let reflectance = crossing.reflectance();
        let mut parted = Parted::Left;
        if reflectance > 0.0 {
            let reflected = path.power * reflectance;
            let part = (crossing.reflected, reflected, Some(reflectance));
            parted = self.part(path, hit, element, part, true);
        }
        if parted == Parted::Taken {
            path.power *= reflectance;
            path.reflections += 1;
            path.alive()?;
            path.go_on(hit, element, crossing.reflected);
        } else {
            let followed = matches!(parted, Parted::Pushed | Parted::Rouletted);
            crossing.apply(medium, &mut path.power, self.losses, followed);
            path.alive()?;
            crossing.cross(&mut path.media, hit.object, medium);
            path.go_on(hit, element, crossing.direction);
        }
        Continue(())
    }

    /// [`Event::StoreAndReflect`]: the part reflected along `direction` split off; the rest
    /// stored, unless the path takes the reflected part (its beam code's bit set).
    #[inline(always)]
    fn store_and_reflect(
        &mut self,
        path: &mut Path,
        hit: &Hit,
        element: &Element,
        direction: Vec3,
        reflectance: Rgb,
    ) -> ControlFlow<Fate> {
        let received = path.power * (Rgb::ONE - reflectance);
        let reflected = path.power * reflectance;
        let goes_on = path.depth < self.options.max_depth && reflected.max_element() > 0.0;
        match self.part(path, hit, element, (direction, reflected, None), goes_on) {
            Parted::Taken if !goes_on => return Break(Fate::TooDeep(reflected)),
            Parted::Taken => {
                self.observer.specular(hit);
                path.reflections += 1;
                path.power = reflected;
                path.go_on(hit, element, direction);
                return Continue(());
            }
            // Left by a beam code, the part is another pass's to carry, counted as reflected
            // here as a Fresnel reflection left is (the trace takes back what that pass carries).
            Parted::Dropped | Parted::Left => self.losses.reflected += reflected,
            Parted::Pushed | Parted::Rouletted => {}
        }
        Break(path.landed(hit, element, received))
    }

    /// The path's next partial reflection, at `hit`: its part reflected along `direction`,
    /// of `power`, taken or left by a beam code, or pushed as a path of its own where it
    /// `may_push` and the path has followed fewer than [`TraceOptions::reflections`]. A part a
    /// transmitting interface reflects, a fraction `reflectance` of the path's power, goes
    /// through the [`roulette`] first; a conductor's (`None`) is always split, its reflectance
    /// being per band and most of the power.
    #[inline(always)]
    fn part(
        &mut self,
        path: &mut Path,
        hit: &Hit,
        element: &Element,
        (direction, power, reflectance): (Vec3, Rgb, Option<f32>),
        may_push: bool,
    ) -> Parted {
        let m = path.partial;
        path.partial += 1;
        match self.split {
            Split::Code(code) if takes_reflection(*code, m) => {
                // The pass of this code carries the reflected part on from here; what the path
                // lost before is the pass of code 0's to count.
                *self.losses = Losses::default();
                Parted::Taken
            }
            Split::Code(_) => Parted::Left,
            Split::Push(pending, draws) => {
                // Not followed at all (counted as reflected, unscaled): before the roulette,
                // which may scale what it follows only where it could be followed.
                if !may_push || path.reflections >= self.options.reflections || pending.is_full() {
                    return Parted::Dropped;
                }
                let share = self.options.reflection_roulette;
                let chosen = reflectance.map_or(Some(power), |r| roulette(share, r, power, draws));
                let Some(power) = chosen else {
                    return Parted::Rouletted;
                };
                pending.push(path.split_off(hit, element, direction, power));
                Parted::Pushed
            }
        }
    }
}

impl Path {
    /// Scales the path's power by `kept`, adding what it loses to `losses.absorbed`.
    #[inline(always)]
    fn absorb(&mut self, kept: Rgb, losses: &mut Losses) -> ControlFlow<Fate> {
        let before = self.power;
        self.power *= kept;
        losses.absorbed += before - self.power;
        self.alive()
    }

    /// [`Fate::Absorbed`] once the path's power has fallen to zero.
    #[inline(always)]
    fn alive(&self) -> ControlFlow<Fate> {
        if self.power.max_element() <= 0.0 {
            Break(Fate::Absorbed)
        } else {
            Continue(())
        }
    }

    /// The path after its specular event at `hit` of `element`: one event deeper, along
    /// `direction` from the hit.
    #[inline(always)]
    fn go_on(&mut self, hit: &Hit, element: &Element, direction: Vec3) {
        self.depth += 1;
        self.ray = leaving_ray(hit, element, &self.ray, direction);
        self.skip = Some((hit.object, hit.element));
    }

    /// The path split off this one at its partial reflection at `hit` of `element`
    /// (already counted), along `direction` with `power`.
    #[inline(always)]
    fn split_off(&self, hit: &Hit, element: &Element, direction: Vec3, power: Rgb) -> Path {
        Path {
            ray: leaving_ray(hit, element, &self.ray, direction),
            power,
            depth: self.depth + 1,
            skip: Some((hit.object, hit.element)),
            media: self.media,
            reflections: self.reflections + 1,
            partial: self.partial,
        }
    }

    /// The fate of the path where receiver `element` of `hit` stores `power` of it: a caustic
    /// photon after a specular event, direct light before one.
    #[inline(always)]
    fn landed(&self, hit: &Hit, element: &Element, power: Rgb) -> Fate {
        if self.depth == 0 {
            return Fate::Direct(power);
        }
        Fate::Stored(Photon {
            position: on_axis_plane(hit.position, element),
            direction: self.ray.direction,
            power,
            object: hit.object,
            element: hit.element,
        })
    }
}

/// `p` with its coordinate across an axis-aligned element set exactly on the element's plane
/// (the rest is rounding of the ray parameter), so that the photons of a floor or wall share that
/// coordinate bit for bit and the photon map can index them in 2D. Other elements: `p` unchanged.
pub(crate) fn on_axis_plane(mut p: Vec3, element: &Element) -> Vec3 {
    let n = element.normal();
    let axis = element.dominant_axis();
    if n[(axis + 1) % 3] == 0.0 && n[(axis + 2) % 3] == 0.0 {
        p[axis] = -element.offset() / n[axis];
    }
    p
}
