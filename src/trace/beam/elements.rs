//! Beams started from the elements ([`BeamStart::Elements`]): each specular element's polygon as
//! the light sees it on its grid's plane (along a parallel light's rays, or from a point light
//! onto one face of its cube of directions: a plane keeps a flat polygon's edges straight), cut
//! into triangles, clipped to the grid and to a spot's cone, each traced as a beam whose rays
//! are aimed at the element and which carries the light over it
//! ([`EmissionGrid::triangle_factor`]).
//!
//! A ray's first hit is one element, so the elements' polygons, each keeping the rays that meet
//! it first, share the light between them exactly: where one element shadows another, the rays
//! of the one behind meet the one in front first and carry nothing there
//! ([`Fate::Elsewhere`](crate::trace::path::Fate)).

use glam::{DVec2, Vec3};
use rayon::prelude::*;

use super::tracer::{Corner, Tracer, beam, same};
use super::visibility::{Depth, Occluders, seen};
use super::{Band, Budget};
use crate::error::Result;
use crate::geometry::{clip_convex, triangulate, twice_area};
use crate::progress::Progress;
use crate::scene::{ObjectId, Scene};
use crate::trace::Normals;
use crate::trace::driver;
use crate::trace::emission::EmissionGrid;
use crate::trace::layer::Seed;
use crate::trace::query::Accelerator;

/// How far a triangle's corner rays are moved in towards its centroid, as a fraction of the way:
/// a ray exactly through an element's edge or corner meets whichever side the element test
/// gives it at every later interface (the floor's edge under the water's edge, the far face of
/// a slab under its near face's edge), where a ray just inside meets the element whose light
/// it carries. The footprint is carried back out by the same fraction: exact for flat elements,
/// whose map is affine.
const INSET: f64 = 1e-3;

/// A triangle of an element's polygon on the grid's plane, of at most [`COARSE`] cells: the
/// grain of parallel work.
pub(super) struct Piece {
    pub(super) seed: (ObjectId, u32),
    pub(super) t: [DVec2; 3],
    /// What the light sees of the element: no other lies in front of the piece
    /// ([`Occluders::visible`]), so its rays' first hit is the element without a search.
    pub(super) seen: bool,
}

/// The largest piece, in cells, handed to a thread as one: a large element (a flat sheet of
/// glass) is shared between threads in pieces of this size.
const COARSE: f64 = 64.0;

/// Pieces traced together.
const PIECES_PER_WORK: usize = 64;

/// Leaves (triangles of at most a cell) traced between two checks for cancellation.
const CHECK_EVERY: usize = 64;

/// What the leaves of a piece report to as they are traced.
struct Report<'a> {
    budget: &'a Budget,
    progress: Option<&'a Progress>,
    leaves: usize,
}

