//! Baking: density estimation of the photon map into one texture per receiver.
//!
//! Last stage of `scene -> trace -> photon_map -> bake`.

mod texture;

pub use texture::{CausticTexture, ToneMap, tone_map};

use glam::{Vec2, Vec3};
use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::photon_map::{Neighbour, PhotonMap};
use crate::progress::Progress;
use crate::scene::{Material, ObjectId, Receiver, Scene, SurfacePoint};

/// The density estimator of [`bake_texture`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum Estimator {
    /// The paper's estimate, exactly: the `k` nearest photons' weighted power over `pi r^2`,
    /// `r` the distance to the farthest. It counts that farthest photon, which lies on the
    /// disc's boundary, in full, and so overestimates by about `1 / (2k)` (3% at `k = 16`; see
    /// `docs/PHYSICS.md`). For reproducing the paper.
    Paper,
    /// The paper's gather with the boundary photon given half weight:
    /// `(sum_{i<k} f P_i + f P_k / 2) / (pi r^2)`. For stratified photons (the default jittered
    /// grid, and smooth refractions of it) this reduces the bias to +0.6% at `k = 16`; for
    /// uncorrelated (Poisson) photons it halves it. The default.
    #[default]
    BoundaryCorrected,
}

/// Options of [`bake_texture`], built from [`BakeOptions::default`] by value:
///
/// ```
/// use caustics::bake::BakeOptions;
/// let options = BakeOptions::default().resolution(512, 512).neighbours(16).attenuation(1.5);
/// assert_eq!(options.neighbour_count(), 16);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BakeOptions {
    width: u32,
    height: u32,
    neighbours: usize,
    attenuation: f32,
    min_photons: Option<usize>,
    max_radius: Option<f32>,
    estimator: Estimator,
}

impl BakeOptions {
    /// The largest texture accepted, in texels: 2^26 (8192 x 8192). A bake holds about 44 bytes
    /// per texel (12 of float RGB, 32 of texel-to-surface points): 2.75 GiB at the cap.
    pub const MAX_TEXELS: u64 = 1 << 26;

    /// The largest `k` accepted: 2^16.
    pub const MAX_NEIGHBOURS: usize = 1 << 16;

    /// Factor of the automatic reach (see [`BakeOptions::max_radius`]).
    pub const AUTO_REACH_FACTOR: f32 = 3.0;

    /// Texture size in texels. Default 256 x 256.
    #[must_use]
    pub fn resolution(mut self, width: u32, height: u32) -> Self {
        self.width = width;
        self.height = height;
        self
    }

    /// `k`, the number of nearest photons of each estimate. Default 16 (the paper found 8-20
    /// good).
    #[must_use]
    pub fn neighbours(mut self, k: usize) -> Self {
        self.neighbours = k;
        self
    }

    /// The paper's attenuation factor `c`, scaling every texel (its Figs 5 and 6). Default 1, the
    /// physical value.
    #[must_use]
    pub fn attenuation(mut self, c: f32) -> Self {
        self.attenuation = c;
        self
    }

    /// The fewest photons that must be within reach of a texel for it to get an estimate; with
    /// fewer, the texel is zero rather than a blotch spread from far away. Default `ceil(k / 2)`;
    /// at least 1 and at most `k`.
    #[must_use]
    pub fn min_photons(mut self, n: usize) -> Self {
        self.min_photons = Some(n);
        self
    }

    /// The reach: photons farther than this from a texel are never gathered. Default automatic:
    /// [`AUTO_REACH_FACTOR`](Self::AUTO_REACH_FACTOR) times the radius that would hold `k`
    /// photons if the receiver's photons were spread evenly over its area,
    /// `3 sqrt(k A / (pi n))`.
    #[must_use]
    pub fn max_radius(mut self, radius: f32) -> Self {
        self.max_radius = Some(radius);
        self
    }

    /// The density estimator. Default [`Estimator::BoundaryCorrected`].
    #[must_use]
    pub fn estimator(mut self, estimator: Estimator) -> Self {
        self.estimator = estimator;
        self
    }

    /// `k`.
    #[must_use]
    pub fn neighbour_count(&self) -> usize {
        self.neighbours
    }

