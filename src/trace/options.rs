//! The options of tracing: how many photons, which structures find the hits, which normal
//! refracts, which element test decides.

use super::intersect::ElementTest;
use crate::error::{Error, Result};

/// How intersections are found. Every choice gives the same hits (the same elements at the same
/// `t`, bit for bit), so the same photons and beams; they differ in speed alone.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum Acceleration {
    /// A two-level structure over the scene (the default), built once for all lights: a
    /// uniform 2D grid for each object shaped like a height field (a water surface), one SAH
    /// bounding volume hierarchy over every other element. A directional light whose photons
    /// are many against the scene's elements also gets structures of its own, built when its
    /// photons are traced (as [`Acceleration::PerLight`]); a light of few photons uses the
    /// scene's alone, so that many lights cost about their photons, not a build each.
    /// `docs/PERFORMANCE.md` measures it.
    #[default]
    Auto,
    /// [`Acceleration::Auto`] with every light's own structures built whatever its photon count:
    /// the light's first hits from a grid over its emission plane (each element listed by depth
    /// with its edges as seen along the light, which decide most rays without the element test),
    /// and with [`Normals::Flat`] a photon's second hit without the water's grid where the
    /// element it leaves is clear of the rest of the water along its refracted direction.
    PerLight,
    /// One SAH bounding volume hierarchy over all elements: for scenes without a
    /// height-field-like object, `Auto` is this.
    Bvh,
    /// The paper's every-ray-against-every-element loop: the reference, slow on large scenes.
    BruteForce,
}

/// Which normal refracts a photon at a hit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum Normals {
    /// The element's own plane normal (the paper's polygons): exact for faceted objects (a
    /// prism, a cut gem). On a tessellated smooth surface every facet sends a parallel beam, so the
    /// caustic is a mosaic of the facets.
    #[default]
    Flat,
    /// The vertex normals interpolated at the hit
    /// ([`Object::interpolated_normal`](crate::scene::Object::interpolated_normal)): a tessellated
    /// smooth surface (water) refracts as the smooth surface would, giving smooth caustic curves
    /// already at coarse tessellations. Wrong across sharp edges, whose vertex normals are
    /// averages. Where the interpolated normal would send a photon back through the plane it is
    /// crossing, the flat normal is used for that event.
    Interpolated,
}

/// Where [`trace_beams`](super::trace_beams) starts a light's beams.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[non_exhaustive]
pub enum BeamStart {
    /// From the elements (the default), for every kind of light: each specular element's
    /// polygon, as the light sees it (along a directional light's rays, or from a point or
    /// spot light onto each face of its cube of directions, a spot's cone cut from it), is a
    /// beam of its own, cut in four until no piece is larger than a cell of the light's grid
    /// ([`BeamOptions::cells`] sets the cells' size). Its rays are aimed at the element, a
    /// hair inside its corners, so the light is cut at the elements' edges exactly, whatever the
    /// cell count, and the beam ends on the footprint the element refracts it onto; from a lamp
    /// each piece carries the light of its exact solid angle. Where another element lies in
    /// front of part of it, that part is cut away before any ray (the other's beam carries its
    /// light); where its rays part ways later, it is split or subdivided as a cell is. Each piece
    /// of at most a cell costs three rays or more per pass (one pass per partial reflection
    /// followed), so a scene of many more elements than cells costs more rays than
    /// [`BeamStart::Cells`].
    #[default]
    Elements,
    /// From the cells of the light's grid: each cell's four corner rays, the cell cut where they
    /// part ways (see [`trace_beams`](super::trace_beams)).
    Cells,
}

/// Options of [`trace_photons`](super::trace_photons), built from [`TraceOptions::default`] by value:
///
/// ```
/// use caustics::trace::TraceOptions;
/// let options = TraceOptions::default().photons(250_000).seed(7).fresnel(false);
/// assert_eq!(options.photon_count(), 250_000);
/// ```
///
/// Options are plain settings, comparable and (with the `serde` feature) serializable; a trace's
/// progress is given to the call itself ([`trace_photons_with_progress`](super::trace_photons_with_progress)).
/// [`trace_beams`](super::trace_beams) takes these and its own [`BeamOptions`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TraceOptions {
    pub(super) photons: usize,
    pub(super) seed: u64,
    pub(super) jitter: bool,
    pub(super) fresnel: bool,
    pub(super) max_depth: u32,
    pub(super) acceleration: Acceleration,
    pub(super) normals: Normals,
    pub(super) element_test: ElementTest,
    pub(super) spectral_bands: u32,
    pub(crate) reflections: u32,
    pub(crate) reflection_roulette: f32,
}

