//! Gathering photons for the texels: per tile of texels sharing one set of candidates, or per
//! texel.
//!
//! A tile's texels lie close together, so their nearest photons come from one small region, and
//! one tree query bounds them all. If the `k` nearest photons to a point `y` lie within `r_y`,
//! then for a texel at `x` with the same normal (so the same photons face it) those `k` lie
//! within `|x - y| + r_y` of `x`: its own `k` nearest lie within `b = min(reach, |x - y| + r_y)`.
//! With `y` the tile's centre `c` and `h` the tile's radius about it, every texel's nearest lie
//! within `m = min(reach, h + r_c)` of it, so within `m` of it on each in-plane axis: one query of
//! the square about the texels' in-plane bounds, widened by `m`, fetches every candidate of the
//! tile (a square holds a square tile more tightly than the disc of radius `h + m` about `c`, by
//! up to `pi / 2` in area). They are binned into a small grid in the receiver's plane; each texel
//! then scans only the cells within its own bound, taking `y` as the texel gathered just before
//! it (one texel away), and keeps the `k` best. The photons are ranked by the photon map's exact metric (`f64`
//! distance, then index), so each texel gets exactly the photons an independent query finds, and
//! their powers are summed so that the order they were found in does not matter (the estimate's
//! order-free sum): the same bits.

use glam::Vec3;

use crate::photon_map::{
    Rank, Ranked, Ranking, ReceiverPhotons, planar_distance2, plane_coords, select_k_into,
};

/// Texels per side of a tile.
pub(super) const TILE: usize = 64;

/// Candidates per cell of a tile's grid, on average over its square.
const CELL_LOAD: f64 = 4.0;

/// A candidate: in-plane coordinates and index.
#[derive(Clone, Copy, Debug, Default)]
struct Candidate {
    at: [f32; 2],
    item: u32,
}

/// Per-thread buffers, reused from tile to tile: no allocation per texel or per photon once warm.
#[derive(Debug, Default)]
pub(super) struct Scratch {
    /// Candidates as fetched, then sorted by cell.
    fetched: Vec<Candidate>,
    binned: Vec<Candidate>,
    cell_of: Vec<u32>,
    cell_start: Vec<u32>,
    cursor: Vec<u32>,
    /// The photons of a query of the photon map.
    pub(super) ranked: Vec<Ranked>,
    /// The photons of the texel at hand, ranked (the result of a gather).
    pub(super) found: Vec<Rank>,
    /// A scan's candidates within its bound, at the front; as long as the longest `binned` yet
    /// (it only grows, so it is not cleared from tile to tile).
    slots: Vec<Rank>,
}

/// What a tile needs for its candidates.
pub(super) struct TileQuery<'p, F> {
    pub photons: ReceiverPhotons<'p>,
    /// The receiver's plane: the axis and the photons' common coordinate on it.
    pub axis: usize,
    pub at: f32,
    /// The texels' points (only those on the surface).
    pub points: &'p [Vec3],
    /// Whether photon `item` faces the tile's texels (they share one normal).
    pub facing: F,
}

/// The candidates of one tile, binned in the receiver's plane.
pub(super) struct TileGrid {
    axis: usize,
    /// The photons' common coordinate on `axis`.
    at: f32,
    origin: [f64; 2],
    cell: f64,
    /// `1 / cell`.
    per_cell: f64,
    cells: usize,
    /// `cells - 1`, as a float.
    last: f64,
}

/// A texel gathered already whose `k` nearest lie within `radius`: a bound for the next.
#[derive(Clone, Copy, Debug)]
pub(super) struct Known {
    pub point: Vec3,
    pub radius: f64,
}

/// Fetches and bins the candidates of a tile for `k` nearest within `reach`. Returns the grid and
/// the bound the tile's centre gives, or `None` when the tile has no texel.
pub(super) fn tile_knn<F: Fn(u32) -> bool>(
    q: &TileQuery<'_, F>,
    k: usize,
    reach: f64,
    scratch: &mut Scratch,
) -> Option<(TileGrid, Option<Known>)> {
    let (c, h) = centre(q.points)?;
    q.photons
        .k_nearest(c, k, reach, &q.facing, &mut scratch.ranked);
    let known = full(&scratch.ranked, k, q.photons.len()).map(|radius| Known { point: c, radius });
    let bound = known.map_or(reach, |kn| reach.min(h + kn.radius));
    Some((fetch(q, bound, scratch), known))
}

/// The distance to the `k`-th photon if `ranked` holds `k` (or every photon of the receiver).
pub(super) fn full<R: Ranking>(ranked: &[R], k: usize, len: usize) -> Option<f64> {
    let last = ranked.last()?;
    (ranked.len() == k.min(len)).then(|| last.rank().d2().sqrt())
}

