//! What a light sees of each element: the part of its polygon on the grid's plane that no
//! other element lies in front of. Beams from the elements start from these parts
//! ([`Occluders::visible`]); beams from cells ask where their corner rays, all meeting one
//! element, pass another between them ([`Occluders::passed`]).
//!
//! Every element but a closed shell's sides facing away from a parallel light (which its other
//! sides hide) is an occluder: a triangle on the grid's plane with its depth along the light
//! ([`EmissionGrid::farness`]), an affine function of the grid coordinates on a flat element
//! for a parallel light and for a point light alike. Where an occluder's triangle overlaps a piece of
//! an element, the occluder is in front on the side of the line where its depth is the smaller
//! (both lie in planes, so the two depths are equal on one line at most): that convex part of
//! the piece is cut away. What is left is the piece as the light sees it, in convex parts, so a
//! beam from an element never carries light that another element meets first, however small
//! that element is against the beam's rays.
//!
//! Elements whose triangles meet at edges or corners overlap in no area and cut nothing, so a
//! mesh that is a height field under the light (water) keeps its pieces as they were.

use glam::{DVec2, DVec3};

use crate::geometry::{Axes, clip_half_space, counting_sort, extent, triangulate, twice_area};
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

    /// The depth at grid coordinates `p`.
    pub(super) fn at(&self, p: DVec2) -> f64 {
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
    /// Its object's material is specular (a surface light passes or turns at).
    specular: bool,
}

/// Every occluder of a grid, binned on the grid's plane.
pub(super) struct Occluders {
    /// In the order of the objects and their elements.
    items: Vec<Occluder>,
    /// Bins of `side` cells, `dims.0` across.
    side: f64,
    dims: (usize, usize),
    starts: Vec<usize>,
    lists: Vec<u32>,
    /// Depths within this of each other are equal ([`TIE`] of the grid's size, or of the
    /// largest depth of a radial grid's).
    tie: f64,
}

/// The grid coordinates and depth along the light ([`EmissionGrid::farness`]) of each corner
/// of element `e` of object `o`, into `q` and `t`. An element reaching behind a radial grid's
/// light (a pane under a lamp, seen on the cube's side faces) is first clipped to the grid's
/// directions ([`EmissionGrid::frustum`]), so the part the grid sees keeps its light.
pub(super) fn seen(
    grid: &EmissionGrid,
    object: &crate::scene::Object,
    e: usize,
    q: &mut Vec<DVec2>,
    t: &mut Vec<f64>,
) {
    q.clear();
    t.clear();
    let corners = object
        .element_vertices(e)
        .iter()
        .map(|&v| object.positions()[v as usize]);
    if let Some((centre, planes, axis)) = grid.frustum()
        && corners
            .clone()
            .any(|p| !((p.as_dvec3() - centre).dot(axis) > 0.0))
    {
        let mut polygon: Vec<DVec3> = corners.map(|p| p.as_dvec3()).collect();
        let mut spare = Vec::with_capacity(polygon.len() + 4);
        for n in planes {
            clip_half_space(&polygon, |p| (p - centre).dot(n), &mut spare);
            std::mem::swap(&mut polygon, &mut spare);
        }
        for p in polygon {
            let p = p.as_vec3();
            q.push(grid.grid_coordinates(p).as_dvec2());
            t.push(grid.farness(p).unwrap_or(f64::NAN));
        }
        return;
    }
    for p in corners {
        q.push(grid.grid_coordinates(p).as_dvec2());
        t.push(grid.farness(p).unwrap_or(f64::NAN));
    }
}

