//! Axis-aligned bounding boxes.

use glam::Vec3;

use crate::geometry::SLAB_WIDENING;

/// An axis-aligned box, `min <= max` per axis when not empty.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// The corner with the smallest coordinates.
    pub min: Vec3,
    /// The corner with the largest coordinates.
    pub max: Vec3,
}

impl Aabb {
    /// The empty box (min = +inf, max = -inf): the identity of [`Aabb::union`].
    pub const EMPTY: Self = Self {
        min: Vec3::INFINITY,
        max: Vec3::NEG_INFINITY,
    };

    /// The smallest box holding every point of `points` ([`Aabb::EMPTY`] for none).
    #[must_use]
    pub fn from_points(points: impl IntoIterator<Item = impl Into<Vec3>>) -> Self {
        points.into_iter().fold(Self::EMPTY, |b, p| b.grow(p))
    }

    /// This box grown to hold `p`.
    #[inline]
    #[must_use]
    pub fn grow(self, p: impl Into<Vec3>) -> Self {
        let p: Vec3 = p.into();
        Self {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }

    /// The smallest box holding both.
    #[inline]
    #[must_use]
    pub fn union(self, other: Self) -> Self {
        Self {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// `true` when the box holds no point.
    #[inline]
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.min.cmpgt(self.max).any()
    }

    /// The box's extent per axis (zero for an empty box).
    #[inline]
    #[must_use]
    pub fn size(&self) -> Vec3 {
        if self.is_empty() {
            Vec3::ZERO
        } else {
            self.max - self.min
        }
    }

    /// The centre.
    #[inline]
    #[must_use]
    pub fn center(&self) -> Vec3 {
        0.5 * (self.min + self.max)
    }

    /// The eight corners.
    #[must_use]
    pub fn corners(&self) -> [Vec3; 8] {
        let (a, b) = (self.min, self.max);
        [
            Vec3::new(a.x, a.y, a.z),
            Vec3::new(b.x, a.y, a.z),
            Vec3::new(a.x, b.y, a.z),
            Vec3::new(b.x, b.y, a.z),
            Vec3::new(a.x, a.y, b.z),
            Vec3::new(b.x, a.y, b.z),
            Vec3::new(a.x, b.y, b.z),
            Vec3::new(b.x, b.y, b.z),
        ]
    }

    /// The slab test: the parameter interval `[t0, t1]` of the ray `origin + t * direction`
    /// (with `inv_dir = 1 / direction`) inside the box, clipped to `[t_min, t_max]`, or `None`.
    #[inline]
    #[must_use]
    pub(crate) fn ray_interval(
        &self,
        origin: impl Into<Vec3>,
        inv_dir: impl Into<Vec3>,
        t_min: f32,
        t_max: f32,
    ) -> Option<(f32, f32)> {
        let origin: Vec3 = origin.into();
        let inv_dir: Vec3 = inv_dir.into();
        let t_a = (self.min - origin) * inv_dir;
        let t_b = (self.max - origin) * inv_dir;
        // A ray parallel to a slab and starting in one of its planes gives 0 * inf = NaN: it lies
        // in the slab (boundaries count as inside), so that axis puts no bound on t. glam's
        // min/max do not drop NaN, so it is replaced explicitly.
        let nan = t_a.is_nan_mask() | t_b.is_nan_mask();
        let near = Vec3::select(nan, Vec3::NEG_INFINITY, t_a.min(t_b));
        let far = Vec3::select(nan, Vec3::INFINITY, t_a.max(t_b));
        // Conservative against rounding (after Ize 2013, as in pbrt-v4): each computed t is
        // within gamma(3) of the exact one, so both ends are widened by 2 gamma(3) (`SLAB_WIDENING`): a ray that
        // truly touches the box is never culled, even exactly along a face, an edge or a corner,
        // and an entry parameter is never later than the exact one.
        let widen = |x: f32, dir: f32| {
            if x.is_finite() {
                x + dir * x.abs() * SLAB_WIDENING
            } else {
                x
            }
        };
        let t0 = widen(near.max_element(), -1.0).max(t_min);
        let t1 = widen(far.min_element(), 1.0).min(t_max);
        (t0 <= t1).then_some((t0, t1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slab_test() {
        let b = Aabb::from_points([Vec3::ZERO, Vec3::ONE]);
        let hit = b.ray_interval(
            Vec3::new(0.5, 0.5, 2.0),
            Vec3::new(f32::INFINITY, f32::INFINITY, -1.0),
            0.0,
            10.0,
        );
        let (t0, t1) = hit.unwrap();
        assert!((t0 - 1.0).abs() < 1e-6 && (t1 - 2.0).abs() < 1e-6);
        assert!(
            b.ray_interval(
                Vec3::new(2.0, 0.5, 2.0),
                Vec3::new(f32::INFINITY, f32::INFINITY, -1.0),
                0.0,
                10.0
            )
            .is_none()
        );
        // A ray parallel to two slabs, starting on the box's min faces, still enters the box.
        let down = Vec3::new(f32::INFINITY, f32::INFINITY, -1.0);
        for (x, y, enters) in [
            (0.0, 0.5, true),
            (0.0, 0.0, true),
            (1.0, 1.0, true),
            (1.0, 1.0001, false),
        ] {
            let interval = b.ray_interval(Vec3::new(x, y, 2.0), down, 0.0, 10.0);
            assert_eq!(interval.is_some(), enters, "from ({x}, {y})");
        }
        assert!(Aabb::EMPTY.is_empty());
        assert_eq!(Aabb::EMPTY.size(), Vec3::ZERO);
    }
}
