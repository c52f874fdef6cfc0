//! What each texel of a receiver's texture covers of its surface: on a [`UvMapping`]'s charts,
//! found by exact clipping of each triangle against the texel grid, so that texels cut by a
//! chart's edge are baked over the area they truly cover and those off every chart are known;
//! and the texels of a bake under any mapping, checked.

use std::any::Any;

use glam::{DVec2, Vec2};
use rayon::prelude::*;

use super::BakeOptions;
use crate::error::{Error, Result};
use crate::geometry::{SmallPolygon, counting_sort, texel_pieces};
use crate::scene::{
    EDGE_TOLERANCE, ObjectId, SurfaceMapping, SurfacePoint, UvMapping, inside, uv_box,
};

/// What one texel covers of a surface ([`texel_coverage`]).
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct TexelCoverage {
    /// The surface point the texel samples: under its centre where that is on the surface, else
    /// inside the part of the texel that is.
    pub point: SurfacePoint,
    /// The fraction of the texel's texture area on the surface, in `(0, 1]`.
    pub fraction: f32,
    /// The surface area under the texel (scene units squared), `> 0`.
    pub area: f32,
}

/// What each texel of a `width x height` texture over a receiver of `mapping` covers, row by
/// row (row 0 at `v = 1`): the surface point it samples, the fraction of it on the surface and
/// the surface area under it; `None` for a texel outside the surface. Known for a
/// [`UvMapping`], whose charts' edges lie inside the texture: an empty list for a texture of no
/// texels, and `None` past [`BakeOptions::MAX_TEXELS`]. `None` for any other mapping: the bake
/// then samples each texel's centre through [`SurfaceMapping::surface_point`], with the area
/// [`SurfaceMapping::area_per_uv`] gives there.
///
/// ```
/// use caustics::bake::texel_coverage;
/// use caustics::scene::{surfaces, Material, UvMapping};
/// use glam::Vec2;
/// # fn main() -> caustics::Result<()> {
/// // A 2 x 1 floor laid out in the left half of its lightmap.
/// let floor = surfaces::rectangle(Vec2::ZERO, Vec2::new(2.0, 1.0), 0.0, Material::receiver())?;
/// let uvs: Vec<Vec2> = floor.positions().iter().map(|p| Vec2::new(p.x / 4.0, p.y)).collect();
/// let mapping = UvMapping::per_vertex(&floor, uvs)?;
/// let texels = texel_coverage(&mapping, 4, 4).unwrap();
/// assert!(texels[0].is_some() && texels[3].is_none()); // row 0: on the chart, then off it
/// let area: f32 = texels.iter().flatten().map(|t| t.area).sum();
/// assert!((area - 2.0).abs() < 1e-5);
/// assert!(texel_coverage(floor.surface_mapping().unwrap(), 4, 4).is_none());
/// # Ok(()) }
/// ```
#[must_use]
pub fn texel_coverage(
    mapping: &dyn SurfaceMapping,
    width: u32,
    height: u32,
) -> Option<Vec<Option<TexelCoverage>>> {
    let charts = (mapping as &dyn Any).downcast_ref::<UvMapping>()?;
    let texels = u64::from(width) * u64::from(height);
    if texels == 0 {
        return Some(Vec::new());
    }
    if texels > BakeOptions::MAX_TEXELS {
        return None;
    }
    Some(rasterise(charts, width as usize, height as usize))
}

/// Rows of a band rasterised by one task.
const BAND: usize = 16;

/// What one texel has gathered of the triangles over it.
#[derive(Clone, Copy, Default)]
struct Texel {
    /// Texture area covered, in texels.
    fraction: f64,
    /// Surface area covered.
    area: f64,
    /// The surface point under the texel's centre, with how far inside its triangle it is.
    centre: Option<(f64, SurfacePoint)>,
    /// The largest covered piece's area and the surface point under its centroid.
    piece: Option<(f64, SurfacePoint)>,
}