impl<I: Accelerator> Tracer<'_, I> {
    /// The beams and photons of the grid's light started from every specular element of the
    /// scene, in the order of the objects and their elements, within `budget` (spent leaf by
    /// leaf). The pass's share of the progress is reported piece by piece. Each band keeps the
    /// most partial reflections each of its pieces' rays met ([`Band::partials`]). A pass of a
    /// reflection (code `1 << m`) given `reach`, those counts of the pass of code 0, traces only
    /// the pieces some ray of which met more than `m`: the rays of the others, which follow the
    /// same path as in that pass up to their `m`-th partial reflection, meet none there, and
    /// their pieces carry nothing in this pass.
    pub(super) fn beams_from_elements(
        &self,
        pieces: &[Piece],
        reach: Option<&[u32]>,
        budget: &Budget,
        progress: Option<&Progress>,
    ) -> Result<Vec<Band>> {
        // The pass's `m`: the first piece it traces must have met `m + 1` partial reflections.
        let needs = self.code.trailing_zeros() + 1;
        let share = self.share.over(pieces.len());
        let range = |w: usize| w * PIECES_PER_WORK..((w + 1) * PIECES_PER_WORK).min(pieces.len());
        let mut bands = Vec::new();
        driver::drive(
            driver::Blocks {
                count: pieces.len().div_ceil(PIECES_PER_WORK),
                progress,
                // Reported piece by piece instead.
                units: |_| 0,
            },
            |w| {
                let mut band = self.band();
                let mut report = Report {
                    budget,
                    progress,
                    leaves: 0,
                };
                for k in range(w) {
                    if reach.is_some_and(|reach| reach[k] < needs) {
                        share.done(k)?;
                        continue;
                    }
                    band.seed = Some(Seed {
                        element: pieces[k].seed,
                        seen: pieces[k].seen,
                    });
                    band.partial = 0;
                    self.cut(&pieces[k], &mut band, &mut report)?;
                    band.partials.push(band.partial);
                    share.done(k)?;
                }
                Ok(band)
            },
            |band| bands.push(band),
        )?;
        Ok(bands)
    }

    /// Piece `t` cut into a lattice of `n x n` leaves of at most a cell (`n` a power of two,
    /// its edges cut in `n`), the lattice's rays traced once for the leaves that share them,
    /// moved in towards the piece's centroid by [`INSET`]: each leaf a beam over its footprint
    /// where its rays agree, split as a cell's triangle is otherwise (with the whole leaf's
    /// flux). Where a leaf's three rays land on one receiver element, what lands there is carried
    /// back out by the same fraction. Each leaf carries the light's power over it
    /// ([`EmissionGrid::triangle_factor`]: for a point or spot light, its exact solid angle).
    /// The budget is spent leaf by leaf.
    fn cut(&self, piece: &Piece, band: &mut Band, report: &mut Report<'_>) -> Result<()> {
        let t = &piece.t;
        let area = 0.5 * twice_area(t).abs();
        if !(area > 0.0) {
            return Ok(());
        }
        let mut n = 1usize;
        while area / (n * n) as f64 > 1.0 {
            n *= 2;
        }
        let centroid = (t[0] + t[1] + t[2]) / 3.0;
        let arena = band.arena.len();
        let rays = band.rays;
        // The lattice's points row by row: row `j` holds `i = 0..=n - j`.
        let row = |j: usize| j * (n + 1) - j * (j.max(1) - 1) / 2;
        let index = |i: usize, j: usize| row(j) + i;
        let point = |i: usize, j: usize| {
            let (a, b) = (i as f64 / n as f64, j as f64 / n as f64);
            t[0] + (t[1] - t[0]) * a + (t[2] - t[0]) * b
        };
        let mut lattice = Vec::with_capacity((n + 1) * (n + 2) / 2);
        for j in 0..=n {
            for i in 0..=n - j {
                let q = centroid + (point(i, j) - centroid) * (1.0 - INSET);
                lattice.push(self.corner_in(q.as_vec2(), band));
            }
        }
        band.rays += lattice.len();
        report.budget.spend(band.rays - rays, 0)?;
        let leaf_area = area / (n * n) as f64;
        for j in 0..n {
            for i in 0..n - j {
                let up = [(i, j), (i + 1, j), (i, j + 1)];
                let down = [(i + 1, j), (i + 1, j + 1), (i, j + 1)];
                let count = if i + j + 1 < n { 2 } else { 1 };
                for leaf in [up, down].into_iter().take(count) {
                    report.leaves += 1;
                    if report.leaves.is_multiple_of(CHECK_EVERY)
                        && let Some(p) = report.progress
                    {
                        p.check()?;
                    }
                    // A spot's leaves outside its cone carry nothing.
                    let Some(factor) = self.grid.triangle_factor(&leaf.map(|(i, j)| point(i, j)))
                    else {
                        continue;
                    };
                    band.factor = factor;
                    let (rays, beams, photons) = (band.rays, band.beams.len(), band.photons.len());
                    let corners = leaf.map(|(i, j)| lattice[index(i, j)]);
                    self.leaf(corners, leaf_area, centroid, band);
                    report.budget.spend(
                        band.rays - rays,
                        band.beams.len() + band.photons.len() - beams - photons,
                    )?;
                }
            }
        }
        // The rays' hits are not needed past the piece.
        band.arena.truncate(arena);
        Ok(())
    }

    /// One leaf of at most a cell of `area`, its corner rays traced (see [`Tracer::cut`]),
    /// moved in towards `centroid`. With [`Normals::Interpolated`] every leaf, of a lattice too
    /// (an element larger than a cell), is cut where the smooth surface's warp bends its
    /// footprint or its power ([`Tracer::triangle`]).
    fn leaf(&self, corners: [Corner; 3], area: f64, centroid: DVec2, band: &mut Band) {
        if !(area > 0.0) {
            return;
        }
        let (beams, photons) = (band.beams.len(), band.photons.len());
        let e = corners.map(|(_, e)| e);
        // The smooth surface's map is not affine: a beam of a whole element is cut where it bends.
        if same(&e) && self.options.normals == Normals::Flat {
            if e[0].stored {
                let p = e.map(|e| e.position);
                band.beams
                    .push(beam(&e, [p[0], p[1], p[2], p[2]], area as f32, band.factor));
            }
            band.account(&e, area as f32);
        } else {
            self.triangle(corners, 0, area as f32, band);
        }
        // Carried back out about the image of the centroid (by the leaf's map, affine for flat
        // elements), where every corner landed on one receiver element: what lands on it.
        let on_one = e
            .iter()
            .all(|c| c.stored && c.object == e[0].object && c.element == e[0].element);
        if !on_one {
            return;
        }
        let q = corners.map(|(q, _)| q.as_dvec2());
        let whole = twice_area(&q);
        if !(whole.abs() > 0.0) {
            return;
        }
        let weight = |a: DVec2, b: DVec2| twice_area(&[centroid, a, b]) / whole;
        let lambda = [weight(q[1], q[2]), weight(q[2], q[0]), weight(q[0], q[1])];
        let image = e
            .iter()
            .zip(lambda)
            .map(|(c, l)| c.position.as_dvec3() * l)
            .sum::<glam::DVec3>();
        let out = |p: Vec3| (image + (p.as_dvec3() - image) / (1.0 - INSET)).as_vec3();
        let on = |object: ObjectId, element: u32| object == e[0].object && element == e[0].element;
        for b in &mut band.beams[beams..] {
            if on(b.object, b.element) {
                b.corners = b.corners.map(out);
            }
        }
        for p in &mut band.photons[photons..] {
            if on(p.object, p.element) {
                p.position = out(p.position);
            }
        }
    }
}