impl TraceOptions {
    /// The largest photon count accepted: 2^26 (67 million). Each stored
    /// [`Photon`](super::Photon) takes 44 bytes, written once into the result as the blocks are
    /// traced, in order; with [`TraceOptions::MAX_SCENE_ELEMENTS`] the largest trace stays under
    /// the 8 GiB bound of `docs/RELIABILITY.md`.
    pub const MAX_PHOTONS: usize = 1 << 26;

    /// The most elements, over all its objects, of a scene that [`trace_photons`](super::trace_photons)
    /// and [`trace_beams`](super::trace_beams) trace: 2^23 (8 million triangles). The structures
    /// that find the rays' hits take a few hundred bytes per element beside the objects
    /// themselves; with [`TraceOptions::MAX_PHOTONS`] photons the largest trace stays under the
    /// 8 GiB bound of `docs/RELIABILITY.md`. A larger scene is [`Error::SceneTooLarge`], checked
    /// before anything is built.
    pub const MAX_SCENE_ELEMENTS: usize = 1 << 23;

    /// The most rays [`trace_beams`](super::trace_beams) traces (corner rays, subdivisions and
    /// photons, over every pass): 2^25, chosen from the rays per second the slowest beam traces
    /// reach on a two-core machine (rays through many interfaces of intersecting glass, split
    /// exactly at each), so that the largest accepted trace finishes within minutes; a simple
    /// scene's rays are many times faster. A trace that must need more in its first pass, by
    /// its cells' corner rays or its elements' lattices alone (many cells times many elements:
    /// [`beam_cost`](super::beam_cost)), is refused before it starts with
    /// [`Error::BeamCost`]; one that needs more as it goes (many cells whose rays part ways,
    /// subdivided [`BeamOptions::subdivisions`] times) stops there with [`Error::BeamBudget`].
    pub const MAX_BEAM_RAYS: usize = 1 << 25;

    /// The most beams and photons [`trace_beams`](super::trace_beams) returns in all: 2^25. A
    /// [`Beam`](super::Beam) takes 80 bytes, so the output stays under about 3 GiB, with room for
    /// the photon map built from it. A trace that would return more stops with
    /// [`Error::BeamBudget`].
    pub const MAX_BEAM_OUTPUT: usize = 1 << 25;

    /// The number of photons (rays) emitted in all, shared between the lights in proportion to
    /// the power they send onto the refractive objects. Each light's grid has `nu x nv` rays, at
    /// most its share. A scene with a dispersive medium needs at least one photon per band
    /// ([`TraceOptions::spectral_bands`]): fewer is an [`Error::InvalidOption`] named
    /// `"photons"`. Default 100,000.
    #[must_use]
    pub fn photons(mut self, photons: usize) -> Self {
        self.photons = photons;
        self
    }

    /// The seed of the jitter. Default 0.
    #[must_use]
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// Whether each ray starts at a random point of its grid cell (stratified sampling, drawn from
    /// the seed and the photon index) rather than at the cell's centre (the paper's grid).
    /// Default `true`: jitter breaks the moire between the grid and regular geometry.
    #[must_use]
    pub fn jitter(mut self, jitter: bool) -> Self {
        self.jitter = jitter;
        self
    }

    /// Whether the exact Fresnel transmittance scales the power at each refraction. Default
    /// `true`; `false` is the paper's behaviour (all power transmitted).
    #[must_use]
    pub fn fresnel(mut self, fresnel: bool) -> Self {
        self.fresnel = fresnel;
        self
    }

    /// The most specular events (refractions, total internal reflections and mirror
    /// reflections) a photon may undergo; a photon needing more is dropped (counted too deep).
    /// Default 16, at most [`TraceOptions::MAX_DEPTH`]: a trace of more is refused with
    /// [`Error::InvalidOption`](crate::Error::InvalidOption) naming `max_depth`.
    #[must_use]
    pub fn max_depth(mut self, max_depth: u32) -> Self {
        self.max_depth = max_depth;
        self
    }

    /// How intersections are found. Default [`Acceleration::Auto`]; all give the same hits (the
    /// same elements at the same `t`, bit for bit), so the same photons.
    #[must_use]
    pub fn acceleration(mut self, acceleration: Acceleration) -> Self {
        self.acceleration = acceleration;
        self
    }

    /// Which normal refracts photons. Default [`Normals::Flat`], the paper's.
    #[must_use]
    pub fn normals(mut self, normals: Normals) -> Self {
        self.normals = normals;
        self
    }

