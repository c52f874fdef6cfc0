//! What a ray meeting an element of each kind of material does: one [`Event`] per meeting,
//! from one function, [`event`], that hands the meeting to the material's kind ([`Scatter`],
//! after pbrt's BxDF and Mitsuba's BSDF, specular: each part has one direction). A refractive
//! interface transmits by Snell's law about the element's flat or interpolated normal, between
//! the medium the ray is in and the one beyond (at the ray's wavelength in a dispersive trace),
//! the part Fresnel reflects split off, the medium's transmittance taken on entering, and
//! reflects totally past the critical angle; a conductor mirrors, keeping its Fresnel
//! reflectance and absorbing the rest; a receiver stores; a receiving conductor stores what its
//! conductor layer does not reflect and splits the reflection off. Every path (photons, beams,
//! a beam's walk along a known path, the memoised first events of a directional light) takes its
//! events from here.

use glam::Vec3;

use super::intersect::Hit;
use super::medium::Media;
use super::optics::{Refraction, fresnel_transmittance, reflect, refract};
use super::options::{Normals, TraceOptions};
use crate::Rgb;
use crate::scene::{Conductor, Material, Object, ObjectId, Receiver, Refractive};

/// What a ray meeting an element of a material does there: the one value every path takes
/// from a material, whatever its kind.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Event<'m> {
    /// The surface stores the ray (a receiver): the path ends here, a caustic photon after a
    /// specular event, direct light before one.
    Store,
    /// The ray crosses a refractive interface of the medium, or is totally reflected at it:
    /// the part it transmits goes on, the part Fresnel reflects is split off.
    Transmit(Crossing, &'m Refractive),
    /// The ray is mirrored along `direction`, keeping `reflectance` of its power per channel;
    /// the rest is absorbed (a conductor).
    Reflect { direction: Vec3, reflectance: Rgb },
    /// The surface stores `1 - reflectance` of the ray per channel, and the part it reflects,
    /// along `direction`, is split off as a Fresnel reflection is (a receiving conductor).
    StoreAndReflect { direction: Vec3, reflectance: Rgb },
}

/// A ray meeting an element.
pub(crate) struct Meeting<'a> {
    /// The element's object.
    pub(crate) object: &'a Object,
    /// Where the ray meets the element.
    pub(crate) hit: Hit,
    /// The ray's unit direction.
    pub(crate) incident: Vec3,
    /// The wavelength (nm) of the ray's light, for a band of a dispersive trace.
    pub(crate) wavelength: Option<f32>,
    /// The trace's options (Fresnel, the normals).
    pub(crate) options: &'a TraceOptions,
    /// The media the ray is inside.
    pub(crate) media: &'a Media,
}

/// A kind of material as a ray meets it: the [`Event`] of one meeting. Each kind of
/// [`Material`] is one implementation, which [`event`] dispatches to; a new kind of material is
/// a new implementation and a new arm there, and the path loop and the beams' walk along a known
/// path follow its events as they follow every other's.
pub(crate) trait Scatter<'m> {
    /// What the ray of `at` does on meeting this material.
    fn event(self, at: &Meeting<'_>) -> Event<'m>;
}

impl<'m> Scatter<'m> for &'m Refractive {
    #[inline(always)]
    fn event(self, at: &Meeting<'_>) -> Event<'m> {
        Event::Transmit(interface(at, self), self)
    }
}

impl<'m> Scatter<'m> for &'m Conductor {
    #[inline(always)]
    fn event(self, at: &Meeting<'_>) -> Event<'m> {
        let (direction, reflectance) = mirror(at, self);
        Event::Reflect {
            direction,
            reflectance,
        }
    }
}

impl<'m> Scatter<'m> for &'m Receiver {
    #[inline(always)]
    fn event(self, _: &Meeting<'_>) -> Event<'m> {
        Event::Store
    }
}

/// A conductor that also receives ([`Material::ReceivingConductor`]): its conductor layer
/// decides the event (its receiver the texture, which the bake reads).
struct ReceivingConductor<'m>(&'m Conductor);

impl<'m> Scatter<'m> for ReceivingConductor<'m> {
    #[inline(always)]
    fn event(self, at: &Meeting<'_>) -> Event<'m> {
        let (direction, reflectance) = mirror(at, self.0);
        Event::StoreAndReflect {
            direction,
            reflectance,
        }
    }
}

