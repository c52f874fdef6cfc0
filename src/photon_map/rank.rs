//! The exact ranking every query shares, the photon map's and the bake's tiles of texels alike:
//! candidates' squared distances computed in `f64` from the `f32` coordinates, ranked by
//! `(distance, index on the receiver)` ([`Rank`]), the `k` best selected; and the margins that
//! make the `f32` trees propose every candidate.

use glam::Vec3;

/// A photon's rank in a query: its squared distance from the query point and its index on the
/// receiver packed in one integer, the distance's bits in the high half, the index in the low.
/// Squared distances are never negative nor NaN, so their bits order as they do, and the integer
/// order is the order of every query: distance, then index.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct Rank(u128);

impl Rank {
    /// The rank of photon `item` at squared distance `d2` (not negative, not NaN).
    #[inline]
    pub(crate) fn new(d2: f64, item: u32) -> Self {
        Self((u128::from(d2.to_bits()) << 64) | u128::from(item))
    }

    /// The squared distance.
    #[inline]
    pub(crate) fn d2(self) -> f64 {
        f64::from_bits((self.0 >> 64) as u64)
    }

    /// The photon's index on its receiver.
    #[inline]
    pub(crate) fn item(self) -> u32 {
        self.0 as u32
    }
}

/// A candidate photon of a receiver: its squared distance from the query point (in `f64`), its
/// index on the receiver and its position. Ranked as its [`Rank`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ranked {
    pub(crate) d2: f64,
    pub(crate) item: u32,
    pub(crate) position: Vec3,
}

/// What the selection of the `k` best ranks: anything with a [`Rank`].
pub(crate) trait Ranking: Copy {
    /// Its rank.
    fn rank(&self) -> Rank;
}

impl Ranking for Rank {
    #[inline]
    fn rank(&self) -> Rank {
        *self
    }
}

impl Ranking for Ranked {
    #[inline]
    fn rank(&self) -> Rank {
        Rank::new(self.d2, self.item)
    }
}

/// Moves the `k` best of `ranked` to its front and returns how many there are (`k`, or all when
/// fewer): the `k`-th best (the worst of them) last among them, the others in any order.
pub(crate) fn partition_k<R: Ranking>(ranked: &mut [R], k: usize) -> usize {
    let n = ranked.len();
    if k == 0 {
        return 0;
    }
    if n > k {
        ranked.select_nth_unstable_by_key(k - 1, R::rank);
        k
    } else {
        if let Some(worst) = (0..n).max_by_key(|&i| ranked[i].rank()) {
            ranked.swap(worst, n - 1);
        }
        n
    }
}

/// Keeps the `k` best of `ranked`, the `k`-th best (the worst kept) last, the others in any
/// order.
pub(crate) fn select_k<R: Ranking>(ranked: &mut Vec<R>, k: usize) {
    let kept = partition_k(ranked, k);
    ranked.truncate(kept);
}

/// The `k` best of `ranked` (reordered) into `out` (replacing its contents), the `k`-th best (the
/// worst kept) last, the others in any order.
pub(crate) fn select_k_into<R: Ranking>(ranked: &mut [R], k: usize, out: &mut Vec<R>) {
    let kept = partition_k(ranked, k);
    out.clear();
    out.extend_from_slice(&ranked[..kept]);
}

/// Keeps the `k` best of `ranked`, in rank order.
pub(crate) fn select<R: Ranking>(ranked: &mut Vec<R>, k: usize) {
    select_k(ranked, k);
    ranked.sort_unstable_by_key(R::rank);
}

/// The two coordinates other than `axis`.
#[inline]
pub(crate) fn in_plane(p: Vec3, axis: usize) -> [f32; 2] {
    [p[(axis + 1) % 3], p[(axis + 2) % 3]]
}

/// The point of plane `axis = at` with in-plane coordinates `c`.
#[inline]
pub(crate) fn from_plane(c: [f32; 2], axis: usize, at: f32) -> Vec3 {
    let mut p = Vec3::ZERO;
    p[axis] = at;
    p[(axis + 1) % 3] = c[0];
    p[(axis + 2) % 3] = c[1];
    p
}

/// Squared distance in `f64`: the metric of every query on a receiver with a 3D tree.
#[inline]
pub(crate) fn distance2(a: Vec3, b: Vec3) -> f64 {
    (a.as_dvec3() - b.as_dvec3()).length_squared()
}

/// Squared distance in `f64` from a photon at in-plane coordinates `c` of a planar receiver to a
/// query point at in-plane coordinates `q` and squared height `h2` above the plane: the metric of
/// every query on a receiver with a 2D tree, `(du^2 + dv^2) + h^2`, evaluated in this order.
#[inline]
pub(crate) fn planar_distance2(c: [f32; 2], q: [f64; 2], h2: f64) -> f64 {
    let du = f64::from(c[0]) - q[0];
    let dv = f64::from(c[1]) - q[1];
    du * du + dv * dv + h2
}

/// The in-plane coordinates of `p` for plane axis `axis`, in `f64`.
#[inline]
pub(crate) fn plane_coords(p: Vec3, axis: usize) -> [f64; 2] {
    [f64::from(p[(axis + 1) % 3]), f64::from(p[(axis + 2) % 3])]
}

