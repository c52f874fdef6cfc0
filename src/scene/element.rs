//! `Element`: one planar polygon of an object, with its plane and its dominant-axis projection.

use glam::{Vec2, Vec3};

use crate::error::{Error, Result};

/// Largest accepted distance of a vertex from its element's plane, relative to the element's size
/// (the diagonal of its bounding box), for elements of four or more vertices (a triangle is
/// always planar).
pub const PLANARITY_TOLERANCE: f32 = 1e-3;

/// One polygon of an [`Object`](super::Object): three or more vertices (indices into the
/// object's vertex list) on one plane.
///
/// The plane is computed once, at construction, with Newell's method, so the normal follows the
/// winding: counter-clockwise as seen from the side the normal points to. For a refractive object
/// the normal points out of the material (into the air).
#[derive(Clone, Debug, PartialEq)]
pub struct Element {
    /// First corner in the object's index and projected-corner lists.
    pub(crate) start: u32,
    /// Number of corners (below 2^30, as `Object::MAX_CORNERS` is), and the dominant axis in
    /// the top two bits: an element is 32 bytes, and a large mesh holds millions.
    shape: u32,
    normal: Vec3,
    offset: f32,
    area: f32,
    /// The element's own index of refraction, or 0 for none (a set index is positive).
    ior: f32,
}

/// The bits of [`Element::shape`] that count the corners.
const LEN_BITS: u32 = 30;

impl Element {
    /// Builds the element over `corners` (positions already looked up), validating it.
    ///
    /// `index` is the element's index in its object, for error messages.
    pub(crate) fn new(index: usize, start: u32, corners: &[Vec3]) -> Result<Self> {
        if corners.len() < 3 {
            return Err(Error::TooFewVertices {
                element: index,
                count: corners.len(),
            });
        }
        // Newell's method: the vector area, robust for any planar polygon, convex or not.
        let mut n = Vec3::ZERO;
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        let mut centroid = Vec3::ZERO;
        for (i, &a) in corners.iter().enumerate() {
            let b = corners[(i + 1) % corners.len()];
            n += Vec3::new(
                (a.y - b.y) * (a.z + b.z),
                (a.z - b.z) * (a.x + b.x),
                (a.x - b.x) * (a.y + b.y),
            );
            lo = lo.min(a);
            hi = hi.max(a);
            centroid += a;
        }
        centroid /= corners.len() as f32;
        let size = (hi - lo).length();
        // In `f64` where the `f32` length overflows (corners beyond about 1e9): the area of a
        // large receiver is still an `f32`.
        let twice_area = match n.length() {
            l if l.is_finite() => l,
            _ => n.as_dvec3().length() as f32,
        };
        let size64 = (hi - lo).as_dvec3().length();
        if !(n.is_finite() && twice_area.is_finite() && size.is_finite()) {
            return Err(Error::ElementTooLarge {
                element: index,
                size: size64,
            });
        }
        // Against the product of the box's two longest sides, not its diagonal squared: a long
        // thin element along an axis (1e6 by 1e-6, its corners exact in `f32`) fills that
        // rectangle and has a well-defined plane; a sliver across its box does not fill it.
        let mut sides = (hi - lo).as_dvec3().to_array();
        sides.sort_by(f64::total_cmp);
        let spanned = sides[2] * sides[1];
        if !(size > 0.0) || !(f64::from(twice_area) > 1e-10 * spanned) {
            return Err(Error::DegeneratePolygon { element: index });
        }
        let normal = normalize_robust(n).ok_or(Error::DegeneratePolygon { element: index })?;
        let offset = -normal.dot(centroid);
        let deviation = corners
            .iter()
            .map(|&c| (normal.dot(c) + offset).abs())
            .fold(0.0f32, f32::max);
        let relative = deviation / size;
        // Three corners always lie on a plane: a triangle's deviation is the rounding of its
        // plane, which for a tiny triangle far from the origin may be large against its size.
        if corners.len() > 3 && relative > PLANARITY_TOLERANCE {
            return Err(Error::NonPlanarPolygon {
                element: index,
                deviation,
                relative,
                limit: PLANARITY_TOLERANCE,
            });
        }
        // Callers keep an object's corners within `Object::MAX_CORNERS`, far below 2^30.
        let len = u32::try_from(corners.len())
            .ok()
            .filter(|&n| n < 1 << LEN_BITS)
            .ok_or(Error::ObjectTooLarge {
                what: "element corners",
                count: corners.len(),
                max: (1 << LEN_BITS) - 1,
            })?;
        Ok(Self {
            start,
            shape: len | u32::from(dominant_axis(normal)) << LEN_BITS,
            normal,
            offset,
            area: 0.5 * twice_area,
            ior: 0.0,
        })
    }

