//! The options of a bake: the estimator, the texture's size, the neighbours and the reach.

use crate::error::{Error, Result, check_option};

/// The density estimator of [`bake_texture`](super::bake_texture).
///
/// `docs/ACCURACY.md` compares them against exact answers (`cargo run --release --example
/// accuracy`).
///
/// **Which to use.**
/// - *A floor, or any flat receiver under faceted water or glass, lit by a directional light*:
///   trace beams ([`trace_beams`](crate::trace::trace_beams)) and keep [`Estimator::Auto`],
///   which bakes them as [`Estimator::Beams`]: exact for flat elements, with no noise, and a
///   given error in a small fraction of the time of any photon estimate.
/// - *A lightmap atlas (a [`UvMapping`](crate::scene::UvMapping) of charts with edges)*:
///   [`Estimator::Auto`] too. On beams each texel gets the exact part of every footprint over
///   its covered area; on photons the k-nearest disc of a texel by a chart's edge is counted over
///   its area on the surface, so the first texel row is as bright as the rows inside. Of the
///   estimates that deposit photons, [`Estimator::Footprint`] with no blur (its default) keeps
///   each texel to the photons on its own area, exact at the charts' edges but noisier where
///   photons are sparse. [`Estimator::Paper`], [`Estimator::BoundaryCorrected`] and
///   [`Estimator::Splat`] darken the texels within their disc of a receiver's border.
/// - *An estimate that converges as photons are added*: [`Estimator::Footprint`] (no blur) or
///   [`Estimator::Beams`], which give each texel's mean. The k-nearest estimates sample each
///   texel's centre with a disc of `k` photons: their noise stays, and where caustic lines run
///   through a texel (under smooth water) the centre's value is not the texel's.
/// - *Photons or beams.* Beams win where the light reaches the receiver through few, flat
///   elements along paths that stay together (a sun or a lamp through water or a pane): each
///   beam is one exact polygon, and the landed flux is exact at any cell count. Photons win
///   where paths part ways often (curved glass with smooth normals, whose far side parts a
///   beam's rays at every edge; light through several objects): there beams split to their
///   subdivision limit and end as photons anyway, at more cost per unit of light (the benchmark
///   report's glass on a table measures it); and a photon count bounds the cost of a frame in
///   advance.
///   [`beam_cost`](crate::trace::beam_cost) gives the rays of a beam trace's first pass before
///   it traces (a sun's disc multiplies those of beams from the elements by its directions),
///   to set against the photons that would take their place.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum Estimator {
    /// The default: [`Estimator::Beams`] for a receiver the photon map holds beams of (from
    /// [`trace_beams`](crate::trace::trace_beams)); for a receiver of photons alone, the `k`
    /// nearest photons with the farthest not counted, over the area of their disc on the
    /// receiver's surface: `sum_{i<k} f P_i / a(r)`, `a(r)` the part of the disc of radius `r`
    /// (the distance to the `k`-th) inside the receiver's border (`pi r^2` away from it).
    ///
    /// For uniform random photons of density `lambda` the `k`-th nearest's distance has
    /// `lambda a(r)` distributed as Gamma(k, 1), whose reciprocal has the mean `1 / (k - 1)`:
    /// this estimate's mean is `lambda`, unbiased (the paper's, with `k`, is `k / (k - 1)` times
    /// it), near the border as inside; its relative deviation is `1 / sqrt(k - 2)`. With `k = 1`
    /// the one photon counts half. Where the density changes within the disc (a caustic's edge)
    /// every k-NN estimate blurs, and its integral exceeds the landed power; so `Auto` scales
    /// the texture, per channel, to the power landed at the front of the receiver
    /// ([`BakeOptions::conserve_energy`], on by default here): its flux over the receiver is the
    /// flux that landed. That scale takes the excess gathered at caustic edges from every texel,
    /// more with a larger `k`; `conserve_energy(false)` keeps each texel's own estimate. The
    /// border is exact for a flat receiver: the edges of its elements that no other element
    /// shares, in the texel's plane.
    #[default]
    Auto,
    /// The paper's estimate, exactly: the `k` nearest photons' weighted power over `pi r^2`,
    /// `r` the distance to the farthest. Biased high: it counts that farthest photon, which lies
    /// on the disc's boundary, in full, so for uniform random photons its mean is `k / (k - 1)`
    /// times the irradiance (16/15 at `k = 16`); for stratified photons (the default jittered
    /// grid through flat water) about `1 + 1 / (2k)` (see `docs/PHYSICS.md`). Its discs reach past
    /// a receiver's border, which darkens the texels there. With `k` fixed it does not converge:
    /// each texel keeps a relative noise of about `1 / sqrt(k)` however many photons are traced,
    /// and the disc blurs sharp caustic edges (`docs/ACCURACY.md` measures its error on the
    /// faceted pool). Cost: one k-NN query per texel (shared by tiles of texels). For
    /// reproducing the paper.
    Paper,
    /// The paper's gather with the boundary photon given half weight:
    /// `(sum_{i<k} f P_i + f P_k / 2) / (pi r^2)`. For stratified photons (the default jittered
    /// grid, and smooth refractions of it) this removes most of the paper's bias
    /// (`docs/ACCURACY.md` measures what is left); for uniform random (Poisson) photons it
    /// halves it, to a mean of `(k - 1/2) / (k - 1)` times the irradiance. Its discs reach past a
    /// receiver's border as the paper's do. [`Estimator::Auto`] on photons removes both biases.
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
    /// [`PhotonMap::with_beams`](crate::photon_map::PhotonMap::with_beams)): each beam's flux is spread evenly over its footprint polygon,
    /// rasterised into the texture with exact coverage (each texel gets the fraction of the
    /// polygon's area inside it), and the map's photons (the parts of the light's grid that
    /// parted ways at the subdivision limit) are added to the texel they land in. The texture
    /// holds exactly the flux of the beams and photons that arrive at the receiver's front (as
    /// every estimator, it shows the front's irradiance: light landing on the back, such as
    /// that leaving a glass ball through the receiver's plane upwards, counts in
    /// [`TraceStats::stored_power`](crate::trace::TraceStats::stored_power) of [`BeamTrace::stats`](crate::trace::BeamTrace::stats) but not here); for flat elements the beams' part is the
    /// exact texel-mean irradiance, converging to it as the cells shrink (on the faceted pool of
    /// `docs/ACCURACY.md` measures the error falling with the cell count). Cost: the bake is one pass over the beams and photons, each beam clipped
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
            Self::Footprint => "Footprint",
            Self::Beams => "Beams",
        }
    }

    /// `true` for the estimators that deposit flux into the texture.
    pub(super) fn scatters(self) -> bool {
        matches!(self, Self::Footprint | Self::Beams)
    }

    /// The estimator `self` stands for on a receiver with (or without) beams.
    pub(super) fn resolve(self, beams: bool) -> Self {
        match self {
            Self::Auto if beams => Self::Beams,
            e => e,
        }
    }
}

