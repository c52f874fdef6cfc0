//! Building a [`Grid`]: the axis it projects along, its cell counts, each element's cells (those
//! its projected polygon meets), the cells' lists and height ranges. Also the sizing the
//! first-hit grid of a directional light shares ([`cell_counts`]).

use rayon::prelude::*;

use super::{Grid, Shape};
use crate::scene::{Aabb, Object, project};
use crate::trace::packed::{Packed, magnitude};

/// Fewer elements than this: a grid is not worth its walk; the object goes to the BVH.
const MIN_ELEMENTS: usize = 64;
/// Largest accepted sum of the elements' projected areas over the projected bounds' area: above
/// it the elements overlap in projection (a folded or layered object) and cells would hold many.
const MAX_OVERLAP: f64 = 2.05;
/// Least share of the elements' projected area facing the same way along the grid's axis.
const FACING: f64 = 0.75;
/// At most this many cell entries per element (cells are about an element's box wide, so a
/// triangle of a regular mesh is in a few): above it elements are far larger than the cells
/// (slivers, a soup) and the BVH serves better.
const ENTRIES_PER_ELEMENT: u64 = 32;
/// At most this many cells under the elements' boxes per element, before the exact overlap
/// test removes those an element's projection misses.
const BOXED_PER_ELEMENT: u64 = 64;
/// Cells per mean projected element box width, along each axis: one, so that each element is
/// listed in few cells (a small grid to build and to read) and a steep ray's walk still tests
/// few elements per cell.
const SPLIT: u32 = 1;
/// Each element's projected box is shrunk by this fraction of a cell before it is listed (so a
/// regular mesh's element whose box ends exactly on a cell boundary is not listed in the next
/// cell); the walk pads the ray's footprint by twice as much, so no element it may hit is missed.
const SHRINK: f32 = 1e-3;

/// At most this many cells per element, and in all, in every uniform grid of `trace`.
const CELLS_PER_ELEMENT: usize = 8;
const MAX_CELLS: usize = 1 << 24;
/// Elements listed per parallel task of a grid's build.
pub(crate) const BUILD_RUN: usize = 2048;

/// The cell counts of a uniform 2D grid over `count` elements, along axes of `extent` whose
/// cells are about `width` wide: at least one cell per axis, at most [`CELLS_PER_ELEMENT`] per
/// element and [`MAX_CELLS`] in all (both axes shrunk alike to fit). An axis whose cell count is
/// not finite (a zero `width`) gets the cap.
pub(crate) fn cell_counts(count: usize, extent: [f64; 2], width: [f64; 2]) -> [u32; 2] {
    let cap = (CELLS_PER_ELEMENT * count).min(MAX_CELLS) as f64;
    let mut dims = [0f64; 2];
    for k in 0..2 {
        let d = extent[k] / width[k];
        dims[k] = if d.is_finite() {
            d.round().clamp(1.0, cap)
        } else {
            cap
        };
    }
    if dims[0] * dims[1] > cap {
        let f = (cap / (dims[0] * dims[1])).sqrt();
        dims = dims.map(|d| (d * f).floor().max(1.0));
    }
    dims.map(|d| d as u32)
}

/// A run of elements' listed cells and each element's end in them.
type Run = (Vec<u32>, Vec<u32>);

impl Grid {
    /// The grid over `object` (index `index` in its scene), or `None` where a grid would not
    /// serve: few elements, elements overlapping in every projection, a flat or non-finite
    /// projected extent, or too many cells or entries.
    pub(crate) fn build(object: &Object, index: u32) -> Option<Self> {
        let elements = object.elements();
        if elements.len() < MIN_ELEMENTS {
            return None;
        }
        let bounds = object.bounds();
        let size = bounds.size();
        if !size.is_finite() {
            return None;
        }
        // Project along an axis where the elements barely overlap (their projected areas sum to
        // at most about the projected bounds' area): of those, the one that sees the most area.
        let mut sums = [0f64; 3];
        let mut signed = [0f64; 3];
        for e in elements {
            let a = f64::from(e.area());
            for k in 0..3 {
                sums[k] += a * f64::from(e.normal()[k].abs());
                signed[k] += a * f64::from(e.normal()[k]);
            }
        }
        // Ties go to z, then y.
        let mut axes = [2usize, 1, 0];
        axes.sort_by(|&a, &b| sums[b].total_cmp(&sums[a]));
        axes.into_iter().find_map(|axis| {
            let extent = project(size, axis);
            let projected_area = f64::from(extent.x) * f64::from(extent.y);
            // The elements must also face one way along the axis, as a surface of water does: a
            // closed object (a sphere, a box) has as much area facing back, its cells would list
            // both sides, and near its outline steep elements span many cells.
            let fits = projected_area > 0.0
                && projected_area.is_finite()
                && sums[axis] <= MAX_OVERLAP * projected_area
                && signed[axis].abs() >= FACING * sums[axis];
            fits.then(|| Self::build_along(object, index, axis))
                .flatten()
        })
    }

