//! The baker, the driver over a receiver's texels: what stays between bakes (each texel's surface
//! point, the mapping), the estimator a photon map resolves to and the choice between gathering
//! and depositing, the gathering estimates' shared setup run in bands of tiles over the texture;
//! and [`bake_texture`], one bake with a baker made for it (several receivers' bakes from one
//! map are in `several.rs`).

use glam::Vec3;
use image::Rgb32FImage;
use rayon::prelude::*;

use super::border::Border;
use super::coverage::{check_points, texels_on};
use super::deposit::Scatter;
use super::estimate::{Band, Setup};
use super::{BakeOptions, CausticTexture, Estimator, gather};
use crate::error::{Error, Result};
use crate::photon_map::{PhotonMap, ReceiverPhotons};
use crate::progress::Progress;
use crate::scene::{ObjectId, Receiver, Scene, SurfaceMapping, SurfacePoint};

/// Bakes the caustic texture of receiver `object` from `photon_map` by the paper's density
/// estimate.
///
/// For each texel, the receiver's [`SurfaceMapping`] gives the world
/// point `x` and normal `n` at the texel's centre. The `k` photons of that receiver nearest to
/// `x` among those travelling into the front of the surface (`direction · n < 0`), within the
/// reach, are gathered and summed:
///
/// `L(x) = c * sum_p f(w_p, n) * power_p / (pi r^2)`
///
/// with `r` the distance to the farthest of the `k` (never below a thousandth of the reach), or
/// the reach itself when fewer than `k` are within it; `f` is the receiver's
/// [`Brdf`](crate::brdf::Brdf) and `c` the attenuation factor: [`Estimator::Paper`]. The default,
/// [`Estimator::Auto`], bakes beams where the map holds them; on photons the farthest photon,
/// which lies on the circle, is not counted, `pi r^2` is the disc's area on the receiver (less
/// what lies past its border), and the texture is scaled to the power landed at the receiver's
/// front. With [`Estimator::BoundaryCorrected`] the farthest photon counts half. With the default Lambertian BRDF
/// (albedo 1) a texel is the reflected radiance `E / pi`, in the light's units, of the caustic
/// light alone (see [what the texture holds](crate#what-the-texture-holds)). Texels with fewer than [`BakeOptions::min_photons`] photons
/// within reach, and texels that cover no surface, are zero, but for the texels outside the
/// surface within [`BakeOptions::gutter`] texels of it, which take its edge's values. An empty photon map bakes to a black
/// texture.
///
/// Deterministic: each texel depends only on the inputs, whatever the thread count.
///
/// # Errors
/// [`Error::UnknownObject`], [`Error::NotAReceiver`]; for bad options
/// [`Error::ZeroResolution`], [`Error::TextureTooLarge`], [`Error::ZeroNeighbours`] or
/// [`Error::InvalidOption`]; [`Error::InvalidBrdfValue`] if the receiver's BRDF returns a negative
/// or non-finite value, [`Error::NonFiniteEstimate`] if photon powers overflow the estimate.
pub fn bake_texture(
    scene: &Scene,
    object: ObjectId,
    photon_map: &PhotonMap,
    options: &BakeOptions,
) -> Result<CausticTexture> {
    Baker::new(scene, object, options)?.bake(photon_map)
}

/// A reusable bake of one receiver: what does not change between frames of moving water (the
/// texel-to-surface mapping, evaluated once per texel, and the output buffer) is kept, so
/// re-baking a new photon map only gathers photons.
///
/// ```
/// use caustics::bake::{BakeOptions, Baker};
/// use caustics::photon_map::PhotonMap;
/// use caustics::scene::{surfaces, Material, Scene};
/// # fn main() -> caustics::Result<()> {
/// let mut scene = Scene::new();
/// let floor = scene.add_object(surfaces::rectangle(glam::Vec2::ZERO, glam::Vec2::ONE, 0.0, Material::receiver())?);
/// let baker = Baker::new(&scene, floor, &BakeOptions::default().resolution(64, 64))?;
/// let mut texture = baker.bake(&PhotonMap::default())?;
/// for _frame in 0..3 {
///     // ... move the water, trace, build the map ...
///     baker.bake_into(&PhotonMap::default(), &mut texture)?;
/// }
/// # Ok(()) }
/// ```
#[derive(Clone, Debug)]
pub struct Baker {
    pub(super) object: ObjectId,
    pub(super) options: BakeOptions,
    pub(super) receiver: Receiver,
    area: f32,
    /// The surface point under each texel centre, row by row (`None` off the surface).
    pub(super) points: Vec<Option<SurfacePoint>>,
    /// The fraction of each texel on the surface.
    coverage: Vec<f32>,
    /// Each texel's surface area, where the mapping gives its coverage.
    areas: Option<Vec<f32>>,
    /// The unit normal of each of the receiver's elements.
    pub(super) normals: Vec<Vec3>,
    mapping: Option<std::sync::Arc<dyn SurfaceMapping>>,
    /// The surface's border, for [`Estimator::Auto`] on photons.
    border: Border,
    /// For the estimators that deposit into the texture, made once (`None` inside: the mapping
    /// has no inverse).
    scatter: std::sync::OnceLock<Option<Scatter>>,
}