/// Options of [`bake_texture`](super::bake_texture), built from [`BakeOptions::default`] by value:
///
/// ```
/// use caustics::bake::BakeOptions;
/// let options = BakeOptions::default().resolution(512, 512).neighbours(16).attenuation(1.5);
/// assert_eq!(options.neighbour_count(), 16);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BakeOptions {
    pub(super) width: u32,
    pub(super) height: u32,
    pub(super) neighbours: usize,
    pub(super) attenuation: f32,
    pub(super) min_photons: Option<usize>,
    pub(super) max_radius: Option<f32>,
    pub(super) estimator: Estimator,
    pub(super) splat_radius: Option<f32>,
    pub(super) coherent: bool,
    pub(super) footprint_blur: f32,
    pub(super) conserve_energy: Option<bool>,
    pub(super) gutter: u32,
}

impl BakeOptions {
    /// The largest texture accepted, in texels: 2^26 (8192 x 8192). A bake holds about 44 bytes
    /// per texel (12 of float RGB, 32 of texel-to-surface points): 2.75 GiB at the cap.
    pub const MAX_TEXELS: u64 = 1 << 26;

    /// The largest `k` accepted: 2^16.
    pub const MAX_NEIGHBOURS: usize = 1 << 16;

    /// The largest [`BakeOptions::footprint_blur`], in texels.
    pub const MAX_FOOTPRINT_BLUR: f32 = 3.0;

    /// The default [`BakeOptions::gutter`]: 4 texels, so that the mip levels a renderer
    /// samples near a chart's edge, down to the one of 4 x 4 texel blocks, average texels of the
    /// chart and its gutter only.
    pub const DEFAULT_GUTTER: u32 = 4;

    /// The largest [`BakeOptions::gutter`], in texels.
    pub const MAX_GUTTER: u32 = 256;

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
    /// `3 sqrt(k A / (pi n))`. A radius whose disc area `pi r^2` is not a normal `f32` is an
    /// [`Error::InvalidOption`] at the bake.
    #[must_use]
    pub fn max_radius(mut self, radius: f32) -> Self {
        self.max_radius = Some(radius);
        self
    }

    /// The density estimator. Default [`Estimator::Auto`].
    #[must_use]
    pub fn estimator(mut self, estimator: Estimator) -> Self {
        self.estimator = estimator;
        self
    }

    /// The kernel radius of [`Estimator::Splat`], in scene units. Default automatic: the radius
    /// that would hold `k` photons if the receiver's photons were spread evenly over its area,
    /// `sqrt(k A / (pi n))`. A radius whose disc area `pi r^2` is not a normal `f32` is an
    /// [`Error::InvalidOption`] at the bake.
    #[must_use]
    pub fn splat_radius(mut self, radius: f32) -> Self {
        self.splat_radius = Some(radius);
        self
    }

