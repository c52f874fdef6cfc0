//! Baking: density estimation of the photon map into one texture per receiver.
//!
//! Last stage of `scene -> trace -> photon_map -> bake`.

mod gather;
mod scatter;
mod texture;

pub use texture::{CausticTexture, ToneMap, tone_map};

use glam::{Vec2, Vec3};
use rayon::prelude::*;

use crate::brdf::Brdf;
use crate::error::{Error, Result};
use crate::photon_map::{PhotonMap, ReceiverPhotons};
use crate::progress::Progress;
use crate::scene::{Material, ObjectId, Receiver, Scene, SurfaceMapping, SurfacePoint};

/// The density estimator of [`bake_texture`].
///
/// `docs/ACCURACY.md` compares them against exact answers (`cargo run --release --example
/// accuracy`): for the faceted pool, [`Estimator::Beams`] reaches a given error in a small
/// fraction of the time of any photon estimate, which is why [`Estimator::Auto`], the default,
/// takes it wherever the photon map holds beams.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum Estimator {
    /// The default: [`Estimator::Beams`] for a receiver the photon map holds beams of (from
    /// [`trace_beams`](crate::trace::trace_beams)), the least error for the time by the study of
    /// `docs/ACCURACY.md`; [`Estimator::BoundaryCorrected`] for a receiver of photons alone, the
    /// paper's sharp k-NN look at its cost.
    #[default]
    Auto,
    /// The paper's estimate, exactly: the `k` nearest photons' weighted power over `pi r^2`,
    /// `r` the distance to the farthest. It counts that farthest photon, which lies on the
    /// disc's boundary, in full, and so overestimates by about `1 / (2k)` (3% at `k = 16`; see
    /// `docs/PHYSICS.md`). With `k` fixed it does not converge: each texel keeps a relative noise
    /// of about `1 / sqrt(k)` however many photons are traced, and the disc blurs sharp caustic
    /// edges (about 20% relative RMS error on the faceted pool of `docs/ACCURACY.md` from 1M to
    /// 16M photons). Cost: one k-NN query per texel (shared by tiles of texels). For reproducing
    /// the paper.
    Paper,
    /// The paper's gather with the boundary photon given half weight:
    /// `(sum_{i<k} f P_i + f P_k / 2) / (pi r^2)`. For stratified photons (the default jittered
    /// grid, and smooth refractions of it) this reduces the bias to +0.6% at `k = 16`; for
    /// uncorrelated (Poisson) photons it halves it. What [`Estimator::Auto`] bakes photons with.
    BoundaryCorrected,
    /// Fixed-radius density estimation, for speed: every photon within the radius `r`
    /// ([`BakeOptions::splat_radius`]) of a texel adds its power weighted by the 2D Epanechnikov
    /// kernel `2 (1 - d^2 / r^2) / (pi r^2)`, which integrates to 1 over the disc, so the texture
    /// integrates to the power that landed (up to the kernel's spill over the receiver's border).
    /// The trade-off against k-NN: the radius is the same everywhere, so bright caustics, where
    /// photons are dense, are blurred as much as dim regions, while dim regions are noisier (few
    /// photons in the disc) rather than blurred more; k-NN adapts the radius to the density,
    /// keeping the noise even (about `1/sqrt(k)`) and sharpening dense caustics. No photon
    /// count is required of a texel ([`BakeOptions::min_photons`] and the reach do not apply).
    Splat,
    /// k-NN that converges as photons are added: `k` grows with the receiver's photon count `n`,
    /// `k_n = k (n / 100,000)^(2/3)` (never below `k`, at most
    /// [`BakeOptions::MAX_NEIGHBOURS`]), the rate that balances the estimate's noise (about
    /// `1 / sqrt(k_n)`) against its blur (the radius, about `sqrt(k_n / n)`) for a smooth 2D
    /// density, so that both vanish as `n` grows; and each photon is weighted by Jensen's cone
    /// filter `1 - d / (1.1 r)`, normalised by `1 / (1 - 2 / 3.3)`, the farthest photon at half
    /// weight as in [`Estimator::BoundaryCorrected`]. The default reach and minimum count follow
    /// `k_n`. By default the texture is then scaled to integrate to the landed power
    /// ([`BakeOptions::conserve_energy`]), which a k-NN estimate overestimates by a few percent
    /// at caustic edges. It converges to the exact irradiance as `n` grows (slowly across sharp
    /// edges, which its growing disc blurs). It costs about `k_n / k` times the bake of the
    /// fixed-`k` estimators.
    Converging,
    /// Texel-footprint estimation: each photon's flux is spread over the texels by a texel-sized
    /// box convolved with a tent of half-width [`BakeOptions::footprint_blur`] texels, so a
    /// texel holds the flux landing on its own area (its footprint on the surface, through the
    /// inverse of the receiver's mapping) and a little of its neighbours', over that area. With
    /// no blur it is exactly the texel mean of the photons' irradiance, unbiased, with a noise of
    /// `1 / sqrt(photons in the texel)`; the blur trades noise for a blur of that many texels. The
    /// weights of a photon sum to one (the kernel's spill past the texture's border folds into the
    /// border texels), so the texture holds exactly the flux that landed. It does not alias, as
    /// point estimates at texel centres do, and costs one pass over the photons (no tree query).
    /// Needs the mapping's inverse ([`SurfaceMapping::texture_coordinates`]).
    ///
    /// [`SurfaceMapping::texture_coordinates`]: crate::scene::SurfaceMapping::texture_coordinates
    Footprint,
    /// Beams ([`trace_beams`](crate::trace::trace_beams), kept by
    /// [`PhotonMap::with_beams`]): each beam's flux is spread evenly over its footprint polygon,
    /// rasterised into the texture with exact coverage (each texel gets the fraction of the
    /// polygon's area inside it), and the map's photons (the parts of the light's grid that
    /// parted ways at the subdivision limit) are added to the texel they land in. The texture
    /// holds exactly the flux of the beams and photons; for flat elements the beams' part is the
    /// exact texel-mean irradiance, converging to it as the cells shrink (on the faceted pool of
    /// `docs/ACCURACY.md` the error falls about tenfold per tenfold more cells, below 1% from
    /// 100,000 cells). Cost: the bake is one pass over the beams and photons, each beam clipped
    /// against the few texels it covers; tracing costs two to three rays per cell where cells
    /// are small beside the elements, more where they are not. A map of photons alone bakes as
    /// [`Estimator::Footprint`] with no blur. Needs the mapping's inverse, as `Footprint`.
    Beams,
}

