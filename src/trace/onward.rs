//! The second hits of a directional light's photons through a height field with flat normals.
//!
//! Every photon of a directional light that first hits element `e` of a water surface leaves
//! it along one direction `d_e` (its plane's refraction or total reflection of the light), so
//! the rays leaving `e` are parallel too. Seen along `d_e`, a ray is a point of the plane
//! across it. If no other element of the surface, seen along `d_e`, comes near `e`'s shape
//! shrunk by a margin (the neighbours only touch it, as on a surface whose waves are less steep
//! than the rays), a ray starting well inside that shrunk shape cannot hit the surface again:
//! its next hit is among the other objects alone, and the scene's structure may skip the surface
//! ([`Accelerator::closest_excluding`]). The build checks this once per element, searching the
//! neighbours through the surface's [`Grid`]; each ray only checks that it starts well inside.

use glam::{DVec2, Vec3};
use rayon::prelude::*;

use super::grid::Grid;
use super::optics::{Refraction, refract};
use super::packed::element_deviation;
#[cfg(doc)]
use super::query::Accelerator;
use super::query::Query;
use crate::geometry::{Axes, Edges, extent};
use crate::scene::{Material, Object, Refractive, Scene, project};
use crate::trace::emission::EmissionGrid;

/// At most this many grid cells are searched for an element's neighbours along its direction;
/// an element whose rays cross more stays with the general query.
const MAX_CELLS: u64 = 256;

/// An element's direction seen from its own frame: a ray leaving it starts at `origin + x u +
/// y v + z d_e`, and `edges` tells whether `(x, y)` is well inside the element's shape.
#[derive(Clone, Copy, Debug)]
struct Frame {
    origin: Vec3,
    u: Vec3,
    v: Vec3,
    /// [`Edges::NONE`] for an element whose rays may hit its surface again.
    edges: Edges,
}

/// The second-hit shortcut of one emission grid's photons through one height-field object (see
/// the module docs).
#[derive(Debug)]
pub(crate) struct Onward {
    /// The object.
    object: u32,
    frames: Vec<Frame>,
}

/// What every element's check reads: the surface, its grid, the light and the tolerances.
struct Surface<'a> {
    object: &'a Object,
    grid: &'a Grid,
    medium: &'a Refractive,
    /// The light's direction and wavelength.
    incident: Vec3,
    wavelength: Option<f32>,
    /// Each element's corners' largest distance from its plane.
    deviations: Vec<f64>,
    /// How far a ray may be from the line it is checked as ([`Surface::new`]).
    tolerance: f64,
    /// A ray is checked to start farther than this inside its element's shape.
    inside: f64,
}

impl<'a> Surface<'a> {
    /// The surface of grid `g`'s object, of `medium`, lit along `incident` at `wavelength`.
    fn new(
        scene: &'a Scene,
        g: &'a Grid,
        medium: &'a Refractive,
        (incident, wavelength): (Vec3, Option<f32>),
    ) -> Self {
        let object = &scene.objects()[g.object as usize];
        let scale = f64::from(g.scale.max(1e-30));
        let diagonal = f64::from(g.bounds.size().length());
        // How far a ray may be from the line it is checked as: its start, a computed hit point,
        // lies within `ray_pad` (32 ulps of the magnitudes) of its element; a hit it may make
        // lies within as much of its own element. Far above both, and the ray's direction's
        // rounding over the surface's extent.
        // The ray's direction's rounding (its frame is `f32`, within an ulp or so of across it)
        // over the at most four diagonals it travels in the surface's bounds (the direction is
        // at least a quarter along the axis) is about 4e-7 of the diagonal: a fifth of the term.
        // And where corners lie off their element's plane, the paper's test takes hits up to
        // `sqrt(3)` of that distance outside the corners seen along any direction: twice the
        // most of any element here.
        let deviations: Vec<f64> = (0..object.elements().len())
            .into_par_iter()
            .map(|e| element_deviation(object, e))
            .collect();
        let off_plane = deviations.iter().copied().fold(0.0, f64::max);
        let tolerance = 128.0 * f64::from(f32::EPSILON) * 2.0 * scale
            + 1e-6 * diagonal
            + 2.0 * 3f64.sqrt() * off_plane;
        Self {
            object,
            grid: g,
            medium,
            incident,
            wavelength,
            deviations,
            tolerance,
            inside: 3.0 * tolerance,
        }
    }

