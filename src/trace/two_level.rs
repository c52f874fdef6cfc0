//! The default accelerator: a grid per height-field-like object, one BVH over the rest.

use super::bvh::ElementBvh;
use super::grid::Grid;
use super::intersect::{Kernel, Ray};
use super::packed::{Closest, grown, ray_pad};
use super::query::{Accelerator, Query};
use crate::scene::{Aabb, Scene};

/// The widening of `Aabb::ray_interval`'s parameters: twice `gamma(3)`.
const GAMMA2: f32 = 2.0 * (3.0 * f32::EPSILON * 0.5) / (1.0 - 3.0 * f32::EPSILON * 0.5);

/// Parts sorted by entry parameter on the stack; a scene with more grids is walked in order.
const SORTED_PARTS: usize = 8;

/// A two-level structure: each object whose elements project along one axis with little overlap
/// (a height field, a water surface: at least 64 elements, their projected areas summing to at
/// most about twice the projected bounds, each over a few cells) gets a uniform 2D grid over that
/// projection, cells about the size of its elements; every other element goes into one SAH
/// [`Bvh`](super::Bvh)-like tree. A ray visits the parts its path enters, nearest entry first,
/// and stops at a part it enters beyond the nearest hit. In a grid it walks the cells under its
/// projected segment (clipped to the object's bounds and padded against rounding) column by
/// column along the ray, and stops at a column it enters beyond the nearest hit.
///
/// The element tests are those of [`BruteForce`](super::BruteForce), and every element a ray may
/// hit before its first hit is tested, so the hits are brute force's, ties included (of hits at
/// equal `t`, a refractive element's before a receiver's, then the lowest (object, element)).
#[derive(Clone, Debug)]
pub struct TwoLevel {
    grids: Vec<Grid>,
    rest: ElementBvh,
    rest_bounds: Aabb,
    rest_is_leaf: bool,
    /// For one grid and a rest of one leaf lying wholly on one side of it along its axis (a floor
    /// under the water): the axis, the sign of the directions along it that meet the grid first,
    /// and the gap between the two boxes. See [`TwoLevel::rest_is_past`].
    rest_past: Option<(usize, f32, f32)>,
}

impl TwoLevel {
    /// Builds the structure for `scene`.
    #[must_use]
    pub fn build(scene: &Scene) -> Self {
        let mut grids = Vec::new();
        let mut rest = Vec::new();
        for (o, object) in scene.objects().iter().enumerate() {
            match Grid::build(object, o as u32) {
                Some(g) => grids.push(g),
                None => rest.extend((0..object.elements().len()).map(|e| (o as u32, e as u32))),
            }
        }
        let rest = ElementBvh::build(scene, rest);
        let rest_bounds = rest.bounds();
        let rest_is_leaf = rest.is_leaf();
        let rest_past = match grids.as_slice() {
            [g] if rest_is_leaf && !rest_bounds.is_empty() => {
                let k = g.axis;
                let below = g.bounds.min[k] - rest_bounds.max[k];
                let above = rest_bounds.min[k] - g.bounds.max[k];
                if below > 0.0 {
                    Some((k, -1.0, below))
                } else if above > 0.0 {
                    Some((k, 1.0, above))
                } else {
                    None
                }
            }
            _ => None,
        };
        Self {
            grids,
            rest,
            rest_bounds,
            rest_is_leaf,
            rest_past,
        }
    }

    /// `true` if the rest, one leaf, can hold no hit of `ray` as near as the grid's hit `best`
    /// (`best.id` set): the ray travels from the grid's side towards the rest's, and the gap
    /// between their boxes is far wider than the rounding their culling allows (a computed hit
    /// point lies within [`ray_pad`] of its element's box), so every computed rest hit's `t`
    /// exceeds the grid hit's, and the rest's element tests would all fail.
    #[inline(always)]
    fn rest_is_past(&self, ray: &Ray, best: &Closest) -> bool {
        match self.rest_past {
            Some((k, side, gap)) => {
                best.id.is_some()
                    && ray.direction[k] * side > 0.0
                    && gap > 64.0 * ray_pad(ray, self.rest.scale().max(self.grids[0].scale))
            }
            None => false,
        }
    }

    /// The number of objects given a grid.
    #[must_use]
    #[cfg_attr(not(feature = "internals"), allow(dead_code))]
    pub fn grid_count(&self) -> usize {
        self.grids.len()
    }