impl Baker {
    /// Prepares to bake receiver `object` of `scene` with `options`: validates them and maps every
    /// texel centre to its surface point. The baker keeps no reference to the scene; other objects
    /// may change between bakes, `object` itself must not.
    ///
    /// # Errors
    /// As [`bake_texture`].
    pub fn new(scene: &Scene, object: ObjectId, options: &BakeOptions) -> Result<Self> {
        options.validate()?;
        let receiver = scene.object(object)?;
        let Some(material) = receiver.material().receiver_part() else {
            return Err(Error::NotAReceiver {
                object: object.index(),
            });
        };
        let mapping = receiver.surface_mapping().ok_or(Error::NotAReceiver {
            object: object.index(),
        })?;
        let (width, height) = (options.width, options.height);
        let (points, coverage, areas) = texels_on(mapping, (width, height), object)?;
        check_points(&points, receiver.elements().len(), object)?;
        if options.conserve_energy == Some(true) && material.brdf().constant().is_none() {
            return Err(Error::InvalidOption {
                name: "conserve_energy",
                value: 1.0,
                reason: "needs a receiver with a diffuse (constant) BRDF",
            });
        }
        let normals: Vec<Vec3> = receiver.elements().iter().map(|e| e.normal()).collect();
        let mapping = receiver.surface_mapping_arc();
        let border = if options.estimator == Estimator::Auto {
            Border::of(receiver)
        } else {
            Border::default()
        };
        let scatter = std::sync::OnceLock::new();
        // The estimators that deposit, and the energy correction, need the mapping's inverse:
        // checked here. `Auto` prepares for beams at the first bake of a map that has some.
        if options.estimator.scatters() || options.conserve_energy == Some(true) {
            let prepared = match mapping.clone() {
                Some(m) => Scatter::new(
                    m,
                    &points,
                    areas.clone(),
                    normals.clone(),
                    (width, height),
                    object.index(),
                )?,
                None => None,
            };
            if prepared.is_none() {
                return Err(Error::NoInverseMapping {
                    object: object.index(),
                    estimator: if options.estimator.scatters() {
                        options.estimator.name()
                    } else {
                        "conserve_energy"
                    },
                });
            }
            let _ = scatter.set(prepared);
        }
        Ok(Self {
            object,
            options: *options,
            receiver: material.clone(),
            area: receiver.area(),
            points,
            coverage,
            areas,
            normals,
            mapping,
            border,
            scatter,
        })
    }

    /// The fraction of each texel (row by row, row 0 at `v = 1`) that covers the receiver's
    /// surface, in `[0, 1]`: the coverage mask. Zero marks a texel outside every chart, which
    /// holds a gutter value (within [`BakeOptions::gutter`] texels of a chart) or zero; one a
    /// texel wholly on the surface. A mapping whose texels' coverage is not known
    /// ([`texel_coverage`](super::texel_coverage) is `None`: any but a
    /// [`UvMapping`](crate::scene::UvMapping)) gives 1 where a texel's centre is on the surface
    /// and 0 elsewhere.
    ///
    /// ```
    /// use caustics::bake::{BakeOptions, Baker};
    /// use caustics::scene::{surfaces, Material, Scene, UvMapping};
    /// use glam::Vec2;
    /// # fn main() -> caustics::Result<()> {
    /// let floor = surfaces::rectangle(Vec2::ZERO, Vec2::ONE, 0.0, Material::receiver())?;
    /// // The floor in the left half of its lightmap.
    /// let uvs: Vec<Vec2> = floor.positions().iter().map(|p| Vec2::new(p.x / 2.0, p.y)).collect();
    /// let mapping = UvMapping::per_vertex(&floor, uvs)?;
    /// let mut scene = Scene::new();
    /// let id = scene.add_object(floor.with_mapping(std::sync::Arc::new(mapping)));
    /// let baker = Baker::new(&scene, id, &BakeOptions::default().resolution(8, 4))?;
    /// assert_eq!(&baker.coverage()[..8], &[1.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0, 0.0]);
    /// # Ok(()) }
    /// ```
    #[must_use]
    pub fn coverage(&self) -> &[f32] {
        &self.coverage
    }