/// What the ray of `at` does on meeting `material` (its object's): the one place a material is
/// told apart by its kind.
#[inline(always)]
pub(crate) fn event<'m>(material: &'m Material, at: &Meeting<'_>) -> Event<'m> {
    match material {
        Material::Refractive(medium) => medium.event(at),
        Material::Conductor(metal) => metal.event(at),
        Material::Receiver(receiver) => receiver.event(at),
        Material::ReceivingConductor(metal, _) => ReceivingConductor(metal).event(at),
    }
}

/// `true` if beam code `code` takes the reflected part at a path's `m`-th partial reflection
/// (a code names the first 32).
#[inline(always)]
pub(crate) fn takes_reflection(code: u32, m: u32) -> bool {
    m < u32::BITS && (code >> m) & 1 != 0
}

/// What a refractive interface does to a path: its new direction, the Fresnel transmittance it
/// keeps, and how it crossed (for the medium stack and the transmittance colour).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Crossing {
    /// The new unit direction.
    pub(crate) direction: Vec3,
    /// The fraction of power transmitted (1 without Fresnel, and for a total internal
    /// reflection).
    fresnel: f32,
    /// The path met the element's front (`incident . flat normal < 0`).
    pub(crate) entering: bool,
    /// The path went through (not totally reflected).
    pub(crate) transmitted: bool,
    /// The element's index (its override or its object's).
    pub(crate) ior: f32,
    /// The mirror direction about the normal that refracted, for the part Fresnel reflects (the
    /// flat normal's where the interpolated one's would cross the plane).
    pub(crate) reflected: Vec3,
}

impl Crossing {
    /// The fraction of power Fresnel reflects at a transmitting interface (0 without Fresnel,
    /// and for a total internal reflection, which has no transmitted part).
    #[inline(always)]
    pub(crate) fn reflectance(&self) -> f32 {
        if self.transmitted {
            1.0 - self.fresnel
        } else {
            0.0
        }
    }

    /// Scales `power` by the event's Fresnel transmittance and, on entering, by the medium's
    /// transmittance colour, adding what the first takes to `losses.reflected` (unless the
    /// reflected part is `followed` as a path of its own) and what the second takes to
    /// `losses.absorbed`.
    #[inline(always)]
    pub(crate) fn apply(
        &self,
        medium: &Refractive,
        power: &mut Rgb,
        losses: &mut Losses,
        followed: bool,
    ) {
        if self.fresnel != 1.0 {
            let before = *power;
            *power *= self.fresnel;
            if !followed {
                losses.reflected += before - *power;
            }
        }
        // A white transmittance (the default) leaves the power as it is.
        let transmittance = medium.transmittance();
        if self.entering && self.transmitted && transmittance != Rgb::ONE {
            let before = *power;
            *power *= transmittance;
            losses.absorbed += before - *power;
        }
    }

    /// Updates `media` for this crossing of an interface of `object` (of `medium`): the object
    /// entered or left where the path went through; unchanged for a total internal reflection.
    #[inline(always)]
    pub(crate) fn cross(&self, media: &mut Media, object: ObjectId, medium: &Refractive) {
        if self.transmitted {
            let absorbing = medium.absorption() != Rgb::ZERO;
            media.cross(object, self.ior, absorbing, self.entering);
        }
    }
}

/// What a path lost on its way, W per channel: the power Fresnel reflected at its refractions
/// and not followed, and the power absorbed (the transmittance colours, Beer-Lambert).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Losses {
    pub(crate) reflected: Rgb,
    pub(crate) absorbed: Rgb,
}

