//! A light's grid of rays over one target: parallel rays from an emission plane (a directional
//! light), or rays from one point through a grid on a plane at unit distance (a point or spot
//! light, one face of the cube of directions around it). Built from the light by `lights.rs`.

use glam::{DVec2, DVec3, Vec2, Vec3};
use rayon::prelude::*;

use crate::Rgb;
use crate::sampling::{hash_seed, uniform_hashed};
use crate::scene::{Falloff, rectangle_solid_angle};

/// A grid of rays: the light's photons, indexed `0..len()` row by row. Cell `(i, j)` spans grid
/// coordinates `i..i + 1` in `a` and `j..j + 1` in `b`; [`EmissionGrid::ray_at`] gives the ray
/// at any grid coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EmissionGrid {
    origin: Vec3,
    u_step: Vec3,
    v_step: Vec3,
    nu: usize,
    nv: usize,
    rays: Rays,
    /// The power of every cell, summed in f64 row by row, and the cells that carry any.
    total: DVec3,
    lit: usize,
    /// The wavelength (nm) of a band of a dispersive trace.
    wavelength: Option<f32>,
    /// The index of the light in its scene whose rays these are.
    light: usize,
    /// The half-angle (radians) of the sun's disc whose light this one parallel grid carries
    /// for beams (its disc's centre direction, its irradiance): each beam spread by the
    /// disc's image where it lands. 0 for every other grid.
    disc: f32,
}

/// How a grid's rays leave the light.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Rays {
    /// Parallel rays from the emission plane, each carrying `power`.
    Parallel { direction: Vec3, power: Rgb },
    /// Rays from `centre` through the points of a plane at unit distance along `axis`: the
    /// plane's point `(x, y)` is `centre + axis + e1 x + e2 y`, and grid coordinates `(a, b)`
    /// are `x = lo.x + a step.x`, `y = lo.y + b step.y`.
    Radial(Radial),
}

/// What a radial grid knows of its light and its plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Radial {
    pub(crate) centre: Vec3,
    pub(crate) axis: Vec3,
    pub(crate) e1: Vec3,
    pub(crate) e2: Vec3,
    pub(crate) lo: DVec2,
    pub(crate) step: DVec2,
    /// Radiant intensity along the spot's axis (W/sr per RGB channel).
    pub(crate) intensity: Rgb,
    pub(crate) falloff: Falloff,
    /// [`Radial::rim`], set by [`EmissionGrid::radial`].
    pub(crate) rim: [f64; 2],
}

impl Radial {
    /// The unit direction through the plane's point at grid coordinates `(a, b)`.
    #[inline]
    pub(super) fn direction(&self, a: f32, b: f32) -> Vec3 {
        let x = self.lo.x as f32 + a * self.step.x as f32;
        let y = self.lo.y as f32 + b * self.step.y as f32;
        (self.axis + self.e1 * x + self.e2 * y).normalize()
    }

    /// The power of cell `(i, j)`'s photon: the intensity times the cell's solid angle (exact)
    /// times a spot's falloff at its centre; `None` where that is zero.
    #[inline]
    fn cell_power(&self, [i, j]: [usize; 2]) -> Option<Rgb> {
        let f = self
            .falloff
            .at(self.direction(i as f32 + 0.5, j as f32 + 0.5));
        if f <= 0.0 {
            return None;
        }
        let x0 = self.lo.x + i as f64 * self.step.x;
        let y0 = self.lo.y + j as f64 * self.step.y;
        let omega = rectangle_solid_angle(x0, x0 + self.step.x, y0, y0 + self.step.y);
        Some(self.intensity * (omega as f32 * f))
    }
}

impl EmissionGrid {
    /// A grid of `nu x nv` parallel rays along unit `direction` from the plane's points
    /// `origin + u_step a + v_step b`, each carrying `power`.
    pub(crate) fn parallel(
        (origin, u_step, v_step): (Vec3, Vec3, Vec3),
        (nu, nv): (usize, usize),
        direction: Vec3,
        power: Rgb,
    ) -> Self {
        Self {
            origin,
            u_step,
            v_step,
            nu,
            nv,
            rays: Rays::Parallel { direction, power },
            total: power.as_dvec3() * (nu * nv) as f64,
            lit: nu * nv,
            wavelength: None,
            light: 0,
            disc: 0.0,
        }
    }

