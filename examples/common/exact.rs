//! The exact floor radiance of faceted water under a directional light, with its own optics and
//! polygon clipping (independent of the crate's): the reference of `examples/accuracy` and of the
//! benchmark report's beam rows.

use caustics::scene::{ObjectId, Scene};
use glam::{DVec2, DVec3, Vec3};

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
        let Some((direction, cos_incident, transmittance)) =
            refracted(d.as_dvec3(), normal.as_dvec3(), f64::from(ior))
        else {
            continue;
        };
        if d.dot(normal) >= 0.0 {
            continue; // lit from below: the light does not reach it first
        }
        let power =
            f64::from(crate::IRRADIANCE) * cos_incident * f64::from(element.area()) * transmittance;
        let polygon: Vec<DVec2> = object
            .element_vertices(i)
            .iter()
            .map(|&v| {
                let p = object.positions()[v as usize].as_dvec3();
                let q = p + direction * (-p.z / direction.z);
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

/// Snell's law and the Fresnel transmittance in f64, from air into index `ior`: unit `d`
/// through a plane of unit normal `n` (facing either way). The refracted unit direction, the
/// cosine of incidence and the fraction of power transmitted, or `None` past the critical angle.
fn refracted(d: DVec3, n: DVec3, ior: f64) -> Option<(DVec3, f64, f64)> {
    let n = if d.dot(n) > 0.0 { -n } else { n };
    let cos_i = (-d.dot(n)).clamp(0.0, 1.0);
    let eta = 1.0 / ior;
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let rs = (cos_i - ior * cos_t) / (cos_i + ior * cos_t);
    let rp = (ior * cos_i - cos_t) / (ior * cos_i + cos_t);
    let direction = (eta * d + (eta * cos_i - cos_t) * n).normalize();
    Some((direction, cos_i, 1.0 - 0.5 * (rs * rs + rp * rp)))
}
