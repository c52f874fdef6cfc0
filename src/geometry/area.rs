//! The signed area of a polygon.

use glam::DVec2;

/// Twice the signed area of the polygon `p` (the shoelace formula): positive where its corners
/// go counter-clockwise, zero for fewer than three.
#[inline]
pub(crate) fn twice_area(p: &[DVec2]) -> f64 {
    let mut s = 0.0;
    for i in 0..p.len() {
        s += p[i].perp_dot(p[(i + 1) % p.len()]);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn known_shapes() {
        let square = [
            DVec2::new(0.0, 0.0),
            DVec2::new(2.0, 0.0),
            DVec2::new(2.0, 2.0),
            DVec2::new(0.0, 2.0),
        ];
        assert_eq!(twice_area(&square), 8.0);
        let mut clockwise = square;
        clockwise.reverse();
        assert_eq!(twice_area(&clockwise), -8.0);
        // A right triangle of legs 3 and 4, and the same with its third corner repeated.
        let t = [DVec2::ZERO, DVec2::new(3.0, 0.0), DVec2::new(0.0, 4.0)];
        assert_eq!(twice_area(&t), 12.0);
        assert_eq!(twice_area(&[t[0], t[1], t[2], t[2]]), 12.0);
        // An L of three unit squares (concave).
        let l = [
            (0.0, 0.0),
            (2.0, 0.0),
            (2.0, 1.0),
            (1.0, 1.0),
            (1.0, 2.0),
            (0.0, 2.0),
        ]
        .map(|(x, y)| DVec2::new(x, y));
        assert_eq!(twice_area(&l), 6.0);
        assert_eq!(twice_area(&[]), 0.0);
        assert_eq!(twice_area(&t[..2]), 0.0);
    }

    #[test]
    fn regular_polygons_approach_the_circle() {
        for n in [3usize, 4, 6, 64, 1024] {
            let p: Vec<DVec2> = (0..n)
                .map(|i| DVec2::from_angle(i as f64 * std::f64::consts::TAU / n as f64))
                .collect();
            let exact = n as f64 * (std::f64::consts::TAU / n as f64).sin();
            assert!((twice_area(&p) - exact).abs() < 1e-12, "{n}");
        }
    }

    proptest! {
        /// Moving the polygon or starting it at another corner keeps its area; reversing it
        /// flips the sign.
        #[test]
        fn area_is_invariant(
            p in proptest::collection::vec((-10.0..10.0f64, -10.0..10.0f64), 3..9),
            shift in (-5.0..5.0f64, -5.0..5.0f64),
            start in 0usize..9,
        ) {
            let p: Vec<DVec2> = p.into_iter().map(|(x, y)| DVec2::new(x, y)).collect();
            let a = twice_area(&p);
            let tol = 1e-9 * (1.0 + a.abs());
            let mut rotated = p.clone();
            rotated.rotate_left(start % p.len());
            prop_assert!((twice_area(&rotated) - a).abs() < tol);
            let moved: Vec<DVec2> = p.iter().map(|&c| c + DVec2::new(shift.0, shift.1)).collect();
            prop_assert!((twice_area(&moved) - a).abs() < 1e-9 * 400.0);
            let mut reversed = p.clone();
            reversed.reverse();
            prop_assert!((twice_area(&reversed) + a).abs() < tol);
        }

        /// A triangle's area is half the cross product of two of its edges.
        #[test]
        fn triangles_are_half_the_cross_product(
            a in (-10.0..10.0f64, -10.0..10.0f64),
            b in (-10.0..10.0f64, -10.0..10.0f64),
            c in (-10.0..10.0f64, -10.0..10.0f64),
        ) {
            let [a, b, c] = [a, b, c].map(|(x, y)| DVec2::new(x, y));
            let cross = (b - a).perp_dot(c - a);
            prop_assert!((twice_area(&[a, b, c]) - cross).abs() < 1e-9 * 400.0);
        }
    }
}
