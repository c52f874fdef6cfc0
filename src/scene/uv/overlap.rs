//! Overlapping charts: two triangles whose images in texture space share an area.

use glam::DVec2;
use rayon::prelude::*;

use super::{Triangle, UvMapping, cell_of, uv_box};

/// Images closer than this to merely touching (in texture units, a few `f32` steps at 1) do not
/// overlap: triangles of one chart share edges and corners, up to the rounding of coordinates
/// written in `f32` by a modeller or exporter.
const TOUCHING: f64 = 4.0 * f32::EPSILON as f64;

impl UvMapping {
    /// The elements of the first two triangles (in the grid's order) whose images overlap, if
    /// any: each pair of triangles is tested once, in the cell holding the lower corner of their
    /// boxes' intersection.
    pub(super) fn first_overlap(&self) -> Option<(u32, u32)> {
        let grid = self.grid;
        (0..grid * grid).into_par_iter().find_map_first(|c| {
            let items = &self.cell_items[self.cell_start[c]..self.cell_start[c + 1]];
            for (i, &a) in items.iter().enumerate() {
                let ta = &self.triangles[a as usize];
                let (alo, ahi) = uv_box(ta);
                for &b in &items[i + 1..] {
                    let tb = &self.triangles[b as usize];
                    let (blo, bhi) = uv_box(tb);
                    let (lo, hi) = (alo.max(blo), ahi.min(bhi));
                    if lo.x >= hi.x || lo.y >= hi.y {
                        continue;
                    }
                    let (x, y) = cell_of(lo, grid);
                    if y * grid + x != c {
                        continue;
                    }
                    if overlap(ta, tb) {
                        return Some((ta.element, tb.element));
                    }
                }
            }
            None
        })
    }
}

/// Whether two triangles' images in texture space share more than an edge or a corner: no
/// edge of either separates them (the separating-axis test), beyond [`TOUCHING`].
fn overlap(a: &Triangle, b: &Triangle) -> bool {
    let pa = a.uv.map(|p| p.as_dvec2());
    let pb = b.uv.map(|p| p.as_dvec2());
    let separated_by = |edge: DVec2| {
        let n = edge.perp().normalize_or_zero();
        if n == DVec2::ZERO {
            return false;
        }
        let span = |p: &[DVec2; 3]| {
            p.iter()
                .map(|&q| q.dot(n))
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), d| {
                    (lo.min(d), hi.max(d))
                })
        };
        let ((alo, ahi), (blo, bhi)) = (span(&pa), span(&pb));
        ahi <= blo + TOUCHING || bhi <= alo + TOUCHING
    };
    let edges = |p: &[DVec2; 3]| [p[1] - p[0], p[2] - p[1], p[0] - p[2]];
    !edges(&pa).into_iter().chain(edges(&pb)).any(separated_by)
}