/// Each texel of a `width x height` texture: the surface point it samples (its centre's where
/// the centre is on a chart, else the centroid of the largest piece of a chart inside it), the
/// fraction of it the charts cover and the surface area under it; `None` outside every chart.
/// Bands of rows are rasterised in parallel, each taking the triangles in order: the same bits at
/// any thread count.
fn rasterise(mapping: &UvMapping, width: usize, height: usize) -> Vec<Option<TexelCoverage>> {
    let size = DVec2::new(width as f64, height as f64);
    let to_texel = |uv: DVec2| DVec2::new(uv.x * size.x, (1.0 - uv.y) * size.y);
    let to_uv = |p: DVec2| DVec2::new(p.x / size.x, 1.0 - p.y / size.y);
    let texel_area = 1.0 / (size.x * size.y);
    let rows = |t: usize| {
        let (lo, hi) = uv_box(&mapping.triangles[t]);
        let (y0, y1) = (to_texel(hi).y, to_texel(lo).y);
        let clamp = |y: f64| (y.floor().max(0.0) as usize).min(height - 1);
        (clamp(y0), clamp(y1))
    };
    let bands = height.div_ceil(BAND);
    let (starts, lists) = counting_sort(bands, mapping.triangles.len(), |t| {
        let (lo, hi) = rows(t);
        lo / BAND..=hi / BAND
    });
    let mut out: Vec<Option<TexelCoverage>> = vec![None; width * height];
    out.par_chunks_mut(width * BAND)
        .enumerate()
        .for_each(|(band, out)| {
            let first = band * BAND;
            let last = (first + BAND).min(height) - 1;
            let mut texels = vec![Texel::default(); (last - first + 1) * width];
            for &t in &lists[starts[band]..starts[band + 1]] {
                let tri = &mapping.triangles[t as usize];
                let corners = tri.uv.map(|uv| to_texel(uv.as_dvec2()));
                let (lo, hi) = rows(t as usize);
                let rows = (lo.max(first), hi.min(last));
                texel_pieces(
                    &SmallPolygon::new(&corners),
                    width,
                    rows,
                    |col, row, piece| {
                        let a = 0.5 * piece.twice_area().abs();
                        if a <= 0.0 {
                            return;
                        }
                        let texel = &mut texels[(row - first) * width + col];
                        texel.fraction += a;
                        texel.area += a * texel_area * tri.jacobian;
                        let centre = to_uv(DVec2::new(col as f64 + 0.5, row as f64 + 0.5));
                        let w = tri.barycentric_uv(centre);
                        let depth = inside(w);
                        if depth >= -EDGE_TOLERANCE && texel.centre.is_none_or(|(d, _)| depth > d) {
                            texel.centre = Some((depth, mapping.surface_point_on(tri, w)));
                        }
                        if texel.piece.is_none_or(|(area, _)| a > area) {
                            let w = tri.barycentric_uv(to_uv(centroid(piece.corners())));
                            // The centroid of a convex piece of the triangle is on it, up to rounding.
                            let w = w.map(|x| x.clamp(0.0, 1.0));
                            let sum = w[0] + w[1] + w[2];
                            let w = w.map(|x| x / sum);
                            texel.piece = Some((a, mapping.surface_point_on(tri, w)));
                        }
                    },
                );
            }
            for (o, t) in out.iter_mut().zip(&texels) {
                let point = t.centre.or(t.piece).map(|(_, p)| p);
                *o = point
                    .filter(|_| t.area > 0.0 && (t.area as f32) > 0.0)
                    .map(|point| TexelCoverage {
                        point,
                        fraction: (t.fraction.min(1.0)) as f32,
                        area: t.area as f32,
                    });
            }
        });
    out
}

/// The centroid of a polygon (its corners' mean if it has no area).
fn centroid(corners: &[DVec2]) -> DVec2 {
    let (mut twice, mut sum) = (0.0, DVec2::ZERO);
    for i in 0..corners.len() {
        let (a, b) = (corners[i], corners[(i + 1) % corners.len()]);
        let cross = a.perp_dot(b);
        twice += cross;
        sum += (a + b) * cross;
    }
    if twice.abs() > 0.0 {
        sum / (3.0 * twice)
    } else {
        corners.iter().copied().sum::<DVec2>() / corners.len().max(1) as f64
    }
}

/// The surface point under each texel (`None` off the surface), the fraction of each texel on
/// the surface, and each texel's surface area where the mapping gives its coverage.
pub(super) type TexelsOn = (Vec<Option<SurfacePoint>>, Vec<f32>, Option<Vec<f32>>);

/// The texels of a `width x height` bake of receiver `object` under `mapping`, row by row: a
/// mapping that knows its texels' coverage gives each texel's point and area; others are
/// sampled at each texel's centre. An error for coverage values out of range (extreme charts,
/// a texel's area past `f32`).
pub(super) fn texels_on(
    mapping: &dyn SurfaceMapping,
    (width, height): (u32, u32),
    object: ObjectId,
) -> Result<TexelsOn> {
    // A UvMapping's charts give each texel's point and area (one entry per texel); other
    // mappings are sampled at each texel's centre.
    let covered = texel_coverage(mapping, width, height);
    let points = match &covered {
        Some(c) => c.par_iter().map(|c| c.map(|c| c.point)).collect(),
        None => (0..u64::from(width) * u64::from(height))
            .into_par_iter()
            .map(|i| {
                let (col, row) = ((i % u64::from(width)) as f32, (i / u64::from(width)) as f32);
                let uv = Vec2::new(
                    (col + 0.5) / width as f32,
                    1.0 - (row + 0.5) / height as f32,
                );
                mapping.surface_point(uv)
            })
            .collect::<Vec<Option<SurfacePoint>>>(),
    };
    if let Some(c) = &covered
        && c.par_iter()
            .flatten()
            .any(|c| !(c.fraction > 0.0 && c.fraction <= 1.0 && c.area.is_finite() && c.area > 0.0))
    {
        return Err(Error::InvalidMapping {
            object: object.index(),
            reason: "coverage returned a fraction outside (0, 1] or an area not finite and > 0",
        });
    }
    let coverage: Vec<f32> = match &covered {
        Some(c) => c
            .par_iter()
            .map(|c| c.map_or(0.0, |c| c.fraction))
            .collect(),
        None => points
            .par_iter()
            .map(|p| f32::from(u8::from(p.is_some())))
            .collect(),
    };
    let areas: Option<Vec<f32>> = covered.map(|c| {
        c.into_par_iter()
            .map(|c| c.map_or(0.0, |c| c.area))
            .collect()
    });
    Ok((points, coverage, areas))
}