    /// Which point-in-polygon test decides hits. Default [`ElementTest::Watertight`](super::ElementTest::Watertight), which
    /// guarantees that no photon slips through a closed mesh between elements, nor is counted
    /// twice, even where the surface bends; [`ElementTest::Paper`](super::ElementTest::Paper) is the paper's test exactly.
    #[must_use]
    pub fn element_test(mut self, test: ElementTest) -> Self {
        self.element_test = test;
        self
    }

    /// The most [`TraceOptions::spectral_bands`].
    pub const MAX_SPECTRAL_BANDS: u32 = 64;

    /// The largest [`TraceOptions::max_depth`]: each photon (and each ray of a beam) costs at
    /// most this many rays, so a trace of light that never settles (a closed box of perfect
    /// mirrors) ends, its photons too deep, in a bounded time.
    pub const MAX_DEPTH: u32 = 1_000;

    /// How many bands of the visible spectrum a trace splits each light into when the scene
    /// has a dispersive medium ([`Refractive::dispersive`](crate::scene::Refractive::dispersive)):
    /// each band is its own set of grids with its share of the photons and its colour
    /// ([`spectrum::bands`](crate::spectrum::bands)), refracted by the index at its centre, so
    /// a prism or a gem spreads white light into a spectrum. Without a dispersive medium the
    /// light stays whole, whatever this is. With one, [`TraceOptions::photons`] must be at
    /// least this. Default 16.
    ///
    /// ```
    /// use caustics::scene::{surfaces, DirectionalLight, Dispersion, Material, Refractive, Scene};
    /// use caustics::trace::{trace_photons, TraceOptions};
    /// use glam::{Vec2, Vec3};
    /// # fn main() -> caustics::Result<()> {
    /// let mut scene = Scene::new();
    /// let glass = Material::Refractive(Refractive::dispersive(Dispersion::FLINT)?);
    /// scene.add_object(surfaces::rectangle(Vec2::NEG_ONE, Vec2::ONE, 1.0, glass)?);
    /// scene.add_object(surfaces::rectangle(Vec2::NEG_ONE, Vec2::ONE, 0.0, Material::receiver())?);
    /// scene.add_light(DirectionalLight::new(Vec3::new(0.3, 0.0, -1.0), Vec3::ONE)?);
    /// let options = TraceOptions::default().photons(8_000).spectral_bands(8);
    /// let traced = trace_photons(&scene, &options)?;
    /// // Eight grids of about a thousand photons each, each in its band's colour.
    /// assert!(traced.stats.emitted <= 8_000 && traced.stats.emitted > 7_500);
    /// assert!(traced.photons.iter().any(|p| p.power.z > 2.0 * p.power.x)); // violet
    /// assert!(traced.photons.iter().any(|p| p.power.x > 2.0 * p.power.z)); // red
    /// # Ok(()) }
    /// ```
    #[must_use]
    pub fn spectral_bands(mut self, bands: u32) -> Self {
        self.spectral_bands = bands;
        self
    }

    /// The most [`TraceOptions::reflections`].
    pub const MAX_REFLECTIONS: u32 = 8;

    /// How many Fresnel reflections a path follows. At a refractive interface a photon is
    /// transmitted with the Fresnel transmittance `T` and the reflected part, `1 - T`, is
    /// followed as a path of its own (always where it is large, by chance where it is small: see
    /// [`TraceOptions::reflection_roulette`]) while the path it
    /// splits from has followed fewer than this many; water and glass then throw reflected
    /// caustics (a pool's walls, the bright ring a glass casts beside itself). The part past the
    /// limit is counted in [`TraceStats::reflected_power`](super::TraceStats::reflected_power).
    /// Total internal reflection is always followed, and so are conductors. Default 1; 0 is the
    /// paper's transmitted light alone; without [`TraceOptions::fresnel`] nothing is reflected.
    ///
    /// [`trace_beams`](super::trace_beams) follows one reflection per path at most (with this at
    /// least 1): one pass of its cells for each interface at which a path may be reflected.
    /// A photon has at most 16 split-off paths waiting at once, and a beam pass names one of a
    /// path's first 32 partial reflections; past either, the reflected part is not followed.
    ///
    /// ```
    /// use caustics::scene::{surfaces, DirectionalLight, Material, Scene};
    /// use caustics::trace::{trace_photons, TraceOptions};
    /// use glam::{Vec2, Vec3};
    /// # fn main() -> caustics::Result<()> {
    /// let mut scene = Scene::new();
    /// let water = Material::refractive(1.33)?;
    /// scene.add_object(surfaces::rectangle(Vec2::NEG_ONE, Vec2::ONE, 1.0, water)?);
    /// scene.add_object(surfaces::rectangle(Vec2::NEG_ONE, Vec2::ONE, 0.0, Material::receiver())?);
    /// scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::ONE)?);
    /// // Every reflection split (no roulette): each ray's reflection followed, to the sky.
    /// let options = TraceOptions::default().photons(1_000).reflection_roulette(0.0);
    /// let followed = trace_photons(&scene, &options)?.stats;
    /// assert_eq!(followed.branches, followed.emitted);
    /// let dropped = trace_photons(&scene, &options.reflections(0))?.stats;
    /// assert_eq!(dropped.branches, 0);
    /// assert!(dropped.reflected_power.x > 0.0); // counted, not followed
    /// # Ok(()) }
    /// ```
    #[must_use]
    pub fn reflections(mut self, reflections: u32) -> Self {
        self.reflections = reflections;
        self
    }

