//! Clipping polygons by half-planes (Sutherland-Hodgman): a polygon by a convex polygon's edges,
//! and a small polygon by axis-aligned lines.
//!
//! The two are kept apart on purpose: the axis-aligned clip puts the new corners exactly on the
//! line (their clipped coordinate is the line's), which a rasteriser cutting a polygon into
//! texels relies on, while the general clip computes every coordinate of a new corner from the
//! edge's two sides.

use glam::DVec2;

use super::area::twice_area;
use super::convex::turn;

/// `subject` clipped by the convex polygon `clip` (either orientation) into `out` (`spare` is
/// scratch); `false` if `clip` is not convex. A point on an edge's line counts as inside it; a
/// `clip` of no area counts as counter-clockwise (the sign of `0.0` is positive), which leaves
/// at most the part of `subject` on its line, of no area.
#[inline]
pub(crate) fn clip_convex(
    subject: &[DVec2],
    clip: &[DVec2],
    out: &mut Vec<DVec2>,
    spare: &mut Vec<DVec2>,
) -> bool {
    out.clear();
    let orientation = twice_area(clip).signum();
    let m = clip.len();
    if (0..m).any(|i| turn(clip, i) * orientation < 0.0) {
        return false;
    }
    out.extend_from_slice(subject);
    for i in 0..m {
        let (a, b) = (clip[i], clip[(i + 1) % m]);
        std::mem::swap(out, spare);
        clip_half_space(spare, |p| (b - a).perp_dot(p - a) * orientation, out);
        if out.is_empty() {
            break;
        }
    }
    true
}

/// The part of `polygon` (in a plane or in space) where the affine `side` is not negative, into
/// `out` (Sutherland-Hodgman: a corner on the boundary counts as inside).
#[inline]
pub(crate) fn clip_half_space<P>(polygon: &[P], side: impl Fn(P) -> f64, out: &mut Vec<P>)
where
    P: Copy
        + std::ops::Add<Output = P>
        + std::ops::Sub<Output = P>
        + std::ops::Mul<f64, Output = P>,
{
    out.clear();
    for (j, &p) in polygon.iter().enumerate() {
        let q = polygon[(j + 1) % polygon.len()];
        let (sp, sq) = (side(p), side(q));
        if sp >= 0.0 {
            out.push(p);
        }
        if (sp >= 0.0) != (sq >= 0.0) {
            out.push(p + (q - p) * (sp / (sp - sq)));
        }
    }
}

/// Calls `f(column, row, piece)` for each texel of rows `rows.0..=rows.1` and columns
/// `0..width` that `poly` overlaps, with the part of `poly` inside the texel (texel `(i, j)`
/// covering `[i, i + 1] x [j, j + 1]`): the exact coverage of the bake's deposits and of a UV
/// chart's texels.
pub(crate) fn texel_pieces(
    poly: &SmallPolygon,
    width: usize,
    rows: (usize, usize),
    mut f: impl FnMut(usize, usize, &SmallPolygon),
) {
    let Some(rows) = texel_rows(poly, width, rows) else {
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
        for col in cols {
            let piece = slab(&strip, 0, col);
            if piece.corners().len() >= 3 {
                f(col, row, &piece);
            }
        }
    }
}

/// The rows of `rows.0..=rows.1` that `poly` reaches, if it has any texel to cover: none for
/// a texture of no width, or a polygon with a corner that is not finite.
#[inline]
pub(super) fn texel_rows(
    poly: &SmallPolygon,
    width: usize,
    rows: (usize, usize),
) -> Option<std::ops::RangeInclusive<usize>> {
    let (lo, hi) = poly.bounds();
    if !(lo.is_finite() && hi.is_finite()) || width == 0 {
        return None;
    }
    cells(lo.y, hi.y, (rows.0 as f64, rows.1 as f64))
}

/// The cells `k` (each `[k, k + 1]`) that `lo..=hi` overlaps along an axis, within
/// `first..=last`: `None` if none.
#[inline]
pub(super) fn cells(
    lo: f64,
    hi: f64,
    (first, last): (f64, f64),
) -> Option<std::ops::RangeInclusive<usize>> {
    let (a, b) = (floor(lo).max(first), floor(hi).min(last));
    if b < a {
        None
    } else {
        Some(a as usize..=b as usize)
    }
}

