//! A convex polygon's edges as linear functions of grid coordinates, which decide most points
//! inside or outside with a margin for rounding.

/// A convex triangle's or quad's edges, in a plane with grid coordinates: edge `k`'s signed
/// distance (positive outside) from the point at grid coordinates `(a, b)` is
/// `a * da[k] + b * db[k] + c[k]`, in `f32`. A point farther than `margin` inside every edge is
/// surely inside, one farther than `margin` outside any edge surely outside, whatever the
/// rounding: only the points in between need an exact test. Polygons that are not convex
/// triangles or quads have `margin` infinite (nothing decided). The tracer's first-hit grid and
/// second-hit shortcut decide most rays of a directional light by an element's edges seen along
/// the rays.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Edges {
    da: glam::Vec4,
    db: glam::Vec4,
    c: glam::Vec4,
    margin: f32,
}

impl Edges {
    /// Always tested.
    pub(crate) const NONE: Self = Self {
        da: glam::Vec4::ZERO,
        db: glam::Vec4::ZERO,
        c: glam::Vec4::ZERO,
        margin: f32::INFINITY,
    };

    /// The edges of the polygon `corners` (world units, in the plane across the light, origin at
    /// emission-grid coordinates `(0, 0)`), for grid steps `steps`, decided beyond `margin`.
    #[inline]
    pub(crate) fn new(corners: &[glam::DVec2], steps: [f64; 2], margin: f64) -> Self {
        let k = corners.len();
        if !(3..=4).contains(&k) {
            return Self::NONE;
        }
        let area: f64 = (0..k)
            .map(|i| corners[i].perp_dot(corners[(i + 1) % k]))
            .sum();
        let sign = area.signum();
        let mut edges = Self {
            da: glam::Vec4::ZERO,
            db: glam::Vec4::ZERO,
            // A missing fourth edge: always far inside.
            c: glam::Vec4::splat(f32::MIN),
            margin: 0.0,
        };
        let mut size = 0f64;
        for i in 0..k {
            let (a, b, next) = (corners[i], corners[(i + 1) % k], corners[(i + 2) % k]);
            let e = b - a;
            let len = e.length();
            // Convex, every turn the same way as the area, none flat.
            if !(len > 0.0) || (e.perp_dot(next - b) * sign <= 0.0) {
                return Self::NONE;
            }
            // Outward unit normal, and the distance of `x` outside: `n . (x - a)`.
            let n = glam::DVec2::new(e.y, -e.x) * (sign / len);
            edges.da[i] = (n.x * steps[0]) as f32;
            edges.db[i] = (n.y * steps[1]) as f32;
            edges.c[i] = (-n.dot(a)) as f32;
            size = size.max(a.abs().max_element());
        }
        // The rounding of the coefficients and of the sums, in `f32`, over coordinates up to
        // the corners' magnitude (the rays that matter are within the element's reach).
        edges.margin = (margin + 16.0 * f64::from(f32::EPSILON) * size) as f32;
        if !(edges.margin.is_finite() && (edges.da + edges.db + edges.c).is_finite()) {
            return Self::NONE;
        }
        edges
    }

    /// `true` for [`Edges::NONE`]: no point is ever decided.
    #[inline]
    pub(crate) fn is_none(&self) -> bool {
        self.margin == f32::INFINITY
    }

    /// Whether the point at coordinates `(a, b)` lies farther than the margin outside some edge
    /// (surely outside), and whether farther than it inside every edge (surely inside); neither
    /// for [`Edges::NONE`], nor for anything not finite.
    #[inline(always)]
    pub(crate) fn decide(&self, a: f32, b: f32) -> (bool, bool) {
        let f = self.da * a + self.db * b + self.c;
        (
            f.cmpgt(glam::Vec4::splat(self.margin)).any(),
            f.cmplt(glam::Vec4::splat(-self.margin)).all(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::testing::{convex, depth};
    use glam::DVec2;
    use proptest::prelude::*;

    proptest! {
        /// What the edges decide agrees with the exact depth of the point in the polygon:
        /// "surely inside" only inside, "surely outside" only outside, and every point farther
        /// than the margin (and the rounding) from the polygon's edge lines is decided.
        #[test]
        fn decisions_agree_with_the_exact_depth(
            corners in prop_oneof![convex(3), convex(4)],
            steps in (0.01..2.0f64, 0.01..2.0f64),
            margin in 0.0..0.05f64,
            points in proptest::collection::vec((-6.0..6.0f64, -6.0..6.0f64), 64),
        ) {
            let edges = Edges::new(&corners, [steps.0, steps.1], margin);
            prop_assert!(!edges.is_none());
            for (x, y) in points {
                let (a, b) = ((x / steps.0) as f32, (y / steps.1) as f32);
                // The point the grid coordinates stand for, as f32 rounds them.
                let p = DVec2::new(f64::from(a) * steps.0, f64::from(b) * steps.1);
                let d = depth(&corners, p);
                let (outside, inside) = edges.decide(a, b);
                prop_assert!(!(outside && inside));
                if inside {
                    prop_assert!(d > 0.0, "{p} depth {d} decided inside");
                }
                if outside {
                    prop_assert!(d < 0.0, "{p} depth {d} decided outside");
                }
                let slack = 2.0 * f64::from(edges.margin) + 1e-4;
                if d > slack {
                    prop_assert!(inside, "{p} depth {d} undecided");
                }
                if d < -slack {
                    prop_assert!(outside, "{p} depth {d} undecided");
                }
            }
        }
    }

    #[test]
    fn concave_flat_and_large_polygons_decide_nothing() {
        let square = [DVec2::ZERO, DVec2::X, DVec2::ONE, DVec2::Y];
        assert!(!Edges::new(&square, [1.0, 1.0], 0.0).is_none());
        let dart = [
            DVec2::ZERO,
            DVec2::new(2.0, 1.0),
            DVec2::new(0.0, 2.0),
            DVec2::new(0.5, 1.0),
        ];
        assert!(Edges::new(&dart, [1.0, 1.0], 0.0).is_none());
        let flat = [DVec2::ZERO, DVec2::X, DVec2::new(2.0, 0.0)];
        assert!(Edges::new(&flat, [1.0, 1.0], 0.0).is_none());
        let pentagon = [
            DVec2::ZERO,
            DVec2::X,
            DVec2::new(1.5, 1.0),
            DVec2::ONE,
            DVec2::Y,
        ];
        assert!(Edges::new(&pentagon, [1.0, 1.0], 0.0).is_none());
        assert_eq!(Edges::NONE.decide(0.5, 0.5), (false, false));
        assert_eq!(
            Edges::new(&square, [1.0, 1.0], 0.0).decide(f32::NAN, 0.5),
            (false, false)
        );
    }
}
