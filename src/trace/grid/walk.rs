//! The walk of a ray through a grid: the cells under its projected segment, padded, column by
//! column along the ray, each culled unless the ray passes through its box, and the elements of
//! the others tested.

use super::{Grid, ROUNDING, SMALL_FOOTPRINT};
use crate::scene::project;
use crate::trace::intersect::Kernel;
use crate::trace::packed::{Closest, ray_pad};
use crate::trace::query::Query;

/// What a cell must show before its elements are tested: that the ray, within its segment in
/// the grid, passes through the cell's box (its rectangle and its elements' range along the
/// grid's axis), both grown against rounding as the walk's footprint is.
#[derive(Clone, Copy, Debug)]
struct Clip {
    /// `false` for a ray parallel to the grid's plane, or anything not finite: no cell is
    /// culled.
    on: bool,
    /// The ray's reciprocal direction along the grid's axis.
    inv_z: f32,
    /// The footprint's rounding term, the growth of each element's box in
    /// [`Packed::test_boxed_as`].
    e: f32,
    /// What a cell's range along the axis is offset by (its growth, less the ray's origin).
    lo_off: f32,
    hi_off: f32,
    /// The ray's origin and direction projected on the grid.
    o: glam::Vec2,
    d: glam::Vec2,
    /// The growth of a cell's rectangle.
    pad: f32,
    /// The ray's segment in the grid's bounds.
    t0: f32,
    t1: f32,
    /// The element of this grid's object the ray leaves, never a hit.
    skip: Option<u32>,
}

/// The ray's segment in the grid's bounds, projected on the grid: its start `a`, and its box
/// `[lo, hi]` padded by `pad` (the shrink of the elements' boxes and the rounding term).
#[derive(Clone, Copy, Debug)]
struct Segment {
    a: glam::Vec2,
    lo: glam::Vec2,
    hi: glam::Vec2,
    pad: f32,
}

impl Grid {
    /// Offers `best` every hit of `query` with this grid's object between parameters `t0` and
    /// `t1` (the ray's interval in the object's bounds): the cells under the ray's projected
    /// segment, padded, column by column along the ray, until the next column starts beyond the
    /// nearest hit.
    #[inline(always)]
    pub(crate) fn offer<K: Kernel>(
        &self,
        query: &Query<'_>,
        (t0, t1): (f32, f32),
        best: &mut Closest<'_>,
    ) {
        let (clip, segment) = self.footprint(query, (t0, t1));
        let (lo, hi) = (segment.lo, segment.hi);
        if !(lo.x + lo.y + hi.x + hi.y).is_finite() {
            // Not reached for finite rays and bounds; every cell, to be safe.
            self.cells::<K>(
                query,
                [0, self.dims[0] - 1, 0, self.dims[1] - 1],
                &clip,
                best,
            );
            return;
        }
        let range = [
            self.cell_of(lo.x, 0),
            self.cell_of(hi.x, 0),
            self.cell_of(lo.y, 1),
            self.cell_of(hi.y, 1),
        ];
        if u64::from(range[1] - range[0] + 1) * u64::from(range[3] - range[2] + 1)
            <= SMALL_FOOTPRINT
        {
            // A short segment (a steep ray): every cell under its padded box, no walk.
            self.cells::<K>(query, range, &clip, best);
            return;
        }
        self.walk::<K>(query, &segment, range, &clip, best);
    }

    /// What the walk of `query`'s ray between parameters `t0` and `t1` reads: the culling of
    /// its cells and its projected, padded segment.
    #[inline(always)]
    fn footprint(&self, query: &Query<'_>, (t0, t1): (f32, f32)) -> (Clip, Segment) {
        let ray = query.ray;
        let inv_z = query.inv[self.axis];
        let skip = query
            .skip
            .and_then(|(o, e)| (o == self.object).then_some(e));
        let d = project(ray.direction, self.axis);
        let o = project(ray.origin, self.axis);
        let a = project(ray.at(t0), self.axis);
        let b = project(ray.at(t1), self.axis);
        let (u0, u1) = (t0.abs(), t1.abs());
        let e = ray_pad(ray, self.scale) + ROUNDING * if u0 > u1 { u0 } else { u1 };
        let pad = 2.0 * self.shrink + e;
        let clip = {
            let oz = ray.origin[self.axis];
            // One sum: not finite if any term is not (or the sum overflows, which only turns
            // the culling off).
            let on = (inv_z + oz + pad + e + o.x + o.y + d.x + d.y + t0 + t1).is_finite();
            Clip {
                on,
                lo_off: -e - oz,
                hi_off: e - oz,
                inv_z,
                e,
                o,
                d,
                pad: pad + 2.0 * self.slop,
                t0,
                t1,
                skip,
            }
        };
        // The padded box of the segment, in grid coordinates.
        let (lo, hi) = (a.min(b) - pad, a.max(b) + pad);
        (clip, Segment { a, lo, hi, pad })
    }