/// `x.floor()`, up to the sign of a zero, without the call to the C library's `floor` that a
/// target without SSE4.1 makes of it: a rasteriser floors a few coordinates per row.
#[inline]
pub(super) fn floor(x: f64) -> f64 {
    // From 2^52 on every `f64` is an integer (and a NaN or an infinity is its own floor).
    if x.abs() < 4_503_599_627_370_496.0 {
        let t = x as i64 as f64;
        if t > x { t - 1.0 } else { t }
    } else {
        x
    }
}

/// The part of `poly` in cell `k` along `axis`: between the lines `axis = k` and `k + 1`.
#[inline]
pub(super) fn slab(poly: &SmallPolygon, axis: usize, k: usize) -> SmallPolygon {
    poly.clip_axis(axis, k as f64, true)
        .clip_axis(axis, (k + 1) as f64, false)
}

/// A polygon of at most [`SmallPolygon::CAPACITY`] corners, kept by value, clipped by
/// axis-aligned lines.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SmallPolygon {
    n: usize,
    p: [DVec2; SmallPolygon::CAPACITY],
}

impl SmallPolygon {
    /// The most corners kept: clipping a convex quadrilateral by four lines (a texel) leaves at
    /// most eight. Corners past this are dropped.
    pub(crate) const CAPACITY: usize = 12;

    /// The polygon of `corners` (at most [`Self::CAPACITY`]).
    pub(crate) fn new(corners: &[DVec2]) -> Self {
        let mut p = [DVec2::ZERO; Self::CAPACITY];
        p[..corners.len()].copy_from_slice(corners);
        Self {
            n: corners.len(),
            p,
        }
    }

    /// Its corners, in order.
    pub(crate) fn corners(&self) -> &[DVec2] {
        &self.p[..self.n]
    }

    /// The part with `p[axis] >= at` (`keep_above`) or `p[axis] <= at`, its new corners exactly
    /// on the line.
    #[inline]
    pub(crate) fn clip_axis(&self, axis: usize, at: f64, keep_above: bool) -> Self {
        let mut out = Self {
            n: 0,
            p: [DVec2::ZERO; Self::CAPACITY],
        };
        let inside = |p: DVec2| {
            if keep_above {
                p[axis] >= at
            } else {
                p[axis] <= at
            }
        };
        let c = self.corners();
        for i in 0..c.len() {
            let (a, b) = (c[i], c[(i + 1) % c.len()]);
            let (ia, ib) = (inside(a), inside(b));
            if ia && out.n < Self::CAPACITY {
                out.p[out.n] = a;
                out.n += 1;
            }
            if ia != ib && out.n < Self::CAPACITY {
                let t = (at - a[axis]) / (b[axis] - a[axis]);
                let mut q = a + (b - a) * t;
                q[axis] = at;
                out.p[out.n] = q;
                out.n += 1;
            }
        }
        out
    }

    /// Twice its signed area ([`twice_area`]).
    #[inline]
    pub(crate) fn twice_area(&self) -> f64 {
        twice_area(self.corners())
    }

    /// The box of its corners (`lo`, `hi`).
    #[inline]
    pub(crate) fn bounds(&self) -> (DVec2, DVec2) {
        self.corners()
            .iter()
            .fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |(lo, hi), &c| {
                (lo.min(c), hi.max(c))
            })
    }
}

#[cfg(test)]
mod tests {
    use super::super::testing::{convex, depth, samples};
    use super::*;
    use proptest::prelude::*;

