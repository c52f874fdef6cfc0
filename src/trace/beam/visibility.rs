//! What a parallel light sees of each element: the part of its polygon on the grid's plane
//! that no other element lies in front of.
//!
//! Every element but a closed shell's sides facing away (which its other sides hide) is an
//! occluder: a triangle on the grid's plane with its depth along the light, an affine function
//! of the grid coordinates on a flat element. Where an occluder's triangle overlaps a piece of
//! an element, the occluder is in front on the side of the line where its depth is the smaller
//! (both lie in planes, so the two depths are equal on one line at most): that convex part of
//! the piece is cut away. What is left is the piece as the light sees it, in convex parts, so a
//! beam from an element never carries light that another element meets first, however small
//! that element is against the beam's rays.
//!
//! Elements whose triangles meet at edges or corners overlap in no area and cut nothing, so a
//! mesh that is a height field under the light (water) keeps its pieces as they were.

use glam::DVec2;

use crate::geometry::{counting_sort, triangulate, twice_area};
use crate::scene::{ObjectId, Scene};
use crate::trace::emission::EmissionGrid;

/// Below this area (in cells squared) an overlap or a part left is rounding, not geometry: the
/// overlap of two triangles that share an edge, or a sliver cut off along it.
const AREA: f64 = 1e-9;

/// Depths closer than this fraction of the grid's size are equal: two elements in one plane
/// (coincident faces) overlap with neither in front, and the one first in the scene's order is
/// taken as met first.
const TIE: f64 = 1e-7;

/// Depth along the light as an affine function of the grid coordinates: `a x + b y + c`.
#[derive(Clone, Copy, Debug)]
pub(super) struct Depth {
    a: f64,
    b: f64,
    c: f64,
}

impl Depth {
    /// The plane through three points of grid coordinates `q` and depths `t`; `None` where
    /// they are in a line on the grid's plane (an element seen edge-on).
    pub(super) fn through(q: &[DVec2; 3], t: [f64; 3]) -> Option<Self> {
        let (e1, e2) = (q[1] - q[0], q[2] - q[0]);
        let det = e1.perp_dot(e2);
        if !(det.abs() > 0.0) {
            return None;
        }
        let (d1, d2) = (t[1] - t[0], t[2] - t[0]);
        let a = (d1 * e2.y - d2 * e1.y) / det;
        let b = (e1.x * d2 - e2.x * d1) / det;
        let c = t[0] - a * q[0].x - b * q[0].y;
        let depth = Self { a, b, c };
        [a, b, c].iter().all(|v| v.is_finite()).then_some(depth)
    }

    fn at(&self, p: DVec2) -> f64 {
        self.a * p.x + self.b * p.y + self.c
    }
}

/// One occluding triangle on the grid's plane.
struct Occluder {
    t: [DVec2; 3],
    depth: Depth,
    lo: DVec2,
    hi: DVec2,
    /// Its object and element.
    id: (u32, u32),
}

/// Every occluder of a grid, binned on the grid's plane.
pub(super) struct Occluders {
    items: Vec<Occluder>,
    /// Bins of `side` cells, `dims.0` across.
    side: f64,
    dims: (usize, usize),
    starts: Vec<usize>,
    lists: Vec<u32>,
    /// Depths within this of each other are equal ([`TIE`] of the grid's size).
    tie: f64,
}

/// The grid coordinates and depth along the light of each corner of element `e` of object
/// `o`, into `q` and `t`.
pub(super) fn seen(
    grid: &EmissionGrid,
    object: &crate::scene::Object,
    e: usize,
    q: &mut Vec<DVec2>,
    t: &mut Vec<f64>,
) {
    let (origin, _, _) = grid.frame();
    let d = grid.parallel_direction().unwrap_or_default().as_dvec3();
    q.clear();
    t.clear();
    for &v in object.element_vertices(e) {
        let p = object.positions()[v as usize];
        q.push(grid.grid_coordinates(p).as_dvec2());
        t.push((p.as_dvec3() - origin.as_dvec3()).dot(d));
    }
}