impl Estimator {
    /// Its name, as the enum spells it.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Auto => "Auto",
            Self::Paper => "Paper",
            Self::BoundaryCorrected => "BoundaryCorrected",
            Self::Splat => "Splat",
            Self::Converging => "Converging",
            Self::Footprint => "Footprint",
            Self::Beams => "Beams",
        }
    }

    /// `true` for the estimators that deposit flux into the texture.
    fn scatters(self) -> bool {
        matches!(self, Self::Footprint | Self::Beams)
    }

    /// The estimator `self` stands for on a receiver with (or without) beams.
    fn resolve(self, beams: bool) -> Self {
        match self {
            Self::Auto if beams => Self::Beams,
            Self::Auto => Self::BoundaryCorrected,
            e => e,
        }
    }
}

/// The cone filter's constant of [`Estimator::Converging`] (Jensen's `k`).
const CONE: f32 = 1.1;

/// The photon count at which [`Estimator::Converging`] uses the `k` asked for.
const CONVERGING_REFERENCE: f64 = 100_000.0;

/// `k_n` of [`Estimator::Converging`] for `n` photons on the receiver.
fn converging_k(k: usize, n: usize) -> usize {
    let grown = k as f64 * (n as f64 / CONVERGING_REFERENCE).powf(2.0 / 3.0);
    (grown.round() as usize).clamp(k, BakeOptions::MAX_NEIGHBOURS.max(k))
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
    splat_radius: Option<f32>,
    coherent: bool,
    footprint_blur: f32,
    conserve_energy: Option<bool>,
}

