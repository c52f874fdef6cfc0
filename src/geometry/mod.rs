//! Plane geometry and small integer tools that several stages share, each written once.
//!
//! A leaf: it depends on nothing else of the crate, only glam and std, so every stage may read
//! it. One concept per file:
//!
//! - [`area`]: the signed area of a polygon (the shoelace formula);
//! - [`clip`]: clipping a polygon by a convex polygon, and a small polygon clipped by axis-aligned
//!   lines;
//! - [`convex`]: whether corners go around a convex polygon, strictly or up to rounding;
//! - [`edges`]: a convex polygon's edges as linear functions of grid coordinates, deciding most
//!   points inside or outside;
//! - [`outline`]: whether a point lies within rounding of a polygon's outline;
//! - [`raster`]: a polygon's exact texel coverage, row by row, clipping only the texels its
//!   outline crosses;
//! - [`separating`]: the separating-axis test of two convex polygons;
//! - [`shape`]: a grown convex polygon's extent within a band of rows, and its test against a
//!   rectangle;
//! - [`mix`]: the SplitMix64 mix, for path hashes and random numbers;
//! - [`bins`]: a counting sort of items into buckets;
//! - [`rounding`]: bounds on the rounding of floating-point arithmetic;
//! - [`growth`]: growing a large buffer in steps, without doubling it;
//! - [`triangulate`]: a simple polygon cut into triangles by ear clipping.

mod area;
mod bins;
mod clip;
mod convex;
mod edges;
mod growth;
mod mix;
mod outline;
mod raster;
mod rounding;
mod separating;
mod shape;
mod triangulate;

pub(crate) use area::twice_area;
pub(crate) use bins::counting_sort;
pub(crate) use clip::{SmallPolygon, clip_convex, clip_half_space, texel_pieces};
pub(crate) use convex::{convex_polygon, turns_one_way};
pub(crate) use edges::Edges;
pub(crate) use growth::reserve_in_steps;
pub(crate) use mix::{GOLDEN_GAMMA, mix_into, mix64};
pub(crate) use outline::near_outline;
pub(crate) use raster::texel_areas;
pub(crate) use rounding::SLAB_WIDENING;
pub(crate) use separating::{Axes, extent};
pub(crate) use shape::Shape;
pub(crate) use triangulate::triangulate;

/// Random convex polygons for the module's tests.
#[cfg(test)]
mod testing {
    use glam::DVec2;
    use proptest::prelude::*;

    /// A convex polygon of `k` corners counter-clockwise: corners at increasing angles about
    /// a centre, each at a radius in `[0.6, 1.2)`, kept where every turn is clearly to the left
    /// (convex, none nearly flat).
    pub(crate) fn convex(k: usize) -> impl Strategy<Value = Vec<DVec2>> {
        (
            (-3.0..3.0f64, -3.0..3.0f64),
            proptest::collection::vec((0.0..1.0f64, 0.6..1.2f64), k),
        )
            .prop_filter_map("not convex", |((cx, cy), corners)| {
                let mut a: Vec<(f64, f64)> = corners
                    .into_iter()
                    .map(|(t, r)| (t * std::f64::consts::TAU, r))
                    .collect();
                a.sort_by(|x, y| x.0.total_cmp(&y.0));
                let c: Vec<DVec2> = a
                    .iter()
                    .map(|&(t, r)| DVec2::new(cx, cy) + DVec2::new(t.cos(), t.sin()) * r)
                    .collect();
                let n = c.len();
                (0..n)
                    .all(|i| {
                        let (p, q, r) = (c[i], c[(i + 1) % n], c[(i + 2) % n]);
                        (q - p).perp_dot(r - q) > 1e-3
                    })
                    .then_some(c)
            })
    }

    /// The signed distance of `p` inside the convex polygon `c` (counter-clockwise): the least
    /// over its edges' lines, negative outside.
    pub(crate) fn depth(c: &[DVec2], p: DVec2) -> f64 {
        (0..c.len())
            .map(|i| {
                let (a, b) = (c[i], c[(i + 1) % c.len()]);
                (b - a).normalize().perp_dot(p - a)
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// The points of a `n x n` grid over `[lo, hi]`.
    pub(crate) fn samples(lo: DVec2, hi: DVec2, n: usize) -> impl Iterator<Item = DVec2> {
        (0..n).flat_map(move |j| {
            (0..n).map(move |i| {
                lo + (hi - lo)
                    * DVec2::new((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64)
            })
        })
    }
}
