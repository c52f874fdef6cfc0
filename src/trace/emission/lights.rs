//! Each light's grids of rays over one target, built from what the light is: a directional
//! light's parallel rays over its target's footprint on the emission plane, a point or spot
//! light's rays from its position over each face of its cube of directions that sees the target.

use glam::{DVec2, Vec2};

use super::grid::{EmissionGrid, Radial};
use crate::scene::{Aabb, DirectionalLight, Face, Light, Source};

/// The grids of about `photons` rays in all (at most, for a directional light) `light` sends
/// onto `target`, starting before anything in `scene` (a directional light's) or at the light;
/// none if `target` is not seen (empty, edge-on, outside a spot's cone).
///
/// A sun's disc is a grid per direction of it ([`DirectionalLight::directions`]) for photons
/// ([`Discs::Directions`]); for beams ([`Discs::Spread`]) it is one grid along its centre,
/// with all its light, whose beams are each spread by the disc's image where they land.
#[must_use]
pub(crate) fn emission_grids(
    light: &Light,
    target: Aabb,
    scene: Aabb,
    photons: usize,
    discs: Discs,
) -> Vec<EmissionGrid> {
    match light {
        Light::Directional(l) if discs == Discs::Spread && l.angular_diameter() > 0.0 => {
            parallel_grid(l, target, scene, photons)
                .map(|g| g.with_disc(0.5 * l.angular_diameter()))
                .into_iter()
                .collect()
        }
        Light::Directional(l) => {
            let directions = l.directions(photons);
            let share = (photons / directions.len()).max(1);
            directions
                .iter()
                .filter_map(|d| parallel_grid(d, target, scene, share))
                .collect()
        }
        Light::Point(l) => radial_grids(&l.source(), target, photons),
        Light::Spot(l) => radial_grids(&l.source(), target, photons),
    }
}

/// How a sun's disc is sent: see [`emission_grids`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Discs {
    /// A grid of parallel rays per direction of the disc (photons).
    Directions,
    /// One grid along the disc's centre, each beam spread by the disc's image (beams).
    Spread,
}

/// The grid of rays covering `target`'s bounds as projected on a plane perpendicular to the
/// light `l`, with origins on such a plane before everything in `scene`.
///
/// The grid has `nu x nv <= photons` cells, as square as the footprint allows; each ray carries
/// `irradiance x cell area`.
fn parallel_grid(
    l: &DirectionalLight,
    target: Aabb,
    scene: Aabb,
    photons: usize,
) -> Option<EmissionGrid> {
    let (lo, hi, _) = l.footprint(target);
    let size = hi - lo;
    let area = size.x * size.y;
    if photons == 0 || !(area > 0.0) || !area.is_finite() {
        return None;
    }
    let (_, _, near) = l.footprint(scene.union(target));
    let depth = scene.union(target).size().length().max(1e-3);
    let cell = (area / photons as f32).sqrt();
    let nu = ((size.x / cell).round() as usize).clamp(1, photons);
    let nv = (photons / nu).max(1);
    let (u, v) = l.basis();
    let du = size.x / nu as f32;
    let dv = size.y / nv as f32;
    let direction = l.direction();
    Some(EmissionGrid::parallel(
        (
            u * lo.x + v * lo.y + direction * (near - 0.01 * depth),
            u * du,
            v * dv,
        ),
        (nu, nv),
        direction,
        l.irradiance() * (du * dv),
    ))
}

/// The grids of about `photons` rays in all the point or spot light `source` sends onto
/// `target`, a grid for each face that sees it, the rays shared between faces by the power each
/// receives.
fn radial_grids(source: &Source, target: Aabb, photons: usize) -> Vec<EmissionGrid> {
    let seen: Vec<(&Face, (Vec2, Vec2), f64)> = source
        .faces
        .iter()
        .filter_map(|f| {
            let r = source.footprint(f, target)?;
            let p = source.power_through(f, r);
            (p > 0.0).then_some((f, r, p))
        })
        .collect();
    let total: f64 = seen.iter().map(|s| s.2).sum();
    if photons == 0 || !(total > 0.0) {
        return Vec::new();
    }
    seen.into_iter()
        .map(|(f, (lo, hi), p)| {
            let share = ((photons as f64 * p / total).round() as usize).max(1);
            let size = (hi - lo).as_dvec2();
            let cell = (size.x * size.y / share as f64).sqrt();
            let nu = ((size.x / cell).round() as usize).clamp(1, share);
            let nv = (share / nu).max(1);
            let radial = Radial {
                centre: source.centre,
                axis: f.axis,
                e1: f.e1,
                e2: f.e2,
                lo: lo.as_dvec2(),
                step: DVec2::new(size.x / nu as f64, size.y / nv as f64),
                intensity: source.intensity,
                falloff: source.falloff,
                rim: [0.0; 2],
            };
            EmissionGrid::radial(radial, (nu, nv))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::parallel_grid;
    use crate::scene::{Aabb, DirectionalLight};

    #[test]
    fn grid_covers_target_with_conserved_power() {
        let l = DirectionalLight::new(Vec3::new(0.3, 0.0, -1.0), Vec3::splat(2.0)).unwrap();
        let target = Aabb::from_points([Vec3::new(-1.0, -1.0, 1.0), Vec3::new(1.0, 1.0, 1.0)]);
        let g = parallel_grid(&l, target, target, 10_000).unwrap();
        assert!(g.len() <= 10_000 && g.len() > 9_000);
        // Total power = irradiance x projected area of the target's box.
        let projected = 4.0 * l.direction().z.abs();
        let total = g.photon_power().unwrap().x * g.len() as f32;
        assert!((total - 2.0 * projected).abs() < 1e-3 * total, "{total}");
        // Every ray passes through the target's plane inside its square.
        for i in [0, 77, g.len() - 1] {
            let (o, d) = g.ray(i, Some(3));
            let t = (1.0 - o.z) / d.z;
            let p = o + d * t;
            assert!(p.x.abs() <= 1.0 + 1e-4 && p.y.abs() <= 1.0 + 1e-4, "{p}");
        }
    }

    #[test]
    fn edge_on_target_emits_nothing() {
        let l = DirectionalLight::new(Vec3::NEG_X, Vec3::ONE).unwrap();
        let flat = Aabb::from_points([Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0)]);
        assert!(parallel_grid(&l, flat, flat, 100).is_none());
    }
}