impl BakeOptions {
    /// The largest texture accepted, in texels: 2^26 (8192 x 8192). A bake holds about 44 bytes
    /// per texel (12 of float RGB, 32 of texel-to-surface points): 2.75 GiB at the cap.
    pub const MAX_TEXELS: u64 = 1 << 26;

    /// The largest `k` accepted: 2^16.
    pub const MAX_NEIGHBOURS: usize = 1 << 16;

    /// The largest [`BakeOptions::footprint_blur`], in texels.
    pub const MAX_FOOTPRINT_BLUR: f32 = 3.0;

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

    /// The kernel radius of [`Estimator::Splat`], in scene units. Default automatic: the radius
    /// that would hold `k` photons if the receiver's photons were spread evenly over its area,
    /// `sqrt(k A / (pi n))`.
    #[must_use]
    pub fn splat_radius(mut self, radius: f32) -> Self {
        self.splat_radius = Some(radius);
        self
    }

    /// Whether neighbouring texels share their candidate photons: each tile of 64 x 64 texels
    /// fetches, with one tree query, every photon any of its texels may gather, and each texel
    /// then searches only those (see `docs/ARCHITECTURE.md`). The result is the same bits as
    /// independent per-texel queries (`false`), several times faster. It applies where the
    /// receiver's photons lie on one axis-aligned plane and a tile's texels share one normal;
    /// elsewhere texels are gathered one by one. Default `true`.
    #[must_use]
    pub fn coherent(mut self, coherent: bool) -> Self {
        self.coherent = coherent;
        self
    }

    /// `k`.
    #[must_use]
    pub fn neighbour_count(&self) -> usize {
        self.neighbours
    }

    /// The half-width, in texels, of the tent that [`Estimator::Footprint`] convolves the texel
    /// box with: 0 (the default) counts each photon in the one texel it lands in, the exact texel
    /// mean of the photons' irradiance, which converges to the exact answer; more trades noise for
    /// blur (and a bias where the irradiance changes within that many texels). At most
    /// [`BakeOptions::MAX_FOOTPRINT_BLUR`].
    #[must_use]
    pub fn footprint_blur(mut self, texels: f32) -> Self {
        self.footprint_blur = texels;
        self
    }

    /// Whether the k-NN estimates ([`Estimator::Paper`], [`Estimator::BoundaryCorrected`],
    /// [`Estimator::Converging`], [`Estimator::Splat`]) are scaled, per channel, so that the
    /// texture's integral over the surface equals the power of the photons landed on the receiver
    /// (times its constant BRDF and the attenuation). A k-NN estimate does not conserve energy:
    /// where the density jumps (a caustic's edge) the dim side's discs reach into the bright
    /// side, and the texture integrates to a few percent more than landed (see
    /// `docs/ACCURACY.md`). This global correction removes that excess and leaves the local
    /// errors. [`Estimator::Footprint`] and [`Estimator::Beams`] conserve energy by construction
    /// and are unchanged. Needs a receiver with a diffuse BRDF ([`Brdf::constant`]) and a mapping
    /// that knows its texels' areas ([`SurfaceMapping::area_per_uv`]); asked for explicitly on
    /// another, it is an error.
    ///
    /// Default: on for [`Estimator::Converging`] (its bias correction: it converges, and keeps
    /// the energy that landed, where its receiver allows), off for the others, whose estimates
    /// stay as the paper and `docs/PHYSICS.md` describe them.
    #[must_use]
    pub fn conserve_energy(mut self, conserve: bool) -> Self {
        self.conserve_energy = Some(conserve);
        self
    }

