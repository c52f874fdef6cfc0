//! The border of a receiver's surface, for the k-nearest estimates of texels near it: the edges
//! of its elements that no other element shares, binned in a grid, and the area of a disc about
//! a point of the surface that lies on the surface.
//!
//! A texel near the border gathers its `k` nearest photons from a disc that reaches past the
//! surface's edge, where no photon can land: over the whole disc's area `pi r^2` its estimate
//! falls (by nearly half on the border itself). Over the part of the disc on the surface, the
//! area the photons were found in, it is unbiased there as inside (`estimate.rs`).

use glam::{DVec2, DVec3, Vec3};

use crate::geometry::counting_sort;
use crate::scene::Object;

/// An edge of the border, in its element's winding: counter-clockwise seen from the front, so
/// the surface lies to its left.
#[derive(Clone, Copy, Debug)]
struct Edge {
    a: Vec3,
    b: Vec3,
    /// The unit normal of its element.
    normal: Vec3,
    /// Its cells' box in the grid, lowest and highest corner.
    cells: [[u32; 3]; 2],
}

/// The most cells of a border's grid.
const MAX_CELLS: usize = 1 << 20;

/// A receiver's border edges, binned in a uniform grid over their bounds.
#[derive(Clone, Debug, Default)]
pub(super) struct Border {
    edges: Vec<Edge>,
    origin: DVec3,
    /// `1 / cell size`.
    per_cell: f64,
    dims: [u32; 3],
    /// Each cell's edges: `list[starts[c]..starts[c + 1]]`.
    starts: Vec<usize>,
    list: Vec<u32>,
}

impl Border {
    /// The border of `object`: the edges of its elements that no other edge joins the same two
    /// positions (a mesh whose charts split its vertices shares its edges by position).
    pub(super) fn of(object: &Object) -> Self {
        let positions = object.positions();
        let key = |p: Vec3| p.to_array().map(f32::to_bits);
        // Every edge: its ends' bits in order, then its element, its ends in winding order.
        let mut all: Vec<([[u32; 3]; 2], usize, Vec3, Vec3)> = Vec::new();
        for e in 0..object.elements().len() {
            let corners = object.element_vertices(e);
            for (i, &ia) in corners.iter().enumerate() {
                let a = positions[ia as usize];
                let b = positions[corners[(i + 1) % corners.len()] as usize];
                let (ka, kb) = (key(a), key(b));
                all.push(([ka.min(kb), ka.max(kb)], e, a, b));
            }
        }
        // Stable: the edges of one element stay in winding order.
        all.sort_by(|x, y| x.0.cmp(&y.0).then(x.1.cmp(&y.1)));
        let mut border = Vec::new();
        for run in all.chunk_by(|x, y| x.0 == y.0) {
            if let [(_, e, a, b)] = *run
                && a != b
            {
                border.push((e, a, b, object.elements()[e].normal()));
            }
        }
        // In the elements' order: the grid's lists do not depend on the positions' bits.
        border.sort_by_key(|&(e, ..)| e);
        Self::binned(
            border
                .into_iter()
                .map(|(_, a, b, normal)| (a, b, normal))
                .collect(),
        )
    }

    /// The grid over `edges`: about two cells per edge, square in the two widest axes.
    fn binned(edges: Vec<(Vec3, Vec3, Vec3)>) -> Self {
        if edges.is_empty() {
            return Self::default();
        }
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for &(a, b, _) in &edges {
            lo = lo.min(a.as_dvec3()).min(b.as_dvec3());
            hi = hi.max(a.as_dvec3()).max(b.as_dvec3());
        }
        let extent = hi - lo;
        let mut sides = extent.to_array();
        sides.sort_by(f64::total_cmp);
        let target = (2 * edges.len()).clamp(1, MAX_CELLS) as f64;
        let cell = ((sides[2] * sides[1].max(sides[2] * 1e-3)) / target)
            .sqrt()
            .max(sides[2] / 1024.0)
            .max(f64::MIN_POSITIVE);
        let dims = extent
            .to_array()
            .map(|e| ((e / cell).floor() as u32 + 1).min(1024));
        // Within `MAX_CELLS` in all (the narrowest axis of a receiver that is no box is 1).
        let dims = if dims.iter().map(|&d| d as usize).product::<usize>() > MAX_CELLS {
            [dims[0].min(101), dims[1].min(101), dims[2].min(101)]
        } else {
            dims
        };
        let mut grid = Self {
            edges: Vec::new(),
            origin: lo,
            per_cell: 1.0 / cell,
            dims,
            starts: Vec::new(),
            list: Vec::new(),
        };
        grid.edges = edges
            .into_iter()
            .map(|(a, b, normal)| {
                let (da, db) = (a.as_dvec3(), b.as_dvec3());
                Edge {
                    a,
                    b,
                    normal,
                    cells: [grid.cell(da.min(db)), grid.cell(da.max(db))],
                }
            })
            .collect();
        let cells = dims.iter().map(|&d| d as usize).product::<usize>();
        let (starts, list) = counting_sort(cells, grid.edges.len(), |e| {
            grid.cells_in(grid.edges[e].cells)
        });
        grid.starts = starts;
        grid.list = list;
        grid
    }

