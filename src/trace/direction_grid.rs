//! The first hits of a directional light's rays: every element seen along the light, listed in
//! the cells of a 2D grid laid over the light's emission grid.
//!
//! A directional light's rays are parallel and start on one plane, so a ray's whole path up to
//! its first hit is known from the point it starts at. Each element's polygon, projected along
//! the light onto the emission plane (padded against rounding), is listed in the cells it meets,
//! with the least depth along the light at which the element may be hit; a cell's list is
//! ordered by that depth. The element's edges seen along the light decide most rays without the
//! element test. A ray reads its own cell and tests the elements in depth order, up to the first
//! whose least depth lies beyond the nearest hit found: no walk, no per-ray setup.

use glam::Vec3;
use rayon::prelude::*;

use super::grid::Shape;
use super::intersect::{Hit, Kernel};
use super::packed::{Closest, magnitude, plane_t, test_element};
use super::query::{Query, Visit};
use crate::geometry::Edges;
use crate::scene::{EmissionGrid, Scene};

/// Cells per mean projected element box width, along each axis (3 costs the same per photon
/// and more to build).
const SPLIT: f64 = 2.0;
/// At most this many cells per element, and in all.
const CELLS_PER_ELEMENT: usize = 8;
const MAX_CELLS: usize = 1 << 24;
/// An element covering more cells than this goes to the list every ray reads (a floor under the
/// water), not into the cells.
const BIG_CELLS: u64 = 256;
/// At most this many cell entries per element: more, and the grid would not serve (elements long
/// across the light); tracing then uses its general structure for first hits too.
const ENTRIES_PER_ELEMENT: usize = 64;
/// At most this many elements in the list every ray reads.
const MAX_BIG: usize = 16;
/// Elements listed per parallel task of the build.
const BUILD_RUN: usize = 2048;

/// One listed element: the least depth along the light at which it may be hit, measured from
/// the emission plane (padded), and its index in [`DirectionGrid::ids`].
#[derive(Clone, Copy, Debug)]
struct Entry {
    depth: f32,
    index: u32,
}

/// What the build knows of an element a ray of the grid may reach.
struct Seen {
    id: (u32, u32),
    /// Its corners' grid coordinates (the first `count`; none for a polygon of more than four
    /// corners, of which the box alone is used).
    corners: [glam::DVec2; 4],
    count: usize,
    /// Its projected box in grid coordinates (`[a0, a1, b0, b1]`) and least depth (the ray
    /// parameter from the emission plane), both padded by `margin`.
    range: [f64; 4],
    depth: f32,
    /// In world units: the padding and the growth of its box (`growth`) seen from any side.
    margin: f64,
    growth: f64,
    /// The cosine between the light and its plane.
    cos: f64,
}