    /// This grid's rays as one band of a dispersive trace: light of `wavelength` nm, each
    /// ray's power scaled by the band's colour `weight`.
    #[must_use]
    pub(crate) fn in_band(&self, wavelength: f32, weight: Rgb) -> Self {
        let mut grid = match self.rays {
            Rays::Parallel { direction, power } => {
                Self::parallel(self.frame(), (self.nu, self.nv), direction, power * weight)
            }
            Rays::Radial(radial) => Self::radial(
                Radial {
                    intensity: radial.intensity * weight,
                    ..radial
                },
                (self.nu, self.nv),
            ),
        };
        grid.wavelength = Some(wavelength);
        grid.disc = self.disc;
        grid
    }

    /// The wavelength (nm) of the grid's light, for a band of a dispersive trace.
    #[must_use]
    pub fn wavelength(&self) -> Option<f32> {
        self.wavelength
    }

    /// This grid as the rays of the scene's light `index`.
    pub(crate) fn of_light(self, index: usize) -> Self {
        Self {
            light: index,
            ..self
        }
    }

    /// This parallel grid as the light of a sun's disc of half-angle `half` (radians) about
    /// its direction, for beams: see [`EmissionGrid::disc`].
    pub(crate) fn with_disc(self, half: f32) -> Self {
        Self { disc: half, ..self }
    }

    /// The half-angle (radians) of the sun's disc whose whole light this parallel grid carries
    /// as beams, each spread by the disc's image where it lands; 0 for a grid of one direction.
    #[must_use]
    pub fn disc(&self) -> f32 {
        self.disc
    }

    /// The index of the light in its scene whose rays these are.
    pub(crate) fn light(&self) -> usize {
        self.light
    }

    /// A grid of `nu x nv` rays from `radial`'s centre.
    pub(crate) fn radial(radial: Radial, (nu, nv): (usize, usize)) -> Self {
        let radial = Radial {
            rim: radial.rim(),
            ..radial
        };
        let lo = radial.lo.as_vec2();
        let step = radial.step.as_vec2();
        let mut grid = Self {
            origin: radial.centre + radial.axis + radial.e1 * lo.x + radial.e2 * lo.y,
            u_step: radial.e1 * step.x,
            v_step: radial.e2 * step.y,
            nu,
            nv,
            rays: Rays::Radial(radial),
            total: DVec3::ZERO,
            lit: 0,
            wavelength: None,
            light: 0,
            disc: 0.0,
        };
        // Row by row in parallel, the rows' sums added in order: the same bits at any thread
        // count.
        let rows: Vec<(DVec3, usize)> = (0..nv)
            .into_par_iter()
            .map(|j| {
                (0..nu)
                    .filter_map(|i| radial.cell_power([i, j]))
                    .fold((DVec3::ZERO, 0), |(s, n), p| (s + p.as_dvec3(), n + 1))
            })
            .collect();
        for (s, n) in rows {
            grid.total += s;
            grid.lit += n;
        }
        grid
    }

    /// The number of cells, `nu x nv`.
    #[must_use]
    pub fn len(&self) -> usize {
        self.nu * self.nv
    }

    /// `true` if the grid has no ray (never, for a grid built from a light).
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

    /// The cells that send a ray: every cell but those of a spot light outside its cone.
    #[must_use]
    pub fn lit(&self) -> usize {
        self.lit
    }

    /// The power of every ray of the grid together, W per RGB channel, summed in f64.
    #[must_use]
    pub fn total_power(&self) -> DVec3 {
        self.total
    }

    /// The power each ray of a parallel grid carries (W per RGB channel): irradiance x cell
    /// area; `None` for a grid of rays from a point, whose cells carry powers of their own
    /// ([`EmissionGrid::cell_power`]).
    #[must_use]
    pub fn photon_power(&self) -> Option<Rgb> {
        match self.rays {
            Rays::Parallel { power, .. } => Some(power),
            Rays::Radial(_) => None,
        }
    }

    /// The power of the ray of cell `(i, j)`, W per RGB channel; `None` for a cell that sends
    /// no ray (outside a spot's cone).
    #[must_use]
    #[inline]
    pub fn cell_power(&self, cell: [usize; 2]) -> Option<Rgb> {
        match &self.rays {
            Rays::Parallel { power, .. } => Some(*power),
            Rays::Radial(radial) => radial.cell_power(cell),
        }
    }

