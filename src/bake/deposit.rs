//! The bake of the estimators that deposit into the texture ([`Estimator::Footprint`],
//! [`Estimator::Beams`]): what they keep of the receiver (each texel's area on the surface, the
//! mapping's inverse), the receiver's photons and beams put in texel coordinates, and the
//! receiver's BRDF applied to the deposits.

use std::sync::atomic::{AtomicBool, Ordering};

use glam::{Vec2, Vec3};
use rayon::prelude::*;

use super::split::split_polygon;
use super::texture::scale_texels;
use super::{Baker, Estimator, scatter};
use crate::error::{Error, Result};
use crate::photon_map::PhotonMap;
use crate::progress::Progress;
use crate::scene::{SurfaceMapping, SurfacePoint};
use crate::trace::{Beam, Photon};

/// What [`Estimator::Footprint`] and [`Estimator::Beams`] keep of the receiver.
#[derive(Clone, Debug)]
pub(super) struct Scatter {
    mapping: std::sync::Arc<dyn SurfaceMapping>,
    /// Each texel's area on the surface (0 off it).
    pub(super) areas: Vec<f32>,
    /// The unit normal of each element of the receiver.
    pub(super) normals: Vec<Vec3>,
}

impl Scatter {
    /// The texels' areas under `mapping` (those of its coverage, `covered`, where it gives
    /// them): `Ok(None)` if it has no inverse (or no area for a
    /// texel on the surface), an error if an area is not finite and positive.
    pub(super) fn new(
        mapping: std::sync::Arc<dyn SurfaceMapping>,
        points: &[Option<SurfacePoint>],
        covered: Option<Vec<f32>>,
        normals: Vec<Vec3>,
        (width, height): (u32, u32),
        object: usize,
    ) -> Result<Option<Self>> {
        let texels = f64::from(width) * f64::from(height);
        let areas = covered.or_else(|| {
            points
                .par_iter()
                .map(|p| match p {
                    Some(sp) => mapping
                        .area_per_uv(sp)
                        .map(|a| (f64::from(a) / texels) as f32),
                    None => Some(0.0),
                })
                .collect::<Option<Vec<f32>>>()
        });
        let Some(areas) = areas else {
            return Ok(None);
        };
        // Off the surface an area is 0; on it, finite and positive.
        if points
            .par_iter()
            .zip(&areas)
            .any(|(p, a)| p.is_some() && !(a.is_finite() && *a > 0.0))
        {
            return Err(Error::InvalidMapping {
                object,
                reason: "area_per_uv returned an area that is not finite and > 0",
            });
        }
        let Some(sp) = points.iter().flatten().next() else {
            return Ok(None);
        };
        if mapping
            .texture_coordinates(sp.position, sp.element)
            .is_none()
        {
            return Ok(None);
        }
        Ok(Some(Self {
            mapping,
            areas,
            normals,
        }))
    }
}

/// The receiver's mapping and element normals, putting its photons and beams in texel
/// coordinates.
struct ToTexels<'a> {
    mapping: &'a dyn SurfaceMapping,
    normals: &'a [Vec3],
    width: usize,
    height: usize,
    /// Set by texture coordinates that are not finite, which would drop their flux unseen.
    non_finite: AtomicBool,
}

impl ToTexels<'_> {
    /// The texel coordinates of `p` on `element`, if the mapping has them and they are finite.
    fn texel(&self, p: Vec3, element: u32) -> Option<Vec2> {
        let uv = self.mapping.texture_coordinates(p, element)?;
        if !uv.is_finite() {
            self.non_finite.store(true, Ordering::Relaxed);
            return None;
        }
        Some(scatter::texel_coordinates(uv, self.width, self.height))
    }

    /// An item's element's normal (the receiver's); an element it does not have is refused
    /// when the map is built, and counts as none here.
    fn normal(&self, element: u32) -> Vec3 {
        self.normals
            .get(element as usize)
            .copied()
            .unwrap_or(Vec3::ZERO)
    }

    /// A photon as a point of flux.
    fn point(&self, p: &Photon) -> Option<scatter::Point> {
        Some(scatter::Point {
            at: self.texel(p.position, p.element)?,
            power: p.power,
            direction: p.direction,
            normal: self.normal(p.element),
        })
    }

    /// A beam as polygons of flux: cut where the mapping is not one affine map across it (an
    /// edge between charts), each piece carrying its share of the flux. A beam of a sun's
    /// disc ([`Beam::spread`]) has the disc's image mapped into the texture at its first corner
    /// (where the mapping has no inverse there, none: the footprint alone), for the bake to
    /// spread it over (`disc.rs`).
    fn polygons(&self, b: &Beam) -> Vec<scatter::Polygon> {
        let mut out = Vec::new();
        self.footprint(b, &mut out);
        if b.spread != [Vec3::ZERO; 2] {
            let at = |p: Vec3| self.texel(p, b.element);
            let image = |s: Vec3| Some(at(b.corners[0] + s)? - at(b.corners[0])?);
            if let (Some(u), Some(v)) = (image(b.spread[0]), image(b.spread[1])) {
                for p in &mut out {
                    p.spread = [u, v];
                }
            }
        }
        out
    }

    /// A beam's footprint as polygons of flux, appended to `out` ([`ToTexels::polygons`]),
    /// not spread.
    fn footprint(&self, b: &Beam, out: &mut Vec<scatter::Polygon>) {
        let (width, height) = (self.width, self.height);
        let mut pieces = Vec::new();
        if split_polygon(self.mapping, &b.corners, b.element, &mut pieces) {
            for (uv, share) in pieces {
                if !uv.iter().all(|c| c.is_finite()) || !share.is_finite() {
                    self.non_finite.store(true, Ordering::Relaxed);
                    continue;
                }
                out.push(scatter::Polygon {
                    corners: uv.map(|c| scatter::texel_coordinates(c, width, height)),
                    spread: [Vec2::ZERO; 2],
                    power: b.power * share,
                    direction: b.direction,
                    normal: self.normal(b.element),
                });
            }
        } else {
            let c = b.corners.map(|c| self.texel(c, b.element));
            if let [Some(a), Some(b1), Some(c2), Some(d)] = c {
                out.push(scatter::Polygon {
                    corners: [a, b1, c2, d],
                    spread: [Vec2::ZERO; 2],
                    power: b.power,
                    direction: b.direction,
                    normal: self.normal(b.element),
                });
            }
        }
    }
}

