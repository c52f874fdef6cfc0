//! The estimators that deposit flux into the texture: [`Estimator::Footprint`] and
//! [`Estimator::Beams`](super::Estimator::Beams).
//!
//! Each photon or beam is mapped into texel coordinates (`x` = column, `y` = row, texel `(i, j)`
//! covering `[i, i + 1] x [j, j + 1]`) by the receiver's inverse mapping and spreads its flux over
//! the texels with weights that sum to one, so the texture holds exactly the flux deposited. The
//! texture is cut into bands of rows baked in parallel; each band takes the items that reach it in
//! emission order, so the sums are the same bits at any thread count.
//!
//! [`Estimator::Footprint`]: super::Estimator::Footprint

use glam::{DVec2, DVec3, Vec2, Vec3};
use rayon::prelude::*;

use crate::error::Result;
use crate::geometry::{SmallPolygon, counting_sort, texel_areas};
use crate::progress::Progress;
use crate::scene::SurfacePoint;

/// Rows of a band.
const BAND: usize = 16;

/// A point of flux (a photon) in texel coordinates, spread by the separable footprint kernel.
#[derive(Clone, Copy, Debug)]
pub(super) struct Point {
    pub at: Vec2,
    pub power: Vec3,
    pub direction: Vec3,
    /// The unit normal of the element it landed on.
    pub normal: Vec3,
}

/// A polygon of flux (a beam) in texel coordinates, spread evenly over its area (corners in
/// order; a triangle repeats its third), and over the image of a sun's disc (`disc.rs`).
#[derive(Clone, Copy, Debug)]
pub(super) struct Polygon {
    pub corners: [Vec2; 4],
    /// The disc's image in texel coordinates ([`Beam::spread`](crate::trace::Beam::spread)
    /// mapped into the texture); zero for light of one direction.
    pub spread: [Vec2; 2],
    pub power: Vec3,
    pub direction: Vec3,
    /// The unit normal of the element it landed on.
    pub normal: Vec3,
}

/// The rows `lo..=hi` a point reaches with kernel half-width `blur` (a point beyond the texture
/// folds into its border rows).
fn point_rows(p: &Point, blur: f64, height: usize) -> (usize, usize) {
    let y = f64::from(p.at.y);
    (clamp_row(y - blur, height), clamp_row(y + blur, height))
}

/// The rows a polygon covers, or `None` if none of `0..height`.
fn polygon_rows(p: &Polygon, height: usize) -> Option<(usize, usize)> {
    let (lo, hi) = p
        .corners
        .iter()
        .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), c| {
            (a.min(c.y), b.max(c.y))
        });
    let reach = f64::from(super::disc::reach_in_rows(p.spread));
    let (lo, hi) = (f64::from(lo) - reach, f64::from(hi) + reach);
    (hi >= 0.0 && lo < height as f64).then(|| (clamp_row(lo, height), clamp_row(hi, height)))
}

fn clamp_row(y: f64, height: usize) -> usize {
    (y.floor().max(0.0) as usize).min(height - 1)
}

/// The texel weights of the separable kernel: a texel box convolved with a tent of half-width
/// `blur` texels (a box alone at zero). `F` is the tent's cumulative distribution.
fn tent_cdf(t: f64, blur: f64) -> f64 {
    if blur <= 0.0 {
        // The texel box alone, half-open: a point at `x = i` is in texel `i`.
        return if t > 0.0 { 1.0 } else { 0.0 };
    }
    if t <= -blur {
        0.0
    } else if t <= 0.0 {
        let s = t + blur;
        s * s / (2.0 * blur * blur)
    } else if t < blur {
        let s = blur - t;
        1.0 - s * s / (2.0 * blur * blur)
    } else {
        1.0
    }
}