/// Fetches and bins the candidates of a tile for a fixed radius `radius`.
pub(super) fn tile_within<F: Fn(u32) -> bool>(
    q: &TileQuery<'_, F>,
    radius: f64,
    scratch: &mut Scratch,
) -> Option<TileGrid> {
    q.points.first()?;
    Some(fetch(q, radius, scratch))
}

/// `x` enlarged past the rounding of the sums it came from.
#[inline]
fn grow(x: f64) -> f64 {
    x * (1.0 + 1e-9) + f64::MIN_POSITIVE
}

/// `|a - b|` in `f64`.
#[inline]
fn distance(a: Vec3, b: Vec3) -> f64 {
    (a.as_dvec3() - b.as_dvec3()).length()
}

/// The centre of the points' bounds and the largest distance from it to a point.
fn centre(points: &[Vec3]) -> Option<(Vec3, f64)> {
    let first = *points.first()?;
    let (lo, hi) = points
        .iter()
        .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p)));
    let c = (lo + hi) * 0.5;
    let h = points
        .iter()
        .map(|&p| distance(p, c))
        .fold(0.0f64, f64::max);
    Some((c, h))
}

/// Fetches and bins the candidates of a tile whose texels' photons all lie within `margin` of them:
/// those in the square about the texels' in-plane bounds, widened by `margin` (every photon
/// within `margin` of a texel differs by at most that from it on each axis).
fn fetch<F: Fn(u32) -> bool>(q: &TileQuery<'_, F>, margin: f64, scratch: &mut Scratch) -> TileGrid {
    scratch.fetched.clear();
    let axis = q.axis;
    let first = plane_coords(q.points[0], axis);
    let (lo, hi) = q.points.iter().fold((first, first), |(lo, hi), &p| {
        let p = plane_coords(p, axis);
        (
            [lo[0].min(p[0]), lo[1].min(p[1])],
            [hi[0].max(p[0]), hi[1].max(p[1])],
        )
    });
    let cc = [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])];
    let half = (0.5 * (hi[0] - lo[0])).max(0.5 * (hi[1] - lo[1]));
    // Every texel lies within `half` of `cc` on each axis (past rounding).
    let radius = grow(grow(half) + grow(margin));
    // A superset of the photons in the square is as good: each texel filters exactly.
    q.photons
        .visit_candidates_in_square(cc, radius, |item, at| {
            if (q.facing)(item) {
                scratch.fetched.push(Candidate { at, item });
            }
        });
    let n = scratch.fetched.len();
    // About `CELL_LOAD` candidates per cell, at most 256 x 256 cells.
    let cells = ((n as f64 / CELL_LOAD).sqrt().ceil() as usize).clamp(1, 256);
    let cell = (2.0 * radius / cells as f64).max(f64::MIN_POSITIVE);
    let grid = TileGrid {
        axis,
        at: q.at,
        origin: [cc[0] - radius, cc[1] - radius],
        cell,
        per_cell: 1.0 / cell,
        cells,
        last: (cells - 1) as f64,
    };
    scratch.cell_start.clear();
    scratch.cell_start.resize(cells * cells + 1, 0);
    scratch.cell_of.clear();
    for cand in &scratch.fetched {
        let (i, j) = grid.cell_of([f64::from(cand.at[0]), f64::from(cand.at[1])]);
        let index = (j * cells + i) as u32;
        scratch.cell_of.push(index);
        scratch.cell_start[index as usize + 1] += 1;
    }
    for i in 0..cells * cells {
        scratch.cell_start[i + 1] += scratch.cell_start[i];
    }
    // Counting sort, stable: each cell keeps the fetch order.
    scratch.binned.clear();
    scratch.binned.resize(n, Candidate::default());
    if scratch.slots.len() < n {
        scratch.slots.resize(n, Rank::new(0.0, 0));
    }
    scratch.cursor.clear();
    scratch
        .cursor
        .extend_from_slice(&scratch.cell_start[..cells * cells]);
    for (cand, &index) in scratch.fetched.iter().zip(&scratch.cell_of) {
        let slot = &mut scratch.cursor[index as usize];
        scratch.binned[*slot as usize] = *cand;
        *slot += 1;
    }
    grid
}

impl TileGrid {
    #[inline]
    fn cell_index(&self, x: f64, o: f64) -> usize {
        // Clamped to `[0, cells - 1]` (NaN to 0: `max` ignores it), then truncated: the floor.
        // At most 255, so `i32` holds it, and converts with fewer instructions than `usize`.
        let c = ((x - o) * self.per_cell).max(0.0).min(self.last);
        c as i32 as usize
    }

    #[inline]
    fn cell_of(&self, p: [f64; 2]) -> (usize, usize) {
        (
            self.cell_index(p[0], self.origin[0]),
            self.cell_index(p[1], self.origin[1]),
        )
    }