    /// Whether the bake with `estimator` keeps the landed energy
    /// ([`BakeOptions::conserve_energy`]): `Some(explicit)` or the default.
    fn conserves(&self, estimator: Estimator) -> Option<bool> {
        self.conserve_energy
            .or((estimator == Estimator::Converging).then_some(true))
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
        if let Some(r) = self.splat_radius
            && !(r.is_finite() && r > 0.0)
        {
            return Err(Error::InvalidOption {
                name: "splat_radius",
                value: f64::from(r),
                reason: "must be finite and > 0",
            });
        }
        if !(self.footprint_blur >= 0.0 && self.footprint_blur <= Self::MAX_FOOTPRINT_BLUR) {
            return Err(Error::InvalidOption {
                name: "footprint_blur",
                value: f64::from(self.footprint_blur),
                reason: "must be between 0 and BakeOptions::MAX_FOOTPRINT_BLUR (3) texels",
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
            estimator: Estimator::Auto,
            splat_radius: None,
            coherent: true,
            footprint_blur: 0.0,
            conserve_energy: None,
        }
    }
}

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
/// [`Brdf`] and `c` the attenuation factor. With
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
    mapping: Option<std::sync::Arc<dyn SurfaceMapping>>,
    /// For the estimators that deposit into the texture, made once (`None` inside: the mapping
    /// has no inverse).
    scatter: std::sync::OnceLock<Option<Scatter>>,
}

/// What [`Estimator::Footprint`] and [`Estimator::Beams`] keep of the receiver.
#[derive(Clone, Debug)]
struct Scatter {
    mapping: std::sync::Arc<dyn SurfaceMapping>,
    /// Each texel's area on the surface (0 off it).
    areas: Vec<f32>,
}

impl Scatter {
    /// The texels' normals and areas under `mapping`, or `None` if it has no inverse (or no
    /// area for a texel on the surface).
    fn new(
        mapping: std::sync::Arc<dyn SurfaceMapping>,
        points: &[Option<SurfacePoint>],
        width: u32,
        height: u32,
    ) -> Option<Self> {
        let texels = f64::from(width) * f64::from(height);
        let areas = points
            .par_iter()
            .map(|p| match p {
                Some(sp) => mapping
                    .area_per_uv(sp)
                    .map(|a| (f64::from(a) / texels) as f32)
                    .filter(|a| *a > 0.0),
                None => Some(0.0),
            })
            .collect::<Option<Vec<f32>>>()?;
        let sp = points.iter().flatten().next()?;
        mapping.texture_coordinates(sp.position, sp.element)?;
        Some(Self { mapping, areas })
    }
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
            .collect::<Vec<Option<SurfacePoint>>>();
        if options.conserve_energy == Some(true) && material.brdf().constant().is_none() {
            return Err(Error::InvalidOption {
                name: "conserve_energy",
                value: 1.0,
                reason: "needs a receiver with a diffuse (constant) BRDF",
            });
        }
        let mapping = receiver.surface_mapping_arc();
        let scatter = std::sync::OnceLock::new();
        // The estimators that deposit, and the energy correction, need the mapping's inverse:
        // checked here. `Auto` prepares for beams at the first bake of a map that has some.
        if options.estimator.scatters() || options.conserve_energy == Some(true) {
            let prepared = mapping
                .clone()
                .and_then(|m| Scatter::new(m, &points, width, height));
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
            mapping,
            scatter,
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
        let k = self.options.neighbours;
        let texels = u64::from(width) * u64::from(height);
        if let Some(p) = progress {
            p.start(texels);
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
            self.scatter_all(scatter, estimator, photon_map, image.as_mut())?;
            if let Some(p) = progress {
                p.advance(texels);
            }
            return Ok(());
        }
        let Some(photons) = photon_map.receiver(self.object) else {
            if let Some(p) = progress {
                p.advance(texels);
            }
            return Ok(());
        };
        let n = photons.len();
        let cone = estimator == Estimator::Converging;
        let k = if cone { converging_k(k, n) } else { k };
        // The radius that would hold `k` photons if they were spread evenly over the receiver.
        let even = (k as f32 * self.area / (std::f32::consts::PI * n as f32)).sqrt();
        let setup = Setup {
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
            corrected: matches!(
                estimator,
                Estimator::BoundaryCorrected | Estimator::Converging
            ),
            cone,
            coherent: self.options.coherent,
            exact_sums: {
                let limit = 28u32.saturating_sub(usize::BITS - k.leading_zeros());
                photons.power_span().iter().all(|&span| span < limit)
            },
        };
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
            self.conserve(photon_map, image.as_mut(), explicit)?;
        }
        Ok(())
    }