    /// The grid over `object` projected along `axis`, or `None` if it would need too many cells
    /// or entries.
    fn build_along(object: &Object, index: u32, axis: usize) -> Option<Self> {
        let n = object.elements().len();
        // The test records first: they hold each element's bounds.
        let packed: Vec<Packed> = (0..n)
            .into_par_iter()
            .with_min_len(1024)
            .map(|e| Packed::new(object, e))
            .collect();
        let element_boxes: Vec<Aabb> = packed
            .par_iter()
            .enumerate()
            .with_min_len(4096)
            .map(|(e, p)| p.bounds(object, e))
            .collect();
        let bounds = element_boxes.iter().fold(Aabb::EMPTY, |a, b| a.union(*b));
        // The elements' boxes projected across the axis.
        let boxes: Vec<[glam::Vec2; 2]> = element_boxes
            .par_iter()
            .with_min_len(4096)
            .map(|b| [project(b.min, axis), project(b.max, axis)])
            .collect();
        let mut grid = Self::frame(index, bounds, axis, &boxes)?;
        let ranges = grid.box_ranges(&boxes)?;
        let slop = grid.cell_slop();
        let runs = grid.list_cells(object, &element_boxes, &ranges, slop);
        let (first, listed) = joined(&runs);
        if listed.len() as u64 > ENTRIES_PER_ELEMENT * n as u64 {
            return None;
        }
        (grid.starts, grid.items) = grid.cell_lists(&first, &listed);
        grid.heights = grid.cell_heights(&element_boxes);
        grid.slop = slop;
        grid.packed = packed;
        Some(grid)
    }

    /// The empty grid over `bounds` (object `index`'s) projected along `axis`, with cells about
    /// the size of the elements' projected `boxes`; `None` for a flat or non-finite extent.
    fn frame(index: u32, bounds: Aabb, axis: usize, boxes: &[[glam::Vec2; 2]]) -> Option<Self> {
        let extent = project(bounds.size(), axis);
        if !(extent.x > 0.0 && extent.y > 0.0 && extent.is_finite()) {
            return None;
        }
        let n = boxes.len();
        let mut mean = [0f64; 2];
        for b in boxes {
            mean[0] += f64::from(b[1].x - b[0].x);
            mean[1] += f64::from(b[1].y - b[0].y);
        }
        let width = mean.map(|m| m / n as f64 / f64::from(SPLIT));
        let dims = cell_counts(n, [f64::from(extent.x), f64::from(extent.y)], width);
        let origin = [project(bounds.min, axis).x, project(bounds.min, axis).y];
        let cell = [extent.x / dims[0] as f32, extent.y / dims[1] as f32];
        let inv = [dims[0] as f32 / extent.x, dims[1] as f32 / extent.y];
        if !(cell[0] > 0.0 && cell[1] > 0.0 && inv[0].is_finite() && inv[1].is_finite()) {
            return None;
        }
        Some(Self {
            object: index,
            bounds,
            axis,
            origin,
            cell,
            inv,
            dims,
            shrink: SHRINK * cell[0].min(cell[1]),
            scale: magnitude(&bounds),
            starts: Vec::new(),
            items: Vec::new(),
            heights: Vec::new(),
            slop: 0.0,
            packed: Vec::new(),
        })
    }

    /// Each element's cell ranges `[i0, i1, j0, j1]` under its shrunk projected box, or `None`
    /// if they cover more than [`BOXED_PER_ELEMENT`] cells per element.
    fn box_ranges(&self, boxes: &[[glam::Vec2; 2]]) -> Option<Vec<[u32; 4]>> {
        let ranges: Vec<[u32; 4]> = boxes
            .par_iter()
            .with_min_len(4096)
            .map(|b| {
                let mut r = [0u32; 4];
                for k in 0..2 {
                    let (lo, hi) = (b[0][k], b[1][k]);
                    let mid = lo + 0.5 * (hi - lo);
                    let lo = (lo + self.shrink).min(mid);
                    let hi = (hi - self.shrink).max(mid);
                    r[2 * k] = self.cell_of(lo, k);
                    r[2 * k + 1] = self.cell_of(hi, k);
                }
                r
            })
            .collect();
        let boxed: u64 = ranges
            .iter()
            .map(|r| u64::from(r[1] - r[0] + 1) * u64::from(r[3] - r[2] + 1))
            .sum();
        (boxed <= BOXED_PER_ELEMENT * boxes.len() as u64).then_some(ranges)
    }