impl Occluders {
    /// The occluders of `grid` over `scene`: every element in front of the light but, for a
    /// parallel grid, the sides of closed shells facing away from it (`hidden`, as
    /// [`super::shells::hidden_sides_of`]; a point light may be inside a shell).
    pub(super) fn new(scene: &Scene, grid: &EmissionGrid, hidden: &[Vec<Option<f32>>]) -> Self {
        let parallel = grid.parallel_direction();
        let direction = parallel.unwrap_or_default();
        let (nu, nv) = grid.dims();
        let (_, u, v) = grid.frame();
        let size = (u.as_dvec3() * nu as f64)
            .length()
            .max((v.as_dvec3() * nv as f64).length());
        let frame = DVec2::new(nu as f64, nv as f64);
        let mut items = Vec::new();
        let (mut q, mut t) = (Vec::new(), Vec::new());
        // The largest depth's size, which sets the tie of a radial grid's depths.
        let mut far = 0.0f64;
        for (i, o) in scene.objects().iter().enumerate() {
            let sides = hidden.get(i).map_or(&[][..], Vec::as_slice);
            for e in 0..o.elements().len() {
                if parallel.is_some()
                    && let Some(Some(side)) = sides.get(e)
                    && side * o.elements()[e].normal().dot(direction) > 0.0
                {
                    continue;
                }
                seen(grid, o, e, &mut q, &mut t);
                if !(q.iter().all(|c| c.is_finite()) && t.iter().all(|d| d.is_finite())) {
                    continue;
                }
                far = t.iter().fold(far, |m, d| m.max(d.abs()));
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
                        specular: o.material().is_specular(),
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
            tie: TIE * if parallel.is_some() { size } else { far },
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

    /// Calls `each(occluder, overlap, scratch)` for every occluder whose triangle overlaps the
    /// convex polygon `poly` in some area, in the scene's order, with `overlap` their common
    /// part (`scratch` is spare room for clipping it further); occluders `skip` rejects are
    /// not clipped.
    fn overlapping(
        &self,
        poly: &[DVec2],
        skip: impl Fn(&Occluder) -> bool,
        mut each: impl FnMut(&Occluder, &mut Vec<DVec2>, &mut Vec<DVec2>),
    ) {
        let (lo, hi) = extent(poly);
        let axes = Axes::new(poly);
        let mut near = Vec::new();
        self.near(lo, hi, &mut near);
        let (mut overlap, mut scratch) = (Vec::new(), Vec::new());
        for &k in &near {
            let o = &self.items[k as usize];
            let boxed_apart = o.hi.x < lo.x || o.lo.x > hi.x || o.hi.y < lo.y || o.lo.y > hi.y;
            // Touching (two triangles sharing an edge, side by side) is apart.
            if boxed_apart || skip(o) || axes.separate(poly, &o.t, 0.0) {
                continue;
            }
            overlap.clear();
            overlap.extend_from_slice(poly);
            let s = twice_area(&o.t).signum();
            for e in 0..3 {
                let (a, b) = (o.t[e], o.t[(e + 1) % 3]);
                clip(&mut overlap, &mut scratch, |p| (b - a).perp_dot(p - a) * s);
            }
            if area(&overlap) >= AREA {
                each(o, &mut overlap, &mut scratch);
            }
        }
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
        let mut cuts: Vec<Vec<DVec2>> = Vec::new();
        let in_front = |o: &Occluder, p: DVec2| depth.at(p) - o.depth.at(p);
        // The overlap lies in the hull of both triangles: in front nowhere on their corners,
        // nowhere on it (ties aside, which the scene's order settles).
        let behind = |o: &Occluder| {
            let most = piece
                .iter()
                .chain(&o.t)
                .fold(f64::MIN, |m, &p| m.max(in_front(o, p)));
            o.id == id || (most <= self.tie && o.id > id) || most < -self.tie
        };
        self.overlapping(piece, behind, |o, overlap, scratch| {
            let (least, most) = overlap.iter().fold((f64::MAX, f64::MIN), |(l, m), &p| {
                let f = in_front(o, p);
                (l.min(f), m.max(f))
            });
            if most <= self.tie {
                // Behind it, or in its plane: there the first in the scene's order is met first.
                if least < -self.tie || o.id > id {
                    return;
                }
            } else if least < 0.0 {
                clip(overlap, scratch, |p| in_front(o, p));
                if area(overlap) < AREA {
                    return;
                }
            }
            dedup_corners(overlap);
            if overlap.len() >= 3 {
                cuts.push(overlap.clone());
            }
        });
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

    /// The depth of element `id` over the grid's plane, if it is an occluder.
    fn depth_of(&self, id: (u32, u32)) -> Option<Depth> {
        let k = self.items.partition_point(|o| o.id < id);
        self.items.get(k).filter(|o| o.id == id).map(|o| o.depth)
    }

    /// Each specular element that lies, inside the convex polygon `poly`, in front of element
    /// `first` (of anything where `None`: the rays met no specular element first) and is not
    /// `first`, with a point of the grid's plane inside it there, into `out`, in the scene's
    /// order: where the rays around `poly`, all meeting `first` first, pass an element between
    /// them.
    pub(super) fn passed(
        &self,
        poly: &[DVec2],
        first: Option<(ObjectId, u32)>,
        out: &mut Vec<(DVec2, (ObjectId, u32))>,
    ) {
        out.clear();
        let first = first.map(|(o, e)| (o.0, e));
        let behind = first.and_then(|id| self.depth_of(id));
        let not_between = |o: &Occluder| !o.specular || Some(o.id) == first;
        self.overlapping(poly, not_between, |o, overlap, scratch| {
            if let Some(depth) = behind {
                let in_front = |p: DVec2| depth.at(p) - o.depth.at(p);
                if overlap.iter().all(|&p| in_front(p) <= self.tie) {
                    return;
                }
                clip(overlap, scratch, in_front);
                if area(overlap) < AREA {
                    return;
                }
            }
            let point = overlap.iter().copied().sum::<DVec2>() / overlap.len() as f64;
            out.push((point, (ObjectId(o.id.0), o.id.1)));
        });
    }
}

/// The convex parts of `piece` outside every convex polygon of `cuts`.
fn subtract(piece: &[DVec2; 3], cuts: &[Vec<DVec2>]) -> Vec<Vec<DVec2>> {
    let mut parts = vec![piece.to_vec()];
    let (mut next, mut scratch) = (Vec::new(), Vec::new());
    for cut in cuts {
        let (clo, chi) = extent(cut);
        let s = twice_area(cut).signum();
        for mut rest in parts.drain(..) {
            let (lo, hi) = extent(&rest);
            if hi.x < clo.x || lo.x > chi.x || hi.y < clo.y || lo.y > chi.y {
                next.push(rest);
                continue;
            }
            // Outside each edge in turn: the part beyond it is kept, the rest goes on.
            for e in 0..cut.len() {
                let (a, b) = (cut[e], cut[(e + 1) % cut.len()]);
                let side = |p: DVec2| (b - a).perp_dot(p - a) * s;
                let mut outside = rest.clone();
                clip(&mut outside, &mut scratch, |p| -side(p));
                if area(&outside) >= AREA {
                    next.push(outside);
                }
                clip(&mut rest, &mut scratch, side);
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

/// `poly` clipped to where `f >= 0` (`f` affine), in place (`scratch` is spare room).
fn clip(poly: &mut Vec<DVec2>, scratch: &mut Vec<DVec2>, f: impl Fn(DVec2) -> f64) {
    if poly.is_empty() {
        return;
    }
    clip_half_space(poly, f, scratch);
    std::mem::swap(poly, scratch);
}

fn area(poly: &[DVec2]) -> f64 {
    if poly.len() < 3 {
        0.0
    } else {
        0.5 * twice_area(poly).abs()
    }
}
