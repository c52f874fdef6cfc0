//! Point and spot lights: rays from one point, over the directions in which the refractive
//! objects lie.
//!
//! The directions around the light are the six faces of a cube (for a spot, the faces its cone
//! reaches, turned to its axis), each face a square of the plane at unit distance. A target's
//! directions on a face are the rectangle bounding its box seen from the light, clipped to the
//! face; the light's grid on that face has cells of equal size on the plane, each carrying the
//! intensity times its exact solid angle (times a spot's falloff at its centre). The faces tile
//! the sphere of directions, so no direction is covered twice, and a plane keeps straight lines
//! straight, so an element seen from the light is a polygon on the face.

use glam::{DVec2, Vec2, Vec3};

use super::intensity::{Falloff, rectangle_solid_angle};
use crate::Rgb;
use crate::error::{Error, Result, check_colour};
use crate::scene::Aabb;

/// A point light: rays in every direction from `position`, with radiant `intensity` (W/sr per
/// RGB channel), so that the irradiance at distance `r` facing the light is `intensity / r^2`.
///
/// Its rays start in air: a light inside one refractive object (a lamp in a glass globe) leaves
/// it refracting as from inside, but inside absorbing or nested media its rays are taken to be
/// in air until they leave the first object they meet.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointLight {
    position: Vec3,
    intensity: Rgb,
}

impl PointLight {
    /// A light at `position` with radiant `intensity` in W/sr per RGB channel.
    ///
    /// ```
    /// use caustics::scene::PointLight;
    /// use glam::Vec3;
    /// let lamp = PointLight::new(Vec3::new(0.0, 0.0, 3.0), Vec3::splat(50.0)).unwrap();
    /// assert_eq!(lamp.position(), Vec3::new(0.0, 0.0, 3.0));
    /// assert!(PointLight::new(Vec3::new(f32::NAN, 0.0, 0.0), Vec3::ONE).is_err());
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidLightPosition`] for a position not finite or beyond
    /// [`PointLight::MAX_COORDINATE`], [`Error::InvalidColour`] for a negative or non-finite
    /// intensity, [`Error::InvalidOption`] (named `"intensity"`) for one whose whole power,
    /// `4 pi` times it, overflows `f32`, or with a channel neither 0 nor a normal `f32` (at
    /// least `f32::MIN_POSITIVE`).
    pub fn new(position: impl Into<Vec3>, intensity: impl Into<Rgb>) -> Result<Self> {
        let position: Vec3 = position.into();
        let intensity: Rgb = intensity.into();
        check_position(position)?;
        check_intensity(intensity)?;
        Ok(Self {
            position,
            intensity,
        })
    }

    /// The largest magnitude of a coordinate of a point or spot light's position: 1e18 scene
    /// units, [`PhotonMap::MAX_COORDINATE`](crate::photon_map::PhotonMap::MAX_COORDINATE), the
    /// bound of the photons it makes.
    pub const MAX_COORDINATE: f32 = 1e18;

    /// Where the light is.
    #[must_use]
    pub fn position(&self) -> Vec3 {
        self.position
    }

    /// The radiant intensity, W/sr per RGB channel.
    #[must_use]
    pub fn intensity(&self) -> Rgb {
        self.intensity
    }

    fn faces(&self) -> Vec<Face> {
        cube_faces([Vec3::X, Vec3::Y, Vec3::Z])
    }

    pub(crate) fn source(&self) -> Source {
        Source {
            centre: self.position,
            intensity: self.intensity,
            falloff: Falloff::None,
            faces: self.faces(),
        }
    }
}

/// A spot light: a point light whose intensity falls off away from its axis, full within
/// `inner_angle`, a smooth step (in the cosine of the angle) down to none at `outer_angle`, as
/// in pbrt-v4 and the glTF `KHR_lights_punctual` spot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpotLight {
    position: Vec3,
    direction: Vec3,
    intensity: Rgb,
    inner_angle: f32,
    outer_angle: f32,
}

impl SpotLight {
    /// A spot at `position` pointing along `direction` (any non-zero length; it is
    /// normalised), with radiant `intensity` (W/sr per RGB channel) along its axis, full out to
    /// `inner_angle` and none past `outer_angle` (radians from the axis, `0 <= inner <= outer`,
    /// [`SpotLight::MIN_OUTER_ANGLE`] `<= outer <= pi / 2`; equal angles give a hard edge).
    ///
    /// ```
    /// use caustics::scene::SpotLight;
    /// use glam::Vec3;
    /// let spot = SpotLight::new(Vec3::Z * 3.0, Vec3::NEG_Z, Vec3::splat(50.0), 0.3, 0.4).unwrap();
    /// assert_eq!(spot.direction(), Vec3::NEG_Z);
    /// assert!(SpotLight::new(Vec3::Z, Vec3::NEG_Z, Vec3::ONE, 0.5, 0.4).is_err());
    /// ```
    ///
    /// # Errors
    /// [`Error::InvalidLightPosition`], [`Error::InvalidLightDirection`] for a zero or
    /// non-finite direction, [`Error::InvalidColour`] and [`Error::InvalidOption`] for the
    /// intensity (as [`PointLight::new`]), [`Error::InvalidConeAngles`] for angles out of order
    /// or range.
    pub fn new(
        position: impl Into<Vec3>,
        direction: impl Into<Vec3>,
        intensity: impl Into<Rgb>,
        inner_angle: f32,
        outer_angle: f32,
    ) -> Result<Self> {
        let position: Vec3 = position.into();
        let direction: Vec3 = direction.into();
        let intensity: Rgb = intensity.into();
        check_position(position)?;
        let direction = super::unit_direction(direction)?;
        check_intensity(intensity)?;
        if !(0.0 <= inner_angle
            && inner_angle <= outer_angle
            && (Self::MIN_OUTER_ANGLE..=std::f32::consts::FRAC_PI_2).contains(&outer_angle))
        {
            return Err(Error::InvalidConeAngles {
                inner: inner_angle,
                outer: outer_angle,
            });
        }
        Ok(Self {
            position,
            direction,
            intensity,
            inner_angle,
            outer_angle,
        })
    }

