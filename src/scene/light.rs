//! Lights and the grids of rays they emit.

use glam::{Vec2, Vec3};

use super::aabb::Aabb;
use crate::Rgb;
use crate::error::{Error, Result, check_colour};
use crate::sampling::{hash_seed, uniform_hashed};

/// A light of the scene. An enum so that point and spot lights can join it.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Light {
    /// A distant light: parallel rays of uniform irradiance.
    Directional(DirectionalLight),
}

impl From<DirectionalLight> for Light {
    fn from(l: DirectionalLight) -> Self {
        Self::Directional(l)
    }
}

impl Light {
    /// The targets this light's rays must cover for the refractive objects' `boxes`: boxes whose
    /// footprints seen along the light overlap are merged into one (their union, until no two
    /// targets overlap), so that no part of the emission plane is covered twice, and boxes apart
    /// stay apart, so that no ray is spent on the floor between them. Empty boxes are dropped;
    /// the order is that of the first box of each target.
    #[must_use]
    pub(crate) fn emission_targets(&self, boxes: &[Aabb]) -> Vec<Aabb> {
        let footprint = |b: Aabb| match self {
            Self::Directional(l) => {
                let (lo, hi, _) = l.footprint(b);
                (lo, hi)
            }
        };
        let overlap = |a: (Vec2, Vec2), b: (Vec2, Vec2)| {
            a.0.x < b.1.x && b.0.x < a.1.x && a.0.y < b.1.y && b.0.y < a.1.y
        };
        let mut targets: Vec<(Aabb, (Vec2, Vec2))> = Vec::new();
        for &b in boxes.iter().filter(|b| !b.is_empty()) {
            let mut merged = b;
            let mut print = footprint(merged);
            // Absorb every target this one overlaps, until it overlaps none; it takes the place
            // of the first one absorbed, so the order stays that of the first boxes.
            let mut at = None;
            while let Some(k) = targets.iter().position(|t| overlap(t.1, print)) {
                let (other, _) = targets.remove(k);
                at = Some(at.map_or(k, |a: usize| a.min(k)));
                merged = merged.union(other);
                print = footprint(merged);
            }
            let at = at.unwrap_or(targets.len());
            targets.insert(at, (merged, print));
        }
        targets.into_iter().map(|(b, _)| b).collect()
    }

    /// The grid of `photons` rays (at most) this light sends onto `target`, starting before
    /// anything in `scene`; `None` if `target` casts no shadow in the light (empty or edge-on).
    #[must_use]
    pub(crate) fn emission_grid(
        &self,
        target: Aabb,
        scene: Aabb,
        photons: usize,
    ) -> Option<EmissionGrid> {
        match self {
            Self::Directional(l) => l.emission_grid(target, scene, photons),
        }
    }

    /// The power (mean over RGB, in W, computed in f64) this light sends onto `target`'s
    /// projected bounds.
    #[must_use]
    pub fn power_onto(&self, target: Aabb) -> f64 {
        match self {
            Self::Directional(l) => {
                let (lo, hi, _) = l.footprint(target);
                let a = (hi - lo).max(Vec2::ZERO).as_dvec2();
                a.x * a.y * l.irradiance.as_dvec3().element_sum() / 3.0
            }
        }
    }
}

/// A directional light: rays along `direction` with `irradiance` (RGB, W/m^2) on a plane
/// perpendicular to the direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DirectionalLight {
    direction: Vec3,
    irradiance: Rgb,
}

