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
use crate::scene::{Material, Scene, project};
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
        let object = &scene.objects()[g.object as usize];
        let axis = g.axis;
        let bounds = g.bounds;
        let scale = f64::from(g.scale.max(1e-30));
        let diagonal = f64::from(bounds.size().length());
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
        // A ray is checked to start farther than this inside its element's shape.
        let inside = 3.0 * tolerance;
        let n = object.elements().len();
        let frames: Vec<Frame> = (0..n)
            .into_par_iter()
            .with_min_len(1024)
            // Each task marks the elements it has checked for the element at hand: a candidate
            // is listed in several cells.
            .map_init(
                || vec![u32::MAX; n],
                |checked, e| {
                    let element = &object.elements()[e];
                    let flat = element.normal();
                    let ior = element
                        .ior_override()
                        .unwrap_or_else(|| medium.ior_at(grid.wavelength()));
                    let (n1, n2) = if incident.dot(flat) < 0.0 {
                        (1.0, ior)
                    } else {
                        (ior, 1.0)
                    };
                    // The direction tracing gives every photon leaving this element first.
                    let d = match refract(incident, flat, n1, n2) {
                        Refraction::Transmitted { direction, .. } => direction,
                        Refraction::TotalInternalReflection { reflected } => reflected,
                    };
                    let none = Frame {
                        origin: Vec3::ZERO,
                        u: Vec3::ZERO,
                        v: Vec3::ZERO,
                        edges: Edges::NONE,
                    };
                    let d64 = d.as_dvec3().normalize();
                    // A direction near the surface's plane crosses many cells: not worth it.
                    if !d64.is_finite() || d64[axis].abs() < 0.25 {
                        return none;
                    }
                    let (u, v) = d64.any_orthonormal_pair();
                    let (u, v) = (u.as_vec3(), v.as_vec3());
                    let (u64, v64) = (u.as_dvec3(), v.as_dvec3());
                    let vertices = object.element_vertices(e);
                    let origin = object.positions()[vertices[0] as usize];
                    let origin64 = origin.as_dvec3();
                    let frame_of = |p: Vec3| {
                        let q = p.as_dvec3() - origin64;
                        DVec2::new(q.dot(u64), q.dot(v64))
                    };
                    if vertices.len() > 4 {
                        return none;
                    }
                    let mut corners = [DVec2::ZERO; 4];
                    for (c, &i) in corners.iter_mut().zip(vertices) {
                        *c = frame_of(object.positions()[i as usize]);
                    }
                    let shape = &corners[..vertices.len()];
                    let edges = Edges::new(shape, [1.0, 1.0], inside);
                    if edges.is_none() {
                        return none;
                    }
                    let (shape_lo, shape_hi) = extent(shape);
                    let axes = Axes::new(shape);
                    // The rays cross the surface's bounds within this distance of the element
                    // along the surface's axis; the cells under that sweep hold every element they
                    // may hit.
                    // A ray starts at a point of the element's plane over it: within `sqrt(3)`
                    // of its corners' distance from the plane (the paper's test), or that
                    // distance over the cosine to the light (the watertight test's plane
                    // point), of the corners' box; twice the larger, and the hit point's
                    // rounding.
                    let (lo, hi) = element_box(object, e);
                    let cos_light = f64::from(flat.dot(incident).abs());
                    let grow = 2.0 * deviations[e] * (3f64.sqrt() + 1.0 / cos_light) + tolerance;
                    if !(grow < f64::from(g.scale)) {
                        return none;
                    }
                    let (lo, hi) = (lo - Vec3::splat(grow as f32), hi + Vec3::splat(grow as f32));
                    let reach = if d64[axis] < 0.0 {
                        f64::from(hi[axis] - bounds.min[axis]) / -d64[axis]
                    } else {
                        f64::from(bounds.max[axis] - lo[axis]) / d64[axis]
                    };
                    let step = project(d, axis) * (reach as f32);
                    let (a, b) = (project(lo, axis), project(hi, axis));
                    let (sweep_lo, sweep_hi) = (a.min(a + step), b.max(b + step));
                    let mut clear = true;
                    let searched = g.elements_under(sweep_lo, sweep_hi, MAX_CELLS, |f| {
                        if !clear || f as usize == e || checked[f as usize] == e as u32 {
                            return;
                        }
                        checked[f as usize] = e as u32;
                        let vertices = object.element_vertices(f as usize);
                        if vertices.len() > 4 {
                            clear = false;
                            return;
                        }
                        let mut corners = [DVec2::ZERO; 4];
                        for (c, &i) in corners.iter_mut().zip(vertices) {
                            *c = frame_of(object.positions()[i as usize]);
                        }
                        let other = &corners[..vertices.len()];
                        // Boxes apart (by more than the tolerance): surely separated.
                        let (lo, hi) = extent(other);
                        let apart = lo.x > shape_hi.x + tolerance
                            || hi.x < shape_lo.x - tolerance
                            || lo.y > shape_hi.y + tolerance
                            || hi.y < shape_lo.y - tolerance;
                        clear = apart || axes.separate(shape, other, tolerance);
                    });
                    if !(searched && clear) {
                        return none;
                    }
                    Frame {
                        origin,
                        u,
                        v,
                        edges,
                    }
                },
            )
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
fn element_box(object: &crate::scene::Object, e: usize) -> (Vec3, Vec3) {
    let mut lo = Vec3::INFINITY;
    let mut hi = Vec3::NEG_INFINITY;
    for &i in object.element_vertices(e) {
        let p = object.positions()[i as usize];
        lo = lo.min(p);
        hi = hi.max(p);
    }
    (lo, hi)
}