    /// The receiver's [`Scatter`], made at the first call; `None` if its mapping has no inverse.
    fn scatter(&self) -> Option<&Scatter> {
        self.scatter
            .get_or_init(|| {
                let (width, height) = (self.options.width, self.options.height);
                self.mapping
                    .clone()
                    .and_then(|m| Scatter::new(m, &self.points, width, height))
            })
            .as_ref()
    }

    /// [`BakeOptions::conserve_energy`]: `out` scaled per channel so that it integrates to the
    /// landed power times the constant BRDF and the attenuation.
    fn conserve(&self, photon_map: &PhotonMap, out: &mut [f32], explicit: bool) -> Result<()> {
        let (Some(f), Some(scatter)) = (self.receiver.brdf().constant(), self.scatter()) else {
            if !explicit {
                return Ok(());
            }
            if self.receiver.brdf().constant().is_none() {
                return Err(Error::InvalidOption {
                    name: "conserve_energy",
                    value: 1.0,
                    reason: "needs a receiver with a diffuse (constant) BRDF",
                });
            }
            return Err(Error::NoInverseMapping {
                object: self.object.index(),
                estimator: "conserve_energy",
            });
        };
        let Some(photons) = photon_map.receiver(self.object) else {
            return Ok(());
        };
        let landed = photons.total_power();
        // Summed in fixed chunks, in order: the same bits at any thread count.
        let parts: Vec<glam::DVec3> = out
            .par_chunks(3 * 4096)
            .zip(scatter.areas.par_chunks(4096))
            .map(|(t, a)| {
                t.chunks(3)
                    .zip(a)
                    .map(|(t, &a)| Vec3::from_slice(t).as_dvec3() * f64::from(a))
                    .sum::<glam::DVec3>()
            })
            .collect();
        let integral: glam::DVec3 = parts.iter().sum();
        let want = landed * (f * self.options.attenuation).as_dvec3();
        let scale = glam::DVec3::select(
            integral.cmpgt(glam::DVec3::ZERO),
            want / integral,
            glam::DVec3::ONE,
        )
        .as_vec3();
        if !scale.is_finite() {
            return Err(Error::NonFiniteEstimate);
        }
        out.par_chunks_mut(3).for_each(|t| {
            let v = Vec3::from_slice(t) * scale;
            t.copy_from_slice(&v.to_array());
        });
        Ok(())
    }
}