/// Calls `f(index, weight)` for the texels `0..n` along one axis that a point at `x` reaches,
/// the kernel's spill beyond either end folded into the end texel, so the weights sum to one.
fn axis_weights(x: f64, blur: f64, n: usize, mut f: impl FnMut(usize, f64)) {
    let last = n - 1;
    let lo = ((x - blur).floor().max(0.0) as usize).min(last);
    let hi = ((x + blur).floor().max(0.0) as usize).min(last);
    for i in lo..=hi {
        let below = if i == 0 {
            0.0
        } else {
            tent_cdf(i as f64 - x, blur)
        };
        let above = if i == last {
            1.0
        } else {
            tent_cdf((i + 1) as f64 - x, blur)
        };
        let w = above - below;
        if w > 0.0 {
            f(i, w);
        }
    }
}

/// Calls `f(column, row, fraction)` for each texel of rows `rows` (and columns `0..width`) the
/// polygon covers, with the fraction of the polygon's area inside it (exact coverage: the texels
/// it covers whole by their area, those its outline crosses by clipping, row by row and column
/// by column). A polygon of no area puts everything in the texel of its centroid.
fn cover(
    corners: &[DVec2; 4],
    width: usize,
    height: usize,
    rows: (usize, usize),
    mut f: impl FnMut(usize, usize, f64),
) {
    if let Some((poly, total)) = spread(corners, width, height, rows, &mut f) {
        texel_areas(&poly, width, rows, |i, j, a| f(i, j, a / total));
    }
}

/// A polygon of no area, or within one texel, put whole into that texel (if one of rows `rows`)
/// by `f`; any other returned with twice its area, to be spread over its texels.
fn spread(
    corners: &[DVec2; 4],
    width: usize,
    height: usize,
    rows: (usize, usize),
    f: &mut impl FnMut(usize, usize, f64),
) -> Option<(SmallPolygon, f64)> {
    let poly = SmallPolygon::new(corners);
    let total = poly.twice_area().abs();
    let (lo, hi) = poly.bounds();
    let in_one = lo.x.floor() == hi.x.floor() && lo.y.floor() == hi.y.floor();
    // Below this (in texels squared) a polygon is a point: it cannot be cut meaningfully.
    if total <= 1e-18 || in_one {
        let c = if total <= 1e-18 {
            corners.iter().copied().sum::<DVec2>() / 4.0
        } else {
            (lo + hi) * 0.5
        };
        let (x, y) = (c.x.floor(), c.y.floor());
        if x >= 0.0 && y >= 0.0 && (x as usize) < width && (y as usize) < height {
            let (x, y) = (x as usize, y as usize);
            if (rows.0..=rows.1).contains(&y) {
                f(x, y, 1.0);
            }
        }
        return None;
    }
    Some((poly, total))
}

/// What a scatter bake needs of the texels.
pub(super) struct Texels<'a> {
    pub width: usize,
    pub height: usize,
    /// Each texel's surface point, `None` off the surface.
    pub points: &'a [Option<SurfacePoint>],
    /// Each texel's area on the surface.
    pub areas: &'a [f32],
}

/// Deposits `items` into `out` (RGB rows of `texels.width`): each texel gets
/// `sum weight * f(direction, n) * power / area * scale`, `f` the receiver's BRDF (given as
/// `brdf`), only for items arriving at the front of the texel's surface. The kernel of points
/// has half-width `blur` texels. Reports each band's texels to `progress` and stops with
/// [`Error::Cancelled`](crate::Error::Cancelled) at the next band once it is cancelled.
#[allow(clippy::too_many_arguments)] // the bake's parts, passed apart so each stays borrowed alone
pub(super) fn deposit(
    polygons: &[Polygon],
    points: &[Point],
    blur: f64,
    texels: &Texels<'_>,
    scale: f32,
    brdf: &(dyn Fn(Vec3, Vec3) -> Vec3 + Sync),
    progress: Option<&Progress>,
    out: &mut [f32],
) -> Result<()> {
    let items = Items {
        polygons,
        points,
        blur,
        texels,
        brdf,
    };
    let (width, height) = (texels.width, texels.height);
    let (starts, lists) = items.by_band(height.div_ceil(BAND));
    if let Some(p) = progress {
        p.check()?;
    }
    out.par_chunks_mut(width * 3 * BAND)
        .enumerate()
        .try_for_each(|(band, rows_out)| {
            if let Some(p) = progress {
                p.check()?;
            }
            let first = band * BAND;
            let last = (first + BAND).min(height) - 1;
            let sums = items.sums(&lists[starts[band]..starts[band + 1]], first, last);
            for (local, s) in sums.iter().enumerate() {
                let t = first * width + local;
                let area = texels.areas[t];
                if area > 0.0 && texels.points[t].is_some() {
                    let v = (*s / f64::from(area) * f64::from(scale)).as_vec3();
                    rows_out[local * 3..local * 3 + 3].copy_from_slice(&v.to_array());
                }
            }
            if let Some(p) = progress {
                p.advance(sums.len() as u64);
            }
            Ok(())
        })
}

