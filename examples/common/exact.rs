//! The exact floor radiance of faceted water under a directional light, and its converged
//! counterpart under a lamp (a point or spot light), with their own optics and polygon clipping
//! (independent of the crate's): the references of `examples/accuracy` and of the benchmark
//! report's beam rows.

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
        spread(&polygon, power, n, &mut flux);
    }
    flux.iter()
        .map(|f| f / texel_area / std::f64::consts::PI)
        .collect()
}

/// A lamp for [`lamp`]: a point light, or a spot whose intensity is full within `inner`
/// radians of its axis and falls off by a smoothstep of the angle's cosine to none at `outer`.
#[derive(Clone, Copy, Debug)]
pub struct Lamp {
    pub position: DVec3,
    /// W/sr (along the axis, for a spot).
    pub intensity: f64,
    /// The spot's unit axis and angles (radians), `None` for a point light.
    pub cone: Option<(DVec3, f64, f64)>,
}

impl Lamp {
    /// The fraction of the intensity sent along unit `d`.
    fn falloff(&self, d: DVec3) -> f64 {
        let Some((axis, inner, outer)) = self.cone else {
            return 1.0;
        };
        let (ci, co) = (inner.cos(), outer.cos());
        let c = d.dot(axis);
        if c < co {
            0.0
        } else if c >= ci {
            1.0
        } else {
            let t = (c - co) / (ci - co);
            t * t * (3.0 - 2.0 * t)
        }
    }
}

/// The radiance of `floor` (as for [`exact`]) per texel under `lamp`, through each flat element
/// of `water`, each element cut into `k x k` triangles: a triangle passes the lamp's intensity
/// times its exact solid angle, its falloff and the Fresnel transmittance at its centroid onto
/// the triangle its corners' refracted rays land on, evenly. The rays from a point through a
/// flat interface do not map it affinely, so this is exact only as `k` grows (the error falls as
/// `1 / k^2`); the benchmark report quotes the difference between `k` and `2 k`. Valid while no
/// element shadows another and no refracted ray meets the surface again.
pub fn lamp(
    scene: &Scene,
    water: ObjectId,
    floor: ObjectId,
    lamp: &Lamp,
    ior: f32,
    texels: u32,
    k: usize,
) -> Vec<f64> {
    let n = texels as usize;
    let object = scene.object(water).expect("the water is in the scene");
    let bounds = scene
        .object(floor)
        .expect("the floor is in the scene")
        .bounds();
    let (lo, hi) = (
        bounds.min.truncate().as_dvec2(),
        bounds.max.truncate().as_dvec2(),
    );
    let texel_area = (hi - lo).x * (hi - lo).y / (n * n) as f64;
    let to_texels = |q: DVec3| {
        DVec2::new(
            (q.x - lo.x) / (hi - lo).x * n as f64,
            (hi.y - q.y) / (hi - lo).y * n as f64,
        )
    };
    let mut flux = vec![0.0f64; n * n];
    for (i, element) in object.elements().iter().enumerate() {
        let normal = element.normal().as_dvec3();
        let corners: Vec<DVec3> = object
            .element_vertices(i)
            .iter()
            .map(|&v| object.positions()[v as usize].as_dvec3())
            .collect();
        for f in 1..corners.len() - 1 {
            let t = [corners[0], corners[f], corners[f + 1]];
            for j in 0..k {
                for m in 0..k - j {
                    let at = |a: usize, b: usize| {
                        let (a, b) = (a as f64 / k as f64, b as f64 / k as f64);
                        t[0] + (t[1] - t[0]) * a + (t[2] - t[0]) * b
                    };
                    let up = [at(m, j), at(m + 1, j), at(m, j + 1)];
                    let down = [at(m + 1, j), at(m + 1, j + 1), at(m, j + 1)];
                    let count = if m + j + 1 < k { 2 } else { 1 };
                    for small in [up, down].into_iter().take(count) {
                        deposit(
                            lamp, &small, normal, ior, &to_texels, n, &mut flux, RIM_DEPTH,
                        );
                    }
                }
            }
        }
    }
    flux.iter()
        .map(|f| f / texel_area / std::f64::consts::PI)
        .collect()
}

/// How many times more a small triangle across a hard-edged spot's rim is cut in four: the
/// rim's error falls with the finest triangles' size.
const RIM_DEPTH: u32 = 6;

/// One small triangle `t` of a water element of unit `normal` under `lamp`, its power spread
/// over the texels its refracted corners land on; across a hard-edged spot's rim (its corners
/// some inside, some outside), cut in four up to `depth` more times.
#[allow(clippy::too_many_arguments)]
fn deposit(
    lamp: &Lamp,
    t: &[DVec3; 3],
    normal: DVec3,
    ior: f32,
    to_texels: &impl Fn(DVec3) -> DVec2,
    n: usize,
    flux: &mut [f64],
    depth: u32,
) {
    let d = t.map(|p| p - lamp.position);
    if depth > 0
        && let Some((_, inner, outer)) = lamp.cone
        && inner == outer
    {
        let inside = d.map(|d| lamp.falloff(d.normalize()) > 0.0);
        if inside.iter().any(|&i| i != inside[0]) {
            let m = [
                (t[0] + t[1]) * 0.5,
                (t[1] + t[2]) * 0.5,
                (t[2] + t[0]) * 0.5,
            ];
            for child in [
                [t[0], m[0], m[2]],
                [m[0], t[1], m[1]],
                [m[2], m[1], t[2]],
                m,
            ] {
                deposit(lamp, &child, normal, ior, to_texels, n, flux, depth - 1);
            }
            return;
        }
    }
    let centroid = ((d[0] + d[1] + d[2]) / 3.0).normalize();
    if centroid.dot(normal) >= 0.0 {
        return; // lit from below
    }
    let falloff = lamp.falloff(centroid);
    if falloff <= 0.0 {
        return;
    }
    let Some((_, _, transmittance)) = refracted(centroid, normal, f64::from(ior)) else {
        return;
    };
    let (la, lb, lc) = (d[0].length(), d[1].length(), d[2].length());
    let numerator = d[0].dot(d[1].cross(d[2])).abs();
    let denominator =
        la * lb * lc + d[0].dot(d[1]) * lc + d[0].dot(d[2]) * lb + d[1].dot(d[2]) * la;
    let omega = 2.0 * numerator.atan2(denominator);
    let power = lamp.intensity * omega * falloff * transmittance;
    let mut polygon = Vec::with_capacity(3);
    for (p, d) in t.iter().zip(d) {
        let Some((direction, _, _)) = refracted(d.normalize(), normal, f64::from(ior)) else {
            return;
        };
        polygon.push(to_texels(*p + direction * (-p.z / direction.z)));
    }
    spread(&polygon, power, n, flux);
}

/// `power` spread evenly over `polygon` (texel coordinates), each texel of an `n x n` texture
/// getting the part inside it.
fn spread(polygon: &[DVec2], power: f64, n: usize, flux: &mut [f64]) {
    let area = shoelace(polygon).abs();
    if area.is_nan() || area <= 0.0 {
        return;
    }
    let (plo, phi) = polygon
        .iter()
        .fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |(a, b), &p| {
            (a.min(p), b.max(p))
        });
    if phi.x < 0.0 || phi.y < 0.0 || plo.x >= n as f64 || plo.y >= n as f64 {
        return;
    }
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
            let inside = clip_to_convex(polygon, &square);
            let a = shoelace(&inside).abs();
            if a > 0.0 {
                flux[row * n + col] += power * a / area;
            }
        }
    }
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