impl Seen {
    /// Element `id` of `objects`, whose vertices' grid coordinates and parameters are
    /// `coordinates`, padded by `pad`, for a light along `d`, grid steps `steps` and cell counts `dims`; `None` if
    /// no ray of the grid can reach it (or it is not finite).
    fn new(
        objects: &[crate::scene::Object],
        coordinates: &[Vec<glam::DVec3>],
        (o, e): (u32, u32),
        (pad, d): (f64, glam::DVec3),
        steps: [f64; 2],
        dims: [usize; 2],
    ) -> Option<Self> {
        let object = &objects[o as usize];
        let vertices = object.element_vertices(e as usize);
        let element = &object.elements()[e as usize];
        let (n, offset) = (element.normal().as_dvec3(), f64::from(element.offset()));
        let (mut lo, mut hi) = (glam::DVec3::INFINITY, glam::DVec3::NEG_INFINITY);
        let mut corners = [glam::DVec2::ZERO; 4];
        let mut deviation = 0f64;
        for (k, &vertex) in vertices.iter().enumerate() {
            let p = object.positions()[vertex as usize].as_dvec3();
            deviation = deviation.max((n.dot(p) + offset).abs());
            let c = coordinates[o as usize][vertex as usize];
            lo = lo.min(c);
            hi = hi.max(c);
            if k < 4 {
                corners[k] = c.truncate();
            }
        }
        // The growth of the element's box (`element_bounds`), rounded as it is.
        let growth = f64::from((4.0 * deviation) as f32);
        // A box corner is within `growth` of the corners' box along each axis.
        let margin = pad + 3f64.sqrt() * growth;
        let range = [
            lo.x - margin / steps[0],
            hi.x + margin / steps[0],
            lo.y - margin / steps[1],
            hi.y + margin / steps[1],
        ];
        let inside = range[1] >= 0.0
            && range[0] <= dims[0] as f64
            && range[3] >= 0.0
            && range[2] <= dims[1] as f64;
        // The watertight test decides from the corners seen along the ray but takes the plane's
        // `t`: where a corner lies off the plane by `deviation`, the plane point over it is
        // `deviation / cos` from it along the light. Twice that, below the corners' least depth.
        let cos = n.dot(d).abs();
        let along = 2.0 * deviation / cos;
        let depth = ((lo.z - margin - along) as f32).next_down();
        // An element edge-on to the light (or too far off its plane for a finite bound) is
        // read first in its cells and never ends a list early.
        let depth = if depth.is_finite() { depth } else { f32::MIN };
        (inside && range.iter().all(|x| x.is_finite())).then_some(Self {
            id: (o, e),
            corners,
            count: if vertices.len() <= 4 {
                vertices.len()
            } else {
                0
            },
            range,
            depth,
            margin,
            growth,
            cos: n.dot(d).abs(),
        })
    }
}

/// The first-hit grid of one [`EmissionGrid`]'s rays (see the module docs).
#[derive(Clone, Debug)]
pub(crate) struct DirectionGrid {
    /// The cell size in emission-grid coordinates and its reciprocal, and the cell counts.
    inv: [f32; 2],
    dims: [u32; 2],
    /// Cell `c` (index `j * dims[0] + i`) lists `entries[starts[c]..starts[c + 1]]`, by depth.
    starts: Vec<u32>,
    entries: Vec<Entry>,
    /// The elements every ray reads, by depth.
    big: Vec<Entry>,
    /// The (object, element) of every element listed, its plane (normal and offset) and its
    /// edges as seen along the light.
    ids: Vec<(u32, u32)>,
    planes: Vec<(Vec3, f32)>,
    edges: Vec<Edges>,
}