/// Every piece of [`Tracer::beams_from_elements`] of `grid`, in order; `hidden` is
/// [`hidden_sides`] of each object of `scene` (empty for one not specular). Each element's
/// triangles are clipped to the grid and cut in four until no piece is larger than [`COARSE`]
/// cells, then each piece keeps what the light sees of it ([`Occluders::visible`]), in the
/// pieces' order.
pub(super) fn pieces(
    scene: &Scene,
    grid: &EmissionGrid,
    hidden: &[Vec<Option<f32>>],
) -> Vec<Piece> {
    let coarse = coarse_pieces(scene, grid, hidden);
    if coarse.is_empty() {
        return Vec::new();
    }
    let occluders = Occluders::new(scene, grid, hidden);
    let parts: Vec<Vec<Piece>> = coarse
        .par_chunks(PIECES_PER_WORK)
        .map(|chunk| {
            let mut out = Vec::with_capacity(chunk.len());
            for (piece, depth) in chunk {
                let seed = piece.seed;
                match depth {
                    Some(depth) => occluders.visible(&piece.t, depth, seed, &mut |t| {
                        out.push(Piece {
                            seed,
                            t,
                            seen: true,
                        });
                    }),
                    None => out.push(Piece {
                        seed,
                        t: piece.t,
                        seen: false,
                    }),
                }
            }
            out
        })
        .collect();
    let mut out = Vec::with_capacity(parts.iter().map(Vec::len).sum());
    for part in parts {
        out.extend(part);
    }
    out
}

/// Every specular element's triangles on the grid's plane (but a closed object's elements
/// facing away from the light), clipped to the grid and cut in four until no piece is larger
/// than [`COARSE`] cells, with the element's depth along the light (`None` edge-on); in the
/// order of the objects and their elements.
fn coarse_pieces(
    scene: &Scene,
    grid: &EmissionGrid,
    hidden: &[Vec<Option<f32>>],
) -> Vec<(Piece, Option<Depth>)> {
    let direction = grid.parallel_direction().unwrap_or(Vec3::ZERO);
    let (nu, nv) = grid.dims();
    let (nu, nv) = (nu as f64, nv as f64);
    let frame = [
        DVec2::ZERO,
        DVec2::new(nu, 0.0),
        DVec2::new(nu, nv),
        DVec2::new(0.0, nv),
    ];
    let (mut polygon, mut depths, mut piece, mut spare, mut inside) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut out = Vec::new();
    for (i, o) in scene.objects().iter().enumerate() {
        if !o.material().is_specular() {
            continue;
        }
        // A closed shell's elements facing away from the light are behind its others.
        for (e, hidden) in hidden[i].iter().enumerate() {
            if let Some(side) = hidden
                && side * o.elements()[e].normal().dot(direction) > 0.0
            {
                continue;
            }
            seen(grid, o, e, &mut polygon, &mut depths);
            if !polygon.iter().all(|c| c.is_finite()) {
                continue;
            }
            let triangles = if polygon.len() == 3 {
                vec![[0, 1, 2]]
            } else {
                triangulate(&polygon)
            };
            let seed = (ObjectId(i as u32), e as u32);
            for [a, b, c] in triangles {
                // Every element of a target lies inside its grid, up to rounding.
                let triangle = [polygon[a], polygon[b], polygon[c]];
                let depth = Depth::through(&triangle, [depths[a], depths[b], depths[c]]);
                if !clip_convex(&triangle, &frame, &mut piece, &mut spare) || piece.len() < 3 {
                    continue;
                }
                // What a spot's cone reaches of it.
                grid.clip_to_cone(&piece, &mut inside);
                for k in 1..inside.len().saturating_sub(1) {
                    quarter_until(&[inside[0], inside[k], inside[k + 1]], COARSE, &mut |t| {
                        out.push((
                            Piece {
                                seed,
                                t,
                                seen: false,
                            },
                            depth,
                        ));
                    });
                }
            }
        }
    }
    out
}

/// The rays of the lattice [`Tracer::cut`] traces for piece `t`.
pub(super) fn lattice_rays(t: &[DVec2; 3]) -> usize {
    let area = 0.5 * twice_area(t).abs();
    if !(area > 0.0) {
        return 0;
    }
    let mut n = 1usize;
    while area / (n * n) as f64 > 1.0 {
        n *= 2;
    }
    (n + 1) * (n + 2) / 2
}

/// `t` cut in four (at its edges' middles) until no piece is larger than `largest`, each piece
/// handed to `each` in order.
fn quarter_until(t: &[DVec2; 3], largest: f64, each: &mut impl FnMut([DVec2; 3])) {
    let area = 0.5 * twice_area(t).abs();
    if !(area > largest) {
        each(*t);
        return;
    }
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
        quarter_until(&child, largest, each);
    }
}
