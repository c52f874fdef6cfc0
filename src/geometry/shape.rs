//! A convex polygon grown by a margin (its Minkowski sum with a square), for listing the cells of
//! a grid it may overlap: its extent within a band of rows, and its separating-axis test against
//! a rectangle.

use glam::DVec2;

use super::convex::strict_orientation;

/// The corner after corner `i` of a polygon of `k` corners: `(i + 1) % k` without a division.
#[inline(always)]
fn next(i: usize, k: usize) -> usize {
    if i + 1 == k { 0 } else { i + 1 }
}

/// A convex polygon of three or four corners grown by `margin`, or a shape that meets every
/// rectangle (for a polygon that is not convex, or flat, or has more corners), which keeps every
/// cell.
pub(crate) struct Shape {
    /// Each edge's start corner and outward normal, and the number of edges.
    edges: Option<([(DVec2, DVec2); 4], usize)>,
    /// The growth of the polygon.
    margin: f64,
}

impl Shape {
    /// The shape that meets every rectangle.
    #[inline]
    pub(crate) fn everything(margin: f64) -> Self {
        Self {
            edges: None,
            margin,
        }
    }

    /// The polygon of corners `c` (three or four) grown by `margin`, or a shape that meets
    /// every rectangle if it is not convex, or flat.
    #[inline]
    pub(crate) fn polygon(c: &[DVec2], margin: f64) -> Self {
        let k = c.len();
        if !(3..=4).contains(&k) {
            return Self::everything(margin);
        }
        // Convex with every turn the same way (and none flat), else no filtering.
        let Some(sign) = strict_orientation(c) else {
            return Self::everything(margin);
        };
        let mut edges = [(DVec2::ZERO, DVec2::ZERO); 4];
        for i in 0..k {
            let (a, b) = (c[i], c[next(i, k)]);
            // Outward normal of edge a -> b.
            let e = b - a;
            edges[i] = (a, DVec2::new(e.y, -e.x) * sign);
        }
        Self {
            edges: Some((edges, k)),
            margin,
        }
    }

    /// The extent along the first axis of the polygon grown by `margin` (a square's Minkowski
    /// sum) within the band `y0 <= y <= y1`, or `None` if it misses the band; everything for a
    /// shape that keeps every cell.
    #[inline]
    pub(crate) fn row_span(&self, y0: f64, y1: f64) -> Option<(f64, f64)> {
        let Some((edges, k)) = &self.edges else {
            return Some((f64::NEG_INFINITY, f64::INFINITY));
        };
        let m = self.margin;
        let (y0, y1) = (y0 - m, y1 + m);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        // The polygon is convex: its part within the band reaches farthest on its boundary, so
        // the extent is that of its edges clipped to the band.
        for i in 0..*k {
            let (a, b) = (edges[i].0, edges[next(i, *k)].0);
            // Plain comparisons (the corners are finite): cheaper than `min` and `max`.
            let (ya, yb) = if a.y < b.y { (a.y, b.y) } else { (b.y, a.y) };
            let c0 = if ya > y0 { ya } else { y0 };
            let c1 = if yb < y1 { yb } else { y1 };
            if c0 > c1 {
                continue;
            }
            let xs = if a.y == b.y {
                [a.x, b.x]
            } else {
                [c0, c1].map(|y| a.x + (b.x - a.x) * ((y - a.y) / (b.y - a.y)))
            };
            for x in xs {
                if x < lo {
                    lo = x;
                }
                if x > hi {
                    hi = x;
                }
            }
        }
        (lo <= hi).then_some((lo - m, hi + m))
    }