impl DirectionGrid {
    /// The grid for the rays of `grid` through `scene`, or `None` where it would not serve
    /// (elements long across the light, too many elements every ray must read, nothing to list,
    /// or anything not finite).
    pub(crate) fn build(scene: &Scene, grid: &EmissionGrid) -> Option<Self> {
        let (nu, nv) = grid.dims();
        let d = grid.parallel_direction()?.as_dvec3();
        let (origin, u_step, v_step) = grid.frame();
        let (origin, u, v) = (origin.as_dvec3(), u_step.as_dvec3(), v_step.as_dvec3());
        let steps = [u.length(), v.length()];
        // The grid coordinates `(a, b)` of the ray through `p`, and its parameter `t` there:
        // `p = origin + a u + b v + t d`, solved exactly (Cramer's rule in `f64`), so the steps
        // need not be exactly across the light.
        let det = u.dot(v.cross(d));
        let solve = [v.cross(d) / det, d.cross(u) / det, u.cross(v) / det];
        let objects = scene.objects();
        let corners_of_grid = [
            (0.0, 0.0),
            (nu as f32, 0.0),
            (0.0, nv as f32),
            (nu as f32, nv as f32),
        ];
        let bounds = scene.bounds();
        let far = corners_of_grid
            .iter()
            .map(|&(a, b)| grid.point(a, b).abs().max_element())
            .fold(0f32, f32::max);
        // Every magnitude a first hit involves: the ray's origin on the emission plane, the
        // elements' coordinates, and the ray parameter (at most the distance across both).
        let reach = f64::from(magnitude(&bounds) + far + bounds.size().length() + 2.0 * far);
        // The padding of each projected box and least depth, in world units: far above the
        // rounding of a ray's origin (a few ulps of `reach`), of a hit point's distance from its
        // element's box (`ray_pad`, 32 ulps of the magnitudes, and the rounding along the ray)
        // and of the depth
        // and grid coordinates computed here.
        let pad = 128.0 * f64::from(f32::EPSILON) * reach;
        let usable = pad.is_finite()
            && steps[0] > 0.0
            && steps[1] > 0.0
            && det.abs() > 0.0
            && solve.iter().all(|s| s.is_finite());
        if !usable {
            return None;
        }
        // Every vertex's grid coordinates and parameter.
        let coordinates: Vec<Vec<glam::DVec3>> = objects
            .par_iter()
            .map(|object| {
                object
                    .positions()
                    .par_iter()
                    .map(|p| {
                        let q = p.as_dvec3() - origin;
                        glam::DVec3::new(q.dot(solve[0]), q.dot(solve[1]), q.dot(solve[2]))
                    })
                    .collect()
            })
            .collect();
        let ids: Vec<(u32, u32)> = objects
            .iter()
            .enumerate()
            .flat_map(|(o, object)| (0..object.elements().len() as u32).map(move |e| (o as u32, e)))
            .collect();
        // The elements a ray of the grid may reach, in scene order.
        let seen: Vec<Seen> = ids
            .par_iter()
            .filter_map(|&id| Seen::new(objects, &coordinates, id, (pad, d), steps, [nu, nv]))
            .collect();
        if seen.is_empty() {
            return None;
        }
        let growth = seen.iter().map(|s| s.growth).fold(0f64, f64::max);
        // Cells about half the mean projected box, clipped to the emission grid.
        let mut mean = [0f64; 2];
        for e in &seen {
            mean[0] += e.range[1].min(nu as f64) - e.range[0].max(0.0);
            mean[1] += e.range[3].min(nv as f64) - e.range[2].max(0.0);
        }
        let cap = (CELLS_PER_ELEMENT * seen.len()).min(MAX_CELLS) as f64;
        let mut dims = [0f64; 2];
        for (k, n) in [nu, nv].into_iter().enumerate() {
            let w = (mean[k] / seen.len() as f64 / SPLIT).max(1e-9);
            dims[k] = (n as f64 / w).round().clamp(1.0, cap);
        }
        if dims[0] * dims[1] > cap {
            let f = (cap / (dims[0] * dims[1])).sqrt();
            dims = dims.map(|x| (x * f).floor().max(1.0));
        }
        let dims = dims.map(|x| x as u32);
        let inv = [dims[0] as f32 / nu as f32, dims[1] as f32 / nv as f32];
        let mut this = Self {
            inv,
            dims,
            starts: Vec::new(),
            entries: Vec::new(),
            big: Vec::new(),
            planes: Vec::new(),
            edges: Vec::new(),
            ids: Vec::new(),
        };
        let scale = magnitude(&bounds) + growth as f32;
        // Elements by least depth (then scene order), so that every cell's list comes out in
        // depth order.
        let mut keys: Vec<u64> = seen
            .iter()
            .enumerate()
            .map(|(k, e)| {
                // The depth's bits, ordered as `f32::total_cmp` orders the depths.
                let b = e.depth.to_bits();
                let ordered = if b >> 31 == 1 { !b } else { b | 0x8000_0000 };
                (u64::from(ordered) << 32) | k as u64
            })
            .collect();
        keys.sort_unstable();
        let order: Vec<u32> = keys.iter().map(|&k| k as u32).collect();
        // Of the cells under each element's box, those its projected polygon meets, grown by its
        // margin and the rounding of `cell_of`; in parallel over runs of elements, joined in
        // order. An element under too many cells goes to the list every ray reads.
        let slop = 8.0 * f64::from(f32::EPSILON) * (nu.max(nv) as f64 + 1.0);
        let cell_w = [1.0 / f64::from(inv[0]), 1.0 / f64::from(inv[1])];
        let step = steps[0].min(steps[1]);
        let runs: Vec<(Vec<u32>, Vec<u32>)> = order
            .par_chunks(BUILD_RUN)
            .map(|chunk| {
                let mut cells = Vec::new();
                // Each element's end in `cells`, `u32::MAX` for a big one.
                let mut ends = Vec::with_capacity(chunk.len());
                for &k in chunk {
                    let e = &seen[k as usize];
                    // Rounded outwards into `f32`, then through the rays' own cell function.
                    let r = [
                        this.cell_of((e.range[0] as f32).next_down(), 0),
                        this.cell_of((e.range[1] as f32).next_up(), 0),
                        this.cell_of((e.range[2] as f32).next_down(), 1),
                        this.cell_of((e.range[3] as f32).next_up(), 1),
                    ];
                    if u64::from(r[1] - r[0] + 1) * u64::from(r[3] - r[2] + 1) > BIG_CELLS {
                        ends.push(u32::MAX);
                        continue;
                    }
                    let shape = Shape::polygon(&e.corners[..e.count], e.margin / step + slop);
                    for j in r[2]..=r[3] {
                        let (y0, y1) = (f64::from(j) * cell_w[1], f64::from(j + 1) * cell_w[1]);
                        // The row's cells that meet the shape's extent in it (grown by the
                        // slop, and a hair more against the rounding of the division).
                        if let Some((x0, x1)) = shape.row_span(y0, y1) {
                            // Clamped first, so that `as` (truncation) floors.
                            let last_cell = f64::from(dims[0] - 1);
                            let first = (x0 / cell_w[0] - 1e-9).clamp(0.0, last_cell) as u32;
                            let last = (x1 / cell_w[0] + 1e-9).clamp(0.0, last_cell) as u32;
                            if x0 <= x1 {
                                for i in first.max(r[0])..=last.min(r[1]) {
                                    cells.push(j * dims[0] + i);
                                }
                            }
                        }
                    }
                    ends.push(cells.len() as u32);
                }
                (cells, ends)
            })
            .collect();
        let cells = dims[0] as usize * dims[1] as usize;
        let mut counts = vec![0u32; cells + 1];
        let mut listed = 0usize;
        let mut slot = 0u32;
        for (run_cells, ends) in &runs {
            let mut start = 0usize;
            for &end in ends {
                if end == u32::MAX {
                    this.big.push(Entry {
                        depth: seen[order[slot as usize] as usize].depth,
                        index: slot,
                    });
                } else {
                    for &c in &run_cells[start..end as usize] {
                        counts[c as usize + 1] += 1;
                    }
                    listed += end as usize - start;
                    start = end as usize;
                }
                slot += 1;
            }
        }
        if this.big.len() > MAX_BIG || listed > ENTRIES_PER_ELEMENT * seen.len() {
            return None;
        }
        for c in 0..cells {
            counts[c + 1] += counts[c];
        }
        let mut fill = counts.clone();
        let mut entries = vec![
            Entry {
                depth: 0.0,
                index: 0
            };
            listed
        ];
        let mut slot = 0u32;
        for (run_cells, ends) in &runs {
            let mut start = 0usize;
            for &end in ends {
                if end != u32::MAX {
                    let depth = seen[order[slot as usize] as usize].depth;
                    for &c in &run_cells[start..end as usize] {
                        let at = &mut fill[c as usize];
                        entries[*at as usize] = Entry { depth, index: slot };
                        *at += 1;
                    }
                    start = end as usize;
                }
                slot += 1;
            }
        }
        this.starts = counts;
        this.entries = entries;
        this.ids = order.iter().map(|&k| seen[k as usize].id).collect();
        // How far from the exact answer a ray's decision can be: its origin lies within a few
        // ulps of `magnitude` of the exact point at its grid coordinates; the watertight test's
        // projected corners are rounded by a few ulps of the magnitudes; the paper's hit point
        // by a few ulps of them over the cosine between the ray and the plane. 64 ulps of the
        // magnitude, over that cosine too, bounds them all with a wide margin; a plane point of
        // an element whose corners lie off its plane is within twice its box's growth of them.
        let ulps = 64.0 * f64::from(f32::EPSILON) * f64::from(scale.max(far));
        (this.edges, this.planes) = order
            .par_iter()
            .map(|&k| {
                let e = &seen[k as usize];
                let (o, element) = e.id;
                let object = &objects[o as usize];
                let corners = e
                    .corners
                    .map(|c| glam::DVec2::new(c.x * steps[0], c.y * steps[1]));
                let margin = ulps * (1.0 + 1.0 / e.cos) + 2.0 * 3f64.sqrt() * e.growth;
                let plane = &object.elements()[element as usize];
                (
                    Edges::new(&corners[..e.count], steps, margin),
                    (plane.normal(), plane.offset()),
                )
            })
            .unzip();
        Some(this)
    }