/// The items of a scatter bake and what spreads them, shared by its bands.
struct Items<'a> {
    polygons: &'a [Polygon],
    points: &'a [Point],
    blur: f64,
    texels: &'a Texels<'a>,
    brdf: &'a (dyn Fn(Vec3, Vec3) -> Vec3 + Sync),
}

impl Items<'_> {
    /// Each of `bands` bands' items (the polygons, then the points, by index), in order: the
    /// start of each band's list and the lists.
    fn by_band(&self, bands: usize) -> (Vec<usize>, Vec<u32>) {
        let height = self.texels.height;
        let mut ranges: Vec<Option<(usize, usize)>> = self
            .polygons
            .par_iter()
            .map(|p| polygon_rows(p, height))
            .collect();
        ranges.par_extend(
            self.points
                .par_iter()
                .map(|p| Some(point_rows(p, self.blur, height))),
        );
        counting_sort(bands, ranges.len(), |i| {
            ranges[i]
                .map(|(lo, hi)| lo / BAND..=hi / BAND)
                .into_iter()
                .flatten()
        })
    }

    /// The sums over rows `first..=last` of the items `band` (indices as [`Items::by_band`]
    /// gives them), each texel's `weight * f(direction, n) * power`.
    fn sums(&self, band: &[u32], first: usize, last: usize) -> Vec<DVec3> {
        let (width, height, blur) = (self.texels.width, self.texels.height, self.blur);
        let (polygons, points, brdf) = (self.polygons, self.points, self.brdf);
        let texel_points = self.texels.points;
        let mut sums = vec![DVec3::ZERO; (last - first + 1) * width];
        let mut add = |col: usize, row: usize, weight: f64, item: &mut Deposit| {
            let Some(side) = texel_points[row * width + col].map(|sp| sp.normal) else {
                return;
            };
            if let Some(v) = item.value(side, brdf) {
                sums[(row - first) * width + col] += v * weight;
            }
        };
        for &index in band {
            let index = index as usize;
            if index >= polygons.len() {
                let p = &points[index - polygons.len()];
                let mut item = Deposit::new(p.power, p.direction, p.normal);
                let at = p.at.as_dvec2();
                let mut xs = [(0usize, 0.0f64); 8];
                let mut nx = 0;
                axis_weights(at.x, blur, width, |i, w| {
                    if nx < xs.len() {
                        xs[nx] = (i, w);
                        nx += 1;
                    }
                });
                axis_weights(at.y, blur, height, |j, wy| {
                    if (first..=last).contains(&j) {
                        for &(i, wx) in &xs[..nx] {
                            add(i, j, wx * wy, &mut item);
                        }
                    }
                });
            } else {
                let p = &polygons[index];
                let mut item = Deposit::new(p.power, p.direction, p.normal);
                let corners = p.corners.map(|c| c.as_dvec2());
                super::disc::each_copy(&corners, p.spread, |copy, share| {
                    cover(copy, width, height, (first, last), |i, j, w| {
                        add(i, j, w * share, &mut item);
                    });
                });
            }
        }
        sums
    }
}

