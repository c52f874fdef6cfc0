//! Building a [`DirectionGrid`]: the emission grid's frame in `f64`, the elements a ray of the
//! grid may reach ([`Seen`]), the cells each one's projection meets, and the cells' lists in
//! depth order, with each listed element's plane and edges.

use glam::{DVec2, DVec3, Vec3};
use rayon::prelude::*;

use super::{DirectionGrid, Entry};
use crate::geometry::Edges;
use crate::scene::{Aabb, Object, Scene};
use crate::trace::emission::EmissionGrid;
use crate::trace::grid::{BUILD_RUN, Shape, cell_counts};
use crate::trace::packed::magnitude;

/// Cells per mean projected element box width, along each axis (3 costs the same per photon
/// and more to build).
const SPLIT: f64 = 2.0;
/// An element covering more cells than this goes to the list every ray reads (a floor under the
/// water), not into the cells.
const BIG_CELLS: u64 = 256;
/// At most this many cell entries per element: more, and the grid would not serve (elements long
/// across the light); tracing then uses its general structure for first hits too.
const ENTRIES_PER_ELEMENT: usize = 64;
/// At most this many elements in the list every ray reads.
const MAX_BIG: usize = 16;

/// The emission grid as the build sees it: the light's direction, the grid's frame and the
/// solve from world points to grid coordinates, in `f64`, and the padding against rounding that
/// every projected box and depth gets.
struct Frame {
    /// The light's direction.
    d: DVec3,
    /// The emission grid's origin.
    origin: DVec3,
    /// The lengths of the grid's steps along `a` and `b`.
    steps: [f64; 2],
    /// The rows that solve `p - origin = a u + b v + t d` for `(a, b, t)` (Cramer's rule).
    solve: [DVec3; 3],
    /// The emission grid's cell counts along `a` and `b`.
    dims: [usize; 2],
    /// The largest coordinate magnitude of the emission grid's corners.
    far: f32,
    /// The padding of each projected box and least depth, in world units.
    pad: f64,
    /// The scene's bounds.
    bounds: Aabb,
}

impl Frame {
    /// The frame of `grid`'s rays through `scene`, or `None` for a light that is not parallel,
    /// a degenerate grid or anything not finite.
    fn new(scene: &Scene, grid: &EmissionGrid) -> Option<Self> {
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
        // and of the depth and grid coordinates computed here.
        let pad = 128.0 * f64::from(f32::EPSILON) * reach;
        let usable = pad.is_finite()
            && steps[0] > 0.0
            && steps[1] > 0.0
            && det.abs() > 0.0
            && solve.iter().all(|s| s.is_finite());
        usable.then_some(Self {
            d,
            origin,
            steps,
            solve,
            dims: [nu, nv],
            far,
            pad,
            bounds,
        })
    }

    /// Every vertex's grid coordinates and parameter, object by object.
    fn coordinates(&self, objects: &[Object]) -> Vec<Vec<DVec3>> {
        let solve = self.solve;
        objects
            .par_iter()
            .map(|object| {
                object
                    .positions()
                    .par_iter()
                    .map(|p| {
                        let q = p.as_dvec3() - self.origin;
                        DVec3::new(q.dot(solve[0]), q.dot(solve[1]), q.dot(solve[2]))
                    })
                    .collect()
            })
            .collect()
    }

    /// The elements of `objects` a ray of the grid may reach, in scene order.
    fn seen(&self, objects: &[Object]) -> Vec<Seen> {
        let coordinates = self.coordinates(objects);
        let ids: Vec<(u32, u32)> = objects
            .iter()
            .enumerate()
            .flat_map(|(o, object)| (0..object.elements().len() as u32).map(move |e| (o as u32, e)))
            .collect();
        ids.par_iter()
            .filter_map(|&id| {
                Seen::new(
                    objects,
                    &coordinates,
                    id,
                    (self.pad, self.d),
                    self.steps,
                    self.dims,
                )
            })
            .collect()
    }
}