impl DirectionalLight {
    /// A light travelling along `direction` (any non-zero length; it is normalised), with
    /// `irradiance` in W/m^2 per RGB channel on a plane perpendicular to it.
    ///
    /// ```
    /// use caustics::scene::DirectionalLight;
    /// use glam::Vec3;
    /// let sun = DirectionalLight::new(Vec3::new(0.0, 0.0, -2.0), Vec3::splat(1000.0)).unwrap();
    /// assert_eq!(sun.direction(), Vec3::NEG_Z);
    /// assert!(DirectionalLight::new(Vec3::ZERO, Vec3::ONE).is_err());
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidLightDirection`] for a zero or non-finite direction,
    /// [`Error::InvalidColour`] for a negative or non-finite irradiance.
    pub fn new(direction: Vec3, irradiance: Rgb) -> Result<Self> {
        // Scaled first, so that a huge but finite direction does not overflow its length.
        let d = (direction / direction.abs().max_element())
            .try_normalize()
            .filter(|_| direction.is_finite())
            .ok_or(Error::InvalidLightDirection {
                value: direction.to_array(),
            })?;
        check_colour("irradiance", irradiance)?;
        Ok(Self {
            direction: d,
            irradiance,
        })
    }

    /// The unit direction of travel.
    #[must_use]
    pub fn direction(&self) -> Vec3 {
        self.direction
    }

    /// The irradiance on a plane perpendicular to the direction, W/m^2 per RGB channel.
    #[must_use]
    pub fn irradiance(&self) -> Rgb {
        self.irradiance
    }

    /// The basis `(u, v)` of the emission plane, perpendicular to the direction: `u` is the world
    /// axis least aligned with the light, projected on the plane, so that for a light tilted in one
    /// coordinate plane the footprint of an axis-aligned box is exactly its shadow's rectangle.
    fn basis(&self) -> (Vec3, Vec3) {
        let d = self.direction;
        let a = d.abs();
        let axis = if a.x <= a.y && a.x <= a.z {
            Vec3::X
        } else if a.y <= a.z {
            Vec3::Y
        } else {
            Vec3::Z
        };
        let u = (axis - d * axis.dot(d)).normalize();
        (u, d.cross(u))
    }

    /// `target`'s bounds projected on the emission plane, and its nearest depth along the light.
    fn footprint(&self, target: Aabb) -> (Vec2, Vec2, f32) {
        let (u, v) = self.basis();
        let mut lo = Vec2::INFINITY;
        let mut hi = Vec2::NEG_INFINITY;
        let mut near = f32::INFINITY;
        if !target.is_empty() {
            for c in target.corners() {
                let p = Vec2::new(c.dot(u), c.dot(v));
                lo = lo.min(p);
                hi = hi.max(p);
                near = near.min(c.dot(self.direction));
            }
        }
        (lo, hi, near)
    }

    /// The grid of rays covering `target`'s bounds as projected on a plane perpendicular to the
    /// light, with origins on such a plane before everything in `scene`.
    ///
    /// The grid has `nu x nv <= photons` cells, as square as the footprint allows; each ray carries
    /// `irradiance x cell area`.
    #[must_use]
    pub(crate) fn emission_grid(
        &self,
        target: Aabb,
        scene: Aabb,
        photons: usize,
    ) -> Option<EmissionGrid> {
        let (lo, hi, _) = self.footprint(target);
        let size = hi - lo;
        let area = size.x * size.y;
        if photons == 0 || !(area > 0.0) || !area.is_finite() {
            return None;
        }
        let (_, _, near) = self.footprint(scene.union(target));
        let depth = scene.union(target).size().length().max(1e-3);
        let cell = (area / photons as f32).sqrt();
        let nu = ((size.x / cell).round() as usize).clamp(1, photons);
        let nv = (photons / nu).max(1);
        let (u, v) = self.basis();
        let du = size.x / nu as f32;
        let dv = size.y / nv as f32;
        Some(EmissionGrid {
            origin: u * lo.x + v * lo.y + self.direction * (near - 0.01 * depth),
            u_step: u * du,
            v_step: v * dv,
            nu,
            nv,
            direction: self.direction,
            power: self.irradiance * (du * dv),
        })
    }
}

/// A grid of parallel rays: the light's photons, indexed `0..len()` row by row.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EmissionGrid {
    origin: Vec3,
    u_step: Vec3,
    v_step: Vec3,
    nu: usize,
    nv: usize,
    direction: Vec3,
    power: Rgb,
}

impl EmissionGrid {
    /// The number of rays, `nu x nv`.
    #[must_use]
    pub fn len(&self) -> usize {
        self.nu * self.nv
    }

    /// `true` if the grid has no ray (never, for a grid the light built).
    #[must_use]
    #[cfg_attr(not(feature = "internals"), allow(dead_code))]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The number of cells along each side, `(nu, nv)`.
    #[must_use]
    pub fn dims(&self) -> (usize, usize) {
        (self.nu, self.nv)
    }

    /// The power each ray carries (W per RGB channel): irradiance x cell area.
    #[must_use]
    pub fn photon_power(&self) -> Rgb {
        self.power
    }

    /// The unit direction of every ray of the grid.
    #[must_use]
    pub fn direction(&self) -> Vec3 {
        self.direction
    }

    /// The point of the emission plane at grid coordinates `(a, b)`: cell `(i, j)` spans
    /// `i..i + 1` in `a` and `j..j + 1` in `b`, so `(0, 0)` is the grid's first corner and
    /// `(nu, nv)` its last. A ray from there along [`EmissionGrid::direction`] is the grid's ray
    /// at that point; the corners of the cells bound the beams of
    /// [`trace_beams`](crate::trace::trace_beams).
    #[must_use]
    #[inline]
    pub fn point(&self, a: f32, b: f32) -> Vec3 {
        self.origin + self.u_step * a + self.v_step * b
    }

    /// The grid coordinates `(a, b)` of `p` projected along the light onto the emission plane:
    /// the inverse of [`EmissionGrid::point`] (up to the distance along the light).
    #[must_use]
    pub fn grid_coordinates(&self, p: Vec3) -> Vec2 {
        let q = p - self.origin;
        Vec2::new(
            q.dot(self.u_step) / self.u_step.length_squared(),
            q.dot(self.v_step) / self.v_step.length_squared(),
        )
    }

    /// Origin and unit direction of ray `index`: at its cell's centre, or, with `jitter =
    /// Some(seed)`, at a point drawn uniformly in its cell from `(seed, index)` alone.
    #[must_use]
    pub fn ray(&self, index: usize, jitter: Option<u64>) -> (Vec3, Vec3) {
        self.ray_hashed(index, jitter.map(hash_seed))
    }