    /// The cell column (`k = 0`) or row (`k = 1`) of emission-grid coordinate `x`, clamped to
    /// the grid: monotone in `x`, so the build and the rays agree on which cells an interval
    /// meets.
    #[inline(always)]
    fn cell_of(&self, x: f32, k: usize) -> u32 {
        // `as` saturates: a negative or NaN coordinate gives 0.
        ((x * self.inv[k]) as u32).min(self.dims[k] - 1)
    }

    /// The nearest hit of `query`, whose ray is a ray of the emission grid this was built for
    /// starting at its emission-grid coordinates `ab` ([`EmissionGrid::point`]): the same hit as
    /// [`BruteForce`](super::BruteForce)'s, ties included.
    #[inline]
    pub(crate) fn closest(&self, query: &Query<'_>, ab: (f32, f32)) -> Option<Hit> {
        query.dispatch(FirstHit { grid: self, ab })
    }

    /// Offers `best` the hits of the elements of `list` (by depth), up to the first whose least
    /// depth lies beyond the nearest hit: its hits, and all later ones', would be farther.
    #[inline(always)]
    fn offer_list<K: Kernel>(
        &self,
        query: &Query<'_>,
        (a, b): (f32, f32),
        list: &[Entry],
        best: &mut Closest<'_>,
    ) {
        for entry in list {
            if entry.depth > best.t {
                break;
            }
            let i = entry.index as usize;
            let (outside, inside) = self.edges[i].decide(a, b);
            if outside {
                // Surely missed.
                continue;
            }
            let (o, e) = self.ids[i];
            if inside {
                // Surely inside every edge: the test's answer is its plane's `t` (computed as
                // the tests compute it), if in range.
                let (n, offset) = self.planes[i];
                let t = plane_t(n, offset, query.ray);
                if t > query.ray.t_min && t < best.t_max() {
                    best.offer(t, (o, e));
                }
                continue;
            }
            if let Some(t) = self.test::<K>(query, i, best.t_max()) {
                best.offer(t, (o, e));
            }
        }
    }

