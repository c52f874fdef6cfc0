//! A uniform 2D grid over a height-field-like object (a water surface): its elements projected
//! along the object's dominant axis, each listed in the cells its projected polygon overlaps
//! (conservatively, padded), and walked along a ray's projection.

mod build;
mod walk;

pub(crate) use build::{BUILD_RUN, cell_counts};

use super::packed::Packed;
use crate::scene::Aabb;
#[cfg(doc)]
use crate::scene::project;

/// The walk's padding for the rounding of points along the ray: this many `f32` epsilons of the
/// ray parameter, on top of [`ray_pad`].
const ROUNDING: f32 = 16.0 * f32::EPSILON;

/// A segment whose padded box covers at most this many cells has them all tested, unordered.
const SMALL_FOOTPRINT: u64 = 16;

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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Material, Object, surfaces};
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