    /// The receiver this baker bakes.
    #[must_use]
    pub fn object(&self) -> ObjectId {
        self.object
    }

    /// Bakes `photon_map` into a new texture.
    ///
    /// # Errors
    /// As [`bake_texture`].
    pub fn bake(&self, photon_map: &PhotonMap) -> Result<CausticTexture> {
        let mut out = CausticTexture::black(self.object, self.options.width, self.options.height);
        self.bake_into(photon_map, &mut out)?;
        Ok(out)
    }

    /// Bakes `photon_map` into `out`, reusing its buffer.
    ///
    /// # Errors
    /// As [`bake_texture`], and [`Error::SizeMismatch`] if `out` is not of the baker's size.
    /// After an error `out` is all zero.
    pub fn bake_into(&self, photon_map: &PhotonMap, out: &mut CausticTexture) -> Result<()> {
        self.bake_impl(photon_map, out, None, true)
    }

    /// [`Baker::bake_into`], reporting to `progress` (texels baked of the total) and stopping
    /// with [`Error::Cancelled`] soon after [`Progress::cancel`]. After an error, including a
    /// cancellation, `out` is all zero: never a partly baked texture.
    ///
    /// # Errors
    /// As [`Baker::bake_into`], and [`Error::Cancelled`].
    pub fn bake_with_progress(
        &self,
        photon_map: &PhotonMap,
        out: &mut CausticTexture,
        progress: &Progress,
    ) -> Result<()> {
        self.bake_impl(photon_map, out, Some(progress), true)
    }

    /// The bake into `out`, reporting to `progress`, started on this bake's texels if `start`
    /// (otherwise a part of a job started already).
    pub(super) fn bake_impl(
        &self,
        photon_map: &PhotonMap,
        out: &mut CausticTexture,
        progress: Option<&Progress>,
        start: bool,
    ) -> Result<()> {
        let (width, height) = (self.options.width, self.options.height);
        let result = if (out.width(), out.height()) == (width, height) {
            out.set_object(self.object);
            self.gather_all(photon_map, out.image_mut(), progress, start)
        } else {
            Err(Error::SizeMismatch {
                expected: (width, height),
                got: (out.width(), out.height()),
            })
        };
        if result.is_err() {
            out.image_mut().as_mut().fill(0.0);
        } else if self.options.gutter > 0 {
            let filled: Vec<bool> = self.points.par_iter().map(Option::is_some).collect();
            super::gutter::dilate(
                out.image_mut().as_mut(),
                &filled,
                self.options.width as usize,
                self.options.gutter,
            );
        }
        result
    }