    /// The unit normal of the element's plane.
    #[inline]
    #[must_use]
    pub fn normal(&self) -> Vec3 {
        self.normal
    }

    /// The plane offset `d` such that points `x` on the plane satisfy `normal · x + d = 0`.
    #[inline]
    #[must_use]
    pub fn offset(&self) -> f32 {
        self.offset
    }

    /// Where the ray from `origin` along `direction` crosses the element's plane: its parameter
    /// and the point, or `None` if it runs along the plane.
    #[inline]
    pub(crate) fn plane_crossing(&self, origin: Vec3, direction: Vec3) -> Option<(f32, Vec3)> {
        let t = -(self.normal.dot(origin) + self.offset) / self.normal.dot(direction);
        t.is_finite().then(|| (t, origin + direction * t))
    }

    /// The axis (0 = x, 1 = y, 2 = z) along which the normal's component is largest in magnitude:
    /// the element is projected along it for the crossing-count test, losing the least area.
    #[inline]
    #[must_use]
    pub(crate) fn dominant_axis(&self) -> usize {
        (self.shape >> LEN_BITS) as usize
    }

    /// The polygon's area.
    #[inline]
    #[must_use]
    pub fn area(&self) -> f32 {
        self.area
    }

    /// The number of vertices.
    #[inline]
    #[must_use]
    #[allow(clippy::len_without_is_empty)] // an element always has at least three corners
    pub fn len(&self) -> usize {
        (self.shape & ((1 << LEN_BITS) - 1)) as usize
    }

    /// The element's own index of refraction, overriding its object's, if one was set.
    #[inline]
    #[must_use]
    pub fn ior_override(&self) -> Option<f32> {
        (self.ior > 0.0).then_some(self.ior)
    }

    /// Sets the element's own index of refraction (positive, as `check_ior` makes it), or
    /// clears it.
    pub(crate) fn set_ior(&mut self, ior: Option<f32>) {
        debug_assert!(ior.is_none_or(|i| i > 0.0));
        self.ior = ior.unwrap_or(0.0);
    }

    /// The range of this element's corners in its object's corner lists.
    #[inline]
    pub(crate) fn corner_range(&self) -> std::ops::Range<usize> {
        self.start as usize..self.start as usize + self.len()
    }
}

/// `v` scaled to unit length, exactly enough even for tiny (subnormal-squared) or huge vectors:
/// divided by its largest component first. `None` for a zero or non-finite `v`.
#[inline]
#[must_use]
pub(crate) fn normalize_robust(v: Vec3) -> Option<Vec3> {
    let m = v.abs().max_element();
    if !(m > 0.0 && m.is_finite()) {
        return None;
    }
    (v / m).try_normalize()
}

/// The axis of `n`'s largest-magnitude component (ties go to the later axis, z before y before x).
#[inline]
#[must_use]
pub(crate) fn dominant_axis(n: Vec3) -> u8 {
    let a = n.abs();
    if a.z >= a.x && a.z >= a.y {
        2
    } else if a.y >= a.x {
        1
    } else {
        0
    }
}

/// Projects `p` along `axis`, keeping the two other coordinates in cyclic order
/// (axis z keeps (x, y), axis x keeps (y, z), axis y keeps (z, x)), so that for a normal pointing
/// along +axis the projection is seen from the front, unmirrored.
#[inline]
#[must_use]
pub fn project(p: Vec3, axis: usize) -> Vec2 {
    match axis {
        0 => Vec2::new(p.y, p.z),
        1 => Vec2::new(p.z, p.x),
        _ => Vec2::new(p.x, p.y),
    }
}