impl Baker {
    /// [`Estimator::Footprint`] and [`Estimator::Beams`]: the receiver's photons and beams
    /// deposited into `out`.
    fn scatter_all(
        &self,
        scatter: &Scatter,
        estimator: Estimator,
        photon_map: &PhotonMap,
        out: &mut [f32],
    ) -> Result<()> {
        let (width, height) = (self.options.width as usize, self.options.height as usize);
        let mapping = &*scatter.mapping;
        let photons = photon_map.photons_on(self.object);
        let beams = if estimator == Estimator::Beams {
            photon_map.beams_on(self.object)
        } else {
            &[]
        };
        let to_texel = |p: Vec3, element: u32| {
            mapping
                .texture_coordinates(p, element)
                .map(|uv| scatter::texel_coordinates(uv, width, height))
        };
        let polygons: Vec<scatter::Polygon> = beams
            .par_iter()
            .filter_map(|b| {
                let c = b.corners.map(|c| to_texel(c, b.element));
                Some(scatter::Polygon {
                    corners: [c[0]?, c[1]?, c[2]?, c[3]?],
                    power: b.power,
                    direction: b.direction,
                })
            })
            .collect();
        let points: Vec<scatter::Point> = photons
            .par_iter()
            .filter_map(|p| {
                Some(scatter::Point {
                    at: to_texel(p.position, p.element)?,
                    power: p.power,
                    direction: p.direction,
                })
            })
            .collect();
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
        scatter::deposit(&polygons, &points, blur, &texels, scale, &eval, out);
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
        if f != Vec3::ONE {
            out.par_chunks_mut(3).for_each(|t| {
                let v = Vec3::from_slice(t) * f;
                t.copy_from_slice(&v.to_array());
            });
        }
        if out.par_iter().any(|v| !v.is_finite()) {
            return Err(Error::NonFiniteEstimate);
        }
        Ok(())
    }
}

/// What every texel of a bake shares.
struct Setup<'a> {
    photons: ReceiverPhotons<'a>,
    k: usize,
    min_photons: usize,
    reach: f32,
    /// The kernel radius of [`Estimator::Splat`].
    splat: Option<f32>,
    brdf: &'a dyn Brdf,
    /// The BRDF's value if it is the same for every direction.
    constant: Option<Vec3>,
    scale: f32,
    corrected: bool,
    /// Weights by the cone filter ([`Estimator::Converging`]).
    cone: bool,
    /// Every sum of up to `k` of the receiver's powers, each whole or halved, is exact in `f64`
    /// ([`ReceiverPhotons::power_span`]).
    exact_sums: bool,
    coherent: bool,
}

/// Per-thread buffers of a band of tiles.
#[derive(Default)]
struct Band {
    scratch: gather::Scratch,
    /// Texel indices in the band, and their points, of the tile at hand.
    texels: Vec<usize>,
    points: Vec<Vec3>,
}

