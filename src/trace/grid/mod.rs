//! A uniform 2D grid over a height-field-like object (a water surface): its elements projected
//! along the object's dominant axis, each listed in the cells its projected polygon overlaps
//! (conservatively, padded), and walked along a ray's projection.

use rayon::prelude::*;

mod walk;

use super::packed::{Packed, magnitude};
use crate::scene::{Aabb, Object, project};

/// Fewer elements than this: a grid is not worth its walk; the object goes to the BVH.
pub(crate) const MIN_ELEMENTS: usize = 64;
/// Largest accepted sum of the elements' projected areas over the projected bounds' area: above
/// it the elements overlap in projection (a folded or layered object) and cells would hold many.
const MAX_OVERLAP: f64 = 2.05;
/// Least share of the elements' projected area facing the same way along the grid's axis.
const FACING: f64 = 0.75;
/// At most this many cells per element, and in all.
const CELLS_PER_ELEMENT: usize = 8;
const MAX_CELLS: usize = 1 << 24;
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
/// The walk's padding for the rounding of points along the ray: this many `f32` epsilons of the
/// ray parameter, on top of [`ray_pad`].
const ROUNDING: f32 = 16.0 * f32::EPSILON;

/// A segment whose padded box covers at most this many cells has them all tested, unordered.
const SMALL_FOOTPRINT: u64 = 16;

/// Elements listed per parallel task of the build.
const BUILD_RUN: usize = 2048;