    /// The element test of listed element `i` (a ray the edges do not decide, rare: out of the
    /// loop, which keeps its registers).
    #[cold]
    #[inline(never)]
    fn test<K: Kernel>(&self, query: &Query<'_>, i: usize, t_max: f32) -> Option<f32> {
        let (o, e) = self.ids[i];
        let object = &query.scene.objects()[o as usize];
        let ray = super::intersect::Ray {
            t_max,
            ..*query.ray
        };
        test_element::<K>(&ray, &query.space, object, e as usize)
    }

    /// The number of cells, cell entries and elements every ray reads (for tests and docs).
    #[allow(dead_code)]
    pub(crate) fn size(&self) -> (usize, usize, usize) {
        (self.starts.len() - 1, self.entries.len(), self.big.len())
    }
}

/// [`DirectionGrid::closest`]'s work.
struct FirstHit<'g> {
    grid: &'g DirectionGrid,
    ab: (f32, f32),
}

impl Visit for FirstHit<'_> {
    type Output = Option<Hit>;

    /// The ray's own cell's list, then the list every ray reads.
    #[inline(never)]
    fn visit<K: Kernel>(self, query: &Query<'_>) -> Option<Hit> {
        let grid = self.grid;
        let (a, b) = self.ab;
        let mut best = query.closest();
        let c = (grid.cell_of(b, 1) * grid.dims[0] + grid.cell_of(a, 0)) as usize;
        let (first, end) = (grid.starts[c] as usize, grid.starts[c + 1] as usize);
        for list in [&grid.entries[first..end], &grid.big[..]] {
            grid.offer_list::<K>(query, self.ab, list, &mut best);
        }
        best.hit(query.ray)
    }
}