impl Baker {
    /// [`Estimator::Footprint`] and [`Estimator::Beams`]: the receiver's photons and beams
    /// deposited into `out`, reporting texels to `progress` and stopping once it is cancelled.
    pub(super) fn scatter_all(
        &self,
        scatter: &Scatter,
        estimator: Estimator,
        photon_map: &PhotonMap,
        progress: Option<&Progress>,
        out: &mut [f32],
    ) -> Result<()> {
        let to_texels = ToTexels {
            mapping: &*scatter.mapping,
            normals: &scatter.normals,
            width: self.options.width as usize,
            height: self.options.height as usize,
            non_finite: AtomicBool::new(false),
        };
        let photons = photon_map.photons_on(self.object);
        let beams = if estimator == Estimator::Beams {
            photon_map.beams_on(self.object)
        } else {
            &[]
        };
        let polygons: Vec<scatter::Polygon> = beams
            .par_iter()
            .flat_map_iter(|b| to_texels.polygons(b))
            .collect();
        let points: Vec<scatter::Point> = photons
            .par_iter()
            .filter_map(|p| to_texels.point(p))
            .collect();
        if let Some(p) = progress {
            p.check()?;
        }
        if to_texels.non_finite.into_inner() {
            return Err(Error::InvalidMapping {
                object: self.object.index(),
                reason: "texture_coordinates returned coordinates that are not finite",
            });
        }
        self.deposit_through_brdf(scatter, estimator, &polygons, &points, progress, out)
    }

    /// The polygons and points deposited into `out` and weighted by the receiver's BRDF: an
    /// error for a BRDF value or a texel that is not finite (or a negative BRDF value).
    fn deposit_through_brdf(
        &self,
        scatter: &Scatter,
        estimator: Estimator,
        polygons: &[scatter::Polygon],
        points: &[scatter::Point],
        progress: Option<&Progress>,
        out: &mut [f32],
    ) -> Result<()> {
        let (width, height) = (self.options.width as usize, self.options.height as usize);
        let blur = match estimator {
            Estimator::Footprint => f64::from(self.options.footprint_blur),
            _ => 0.0,
        };
        let brdf = self.receiver.brdf();
        let constant = brdf.constant();
        let invalid = std::sync::Mutex::new(None);
        let eval = |direction: Vec3, n: Vec3| -> Vec3 {
            if constant.is_some() {
                return Vec3::ONE;
            }
            let f = brdf.eval(direction, n);
            if !(f.is_finite() && f.min_element() >= 0.0) {
                invalid.lock().map(|mut v| *v = Some(f)).ok();
                return Vec3::ZERO;
            }
            f
        };
        let texels = scatter::Texels {
            width,
            height,
            points: &self.points,
            areas: &scatter.areas,
        };
        // The BRDF's constant already holds the 1 / pi of a Lambertian surface.
        let scale = self.options.attenuation;
        scatter::deposit(polygons, points, blur, &texels, scale, &eval, progress, out)?;
        let f = constant.unwrap_or(Vec3::ONE);
        if let Some(f) = invalid
            .into_inner()
            .ok()
            .flatten()
            .or_else(|| (!(f.is_finite() && f.min_element() >= 0.0)).then_some(f))
        {
            return Err(Error::InvalidBrdfValue {
                value: f.to_array(),
            });
        }
        scale_texels(out, f)
    }
}