/// A point the mapping puts off the numbers, or on an element the receiver (of `elements`
/// elements) does not have, would bake garbage: an error naming what is wrong.
pub(super) fn check_points(
    points: &[Option<SurfacePoint>],
    elements: usize,
    object: ObjectId,
) -> Result<()> {
    if let Some(reason) = points.par_iter().flatten().find_map_first(|sp| {
        if !sp.position.is_finite() {
            Some("surface_point returned a position that is not finite")
        } else if !(sp.normal.is_finite() && (sp.normal.length() - 1.0).abs() <= 1e-3) {
            Some("surface_point returned a normal that is not of unit length")
        } else if sp.element as usize >= elements {
            Some("surface_point returned an element the receiver does not have")
        } else {
            None
        }
    }) {
        return Err(Error::InvalidMapping {
            object: object.index(),
            reason,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use glam::{Vec2, Vec3};

    use super::texel_coverage;
    use crate::scene::{Material, Object, UvMapping, surfaces};

    #[test]
    fn two_charts_that_touch_do_not_overlap_and_cover_exactly() {
        // Two triangles of one 2 x 1 quad, each laid out as its own chart, the second mirrored.
        let floor = surfaces::rectangle(Vec2::ZERO, Vec2::new(2.0, 1.0), 0.0, Material::receiver());
        let floor = floor.unwrap();
        let uvs = [
            Vec2::new(0.0, 0.0),
            Vec2::new(0.5, 0.0),
            Vec2::new(0.5, 0.5),
            // The second corner list restarts at corner 0: per corner, a fan of (0, 1, 2), (0, 2, 3).
            Vec2::new(0.5, 0.75),
        ];
        let m = UvMapping::per_corner(&floor, uvs).unwrap();
        let cov = texel_coverage(&m, 8, 8).unwrap();
        let fraction: f64 = cov.iter().flatten().map(|c| f64::from(c.fraction)).sum();
        let area: f64 = cov.iter().flatten().map(|c| f64::from(c.area)).sum();
        // Texture area 0.125 + 0.0625 of 64 texels; surface area 2.
        assert!(
            (fraction - (0.125 + 0.0625) * 64.0).abs() < 1e-4,
            "{fraction}"
        );
        assert!((area - 2.0).abs() < 1e-5, "{area}");
    }

    #[test]
    fn concave_elements_and_corners_on_a_side_map_whole() {
        // An L-shaped element of area 3 and a rectangle with a corner on its side, from every start.
        let l = [(0., 0.), (2., 0.), (2., 1.), (1., 1.), (1., 2.), (0., 2.)];
        let t = [(0., 0.), (1., 0.), (2., 0.), (2., 1.), (0., 1.)];
        for (shape, area) in [(&l[..], 3.0), (&t[..], 2.0)] {
            for start in 0..shape.len() {
                let positions: Vec<Vec3> = (0..shape.len())
                    .map(|i| {
                        let (x, y) = shape[(i + start) % shape.len()];
                        Vec3::new(x, y, 0.0)
                    })
                    .collect();
                let uvs: Vec<Vec2> = positions.iter().map(|p| p.truncate() / 2.5).collect();
                let polygon: Vec<u32> = (0..shape.len() as u32).collect();
                let object = Object::new(positions, [polygon], Material::receiver()).unwrap();
                let m = UvMapping::per_vertex(&object, uvs).unwrap();
                let cov = texel_coverage(&m, 32, 32).unwrap();
                let got: f64 = cov.iter().flatten().map(|c| f64::from(c.area)).sum();
                assert!(
                    (got - area).abs() < 1e-5,
                    "start {start}: {got} against {area}"
                );
            }
        }
    }

    #[test]
    fn charts_touching_within_rounding_do_not_overlap_and_empty_textures_cover_nothing() {
        // Two triangles sharing a diagonal, one shared corner moved by one f32 step.
        let object = Object::new(
            vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
            [[0u32, 1, 2], [0, 2, 3]],
            Material::receiver(),
        )
        .unwrap();
        let step = f32::from_bits(0.5f32.to_bits() + 1);
        let uvs = [
            Vec2::ZERO,
            Vec2::new(0.5, 0.0),
            Vec2::splat(0.5),
            Vec2::ZERO,
            Vec2::new(step, 0.5),
            Vec2::new(0.0, 0.5),
        ];
        let m = UvMapping::per_corner(&object, uvs).unwrap();
        assert_eq!(texel_coverage(&m, 0, 0), Some(Vec::new()));
        assert_eq!(texel_coverage(&m, 4, 0), Some(Vec::new()));
        assert_eq!(texel_coverage(&m, 1 << 14, 1 << 13), None);
    }
}