    /// When a photon follows a small Fresnel reflection by chance instead of always (Russian
    /// roulette; photons only). A part reflected at a transmitting interface that carries at
    /// least `share` of the photon's power (in its strongest band) is always followed, as
    /// [`TraceOptions::reflections`] says. A smaller part, of fraction `r`, is followed with
    /// chance `r / share` and then carries `share` of the photon's power: on average the power
    /// it reflects, so the estimate stays unbiased, while the few percent glass and water reflect
    /// at steep incidence cost a path in about one photon of `share / r` rather than in each. The
    /// choice is drawn from the photon's own seeded numbers, so the same seed gives the same
    /// bits at any thread count. Default 0.5: following glass's 4% costs about 8% more paths,
    /// not twice the trace. 0 follows every reflection (splitting: no noise from the choice,
    /// and a path per reflection); 1 is the classic roulette, whose followed photons carry the
    /// whole power. A receiving conductor's reflection is always followed (it is most of the
    /// power, per band). With the roulette, [`TraceStats`](super::TraceStats)' powers add up to
    /// the emitted power on average rather than exactly. Beams
    /// ([`trace_beams`](super::trace_beams)) carry every reflection exactly and do not read it.
    ///
    /// ```
    /// use caustics::scene::{surfaces, DirectionalLight, Material, Scene};
    /// use caustics::trace::{trace_photons, TraceOptions};
    /// use glam::{Vec2, Vec3};
    /// # fn main() -> caustics::Result<()> {
    /// let mut scene = Scene::new();
    /// let water = Material::refractive(1.33)?;
    /// scene.add_object(surfaces::rectangle(Vec2::NEG_ONE, Vec2::ONE, 1.0, water)?);
    /// scene.add_object(surfaces::rectangle(Vec2::NEG_ONE, Vec2::ONE, 0.0, Material::receiver())?);
    /// scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::ONE)?);
    /// let options = TraceOptions::default().photons(10_000);
    /// // Water reflects 2% straight down: about one photon in 25 follows it.
    /// let chosen = trace_photons(&scene, &options)?.stats;
    /// assert!(chosen.branches > 200 && chosen.branches < 600);
    /// let split = trace_photons(&scene, &options.reflection_roulette(0.0))?.stats;
    /// assert_eq!(split.branches, split.emitted);
    /// # Ok(()) }
    /// ```
    #[must_use]
    pub fn reflection_roulette(mut self, share: f32) -> Self {
        self.reflection_roulette = share;
        self
    }

    /// The photon count asked for.
    #[must_use]
    pub fn photon_count(&self) -> usize {
        self.photons
    }

    /// Checks every setting, the photon count among them.
    pub(crate) fn validate(&self) -> Result<()> {
        if self.photons == 0 {
            return Err(Error::ZeroPhotons);
        }
        if self.photons > Self::MAX_PHOTONS {
            return Err(Error::TooManyPhotons {
                requested: self.photons,
                max: Self::MAX_PHOTONS,
            });
        }
        self.validate_shared()
    }