/// The crossing-count point-in-polygon test (Badouel; Haines, "Point in Polygon Strategies"):
/// a ray from `p` along +x is tested against every edge of the 2D `polygon`; `p` is inside when
/// the number of crossings is odd.
///
/// Edges follow a half-open rule: an edge counts when one end is strictly above `p.y` and the other
/// is not, and the crossing when it lies strictly to the right of `p.x`. Each edge's crossing is
/// computed from its endpoints ordered by `y`, so two polygons sharing an edge compute the same
/// value: a point on a shared edge or vertex of a tiling is inside exactly one of its polygons.
///
/// Works for convex, concave and self-intersecting polygons (even-odd rule).
#[must_use]
pub fn point_in_polygon(p: Vec2, polygon: &[Vec2]) -> bool {
    let mut inside = false;
    let mut prev = match polygon.last() {
        Some(&v) => v,
        None => return false,
    };
    for &cur in polygon {
        let (lo, hi) = if prev.y <= cur.y {
            (prev, cur)
        } else {
            (cur, prev)
        };
        // Half-open in y: lo.y <= p.y < hi.y.
        if lo.y <= p.y && p.y < hi.y {
            let x = lo.x + (p.y - lo.y) * (hi.x - lo.x) / (hi.y - lo.y);
            if p.x < x {
                inside = !inside;
            }
        }
        prev = cur;
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tri(a: Vec3, b: Vec3, c: Vec3) -> Result<Element> {
        Element::new(0, 0, &[a, b, c])
    }

    #[test]
    fn plane_follows_winding() {
        let e = tri(Vec3::ZERO, Vec3::X, Vec3::Y).unwrap();
        assert!((e.normal() - Vec3::Z).length() < 1e-6);
        assert_eq!(e.dominant_axis(), 2);
        assert!((e.area() - 0.5).abs() < 1e-6);
        let e = tri(Vec3::ZERO, Vec3::Y, Vec3::X).unwrap();
        assert!((e.normal() + Vec3::Z).length() < 1e-6);
    }

    #[test]
    fn rejects_bad_polygons() {
        assert!(matches!(
            Element::new(3, 0, &[Vec3::ZERO, Vec3::X]),
            Err(Error::TooFewVertices {
                element: 3,
                count: 2
            })
        ));
        assert!(matches!(
            tri(Vec3::ZERO, Vec3::X, Vec3::X * 2.0),
            Err(Error::DegeneratePolygon { .. })
        ));
        assert!(matches!(
            tri(Vec3::ZERO, Vec3::ZERO, Vec3::ZERO),
            Err(Error::DegeneratePolygon { .. })
        ));
        let warped = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.3), Vec3::Y];
        assert!(matches!(
            Element::new(0, 0, &warped),
            Err(Error::NonPlanarPolygon { .. })
        ));
    }

    #[test]
    fn shared_edge_points_belong_to_exactly_one_triangle() {
        // A unit square split along its diagonal; points on the diagonal and at the corners.
        let a = [Vec2::ZERO, Vec2::X, Vec2::ONE];
        let b = [Vec2::ZERO, Vec2::ONE, Vec2::Y];
        for i in 1..100 {
            let t = i as f32 / 100.0;
            let p = Vec2::splat(t);
            let n = usize::from(point_in_polygon(p, &a)) + usize::from(point_in_polygon(p, &b));
            assert_eq!(n, 1, "point {p}");
        }
    }

    #[test]
    fn concave_polygon() {
        // An L shape.
        let l = [
            Vec2::ZERO,
            Vec2::new(2.0, 0.0),
            Vec2::new(2.0, 1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(1.0, 2.0),
            Vec2::new(0.0, 2.0),
        ];
        assert!(point_in_polygon(Vec2::new(0.5, 1.5), &l));
        assert!(point_in_polygon(Vec2::new(1.5, 0.5), &l));
        assert!(!point_in_polygon(Vec2::new(1.5, 1.5), &l));
    }
}