    /// The direction tracing gives every photon leaving element `e` first: the refraction of
    /// the light by its plane, or its total reflection.
    fn leaving_direction(&self, e: usize) -> Vec3 {
        let element = &self.object.elements()[e];
        let flat = element.normal();
        let ior = element
            .ior_override()
            .unwrap_or_else(|| self.medium.ior_at(self.wavelength));
        let (n1, n2) = if self.incident.dot(flat) < 0.0 {
            (1.0, ior)
        } else {
            (ior, 1.0)
        };
        match refract(self.incident, flat, n1, n2) {
            Refraction::Transmitted { direction, .. } => direction,
            Refraction::TotalInternalReflection { reflected } => reflected,
        }
    }

    /// Element `e`'s frame: its rays' direction seen from it, with the edges of its shape
    /// shrunk by [`Surface::inside`] if no other element comes near it along that direction;
    /// [`Edges::NONE`] where that is not shown. `checked` marks the elements already compared
    /// with `e` (a candidate is listed in several cells).
    fn frame(&self, checked: &mut [u32], e: usize) -> Frame {
        let none = Frame {
            origin: Vec3::ZERO,
            u: Vec3::ZERO,
            v: Vec3::ZERO,
            edges: Edges::NONE,
        };
        let object = self.object;
        let d = self.leaving_direction(e);
        let d64 = d.as_dvec3().normalize();
        // A direction near the surface's plane crosses many cells: not worth it.
        if !d64.is_finite() || d64[self.grid.axis].abs() < 0.25 {
            return none;
        }
        let (u, v) = d64.any_orthonormal_pair();
        let (u, v) = (u.as_vec3(), v.as_vec3());
        let vertices = object.element_vertices(e);
        let origin = object.positions()[vertices[0] as usize];
        let seen = Seen {
            origin: origin.as_dvec3(),
            u: u.as_dvec3(),
            v: v.as_dvec3(),
        };
        let Some(corners) = seen.corners(object, e) else {
            return none;
        };
        let shape = &corners.0[..corners.1];
        let edges = Edges::new(shape, [1.0, 1.0], self.inside);
        if edges.is_none() {
            return none;
        }
        let Some((sweep_lo, sweep_hi)) = self.sweep(e, d, d64) else {
            return none;
        };
        if !self.clear(checked, e, &seen, shape, (sweep_lo, sweep_hi)) {
            return none;
        }
        Frame {
            origin,
            u,
            v,
            edges,
        }
    }

    /// The rectangle, across the surface's axis, that element `e`'s rays (along `d`, `d64` in
    /// `f64`) sweep before they leave the surface's bounds: the cells under it hold every
    /// element they may hit. `None` if the element's growth is not below the surface's scale.
    fn sweep(&self, e: usize, d: Vec3, d64: glam::DVec3) -> Option<(glam::Vec2, glam::Vec2)> {
        let (axis, bounds) = (self.grid.axis, self.grid.bounds);
        let flat = self.object.elements()[e].normal();
        // A ray starts at a point of the element's plane over it: within `sqrt(3)` of its
        // corners' distance from the plane (the paper's test), or that distance over the cosine
        // to the light (the watertight test's plane point), of the corners' box; twice the
        // larger, and the hit point's rounding.
        let (lo, hi) = element_box(self.object, e);
        let cos_light = f64::from(flat.dot(self.incident).abs());
        let grow = 2.0 * self.deviations[e] * (3f64.sqrt() + 1.0 / cos_light) + self.tolerance;
        if !(grow < f64::from(self.grid.scale)) {
            return None;
        }
        let (lo, hi) = (lo - Vec3::splat(grow as f32), hi + Vec3::splat(grow as f32));
        let reach = if d64[axis] < 0.0 {
            f64::from(hi[axis] - bounds.min[axis]) / -d64[axis]
        } else {
            f64::from(bounds.max[axis] - lo[axis]) / d64[axis]
        };
        let step = project(d, axis) * (reach as f32);
        let (a, b) = (project(lo, axis), project(hi, axis));
        Some((a.min(a + step), b.max(b + step)))
    }