    /// The power a beam corner ray starts with, and the factor of each cell's beams: a
    /// parallel grid's rays all carry the cell's power (the factor is one); a radial grid's
    /// corners carry a unit transmittance and each cell's beams its own power.
    #[inline]
    pub(crate) fn corner_power(&self) -> Rgb {
        self.photon_power().unwrap_or(Vec3::ONE)
    }

    /// See [`EmissionGrid::corner_power`]: the factor of cell `cell`'s beams, `None` for a cell
    /// that sends no light. A radial grid's is the light the cell sends
    /// ([`Radial::cell_light`]): a spot's cells across its edge carry the part of it inside
    /// the cone, where their photons carry the falloff at the centre.
    #[inline]
    pub(crate) fn cell_factor(&self, cell: [usize; 2]) -> Option<Rgb> {
        match &self.rays {
            Rays::Parallel { .. } => Some(Vec3::ONE),
            Rays::Radial(radial) => radial.cell_light(cell),
        }
    }

    /// The power of every cell's beams together ([`EmissionGrid::cell_factor`]), W per RGB
    /// channel, summed in f64 row by row: [`EmissionGrid::total_power`] but for a spot, whose
    /// cells across its edge send the part inside the cone as beams.
    pub(crate) fn beam_power(&self) -> DVec3 {
        let Rays::Radial(radial) = &self.rays else {
            return self.total;
        };
        if matches!(radial.falloff, Falloff::None) {
            return self.total;
        }
        let rows: Vec<DVec3> = (0..self.nv)
            .into_par_iter()
            .map(|j| {
                (0..self.nu)
                    .filter_map(|i| radial.cell_light([i, j]))
                    .fold(DVec3::ZERO, |s, p| s + p.as_dvec3())
            })
            .collect();
        rows.into_iter().sum()
    }

    /// The factor of the beams of a triangle `t` of grid coordinates (see
    /// [`EmissionGrid::corner_power`]) started from an element, `t` inside a spot's cone
    /// ([`EmissionGrid::clip_to_cone`]): one for a parallel grid, whose rays carry their cell's
    /// power; for a radial grid the light it sends (its falloff integrated over its exact solid
    /// angle) per cell of its area. `None` where that is zero or `t` has no area.
    pub(crate) fn triangle_factor(&self, t: &[DVec2; 3]) -> Option<Rgb> {
        let Rays::Radial(r) = &self.rays else {
            return Some(Vec3::ONE);
        };
        let area = 0.5 * crate::geometry::twice_area(t).abs();
        if !(area > 0.0) {
            return None;
        }
        let omega = r.falloff_solid_angle(&t.map(|q| r.plane(q)), true);
        let factor = r.intensity * (omega / area) as f32;
        (omega > 0.0 && factor.is_finite()).then_some(factor)
    }

    /// The part of the convex polygon `p` of grid coordinates inside a spot's cone, into `out`
    /// (all of it for any other light): beams from the elements start from what the cone
    /// reaches of them, its edge cut as exactly as [`CONE_SIDES`](super::cone::CONE_SIDES)
    /// planes follow it.
    pub(crate) fn clip_to_cone(&self, p: &[DVec2], out: &mut Vec<DVec2>) {
        match &self.rays {
            Rays::Radial(r) if !matches!(r.falloff, Falloff::None) => {
                let plane: Vec<DVec2> = p.iter().map(|&q| r.plane(q)).collect();
                r.clip_to_cone(&plane, out);
                for q in out.iter_mut() {
                    *q = (*q - r.lo) / r.step;
                }
            }
            _ => {
                out.clear();
                out.extend_from_slice(p);
            }
        }
    }

    /// A radial grid's light and the normals of the four planes through it that bound the
    /// grid's directions (a point `p` is seen inside the grid where `(p - centre) . n >= 0` for
    /// each), and its axis; `None` for a parallel grid.
    pub(crate) fn frustum(&self) -> Option<(DVec3, [DVec3; 4], DVec3)> {
        let Rays::Radial(r) = &self.rays else {
            return None;
        };
        let (axis, e1, e2) = (r.axis.as_dvec3(), r.e1.as_dvec3(), r.e2.as_dvec3());
        let hi = r.lo + r.step * DVec2::new(self.nu as f64, self.nv as f64);
        Some((
            r.centre.as_dvec3(),
            [
                e1 - axis * r.lo.x,
                axis * hi.x - e1,
                e2 - axis * r.lo.y,
                axis * hi.y - e2,
            ],
            axis,
        ))
    }

