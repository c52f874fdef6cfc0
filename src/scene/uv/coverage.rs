//! The texels a [`UvMapping`]'s charts cover, by exact clipping of each triangle against the
//! texel grid.

use glam::DVec2;
use rayon::prelude::*;

use super::{EDGE_TOLERANCE, UvMapping, inside, uv_box};
use crate::geometry::{SmallPolygon, counting_sort, texel_pieces};
use crate::scene::{SurfacePoint, TexelCoverage};

/// Rows of a band rasterised by one task.
const BAND: usize = 16;

/// The most texels rasterised: 2^26, the bake's own cap (`BakeOptions::MAX_TEXELS`).
pub(super) const MAX_TEXELS: u64 = 1 << 26;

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
pub(super) fn rasterise(
    mapping: &UvMapping,
    width: usize,
    height: usize,
) -> Vec<Option<TexelCoverage>> {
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