    /// The narrowest cone accepted, radians (about 0.57 degrees): the cone's edge is found
    /// from the `f32` cosine of a ray's angle from the axis, whose rounding near 1 blurs it by
    /// about a thousandth of the cone's radius at this angle, and ever more below it (a cone of
    /// `1e-4` radians is resolved to a few steps; one of `1e-30` has no direction inside it
    /// at all).
    pub const MIN_OUTER_ANGLE: f32 = 0.01;

    /// Where the light is.
    #[must_use]
    pub fn position(&self) -> Vec3 {
        self.position
    }

    /// The unit direction of its axis.
    #[must_use]
    pub fn direction(&self) -> Vec3 {
        self.direction
    }

    /// The radiant intensity along the axis, W/sr per RGB channel.
    #[must_use]
    pub fn intensity(&self) -> Rgb {
        self.intensity
    }

    /// The light with `direction` as its unit direction where that is already of unit length
    /// to `f32` rounding (a light read back as it was written), not normalised a second time:
    /// so a light written and read back keeps its bits. `direction` was validated by the
    /// constructor.
    #[cfg(feature = "serde")]
    pub(crate) fn keeping_unit_direction(mut self, direction: Vec3) -> Self {
        if (direction.length_squared() - 1.0).abs() <= 4.0 * f32::EPSILON {
            self.direction = direction;
        }
        self
    }

    /// The angles (radians from the axis) of full intensity and of none.
    #[must_use]
    pub fn angles(&self) -> (f32, f32) {
        (self.inner_angle, self.outer_angle)
    }

    /// The fraction of the axis' intensity sent along unit direction `d`.
    #[must_use]
    pub fn falloff(&self, d: impl Into<Vec3>) -> f32 {
        let d: Vec3 = d.into();
        self.cone().at(d)
    }

    fn cone(&self) -> Falloff {
        // The inner cosine is computed from the outer one where the angles are equal, so a hard
        // edge stays hard after rounding.
        let cos_outer = self.outer_angle.cos();
        let cos_inner = if self.inner_angle == self.outer_angle {
            cos_outer
        } else {
            self.inner_angle.cos()
        };
        Falloff::Cone {
            axis: self.direction,
            cos_inner,
            cos_outer,
        }
    }