    /// Whether neighbouring texels share their candidate photons: each tile of 64 x 64 texels
    /// fetches, with one tree query, every photon any of its texels may gather, and each texel
    /// then searches only those (see `docs/ARCHITECTURE.md`). The result is the same bits as
    /// independent per-texel queries (`false`), faster (`docs/PERFORMANCE.md` measures by how
    /// much). It applies where the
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

    /// Whether the k-NN estimates ([`Estimator::Auto`] on photons, [`Estimator::Paper`],
    /// [`Estimator::BoundaryCorrected`], [`Estimator::Splat`]) are scaled, per channel, so that the
    /// texture's integral over the surface equals the power of the photons landed on the receiver
    /// (times its constant BRDF and the attenuation). A k-NN estimate does not conserve energy:
    /// where the density jumps (a caustic's edge) the dim side's discs reach into the bright
    /// side, and the texture integrates to a few percent more than landed (see
    /// `docs/ACCURACY.md`). This global correction removes that excess and leaves the local
    /// errors. [`Estimator::Footprint`] and [`Estimator::Beams`] conserve energy by construction
    /// and are unchanged. Needs a receiver with a diffuse BRDF ([`Brdf::constant`](crate::brdf::Brdf::constant)) and a mapping
    /// that knows its texels' areas ([`SurfaceMapping::area_per_uv`](crate::scene::SurfaceMapping::area_per_uv)); asked for explicitly on
    /// another, it is an error.
    ///
    /// Default: on for [`Estimator::Auto`] on photons, where the receiver allows (the power
    /// landed at the receiver's front; a texture holding nothing is left as it is); off for the
    /// others, whose estimates stay as the paper and `docs/PHYSICS.md` describe them.
    #[must_use]
    pub fn conserve_energy(mut self, conserve: bool) -> Self {
        self.conserve_energy = Some(conserve);
        self
    }

    /// Whether the bake with `estimator` keeps the landed energy
    /// ([`BakeOptions::conserve_energy`]): `Some(explicit)` or the default.
    pub(super) fn conserves(&self, estimator: Estimator) -> Option<bool> {
        self.conserve_energy
            .or((estimator == Estimator::Auto).then_some(true))
    }

    /// Texels outside every chart of the receiver's texture (where
    /// [`Baker::coverage`](super::Baker::coverage) is zero) filled from the chart's edge, in
    /// rings of this many texels (default [`BakeOptions::DEFAULT_GUTTER`]): each ring takes the
    /// mean of its neighbours in the rings before, so a renderer's bilinear and mip-mapped samples
    /// along an edge see the edge's values, not black. Zero leaves them zero. The gutter holds no
    /// flux of its own: integrals over the surface take the covered texels only.
    ///
    /// ```
    /// use caustics::bake::BakeOptions;
    /// let options = BakeOptions::default().gutter(8);
    /// assert_eq!(options.gutter_texels(), 8);
    /// ```
    #[must_use]
    pub fn gutter(mut self, texels: u32) -> Self {
        self.gutter = texels;
        self
    }

    /// The [`BakeOptions::gutter`] in texels.
    #[must_use]
    pub fn gutter_texels(&self) -> u32 {
        self.gutter
    }

    /// `(width, height)`.
    #[must_use]
    pub fn dimensions(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    pub(super) fn validate(&self) -> Result<()> {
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
        check_option(
            self.neighbours <= Self::MAX_NEIGHBOURS,
            "neighbours",
            self.neighbours as f64,
            "at most BakeOptions::MAX_NEIGHBOURS (2^16)",
        )?;
        check_option(
            self.attenuation.is_finite() && self.attenuation >= 0.0,
            "attenuation",
            f64::from(self.attenuation),
            "must be finite and >= 0",
        )?;
        // A radius whose disc area `pi r^2` is not a normal `f32` would make every density
        // zero or infinite: a black texture, or an error blaming the photons.
        let disc = |name, radius: Option<f32>| {
            radius.map_or(Ok(()), |r| {
                check_option(
                    (std::f32::consts::PI * r * r).is_normal() && r > 0.0,
                    name,
                    f64::from(r),
                    "must be > 0 with a disc area pi r^2 that is a normal f32 (about 6e-20 to 1e19)",
                )
            })
        };
        disc("max_radius", self.max_radius)?;
        disc("splat_radius", self.splat_radius)?;
        check_option(
            self.footprint_blur >= 0.0 && self.footprint_blur <= Self::MAX_FOOTPRINT_BLUR,
            "footprint_blur",
            f64::from(self.footprint_blur),
            "must be between 0 and BakeOptions::MAX_FOOTPRINT_BLUR (3) texels",
        )?;
        check_option(
            self.gutter <= Self::MAX_GUTTER,
            "gutter",
            f64::from(self.gutter),
            "at most BakeOptions::MAX_GUTTER (256) texels",
        )?;
        if let Some(m) = self.min_photons {
            check_option(
                m != 0 && m <= self.neighbours,
                "min_photons",
                m as f64,
                "must be at least 1 and at most k (the neighbour count)",
            )?;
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
            gutter: Self::DEFAULT_GUTTER,
        }
    }
}