/// One item's flux as it reaches the texels: through the BRDF at the item's own element, whose
/// normal decides its facing and the BRDF's (a texel may cover two charts of different planes),
/// turned to each texel's side of the surface. The BRDF is evaluated once for each side.
struct Deposit {
    power: Vec3,
    direction: Vec3,
    normal: Vec3,
    /// `direction . normal` (negated exactly for the other side).
    facing: f32,
    /// `f(direction, n) * power` for `n` the normal and its opposite, once evaluated.
    values: [Option<DVec3>; 2],
}

impl Deposit {
    fn new(power: Vec3, direction: Vec3, normal: Vec3) -> Self {
        Self {
            power,
            direction,
            normal,
            facing: direction.dot(normal),
            values: [None; 2],
        }
    }

    /// `f(direction, n) * power` for a texel whose surface faces `side`, `n` the normal turned
    /// to that side; `None` if the item arrives at the texel's back.
    #[inline]
    fn value(&mut self, side: Vec3, brdf: &dyn Fn(Vec3, Vec3) -> Vec3) -> Option<DVec3> {
        let turned = self.normal.dot(side) < 0.0;
        if (if turned { -self.facing } else { self.facing }) >= 0.0 {
            return None;
        }
        let (direction, power) = (self.direction, self.power);
        let n = if turned { -self.normal } else { self.normal };
        Some(
            *self.values[usize::from(turned)]
                .get_or_insert_with(|| (brdf(direction, n) * power).as_dvec3()),
        )
    }
}