    /// Of the cells under each element's shrunk box (`ranges`), those its projected polygon
    /// meets (both grown by `slop`, see `Shape`), element by element. No cell a hit needs is
    /// dropped: a hit `h` projects into the polygon grown by `margin`; the point `q` of the
    /// shrunk box nearest `h` is within `shrink` of it, so inside the polygon grown by `margin +
    /// shrink`, and in the rectangle of cell `cell_of(q)` grown by the rounding of `cell_of`;
    /// the walk visits that cell, as it did when every cell under the shrunk box was listed.
    /// In parallel over runs of elements, joined in element order.
    fn list_cells(
        &self,
        object: &Object,
        element_boxes: &[Aabb],
        ranges: &[[u32; 4]],
        slop: f32,
    ) -> Vec<Run> {
        ranges
            .par_chunks(BUILD_RUN)
            .enumerate()
            .map(|(run, chunk)| {
                let mut listed = Vec::new();
                let mut ends = Vec::with_capacity(chunk.len());
                for (k, r) in chunk.iter().enumerate() {
                    let e = run * BUILD_RUN + k;
                    let shape = Shape::new(object, e, self.axis, &element_boxes[e]);
                    for j in r[2]..=r[3] {
                        let (y0, y1) = self.cell_span(1, j, slop);
                        // The row's cells (grown by `slop`) that meet the shape's extent in it.
                        if let Some((x0, x1)) = shape.row_span(y0, y1) {
                            let (i0, i1) = self.cells_meeting(0, x0, x1, slop);
                            for i in i0.max(r[0])..=i1.min(r[1]) {
                                listed.push(j * self.dims[0] + i);
                            }
                        }
                    }
                    ends.push(listed.len() as u32);
                }
                (listed, ends)
            })
            .collect()
    }

    /// The cells' starts and element lists (ascending within a cell) from each element's
    /// `listed` cells, element `e`'s at `first[e]..first[e + 1]`.
    fn cell_lists(&self, first: &[u32], listed: &[u32]) -> (Vec<u32>, Vec<u32>) {
        let cells = self.dims[0] as usize * self.dims[1] as usize;
        let mut starts = vec![0u32; cells + 1];
        for &c in listed {
            starts[c as usize + 1] += 1;
        }
        for c in 0..cells {
            starts[c + 1] += starts[c];
        }
        let mut fill = starts.clone();
        let mut items = vec![0u32; listed.len()];
        for e in 0..first.len() - 1 {
            for &c in &listed[first[e] as usize..first[e + 1] as usize] {
                let slot = &mut fill[c as usize];
                items[*slot as usize] = e as u32;
                *slot += 1;
            }
        }
        (starts, items)
    }

    /// Each cell's height range along the axis: the union of its elements' boxes', cell by cell
    /// in parallel (the same `min` and `max` over the same elements, so the same bits).
    fn cell_heights(&self, element_boxes: &[Aabb]) -> Vec<[f32; 2]> {
        let axis = self.axis;
        (0..self.starts.len() - 1)
            .into_par_iter()
            .with_min_len(4096)
            .map(|c| {
                self.items[self.starts[c] as usize..self.starts[c + 1] as usize]
                    .iter()
                    .fold([f32::INFINITY, f32::NEG_INFINITY], |h, &e| {
                        let b = &element_boxes[e as usize];
                        [h[0].min(b.min[axis]), h[1].max(b.max[axis])]
                    })
            })
            .collect()
    }
}

/// The runs of [`Grid::list_cells`] joined in order: each element's first entry (and the end)
/// and all listed cells.
fn joined(runs: &[Run]) -> (Vec<u32>, Vec<u32>) {
    let mut first = Vec::with_capacity(runs.iter().map(|r| r.1.len()).sum::<usize>() + 1);
    let mut listed: Vec<u32> = Vec::with_capacity(runs.iter().map(|r| r.0.len()).sum());
    first.push(0u32);
    for (run, ends) in runs {
        let base = listed.len() as u32;
        first.extend(ends.iter().map(|&end| base + end));
        listed.extend_from_slice(run);
    }
    (first, listed)
}

impl Shape {
    /// The shape of element `element` of `object` projected along `axis`; `bounds` is its
    /// [`element_bounds`](super::packed::element_bounds).
    fn new(object: &Object, element: usize, axis: usize, bounds: &Aabb) -> Self {
        let vertices = object.element_vertices(element);
        // element_bounds pads the corners' box by this much for corners off the plane; the
        // polygon is grown by as much.
        let mut corner_box = Aabb::EMPTY;
        for &v in vertices {
            corner_box = corner_box.grow(object.positions()[v as usize]);
        }
        let margin = f64::from((corner_box.min - bounds.min).max_element())
            .max(f64::from((bounds.max - corner_box.max).max_element()))
            .max(0.0);
        if vertices.len() > 4 {
            return Self::everything(margin);
        }
        let mut c = [glam::DVec2::ZERO; 4];
        for (c, &v) in c.iter_mut().zip(vertices) {
            *c = project(object.positions()[v as usize], axis).as_dvec2();
        }
        Self::polygon(&c[..vertices.len()], margin)
    }
}