    pub(crate) fn source(&self) -> Source {
        let w = self.direction;
        let e1 = w.any_orthonormal_vector();
        let e2 = w.cross(e1);
        // The cotangent from the sine and cosine: `tan` of the largest angle, pi / 2 rounded
        // to f32 (just past it), would come out hugely negative.
        let (sin, cos) = self.outer_angle.sin_cos();
        let cot = (cos / sin).max(0.0);
        let mut faces = Vec::with_capacity(5);
        // The face along the axis, clipped to the cone's square.
        let half = if cot <= 1.0 { 1.0 } else { 1.0 / cot };
        faces.push(Face {
            axis: w,
            e1,
            e2,
            lo: Vec2::splat(-half),
            hi: Vec2::splat(half),
        });
        // The side faces the cone reaches: on the face along `s`, the cone lies where the
        // coordinate along the axis is at least cot(outer angle).
        if cot < 1.0 {
            for (s, other) in [(e1, e2), (-e1, e2), (e2, e1), (-e2, e1)] {
                faces.push(Face {
                    axis: s,
                    e1: other,
                    e2: w,
                    lo: Vec2::new(-1.0, cot),
                    hi: Vec2::ONE,
                });
            }
        }
        Source {
            centre: self.position,
            intensity: self.intensity,
            falloff: self.cone(),
            faces,
        }
    }
}

/// The six faces of the cube of directions with axes `±axes[k]`, each with the other two axes
/// as its plane's coordinates.
fn cube_faces(axes: [Vec3; 3]) -> Vec<Face> {
    let mut faces = Vec::with_capacity(6);
    for k in 0..3 {
        for sign in [1.0, -1.0] {
            faces.push(Face {
                axis: axes[k] * sign,
                e1: axes[(k + 1) % 3],
                e2: axes[(k + 2) % 3],
                lo: Vec2::NEG_ONE,
                hi: Vec2::ONE,
            });
        }
    }
    faces
}

fn check_position(position: Vec3) -> Result<()> {
    if position.is_finite() && position.abs().max_element() <= PointLight::MAX_COORDINATE {
        Ok(())
    } else {
        Err(Error::InvalidLightPosition {
            value: position.to_array(),
        })
    }
}

/// Validates a point or spot light's intensity: finite and non-negative, each channel 0 or a
/// normal `f32` (a subnormal intensity's photons would carry no power), and `4 pi` times it, the
/// power of a point light of it (and more than a spot's), a finite `f32`.
fn check_intensity(intensity: Rgb) -> Result<()> {
    check_colour("intensity", intensity)?;
    let channels = intensity.to_array();
    let subnormal = channels.iter().find(|&&c| c > 0.0 && c < f32::MIN_POSITIVE);
    let whole = 4.0 * std::f64::consts::PI * f64::from(intensity.max_element());
    if subnormal.is_some() || whole > f64::from(f32::MAX) {
        return Err(Error::InvalidOption {
            name: "intensity",
            value: f64::from(*subnormal.unwrap_or(&intensity.max_element())),
            reason: "each channel must be 0 or at least f32::MIN_POSITIVE, and 4 pi times it \
                     (a point light's whole power) a finite f32",
        });
    }
    Ok(())
}

/// One face of the cube of directions around a light: the square `[lo, hi]` of the plane at
/// unit distance along `axis`, whose point `(x, y)` is `axis + e1 x + e2 y`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Face {
    pub(crate) axis: Vec3,
    pub(crate) e1: Vec3,
    pub(crate) e2: Vec3,
    lo: Vec2,
    hi: Vec2,
}

/// A light that sends rays from one point: where, how strong, how it falls off, over which
/// faces.
pub(crate) struct Source {
    pub(crate) centre: Vec3,
    pub(crate) intensity: Rgb,
    pub(crate) falloff: Falloff,
    pub(crate) faces: Vec<Face>,
}

/// Samples per side of a rectangle when estimating its power (for sharing photons).
const SHARE_SAMPLES: usize = 16;

