//! Beams started from the elements ([`BeamStart::Elements`]): each specular element's polygon as
//! a parallel light sees it, cut into triangles on the grid's plane and clipped to the grid, each
//! traced as a beam whose rays are aimed at the element.
//!
//! A ray's first hit is one element, so the elements' polygons, each keeping the rays that meet
//! it first, share the light between them exactly: where one element shadows another, the rays
//! of the one behind meet the one in front first and carry nothing there
//! ([`Fate::Elsewhere`](crate::trace::path::Fate)).

use glam::{DVec2, Vec3};
use rayon::prelude::*;

use super::tracer::{Tracer, beam, same};
use super::{Band, Budget};
use crate::error::Result;
use crate::geometry::{clip_convex, triangulate, twice_area};
use crate::progress::Progress;
use crate::scene::ObjectId;
use crate::trace::Normals;
use crate::trace::query::Accelerator;

#[cfg(doc)]
use crate::trace::BeamStart;

/// Elements traced together: the grain of parallel work.
const ELEMENTS_PER_WORK: usize = 256;

/// How far a triangle's corner rays are moved in towards its centroid, as a fraction of the way:
/// a ray exactly through an element's edge or corner meets whichever side the element test
/// gives it at every later interface (the floor's edge under the water's edge, the far face of
/// a slab under its near face's edge), where a ray just inside meets the element whose light
/// it carries. The footprint is carried back out by the same fraction: exact for flat elements,
/// whose map is affine.
const INSET: f64 = 1e-3;