    /// `false` only if the polygon grown by `margin` (a square's Minkowski sum) misses the
    /// rectangle `[x0, y0, x1, y1]`: some edge's line has the whole rectangle strictly outside.
    #[cfg(test)]
    fn meets(&self, [x0, y0, x1, y1]: [f64; 4]) -> bool {
        let Some((edges, k)) = &self.edges else {
            return true;
        };
        let m = self.margin;
        let (x0, y0, x1, y1) = (x0 - m, y0 - m, x1 + m, y1 + m);
        for &(a, n) in &edges[..*k] {
            // The rectangle's corner furthest inside.
            let x = if n.x > 0.0 { x0 } else { x1 };
            let y = if n.y > 0.0 { y0 } else { y1 };
            if n.x * (x - a.x) + n.y * (y - a.y) > 0.0 {
                return false;
            }
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::{convex, depth, samples};
    use super::*;
    use proptest::prelude::*;

    /// The rows' extents hold every rectangle the grown polygon meets (the separating-axis test),
    /// for random triangles and quads, so a grid's build lists every cell a hit needs.
    #[test]
    fn row_spans_hold_every_rectangle_the_shape_meets() {
        let mut seed = 7u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for case in 0..400 {
            let k = 3 + case % 2;
            let centre = DVec2::new(next() * 4.0, next() * 4.0);
            // A convex polygon: corners at increasing angles.
            let mut angles: Vec<f64> = (0..k).map(|_| next() * std::f64::consts::TAU).collect();
            angles.sort_by(f64::total_cmp);
            let corners: Vec<DVec2> = angles
                .iter()
                .map(|a| centre + DVec2::new(a.cos(), a.sin()) * (0.2 + next()))
                .collect();
            let margin = 0.05 * next();
            let shape = Shape::polygon(&corners, margin);
            let (lo, hi) = corners
                .iter()
                .fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |(lo, hi), &c| {
                    (lo.min(c), hi.max(c))
                });
            for _ in 0..40 {
                let (x0, y0) = (next() * 6.0 - 1.0, next() * 6.0 - 1.0);
                let (x1, y1) = (x0 + 0.3 * next(), y0 + 0.3 * next());
                // The edges' separating axes, and the axes' (the build's box range).
                let boxed = x0 <= hi.x + margin
                    && lo.x - margin <= x1
                    && y0 <= hi.y + margin
                    && lo.y - margin <= y1;
                if boxed && shape.meets([x0, y0, x1, y1]) {
                    let span = shape.row_span(y0, y1);
                    assert!(
                        span.is_some_and(|(lo, hi)| lo <= x1 + 1e-12 && x0 - 1e-12 <= hi),
                        "case {case}: [{x0}, {x1}] x [{y0}, {y1}] outside {span:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn shapes_that_keep_everything() {
        let dart = [(0.0, 0.0), (2.0, 1.0), (0.0, 2.0), (0.5, 1.0)].map(|(x, y)| DVec2::new(x, y));
        let flat = [DVec2::ZERO, DVec2::X, DVec2::X * 2.0];
        for shape in [
            Shape::polygon(&dart, 0.0),
            Shape::polygon(&flat, 0.0),
            Shape::polygon(&[DVec2::ZERO, DVec2::X], 0.0),
            Shape::everything(0.1),
        ] {
            assert!(shape.meets([100.0, 100.0, 101.0, 101.0]));
            assert_eq!(
                shape.row_span(100.0, 101.0),
                Some((f64::NEG_INFINITY, f64::INFINITY))
            );
        }
    }

    proptest! {
        /// Sampled points of the grown polygon (a point of the polygon plus one of the square)
        /// in a rectangle mean the shape meets it; in a band of rows, they lie in its span.
        #[test]
        fn sampled_points_are_met_and_spanned(
            c in prop_oneof![convex(3), convex(4)],
            margin in 0.0..0.3f64,
            rect in (-4.0..4.0f64, -4.0..4.0f64, 0.0..1.5f64, 0.0..1.5f64),
            offset in (-1.0..=1.0f64, -1.0..=1.0f64),
        ) {
            let shape = Shape::polygon(&c, margin);
            let (x0, y0, x1, y1) = (rect.0, rect.1, rect.0 + rect.2, rect.1 + rect.3);
            let span = shape.row_span(y0, y1);
            let lo = c.iter().fold(DVec2::INFINITY, |m, &p| m.min(p));
            let hi = c.iter().fold(DVec2::NEG_INFINITY, |m, &p| m.max(p));
            let mut inside = false;
            for p in samples(lo, hi, 32).filter(|&p| depth(&c, p) >= 0.0) {
                let q = p + DVec2::new(offset.0, offset.1) * margin;
                if (x0..=x1).contains(&q.x) && (y0..=y1).contains(&q.y) {
                    inside = true;
                }
                if (y0..=y1).contains(&q.y) {
                    prop_assert!(span.is_some_and(|(a, b)| a - 1e-12 <= q.x && q.x <= b + 1e-12), "{} {:?}", q, span);
                }
            }
            if inside {
                prop_assert!(shape.meets([x0, y0, x1, y1]));
            }
        }
    }
}