/// What the build knows of an element a ray of the grid may reach.
struct Seen {
    id: (u32, u32),
    /// Its corners' grid coordinates (the first `count`; none for a polygon of more than four
    /// corners, of which the box alone is used).
    corners: [DVec2; 4],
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
        objects: &[Object],
        coordinates: &[Vec<DVec3>],
        (o, e): (u32, u32),
        (pad, d): (f64, DVec3),
        steps: [f64; 2],
        dims: [usize; 2],
    ) -> Option<Self> {
        let object = &objects[o as usize];
        let vertices = object.element_vertices(e as usize);
        let element = &object.elements()[e as usize];
        let (n, offset) = (element.normal().as_dvec3(), f64::from(element.offset()));
        let (mut lo, mut hi) = (DVec3::INFINITY, DVec3::NEG_INFINITY);
        let mut corners = [DVec2::ZERO; 4];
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

/// The cell counts of the first-hit grid: cells about half the mean projected box of the
/// elements `seen` (clipped to the emission grid of `dims` cells), within [`cell_counts`]' caps.
fn cell_dims(seen: &[Seen], dims: [usize; 2]) -> [u32; 2] {
    let [nu, nv] = dims;
    let mut mean = [0f64; 2];
    for e in seen {
        mean[0] += e.range[1].min(nu as f64) - e.range[0].max(0.0);
        mean[1] += e.range[3].min(nv as f64) - e.range[2].max(0.0);
    }
    let width = mean.map(|m| (m / seen.len() as f64 / SPLIT).max(1e-9));
    cell_counts(seen.len(), [nu as f64, nv as f64], width)
}

/// The indices of `seen` by least depth, then scene order: listed in this order, every cell's
/// list comes out in depth order.
fn depth_order(seen: &[Seen]) -> Vec<u32> {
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
    keys.iter().map(|&k| k as u32).collect()
}

impl DirectionGrid {
    /// The grid for the rays of `grid` through `scene`, or `None` where it would not serve
    /// (elements long across the light, too many elements every ray must read, nothing to list,
    /// or anything not finite).
    pub(crate) fn build(scene: &Scene, grid: &EmissionGrid) -> Option<Self> {
        let frame = Frame::new(scene, grid)?;
        let objects = scene.objects();
        let seen = frame.seen(objects);
        if seen.is_empty() {
            return None;
        }
        let dims = cell_dims(&seen, frame.dims);
        let [nu, nv] = frame.dims;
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
        let order = depth_order(&seen);
        let runs = this.list_cells(&frame, &seen, &order);
        let (counts, listed) = this.count_entries(&seen, &order, &runs);
        if this.big.len() > MAX_BIG || listed > ENTRIES_PER_ELEMENT * seen.len() {
            return None;
        }
        this.place_entries(&seen, &order, &runs, counts, listed);
        this.ids = order.iter().map(|&k| seen[k as usize].id).collect();
        (this.edges, this.planes) = edges_and_planes(objects, &frame, &seen, &order);
        Some(this)
    }

    /// Of the cells under each element's box, those its projected polygon meets, grown by its
    /// margin and the rounding of `cell_of`; in parallel over runs of elements (`order`'s), joined
    /// in order. Each run is its cells and each element's end in them, `u32::MAX` for an element
    /// under too many cells, which goes to the list every ray reads.
    fn list_cells(&self, frame: &Frame, seen: &[Seen], order: &[u32]) -> Vec<(Vec<u32>, Vec<u32>)> {
        let [nu, nv] = frame.dims;
        let slop = 8.0 * f64::from(f32::EPSILON) * (nu.max(nv) as f64 + 1.0);
        let step = frame.steps[0].min(frame.steps[1]);
        order
            .par_chunks(BUILD_RUN)
            .map(|chunk| {
                let mut cells = Vec::new();
                let mut ends = Vec::with_capacity(chunk.len());
                for &k in chunk {
                    let e = &seen[k as usize];
                    let listed = self.element_cells(e, e.margin / step + slop, &mut cells);
                    ends.push(if listed { cells.len() as u32 } else { u32::MAX });
                }
                (cells, ends)
            })
            .collect()
    }

    /// Pushes onto `cells` the cells meeting element `e`'s projected polygon grown by `grow`
    /// (in grid steps), row by row; `false`, and nothing pushed, if its box covers more than
    /// [`BIG_CELLS`] cells.
    fn element_cells(&self, e: &Seen, grow: f64, cells: &mut Vec<u32>) -> bool {
        let dims = self.dims;
        let cell_w = [1.0 / f64::from(self.inv[0]), 1.0 / f64::from(self.inv[1])];
        // Rounded outwards into `f32`, then through the rays' own cell function.
        let r = [
            self.cell_of((e.range[0] as f32).next_down(), 0),
            self.cell_of((e.range[1] as f32).next_up(), 0),
            self.cell_of((e.range[2] as f32).next_down(), 1),
            self.cell_of((e.range[3] as f32).next_up(), 1),
        ];
        if u64::from(r[1] - r[0] + 1) * u64::from(r[3] - r[2] + 1) > BIG_CELLS {
            return false;
        }
        let shape = Shape::polygon(&e.corners[..e.count], grow);
        for j in r[2]..=r[3] {
            let (y0, y1) = (f64::from(j) * cell_w[1], f64::from(j + 1) * cell_w[1]);
            // The row's cells that meet the shape's extent in it (grown by the slop, and a hair
            // more against the rounding of the division).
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
        true
    }

    /// The first pass over `runs`: the elements under too many cells go to the list every ray
    /// reads, in depth order; of the others, the count of entries per cell (at `c + 1`, ready
    /// for the prefix sums) and in all.
    fn count_entries(
        &mut self,
        seen: &[Seen],
        order: &[u32],
        runs: &[(Vec<u32>, Vec<u32>)],
    ) -> (Vec<u32>, usize) {
        let cells = self.dims[0] as usize * self.dims[1] as usize;
        let mut counts = vec![0u32; cells + 1];
        let mut listed = 0usize;
        let mut slot = 0u32;
        for (run_cells, ends) in runs {
            let mut start = 0usize;
            for &end in ends {
                if end == u32::MAX {
                    self.big.push(Entry {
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
        (counts, listed)
    }

    /// The second pass over `runs`: the cells' starts (the prefix sums of `counts`) and their
    /// `listed` entries, each cell's in the order of `order`, so by depth.
    fn place_entries(
        &mut self,
        seen: &[Seen],
        order: &[u32],
        runs: &[(Vec<u32>, Vec<u32>)],
        mut counts: Vec<u32>,
        listed: usize,
    ) {
        for c in 0..counts.len() - 1 {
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
        for (run_cells, ends) in runs {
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
        self.starts = counts;
        self.entries = entries;
    }
}

/// The edges seen along the light and the plane (normal and offset) of every element of `seen`,
/// in the order of `order`: the edges decide most rays without the element test.
fn edges_and_planes(
    objects: &[Object],
    frame: &Frame,
    seen: &[Seen],
    order: &[u32],
) -> (Vec<Edges>, Vec<(Vec3, f32)>) {
    let growth = seen.iter().map(|s| s.growth).fold(0f64, f64::max);
    let scale = magnitude(&frame.bounds) + growth as f32;
    let steps = frame.steps;
    // How far from the exact answer a ray's decision can be: its origin lies within a few ulps
    // of `magnitude` of the exact point at its grid coordinates; the watertight test's projected
    // corners are rounded by a few ulps of the magnitudes; the paper's hit point by a few ulps of
    // them over the cosine between the ray and the plane. 64 ulps of the magnitude, over that
    // cosine too, bounds them all with a wide margin; a plane point of an element whose corners
    // lie off its plane is within twice its box's growth of them.
    let ulps = 64.0 * f64::from(f32::EPSILON) * f64::from(scale.max(frame.far));
    order
        .par_iter()
        .map(|&k| {
            let e = &seen[k as usize];
            let (o, element) = e.id;
            let object = &objects[o as usize];
            let corners = e
                .corners
                .map(|c| DVec2::new(c.x * steps[0], c.y * steps[1]));
            let margin = ulps * (1.0 + 1.0 / e.cos) + 2.0 * 3f64.sqrt() * e.growth;
            let plane = &object.elements()[element as usize];
            (
                Edges::new(&corners[..e.count], steps, margin),
                (plane.normal(), plane.offset()),
            )
        })
        .unzip()
}