    /// `(width, height)`.
    #[must_use]
    pub fn dimensions(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    fn validate(&self) -> Result<()> {
        if self.width == 0 || self.height == 0 {
            return Err(Error::ZeroResolution {
                width: self.width,
                height: self.height,
            });
        }
        if u64::from(self.width) * u64::from(self.height) > Self::MAX_TEXELS {
            return Err(Error::TextureTooLarge {
                width: self.width,
                height: self.height,
                max_texels: Self::MAX_TEXELS,
            });
        }
        if self.neighbours == 0 {
            return Err(Error::ZeroNeighbours);
        }
        if self.neighbours > Self::MAX_NEIGHBOURS {
            return Err(Error::InvalidOption {
                name: "neighbours",
                value: self.neighbours as f64,
                reason: "at most BakeOptions::MAX_NEIGHBOURS (2^16)",
            });
        }
        if !(self.attenuation.is_finite() && self.attenuation >= 0.0) {
            return Err(Error::InvalidOption {
                name: "attenuation",
                value: f64::from(self.attenuation),
                reason: "must be finite and >= 0",
            });
        }
        if let Some(r) = self.max_radius
            && !(r.is_finite() && r > 0.0)
        {
            return Err(Error::InvalidOption {
                name: "max_radius",
                value: f64::from(r),
                reason: "must be finite and > 0",
            });
        }
        if let Some(m) = self.min_photons
            && (m == 0 || m > self.neighbours)
        {
            return Err(Error::InvalidOption {
                name: "min_photons",
                value: m as f64,
                reason: "must be at least 1 and at most k (the neighbour count)",
            });
        }
        Ok(())
    }
}

impl Default for BakeOptions {
    fn default() -> Self {
        Self {
            width: 256,
            height: 256,
            neighbours: 16,
            attenuation: 1.0,
            min_photons: None,
            max_radius: None,
            estimator: Estimator::BoundaryCorrected,
        }
    }
}

/// Bakes the caustic texture of receiver `object` from `photon_map` by the paper's density
/// estimate.
///
/// For each texel, the receiver's [`SurfaceMapping`](crate::scene::SurfaceMapping) gives the world
/// point `x` and normal `n` at the texel's centre. The `k` photons of that receiver nearest to
/// `x` among those travelling into the front of the surface (`direction · n < 0`), within the
/// reach, are gathered and summed:
///
/// `L(x) = c * sum_p f(w_p, n) * power_p / (pi r^2)`
///
/// with `r` the distance to the farthest of the `k` (never below a thousandth of the reach), or
/// the reach itself when fewer than `k` are within it; `f` is the receiver's
/// [`Brdf`](crate::brdf::Brdf) and `c` the attenuation factor. With
/// [`Estimator::BoundaryCorrected`] (the default) the farthest photon, which lies on the circle,
/// counts half. With the default Lambertian BRDF (albedo 1) a texel is the reflected radiance
/// `E / pi`, in the light's units. Texels with fewer than [`BakeOptions::min_photons`] photons
/// within reach, and texels that cover no surface, are zero. An empty photon map bakes to a black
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
    object: ObjectId,
    options: BakeOptions,
    receiver: Receiver,
    area: f32,
    /// The surface point under each texel centre, row by row (`None` off the surface).
    points: Vec<Option<SurfacePoint>>,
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
        let Material::Receiver(material) = receiver.material() else {
            return Err(Error::NotAReceiver {
                object: object.index(),
            });
        };
        let mapping = receiver.surface_mapping().ok_or(Error::NotAReceiver {
            object: object.index(),
        })?;
        let (width, height) = (options.width, options.height);
        let points = (0..u64::from(width) * u64::from(height))
            .into_par_iter()
            .map(|i| {
                let (col, row) = ((i % u64::from(width)) as f32, (i / u64::from(width)) as f32);
                let uv = Vec2::new(
                    (col + 0.5) / width as f32,
                    1.0 - (row + 0.5) / height as f32,
                );
                mapping.surface_point(uv)
            })
            .collect();
        Ok(Self {
            object,
            options: *options,
            receiver: material.clone(),
            area: receiver.area(),
            points,
        })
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
        self.bake_impl(photon_map, out, None)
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
        self.bake_impl(photon_map, out, Some(progress))
    }

    fn bake_impl(
        &self,
        photon_map: &PhotonMap,
        out: &mut CausticTexture,
        progress: Option<&Progress>,
    ) -> Result<()> {
        let result = self.gather_all(photon_map, out, progress);
        if result.is_err() {
            out.image_mut().as_mut().fill(0.0);
        }
        result
    }

    fn gather_all(
        &self,
        photon_map: &PhotonMap,
        out: &mut CausticTexture,
        progress: Option<&Progress>,
    ) -> Result<()> {
        let (width, height) = (self.options.width, self.options.height);
        if (out.width(), out.height()) != (width, height) {
            return Err(Error::SizeMismatch {
                expected: (width, height),
                got: (out.width(), out.height()),
            });
        }
        out.set_object(self.object);
        let image = out.image_mut();
        image.as_mut().fill(0.0);
        let object = self.object;
        let k = self.options.neighbours;
        let photons = photon_map.photons_on(object).len();
        let texels = u64::from(width) * u64::from(height);
        if let Some(p) = progress {
            p.start(texels);
            p.check()?;
        }
        if photons == 0 {
            if let Some(p) = progress {
                p.advance(texels);
            }
            return Ok(());
        }
        let min_photons = self.options.min_photons.unwrap_or(k.div_ceil(2));
        let reach = self.options.max_radius.unwrap_or_else(|| {
            BakeOptions::AUTO_REACH_FACTOR
                * (k as f32 * self.area / (std::f32::consts::PI * photons as f32)).sqrt()
        });
        let brdf = self.receiver.brdf();
        let scale = self.options.attenuation / std::f32::consts::PI;
        let corrected = self.options.estimator == Estimator::BoundaryCorrected;
        let row_len = width as usize * 3;
        image
            .par_chunks_mut(row_len)
            .zip(self.points.par_chunks(width as usize))
            .try_for_each(|(texels, points)| {
                if let Some(p) = progress {
                    p.check()?;
                }
                for (texel, sp) in texels.chunks_exact_mut(3).zip(points) {
                    let Some(sp) = sp else {
                        continue;
                    };
                    let facing =
                        gather_facing(photon_map, object, sp.position, sp.normal, k, reach);
                    if facing.len() < min_photons {
                        continue;
                    }
                    let full = facing.len() == k;
                    let mut sum = Vec3::ZERO;
                    for (i, nb) in facing.iter().enumerate() {
                        let p = nb.photon;
                        let f = brdf.eval(p.direction, sp.normal);
                        if !(f.is_finite() && f.min_element() >= 0.0) {
                            return Err(Error::InvalidBrdfValue {
                                value: f.to_array(),
                            });
                        }
                        let mut w = f * p.power;
                        if full && i + 1 == k && corrected {
                            w *= 0.5;
                        }
                        sum += w;
                    }
                    // A pile of coincident photons (r_k = 0) would give an infinite estimate: the
                    // radius never falls below a thousandth of the reach.
                    let r = if full {
                        facing[k - 1].distance.max(reach * 1e-3)
                    } else {
                        reach
                    };
                    let value = sum * (scale / (r * r));
                    if !value.is_finite() {
                        return Err(Error::NonFiniteEstimate);
                    }
                    texel.copy_from_slice(&value.to_array());
                }
                if let Some(p) = progress {
                    p.advance(u64::from(width));
                }
                Ok(())
            })
    }
}

/// The `k` photons of `object` nearest to `x` within `reach` that arrive at the front of a surface
/// of normal `n` (`direction · n < 0`), nearest first: an exact filtered k-NN, querying more
/// neighbours while back-facing ones take places among the nearest.
fn gather_facing<'a>(
    map: &'a PhotonMap,
    object: ObjectId,
    x: Vec3,
    n: Vec3,
    k: usize,
    reach: f32,
) -> Vec<Neighbour<'a>> {
    let mut want = k;
    loop {
        let (near, _) = map.nearest_on(object, x, want, reach);
        let exhausted = near.len() < want;
        let mut facing: Vec<Neighbour<'a>> = near
            .into_iter()
            .filter(|nb| nb.photon.direction.dot(n) < 0.0)
            .collect();
        if facing.len() >= k || exhausted {
            facing.truncate(k);
            return facing;
        }
        want = want.saturating_mul(2);
    }
}
