//! Exact texel coverage of a polygon, rasterised row by row: the texels a row's strip of the
//! polygon covers whole get their area without clipping, and only those its outline crosses are
//! clipped, by Sutherland-Hodgman stages fed corner by corner (no polygon is stored between the
//! two column clips, and twice the area is summed as the corners come).
//!
//! The areas are the very bits that clipping every texel gives
//! ([`texel_pieces`](super::clip::texel_pieces)), texel for texel and in the same order, so sums
//! of deposits do not change. A texel is taken whole only where the strip (the polygon clipped
//! to the row, as `texel_pieces` clips it) shows that clipping it would leave corners at the
//! texel's four corners alone, whose twice area is exactly `2`:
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
//! convex, and their texels away from the outline are taken whole.

use glam::DVec2;

use super::clip::{SmallPolygon, cells, floor, texel_rows};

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
    let Some(rows) = texel_rows(poly, width, rows) else {
        return;
    };
    for row in rows {
        let (y0, y1) = (row as f64, (row + 1) as f64);
        let mut strip = Corners::EMPTY;
        slab::<_, 1>(poly.corners(), y0, y1, &mut strip);
        let strip = strip.corners();
        if strip.len() < 3 {
            continue;
        }
        let (slo, shi) = strip
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), c| {
                (lo.min(c.x), hi.max(c.x))
            });
        let Some(cols) = cells(slo, shi, (0.0, width as f64 - 1.0)) else {
            continue;
        };
        // A whole texel needs a column's width between two column lines within the strip.
        let (whole_from, whole_to) = if -floor(-slo) + 1.0 <= shi {
            whole_columns(strip, row)
        } else {
            (1.0, 0.0)
        };
        for col in cols {
            if whole_from <= col as f64 && col as f64 <= whole_to {
                // A texel's square: twice its area is exactly 2.
                f(col, row, 2.0);
                continue;
            }
            let (x0, x1) = (col as f64, (col + 1) as f64);
            let mut area = Shoelace::EMPTY;
            // A clip keeping every corner passes them on as they are, so it is left out.
            match (slo >= x0, shi <= x1) {
                (true, true) => strip.iter().for_each(|&p| area.put(p)),
                (true, false) => clip::<_, 0, false>(strip, x1, &mut area),
                (false, true) => clip::<_, 0, true>(strip, x0, &mut area),
                (false, false) => slab::<_, 0>(strip, x0, x1, &mut area),
            }
            let sum = area.twice_area();
            if area.n >= 3 && sum.abs() > 0.0 {
                f(col, row, sum.abs());
            }
        }
    }
}

/// Where a clip passes its corners, one by one as it makes them.
trait Sink {
    fn put(&mut self, p: DVec2);
}

impl<S: Sink> Sink for &mut S {
    #[inline]
    fn put(&mut self, p: DVec2) {
        (**self).put(p);
    }
}

/// `p[AXIS] >= at` (`ABOVE`) or `p[AXIS] <= at`.
#[inline]
fn inside<const AXIS: usize, const ABOVE: bool>(p: DVec2, at: f64) -> bool {
    if ABOVE { p[AXIS] >= at } else { p[AXIS] <= at }
}

/// The crossing of the edge `a -> b` with the line `p[AXIS] = at`, on it exactly.
#[inline]
fn crossing<const AXIS: usize>(a: DVec2, b: DVec2, at: f64) -> DVec2 {
    let t = (at - a[AXIS]) / (b[AXIS] - a[AXIS]);
    let mut q = a + (b - a) * t;
    q[AXIS] = at;
    q
}

/// The polygon `c` clipped by the line `p[AXIS] = at`, keeping the side [`inside`] says: the
/// corners of [`SmallPolygon::clip_axis`], the same bits in the same order and as many (at most
/// [`SmallPolygon::CAPACITY`]), passed to `out`.
#[inline]
fn clip<S: Sink, const AXIS: usize, const ABOVE: bool>(c: &[DVec2], at: f64, out: &mut S) {
    let Some(&first) = c.first() else {
        return;
    };
    let mut made = 0;
    let mut make = |p: DVec2| {
        if made < SmallPolygon::CAPACITY {
            made += 1;
            out.put(p);
        }
    };
    let (mut a, mut ia) = (first, inside::<AXIS, ABOVE>(first, at));
    for i in 1..=c.len() {
        let b = if i == c.len() { first } else { c[i] };
        let ib = inside::<AXIS, ABOVE>(b, at);
        if ia {
            make(a);
        }
        if ia != ib {
            make(crossing::<AXIS>(a, b, at));
        }
        (a, ia) = (b, ib);
    }
}

/// The polygon `c` clipped to `lo <= p[AXIS] <= hi`, by `lo` first, as
/// [`slab`](super::clip::slab) clips it: its corners passed to `out`.
#[inline]
fn slab<S: Sink, const AXIS: usize>(c: &[DVec2], lo: f64, hi: f64, out: &mut S) {
    let mut below = Clip::<_, AXIS, false>::new(hi, out);
    clip::<_, AXIS, true>(c, lo, &mut below);
    below.close();
}

/// [`clip`] fed corner by corner, passing its corners on to `next` as it makes them, and its
/// closing edge at [`Clip::close`].
struct Clip<S, const AXIS: usize, const ABOVE: bool> {
    at: f64,
    /// Corners fed so far, the first and the last of them with their sides.
    fed: usize,
    first: (DVec2, bool),
    last: (DVec2, bool),
    /// Corners passed on so far.
    made: usize,
    next: S,
}