/// The radius to ask the `f32` tree for so that it proposes every photon within `radius` (exact
/// `f64` metric) of a query point whose coordinates are at most `scale` in magnitude: the tree's
/// differences of coordinates round by up to an ulp of the larger.
#[inline]
pub(crate) fn tree_radius2(radius: f64, scale: f32) -> f32 {
    if !radius.is_finite() {
        return f32::INFINITY;
    }
    let r = radius * (1.0 + 1e-5) + 1e-6 * (f64::from(scale) + radius);
    // Never zero: the tree's test may be strict, and a photon at distance 0 must be found.
    ((r * r) as f32).max(f32::MIN_POSITIVE)
}

/// The half-width to ask the `f32` tree's Chebyshev (max-norm) query for so that it proposes every
/// photon within `half` of a query point on every axis (exact arithmetic), for a query point whose
/// coordinates are at most `scale` in magnitude and were rounded to `f32`: as [`tree_radius2`].
#[inline]
pub(crate) fn tree_half_width(half: f64, scale: f32) -> f32 {
    if !half.is_finite() {
        return f32::INFINITY;
    }
    let r = half * (1.0 + 1e-5) + 1e-6 * (f64::from(scale) + half);
    (r as f32).max(f32::MIN_POSITIVE)
}

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::{Rank, Ranked, Ranking, partition_k, select, select_k, select_k_into};
    use crate::sampling::uniform;

    /// The oracle: every candidate sorted by (squared distance, index), the first `k`.
    fn oracle(candidates: &[(f64, u32)], k: usize) -> Vec<(f64, u32)> {
        let mut all = candidates.to_vec();
        all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        all.truncate(k);
        all
    }

    /// `n` candidates with distinct indices (shuffled, with gaps) whose squared distances take
    /// `distinct` values (zero among them): few values, many ties.
    fn candidates(seed: u64, n: usize, distinct: usize) -> Vec<(f64, u32)> {
        let mut items: Vec<u32> = (0..n as u32).map(|i| 3 * i + (i % 2)).collect();
        for i in (1..n).rev() {
            let j = ((uniform(seed, i as u64, 0) * (i + 1) as f32) as usize).min(i);
            items.swap(i, j);
        }
        items
            .iter()
            .enumerate()
            .map(|(i, &item)| {
                let v = ((uniform(seed, i as u64, 1) * distinct as f32) as usize).min(distinct - 1);
                (0.25 * v as f64, item)
            })
            .collect()
    }

    fn pairs<R: Ranking>(ranked: &[R]) -> Vec<(f64, u32)> {
        ranked
            .iter()
            .map(|r| (r.rank().d2(), r.rank().item()))
            .collect()
    }

    /// The `k` best in any order but the worst last, as the oracle's: the same set, the same last.
    fn assert_k_best(got: &[(f64, u32)], want: &[(f64, u32)]) {
        assert_eq!(got.len(), want.len());
        assert_eq!(got.last(), want.last());
        let mut sorted = got.to_vec();
        sorted.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        assert_eq!(sorted, want);
    }

    #[test]
    fn rank_orders_by_distance_then_index() {
        let distances = [
            0.0,
            f64::from_bits(1),
            f64::MIN_POSITIVE,
            1e-300,
            0.5,
            1.0,
            1.0f64.next_up(),
            2.0,
            1e300,
            f64::MAX,
            f64::INFINITY,
        ];
        let items = [0, 1, 7, u32::MAX - 1, u32::MAX];
        for &a in &distances {
            for &i in &items {
                let ra = Rank::new(a, i);
                assert_eq!((ra.d2().to_bits(), ra.item()), (a.to_bits(), i));
                for &b in &distances {
                    for &j in &items {
                        let want = a.total_cmp(&b).then(i.cmp(&j));
                        assert_eq!(ra.cmp(&Rank::new(b, j)), want, "{a} {i} vs {b} {j}");
                    }
                }
            }
        }
    }

    #[test]
    fn selections_match_the_brute_force_oracle() {
        let mut seed = 0;
        for n in [0usize, 1, 2, 3, 5, 16, 17, 100, 333] {
            for distinct in [1, 2, 3, 7, n.max(1)] {
                for k in [0, 1, 2, n / 2, n.saturating_sub(1), n, n + 3] {
                    seed += 1;
                    let all = candidates(seed, n, distinct);
                    let want = oracle(&all, k);
                    let ranks: Vec<Rank> = all.iter().map(|&(d2, i)| Rank::new(d2, i)).collect();
                    let ranked: Vec<Ranked> = all
                        .iter()
                        .map(|&(d2, item)| Ranked {
                            d2,
                            item,
                            position: Vec3::splat(item as f32),
                        })
                        .collect();

                    let mut sorted = ranked.clone();
                    select(&mut sorted, k);
                    assert_eq!(pairs(&sorted), want, "select, n {n} k {k}");
                    assert!(
                        sorted
                            .iter()
                            .all(|r| r.position == Vec3::splat(r.item as f32))
                    );
                    let mut sorted = ranks.clone();
                    select(&mut sorted, k);
                    assert_eq!(pairs(&sorted), want);

                    let mut kept = ranks.clone();
                    select_k(&mut kept, k);
                    assert_k_best(&pairs(&kept), &want);
                    let mut kept = ranked.clone();
                    select_k(&mut kept, k);
                    assert_k_best(&pairs(&kept), &want);

                    let mut scratch = ranks.clone();
                    let mut out = vec![Rank::new(9.0, 9)];
                    select_k_into(&mut scratch, k, &mut out);
                    assert_k_best(&pairs(&out), &want);

                    let mut front = ranks.clone();
                    assert_eq!(partition_k(&mut front, k), want.len());
                    assert_k_best(&pairs(&front[..want.len()]), &want);
                }
            }
        }
    }
}
