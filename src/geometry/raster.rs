//! Exact texel coverage of a polygon, rasterised row by row: the texels a row's strip of the
//! polygon covers whole get their area without clipping, and only those its outline crosses are
//! clipped.
//!
//! The areas are the very bits that clipping every texel gives ([`texel_pieces`]), texel for
//! texel and in the same order, so sums of deposits do not change. A texel is taken whole only
//! where the strip (the polygon clipped to the row, as [`texel_pieces`] clips it) shows that
//! clipping it would leave corners at the texel's four corners alone, whose twice area is
//! exactly `2`:
//!
//! - no corner of the strip lies strictly between the texel's columns, and one on a column line
//!   lies on the row's lower or upper line;
//! - every edge of the strip that reaches over the texel's columns lies on the row's lower or
//!   upper line, exactly one on each;
//! - the strip has at most six corners, so that clipping it keeps every corner.
//!
//! Then every corner the two column clips make is a corner of the texel: an edge on a row line
//! keeps its `y` under interpolation, and an edge ending on a column line ends on it exactly
//! (the interpolation's parameter is `0` or `1` there, and `a + (b - a)` is `b` for coordinates
//! within one row). The shoelace sum of integer corners is exact whatever their order, and the
//! corners walk the texel's outline once. Nothing here asks the polygon to be convex: a strip
//! that does not show it whole is clipped, so a polygon that is not convex (or whose strip
//! rounding bends) is covered exactly, only with fewer texels taken whole. Beams' footprints are
//! convex, and most of their texels away from the outline are taken whole.

use super::clip::{SmallPolygon, cells, slab};

/// Calls `f(column, row, twice_area)` for each texel of rows `rows.0..=rows.1` and columns
/// `0..width` that `poly` overlaps with area, with twice the (unsigned) area of the part of
/// `poly` inside it (texel `(i, j)` covering `[i, i + 1] x [j, j + 1]`): the texels, their order
/// (row by row, column by column) and the areas' bits of `|piece.twice_area()|` over the pieces
/// of [`texel_pieces`](super::clip::texel_pieces) with area. A polygon with a corner that is not
/// finite covers nothing.
pub(crate) fn texel_areas(
    poly: &SmallPolygon,
    width: usize,
    rows: (usize, usize),
    mut f: impl FnMut(usize, usize, f64),
) {
    let (lo, hi) = poly.bounds();
    if !(lo.is_finite() && hi.is_finite()) || width == 0 {
        return;
    }
    let Some(rows) = cells(lo.y, hi.y, (rows.0 as f64, rows.1 as f64)) else {
        return;
    };
    for row in rows {
        let strip = slab(poly, 1, row);
        if strip.corners().len() < 3 {
            continue;
        }
        let (slo, shi) = strip.bounds();
        let Some(cols) = cells(slo.x, shi.x, (0.0, width as f64 - 1.0)) else {
            continue;
        };
        let (whole_from, whole_to) = whole_columns(&strip, row);
        for col in cols {
            if whole_from <= col as f64 && col as f64 <= whole_to {
                // A texel's square: twice its area is exactly 2.
                f(col, row, 2.0);
                continue;
            }
            let piece = slab(&strip, 0, col);
            if piece.corners().len() >= 3 {
                let a = piece.twice_area().abs();
                if a > 0.0 {
                    f(col, row, a);
                }
            }
        }
    }
}

/// The columns `a..=b` (as `f64`, none if `a > b`) whose texels in row `row` the strip `strip`
/// (of that row, as [`slab`] clips it) covers whole by the tests of the module's header: clipping
/// it to one of them leaves exactly the texel's square.
fn whole_columns(strip: &SmallPolygon, row: usize) -> (f64, f64) {
    const NONE: (f64, f64) = (1.0, 0.0);
    let c = strip.corners();
    if c.len() > 6 {
        return NONE;
    }
    let lines = [row as f64, (row + 1) as f64];
    // The columns the edge on each row line reaches over (at most one edge on each).
    let mut spans: [Option<(f64, f64)>; 2] = [None, None];
    // Columns that are not whole: at most a corner's and an edge's range per corner.
    let mut blocked = [(0.0, 0.0); 12];
    let mut n = 0;
    for (i, &p) in c.iter().enumerate() {
        let q = c[if i + 1 == c.len() { 0 } else { i + 1 }];
        if p.x.fract() != 0.0 {
            // Strictly between two column lines: the texel between them is cut.
            blocked[n] = (p.x.floor(), p.x.floor());
            n += 1;
        } else if !lines.contains(&p.y) {
            // On a column line, off the row's lines: both texels beside it are cut.
            blocked[n] = (p.x - 1.0, p.x);
            n += 1;
        }
        let (u, v) = (p.x.min(q.x), p.x.max(q.x));
        match lines.iter().position(|&y| p.y == y && q.y == y) {
            Some(k) => {
                let span = (u.ceil(), v.floor() - 1.0);
                if span.0 <= span.1 {
                    if spans[k].is_some() {
                        return NONE;
                    }
                    spans[k] = Some(span);
                }
            }
            None => {
                // Any other edge cuts each texel whose open columns it meets.
                let range = (u.floor(), v.ceil() - 1.0);
                if range.0 <= range.1 {
                    blocked[n] = range;
                    n += 1;
                }
            }
        }
    }
    let [Some(bottom), Some(top)] = spans else {
        return NONE;
    };
    let (mut a, mut b) = (bottom.0.max(top.0), bottom.1.min(top.1));
    for &(lo, hi) in &blocked[..n] {
        if hi < a || lo > b {
            continue;
        }
        // Keep the larger part beside the blocked columns (any part of them is whole).
        if lo - a >= b - hi {
            b = lo - 1.0;
        } else {
            a = hi + 1.0;
        }
    }
    (a, b)
}