    /// The grid of points both polygons' boxes cover.
    fn over(a: &[DVec2], b: &[DVec2]) -> impl Iterator<Item = DVec2> {
        let (lo, hi) = a
            .iter()
            .chain(b)
            .fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |(lo, hi), &c| {
                (lo.min(c), hi.max(c))
            });
        samples(lo, hi, 48)
    }

    #[test]
    fn a_square_clipped_by_a_square() {
        let unit = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)].map(|(x, y)| DVec2::new(x, y));
        let moved = unit.map(|c| c + DVec2::splat(0.5));
        let (mut out, mut spare) = (Vec::new(), Vec::new());
        assert!(clip_convex(&unit, &moved, &mut out, &mut spare));
        assert!((twice_area(&out) - 0.5).abs() < 1e-15);
        // Clockwise clip polygons clip the same.
        let mut clockwise = moved;
        clockwise.reverse();
        assert!(clip_convex(&unit, &clockwise, &mut out, &mut spare));
        assert!((twice_area(&out) - 0.5).abs() < 1e-15);
        // Apart: nothing left.
        let far = unit.map(|c| c + DVec2::splat(3.0));
        assert!(clip_convex(&unit, &far, &mut out, &mut spare));
        assert!(out.len() < 3 || twice_area(&out).abs() < 1e-15);
        // A clip of no area leaves nothing of any area; a concave one is refused.
        assert!(clip_convex(
            &unit,
            &[DVec2::ZERO, DVec2::X, DVec2::X * 2.0],
            &mut out,
            &mut spare
        ));
        assert_eq!(twice_area(&out), 0.0);
        let dart = [(0.0, 0.0), (2.0, 1.0), (0.0, 2.0), (0.5, 1.0)].map(|(x, y)| DVec2::new(x, y));
        assert!(!clip_convex(&unit, &dart, &mut out, &mut spare));
    }

    #[test]
    fn axis_clips_put_new_corners_on_the_line() {
        let tri = SmallPolygon::new(&[
            DVec2::new(0.1, 0.2),
            DVec2::new(7.9, 3.3),
            DVec2::new(2.2, 6.7),
        ]);
        let strip = tri.clip_axis(1, 1.0, true).clip_axis(1, 2.0, false);
        for c in strip.corners() {
            assert!((1.0..=2.0).contains(&c.y), "{c}");
        }
        assert!(strip.corners().iter().any(|c| c.y == 1.0));
        assert!(strip.corners().iter().any(|c| c.y == 2.0));
        let (lo, hi) = strip.bounds();
        assert!(lo.y == 1.0 && hi.y == 2.0);
        // The strips of every row add up to the whole.
        let total: f64 = (0..7)
            .map(|r| {
                tri.clip_axis(1, r as f64, true)
                    .clip_axis(1, (r + 1) as f64, false)
                    .twice_area()
            })
            .sum();
        assert!((total - tri.twice_area()).abs() < 1e-12, "{total}");
    }

    proptest! {
        /// A point well inside or well outside both polygons is in the clipped polygon exactly
        /// when it is in both; the clipped polygon's area is the sampled area of the overlap.
        #[test]
        fn clipping_is_the_intersection(
            subject in prop_oneof![convex(3), convex(6)],
            b in convex(4),
        ) {
            let (mut out, mut spare) = (Vec::new(), Vec::new());
            prop_assert!(clip_convex(&subject, &b, &mut out, &mut spare));
            for p in over(&subject, &b) {
                let both = depth(&subject, p).min(depth(&b, p));
                if both.abs() < 1e-9 {
                    continue;
                }
                let kept = out.len() >= 3 && depth(&out, p) > 0.0;
                prop_assert_eq!(kept, both > 0.0, "{}", p);
            }
        }

        /// Clipping by an axis-aligned line keeps exactly the points on its side.
        #[test]
        fn axis_clipping_is_the_half_plane(
            c in convex(4),
            at in -4.0..4.0f64,
            axis in 0usize..2,
            keep_above: bool,
        ) {
            let part = SmallPolygon::new(&c).clip_axis(axis, at, keep_above);
            let kept_side = |p: DVec2| if keep_above { p[axis] - at } else { at - p[axis] };
            for p in over(&c, &c) {
                let inside = depth(&c, p).min(kept_side(p));
                if inside.abs() < 1e-9 {
                    continue;
                }
                let kept = part.corners().len() >= 3 && depth(part.corners(), p) > 0.0;
                prop_assert_eq!(kept, inside > 0.0, "{}", p);
            }
        }
    }
}