/// What the refractive hit of `at` (of `medium`) does to its ray: Snell refraction
/// from the medium it is in into the one beyond the interface ([`Media::beyond`]), with the
/// Fresnel transmittance, or a total internal reflection. An element's own index overrides its
/// medium's at every wavelength.
#[inline]
fn interface(at: &Meeting<'_>, medium: &Refractive) -> Crossing {
    let (object, hit, incident, media) = (at.object, at.hit, at.incident, at.media);
    let element = &object.elements()[hit.element as usize];
    let ior = element
        .ior_override()
        .unwrap_or_else(|| medium.ior_at(at.wavelength));
    let flat = element.normal();
    let entering = incident.dot(flat) < 0.0;
    let beyond = media.beyond(hit.object, entering);
    let (n1, n2) = if entering {
        (beyond, ior)
    } else if media.below_top(hit.object) {
        // Leaving an object the path entered before the one it is in now (overlapping
        // objects): it stays in the medium it entered last, and the interface is not seen.
        (beyond, beyond)
    } else {
        (ior, beyond)
    };
    // Between equal indices (nested objects of one index, an interface not seen) the path goes
    // straight on, all of it: no rounding of Snell's law and of Fresnel at equal indices.
    if n1 == n2 {
        return Crossing {
            direction: incident,
            fresnel: 1.0,
            entering,
            transmitted: true,
            ior,
            reflected: reflect(incident, flat),
        };
    }
    let (event, normal) = match at.options.normals {
        Normals::Flat => (refract(incident, flat, n1, n2), flat),
        Normals::Interpolated => {
            let smooth = object.interpolated_normal(hit.element as usize, hit.position);
            let event = refract(incident, smooth, n1, n2);
            if crosses_as_it_should(&event, incident, flat) {
                (event, smooth)
            } else {
                (refract(incident, flat, n1, n2), flat)
            }
        }
    };
    match event {
        Refraction::Transmitted {
            direction,
            cos_incident,
            cos_transmitted,
        } => {
            let mirrored = reflect(incident, normal);
            Crossing {
                direction,
                fresnel: if at.options.fresnel {
                    fresnel_transmittance(cos_incident, cos_transmitted, n1, n2)
                } else {
                    1.0
                },
                entering,
                transmitted: true,
                ior,
                reflected: if mirrored.dot(flat) * incident.dot(flat) < 0.0 {
                    mirrored
                } else {
                    reflect(incident, flat)
                },
            }
        }
        Refraction::TotalInternalReflection { reflected } => Crossing {
            direction: reflected,
            fresnel: 1.0,
            entering,
            transmitted: false,
            ior,
            reflected,
        },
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

/// What the conductor hit of `at` (of `metal`) does to its ray: its mirror direction about the element's flat or interpolated
/// normal (the flat one where the interpolated one would send it on through the plane), and the
/// conductor's Fresnel reflectance per channel from the medium the path is in.
#[inline]
fn mirror(at: &Meeting<'_>, metal: &Conductor) -> (Vec3, Rgb) {
    let (object, hit, incident) = (at.object, at.hit, at.incident);
    let flat = object.elements()[hit.element as usize].normal();
    let normal = match at.options.normals {
        Normals::Flat => flat,
        Normals::Interpolated => {
            let smooth = object.interpolated_normal(hit.element as usize, hit.position);
            if reflect(incident, smooth).dot(flat) * incident.dot(flat) < 0.0 {
                smooth
            } else {
                flat
            }
        }
    };
    let outside = at.media.top().map_or(1.0, |(_, ior)| ior);
    let reflectance = metal.reflectance_from(incident.dot(normal).abs(), outside);
    (reflect(incident, normal), reflectance)
}

/// The direction the ray of `at` leaves its specular hit along, and the media it is inside
/// then, as the path loop updates them (power is not followed): for carrying a ray along a
/// known path of beam code `code`, `partial` counting the partial reflections met so far.
/// `None` for a receiver.
#[inline]
pub(crate) fn redirect(at: &Meeting<'_>, code: u32, partial: &mut u32) -> Option<(Vec3, Media)> {
    let mut media = *at.media;
    match event(at.object.material(), at) {
        Event::Transmit(crossing, medium) => {
            if crossing.reflectance() > 0.0 {
                let m = *partial;
                *partial += 1;
                if takes_reflection(code, m) {
                    return Some((crossing.reflected, media));
                }
            }
            crossing.cross(&mut media, at.hit.object, medium);
            Some((crossing.direction, media))
        }
        Event::Reflect { direction, .. } => Some((direction, media)),
        // On a known path a receiving conductor was met only where the path's code took its
        // reflection.
        Event::StoreAndReflect { direction, .. } => {
            *partial += 1;
            Some((direction, media))
        }
        Event::Store => None,
    }
}