    /// The cell of `p`, clamped to the grid.
    fn cell(&self, p: DVec3) -> [u32; 3] {
        let c = (p - self.origin) * self.per_cell;
        let at = |x: f64, d: u32| (x.max(0.0).min(f64::from(d - 1)) as u32).min(d - 1);
        [
            at(c.x, self.dims[0]),
            at(c.y, self.dims[1]),
            at(c.z, self.dims[2]),
        ]
    }

    /// The flat indices of the cells of a box of cells.
    fn cells_in(&self, [lo, hi]: [[u32; 3]; 2]) -> impl Iterator<Item = usize> + use<> {
        let [nx, ny, _] = self.dims.map(|d| d as usize);
        (lo[2]..=hi[2]).flat_map(move |z| {
            (lo[1]..=hi[1]).flat_map(move |y| {
                (lo[0]..=hi[0]).map(move |x| (z as usize * ny + y as usize) * nx + x as usize)
            })
        })
    }

    /// The area of the disc of radius `r` about `x` (on the surface, normal `n`) that lies on
    /// the surface, as far as the border edges in its plane bound it: `pi r^2` where no such
    /// edge comes within `r`. Exact for a flat receiver; a border of elements in other planes is
    /// not counted.
    pub(super) fn disc_area(&self, x: Vec3, n: Vec3, r: f32) -> f64 {
        let r = f64::from(r);
        let full = std::f64::consts::PI * r * r;
        if self.edges.is_empty() {
            return full;
        }
        // A point on the border (a chart's corner, a texel centre on its edge) is taken a
        // millionth of the radius inside, along the inward normals of the edges through it:
        // from it the border's angles are the surface's, not a full turn.
        let mut inward = DVec2::ZERO;
        self.edges_near(x, n, r, |a, b| {
            let d = b - a;
            let t = (-a.dot(d) / d.dot(d)).clamp(0.0, 1.0);
            if (a + d * t).length() <= 1e-9 * r {
                inward += d.perp() / d.length();
            }
        });
        let shift = inward
            .try_normalize()
            .map_or(DVec2::ZERO, |w| w * (1e-6 * r));
        let mut change = 0.0;
        self.edges_near(x, n, r, |a, b| {
            let (a, b) = (a - shift, b - shift);
            change += disc_triangle(a, b, r) - sector(a, b, r);
        });
        // With `x` on the surface the change is at most zero; above zero, `x` lies (within
        // rounding) just outside the border, where the edges' sum alone is the area.
        let area = if change > 0.0 { change } else { full + change };
        area.clamp(full * 1e-3, full)
    }

    /// Calls `visit` with the ends, in the plane of `x` and `n` about `x`, of every border edge
    /// in that plane whose cells meet the cube of half-side `r` about `x`, once each.
    fn edges_near(&self, x: Vec3, n: Vec3, r: f64, mut visit: impl FnMut(DVec2, DVec2)) {
        let xd = x.as_dvec3();
        let box_ = [
            self.cell(xd - DVec3::splat(r)),
            self.cell(xd + DVec3::splat(r)),
        ];
        let nd = n.as_dvec3();
        let (u, v) = nd.any_orthonormal_pair();
        let tolerance = 1e-3 * r + 1e-6 * xd.abs().max_element();
        for c in self.cells_in(box_) {
            for &e in &self.list[self.starts[c]..self.starts[c + 1]] {
                let edge = &self.edges[e as usize];
                // Once per edge: in the first cell of its box inside the query's.
                let first = [0, 1, 2].map(|i| edge.cells[0][i].max(box_[0][i]));
                if self.cells_in([first, first]).next() != Some(c) {
                    continue;
                }
                let (a, b) = (edge.a.as_dvec3() - xd, edge.b.as_dvec3() - xd);
                if edge.normal.dot(n) < 0.9999
                    || a.dot(nd).abs() > tolerance
                    || b.dot(nd).abs() > tolerance
                {
                    continue;
                }
                visit(
                    DVec2::new(a.dot(u), a.dot(v)),
                    DVec2::new(b.dot(u), b.dot(v)),
                );
            }
        }
    }
}