impl<I: Accelerator> Tracer<'_, I> {
    /// The beams and photons of the grid's light started from every specular element of the
    /// scene, in the order of the objects and their elements, within `budget`. The progress
    /// advances by the grid's cells in proportion to the elements done, in the pass of code 0.
    pub(super) fn beams_from_elements(
        &self,
        budget: &Budget,
        progress: Option<&Progress>,
    ) -> Result<Vec<Band>> {
        let scene = self.scene;
        let direction = self.grid.parallel_direction().unwrap_or(Vec3::ZERO);
        let seeds: Vec<(ObjectId, u32)> = scene
            .objects()
            .iter()
            .enumerate()
            .filter(|(_, o)| o.material().is_specular())
            .flat_map(|(i, o)| {
                // A closed object's elements facing away from the light are behind its others.
                let hidden = hidden_side(o);
                (0..o.elements().len() as u32)
                    .filter(move |&e| {
                        hidden.is_none_or(|side| {
                            side * o.elements()[e as usize].normal().dot(direction) <= 0.0
                        })
                    })
                    .map(move |e| (ObjectId(i as u32), e))
            })
            .collect();
        let (nu, nv) = self.grid.dims();
        let (nu, nv) = (nu as f64, nv as f64);
        let grid = [
            DVec2::ZERO,
            DVec2::new(nu, 0.0),
            DVec2::new(nu, nv),
            DVec2::new(0.0, nv),
        ];
        let cells = self.grid.len() as u64;
        let count = seeds.len().max(1) as u64;
        (0..seeds.len().div_ceil(ELEMENTS_PER_WORK))
            .into_par_iter()
            .map(|w| {
                if let Some(p) = progress {
                    p.check()?;
                }
                let range = w * ELEMENTS_PER_WORK..((w + 1) * ELEMENTS_PER_WORK).min(seeds.len());
                let mut band = Band {
                    factor: Vec3::ONE,
                    ..Band::default()
                };
                let (mut polygon, mut piece, mut spare) = (Vec::new(), Vec::new(), Vec::new());
                for &(object, element) in &seeds[range.clone()] {
                    let (rays, made) = (band.rays, band.beams.len() + band.photons.len());
                    band.seed = Some((object, element));
                    let o = &scene.objects()[object.index()];
                    polygon.clear();
                    polygon.extend(o.element_vertices(element as usize).iter().map(|&v| {
                        self.grid
                            .grid_coordinates(o.positions()[v as usize])
                            .as_dvec2()
                    }));
                    let triangles = if polygon.len() == 3 {
                        vec![[0, 1, 2]]
                    } else {
                        triangulate(&polygon)
                    };
                    for [a, b, c] in triangles {
                        // Every element of a target lies inside its grid, up to rounding.
                        let triangle = [polygon[a], polygon[b], polygon[c]];
                        if !clip_convex(&triangle, &grid, &mut piece, &mut spare) {
                            continue;
                        }
                        for k in 1..piece.len().saturating_sub(1) {
                            self.cut(&[piece[0], piece[k], piece[k + 1]], &mut band);
                        }
                    }
                    budget.spend(
                        band.rays - rays,
                        band.beams.len() + band.photons.len() - made,
                    )?;
                }
                if let Some(p) = progress.filter(|_| self.code == 0) {
                    p.advance(
                        cells * range.end as u64 / count - cells * range.start as u64 / count,
                    );
                }
                Ok(band)
            })
            .collect()
    }

    /// Triangle `t` of an element's polygon on the grid's plane, cut in four until no piece is
    /// larger than a cell, each piece traced with its rays moved in by [`INSET`]: a beam over its
    /// footprint carried back out where its rays agree, split as a cell's triangle is otherwise
    /// (its pieces spread over the moved-in triangle, with the whole triangle's flux).
    fn cut(&self, t: &[DVec2; 3], band: &mut Band) {
        let area = 0.5 * twice_area(t).abs();
        if !(area > 0.0) {
            return;
        }
        if area > 1.0 {
            let m = [
                (t[0] + t[1]) * 0.5,
                (t[1] + t[2]) * 0.5,
                (t[2] + t[0]) * 0.5,
            ];
            for child in [
                [t[0], m[0], m[2]],
                [m[0], t[1], m[1]],
                [m[2], m[1], t[2]],
                [m[0], m[1], m[2]],
            ] {
                self.cut(&child, band);
            }
            return;
        }
        let centroid = (t[0] + t[1] + t[2]) / 3.0;
        band.rays += 3;
        let corners =
            t.map(|q| self.corner_in((centroid + (q - centroid) * (1.0 - INSET)).as_vec2(), band));
        let e = corners.map(|(_, e)| e);
        // The smooth surface's map is not affine: its beams are cut where it bends instead.
        if !same(&e) || self.options.normals == Normals::Interpolated {
            self.triangle(corners, 0, area as f32, band);
            return;
        }
        if !e[0].stored {
            return;
        }
        let p = e.map(|e| e.position.as_dvec3());
        let mean = (p[0] + p[1] + p[2]) / 3.0;
        let out = p.map(|p| (mean + (p - mean) / (1.0 - INSET)).as_vec3());
        band.beams.push(beam(
            &e,
            [out[0], out[1], out[2], out[2]],
            area as f32,
            band.factor,
        ));
    }
}

/// For a closed object (every edge of its elements met once each way by another element), the
/// sign `s` such that an element with `s (n . d) > 0` faces away from light travelling along `d`
/// (`1` for outward normals, by the sign of its volume, `-1` for inward ones): a ray from outside
/// meets one of its elements facing the light first. `None` for an open object, whose elements
/// may be met from either side.
fn hidden_side(object: &crate::scene::Object) -> Option<f32> {
    let mut edges = Vec::with_capacity(object.elements().len() * 3);
    let mut volume = 0.0f64;
    let p = object.positions();
    for e in 0..object.elements().len() {
        let c = object.element_vertices(e);
        for k in 0..c.len() {
            edges.push((u64::from(c[k]) << 32) | u64::from(c[(k + 1) % c.len()]));
        }
        let a = p[c[0] as usize].as_dvec3();
        for k in 1..c.len() - 1 {
            let (b, d) = (p[c[k] as usize].as_dvec3(), p[c[k + 1] as usize].as_dvec3());
            volume += a.dot(b.cross(d));
        }
    }
    edges.sort_unstable();
    let unique = edges.windows(2).all(|w| w[0] != w[1]);
    let closed = unique
        && edges
            .iter()
            .all(|&k| edges.binary_search(&k.rotate_right(32)).is_ok());
    (closed && volume != 0.0).then_some(if volume > 0.0 { 1.0 } else { -1.0 })
}