/// Texel coordinates from texture coordinates: `x` = `u W`, `y` = `(1 - v) H`.
pub(super) fn texel_coordinates(uv: Vec2, width: usize, height: usize) -> Vec2 {
    DVec2::new(
        f64::from(uv.x) * width as f64,
        (1.0 - f64::from(uv.y)) * height as f64,
    )
    .as_vec2()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::texel_pieces;
    use proptest::prelude::*;

    /// The texels and the bits of their weights that [`cover`] gives over a 64 x 64 texture,
    /// or (`clipping`) the oracle: the polygon clipped to every texel it reaches.
    fn covered(
        corners: &[DVec2; 4],
        rows: (usize, usize),
        clipping: bool,
    ) -> Vec<(usize, usize, u64)> {
        let (width, height) = (64, 64);
        let mut out = Vec::new();
        let mut f = |i, j, w: f64| out.push((i, j, w.to_bits()));
        if !clipping {
            cover(corners, width, height, rows, f);
        } else if let Some((poly, total)) = spread(corners, width, height, rows, &mut f) {
            texel_pieces(&poly, width, rows, |i, j, piece| {
                let a = piece.twice_area().abs();
                if a > 0.0 {
                    f(i, j, a / total);
                }
            });
        }
        out
    }

    /// A footprint as beams make them: a triangle (repeating its third corner), a
    /// parallelogram or a trapezoid, of one texel's tenth to tens of texels, slivers among them,
    /// turned (or left along the axes), anywhere over and beyond a 64 x 64 texture, its `f32`
    /// corners snapped in part to half or whole texels.
    fn footprint() -> impl Strategy<Value = [DVec2; 4]> {
        (
            (-8.0..72.0f32, -8.0..72.0f32),
            (
                prop_oneof![0.05..1.0f32, 1.0..40.0f32],
                prop_oneof![Just(1.0f32), 1e-4..1.0f32],
            ),
            (
                prop_oneof![Just(0.0f32), 0.0..std::f32::consts::TAU],
                -0.9..0.9f32,
                0.2..1.0f32,
            ),
            (0u8..3, 0u8..3),
        )
            .prop_map(
                |((cx, cy), (size, aspect), (angle, shear, top), (kind, snap))| {
                    let top = if kind == 2 { top } else { 1.0 };
                    let base = [(-1.0, -1.0), (1.0, -1.0), (top, 1.0), (-top, 1.0)];
                    let (sin, cos) = angle.sin_cos();
                    let mut c = base.map(|(x, y): (f32, f32)| {
                        let (x, y) = (x * size + shear * y * size * aspect, y * size * aspect);
                        let p = Vec2::new(cx + x * cos - y * sin, cy + x * sin + y * cos);
                        match snap {
                            1 => (p * 2.0).round() / 2.0,
                            2 => p.round(),
                            _ => p,
                        }
                    });
                    if kind == 0 {
                        c[3] = c[2];
                    }
                    c.map(|p| p.as_dvec2())
                },
            )
    }

    proptest! {
        /// The rasterised coverage is the clipped one: the same texels in the same order, each
        /// weight the same bits, over the whole texture and over a band of its rows.
        #[test]
        fn rasterised_coverage_is_the_clipped_one(
            corners in footprint(),
            band in (0usize..64, 0usize..64),
        ) {
            for rows in [(0, 63), (band.0.min(band.1), band.0.max(band.1))] {
                prop_assert_eq!(covered(&corners, rows, false), covered(&corners, rows, true));
            }
        }
    }

    #[test]
    fn degenerate_footprints_cover_as_clipping_does() {
        let v = |x: f64, y: f64| DVec2::new(x, y);
        for corners in [
            // No area, within one texel, off the texture, not finite.
            [v(1.0, 1.0), v(3.0, 3.0), v(5.0, 5.0), v(5.0, 5.0)],
            [v(1.1, 1.2), v(1.8, 1.3), v(1.5, 1.9), v(1.5, 1.9)],
            [v(-9.0, 1.0), v(-3.0, 1.0), v(-3.0, 6.0), v(-9.0, 6.0)],
            [v(1.0, 1.0), v(f64::NAN, 3.0), v(5.0, 5.0), v(2.0, 5.0)],
            [v(1.0, 1.0), v(f64::INFINITY, 3.0), v(5.0, 5.0), v(2.0, 5.0)],
            // Not convex (a dart) and folded (a bow tie).
            [v(0.5, 0.5), v(7.5, 3.0), v(0.5, 7.5), v(3.0, 4.0)],
            [v(0.5, 0.5), v(7.5, 7.5), v(7.5, 0.5), v(0.5, 7.5)],
        ] {
            for rows in [(0, 7), (2, 5)] {
                let got = covered(&corners, rows, false);
                assert_eq!(
                    got,
                    covered(&corners, rows, true),
                    "{corners:?} rows {rows:?}"
                );
            }
        }
    }

    #[test]
    fn tent_weights_sum_to_one() {
        for blur in [0.0, 0.3, 1.0, 2.5] {
            for x in [0.0, 0.2, 3.7, 9.99, 10.0, -3.0, 14.0] {
                let mut sum = 0.0;
                axis_weights(x, blur, 10, |_, w| sum += w);
                assert!((sum - 1.0).abs() < 1e-12, "blur {blur} x {x}: {sum}");
            }
        }
    }

    #[test]
    fn coverage_sums_to_one_and_is_exact() {
        // A unit square at (0.5, 0.5): a quarter in each of four texels.
        let sq = [(0.5, 0.5), (1.5, 0.5), (1.5, 1.5), (0.5, 1.5)].map(|(x, y)| DVec2::new(x, y));
        let mut got = Vec::new();
        cover(&sq, 4, 4, (0, 3), |i, j, w| got.push((i, j, w)));
        assert_eq!(got.len(), 4);
        for (_, _, w) in &got {
            assert!((w - 0.25).abs() < 1e-12);
        }
        // A thin sloping triangle over many texels.
        let tri = [
            DVec2::new(0.1, 0.2),
            DVec2::new(7.9, 3.3),
            DVec2::new(2.2, 6.7),
            DVec2::new(2.2, 6.7),
        ];
        let mut sum = 0.0;
        cover(&tri, 8, 8, (0, 7), |_, _, w| sum += w);
        assert!((sum - 1.0).abs() < 1e-12, "{sum}");
        // Split over two bands, the parts add up.
        let (mut a, mut b) = (0.0, 0.0);
        cover(&tri, 8, 8, (0, 3), |_, _, w| a += w);
        cover(&tri, 8, 8, (4, 7), |_, _, w| b += w);
        assert!((a + b - 1.0).abs() < 1e-12);
    }
}
