//! What a specular surface does to a photon. At a refractive interface: Snell refraction about
//! the element's flat or interpolated normal between the medium the photon is in and the one
//! beyond (at the photon's wavelength in a dispersive trace), Fresnel transmittance, the
//! medium's transmittance on entering, total internal reflection past the critical angle, and
//! the power each takes. At a conductor: mirror reflection scaled by its Fresnel reflectance. Every path (photons, beams, the memoised first
//! event of a directional light) takes its events from here.

use glam::Vec3;
use rayon::prelude::*;

use super::intersect::Hit;
use super::medium::Media;
use super::optics::{Refraction, fresnel_transmittance, reflect, refract};
use super::options::{Normals, TraceOptions};
use crate::Rgb;
use crate::scene::{Conductor, Material, Object, ObjectId, Refractive, Scene};
use crate::trace::emission::EmissionGrid;

/// What a refractive interface does to a path: its new direction, the Fresnel transmittance it
/// keeps, and how it crossed (for the medium stack and the transmittance colour).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Event {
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

impl Event {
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
}

/// What a path lost on its way, W per channel: the power Fresnel reflected at its refractions
/// and not followed, and the power absorbed (the transmittance colours, Beer-Lambert).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(crate) struct Losses {
    pub(crate) reflected: Rgb,
    pub(crate) absorbed: Rgb,
}

/// What the refractive `hit` of `object` (of `medium`) does to a path of `wavelength` (nm, for
/// a band of a dispersive trace) travelling along `incident` inside `media`: Snell refraction
/// from the medium it is in into the one beyond the interface ([`Media::beyond`]), with the
/// Fresnel transmittance, or a total internal reflection. An element's own index overrides its
/// medium's at every wavelength.
#[inline]
pub(crate) fn interface(
    object: &Object,
    hit: Hit,
    incident: Vec3,
    medium: &Refractive,
    wavelength: Option<f32>,
    options: &TraceOptions,
    media: &Media,
) -> Event {
    let element = &object.elements()[hit.element as usize];
    let ior = element
        .ior_override()
        .unwrap_or_else(|| medium.ior_at(wavelength));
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
        return Event {
            direction: incident,
            fresnel: 1.0,
            entering,
            transmitted: true,
            ior,
            reflected: reflect(incident, flat),
        };
    }
    let (event, normal) = match options.normals {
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
            Event {
                direction,
                fresnel: if options.fresnel {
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
        Refraction::TotalInternalReflection { reflected } => Event {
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

/// What the conductor `hit` of `object` (of `metal`) does to a path travelling along
/// `incident` inside `media`: its mirror direction about the element's flat or interpolated
/// normal (the flat one where the interpolated one would send it on through the plane), and the
/// conductor's Fresnel reflectance per channel from the medium the path is in.
#[inline]
pub(crate) fn mirror(
    object: &Object,
    hit: Hit,
    incident: Vec3,
    metal: &Conductor,
    options: &TraceOptions,
    media: &Media,
) -> (Vec3, Rgb) {
    let flat = object.elements()[hit.element as usize].normal();
    let normal = match options.normals {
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
    let outside = media.top().map_or(1.0, |(_, ior)| ior);
    let reflectance = metal.reflectance_from(incident.dot(normal).abs(), outside);
    (reflect(incident, normal), reflectance)
}

/// The direction a path of `wavelength` leaves the specular `hit` of `object` along, its media
/// updated as the path loop updates them (power is not followed): for carrying a ray along a
/// known path of beam code `code` ([`Split::Code`](super::path::Split)), `partial` counting the
/// partial reflections met so far. `None` for a receiver.
#[inline]
#[allow(clippy::too_many_arguments)]
pub(crate) fn redirect(
    object: &Object,
    hit: Hit,
    incident: Vec3,
    wavelength: Option<f32>,
    options: &TraceOptions,
    media: &mut Media,
    code: u32,
    partial: &mut u32,
) -> Option<Vec3> {
    match object.material() {
        Material::Refractive(medium) => {
            let event = interface(object, hit, incident, medium, wavelength, options, media);
            if event.reflectance() > 0.0 {
                let m = *partial;
                *partial += 1;
                if super::path::takes_reflection(code, m) {
                    return Some(event.reflected);
                }
            }
            if event.transmitted {
                let absorbing = medium.absorption() != Vec3::ZERO;
                media.cross(hit.object, event.ior, absorbing, event.entering);
            }
            Some(event.direction)
        }
        Material::Conductor(metal) => Some(mirror(object, hit, incident, metal, options, media).0),
        // On a known path a receiving conductor was met only where the path's code took its
        // reflection.
        Material::ReceivingConductor(metal, _) => {
            *partial += 1;
            Some(mirror(object, hit, incident, metal, options, media).0)
        }
        _ => None,
    }
}

/// The first event of every photon of one directional emission grid, per refractive element:
/// the grid's photons all arrive along one direction from air, and with flat normals the hit's
/// position does not enter [`interface`], so each element's event is computed once, by
/// [`interface`] itself, and read back with the same bits (its power applied by
/// [`Event::apply`], as for any event). It serves whatever structure finds the hits.
#[derive(Debug)]
pub(crate) struct FirstEvents {
    /// Per object, where its elements' events start in `events` (`u32::MAX` for a receiver).
    starts: Vec<u32>,
    /// The event, per refractive element.
    events: Vec<Event>,
}

impl FirstEvents {
    /// The events of `grid`'s photons in `scene`, or `None` unless the normals are flat.
    pub(crate) fn build(
        scene: &Scene,
        grid: &EmissionGrid,
        options: &TraceOptions,
    ) -> Option<Self> {
        if !matches!(options.normals, Normals::Flat) {
            return None;
        }
        let incident = grid.parallel_direction()?;
        let mut starts = Vec::with_capacity(scene.objects().len());
        let mut events = Vec::new();
        for (o, object) in scene.objects().iter().enumerate() {
            let Material::Refractive(medium) = object.material() else {
                starts.push(u32::MAX);
                continue;
            };
            starts.push(u32::try_from(events.len()).ok()?);
            let n = object.elements().len();
            events.par_extend((0..n).into_par_iter().with_min_len(1024).map(|e| {
                let hit = Hit {
                    t: 0.0,
                    position: Vec3::ZERO,
                    object: ObjectId(o as u32),
                    element: e as u32,
                };
                let wavelength = grid.wavelength();
                interface(
                    object,
                    hit,
                    incident,
                    medium,
                    wavelength,
                    options,
                    &Media::air(),
                )
            }));
        }
        Some(Self { starts, events })
    }

    /// The event of a photon of the grid at its first hit, `hit` (`None` for a receiver's).
    #[inline]
    pub(crate) fn get(&self, hit: &Hit) -> Option<Event> {
        let start = self.starts[hit.object.index()];
        (start != u32::MAX).then(|| self.events[start as usize + hit.element as usize])
    }
}