/// The grid of one object.
#[derive(Clone, Debug)]
pub(crate) struct Grid {
    /// The object's index in the scene.
    pub(crate) object: u32,
    /// The object's elements' bounds, each grown by its corners' distance from its plane.
    pub(crate) bounds: Aabb,
    /// The axis projected away; the grid's axes are the two others, in [`project`]'s order.
    pub(crate) axis: usize,
    origin: [f32; 2],
    cell: [f32; 2],
    inv: [f32; 2],
    dims: [u32; 2],
    /// The shrink of the elements' boxes, in world units.
    shrink: f32,
    /// The largest coordinate magnitude of the bounds.
    pub(crate) scale: f32,
    /// Cell `c` (index `j * dims[0] + i`) lists `items[starts[c]..starts[c + 1]]`.
    starts: Vec<u32>,
    /// Element indices, ascending within a cell.
    items: Vec<u32>,
    /// Cell `c`'s range along `axis`: the union of its elements' boxes' (`[f32::INFINITY,
    /// -f32::INFINITY]` for an empty cell).
    heights: Vec<[f32; 2]>,
    /// [`Grid::cell_slop`].
    slop: f32,
    /// The test data per element.
    packed: Vec<Packed>,
}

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
        let element_boxes: Vec<&Aabb> = packed.iter().map(Packed::bounds).collect();
        let bounds = element_boxes.iter().fold(Aabb::EMPTY, |a, b| a.union(**b));
        let extent = project(bounds.size(), axis);
        if !(extent.x > 0.0 && extent.y > 0.0 && extent.is_finite()) {
            return None;
        }
        // Cells about the size of the elements' projected boxes.
        let boxes: Vec<[glam::Vec2; 2]> = element_boxes
            .par_iter()
            .with_min_len(4096)
            .map(|b| [project(b.min, axis), project(b.max, axis)])
            .collect();
        let mut mean = [0f64; 2];
        for b in &boxes {
            mean[0] += f64::from(b[1].x - b[0].x);
            mean[1] += f64::from(b[1].y - b[0].y);
        }
        let cap = (CELLS_PER_ELEMENT * n).min(MAX_CELLS) as f64;
        let mut dims = [0f64; 2];
        for k in 0..2 {
            let w = mean[k] / n as f64 / f64::from(SPLIT);
            let d = f64::from(extent[k]) / w;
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
        let dims = dims.map(|d| d as u32);
        let origin = [project(bounds.min, axis).x, project(bounds.min, axis).y];
        let cell = [extent.x / dims[0] as f32, extent.y / dims[1] as f32];
        let inv = [dims[0] as f32 / extent.x, dims[1] as f32 / extent.y];
        if !(cell[0] > 0.0 && cell[1] > 0.0 && inv[0].is_finite() && inv[1].is_finite()) {
            return None;
        }
        let scale = magnitude(&bounds);
        let mut grid = Self {
            object: index,
            bounds,
            axis,
            origin,
            cell,
            inv,
            dims,
            shrink: SHRINK * cell[0].min(cell[1]),
            scale,
            starts: Vec::new(),
            items: Vec::new(),
            heights: Vec::new(),
            slop: 0.0,
            packed: Vec::new(),
        };
        // Each element's cell ranges, counted before anything is stored.
        let ranges: Vec<[u32; 4]> = boxes
            .par_iter()
            .with_min_len(4096)
            .map(|b| {
                let mut r = [0u32; 4];
                for k in 0..2 {
                    let (lo, hi) = (b[0][k], b[1][k]);
                    let mid = lo + 0.5 * (hi - lo);
                    let lo = (lo + grid.shrink).min(mid);
                    let hi = (hi - grid.shrink).max(mid);
                    r[2 * k] = grid.cell_of(lo, k);
                    r[2 * k + 1] = grid.cell_of(hi, k);
                }
                r
            })
            .collect();
        let boxed: u64 = ranges
            .iter()
            .map(|r| u64::from(r[1] - r[0] + 1) * u64::from(r[3] - r[2] + 1))
            .sum();
        if boxed > BOXED_PER_ELEMENT * n as u64 {
            return None;
        }
        // Of the cells under each element's shrunk box, those its projected polygon meets (both
        // grown, see `Shape`), element by element. No cell a hit needs is dropped: a hit `h`
        // projects into the polygon grown by `margin`; the point `q` of the shrunk box nearest
        // `h` is within `shrink` of it, so inside the polygon grown by `margin + shrink`, and in
        // the rectangle of cell `cell_of(q)` grown by the rounding of `cell_of`; the walk visits
        // that cell, as it did when every cell under the shrunk box was listed.
        // In parallel over runs of elements, joined in element order.
        let slop = grid.cell_slop();
        let runs: Vec<(Vec<u32>, Vec<u32>)> = ranges
            .par_chunks(BUILD_RUN)
            .enumerate()
            .map(|(run, chunk)| {
                let mut listed = Vec::new();
                let mut ends = Vec::with_capacity(chunk.len());
                for (k, r) in chunk.iter().enumerate() {
                    let e = run * BUILD_RUN + k;
                    let shape = Shape::new(object, e, axis, element_boxes[e]);
                    for j in r[2]..=r[3] {
                        let (y0, y1) = grid.cell_span(1, j, slop);
                        // The row's cells (grown by `slop`) that meet the shape's extent in it.
                        if let Some((x0, x1)) = shape.row_span(y0, y1) {
                            let (i0, i1) = grid.cells_meeting(0, x0, x1, slop);
                            for i in i0.max(r[0])..=i1.min(r[1]) {
                                listed.push(j * dims[0] + i);
                            }
                        }
                    }
                    ends.push(listed.len() as u32);
                }
                (listed, ends)
            })
            .collect();
        let mut first = Vec::with_capacity(n + 1);
        let mut listed: Vec<u32> = Vec::with_capacity(runs.iter().map(|r| r.0.len()).sum());
        first.push(0u32);
        for (run, ends) in &runs {
            let base = listed.len() as u32;
            first.extend(ends.iter().map(|&end| base + end));
            listed.extend_from_slice(run);
        }
        if listed.len() as u64 > ENTRIES_PER_ELEMENT * n as u64 {
            return None;
        }
        let cells = dims[0] as usize * dims[1] as usize;
        let mut starts = vec![0u32; cells + 1];
        for &c in &listed {
            starts[c as usize + 1] += 1;
        }
        for c in 0..cells {
            starts[c + 1] += starts[c];
        }
        let mut fill = starts.clone();
        let mut items = vec![0u32; listed.len()];
        for e in 0..n {
            for &c in &listed[first[e] as usize..first[e + 1] as usize] {
                let slot = &mut fill[c as usize];
                items[*slot as usize] = e as u32;
                *slot += 1;
            }
        }
        // Each cell's height range, cell by cell in parallel (the same `min` and `max` over
        // the same elements, so the same bits).
        let heights = (0..cells)
            .into_par_iter()
            .with_min_len(4096)
            .map(|c| {
                items[starts[c] as usize..starts[c + 1] as usize]
                    .iter()
                    .fold([f32::INFINITY, f32::NEG_INFINITY], |h, &e| {
                        let b = &element_boxes[e as usize];
                        [h[0].min(b.min[axis]), h[1].max(b.max[axis])]
                    })
            })
            .collect();
        grid.starts = starts;
        grid.items = items;
        grid.heights = heights;
        grid.slop = slop;
        grid.packed = packed;
        Some(grid)
    }

    /// The cell column (`k = 0`) or row (`k = 1`) holding grid coordinate `x`, clamped to the
    /// grid: a monotone function of `x`, so the build and the walk agree on which cells an
    /// interval meets.
    #[inline]
    fn cell_of(&self, x: f32, k: usize) -> u32 {
        // `as` saturates: a negative or NaN `f` gives 0, as the branch it replaces did.
        (((x - self.origin[k]) * self.inv[k]) as u32).min(self.dims[k] - 1)
    }

    /// An upper bound on how far outside the rectangle of cell column (or row) `i`,
    /// `origin + [i, i + 1] * cell`, [`Grid::cell_of`] may put a coordinate it maps to `i`: its
    /// rounding, and the shrink of the elements' boxes.
    fn cell_slop(&self) -> f32 {
        let magnitude = self.origin[0]
            .abs()
            .max(self.origin[1].abs())
            .max(self.scale);
        let extent = (self.cell[0] * self.dims[0] as f32).max(self.cell[1] * self.dims[1] as f32);
        2.0 * self.shrink + 16.0 * f32::EPSILON * (magnitude + extent)
    }

    /// The extent along grid axis `k` of cell column (`k = 0`) or row (`k = 1`) `c`, grown by
    /// `slop`, in `f64`.
    #[inline]
    fn cell_span(&self, k: usize, c: u32, slop: f32) -> (f64, f64) {
        let (o, w, slop) = (
            f64::from(self.origin[k]),
            f64::from(self.cell[k]),
            f64::from(slop),
        );
        (o + f64::from(c) * w - slop, o + f64::from(c + 1) * w + slop)
    }

    /// Calls `f` with every element listed in the cells under the rectangle `[lo, hi]` of grid
    /// coordinates (the plane across [`Grid::axis`], in [`project`]'s order), grown by the
    /// listing's slop: every element with a point whose projection lies in the rectangle is
    /// visited (some more than once). `false`, and nothing visited, if more than `max_cells`
    /// cells lie under it or it is not finite.
    pub(crate) fn elements_under(
        &self,
        lo: glam::Vec2,
        hi: glam::Vec2,
        max_cells: u64,
        mut f: impl FnMut(u32),
    ) -> bool {
        if !(lo.is_finite() && hi.is_finite() && lo.x <= hi.x && lo.y <= hi.y) {
            return false;
        }
        // Far more than the walk's padding, which finds every hit from the cells under a
        // segment: the rounding of the points the caller computes the rectangle from comes on
        // top.
        let pad = 4.0 * self.slop + 64.0 * f32::EPSILON * self.scale;
        let (i0, i1) = (self.cell_of(lo.x - pad, 0), self.cell_of(hi.x + pad, 0));
        let (j0, j1) = (self.cell_of(lo.y - pad, 1), self.cell_of(hi.y + pad, 1));
        if u64::from(i1 - i0 + 1) * u64::from(j1 - j0 + 1) > max_cells {
            return false;
        }
        for j in j0..=j1 {
            for i in i0..=i1 {
                let c = (j * self.dims[0] + i) as usize;
                for &e in &self.items[self.starts[c] as usize..self.starts[c + 1] as usize] {
                    f(e);
                }
            }
        }
        true
    }

    /// The first and last cell columns (`k = 0`) or rows (`k = 1`) whose extent grown by
    /// `slop` ([`Grid::cell_span`]) meets `[x0, x1]`, clamped to the grid (a hair more
    /// inclusive than exact, against rounding); an empty range if `x1 < x0`.
    fn cells_meeting(&self, k: usize, x0: f64, x1: f64, slop: f32) -> (u32, u32) {
        let (o, w, slop) = (
            f64::from(self.origin[k]),
            f64::from(self.cell[k]),
            f64::from(slop),
        );
        let last = f64::from(self.dims[k] - 1);
        // Clamped first, so that `as` (truncation) floors.
        let first = (((x0 - slop - o) / w) - 1e-9).clamp(0.0, last) as u32;
        let end = (((x1 + slop - o) / w) + 1e-9).clamp(0.0, last) as u32;
        if x1 < x0 || end < first {
            return (1, 0);
        }
        (first, end)
    }

    /// The number of cells and of cell entries (for tests and docs).
    #[allow(dead_code)]
    pub(crate) fn size(&self) -> (usize, usize) {
        (self.starts.len() - 1, self.items.len())
    }
}

