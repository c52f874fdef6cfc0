//! How a point or spot light's intensity spreads over directions: a spot's falloff from its
//! axis, and the exact solid angle of a rectangle of directions (a face's cell or footprint).

use glam::{DVec3, Vec3};

/// How a light's intensity falls off away from its axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Falloff {
    /// The same in every direction (a point light).
    None,
    /// A spot: full inside `cos_inner`, none outside `cos_outer`, a smoothstep of the cosine of
    /// the angle from `axis` between (a hard edge when the two are equal).
    Cone {
        axis: Vec3,
        cos_inner: f32,
        cos_outer: f32,
    },
}

impl Falloff {
    /// The fraction of the axis' intensity sent along unit direction `d`.
    #[inline]
    pub(crate) fn at(&self, d: Vec3) -> f32 {
        match *self {
            Self::Cone {
                axis, cos_outer, ..
            } if d.dot(axis) < cos_outer => 0.0,
            _ => self.at_within(d),
        }
    }

    /// [`Falloff::at`] for a direction known to lie inside the cone, up to the polygon that
    /// stands for its edge (a piece of an element clipped to it): a direction just past the
    /// outer cone counts as on it, so a hard edge sends full intensity up to the polygon and a
    /// smooth one none, as at the cone itself.
    #[inline]
    pub(crate) fn at_within(&self, d: Vec3) -> f32 {
        match *self {
            Self::None => 1.0,
            Self::Cone {
                axis,
                cos_inner,
                cos_outer,
            } => smoothstep(d.dot(axis).max(cos_outer), cos_inner, cos_outer),
        }
    }
}

/// A spot's falloff at cosine `c` from its axis, `c` at least `cos_outer`: full inside the
/// inner cone, a smoothstep of the cosine between.
#[inline]
fn smoothstep(c: f32, cos_inner: f32, cos_outer: f32) -> f32 {
    if c >= cos_inner {
        1.0
    } else {
        let t = ((c - cos_outer) / (cos_inner - cos_outer)).clamp(0.0, 1.0);
        t * t * (3.0 - 2.0 * t)
    }
}

/// The solid angle of the triangle of directions `a`, `b`, `c` (any lengths), by Van Oosterom
/// and Strackee's formula, accurate for small triangles.
pub(crate) fn triangle_solid_angle(a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let (la, lb, lc) = (a.length(), b.length(), c.length());
    let numerator = a.dot(b.cross(c)).abs();
    let denominator = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    2.0 * numerator.atan2(denominator)
}

/// The solid angle seen from the origin of the rectangle `[x0, x1] x [y0, y1]` of the plane
/// at unit distance.
pub(crate) fn rectangle_solid_angle(x0: f64, x1: f64, y0: f64, y1: f64) -> f64 {
    let p = |x: f64, y: f64| DVec3::new(x, y, 1.0);
    triangle_solid_angle(p(x0, y0), p(x1, y0), p(x1, y1))
        + triangle_solid_angle(p(x0, y0), p(x1, y1), p(x0, y1))
}