    /// The unit direction of every ray of a parallel grid; `None` for rays from a point.
    #[must_use]
    pub fn parallel_direction(&self) -> Option<Vec3> {
        match self.rays {
            Rays::Parallel { direction, .. } => Some(direction),
            Rays::Radial(_) => None,
        }
    }

    /// The ray at grid coordinates `(a, b)`: its origin and unit direction. A parallel grid's
    /// starts at [`EmissionGrid::point`]; a radial grid's at the light, through that point.
    #[must_use]
    #[inline]
    pub fn ray_at(&self, a: f32, b: f32) -> (Vec3, Vec3) {
        match &self.rays {
            Rays::Parallel { direction, .. } => (self.point(a, b), *direction),
            Rays::Radial(radial) => (radial.centre, radial.direction(a, b)),
        }
    }

    /// The point of the grid's plane at grid coordinates `(a, b)`: `(0, 0)` is the grid's first
    /// corner and `(nu, nv)` its last. For a parallel grid, the emission plane before the scene;
    /// for a radial one, the plane at unit distance from the light.
    #[must_use]
    #[inline]
    pub fn point(&self, a: f32, b: f32) -> Vec3 {
        self.origin + self.u_step * a + self.v_step * b
    }

    /// The grid coordinates `(a, b)` of `p` seen along the grid's rays: projected along a
    /// parallel grid's direction onto its plane, or from a radial grid's light onto its plane
    /// (non-finite for a point not in front of that plane's side of the light). The inverse of
    /// [`EmissionGrid::ray_at`].
    #[must_use]
    pub fn grid_coordinates(&self, p: Vec3) -> Vec2 {
        match &self.rays {
            Rays::Parallel { .. } => {
                let q = p - self.origin;
                Vec2::new(
                    q.dot(self.u_step) / self.u_step.length_squared(),
                    q.dot(self.v_step) / self.v_step.length_squared(),
                )
            }
            Rays::Radial(r) => {
                let q = (p - r.centre).as_dvec3();
                let s = q.dot(r.axis.as_dvec3());
                if !(s > 0.0) {
                    return Vec2::NAN;
                }
                let x = q.dot(r.e1.as_dvec3()) / s;
                let y = q.dot(r.e2.as_dvec3()) / s;
                Vec2::new(
                    ((x - r.lo.x) / r.step.x) as f32,
                    ((y - r.lo.y) / r.step.y) as f32,
                )
            }
        }
    }

    /// How far along the grid's rays `p` lies, an affine function of the grid coordinates over
    /// any plane: for a parallel grid the distance from its plane along its direction; for a
    /// radial grid minus the reciprocal of the distance from its light along its axis. Nearer
    /// is smaller either way; `None` for a point not in front of a radial grid's light.
    pub(crate) fn farness(&self, p: Vec3) -> Option<f64> {
        match &self.rays {
            Rays::Parallel { direction, .. } => {
                Some((p.as_dvec3() - self.origin.as_dvec3()).dot(direction.as_dvec3()))
            }
            Rays::Radial(r) => {
                let s = (p - r.centre).as_dvec3().dot(r.axis.as_dvec3());
                (s > 0.0).then(|| -1.0 / s)
            }
        }
    }

    /// Origin and unit direction of ray `index`: at its cell's centre, or, with `jitter =
    /// Some(seed)`, at a point drawn uniformly in its cell from `(seed, index)` alone.
    #[must_use]
    #[cfg_attr(not(any(test, feature = "internals")), allow(dead_code))]
    pub fn ray(&self, index: usize, jitter: Option<u64>) -> (Vec3, Vec3) {
        let seed_hash = jitter.map(hash_seed);
        let (a, b) = self.coordinates_in_cell(index, self.cell_of(index), seed_hash);
        self.ray_at(a, b)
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

    /// The grid's first corner and its steps along `u` and `v`: [`EmissionGrid::point`] is
    /// `origin + u_step * a + v_step * b`.
    pub(crate) fn frame(&self) -> (Vec3, Vec3, Vec3) {
        (self.origin, self.u_step, self.v_step)
    }

    /// The grid coordinates of the origin of ray `index`, whose cell is `[i, j]`: its cell's
    /// centre, or with `seed_hash` a point drawn uniformly in the cell from `(seed, index)`.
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
