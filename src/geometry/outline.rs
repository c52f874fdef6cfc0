//! Whether a point lies on a polygon's outline, up to the rounding of `f32` coordinates.

use glam::Vec2;

/// `true` if `p` lies within rounding (64 `f32` epsilons of the largest coordinate) of an edge of
/// `polygon`: with a crossing-count test for the inside, a point inside the polygon or on its
/// outline as far as `f32` can tell.
#[inline]
pub(crate) fn near_outline(p: Vec2, polygon: &[Vec2]) -> bool {
    let scale = polygon
        .iter()
        .fold(p.abs().max_element(), |m, c| m.max(c.abs().max_element()));
    let tolerance = 64.0 * f32::EPSILON * scale.max(f32::MIN_POSITIVE);
    (0..polygon.len()).any(|i| {
        let (a, b) = (polygon[i], polygon[(i + 1) % polygon.len()]);
        let ab = b - a;
        let t = ((p - a).dot(ab) / ab.length_squared().max(f32::MIN_POSITIVE)).clamp(0.0, 1.0);
        (a + ab * t).distance(p) <= tolerance
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn corners_and_edges_are_on_it() {
        let square = [Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y];
        for p in square {
            assert!(near_outline(p, &square));
        }
        assert!(near_outline(Vec2::new(0.5, 0.0), &square));
        assert!(near_outline(Vec2::new(1.0, 0.3), &square));
        assert!(near_outline(Vec2::new(0.5, -1e-7), &square));
        assert!(!near_outline(Vec2::new(0.5, 0.5), &square));
        assert!(!near_outline(Vec2::new(0.5, -1e-3), &square));
        assert!(!near_outline(Vec2::ZERO, &[]));
        // A degenerate edge (a repeated corner) is its point.
        assert!(near_outline(Vec2::ONE, &[Vec2::ONE, Vec2::ONE]));
    }

    proptest! {
        /// Points on an edge are on the outline; points farther than a thousandth of the size
        /// from every edge are not.
        #[test]
        fn points_on_edges_and_far_from_them(
            c in proptest::collection::vec((-100.0..100.0f32, -100.0..100.0f32), 3..7),
            edge in 0usize..7,
            t in 0.0..=1.0f32,
            q in (-100.0..100.0f32, -100.0..100.0f32),
        ) {
            let c: Vec<Vec2> = c.into_iter().map(Vec2::from).collect();
            let (a, b) = (c[edge % c.len()], c[(edge + 1) % c.len()]);
            prop_assert!(near_outline(a + (b - a) * t, &c));
            let q = Vec2::from(q);
            let distance = (0..c.len())
                .map(|i| {
                    let (a, b) = (c[i].as_dvec2(), c[(i + 1) % c.len()].as_dvec2());
                    let ab = b - a;
                    let s = ((q.as_dvec2() - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
                    (a + ab * s).distance(q.as_dvec2())
                })
                .fold(f64::INFINITY, f64::min);
            if distance > 0.1 {
                prop_assert!(!near_outline(q, &c));
            }
        }
    }
}
