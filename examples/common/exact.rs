//! The exact floor radiance of faceted water under a directional light, with its own polygon
//! clipping (independent of the crate's): the reference of `examples/accuracy` and of the
//! benchmark report's beam rows.

use caustics::scene::{ObjectId, Scene};
use caustics::trace::{Refraction, fresnel_transmittance, refract};
use glam::{DVec2, Vec3};

/// The exact radiance of `floor` (a rectangle over the pool at z = 0, Lambertian of albedo 1)
/// per texel, for the light along `d` refracted by each flat element of `water`: each element
/// passes the flux `E cos(i) A T` (irradiance, incidence, area, Fresnel transmittance) onto the
/// polygon its corners project to along the refracted direction, evenly; each texel gets the
/// part of that polygon inside it. Valid while no element shadows another and no refracted
/// beam meets the surface again, as for these gentle waves.
pub fn exact(
    scene: &Scene,
    water: ObjectId,
    floor: ObjectId,
    d: Vec3,
    ior: f32,
    texels: u32,
) -> Vec<f64> {
    // The light's direction as a unit vector: its irradiance is across it.
    let d = d.normalize();
    let n = texels as usize;
    let object = scene.object(water).expect("the water is in the scene");
    let bounds = scene
        .object(floor)
        .expect("the floor is in the scene")
        .bounds();
    let (lo, hi) = (bounds.min.truncate(), bounds.max.truncate());
    let texel_area = f64::from((hi - lo).x) * f64::from((hi - lo).y) / (n * n) as f64;
    let mut flux = vec![0.0f64; n * n];
    for (i, element) in object.elements().iter().enumerate() {
        let normal = element.normal();
        let Refraction::Transmitted {
            direction,
            cos_incident,
            cos_transmitted,
        } = refract(d, normal, 1.0, ior)
        else {
            continue;
        };
        if d.dot(normal) >= 0.0 {
            continue; // lit from below: the light does not reach it first
        }
        let power = f64::from(crate::IRRADIANCE)
            * f64::from(cos_incident)
            * f64::from(element.area())
            * f64::from(fresnel_transmittance(
                cos_incident,
                cos_transmitted,
                1.0,
                ior,
            ));
        let polygon: Vec<DVec2> = object
            .element_vertices(i)
            .iter()
            .map(|&v| {
                let p = object.positions()[v as usize].as_dvec3();
                let t = direction.as_dvec3();
                let q = p + t * (-p.z / t.z);
                // Texel coordinates: column from x, row from the top (v = 1) down.
                DVec2::new(
                    (q.x - f64::from(lo.x)) / f64::from((hi - lo).x) * n as f64,
                    (f64::from(hi.y) - q.y) / f64::from((hi - lo).y) * n as f64,
                )
            })
            .collect();
        let area = shoelace(&polygon).abs();
        if area <= 0.0 {
            continue;
        }
        let (plo, phi) = polygon
            .iter()
            .fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |(a, b), &p| {
                (a.min(p), b.max(p))
            });
        let (r0, r1) = (
            plo.y.floor().max(0.0) as usize,
            (phi.y.floor() as usize).min(n - 1),
        );
        let (c0, c1) = (
            plo.x.floor().max(0.0) as usize,
            (phi.x.floor() as usize).min(n - 1),
        );
        for row in r0..=r1 {
            for col in c0..=c1 {
                let square = [
                    DVec2::new(col as f64, row as f64),
                    DVec2::new(col as f64 + 1.0, row as f64),
                    DVec2::new(col as f64 + 1.0, row as f64 + 1.0),
                    DVec2::new(col as f64, row as f64 + 1.0),
                ];
                let inside = clip_to_convex(&polygon, &square);
                let a = shoelace(&inside).abs();
                if a > 0.0 {
                    flux[row * n + col] += power * a / area;
                }
            }
        }
    }
    flux.iter()
        .map(|f| f / texel_area / std::f64::consts::PI)
        .collect()
}

/// The signed area of a polygon.
fn shoelace(p: &[DVec2]) -> f64 {
    let mut s = 0.0;
    for i in 0..p.len() {
        s += p[i].perp_dot(p[(i + 1) % p.len()]);
    }
    0.5 * s
}

/// `subject` clipped by the convex counter-clockwise polygon `clip` (Sutherland-Hodgman).
fn clip_to_convex(subject: &[DVec2], clip: &[DVec2; 4]) -> Vec<DVec2> {
    let mut out = subject.to_vec();
    for i in 0..clip.len() {
        let (a, b) = (clip[i], clip[(i + 1) % clip.len()]);
        let side = |p: DVec2| (b - a).perp_dot(p - a);
        let input = std::mem::take(&mut out);
        for j in 0..input.len() {
            let (p, q) = (input[j], input[(j + 1) % input.len()]);
            let (sp, sq) = (side(p), side(q));
            if sp >= 0.0 {
                out.push(p);
            }
            if (sp >= 0.0) != (sq >= 0.0) {
                out.push(p + (q - p) * (sp / (sp - sq)));
            }
        }
        if out.is_empty() {
            break;
        }
    }
    out
}