impl Occluders {
    /// The occluders of a parallel `grid` over `scene`: every element but the sides of closed
    /// shells facing away from the light (`hidden`, as [`super::elements::hidden_sides_of`]).
    pub(super) fn new(scene: &Scene, grid: &EmissionGrid, hidden: &[Vec<Option<f32>>]) -> Self {
        let direction = grid.parallel_direction().unwrap_or_default();
        let (nu, nv) = grid.dims();
        let (_, u, v) = grid.frame();
        let size = (u.as_dvec3() * nu as f64)
            .length()
            .max((v.as_dvec3() * nv as f64).length());
        let frame = DVec2::new(nu as f64, nv as f64);
        let mut items = Vec::new();
        let (mut q, mut t) = (Vec::new(), Vec::new());
        for (i, o) in scene.objects().iter().enumerate() {
            let sides = hidden.get(i).map_or(&[][..], Vec::as_slice);
            for e in 0..o.elements().len() {
                if let Some(Some(side)) = sides.get(e)
                    && side * o.elements()[e].normal().dot(direction) > 0.0
                {
                    continue;
                }
                seen(grid, o, e, &mut q, &mut t);
                if !q.iter().all(|c| c.is_finite()) {
                    continue;
                }
                let triangles = if q.len() == 3 {
                    vec![[0, 1, 2]]
                } else {
                    triangulate(&q)
                };
                for [a, b, c] in triangles {
                    let tri = [q[a], q[b], q[c]];
                    let Some(depth) = Depth::through(&tri, [t[a], t[b], t[c]]) else {
                        continue;
                    };
                    let lo = tri[0].min(tri[1]).min(tri[2]).max(DVec2::ZERO);
                    let hi = tri[0].max(tri[1]).max(tri[2]).min(frame);
                    if lo.x > hi.x || lo.y > hi.y || 0.5 * twice_area(&tri).abs() < AREA {
                        continue;
                    }
                    let id = (i as u32, e as u32);
                    items.push(Occluder {
                        t: tri,
                        depth,
                        lo,
                        hi,
                        id,
                    });
                }
            }
        }
        // About one occluder a bin, bins no smaller than a cell.
        let side = (frame.x * frame.y / items.len().max(1) as f64)
            .sqrt()
            .max(1.0);
        let dims = (
            ((frame.x / side).ceil() as usize).max(1),
            ((frame.y / side).ceil() as usize).max(1),
        );
        let span = |lo: DVec2, hi: DVec2| {
            let cell = |x: f64, n: usize| ((x / side).floor().max(0.0) as usize).min(n - 1);
            (
                cell(lo.x, dims.0)..=cell(hi.x, dims.0),
                cell(lo.y, dims.1)..=cell(hi.y, dims.1),
            )
        };
        let (starts, lists) = counting_sort(dims.0 * dims.1, items.len(), |k| {
            let (xs, ys) = span(items[k].lo, items[k].hi);
            ys.flat_map(move |y| xs.clone().map(move |x| y * dims.0 + x))
        });
        Self {
            items,
            side,
            dims,
            starts,
            lists,
            tie: TIE * size,
        }
    }

    /// The occluders whose bins `lo..=hi` overlaps, in the scene's order, each once.
    fn near(&self, lo: DVec2, hi: DVec2, out: &mut Vec<u32>) {
        out.clear();
        let cell = |x: f64, n: usize| ((x / self.side).floor().max(0.0) as usize).min(n - 1);
        for y in cell(lo.y, self.dims.1)..=cell(hi.y, self.dims.1) {
            for x in cell(lo.x, self.dims.0)..=cell(hi.x, self.dims.0) {
                let b = y * self.dims.0 + x;
                out.extend_from_slice(&self.lists[self.starts[b]..self.starts[b + 1]]);
            }
        }
        out.sort_unstable();
        out.dedup();
    }

    /// The part of triangle `piece` of element `id` (at `depth`) that no occluder lies in
    /// front of, as triangles handed to `each` in order: `piece` itself where nothing does.
    pub(super) fn visible(
        &self,
        piece: &[DVec2; 3],
        depth: &Depth,
        id: (ObjectId, u32),
        each: &mut impl FnMut([DVec2; 3]),
    ) {
        let id = (id.0.0, id.1);
        let (lo, hi) = bounds(piece);
        let mut near = Vec::new();
        self.near(lo, hi, &mut near);
        let mut cuts: Vec<Vec<DVec2>> = Vec::new();
        let mut overlap = Vec::new();
        for &k in &near {
            let o = &self.items[k as usize];
            if o.id == id || o.hi.x < lo.x || o.lo.x > hi.x || o.hi.y < lo.y || o.lo.y > hi.y {
                continue;
            }
            let in_front = |p: DVec2| depth.at(p) - o.depth.at(p);
            overlap.clear();
            overlap.extend_from_slice(piece);
            for e in 0..3 {
                let (a, b) = (o.t[e], o.t[(e + 1) % 3]);
                let s = twice_area(&o.t).signum();
                clip(&mut overlap, |p| (b - a).perp_dot(p - a) * s);
            }
            if area(&overlap) < AREA {
                continue;
            }
            let (least, most) = overlap.iter().fold((f64::MAX, f64::MIN), |(l, m), &p| {
                let f = in_front(p);
                (l.min(f), m.max(f))
            });
            if most <= self.tie {
                // Behind it, or in its plane: there the first in the scene's order is met first.
                if least < -self.tie || o.id > id {
                    continue;
                }
            } else if least < 0.0 {
                clip(&mut overlap, in_front);
                if area(&overlap) < AREA {
                    continue;
                }
            }
            dedup_corners(&mut overlap);
            if overlap.len() >= 3 {
                cuts.push(overlap.clone());
            }
        }
        if cuts.is_empty() {
            each(*piece);
            return;
        }
        for part in subtract(piece, &cuts) {
            for k in 1..part.len() - 1 {
                let t = [part[0], part[k], part[k + 1]];
                if 0.5 * twice_area(&t).abs() >= AREA {
                    each(t);
                }
            }
        }
    }
}