#[cfg(test)]
mod tests {
    use super::super::clip::texel_pieces;
    use super::super::testing::convex;
    use super::*;
    use glam::DVec2;
    use proptest::prelude::*;

    /// The texels, with their twice areas' bits, that clipping every texel gives.
    fn by_clipping(
        poly: &SmallPolygon,
        width: usize,
        rows: (usize, usize),
    ) -> Vec<(usize, usize, u64)> {
        let mut out = Vec::new();
        texel_pieces(poly, width, rows, |i, j, piece| {
            let a = piece.twice_area().abs();
            if a > 0.0 {
                out.push((i, j, a.to_bits()));
            }
        });
        out
    }

    fn rasterised(
        poly: &SmallPolygon,
        width: usize,
        rows: (usize, usize),
    ) -> Vec<(usize, usize, u64)> {
        let mut out = Vec::new();
        texel_areas(poly, width, rows, |i, j, a| out.push((i, j, a.to_bits())));
        out
    }

    /// How many texels `texel_areas` takes whole (twice area exactly 2).
    fn whole(poly: &SmallPolygon, width: usize, rows: (usize, usize)) -> usize {
        rasterised(poly, width, rows)
            .iter()
            .filter(|t| t.2 == 2f64.to_bits())
            .count()
    }

    #[test]
    fn aligned_rectangles_are_whole_inside() {
        let rect = |x0: f64, y0: f64, x1: f64, y1: f64| {
            SmallPolygon::new(
                &[(x0, y0), (x1, y0), (x1, y1), (x0, y1)].map(|(x, y)| DVec2::new(x, y)),
            )
        };
        // On texel lines: every texel whole, none clipped, as clipping gives them.
        let r = rect(2.0, 3.0, 6.0, 7.0);
        assert_eq!(rasterised(&r, 16, (0, 15)), by_clipping(&r, 16, (0, 15)));
        assert_eq!(whole(&r, 16, (0, 15)), 16);
        // Off the lines: the inner 3 x 3 whole, the ring clipped.
        let r = rect(1.5, 1.5, 5.5, 5.5);
        assert_eq!(rasterised(&r, 16, (0, 15)), by_clipping(&r, 16, (0, 15)));
        assert_eq!(whole(&r, 16, (0, 15)), 9);
        // Clockwise, partly off the texture on the left, a band of rows.
        let mut c = rect(-2.5, 0.25, 3.0, 9.75).corners().to_vec();
        c.reverse();
        let r = SmallPolygon::new(&c);
        assert_eq!(rasterised(&r, 8, (4, 7)), by_clipping(&r, 8, (4, 7)));
        assert_eq!(whole(&r, 8, (4, 7)), 12);
    }

    #[test]
    fn a_corner_on_a_texel_corner() {
        // A slanted edge through the corner (2, 2) of the texel (2, 1), which it leaves whole,
        // and a triangle repeating its third corner.
        let c = [(1.0, 0.0), (6.0, 0.0), (6.0, 4.0), (2.0, 2.0)].map(|(x, y)| DVec2::new(x, y));
        let p = SmallPolygon::new(&[c[0], c[1], c[2], c[3]]);
        assert_eq!(rasterised(&p, 8, (0, 7)), by_clipping(&p, 8, (0, 7)));
        let t = SmallPolygon::new(&[c[0], c[1], c[2], c[2]]);
        assert_eq!(rasterised(&t, 8, (0, 7)), by_clipping(&t, 8, (0, 7)));
        assert!(whole(&t, 8, (0, 7)) >= 6);
    }

    proptest! {
        /// Convex polygons scaled to cover up to hundreds of texels, anywhere over and off a small
        /// texture, and snapped to texel lines in part: the texels and twice areas that
        /// clipping gives, bit for bit.
        #[test]
        fn the_areas_of_clipping(
            c in prop_oneof![convex(3), convex(4)],
            scale in prop_oneof![Just(0.3), 1.0..12.0f64],
            snap in 0usize..3,
            rows in (0usize..24, 0usize..24),
        ) {
            let c: Vec<DVec2> = c
                .iter()
                .map(|&p| {
                    let p = p * scale + DVec2::splat(8.0);
                    let p = p.as_vec2().as_dvec2();
                    // Snapped to halves or whole texels: edges along texel lines.
                    match snap {
                        1 => (p * 2.0).round() / 2.0,
                        2 => p.round(),
                        _ => p,
                    }
                })
                .collect();
            let poly = SmallPolygon::new(&c);
            let rows = (rows.0.min(rows.1), rows.0.max(rows.1));
            prop_assert_eq!(rasterised(&poly, 20, rows), by_clipping(&poly, 20, rows));
        }
    }
}