impl Setup<'_> {
    /// Bakes one band of `gather::TILE` rows (fewer at the bottom), tile by tile.
    fn band(
        &self,
        band: &mut Band,
        texels: &mut [f32],
        points: &[Option<SurfacePoint>],
        width: usize,
    ) -> Result<()> {
        let rows = points.len() / width;
        for col in (0..width).step_by(gather::TILE) {
            band.texels.clear();
            band.points.clear();
            let mut normal = None;
            let mut shared = true;
            for row in 0..rows {
                for c in col..(col + gather::TILE).min(width) {
                    let i = row * width + c;
                    if let Some(sp) = &points[i] {
                        band.texels.push(i);
                        band.points.push(sp.position);
                        match normal {
                            None => normal = Some(sp.normal),
                            Some(n) => shared &= n == sp.normal,
                        }
                    }
                }
            }
            let Some(normal) = normal else {
                continue;
            };
            let plane = self.photons.plane();
            let tiled = self.coherent && shared && plane.is_some();
            let photons = self.photons;
            let facing = photons.facing(normal);
            let (grid, mut known) = match plane {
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
            };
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
                        self.knn_value(&mut scratch.found, n)?
                    }
                    (None, None) => {
                        photons.k_nearest(
                            x,
                            self.k,
                            f64::from(self.reach),
                            &facing,
                            &mut scratch.ranked,
                        );
                        scratch.found.clear();
                        scratch.found.extend(
                            scratch
                                .ranked
                                .iter()
                                .map(|r| gather::Rank::new(r.d2, r.item)),
                        );
                        gather::select_k(&mut scratch.found, self.k);
                        self.knn_value(&mut scratch.found, n)?
                    }
                };
                texels[i * 3..i * 3 + 3].copy_from_slice(&value.to_array());
            }
        }
        Ok(())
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

    /// The k-NN estimate from the texel's photons: the `k`-th nearest last (when there are
    /// `k`), the others in any order.
    fn knn_value(&self, found: &mut [gather::Rank], n: Vec3) -> Result<Vec3> {
        if found.len() < self.min_photons {
            return Ok(Vec3::ZERO);
        }
        let k = self.k;
        let full = found.len() == k;
        let half = full && self.corrected;
        let last = found.len() - 1;
        // A pile of coincident photons (r_k = 0) would give an infinite estimate: the radius
        // never falls below a thousandth of the reach.
        let r = if full {
            (found[last].d2().sqrt() as f32).max(self.reach * 1e-3)
        } else {
            self.reach
        };
        let cone_radius = f64::from(CONE) * f64::from(r);
        // The photon's weight: the cone filter's, and half for the boundary photon.
        let shape = |i: usize, rank: gather::Rank| -> f32 {
            let cone = if self.cone {
                (1.0 - rank.d2().sqrt() / cone_radius).max(0.0) as f32
            } else {
                1.0
            };
            if half && i == last { cone * 0.5 } else { cone }
        };
        let sum = match self.constant {
            // A diffuse BRDF, and powers whose sums are all exact in `f64` (their exponents span
            // little): the sum in any order is the same bits, with no check per texel. With the
            // boundary photon at half weight, the sum of all less half of it: the sum of all is
            // exact, and so is the difference (it is such a sum too, so a double holds it).
            Some(f) if self.exact_sums && !self.cone => {
                let mut sum = glam::DVec3::ZERO;
                for r in found.iter() {
                    sum += self.photons.power(r.item()).as_dvec3();
                }
                if half {
                    sum -= (self.photons.power(found[last].item()) * 0.5).as_dvec3();
                }
                f * sum.as_vec3()
            }
            // A diffuse BRDF: the powers summed, then weighted once (and nothing can fail).
            Some(f) => {
                let power = |i: usize, rank: gather::Rank| {
                    let p = self.photons.power(rank.item());
                    Ok::<_, std::convert::Infallible>(if self.cone || (half && i == last) {
                        p * shape(i, rank)
                    } else {
                        p
                    })
                };
                let Ok(sum) = gather::sum_exactly(found, true, power);
                f * sum
            }
            None => {
                let weight = |i: usize, rank: gather::Rank| -> Result<Vec3> {
                    let w = self.brdf(rank.item(), n)? * self.photons.power(rank.item());
                    Ok(w * shape(i, rank))
                };
                gather::sum_exactly(found, true, weight)?
            }
        };
        // The cone filter integrates to `1 - 2 / (3 CONE)` of the disc.
        let sum = if self.cone {
            sum / (1.0 - 2.0 / (3.0 * CONE))
        } else {
            sum
        };
        let value = sum * (self.scale / (r * r));
        if !value.is_finite() {
            return Err(Error::NonFiniteEstimate);
        }
        Ok(value)
    }

    /// The fixed-radius estimate: each photon within `radius` weighted by the 2D Epanechnikov
    /// kernel `2 (1 - d^2 / r^2) / (pi r^2)`.
    fn splat_value(&self, found: &mut [gather::Rank], n: Vec3, radius: f32) -> Result<Vec3> {
        let r2 = f64::from(radius) * f64::from(radius);
        let weight = |_: usize, r: gather::Rank| -> Result<Vec3> {
            let kernel = (1.0 - r.d2() / r2) as f32;
            let p = self.photons.power(r.item()) * kernel;
            Ok(match self.constant {
                Some(_) => p,
                None => self.brdf(r.item(), n)? * p,
            })
        };
        let sum = gather::sum_exactly(found, false, weight)?;
        let sum = self.constant.map_or(sum, |f| f * sum);
        let value = sum * (2.0 * self.scale / (radius * radius));
        if !value.is_finite() {
            return Err(Error::NonFiniteEstimate);
        }
        Ok(value)
    }
}
