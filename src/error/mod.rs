//! The crate's one error type. The checks of user values that the stages share are in
//! `checks.rs`; the name of the object an error is about, said once, in `object.rs`.

use std::path::PathBuf;

mod checks;
mod object;

pub(crate) use checks::{check_colour, check_finite3, check_ior, check_option};

/// Everything that can go wrong in `caustics`, each variant naming the parameter that was wrong.
///
/// Bad input never panics and never yields NaN or infinity in an output: it is reported here.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A vertex position, normal or colour has a NaN or infinite coordinate.
    #[error("{what} {index} is not finite: {value:?}")]
    NonFiniteVertex {
        /// Which vertex attribute: `"position"`, `"normal"` or `"colour"`.
        what: &'static str,
        /// Index of the vertex in the object's vertex list.
        index: usize,
        /// The offending value.
        value: [f32; 3],
    },
    /// A vertex normal has zero (or almost zero) length, so it has no direction.
    #[error("normal {index} has zero length")]
    ZeroNormal {
        /// Index of the vertex.
        index: usize,
    },
    /// An attribute list (normals, colours) does not have one entry per vertex.
    #[error("{what} has {got} entries but the object has {expected} vertices")]
    AttributeCount {
        /// Which attribute list.
        what: &'static str,
        /// Number of entries given (of a longer list whose length it does not announce, one
        /// past the vertex count: it is read no further).
        got: usize,
        /// Number of vertices.
        expected: usize,
    },
    /// An object was given no vertices or no elements.
    #[error("object has no {what}")]
    EmptyObject {
        /// `"vertices"` or `"elements"`.
        what: &'static str,
    },
    /// An object past one of its caps ([`Object::MAX_VERTICES`](crate::scene::Object::MAX_VERTICES),
    /// [`Object::MAX_ELEMENTS`](crate::scene::Object::MAX_ELEMENTS),
    /// [`Object::MAX_CORNERS`](crate::scene::Object::MAX_CORNERS)).
    #[error("an object of {count} {what} or more; at most {max} are allowed")]
    ObjectTooLarge {
        /// `"vertices"`, `"elements"` or `"element corners"`.
        what: &'static str,
        /// How many were given (for elements and corners: how many when the cap was passed).
        count: usize,
        /// The cap.
        max: usize,
    },
    /// An element (polygon) has fewer than three vertices.
    #[error("element {element} has {count} vertices; a polygon needs at least 3")]
    TooFewVertices {
        /// Index of the element in its object.
        element: usize,
        /// Number of vertex indices given.
        count: usize,
    },
    /// An element refers to a vertex that does not exist.
    #[error(
        "element {element} refers to vertex {index}, but the object has {vertex_count} vertices"
    )]
    VertexIndexOutOfRange {
        /// Index of the element in its object.
        element: usize,
        /// The out-of-range vertex index.
        index: u32,
        /// Number of vertices in the object.
        vertex_count: usize,
    },
    /// An element's polygon encloses no area, or too little against its extent for its plane to
    /// be computed (repeated or collinear vertices, or a sliver: twice the area below `1e-10` of
    /// the product of its bounding box's two longest sides, so that a long thin element along
    /// an axis, whose corners `f32` holds exactly, is not one).
    #[error(
        "element {element} has zero or vanishing area: repeated or collinear vertices, or a \
         sliver (twice its area below 1e-10 of the product of its bounding box's two longest \
         sides)"
    )]
    DegeneratePolygon {
        /// Index of the element in its object.
        element: usize,
    },
    /// An element's vertices (four or more) do not lie on one plane.
    #[error(
        "element {element} is not planar: a vertex lies {deviation} from its plane \
         ({relative:.2e} of its size; at most {limit:.0e} is accepted)"
    )]
    NonPlanarPolygon {
        /// Index of the element in its object.
        element: usize,
        /// Largest distance of a vertex from the element's plane, in scene units.
        deviation: f32,
        /// That distance divided by the element's size (the diagonal of its bounding box).
        relative: f32,
        /// The largest accepted relative deviation.
        limit: f32,
    },
    /// An index of refraction is not finite or not positive.
    #[error("index of refraction {value} is invalid: it must be finite and > 0")]
    InvalidIor {
        /// The offending value.
        value: f32,
    },
    /// A colour (transmittance, albedo, irradiance) has a negative or non-finite channel.
    #[error("{what} {value:?} is invalid: each channel must be finite and >= 0")]
    InvalidColour {
        /// Which colour parameter.
        what: &'static str,
        /// The offending value.
        value: [f32; 3],
    },
    /// A light direction is zero or not finite.
    #[error("light direction {value:?} is invalid: it must be finite and non-zero")]
    InvalidLightDirection {
        /// The offending value.
        value: [f32; 3],
    },
    /// A light position is not finite, or lies beyond
    /// [`PointLight::MAX_COORDINATE`](crate::scene::PointLight::MAX_COORDINATE) in a
    /// coordinate.
    #[error(
        "light position {value:?} is invalid: it must be finite, each coordinate at most 1e18 \
         (PointLight::MAX_COORDINATE) in magnitude"
    )]
    InvalidLightPosition {
        /// The offending value.
        value: [f32; 3],
    },
    /// A spot light's cone angles are out of order or range.
    #[error(
        "spot cone angles {inner} and {outer} (radians) are invalid: they need 0 <= inner <= outer, \
         0.01 (SpotLight::MIN_OUTER_ANGLE) <= outer <= pi/2"
    )]
    InvalidConeAngles {
        /// The angle of full intensity.
        inner: f32,
        /// The angle of none.
        outer: f32,
    },
    /// An element index passed to a method is out of range.
    #[error("element {element} does not exist: the object has {count} elements")]
    UnknownElement {
        /// The element index given.
        element: usize,
        /// Number of elements in the object.
        count: usize,
    },
    /// Zero photons were asked for.
    #[error("photon count must be at least 1")]
    ZeroPhotons,
    /// More photons were asked for than the documented cap.
    #[error("{requested} photons asked for; at most {max} are allowed")]
    TooManyPhotons {
        /// The count asked for.
        requested: usize,
        /// The cap: [`crate::trace::TraceOptions::MAX_PHOTONS`] or
        /// [`crate::photon_map::PhotonMap::MAX_PHOTONS`].
        max: usize,
    },
    /// A scene with more elements than
    /// [`TraceOptions::MAX_SCENE_ELEMENTS`](crate::trace::TraceOptions::MAX_SCENE_ELEMENTS) to
    /// trace.
    #[error("the scene has {elements} elements; a trace takes at most {max}")]
    SceneTooLarge {
        /// Its elements, over all its objects.
        elements: usize,
        /// The cap.
        max: usize,
    },
    /// [`trace_beams`](crate::trace::trace_beams) would trace more rays than
    /// [`TraceOptions::MAX_BEAM_RAYS`](crate::trace::TraceOptions::MAX_BEAM_RAYS) or return more
    /// beams and photons than
    /// [`TraceOptions::MAX_BEAM_OUTPUT`](crate::trace::TraceOptions::MAX_BEAM_OUTPUT): it stops
    /// before going further.
    #[error(
        "the beam trace needs more than {max} {what}: lower BeamOptions::cells or \
         BeamOptions::subdivisions"
    )]
    BeamBudget {
        /// `"rays"` or `"beams and photons"`.
        what: &'static str,
        /// The cap.
        max: usize,
    },
    /// A beam trace whose first pass alone, the corner rays of every start known before a ray is
    /// traced ([`beam_cost`](crate::trace::beam_cost)), would pass
    /// [`TraceOptions::MAX_BEAM_RAYS`](crate::trace::TraceOptions::MAX_BEAM_RAYS): refused
    /// before it starts.
    #[error(
        "the beam trace needs {rays} rays in its first pass alone, {light_rays} of them for \
         light {light}, past the budget of {max}: lower BeamOptions::cells, or trace photons \
         instead"
    )]
    BeamCost {
        /// The light whose beams need the most rays.
        light: usize,
        /// The rays its beams need.
        light_rays: usize,
        /// The rays of every light's beams.
        rays: usize,
        /// The budget.
        max: usize,
    },
    /// A photon given to [`PhotonMap::build`](crate::photon_map::PhotonMap::build) is invalid.
    #[error("photon {index} is invalid: {reason}")]
    InvalidPhoton {
        /// Its index in the list given.
        index: usize,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// The scene has no light to trace photons from.
    #[error("the scene has no light")]
    NoLight,
    /// k (the number of neighbours of the density estimate) is zero.
    #[error("the number of neighbours k must be at least 1")]
    ZeroNeighbours,
    /// A texture width or height is zero.
    #[error("texture resolution {width}x{height} is invalid: both sides must be at least 1")]
    ZeroResolution {
        /// Width asked for.
        width: u32,
        /// Height asked for.
        height: u32,
    },
    /// A texture would need more memory than the documented cap.
    #[error("texture {width}x{height} has more than {max_texels} texels (BakeOptions::MAX_TEXELS)")]
    TextureTooLarge {
        /// Width asked for.
        width: u32,
        /// Height asked for.
        height: u32,
        /// [`crate::bake::BakeOptions::MAX_TEXELS`].
        max_texels: u64,
    },
    /// A numeric option is out of its valid range.
    #[error("option `{name}` = {value} is invalid: {reason}")]
    InvalidOption {
        /// Name of the option.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// What the valid range is.
        reason: &'static str,
    },
    /// An object id does not belong to the scene.
    #[error("object {object} is not in the scene ({count} objects)")]
    UnknownObject {
        /// The id given.
        object: usize,
        /// Number of objects in the scene.
        count: usize,
    },
    /// An object that is not a receiver was asked for a caustic texture.
    #[error("object {object} is not a receiver, so it has no caustic texture")]
    NotAReceiver {
        /// The id given.
        object: usize,
    },
    /// A [`Brdf`](crate::brdf::Brdf) returned a negative or non-finite value.
    #[error("the receiver's BRDF returned {value:?}; it must be finite and >= 0 in every channel")]
    InvalidBrdfValue {
        /// The value returned.
        value: [f32; 3],
    },
    /// [`BakeOptions::conserve_energy`](crate::bake::BakeOptions::conserve_energy) found power
    /// landed on the receiver and nothing in the texture to scale to it: no texel gathered
    /// [`BakeOptions::min_photons`](crate::bake::BakeOptions::min_photons) photons within
    /// [`BakeOptions::max_radius`](crate::bake::BakeOptions::max_radius).
    #[error(
        "object {object}: {landed} W landed but no texel gathered enough photons to carry it \
         (conserve_energy): trace more photons, lower min_photons or widen max_radius"
    )]
    NothingToConserve {
        /// The receiver.
        object: usize,
        /// The power that landed on it, W (mean over RGB).
        landed: f64,
    },
    /// An element too large for `f32` arithmetic: its extent or its area is not a finite `f32`.
    #[error("element {element} is too large: its extent {size:e} or its area overflows f32")]
    ElementTooLarge {
        /// The element's index in its object.
        element: usize,
        /// The length of its bounding box's diagonal.
        size: f64,
    },
    /// A receiver's [`SurfaceMapping`](crate::scene::SurfaceMapping) returned a value the bake
    /// cannot use (not finite, not positive where it must be, a normal not of unit length, an
    /// element the receiver does not have).
    #[error("receiver {object}'s texture mapping is invalid: {reason}")]
    InvalidMapping {
        /// The receiver.
        object: usize,
        /// What was wrong.
        reason: &'static str,
    },
    /// Texture coordinates a [`UvMapping`](crate::scene::UvMapping) cannot use.
    #[error("element {element}'s texture coordinates are invalid: {reason}")]
    InvalidUvs {
        /// Index of the element in its object.
        element: usize,
        /// What was wrong.
        reason: &'static str,
    },
    /// Two elements' images in texture space overlap, so a texel would stand for two places of
    /// the surface (a lightmap needs charts that do not overlap).
    #[error(
        "the texture coordinates of elements {} and {} overlap: a lightmap's charts must not",
        elements.0, elements.1
    )]
    OverlappingUvs {
        /// The two elements (one element twice if its own corners fold over).
        elements: (usize, usize),
    },
    /// A density estimate overflowed (photon powers too large for `f32`).
    #[error("a texel's estimate is not finite: the photons' powers are too large")]
    NonFiniteEstimate,
    /// A light's photons would carry a non-finite power (an irradiance too large for the scene's
    /// size), or the power of all the lights up to this one would overflow `f32`.
    #[error("light {light}'s photons would carry a non-finite power: its irradiance is too large")]
    NonFinitePower {
        /// Index of the light in the scene.
        light: usize,
    },
    /// A light's photons would carry too little power for `f32`: on average below
    /// `f32::MIN_POSITIVE` each (an intensity or irradiance too weak for the solid angle or area
    /// its targets take), so they would land with no power, or one rounded to nothing.
    #[error(
        "light {light}'s photons would carry no power in f32 (below f32::MIN_POSITIVE each): its \
         intensity is too weak for how small or far its targets are"
    )]
    VanishingPower {
        /// Index of the light in the scene.
        light: usize,
    },
    /// [`BakeOptions::conserve_energy`](crate::bake::BakeOptions::conserve_energy) found power
    /// landed on the receiver only at the back of its elements (against their normals), which a
    /// one-sided receiver does not show: the texture would stay black however many photons are
    /// traced.
    #[error(
        "object {object}: all of the {landed} W landed on it arrives at the back of the \
         one-sided receiver (against its elements' normals), so no texel shows it: turn its \
         elements to face the light (reverse their winding)"
    )]
    LightOnBack {
        /// The receiver.
        object: usize,
        /// The power that landed on it, W (mean over RGB).
        landed: f64,
    },
    /// Water waves too steep for the surface to be guaranteed not to fold over itself (a cusp).
    #[error(
        "wave trains too steep: total steepness sum k A / tanh(k h) = {steepness}, must stay below \
         {max} (lower the amplitudes or the wave height, or use fewer or longer waves)"
    )]
    TooSteep {
        /// The trains' total steepness.
        steepness: f32,
        /// [`crate::scene::water::Water::MAX_STEEPNESS`].
        max: f32,
    },
    /// An estimator that deposits flux into the texture was asked of a receiver whose
    /// [`SurfaceMapping`](crate::scene::SurfaceMapping) has no inverse
    /// ([`SurfaceMapping::texture_coordinates`](crate::scene::SurfaceMapping::texture_coordinates)).
    #[error(
        "receiver {object}'s texture mapping has no inverse (or no texel areas), which `{estimator}` needs"
    )]
    NoInverseMapping {
        /// The receiver's index.
        object: usize,
        /// The estimator asked for.
        estimator: &'static str,
    },
    /// A beam given to [`PhotonMap::with_beams`](crate::photon_map::PhotonMap::with_beams) is
    /// not one tracing can make.
    #[error("beam {index} is invalid: {reason}")]
    InvalidBeam {
        /// Index of the beam in the list given.
        index: usize,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// The work was cancelled through its [`Progress`](crate::progress::Progress); no partial
    /// result is returned.
    #[error("cancelled")]
    Cancelled,
    /// Two images that must have the same size do not.
    #[error("image sizes differ: {expected:?} expected, {got:?} given")]
    SizeMismatch {
        /// Size required (width, height).
        expected: (u32, u32),
        /// Size given (width, height).
        got: (u32, u32),
    },
    /// Reading, decoding, encoding or writing an image file failed.
    #[error("image file {path}: {source}")]
    Image {
        /// The file that was being read or written.
        path: PathBuf,
        /// What `image` reported.
        #[source]
        source: image::ImageError,
    },
    /// An error about a named object ([`Object::named`](crate::scene::Object::named),
    /// [`Object::with_name`](crate::scene::Object::with_name), the meshes of a scene file): the
    /// error itself, with the name of the object it is about, so that `element 3` of a file's
    /// mesh says which mesh. [`Error::object_name`] and [`Error::without_object`] take it apart.
    ///
    /// Its message holds the inner error's, so the inner error is not also its
    /// [`source`](std::error::Error::source): a printer of an error's chain of sources shows
    /// the inner message once.
    #[error("object \"{object}\": {error}")]
    InObject {
        /// The object's name.
        object: String,
        /// The error about that object (an element's, a vertex's).
        error: Box<Error>,
    },
    /// A scene file could not be read, or is not a file of its format that the loader can use.
    #[error("scene file {path}: {reason}")]
    Load {
        /// The file that was being read.
        path: PathBuf,
        /// What was wrong with it.
        reason: String,
    },
}

/// `Result` with the crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
