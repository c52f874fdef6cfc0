//! What a refractive interface does to a photon: Snell refraction about the element's flat or
//! interpolated normal, Fresnel transmittance, the medium's transmittance on entering, total
//! internal reflection past the critical angle. Every path (photons, beams, the memoised first
//! event of a directional light) takes its events from here.

use glam::Vec3;

use super::intersect::Hit;
use super::optics::{Refraction, fresnel_transmittance, refract};
use super::options::{Normals, TraceOptions};
use crate::Rgb;
use crate::scene::{Object, Refractive};

/// What the refractive `hit` of `object` (of `medium`) does to a photon travelling along
/// `incident` with `power`: its new direction, `power` scaled by the Fresnel transmittance and,
/// on entering, by the medium's transmittance (unchanged by a total internal reflection).
#[inline]
pub(crate) fn interface(
    object: &Object,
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
