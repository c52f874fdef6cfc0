//! The separating-axis test of two convex polygons, with a tolerance.

use glam::DVec2;

/// The box of the points `p` (`lo`, `hi`).
#[inline]
pub(crate) fn extent(p: &[DVec2]) -> (DVec2, DVec2) {
    let (x, y) = (along(p, DVec2::X), along(p, DVec2::Y));
    (DVec2::new(x.0, y.0), DVec2::new(x.1, y.1))
}

/// The unit normal of edge `i` of polygon `p` (zero for a degenerate edge).
fn normal(p: &[DVec2], i: usize) -> DVec2 {
    let e = p[(i + 1) % p.len()] - p[i];
    DVec2::new(e.y, -e.x).normalize_or_zero()
}

/// The extent of the points `p` along `n`.
fn along(p: &[DVec2], n: DVec2) -> (f64, f64) {
    // Plain comparisons (the corners are finite): cheaper than `min` and `max`.
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for c in p {
        let x = n.dot(*c);
        if x < lo {
            lo = x;
        }
        if x > hi {
            hi = x;
        }
    }
    (lo, hi)
}

/// A convex polygon's (of at most four corners) unit edge normals and its extent along each,
/// computed once to test it against many others.
pub(crate) struct Axes {
    normals: [DVec2; 4],
    extents: [(f64, f64); 4],
    count: usize,
}

impl Axes {
    /// The axes of `shape` (its first four corners).
    #[inline]
    pub(crate) fn new(shape: &[DVec2]) -> Self {
        let mut axes = Self {
            normals: [DVec2::ZERO; 4],
            extents: [(0.0, 0.0); 4],
            count: shape.len().min(4),
        };
        for i in 0..axes.count {
            axes.normals[i] = normal(shape, i);
            axes.extents[i] = along(shape, axes.normals[i]);
        }
        axes
    }

    /// `true` if the convex polygon `shape` (whose axes these are) shrunk by three
    /// `tolerance`s and the convex polygon `other` grown by one do not meet: some edge normal of
    /// either (unit) puts `other` at least `tolerance` short of `shape` on one side. Every point
    /// of `shape` shrunk by `m` lies at least `m` past any line supporting `shape`, so that gap
    /// leaves the two a `tolerance` apart. `false` for anything not finite or degenerate.
    #[inline]
    pub(crate) fn separate(&self, shape: &[DVec2], other: &[DVec2], tolerance: f64) -> bool {
        let apart = |(s0, s1): (f64, f64), (o0, o1): (f64, f64)| {
            s0 - o1 >= -tolerance || o0 - s1 >= -tolerance
        };
        let own = (0..self.count).any(|i| {
            let n = self.normals[i];
            n != DVec2::ZERO && apart(self.extents[i], along(other, n))
        });
        own || (0..other.len()).any(|i| {
            let n = normal(other, i);
            n != DVec2::ZERO && apart(along(shape, n), along(other, n))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::{convex, depth, samples};
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn boxes_and_squares() {
        let unit = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)].map(|(x, y)| DVec2::new(x, y));
        assert_eq!(extent(&unit), (DVec2::ZERO, DVec2::ONE));
        let axes = Axes::new(&unit);
        let moved = |d: DVec2| unit.map(|c| c + d);
        assert!(axes.separate(&unit, &moved(DVec2::new(1.5, 0.0)), 0.1));
        // Overlapping by less than the tolerance: separated; by more: not.
        assert!(axes.separate(&unit, &moved(DVec2::new(0.95, 0.0)), 0.1));
        assert!(!axes.separate(&unit, &moved(DVec2::new(0.85, 0.0)), 0.1));
        assert!(!axes.separate(&unit, &moved(DVec2::splat(0.5)), 0.1));
        // A diamond beyond the corner, separated only along its own edge's normal.
        let diamond =
            [(2.0, 1.3), (2.7, 2.0), (2.0, 2.7), (1.3, 2.0)].map(|(x, y)| DVec2::new(x, y));
        assert!(axes.separate(&unit, &diamond, 0.05));
    }

    proptest! {
        /// Sampled against points: polygons that share a point deeper in the two together than
        /// the tolerance are never separated, and separated ones leave every point of `shape`
        /// three tolerances deep at least two tolerances from `other`.
        #[test]
        fn separation_agrees_with_sampled_points(
            shape in convex(4),
            other in prop_oneof![convex(3), convex(4)],
            tolerance in 0.0..0.2f64,
        ) {
            let separated = Axes::new(&shape).separate(&shape, &other, tolerance);
            let (lo, hi) = extent(&[extent(&shape).0, extent(&shape).1, extent(&other).0, extent(&other).1]);
            let points: Vec<DVec2> = samples(lo, hi, 24).collect();
            let deep: Vec<DVec2> = points.iter().copied().filter(|&p| depth(&shape, p) >= 3.0 * tolerance).collect();
            let theirs: Vec<DVec2> = points.iter().copied().filter(|&p| depth(&other, p) >= 0.0).collect();
            if separated {
                for &p in &deep {
                    for &q in &theirs {
                        prop_assert!(p.distance(q) >= 2.0 * tolerance - 1e-9, "{} {}", p, q);
                    }
                }
            }
            if points.iter().any(|&p| {
                let (a, b) = (depth(&shape, p), depth(&other, p));
                a >= 0.0 && b >= 0.0 && a + b > tolerance + 1e-9
            }) {
                prop_assert!(!separated);
            }
        }
    }
}
