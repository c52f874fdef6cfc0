//! The gathering estimates of a bake: every texel's `k` nearest photons, weighted by the
//! receiver's BRDF and the estimator's kernel, band by band of tiles.

use glam::Vec3;

use super::border::Border;
use super::gather;
use crate::brdf::Brdf;
use crate::error::{Error, Result};
use crate::photon_map::{Rank, Ranking, ReceiverPhotons};
use crate::scene::SurfacePoint;

/// What every texel of a bake shares.
pub(super) struct Setup<'a> {
    pub(super) photons: ReceiverPhotons<'a>,
    pub(super) k: usize,
    pub(super) min_photons: usize,
    pub(super) reach: f32,
    /// The kernel radius of [`Estimator::Splat`](super::Estimator::Splat).
    pub(super) splat: Option<f32>,
    pub(super) brdf: &'a dyn Brdf,
    /// The BRDF's value if it is the same for every direction.
    pub(super) constant: Option<Vec3>,
    pub(super) scale: f32,
    /// The weight of the `k`-th nearest photon, the one on the disc's boundary: 1 for the
    /// paper's estimate, 1/2 for [`Estimator::BoundaryCorrected`](super::Estimator::BoundaryCorrected), 0 for the unbiased one.
    pub(super) last: f32,
    /// The receiver's border, where the estimate divides by the disc's area on the surface
    /// rather than `pi r^2` ([`Estimator::Auto`](super::Estimator::Auto) on photons).
    pub(super) border: Option<&'a Border>,
    /// Every sum of up to `k` of the receiver's powers, each whole or halved, is exact in `f64`
    /// ([`ReceiverPhotons::power_span`]).
    pub(super) exact_sums: bool,
    pub(super) coherent: bool,
}

/// Per-thread buffers of a band of tiles.
#[derive(Default)]
pub(super) struct Band {
    scratch: gather::Scratch,
    /// Texel indices in the band, and their points, of the tile at hand.
    texels: Vec<usize>,
    points: Vec<Vec3>,
}

impl Band {
    /// Takes the texels on the surface of the tile of columns `col..col + gather::TILE` of the
    /// band's `rows` rows (`points` row by row, `width` wide): their indices and positions, and
    /// the first one's normal with whether all share it. `None` for a tile off the surface.
    fn collect(
        &mut self,
        points: &[Option<SurfacePoint>],
        col: usize,
        rows: usize,
        width: usize,
    ) -> Option<(Vec3, bool)> {
        self.texels.clear();
        self.points.clear();
        let mut normal = None;
        let mut shared = true;
        for row in 0..rows {
            for c in col..(col + gather::TILE).min(width) {
                let i = row * width + c;
                if let Some(sp) = &points[i] {
                    self.texels.push(i);
                    self.points.push(sp.position);
                    match normal {
                        None => normal = Some(sp.normal),
                        Some(n) => shared &= n == sp.normal,
                    }
                }
            }
        }
        normal.map(|n| (n, shared))
    }
}