    /// The bake into `image` (of the baker's size), as [`Baker::bake_impl`].
    fn gather_all(
        &self,
        photon_map: &PhotonMap,
        image: &mut Rgb32FImage,
        progress: Option<&Progress>,
        start: bool,
    ) -> Result<()> {
        let (width, height) = (self.options.width, self.options.height);
        image.as_mut().fill(0.0);
        let texels = u64::from(width) * u64::from(height);
        if let Some(p) = progress {
            if start {
                p.start(texels);
            }
            p.check()?;
        }
        let estimator = self
            .options
            .estimator
            .resolve(!photon_map.beams_on(self.object).is_empty());
        if estimator.scatters() {
            let scatter = self.scatter().ok_or(Error::NoInverseMapping {
                object: self.object.index(),
                estimator: estimator.name(),
            })?;
            self.scatter_all(scatter, estimator, photon_map, progress, image.as_mut())?;
            return Ok(());
        }
        let Some(photons) = photon_map.receiver(self.object) else {
            if let Some(p) = progress {
                p.advance(texels);
            }
            return Ok(());
        };
        let setup = self.setup(photons, estimator);
        if let Some(f) = setup.constant
            && !(f.is_finite() && f.min_element() >= 0.0)
        {
            return Err(Error::InvalidBrdfValue {
                value: f.to_array(),
            });
        }
        if let Some(r) = setup.splat
            && !(r.is_finite() && r > 0.0)
        {
            // The automatic radius of a receiver of no area.
            return Ok(());
        }
        let w = width as usize;
        image
            .par_chunks_mut(w * 3 * gather::TILE)
            .zip(self.points.par_chunks(w * gather::TILE))
            .try_for_each_init(Band::default, |band, (texels, points)| {
                if let Some(p) = progress {
                    p.check()?;
                }
                setup.band(band, texels, points, w)?;
                if let Some(p) = progress {
                    p.advance(points.len() as u64);
                }
                Ok(())
            })?;
        if self.options.conserves(estimator) == Some(true) {
            // Asked for explicitly, it must apply; by default, where the receiver allows.
            let explicit = self.options.conserve_energy.is_some();
            // `Auto` by default leaves a texture holding nothing as it is (light only on the
            // receiver's back, or too sparse for any texel): no error where none was asked for.
            let quiet = !explicit && estimator == Estimator::Auto;
            self.conserve(photon_map, image.as_mut(), explicit, quiet)?;
        }
        Ok(())
    }

    /// What the gathering estimators bake the receiver's `photons` with, under `estimator`.
    fn setup<'a>(&'a self, photons: ReceiverPhotons<'a>, estimator: Estimator) -> Setup<'a> {
        let k = self.options.neighbours;
        let n = photons.len();
        // The radius that would hold `k` photons if they were spread evenly over the receiver.
        let even = (k as f32 * self.area / (std::f32::consts::PI * n as f32)).sqrt();
        Setup {
            photons,
            k,
            min_photons: self.options.min_photons.unwrap_or(k.div_ceil(2)),
            reach: self
                .options
                .max_radius
                .unwrap_or(BakeOptions::AUTO_REACH_FACTOR * even),
            splat: (estimator == Estimator::Splat)
                .then(|| self.options.splat_radius.unwrap_or(even)),
            brdf: self.receiver.brdf(),
            constant: self.receiver.brdf().constant(),
            scale: self.options.attenuation / std::f32::consts::PI,
            // The weight of the `k`-th nearest photon. For uniform random photons of density
            // `lambda`, `lambda a(r)` (`a(r)` the disc's area) is Gamma(k, 1), whose reciprocal
            // has the mean `1 / (k - 1)`; given `r` the other `k - 1` are uniform over the disc.
            // So `(sum_{i<k} P_i + w P_k) / a(r)` has the mean `lambda (k - 1 + w) / (k - 1)`:
            // unbiased at `w = 0`; the paper's `w = 1` is `k / (k - 1)` times too high. (A
            // kernel `K(d / r)` of the `k - 1` is unbiased over `a(r) E[K]`, `E[K]` its mean over
            // the disc, with the `k`-th again at weight 0.)
            last: match estimator {
                Estimator::Paper | Estimator::Splat => 1.0,
                Estimator::BoundaryCorrected => 0.5,
                // With one neighbour there is no photon but the boundary one.
                _ if k == 1 => 0.5,
                _ => 0.0,
            },
            border: (estimator == Estimator::Auto).then_some(&self.border),
            coherent: self.options.coherent,
            exact_sums: {
                let limit = 28u32.saturating_sub(usize::BITS - k.leading_zeros());
                photons.power_span().iter().all(|&span| span < limit)
            },
        }
    }

    /// The receiver's [`Scatter`], made at the first call; `None` if its mapping has no inverse.
    pub(super) fn scatter(&self) -> Option<&Scatter> {
        self.scatter
            .get_or_init(|| {
                let (width, height) = (self.options.width, self.options.height);
                // An invalid mapping was refused by `Baker::new` where an estimator needs it;
                // elsewhere it serves as none.
                let object = self.object.index();
                self.mapping.clone().and_then(|m| {
                    Scatter::new(
                        m,
                        &self.points,
                        self.areas.clone(),
                        self.normals.clone(),
                        (width, height),
                        object,
                    )
                    .ok()
                    .flatten()
                })
            })
            .as_ref()
    }
}