    /// Visits part `part` (a grid's index, or `grids.len()` for the BVH), which the ray enters
    /// over `span` (`None`: not known yet), if it enters it no later than the nearest hit.
    #[inline(always)]
    fn visit<K: Kernel>(
        &self,
        query: &Query<'_>,
        part: usize,
        span: Option<(f32, f32)>,
        best: &mut Closest<'_>,
    ) {
        let (ray, inv) = (query.ray, query.inv);
        if let Some(g) = self.grids.get(part) {
            let span = match span {
                Some((t0, t1)) => (t0 <= best.t).then_some((t0, t1.min(best.t))),
                None if K::WATERTIGHT && K::KZ == g.axis => {
                    // The ray's largest component is along the grid's axis: its slab of the
                    // bounds alone bounds the segment (finite: the component is at least
                    // 1/sqrt(3) of the unit direction). Where the other slabs would have cut it
                    // shorter, the walk's cells outside them are culled or hold nothing the
                    // ray hits.
                    let pad = ray_pad(ray, g.scale);
                    let o = ray.origin[K::KZ];
                    let ta = (g.bounds.min[K::KZ] - pad - o) * inv[K::KZ];
                    let tb = (g.bounds.max[K::KZ] + pad - o) * inv[K::KZ];
                    let (near, far) = if ta < tb { (ta, tb) } else { (tb, ta) };
                    // Widened as `Aabb::ray_interval` widens.
                    // Plain comparisons, which keep the ray's bound for a NaN as `max` and
                    // `min` would.
                    let (near, far) = (near - near.abs() * GAMMA2, far + far.abs() * GAMMA2);
                    let t0 = if near > ray.t_min { near } else { ray.t_min };
                    let t1 = if far < best.t { far } else { best.t };
                    (t0 <= t1).then_some((t0, t1))
                }
                None => grown(&g.bounds, ray_pad(ray, g.scale))
                    .ray_interval(ray.origin, inv, ray.t_min, best.t),
            };
            if let Some(span) = span {
                g.offer::<K>(query, span, best);
            }
        } else if span.map_or_else(
            || {
                grown(&self.rest_bounds, ray_pad(ray, self.rest.scale()))
                    .ray_interval(ray.origin, inv, ray.t_min, best.t)
                    .is_some()
            },
            |(t0, _)| t0 <= best.t,
        ) {
            self.rest.offer_apart::<K>(query, best);
        }
    }

    /// The parts of the structure: the grids, then the rest unless it is one leaf (a floor),
    /// which is tested after the grids without its box: its few element tests cost about what
    /// the box test would.
    #[inline(always)]
    fn parts(&self) -> usize {
        self.grids.len() + usize::from(!self.rest_is_leaf)
    }
}

impl Accelerator for TwoLevel {
    #[inline(always)]
    fn offer<K: Kernel>(&self, query: &Query<'_>, best: &mut Closest<'_>) {
        let ray = query.ray;
        if self.grids.is_empty() {
            // No height field (glass objects, a soup): the BVH over everything alone.
            self.rest.offer_apart::<K>(query, best);
            return;
        }
        let parts = self.parts();
        if parts == 1 {
            // One part (a water surface over a floor): no order to sort.
            self.visit::<K>(query, 0, None, best);
        } else if parts <= SORTED_PARTS {
            // The parts the ray enters, by entry parameter (insertion sort; ties keep part order).
            let mut order = [((0f32, 0f32), 0usize); SORTED_PARTS];
            let mut len = 0;
            for part in 0..parts {
                let (bounds, scale) = self
                    .grids
                    .get(part)
                    .map_or((self.rest_bounds, self.rest.scale()), |g| {
                        (g.bounds, g.scale)
                    });
                let bounds = grown(&bounds, ray_pad(ray, scale));
                if let Some(span) = bounds.ray_interval(ray.origin, query.inv, ray.t_min, ray.t_max)
                {
                    let mut k = len;
                    while k > 0 && order[k - 1].0.0 > span.0 {
                        order[k] = order[k - 1];
                        k -= 1;
                    }
                    order[k] = (span, part);
                    len += 1;
                }
            }
            for &(span, part) in &order[..len] {
                if span.0 > best.t {
                    break;
                }
                self.visit::<K>(query, part, Some(span), best);
            }
        } else {
            for part in 0..parts {
                self.visit::<K>(query, part, None, best);
            }
        }
        if self.rest_is_leaf && !self.rest_is_past(ray, best) {
            self.rest.offer_root_leaf::<K>(query, best);
        }
    }

    /// Every part but the excluded object's grid visited (in part order: the order only
    /// prunes), then the rest's leaf.
    #[inline(always)]
    fn offer_excluding<K: Kernel>(&self, query: &Query<'_>, excluded: u32, best: &mut Closest<'_>) {
        if let [g] = self.grids.as_slice()
            && g.object == excluded
            && self.rest_is_leaf
        {
            // Nothing but the rest's one leaf (a floor under the water) is left: no walk.
            self.rest.offer_root_leaf::<K>(query, best);
            return;
        }
        let Some(skipped) = self.grids.iter().position(|g| g.object == excluded) else {
            return self.offer::<K>(query, best);
        };
        for part in (0..self.parts()).filter(|&p| p != skipped) {
            self.visit::<K>(query, part, None, best);
        }
        if self.rest_is_leaf {
            self.rest.offer_root_leaf::<K>(query, best);
        }
    }
}

impl TwoLevel {
    /// The grids, one per height-field-like object, in object order.
    pub(crate) fn grids(&self) -> &[Grid] {
        &self.grids
    }
}