/// The convex parts of `piece` outside every convex polygon of `cuts`.
fn subtract(piece: &[DVec2; 3], cuts: &[Vec<DVec2>]) -> Vec<Vec<DVec2>> {
    let mut parts = vec![piece.to_vec()];
    let mut next = Vec::new();
    for cut in cuts {
        let (clo, chi) = bounds(cut);
        let s = twice_area(cut).signum();
        for mut rest in parts.drain(..) {
            let (lo, hi) = bounds(&rest);
            if hi.x < clo.x || lo.x > chi.x || hi.y < clo.y || lo.y > chi.y {
                next.push(rest);
                continue;
            }
            // Outside each edge in turn: the part beyond it is kept, the rest goes on.
            for e in 0..cut.len() {
                let (a, b) = (cut[e], cut[(e + 1) % cut.len()]);
                let side = |p: DVec2| (b - a).perp_dot(p - a) * s;
                let mut outside = rest.clone();
                clip(&mut outside, |p| -side(p));
                if area(&outside) >= AREA {
                    next.push(outside);
                }
                clip(&mut rest, side);
                if area(&rest) < AREA {
                    break;
                }
            }
        }
        std::mem::swap(&mut parts, &mut next);
    }
    parts
}

/// Below this distance (in cells) two corners of a polygon are one: an edge between them has
/// no direction to clip by.
const CORNER: f64 = 1e-9;

/// `poly` without corners within [`CORNER`] of the one before them (the last against the
/// first too): a clip leaves a corner twice where a polygon's corner lies on the clipping line.
fn dedup_corners(poly: &mut Vec<DVec2>) {
    let mut kept: Vec<DVec2> = Vec::with_capacity(poly.len());
    for &p in poly.iter() {
        if kept.last().is_none_or(|&q| q.distance(p) > CORNER) {
            kept.push(p);
        }
    }
    while kept.len() > 1 && kept[0].distance(kept[kept.len() - 1]) <= CORNER {
        kept.pop();
    }
    *poly = kept;
}

/// `poly` clipped to where `f >= 0` (`f` affine), in place.
fn clip(poly: &mut Vec<DVec2>, f: impl Fn(DVec2) -> f64) {
    let n = poly.len();
    if n == 0 {
        return;
    }
    let mut out = Vec::with_capacity(n + 1);
    for j in 0..n {
        let (p, q) = (poly[j], poly[(j + 1) % n]);
        let (fp, fq) = (f(p), f(q));
        if fp >= 0.0 {
            out.push(p);
        }
        if (fp >= 0.0) != (fq >= 0.0) {
            out.push(p + (q - p) * (fp / (fp - fq)));
        }
    }
    *poly = out;
}

fn area(poly: &[DVec2]) -> f64 {
    if poly.len() < 3 {
        0.0
    } else {
        0.5 * twice_area(poly).abs()
    }
}