    /// [`EmissionGrid::ray`] with the jitter seed already through `hash_seed`: the same ray,
    /// for a loop over many indices.
    #[inline]
    pub(crate) fn ray_hashed(&self, index: usize, seed_hash: Option<u64>) -> (Vec3, Vec3) {
        self.ray_in_cell(index, [index % self.nu, index / self.nu], seed_hash)
    }

    /// The cell `(i, j)` of ray `index` (`index % nu`, `index / nu`), known to a loop over
    /// consecutive indices without a division.
    #[inline]
    pub(crate) fn cell_of(&self, index: usize) -> [usize; 2] {
        [index % self.nu, index / self.nu]
    }

    /// The number of cells along `u`.
    #[inline]
    pub(crate) fn row_len(&self) -> usize {
        self.nu
    }

    /// [`EmissionGrid::ray_hashed`] of ray `index`, whose cell is `[i, j]`: the same ray.
    #[inline]
    pub(crate) fn ray_in_cell(
        &self,
        index: usize,
        [i, j]: [usize; 2],
        seed_hash: Option<u64>,
    ) -> (Vec3, Vec3) {
        let (a, b) = self.coordinates_in_cell(index, [i, j], seed_hash);
        (self.point(a, b), self.direction)
    }

    /// The grid's first corner and its steps along `u` and `v`: [`EmissionGrid::point`] is
    /// `origin + u_step * a + v_step * b`.
    pub(crate) fn frame(&self) -> (Vec3, Vec3, Vec3) {
        (self.origin, self.u_step, self.v_step)
    }

    /// The grid coordinates ([`EmissionGrid::point`]) of the origin of ray `index`, whose cell
    /// is `[i, j]`: [`EmissionGrid::ray_in_cell`]'s origin is the point there.
    #[inline]
    pub(crate) fn coordinates_in_cell(
        &self,
        index: usize,
        [i, j]: [usize; 2],
        seed_hash: Option<u64>,
    ) -> (f32, f32) {
        let (a, b) = match seed_hash {
            Some(h) => (
                uniform_hashed(h, index as u64, 0),
                uniform_hashed(h, index as u64, 1),
            ),
            None => (0.5, 0.5),
        };
        (i as f32 + a, j as f32 + b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_covers_target_with_conserved_power() {
        let l = DirectionalLight::new(Vec3::new(0.3, 0.0, -1.0), Vec3::splat(2.0)).unwrap();
        let target = Aabb::from_points([Vec3::new(-1.0, -1.0, 1.0), Vec3::new(1.0, 1.0, 1.0)]);
        let g = l.emission_grid(target, target, 10_000).unwrap();
        assert!(g.len() <= 10_000 && g.len() > 9_000);
        // Total power = irradiance x projected area of the target's box.
        let projected = 4.0 * l.direction().z.abs();
        let total = g.photon_power().x * g.len() as f32;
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
        assert!(l.emission_grid(flat, flat, 100).is_none());
    }
}