    /// `true` if every element listed under `sweep` other than `e`, seen as `seen` sees `e`,
    /// is separated from `e`'s `shape` by more than the tolerance (and the search did not
    /// cover too many cells).
    fn clear(
        &self,
        checked: &mut [u32],
        e: usize,
        seen: &Seen,
        shape: &[DVec2],
        (sweep_lo, sweep_hi): (glam::Vec2, glam::Vec2),
    ) -> bool {
        let tolerance = self.tolerance;
        let (shape_lo, shape_hi) = extent(shape);
        let axes = Axes::new(shape);
        let mut clear = true;
        let searched = self
            .grid
            .elements_under(sweep_lo, sweep_hi, MAX_CELLS, |f| {
                if !clear || f as usize == e || checked[f as usize] == e as u32 {
                    return;
                }
                checked[f as usize] = e as u32;
                let Some((corners, count)) = seen.corners(self.object, f as usize) else {
                    clear = false;
                    return;
                };
                let other = &corners[..count];
                // Boxes apart (by more than the tolerance): surely separated.
                let (lo, hi) = extent(other);
                let apart = lo.x > shape_hi.x + tolerance
                    || hi.x < shape_lo.x - tolerance
                    || lo.y > shape_hi.y + tolerance
                    || hi.y < shape_lo.y - tolerance;
                clear = apart || axes.separate(shape, other, tolerance);
            });
        searched && clear
    }
}

/// The plane across an element's rays, in `f64`: a point `p` is seen at
/// `((p - origin) . u, (p - origin) . v)`.
struct Seen {
    origin: glam::DVec3,
    u: glam::DVec3,
    v: glam::DVec3,
}

impl Seen {
    /// Element `e`'s corners seen so and their count, `None` for a polygon of more than four.
    fn corners(&self, object: &Object, e: usize) -> Option<([DVec2; 4], usize)> {
        let vertices = object.element_vertices(e);
        if vertices.len() > 4 {
            return None;
        }
        let mut corners = [DVec2::ZERO; 4];
        for (c, &i) in corners.iter_mut().zip(vertices) {
            let q = object.positions()[i as usize].as_dvec3() - self.origin;
            *c = DVec2::new(q.dot(self.u), q.dot(self.v));
        }
        Some((corners, vertices.len()))
    }
}

impl Onward {
    /// The shortcut for photons of `grid` (flat normals) through the first refractive object
    /// among those `grids` are built over, or `None` if there is none (or it would not serve).
    pub(crate) fn build(scene: &Scene, grids: &[Grid], grid: &EmissionGrid) -> Option<Self> {
        let incident = grid.parallel_direction()?;
        let (g, medium) =
            grids
                .iter()
                .find_map(|g| match scene.objects()[g.object as usize].material() {
                    Material::Refractive(medium) => Some((g, medium)),
                    _ => None,
                })?;
        let surface = Surface::new(scene, g, medium, (incident, grid.wavelength()));
        let n = surface.object.elements().len();
        let frames: Vec<Frame> = (0..n)
            .into_par_iter()
            .with_min_len(1024)
            // Each task marks the elements it has checked for the element at hand: a candidate
            // is listed in several cells.
            .map_init(|| vec![u32::MAX; n], |checked, e| surface.frame(checked, e))
            .collect();
        Some(Self {
            object: g.object,
            frames,
        })
    }

    /// The object whose surface the shortcut skips, if the ray of `query`, leaving its first
    /// hit (the element it skips), starts well inside a clear element of it: its next hit is
    /// then [`Accelerator::closest_excluding`] that object. `None` where the general query must
    /// decide.
    #[inline]
    pub(crate) fn excluded(&self, query: &Query<'_>) -> Option<u32> {
        let (object, element) = query.skip?;
        if object != self.object {
            return None;
        }
        let frame = &self.frames[element as usize];
        let q = query.ray.origin - frame.origin;
        frame
            .edges
            .decide(q.dot(frame.u), q.dot(frame.v))
            .1
            .then_some(object)
    }
}

/// The element's corners' box.
fn element_box(object: &Object, e: usize) -> (Vec3, Vec3) {
    let mut lo = Vec3::INFINITY;
    let mut hi = Vec3::NEG_INFINITY;
    for &i in object.element_vertices(e) {
        let p = object.positions()[i as usize];
        lo = lo.min(p);
        hi = hi.max(p);
    }
    (lo, hi)
}