    /// Checks the settings photons and beams share (all but the photon count).
    pub(crate) fn validate_shared(&self) -> Result<()> {
        if !(1..=Self::MAX_SPECTRAL_BANDS).contains(&self.spectral_bands) {
            return Err(Error::InvalidOption {
                name: "spectral_bands",
                value: f64::from(self.spectral_bands),
                reason: "from 1 to TraceOptions::MAX_SPECTRAL_BANDS (64)",
            });
        }
        if self.reflections > Self::MAX_REFLECTIONS {
            return Err(Error::InvalidOption {
                name: "reflections",
                value: f64::from(self.reflections),
                reason: "at most TraceOptions::MAX_REFLECTIONS (8)",
            });
        }
        if !(0.0..=1.0).contains(&self.reflection_roulette) {
            return Err(Error::InvalidOption {
                name: "reflection_roulette",
                value: f64::from(self.reflection_roulette),
                reason: "a share of the power from 0 to 1",
            });
        }
        if self.max_depth == 0 {
            return Err(Error::InvalidOption {
                name: "max_depth",
                value: 0.0,
                reason: "a photon needs at least one specular event to be stored",
            });
        }
        if self.max_depth > Self::MAX_DEPTH {
            return Err(Error::InvalidOption {
                name: "max_depth",
                value: f64::from(self.max_depth),
                reason: "at most TraceOptions::MAX_DEPTH (1000) specular events",
            });
        }
        Ok(())
    }
}

impl Default for TraceOptions {
    fn default() -> Self {
        Self {
            photons: 100_000,
            seed: 0,
            jitter: true,
            fresnel: true,
            max_depth: 16,
            acceleration: Acceleration::Auto,
            normals: Normals::Flat,
            element_test: ElementTest::Watertight,
            spectral_bands: 16,
            reflections: 1,
            reflection_roulette: 0.5,
        }
    }
}

/// The largest [`BeamOptions::subdivisions`].
pub const MAX_SUBDIVISIONS: u32 = 8;

/// The settings of [`trace_beams`](super::trace_beams) that photons do not have: how many cells
/// the lights' grids have, how often a cell whose rays part ways is split, and where the
/// lights' beams start. Built from [`BeamOptions::default`] by value; the settings a
/// beam trace shares with photons (Fresnel, normals, reflections, depth, bands, acceleration) are
/// the [`TraceOptions`] given beside it.
///
/// ```
/// use caustics::trace::{BeamOptions, BeamStart};
/// let beams = BeamOptions::default().cells(10_000).subdivisions(4).start(BeamStart::Cells);
/// assert_eq!(beams.cell_count(), 10_000);
/// assert_ne!(beams, BeamOptions::default());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BeamOptions {
    pub(super) cells: usize,
    pub(super) subdivisions: u32,
    pub(super) start: BeamStart,
}

impl Default for BeamOptions {
    fn default() -> Self {
        Self {
            cells: 100_000,
            subdivisions: 3,
            start: BeamStart::Elements,
        }
    }
}

impl BeamOptions {
    /// The number of cells of the lights' grids in all, shared between the lights in proportion
    /// to the power they send onto the specular objects, as photons are: a cell is the most a
    /// beam carries before it is cut (a beam from an element is cut to it, a beam from the cells
    /// is one). At most [`TraceOptions::MAX_PHOTONS`]. Default 100,000.
    #[must_use]
    pub fn cells(mut self, cells: usize) -> Self {
        self.cells = cells;
        self
    }

    /// How many times a triangle of a cell whose corner rays part ways is split (each split is
    /// in four) before what is left is traced as one photon. Default 3: a cell is resolved down
    /// to 1/128 of its area where its corners part ways. At most
    /// [`MAX_SUBDIVISIONS`](super::MAX_SUBDIVISIONS).
    #[must_use]
    pub fn subdivisions(mut self, levels: u32) -> Self {
        self.subdivisions = levels;
        self
    }

    /// Where the lights' beams start: from the elements each light meets (the default) or from
    /// the cells of its grid.
    #[must_use]
    pub fn start(mut self, start: BeamStart) -> Self {
        self.start = start;
        self
    }

    /// The cell count asked for.
    #[must_use]
    pub fn cell_count(&self) -> usize {
        self.cells
    }

    pub(crate) fn validate(&self) -> Result<()> {
        if self.cells == 0 {
            return Err(Error::InvalidOption {
                name: "cells",
                value: 0.0,
                reason: "a beam trace needs at least one cell",
            });
        }
        if self.cells > TraceOptions::MAX_PHOTONS {
            return Err(Error::InvalidOption {
                name: "cells",
                value: self.cells as f64,
                reason: "at most TraceOptions::MAX_PHOTONS (2^26) cells",
            });
        }
        if self.subdivisions > MAX_SUBDIVISIONS {
            return Err(Error::InvalidOption {
                name: "subdivisions",
                value: f64::from(self.subdivisions),
                reason: "at most trace::MAX_SUBDIVISIONS (8) splits: 4^8 triangles per cell",
            });
        }
        Ok(())
    }
}