    /// Writes every candidate within `bound2` (squared, inclusive when `inclusive`) of `x` to the
    /// front of `scratch.slots`, and returns how many there are.
    fn scan(&self, x: Vec3, bound2: f64, inclusive: bool, scratch: &mut Scratch) -> usize {
        let p = plane_coords(x, self.axis);
        let h = f64::from(x[self.axis]) - f64::from(self.at);
        let h2 = h * h;
        let rp2 = bound2 - h2;
        if !(rp2 >= 0.0) {
            return 0;
        }
        // Kept: `d2 <= bound2`, or `d2 < bound2` (the next smaller double, inclusive).
        let limit = if inclusive {
            bound2
        } else {
            bound2.next_down()
        };
        let rp = rp2.sqrt() * (1.0 + 1e-9);
        let (i0, j0) = self.cell_of([p[0] - rp, p[1] - rp]);
        let (i1, j1) = self.cell_of([p[0] + rp, p[1] + rp]);
        let mut kept = 0;
        // Cells are numbered row by row, so a row's cells within the disc's chord are one run of
        // `binned`. The runs of different rows are disjoint, so the kept candidates, at most
        // `binned.len()`, fit in `slots` (as long as `binned`).
        for j in j0..=j1 {
            // `j` is below 256: the conversion through `u32` is exact, and cheaper.
            let lo = self.origin[1] + f64::from(j as u32) * self.cell;
            let hi = lo + self.cell;
            // The distance from `p` to the row, in its other coordinate.
            let dv = if lo > p[1] {
                lo - p[1]
            } else if p[1] > hi {
                p[1] - hi
            } else {
                0.0
            };
            let chord2 = rp2 - dv * dv * (1.0 - 1e-9);
            if !(chord2 >= 0.0) {
                continue;
            }
            let half = chord2.sqrt() * (1.0 + 1e-9);
            let ia = self.cell_index(p[0] - half, self.origin[0]).max(i0);
            let ib = self.cell_index(p[0] + half, self.origin[0]).min(i1);
            let row = j * self.cells;
            let items = &scratch.binned
                [scratch.cell_start[row + ia] as usize..scratch.cell_start[row + ib + 1] as usize];
            // Branch-free: every candidate is written after the kept ones, and kept by
            // advancing the count.
            let slots = &mut scratch.slots[kept..kept + items.len()];
            let mut n = 0;
            for cand in items {
                let d2 = planar_distance2(cand.at, p, h2);
                slots[n] = Rank::new(d2, cand.item);
                n += usize::from(d2 <= limit);
            }
            kept += n;
        }
        kept
    }

    /// The `k` nearest candidates to `x` within `reach`, ranked, into `scratch.found`; `known`
    /// is a point with the same facing photons whose `k` nearest are known to lie within its
    /// radius.
    ///
    /// A first scan within the known radius plus a fifth of the step from its point usually finds
    /// `k` already, and then they are the nearest `k`; otherwise a second within the radius plus
    /// half the step, then one to the bound.
    pub(super) fn knn(
        &self,
        x: Vec3,
        k: usize,
        reach: f64,
        known: Option<Known>,
        scratch: &mut Scratch,
    ) {
        let reach2 = reach * reach;
        scratch.found.clear();
        let bound2 = match known {
            Some(kn) => {
                let step = distance(x, kn.point);
                let b = grow(kn.radius + grow(step));
                for guess in [kn.radius + 0.2 * step, kn.radius + 0.5 * step] {
                    if guess * guess < (b * b).min(reach2) {
                        let kept = self.scan(x, guess * guess, true, scratch);
                        if kept >= k {
                            select_k_into(&mut scratch.slots[..kept], k, &mut scratch.found);
                            return;
                        }
                    }
                }
                (b * b).min(reach2)
            }
            None => reach2,
        };
        let kept = self.scan(x, bound2, true, scratch);
        select_k_into(&mut scratch.slots[..kept], k, &mut scratch.found);
    }

    /// Every candidate within `radius` of `x` (exclusive), in any order, into
    /// `scratch.found`.
    pub(super) fn within(&self, x: Vec3, radius: f64, scratch: &mut Scratch) {
        let kept = self.scan(x, radius * radius, false, scratch);
        scratch.found.clear();
        scratch.found.extend_from_slice(&scratch.slots[..kept]);
    }
}

/// Every photon within `radius` of `x` (exclusive) that `keep` accepts, in any order, into
/// `out`: the fixed-radius gather of one texel on its own.
pub(super) fn within_one(
    photons: &ReceiverPhotons<'_>,
    x: Vec3,
    radius: f64,
    keep: &impl Fn(u32) -> bool,
    out: &mut Vec<Rank>,
) {
    out.clear();
    let r2 = radius * radius;
    photons.visit_within(x, radius, |item, _, d2| {
        if d2 < r2 && keep(item) {
            out.push(Rank::new(d2, item));
        }
    });
}
