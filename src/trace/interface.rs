//! What a specular surface does to a photon: at a refractive interface, Snell refraction about
//! the element's flat or interpolated normal, Fresnel transmittance, the medium's transmittance
//! on entering, total internal reflection past the critical angle; at a conductor, mirror
//! reflection scaled by its Fresnel reflectance. Every path (photons, beams, the memoised first
//! event of a directional light) takes its events from here.

use glam::Vec3;
use rayon::prelude::*;

use super::intersect::Hit;
use super::optics::{Refraction, fresnel_transmittance, reflect, refract};
use super::options::{Normals, TraceOptions};
use crate::Rgb;
use crate::scene::{Conductor, EmissionGrid, Material, Object, ObjectId, Refractive, Scene};

/// What the refractive `hit` of `object` (of `medium`) does to a photon of `wavelength` (nm,
/// for a band of a dispersive trace) travelling along `incident` with `power`: its new
/// direction, `power` scaled by the Fresnel transmittance and, on entering, by the medium's
/// transmittance (unchanged by a total internal reflection). An element's own index overrides
/// the medium's at every wavelength.
#[inline]
pub(crate) fn interface(
    object: &Object,
    hit: Hit,
    incident: Vec3,
    medium: &Refractive,
    wavelength: Option<f32>,
    options: &TraceOptions,
    power: &mut Rgb,
) -> Vec3 {
    let element = &object.elements()[hit.element as usize];
    let ior = element
        .ior_override()
        .unwrap_or_else(|| medium.ior_at(wavelength));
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

/// What the specular `hit` of `object` does to a photon of `wavelength` travelling along
/// `incident` with `power`: [`interface`] for a refractive object, [`mirror`] for a conductor;
/// `None` for a receiver.
#[inline]
pub(crate) fn specular_event(
    object: &Object,
    hit: Hit,
    incident: Vec3,
    wavelength: Option<f32>,
    options: &TraceOptions,
    power: &mut Rgb,
) -> Option<Vec3> {
    match object.material() {
        Material::Refractive(medium) => Some(interface(
            object, hit, incident, medium, wavelength, options, power,
        )),
        Material::Conductor(metal) => Some(mirror(object, hit, incident, metal, options, power)),
        _ => None,
    }
}

/// What the conductor `hit` of `object` (of `metal`) does to a photon travelling along
/// `incident` with `power`: its mirror direction about the element's flat or interpolated
/// normal, `power` scaled by the conductor's Fresnel reflectance per channel.
#[inline]
pub(crate) fn mirror(
    object: &Object,
    hit: Hit,
    incident: Vec3,
    metal: &Conductor,
    options: &TraceOptions,
    power: &mut Rgb,
) -> Vec3 {
    let flat = object.elements()[hit.element as usize].normal();
    let normal = match options.normals {
        Normals::Flat => flat,
        Normals::Interpolated => {
            let smooth = object.interpolated_normal(hit.element as usize, hit.position);
            // A shading normal that would send the photon on through the plane is not used.
            if reflect(incident, smooth).dot(flat) * incident.dot(flat) < 0.0 {
                smooth
            } else {
                flat
            }
        }
    };
    *power *= metal.reflectance(incident.dot(normal).abs());
    reflect(incident, normal)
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

/// The first event of every photon of one directional emission grid, per refractive element:
/// the grid's photons all arrive along one direction with one power, and with flat normals the
/// hit's position does not enter [`interface`], so each element's event is computed once, by
/// [`interface`] itself, and read back with the same bits. It serves whatever structure finds
/// the hits.
#[derive(Debug)]
pub(crate) struct FirstEvents {
    /// Per object, where its elements' events start in `events` (`u32::MAX` for a receiver).
    starts: Vec<u32>,
    /// The new direction and power, per refractive element.
    events: Vec<(Vec3, Rgb)>,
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
        let photon_power = grid.photon_power()?;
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
                let mut power = photon_power;
                let direction = specular_event(
                    object,
                    hit,
                    incident,
                    grid.wavelength(),
                    options,
                    &mut power,
                )
                .unwrap_or(incident);
                (direction, power)
            }));
        }
        Some(Self { starts, events })
    }

    /// The direction and power of a photon of the grid after its first hit, `hit` (`None` for a
    /// receiver's).
    #[inline]
    pub(crate) fn get(&self, hit: &Hit) -> Option<(Vec3, Rgb)> {
        let start = self.starts[hit.object.index()];
        (start != u32::MAX).then(|| self.events[start as usize + hit.element as usize])
    }
}