fn bounds(poly: &[DVec2]) -> (DVec2, DVec2) {
    poly.iter().fold(
        (DVec2::splat(f64::MAX), DVec2::splat(f64::MIN)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    )
}

#[cfg(test)]
mod tests {
    use glam::{DVec2, Vec3};

    use super::super::elements::{hidden_sides_of, pieces};
    use super::seen;
    use crate::scene::{DirectionalLight, Material, Object, ObjectId, Scene};
    use crate::trace::TraceOptions;
    use crate::trace::emission::light_grids;

    /// Where `p` is against triangle `t`: `Some(true)` inside by more than `margin`, `Some(false)`
    /// outside by more than it, `None` on its outline.
    fn inside(t: &[DVec2; 3], p: DVec2, margin: f64) -> Option<bool> {
        let s = (t[1] - t[0]).perp_dot(t[2] - t[0]).signum();
        let d = (0..3)
            .map(|k| {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                (b - a).perp_dot(p - a) * s / (b - a).length()
            })
            .fold(f64::MAX, f64::min);
        if d > margin {
            Some(true)
        } else if d < -margin {
            Some(false)
        } else {
            None
        }
    }

    /// A scrambled heap of triangles (some crossing each other, some on top of others), every
    /// one its own open glass sheet, and a floor.
    fn heap(seed: u64) -> Scene {
        let mut scene = Scene::new();
        let mut state = seed;
        let mut next = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            ((state >> 33) as f32) / (1u64 << 31) as f32
        };
        for _ in 0..24 {
            let c = Vec3::new(next() * 2.0 - 1.0, next() * 2.0 - 1.0, 1.0 + next());
            let r = 0.1 + 0.5 * next();
            let corner = |n: &mut dyn FnMut() -> f32| {
                c + Vec3::new(n() - 0.5, n() - 0.5, n() - 0.5) * 2.0 * r
            };
            let t = [corner(&mut next), corner(&mut next), corner(&mut next)];
            if let Ok(o) = Object::new(t, [[0u32, 1, 2]], Material::refractive(1.5).unwrap()) {
                scene.add_object(o);
            }
        }
        scene.add_object(
            crate::scene::surfaces::rectangle(
                glam::Vec2::splat(-3.0),
                glam::Vec2::splat(3.0),
                0.0,
                Material::receiver(),
            )
            .unwrap(),
        );
        scene.add_light(
            DirectionalLight::new(Vec3::new(0.3, -0.2, -1.0), Vec3::splat(1.0)).unwrap(),
        );
        scene
    }

    /// At points over the grid, the pieces the light sees are those of the element a ray from
    /// there meets first: exactly one piece holds the point if an element does, of that element.
    #[test]
    fn the_pieces_hold_each_point_once_for_the_element_met_first() {
        for seed in 1..6 {
            let scene = heap(seed);
            let grids = light_grids(&scene, &TraceOptions::default(), (400, "cells"), None)
                .unwrap()
                .unwrap();
            let grid = &grids[0].0;
            let hidden = hidden_sides_of(&scene);
            let pieces = pieces(&scene, grid, &hidden);
            // Every element's triangle on the grid's plane with its depths.
            let mut elements = Vec::new();
            let (mut q, mut t) = (Vec::new(), Vec::new());
            for (i, o) in scene.objects().iter().enumerate() {
                for e in 0..o.elements().len() {
                    seen(grid, o, e, &mut q, &mut t);
                    for [a, b, c] in crate::geometry::triangulate(&q) {
                        elements.push((
                            (ObjectId(i as u32), e as u32),
                            [q[a], q[b], q[c]],
                            [t[a], t[b], t[c]],
                        ));
                    }
                }
            }
            let (nu, nv) = grid.dims();
            let (mut checked, mut covered, mut overlaps) = (0, 0, 0);
            for j in 0..120 {
                for i in 0..120 {
                    let p = DVec2::new(
                        (i as f64 + 0.37) / 120.0 * nu as f64,
                        (j as f64 + 0.61) / 120.0 * nv as f64,
                    );
                    // The element met first, unless the point is on an outline or two depths tie.
                    let mut hits = Vec::new();
                    let mut unsure = false;
                    for (id, tri, depth) in &elements {
                        match inside(tri, p, 1e-6) {
                            None => unsure = true,
                            Some(false) => {}
                            Some(true) => {
                                let d = super::Depth::through(tri, *depth).unwrap().at(p);
                                hits.push((d, *id));
                            }
                        }
                    }
                    hits.sort_by(|a, b| a.0.total_cmp(&b.0));
                    if unsure || (hits.len() > 1 && hits[1].0 - hits[0].0 < 1e-5) {
                        continue;
                    }
                    let first = hits
                        .first()
                        .map(|h| h.1)
                        .filter(|id| scene.objects()[id.0.0 as usize].material().is_specular());
                    let mut holding = Vec::new();
                    for piece in &pieces {
                        match inside(&piece.t, p, 1e-6) {
                            None => unsure = true,
                            Some(true) => holding.push(piece.seed),
                            Some(false) => {}
                        }
                    }
                    if unsure {
                        continue;
                    }
                    checked += 1;
                    covered += usize::from(first.is_some());
                    // Points where elements overlap: a piece uncut would hold them twice.
                    overlaps += usize::from(hits.len() > 1 && first.is_some());
                    assert_eq!(
                        holding,
                        first.into_iter().collect::<Vec<_>>(),
                        "heap {seed}, point {p}: pieces {holding:?}, met first {first:?}"
                    );
                }
            }
            assert!(
                checked > 10_000 && covered > 1_000 && overlaps > 200,
                "{checked} points, {covered} under an element, {overlaps} under two or more"
            );
        }
    }
}