    /// The walk of a long `segment` over the cells of `range` under its box: column by column
    /// along the major axis of its projected direction, each column's cells those under the
    /// segment's stretch in it (padded), until a column starts beyond the nearest hit.
    #[inline(always)]
    fn walk<K: Kernel>(
        &self,
        query: &Query<'_>,
        segment: &Segment,
        range: [u32; 4],
        clip: &Clip,
        best: &mut Closest<'_>,
    ) {
        let Segment { a, lo, hi, pad } = *segment;
        let (d, o, e) = (clip.d, clip.o, clip.e);
        // The major axis `m` of the projected direction, walked column by column; `n` the other.
        let (m, n) = if d.x.abs() >= d.y.abs() {
            (0, 1)
        } else {
            (1, 0)
        };
        let (dm, dn) = (d[m], d[n]);
        let slope = if dm != 0.0 { dn / dm } else { 0.0 };
        let (m_lo, m_hi) = (lo[m], hi[m]);
        let (n_lo, n_hi) = (lo[n], hi[n]);
        let (c_lo, c_hi) = (range[2 * m], range[2 * m + 1]);
        let forward = dm >= 0.0;
        for k in 0..c_hi - c_lo + 1 {
            let col = if forward { c_lo + k } else { c_hi - k };
            let x_lo = self.origin[m] + col as f32 * self.cell[m];
            let x_hi = x_lo + self.cell[m];
            let lo = if col == c_lo {
                m_lo
            } else {
                m_lo.max(x_lo - pad)
            };
            let hi = if col == c_hi {
                m_hi
            } else {
                m_hi.min(x_hi + pad)
            };
            if k > 0 && best.id.is_some() {
                let near = if forward { lo } else { hi };
                let t_col = (near - o[m]) / dm;
                if t_col > best.t + e {
                    break;
                }
            }
            let (na, nb) = (a[n] + (lo - a[m]) * slope, a[n] + (hi - a[m]) * slope);
            let r_lo = self.cell_of((na.min(nb) - pad).max(n_lo), n);
            let r_hi = self.cell_of((na.max(nb) + pad).min(n_hi), n);
            let range = if m == 0 {
                [col, col, r_lo, r_hi]
            } else {
                [r_lo, r_hi, col, col]
            };
            self.cells::<K>(query, range, clip, best);
        }
    }

    /// Tests the elements of cells `[i0, i1] x [j0, j1]` that `clip` does not cull.
    #[inline(always)]
    fn cells<K: Kernel>(
        &self,
        query: &Query<'_>,
        [i0, i1, j0, j1]: [u32; 4],
        clip: &Clip,
        best: &mut Closest<'_>,
    ) {
        let object = &query.scene.objects()[self.object as usize];
        // Half-open ranges (the cell indices are below 2^24, so `+ 1` does not wrap): an
        // inclusive range's iterator costs more per step.
        for j in j0..j1 + 1 {
            for i in i0..i1 + 1 {
                let c = (j * self.dims[0] + i) as usize;
                let (first, end) = (self.starts[c] as usize, self.starts[c + 1] as usize);
                if first == end || !self.may_hit(clip, c, [i, j], best.t) {
                    continue;
                }
                for &e in &self.items[first..end] {
                    if clip.skip == Some(e) {
                        continue;
                    }
                    let p = &self.packed[e as usize];
                    let t_max = best.t_max();
                    if let Some(t) = p.test_boxed_as::<K>(
                        query.ray,
                        &query.space,
                        t_max,
                        clip.e,
                        object,
                        e as usize,
                    ) {
                        best.offer(t, (self.object, e));
                    }
                }
            }
        }
    }

    /// `false` only if the ray misses cell `c` (at `(i, j)`) before parameter `t_best`: its
    /// segment in the grid, clipped to the slab of the cell's range along the axis, then
    /// projected, misses the cell's rectangle. Both are grown as the walk's footprint is (the
    /// range by the footprint's rounding term, the rectangle by the whole footprint padding and
    /// twice the cells' slop), and the slab's parameters are widened as
    /// [`Aabb::ray_interval`]'s are, so a cell the walk would need for a hit is never culled:
    /// the hit's point is in its element's box, whose range the cell's holds.
    #[inline(always)]
    fn may_hit(&self, clip: &Clip, c: usize, [i, j]: [u32; 2], t_best: f32) -> bool {
        if !clip.on {
            return true;
        }
        const GAMMA2: f32 = 2.0 * (3.0 * f32::EPSILON * 0.5) / (1.0 - 3.0 * f32::EPSILON * 0.5);
        let [lo, hi] = self.heights[c];
        let ta = (lo + clip.lo_off) * clip.inv_z;
        let tb = (hi + clip.hi_off) * clip.inv_z;
        // Finite here (`clip.on`): plain comparisons.
        let (near, far) = if ta < tb { (ta, tb) } else { (tb, ta) };
        let near = near - near.abs() * GAMMA2;
        let far = far + far.abs() * GAMMA2;
        let t0 = if near > clip.t0 { near } else { clip.t0 };
        let t1 = if far < clip.t1 { far } else { clip.t1 };
        let t1 = if t_best < t1 { t_best } else { t1 };
        if !(t0 <= t1) {
            return false;
        }
        let (a, b) = (clip.o + clip.d * t0, clip.o + clip.d * t1);
        let (x0, x1) = if a.x < b.x { (a.x, b.x) } else { (b.x, a.x) };
        let (y0, y1) = if a.y < b.y { (a.y, b.y) } else { (b.y, a.y) };
        let x_lo = self.origin[0] + i as f32 * self.cell[0];
        let y_lo = self.origin[1] + j as f32 * self.cell[1];
        x0 - clip.pad <= x_lo + self.cell[0]
            && x_lo <= x1 + clip.pad
            && y0 - clip.pad <= y_lo + self.cell[1]
            && y_lo <= y1 + clip.pad
    }
}