impl<S: Sink, const AXIS: usize, const ABOVE: bool> Clip<S, AXIS, ABOVE> {
    #[inline]
    fn new(at: f64, next: S) -> Self {
        Self {
            at,
            fed: 0,
            first: (DVec2::ZERO, false),
            last: (DVec2::ZERO, false),
            made: 0,
            next,
        }
    }

    /// The edge `a -> b`: `a` if kept, then the edge's crossing of the line.
    #[inline]
    fn edge(&mut self, (a, ia): (DVec2, bool), (b, ib): (DVec2, bool)) {
        if ia {
            self.make(a);
        }
        if ia != ib {
            self.make(crossing::<AXIS>(a, b, self.at));
        }
    }

    #[inline]
    fn make(&mut self, p: DVec2) {
        if self.made < SmallPolygon::CAPACITY {
            self.made += 1;
            self.next.put(p);
        }
    }

    /// The closing edge, from the last corner to the first.
    #[inline]
    fn close(mut self) {
        if self.fed > 0 {
            self.edge(self.last, self.first);
        }
    }
}

impl<S: Sink, const AXIS: usize, const ABOVE: bool> Sink for Clip<S, AXIS, ABOVE> {
    #[inline]
    fn put(&mut self, p: DVec2) {
        let p = (p, inside::<AXIS, ABOVE>(p, self.at));
        if self.fed == 0 {
            self.first = p;
        } else {
            self.edge(self.last, p);
        }
        self.last = p;
        self.fed += 1;
    }
}

/// The corners of a clipped polygon, kept.
struct Corners {
    n: usize,
    p: [DVec2; SmallPolygon::CAPACITY],
}

impl Corners {
    const EMPTY: Self = Self {
        n: 0,
        p: [DVec2::ZERO; SmallPolygon::CAPACITY],
    };

    fn corners(&self) -> &[DVec2] {
        &self.p[..self.n]
    }
}

impl Sink for Corners {
    #[inline]
    fn put(&mut self, p: DVec2) {
        // The clip before passes at most `CAPACITY` corners.
        if let Some(slot) = self.p.get_mut(self.n) {
            *slot = p;
            self.n += 1;
        }
    }
}

/// Twice the signed area of a clipped polygon, summed as its corners come in the order of
/// [`twice_area`](super::area::twice_area) (the same bits), and their number.
struct Shoelace {
    n: usize,
    first: DVec2,
    last: DVec2,
    sum: f64,
}

impl Shoelace {
    const EMPTY: Self = Self {
        n: 0,
        first: DVec2::ZERO,
        last: DVec2::ZERO,
        sum: 0.0,
    };

    /// The sum, closed by the edge from the last corner to the first.
    #[inline]
    fn twice_area(&self) -> f64 {
        if self.n > 0 {
            self.sum + self.last.perp_dot(self.first)
        } else {
            self.sum
        }
    }
}

impl Sink for Shoelace {
    #[inline]
    fn put(&mut self, p: DVec2) {
        if self.n == 0 {
            self.first = p;
        } else {
            self.sum += self.last.perp_dot(p);
        }
        self.last = p;
        self.n += 1;
    }
}

/// The columns `a..=b` (as `f64`, none if `a > b`) whose texels in row `row` the strip `c`
/// (the polygon's corners clipped to that row) covers whole by the tests of the module's header:
/// clipping it to one of them leaves exactly the texel's square.
fn whole_columns(c: &[DVec2], row: usize) -> (f64, f64) {
    const NONE: (f64, f64) = (1.0, 0.0);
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
        let below = floor(p.x);
        if below != p.x {
            // Strictly between two column lines: the texel between them is cut.
            blocked[n] = (below, below);
            n += 1;
        } else if !lines.contains(&p.y) {
            // On a column line, off the row's lines: both texels beside it are cut.
            blocked[n] = (p.x - 1.0, p.x);
            n += 1;
        }
        let (u, v) = (p.x.min(q.x), p.x.max(q.x));
        match lines.iter().position(|&y| p.y == y && q.y == y) {
            Some(k) => {
                let span = (-floor(-u), floor(v) - 1.0);
                if span.0 <= span.1 {
                    if spans[k].is_some() {
                        return NONE;
                    }
                    spans[k] = Some(span);
                }
            }
            None => {
                // Any other edge cuts each texel whose open columns it meets.
                let range = (floor(u), -floor(-v) - 1.0);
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

    /// Texels and the bits of their twice areas.
    type Texels = Vec<(usize, usize, u64)>;

    /// The texels, with their twice areas' bits, that clipping every texel gives.
    fn by_clipping(poly: &SmallPolygon, width: usize, rows: (usize, usize)) -> Texels {
        let mut out = Vec::new();
        texel_pieces(poly, width, rows, |i, j, piece| {
            let a = piece.twice_area().abs();
            if a > 0.0 {
                out.push((i, j, a.to_bits()));
            }
        });
        out
    }

    /// The texels, with their twice areas' bits, that [`texel_areas`] gives.
    fn rasterised(poly: &SmallPolygon, width: usize, rows: (usize, usize)) -> Texels {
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