impl Setup<'_> {
    /// Bakes one band of `gather::TILE` rows (fewer at the bottom), tile by tile.
    pub(super) fn band(
        &self,
        band: &mut Band,
        texels: &mut [f32],
        points: &[Option<SurfacePoint>],
        width: usize,
    ) -> Result<()> {
        let rows = points.len() / width;
        for col in (0..width).step_by(gather::TILE) {
            let Some((normal, shared)) = band.collect(points, col, rows, width) else {
                continue;
            };
            let photons = self.photons;
            let (grid, mut known) = self.tile_grid(band, normal, shared);
            // The first texel of the row before: the bound of the next row's first texel.
            let mut row_first: Option<(usize, Option<gather::Known>)> = None;
            for (&i, &x) in band.texels.iter().zip(&band.points) {
                let n = points[i].map_or(normal, |sp| sp.normal);
                let facing = photons.facing(n);
                let scratch = &mut band.scratch;
                let value = match (self.splat, &grid) {
                    (Some(r), Some(grid)) => {
                        grid.within(x, f64::from(r), scratch);
                        self.splat_value(&mut scratch.found, n, r)?
                    }
                    (Some(r), None) => {
                        gather::within_one(&photons, x, f64::from(r), &facing, &mut scratch.found);
                        self.splat_value(&mut scratch.found, n, r)?
                    }
                    (None, Some(grid)) => {
                        let row = i / width;
                        let first = row_first.is_none_or(|(r, _)| r != row);
                        let bound = if first {
                            row_first.map_or(known, |(_, kn)| kn)
                        } else {
                            known
                        };
                        grid.knn(x, self.k, f64::from(self.reach), bound, scratch);
                        known = gather::full(&scratch.found, self.k, photons.len())
                            .map(|radius| gather::Known { point: x, radius });
                        if first {
                            row_first = Some((row, known));
                        }
                        self.knn_value(&mut scratch.found, x, n)?
                    }
                    (None, None) => {
                        photons.k_nearest(
                            x,
                            self.k,
                            f64::from(self.reach),
                            &facing,
                            &mut scratch.ranked,
                        );
                        // Ranked already: the `k`-th nearest last.
                        scratch.found.clear();
                        scratch
                            .found
                            .extend(scratch.ranked.iter().map(Ranking::rank));
                        self.knn_value(&mut scratch.found, x, n)?
                    }
                };
                texels[i * 3..i * 3 + 3].copy_from_slice(&value.to_array());
            }
        }
        Ok(())
    }

    /// The grid of candidates of the tile `band` holds, and for the k-NN estimators the bound
    /// its centre's search gives: where the tile is baked as one (coherent, on a plane, one
    /// `normal` for all, `shared`), otherwise none.
    fn tile_grid(
        &self,
        band: &mut Band,
        normal: Vec3,
        shared: bool,
    ) -> (Option<gather::TileGrid>, Option<gather::Known>) {
        let plane = self.photons.plane();
        let tiled = self.coherent && shared && plane.is_some();
        let photons = self.photons;
        let facing = photons.facing(normal);
        match plane {
            Some((axis, at)) if tiled => {
                let query = gather::TileQuery {
                    photons,
                    axis,
                    at,
                    points: &band.points,
                    facing,
                };
                match self.splat {
                    Some(r) => (
                        gather::tile_within(&query, f64::from(r), &mut band.scratch),
                        None,
                    ),
                    None => match gather::tile_knn(
                        &query,
                        self.k,
                        f64::from(self.reach),
                        &mut band.scratch,
                    ) {
                        Some((grid, known)) => (Some(grid), known),
                        None => (None, None),
                    },
                }
            }
            _ => (None, None),
        }
    }

    fn brdf(&self, item: u32, n: Vec3) -> Result<Vec3> {
        let f = self.brdf.eval(self.photons.direction(item), n);
        if !(f.is_finite() && f.min_element() >= 0.0) {
            return Err(Error::InvalidBrdfValue {
                value: f.to_array(),
            });
        }
        Ok(f)
    }

    /// The k-NN estimate at `x` (normal `n`) from the texel's photons: the `k`-th nearest last
    /// (when there are `k`), the others in any order.
    fn knn_value(&self, found: &mut [Rank], x: Vec3, n: Vec3) -> Result<Vec3> {
        if found.len() < self.min_photons {
            return Ok(Vec3::ZERO);
        }
        let k = self.k;
        let full = found.len() == k;
        // The boundary photon weighted less than the others (`self.last`).
        let half = full && self.last != 1.0;
        let last = found.len() - 1;
        // A pile of coincident photons (r_k = 0) would give an infinite estimate: the radius
        // never falls below a thousandth of the reach.
        let r = if full {
            (found[last].d2().sqrt() as f32).max(self.reach * 1e-3)
        } else {
            self.reach
        };
        // The photon's weight: one, and `self.last` for the boundary photon.
        let shape = |i: usize| -> f32 { if half && i == last { self.last } else { 1.0 } };
        let sum = match self.constant {
            // A diffuse BRDF, and powers whose sums are all exact in `f64` (their exponents span
            // little): the sum in any order is the same bits, with no check per texel. With the
            // boundary photon at half weight, the sum of all less half of it: the sum of all is
            // exact, and so is the difference (it is such a sum too, so a double holds it).
            Some(f) if self.exact_sums => {
                let mut sum = glam::DVec3::ZERO;
                for r in found.iter() {
                    sum += self.photons.power(r.item()).as_dvec3();
                }
                if half {
                    let p = self.photons.power(found[last].item());
                    sum -= (p * (1.0 - self.last)).as_dvec3();
                }
                f * sum.as_vec3()
            }
            // A diffuse BRDF: the powers summed, then weighted once (and nothing can fail).
            Some(f) => {
                let power = |i: usize, rank: Rank| {
                    let p = self.photons.power(rank.item());
                    Ok::<_, std::convert::Infallible>(if half && i == last {
                        p * shape(i)
                    } else {
                        p
                    })
                };
                let Ok(sum) = sum_exactly(found, true, power);
                f * sum
            }
            None => {
                let weight = |i: usize, rank: Rank| -> Result<Vec3> {
                    let w = self.brdf(rank.item(), n)? * self.photons.power(rank.item());
                    Ok(w * shape(i))
                };
                sum_exactly(found, true, weight)?
            }
        };
        let value = match self.border {
            // `scale` is the attenuation over `pi`: over the disc's area on the surface, the
            // attenuation over that area.
            Some(border) => {
                let area = border.disc_area(x, n, r);
                sum * ((f64::from(self.scale) * std::f64::consts::PI / area) as f32)
            }
            None => sum * (self.scale / (r * r)),
        };
        if !value.is_finite() {
            return Err(Error::NonFiniteEstimate);
        }
        Ok(value)
    }

    /// The fixed-radius estimate: each photon within `radius` weighted by the 2D Epanechnikov
    /// kernel `2 (1 - d^2 / r^2) / (pi r^2)`.
    fn splat_value(&self, found: &mut [Rank], n: Vec3, radius: f32) -> Result<Vec3> {
        let r2 = f64::from(radius) * f64::from(radius);
        let weight = |_: usize, r: Rank| -> Result<Vec3> {
            let kernel = (1.0 - r.d2() / r2) as f32;
            let p = self.photons.power(r.item()) * kernel;
            Ok(match self.constant {
                Some(_) => p,
                None => self.brdf(r.item(), n)? * p,
            })
        };
        let sum = sum_exactly(found, false, weight)?;
        let sum = self.constant.map_or(sum, |f| f * sum);
        let value = sum * (2.0 * self.scale / (radius * radius));
        if !value.is_finite() {
            return Err(Error::NonFiniteEstimate);
        }
        Ok(value)
    }
}