impl Source {
    /// `target`'s directions on each face the light has: the rectangle bounding the box seen
    /// from the light, clipped to the face (`None` where the box is not seen on it).
    pub(super) fn footprints(&self, target: Aabb) -> Vec<Option<(Vec2, Vec2)>> {
        self.faces
            .iter()
            .map(|f| self.footprint(f, target))
            .collect()
    }

    /// `target`'s directions on face `f`: see [`Source::footprints`].
    pub(crate) fn footprint(&self, f: &Face, target: Aabb) -> Option<(Vec2, Vec2)> {
        if target.is_empty() {
            return None;
        }
        let corners = target.corners().map(|c| c - self.centre);
        let scale = corners
            .iter()
            .map(|c| c.abs().max_element())
            .fold(0.0f32, f32::max);
        // Points nearer the light's plane than this project past every face's square.
        let near = 1e-6 * scale.max(f32::MIN_POSITIVE);
        let s = corners.map(|c| c.dot(f.axis));
        let mut lo = Vec2::INFINITY;
        let mut hi = Vec2::NEG_INFINITY;
        let mut add = |q: Vec3, s: f32| {
            let p = Vec2::new(q.dot(f.e1), q.dot(f.e2)) / s;
            lo = lo.min(p);
            hi = hi.max(p);
        };
        for (c, &sc) in corners.iter().zip(&s) {
            if sc >= near {
                add(*c, sc);
            }
        }
        // The box's edges where they cross into the half-space in front of the face.
        for a in 0..8usize {
            for bit in [1usize, 2, 4] {
                let b = a | bit;
                if b == a {
                    continue;
                }
                let (sa, sb) = (s[a], s[b]);
                if (sa < near) != (sb < near) {
                    let t = (near - sa) / (sb - sa);
                    add(corners[a] + (corners[b] - corners[a]) * t, near);
                }
            }
        }
        let lo = lo.max(f.lo);
        let hi = hi.min(f.hi);
        (lo.x < hi.x && lo.y < hi.y).then_some((lo, hi))
    }

    /// The power (mean over RGB, W) the light sends through the rectangle `[lo, hi]` of face
    /// `f`, from a grid of samples of the falloff (exact without one); a rectangle the cone
    /// reaches gets a positive share even if no sample lands inside it.
    pub(crate) fn power_through(&self, f: &Face, (lo, hi): (Vec2, Vec2)) -> f64 {
        // Summed in f64: the f32 sum of three channels near `f32::MAX` overflows.
        let i = self.intensity.as_dvec3().element_sum() / 3.0;
        let (lo, hi) = (lo.as_dvec2(), hi.as_dvec2());
        let omega = rectangle_solid_angle(lo.x, hi.x, lo.y, hi.y);
        if matches!(self.falloff, Falloff::None) {
            return i * omega;
        }
        let n = SHARE_SAMPLES;
        let step = (hi - lo) / n as f64;
        let mut sum = 0.0;
        let mut reached = false;
        for j in 0..=n {
            for k in 0..=n {
                let p = lo + step * DVec2::new(k as f64, j as f64);
                let d = (f.axis + f.e1 * p.x as f32 + f.e2 * p.y as f32).normalize();
                let fall = f64::from(self.falloff.at(d));
                reached |= fall > 0.0;
                if j < n && k < n {
                    let c = p + step * 0.5;
                    let d = (f.axis + f.e1 * c.x as f32 + f.e2 * c.y as f32).normalize();
                    sum += f64::from(self.falloff.at(d))
                        * rectangle_solid_angle(p.x, p.x + step.x, p.y, p.y + step.y);
                }
            }
        }
        if sum > 0.0 {
            i * sum
        } else if reached {
            i * omega / (n * n) as f64
        } else {
            0.0
        }
    }

    /// The power (mean over RGB, W) the light sends onto `target`'s bounds.
    pub(super) fn power_onto(&self, target: Aabb) -> f64 {
        self.faces
            .iter()
            .filter_map(|f| self.footprint(f, target).map(|r| self.power_through(f, r)))
            .sum()
    }
}
