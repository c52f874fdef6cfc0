//! Polygons cut into triangles: ear clipping in a plane (an element's, or its projection along a light),
//! so concave elements and corners on a straight side are cut into triangles that lie inside the
//! element and have an area.

use glam::DVec2;

/// Triangles `(a, b, c)` (indices into `corners`) covering the simple polygon `corners` (its
/// projection onto its element's plane, either orientation), each of positive area: ears cut in
/// turn, the first ear from the start each time, so a convex polygon gets the fan
/// `(0, k, k + 1)`. Corners on a straight side (no turn) are dropped, as they enclose nothing; a
/// polygon that no ear can be cut from (self-intersecting) keeps the fan of what is left.
pub(crate) fn triangulate(corners: &[DVec2]) -> Vec<[usize; 3]> {
    let twice: f64 = (0..corners.len())
        .map(|i| corners[i].perp_dot(corners[(i + 1) % corners.len()]))
        .sum();
    let side = if twice < 0.0 { -1.0 } else { 1.0 };
    let mut left: Vec<usize> = (0..corners.len()).collect();
    let mut out = Vec::with_capacity(corners.len().saturating_sub(2));
    let turn = |a: usize, b: usize, c: usize| {
        (corners[b] - corners[a]).perp_dot(corners[c] - corners[a]) * side
    };
    while left.len() > 3 {
        let n = left.len();
        let mut cut = None;
        // From the second corner on, so that a convex polygon is cut into the fan of corner 0.
        for k in (1..n).chain([0]) {
            let (a, b, c) = (left[(k + n - 1) % n], left[k], left[(k + 1) % n]);
            let t = turn(a, b, c);
            if t == 0.0 {
                // A corner on a straight side: dropped, nothing cut.
                cut = Some((k, None));
                break;
            }
            if t < 0.0 {
                continue; // a reflex corner
            }
            // An ear: no other corner inside or on the triangle (a, b, c).
            let blocked = left.iter().any(|&p| {
                p != a
                    && p != b
                    && p != c
                    && turn(a, b, p) >= 0.0
                    && turn(b, c, p) >= 0.0
                    && turn(c, a, p) >= 0.0
            });
            if !blocked {
                cut = Some((k, Some([a, b, c])));
                break;
            }
        }
        match cut {
            Some((k, triangle)) => {
                out.extend(triangle);
                left.remove(k);
            }
            None => break,
        }
    }
    if left.len() >= 3 {
        for k in 1..left.len() - 1 {
            let (a, b, c) = (left[0], left[k], left[k + 1]);
            if turn(a, b, c) != 0.0 {
                out.push([a, b, c]);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn area(corners: &[DVec2], tris: &[[usize; 3]]) -> f64 {
        tris.iter()
            .map(|t| {
                0.5 * (corners[t[1]] - corners[t[0]])
                    .perp_dot(corners[t[2]] - corners[t[0]])
                    .abs()
            })
            .sum()
    }

    #[test]
    fn a_convex_polygon_gets_its_fan() {
        let square = [DVec2::ZERO, DVec2::X, DVec2::ONE, DVec2::Y];
        assert_eq!(triangulate(&square), vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn concave_and_collinear_polygons_are_cut_inside_them() {
        // An L of area 3, from every starting corner.
        let l = [(0., 0.), (2., 0.), (2., 1.), (1., 1.), (1., 2.), (0., 2.)]
            .map(|(x, y)| DVec2::new(x, y));
        for start in 0..l.len() {
            let turned: Vec<DVec2> = (0..l.len()).map(|i| l[(i + start) % l.len()]).collect();
            let tris = triangulate(&turned);
            assert!((area(&turned, &tris) - 3.0).abs() < 1e-12, "start {start}");
            assert!(tris.iter().all(|tr| area(&turned, &[*tr]) > 0.0));
        }
        // A rectangle with a corner on its side (a T-junction), from every start.
        let t = [(0., 0.), (1., 0.), (2., 0.), (2., 1.), (0., 1.)].map(|(x, y)| DVec2::new(x, y));
        for start in 0..t.len() {
            let turned: Vec<DVec2> = (0..t.len()).map(|i| t[(i + start) % t.len()]).collect();
            let tris = triangulate(&turned);
            assert!((area(&turned, &tris) - 2.0).abs() < 1e-12, "start {start}");
            assert!(tris.iter().all(|tr| area(&turned, &[*tr]) > 0.0));
        }
    }
}