/// The sum of `weight(i, photon)` over `found`, the same bits whatever the order of `found`
/// (except its last entry when `keep_last`: it stays last).
///
/// Summed in `f64`, the sum of `f32` values whose exponents (per channel) span at most
/// `28 - bits(n)` is exact: every partial sum is a whole number of the smallest value's units
/// below `2^53` of them. Then the order does not matter, and the `f32` result is that exact sum
/// rounded once. Otherwise (weights of wildly different sizes) the values are summed in `f32` in
/// photon index order (the last entry last, if kept).
fn sum_exactly<E>(
    found: &mut [Rank],
    keep_last: bool,
    weight: impl Fn(usize, Rank) -> Result<Vec3, E>,
) -> Result<Vec3, E> {
    let n = found.len();
    let mut sum = glam::DVec3::ZERO;
    // Per channel, the largest value's bits and the smallest non-zero one's bits less one (a
    // zero wraps to the largest `u32`, so it never counts): for non-negative floats the bits
    // order as the values do.
    let (mut hi, mut lo) = (glam::UVec3::ZERO, glam::UVec3::MAX);
    for (i, &r) in found.iter().enumerate() {
        let w = weight(i, r)?;
        let bits = glam::UVec3::new(w.x.to_bits(), w.y.to_bits(), w.z.to_bits()) & 0x7fff_ffff;
        hi = hi.max(bits);
        lo = lo.min(bits.wrapping_sub(glam::UVec3::ONE));
        sum += w.as_dvec3();
    }
    // The exponent fields; subnormals count as the smallest normal exponent.
    let exponent = |b: u32| (b >> 23).max(1);
    let limit = 28u32.saturating_sub(usize::BITS - n.leading_zeros());
    let exact = (0..3).all(|c| lo[c] == u32::MAX || exponent(hi[c]) - exponent(lo[c] + 1) <= limit);
    if exact {
        return Ok(sum.as_vec3());
    }
    let sorted = if keep_last { n - 1 } else { n };
    found[..sorted].sort_unstable_by_key(|r| r.item());
    let mut sum = Vec3::ZERO;
    for (i, &r) in found.iter().enumerate() {
        sum += weight(i, r)?;
    }
    Ok(sum)
}