/// The signed area of the circular sector about the origin, radius `r`, from `a` to `b`.
fn sector(a: DVec2, b: DVec2, r: f64) -> f64 {
    // `+ 0.0`: a negative zero cross product (`a` and `b` opposite) counts as positive.
    0.5 * r * r * (a.perp_dot(b) + 0.0).atan2(a.dot(b))
}

/// The signed area of the disc of radius `r` about the origin inside the triangle (origin, `a`,
/// `b`): the sectors where the edge `a b` is outside the disc, the triangle where inside.
fn disc_triangle(a: DVec2, b: DVec2, r: f64) -> f64 {
    let d = b - a;
    let (qa, qb, qc) = (d.dot(d), 2.0 * a.dot(d), a.dot(a) - r * r);
    let disc = qb * qb - 4.0 * qa * qc;
    if !(qa > 0.0) || !(disc > 0.0) {
        return sector(a, b, r);
    }
    let root = disc.sqrt();
    let t1 = ((-qb - root) / (2.0 * qa)).clamp(0.0, 1.0);
    let t2 = ((-qb + root) / (2.0 * qa)).clamp(0.0, 1.0);
    if t1 >= t2 {
        return sector(a, b, r);
    }
    let (p1, p2) = (a + d * t1, a + d * t2);
    sector(a, p1, r) + 0.5 * p1.perp_dot(p2) + sector(p2, b, r)
}

#[cfg(test)]
mod tests {
    use glam::{Vec2, Vec3};

    use super::Border;
    use crate::scene::{Material, surfaces};

    #[test]
    fn a_disc_on_a_rectangle_loses_what_is_past_its_sides() {
        let floor = surfaces::rectangle(Vec2::ZERO, Vec2::new(2.0, 1.0), 0.0, Material::receiver())
            .unwrap();
        let border = Border::of(&floor);
        let pi = std::f64::consts::PI;
        let area = |x: f32, y: f32| border.disc_area(Vec3::new(x, y, 0.0), Vec3::Z, 0.2);
        // The disc's area, `r` as the bake has it.
        let r = f64::from(0.2f32);
        let disc = pi * r * r;
        // Inside, clear of the sides.
        assert_eq!(area(1.0, 0.5), disc);
        // On a side: half; at a corner: a quarter (up to the millionth of `r` it is moved in).
        assert!((area(1.0, 0.0) / (disc / 2.0) - 1.0).abs() < 1e-5);
        assert!((area(0.0, 0.0) / (disc / 4.0) - 1.0).abs() < 1e-5);
        // At distance h inside a side: the disc less its segment beyond the chord.
        let h = f64::from(0.1f32);
        let segment = r * r * (h / r).acos() - h * (r * r - h * h).sqrt();
        assert!((area(1.0, 0.1) - (disc - segment)).abs() < 1e-7);
        // Two elements sharing an edge have no border between them.
        let two = caustics_two_squares();
        let border = Border::of(&two);
        let a = border.disc_area(Vec3::new(1.0, 0.5, 0.0), Vec3::Z, 0.2);
        assert!((a - disc).abs() < 1e-12, "{a}");
    }

    fn caustics_two_squares() -> crate::scene::Object {
        crate::scene::Object::new(
            vec![
                Vec3::ZERO,
                Vec3::X,
                Vec3::new(2.0, 0.0, 0.0),
                Vec3::new(2.0, 1.0, 0.0),
                Vec3::new(1.0, 1.0, 0.0),
                Vec3::Y,
            ],
            [[0u32, 1, 4, 5], [1, 2, 3, 4]],
            Material::receiver(),
        )
        .unwrap()
    }
}
