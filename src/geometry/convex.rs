//! Whether corners go around a convex polygon: strictly (every turn the same way, none flat), or
//! up to the rounding of `f32` corners.

use glam::{DVec2, DVec3, Vec2, Vec3};

/// The turn at corner `i + 1` of the polygon `p`, going `p[i] -> p[i + 1] -> p[i + 2]` (around
/// it): the cross product of the two edges, positive for a counter-clockwise turn.
#[inline]
pub(crate) fn turn(p: &[DVec2], i: usize) -> f64 {
    let n = p.len();
    let j = if i + 1 == n { 0 } else { i + 1 };
    let l = if j + 1 == n { 0 } else { j + 1 };
    let (a, b, c) = (p[i], p[j], p[l]);
    (b - a).perp_dot(c - b)
}

/// The way (`1` or `-1`) the polygon `p` turns if every turn is that way and none is flat (a
/// strictly convex polygon, winding once for three or four corners); `None` otherwise.
#[inline]
pub(crate) fn strict_orientation(p: &[DVec2]) -> Option<f64> {
    let mut sign = 0f64;
    for i in 0..p.len() {
        let t = turn(p, i);
        if t == 0.0 || (sign != 0.0 && t.signum() != sign) {
            return None;
        }
        sign = t.signum();
    }
    Some(sign)
}

/// `true` if every turn of the quadrilateral `p` is the same way, none flat: convex, and not
/// folded over itself.
#[inline]
pub(crate) fn turns_one_way(p: &[Vec2; 4]) -> bool {
    let turn = |i: usize| {
        let (a, b, c) = (p[i], p[(i + 1) % 4], p[(i + 2) % 4]);
        (b - a).perp_dot(c - b)
    };
    let t = [turn(0), turn(1), turn(2), turn(3)];
    t.iter().all(|&x| x > 0.0) || t.iter().all(|&x| x < 0.0)
}

/// `true` if the (`f32`, in space) corners `c` go around a convex polygon (a triangle repeating
/// its third corner, or a point or segment, included): every turn is the same way, up to
/// rounding.
#[inline]
pub(crate) fn convex_polygon(c: &[Vec3; 4]) -> bool {
    let c = c.map(|v| v.as_dvec3());
    let turns =
        [0, 1, 2, 3].map(|i| (c[(i + 1) % 4] - c[i]).cross(c[(i + 2) % 4] - c[(i + 1) % 4]));
    // The largest turn sets the way; the others' rounding: the corners' (`f32`) rounding times the
    // edges' length, times the largest turn's.
    let way = turns
        .iter()
        .copied()
        .max_by(|a, b| a.length_squared().total_cmp(&b.length_squared()))
        .unwrap_or(DVec3::ZERO);
    let scale = c.iter().fold(0.0f64, |m, v| m.max(v.abs().max_element()));
    let edge = (0..4).fold(0.0f64, |m, i| m.max((c[(i + 1) % 4] - c[i]).length()));
    let tolerance = 16.0 * f64::from(f32::EPSILON) * scale * edge * way.length();
    turns.iter().all(|t| t.dot(way) >= -tolerance)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The oracle: a quadrilateral is strictly convex when, for each edge, the other two corners
    /// lie strictly on one side of its line, the same side for every edge.
    fn convex_by_sides(p: &[DVec2; 4]) -> bool {
        let side = |i: usize, q: DVec2| (p[(i + 1) % 4] - p[i]).perp_dot(q - p[i]);
        let all = |positive: bool| {
            (0..4).all(|i| {
                [2, 3].iter().all(|&k| {
                    let s = side(i, p[(i + k) % 4]);
                    if positive { s > 0.0 } else { s < 0.0 }
                })
            })
        };
        all(true) || all(false)
    }

    fn quad(c: [(f64, f64); 4]) -> [DVec2; 4] {
        c.map(|(x, y)| DVec2::new(x, y))
    }

    #[test]
    fn known_quadrilaterals() {
        let square = quad([(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]);
        let dart = quad([(0.0, 0.0), (2.0, 1.0), (0.0, 2.0), (0.5, 1.0)]);
        let bowtie = quad([(0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0)]);
        let flat = quad([(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (1.0, 1.0)]);
        assert_eq!(strict_orientation(&square), Some(1.0));
        let mut clockwise = square;
        clockwise.reverse();
        assert_eq!(strict_orientation(&clockwise), Some(-1.0));
        for q in [dart, bowtie, flat] {
            assert_eq!(strict_orientation(&q), None, "{q:?}");
            assert!(!turns_one_way(&q.map(|c| c.as_vec2())));
        }
        assert!(turns_one_way(&square.map(|c| c.as_vec2())));
        assert!(turns_one_way(&clockwise.map(|c| c.as_vec2())));
        // In space: a triangle repeating a corner, a segment and a point are convex; the dart is
        // not, in any plane.
        let lift = |q: [DVec2; 4]| q.map(|c| Vec3::new(c.x as f32, 0.3 * c.y as f32, c.y as f32));
        assert!(convex_polygon(&lift(square)));
        assert!(convex_polygon(&lift(quad([
            (0.0, 0.0),
            (1.0, 0.0),
            (0.0, 1.0),
            (0.0, 1.0)
        ]))));
        assert!(convex_polygon(&[Vec3::ZERO, Vec3::X, Vec3::X, Vec3::ZERO]));
        assert!(convex_polygon(&[Vec3::ONE; 4]));
        assert!(!convex_polygon(&lift(dart)));
        assert!(!convex_polygon(&lift(bowtie)));
    }

    proptest! {
        /// The turns agree with the side-of-edge oracle on quadrilaterals in general position.
        #[test]
        fn turns_agree_with_the_sides(c in proptest::array::uniform4((-4.0..4.0f64, -4.0..4.0f64))) {
            let p = c.map(|(x, y)| DVec2::new(x, y));
            // Leave out corners nearly on another edge's line: there rounding decides.
            let near = (0..4).any(|i| (0..4).any(|k| {
                let (a, b) = (p[i], p[(i + 1) % 4]);
                k != i && k != (i + 1) % 4
                    && ((b - a).perp_dot(p[k] - a) / (b - a).length().max(1e-300)).abs() < 1e-3
            }));
            prop_assume!(!near);
            let oracle = convex_by_sides(&p);
            prop_assert_eq!(strict_orientation(&p).is_some(), oracle);
            prop_assert_eq!(turns_one_way(&p.map(|c| c.as_vec2())), oracle);
            // In a tilted plane, in space, the same (these are far from flat).
            let lifted = p.map(|c| Vec3::new(c.x as f32, c.y as f32, (0.5 * c.x - 0.25 * c.y) as f32));
            prop_assert_eq!(convex_polygon(&lifted), oracle);
        }
    }
}