// The exact overlap test of the build: an element's corners projected along the grid's axis, a
// convex polygon grown by the padding of `element_bounds` for corners off the plane (or a shape
// that keeps every cell under the element's box).
pub(crate) use crate::geometry::Shape;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Material, surfaces};
    use glam::{Vec2, Vec3};

    /// A closed box of `n x n` quads per face, facing out.
    fn closed_box(n: u32) -> Object {
        let mut positions = Vec::new();
        let mut quads = Vec::new();
        // Each face: a corner and two edges whose cross product points out.
        let faces = [
            (Vec3::Z, Vec3::X, Vec3::Y),
            (Vec3::ZERO, Vec3::Y, Vec3::X),
            (Vec3::X, Vec3::Y, Vec3::Z),
            (Vec3::ZERO, Vec3::Z, Vec3::Y),
            (Vec3::Y, Vec3::Z, Vec3::X),
            (Vec3::ZERO, Vec3::X, Vec3::Z),
        ];
        for (origin, u, v) in faces {
            let base = positions.len() as u32;
            for j in 0..=n {
                for i in 0..=n {
                    positions.push(origin + u * (i as f32 / n as f32) + v * (j as f32 / n as f32));
                }
            }
            for j in 0..n {
                for i in 0..n {
                    let at = |i: u32, j: u32| base + j * (n + 1) + i;
                    quads.push([at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)]);
                }
            }
        }
        Object::new(positions, quads, Material::refractive(1.5).unwrap()).unwrap()
    }

    #[test]
    fn open_surfaces_get_a_grid_and_closed_objects_do_not() {
        let water = surfaces::height_field(
            16,
            16,
            Vec2::ZERO,
            Vec2::ONE,
            |x, y| 0.05 * (7.0 * x).sin() * (5.0 * y).cos(),
            Material::refractive(1.33).unwrap(),
        )
        .unwrap();
        assert!(Grid::build(&water, 0).is_some());
        let closed = closed_box(4);
        let sum: f32 = closed
            .elements()
            .iter()
            .map(|e| e.area() * e.normal().z.abs())
            .sum();
        // Its top and bottom sum to twice its outline, within the overlap the test allows.
        assert!((sum - 2.0).abs() < 1e-4, "{sum}");
        assert!(Grid::build(&closed, 0).is_none());
    }
}
