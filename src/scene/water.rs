//! Water surfaces from the Fournier-Reeves ocean wave model (SIGGRAPH 1986, "A Simple Model of
//! Ocean Waves"): every surface point moves on a Gerstner (trochoidal) orbit.
//!
//! For a point at rest position `p0 = (x0, y0)` on the still level `z0`, each wave train `i`
//! (unit horizontal direction `D`, wavenumber `k = 2 pi / wavelength`, amplitude `A`, phase `phi`)
//! has phase `theta = k (D · p0) - w t + phi` and moves the point by
//!
//! ```text
//! horizontal:  D * A * c * sin(theta)        c = 1 / tanh(k h)  (1 in deep water)
//! vertical:        - A * cos(theta)
//! ```
//!
//! summed over the trains. The angular frequency follows the dispersion relation
//! `w^2 = g k tanh(k h)` for water of depth `h` (`w^2 = g k` in deep water), and in shallow water the
//! circular orbits of deep water flatten into ellipses, `c` times wider than tall. A single train
//! folds over itself (a cusp) when `k A c` reaches 1; for several trains, a sum of `k A c` below 1
//! guarantees that none folds. [`Water::new`] refuses trains whose total steepness reaches
//! [`Water::MAX_STEEPNESS`]: a conservative bound, which limits how many trains of a given height
//! one sea can have. `docs/PHYSICS.md` gives the derivation.
//!
//! A sea of two trains, its surface meshed again for each frame of an animation:
//!
//! ```
//! use caustics::scene::water::{Water, WaveTrain, GRAVITY};
//! use caustics::scene::{Material, Scene};
//! use std::f32::consts::TAU;
//! # fn main() -> caustics::Result<()> {
//! let trains = vec![WaveTrain::new((1.0, 0.0), 4.0, 0.05, 0.0), WaveTrain::new((0.6, 0.8), 2.5, 0.02, 1.0)];
//! let sea = Water::new(2.0, None, trains)?; // level 2 m, deep water
//! // Deep water: w^2 = g k, so a 4 m wave's period is 2 pi / sqrt(g 2 pi / 4), about 1.6 s.
//! assert!((sea.period(0) - TAU / (GRAVITY * TAU / 4.0).sqrt()).abs() < 1e-5);
//! // A point rides within the amplitudes' sum of the level.
//! assert!((sea.position((1.0, 2.0), 0.5).z - 2.0).abs() <= 0.07 + 1e-6);
//!
//! let mut scene = Scene::new();
//! let clear = Material::refractive(1.33)?;
//! let mesh = |t| sea.mesh(32, 32, (-5.0, -5.0), (5.0, 5.0), t, clear.clone());
//! let water = scene.add_object(mesh(0.0)?);
//! for frame in 1..3 {
//!     // The surface at the frame's time replaces the last one; the rest of the scene stays.
//!     let last = scene.replace_object(water, mesh(frame as f32 / 30.0)?)?;
//!     assert_eq!(last.elements().len(), 2 * 32 * 32);
//! }
//! # Ok(()) }
//! ```

use glam::{Vec2, Vec3};

use super::{Material, Object};
use crate::error::{Error, Result};
use crate::sampling::uniform;

/// Standard gravity, m/s^2.
pub const GRAVITY: f32 = 9.81;

/// One train of Gerstner waves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WaveTrain {
    /// Horizontal direction of travel (normalised by [`Water::new`]).
    pub direction: Vec2,
    /// Crest-to-crest distance, m.
    pub wavelength: f32,
    /// Vertical amplitude of the orbits (half the crest-to-trough height), m.
    pub amplitude: f32,
    /// Phase at the origin at `t = 0`, radians.
    pub phase: f32,
}

impl WaveTrain {
    /// A train travelling along `direction`.
    #[must_use]
    pub fn new(direction: impl Into<Vec2>, wavelength: f32, amplitude: f32, phase: f32) -> Self {
        let direction: Vec2 = direction.into();
        Self {
            direction,
            wavelength,
            amplitude,
            phase,
        }
    }

    /// The wavenumber `k = 2 pi / wavelength`, rad/m.
    #[must_use]
    pub fn wavenumber(&self) -> f32 {
        std::f32::consts::TAU / self.wavelength
    }
}

/// A Fournier-Reeves water surface: wave trains over a still level, in deep or finite-depth
/// water.
///
/// ```
/// use caustics::scene::water::{Water, WaveTrain};
/// use glam::Vec2;
/// # fn main() -> caustics::Result<()> {
/// let water = Water::new(2.0, None, vec![WaveTrain::new(Vec2::X, 1.5, 0.05, 0.0)])?;
/// // Deep water: w^2 = g k, so a 1.5 m wave has a period of sqrt(2 pi 1.5 / 9.81) = 0.98 s.
/// assert!((water.period(0) - 0.980).abs() < 1e-3);
/// let surface = water.mesh(32, 32, Vec2::ZERO, Vec2::splat(3.0), 0.0, caustics::scene::Material::refractive(1.33)?)?;
/// assert_eq!(surface.elements().len(), 2 * 32 * 32);
/// # Ok(()) }
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct Water {
    level: f32,
    depth: Option<f32>,
    trains: Vec<Train>,
    steepness: f32,
}

/// A validated train with its derived constants.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Train {
    spec: WaveTrain,
    dir: Vec2,
    k: f32,
    omega: f32,
    /// Horizontal semi-axis over vertical: `1 / tanh(k h)`.
    flatten: f32,
}

impl Water {
    /// The most trains [`Water::phillips`] draws.
    pub const MAX_TRAINS: usize = 1 << 16;

    /// The bound on the total steepness `sum k A / tanh(k h)`: below it the surface is guaranteed
    /// not to fold over (for one train it is exactly the cusp).
    pub const MAX_STEEPNESS: f32 = 1.0;

    /// Water whose still surface is at height `level`, over a flat bottom `depth` below it (`None`
    /// for deep water), moved by `trains`.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] for a non-finite level, a depth not finite and > 0, a train with a
    /// zero or non-finite direction, a wavelength not finite and > 0, or an amplitude not finite
    /// and >= 0; [`Error::TooSteep`] when the trains' total steepness reaches
    /// [`Water::MAX_STEEPNESS`].
    pub fn new(level: f32, depth: Option<f32>, trains: Vec<WaveTrain>) -> Result<Self> {
        let bad = |name, value: f32, reason| Error::InvalidOption {
            name,
            value: f64::from(value),
            reason,
        };
        if !level.is_finite() {
            return Err(bad("level", level, "must be finite"));
        }
        if let Some(h) = depth
            && !(h.is_finite() && h > 0.0)
        {
            return Err(bad("depth", h, "must be finite and > 0"));
        }
        let mut out = Vec::with_capacity(trains.len());
        let mut steepness = 0.0f64;
        for spec in trains {
            let dir = spec
                .direction
                .try_normalize()
                .filter(|_| spec.direction.is_finite())
                .ok_or(bad(
                    "direction",
                    spec.direction.x,
                    "must be finite and non-zero",
                ))?;
            if !(spec.wavelength.is_finite() && spec.wavelength > 0.0) {
                return Err(bad("wavelength", spec.wavelength, "must be finite and > 0"));
            }
            if !(spec.amplitude.is_finite() && spec.amplitude >= 0.0) {
                return Err(bad("amplitude", spec.amplitude, "must be finite and >= 0"));
            }
            if !spec.phase.is_finite() {
                return Err(bad("phase", spec.phase, "must be finite"));
            }
            let k = spec.wavenumber();
            let (omega, flatten) = match depth {
                None => ((GRAVITY * k).sqrt(), 1.0),
                Some(h) => {
                    let th = f64::from(k * h).tanh();
                    (
                        (f64::from(GRAVITY * k) * th).sqrt() as f32,
                        (1.0 / th) as f32,
                    )
                }
            };
            steepness += f64::from(k) * f64::from(spec.amplitude) * f64::from(flatten);
            out.push(Train {
                spec,
                dir,
                k,
                omega,
                flatten,
            });
        }
        // Compared as the f32 that `steepness()` reports, so the bound holds for what is reported.
        let steepness = steepness as f32;
        if !(steepness < Self::MAX_STEEPNESS) {
            return Err(Error::TooSteep {
                steepness,
                max: Self::MAX_STEEPNESS,
            });
        }
        Ok(Self {
            level,
            depth,
            trains: out,
            steepness,
        })
    }

    /// Irregular water (the paper's future work): `count` trains drawn from `seed` following the
    /// Phillips spectrum (Tessendorf, "Simulating Ocean Water", 2001) for a wind of `wind_speed`
    /// m/s blowing along `wind`, scaled to the significant wave height `hs` (m, four times the
    /// standard deviation of the surface height) in deep water.
    ///
    /// Wavenumbers are drawn log-uniformly between `k_p / 3` and `6 k_p` around the reference
    /// wavenumber `k_p = 1 / L`, `L = V^2 / g` (the spectrum per unit wave-vector area peaks at
    /// `k_p / sqrt(2)`), directions uniformly within 90 degrees of the wind, and each train's
    /// amplitude is `sqrt(2 S(K) / (count pdf(K)))`, with the spectrum's `cos^2` spreading in
    /// `S`, so the sum is a Monte Carlo sample of the spectrum. `docs/PHYSICS.md` gives the details.
    ///
    /// # Errors
    /// [`Error::InvalidOption`] for `count` zero or above [`Water::MAX_TRAINS`], a `wind_speed` not
    /// finite and > 0 (or so extreme that `L` is not a finite positive length), an `hs` not finite
    /// and > 0, or a zero `wind`; [`Error::TooSteep`] when `hs` is too large for the spectrum's waves
    /// and their number.
    pub fn phillips(
        level: f32,
        wind: impl Into<Vec2>,
        wind_speed: f32,
        hs: f32,
        count: usize,
        seed: u64,
    ) -> Result<Self> {
        let wind: Vec2 = wind.into();
        let bad = |name, value: f64, reason| Error::InvalidOption {
            name,
            value,
            reason,
        };
        if count == 0 || count > Self::MAX_TRAINS {
            return Err(bad(
                "count",
                count as f64,
                "from 1 to Water::MAX_TRAINS wave trains",
            ));
        }
        if !(wind_speed.is_finite() && wind_speed > 0.0) {
            return Err(bad(
                "wind_speed",
                f64::from(wind_speed),
                "must be finite and > 0",
            ));
        }
        if !(hs.is_finite() && hs > 0.0) {
            return Err(bad("hs", f64::from(hs), "must be finite and > 0"));
        }
        let w = wind
            .try_normalize()
            .filter(|_| wind.is_finite())
            .ok_or(bad(
                "wind",
                f64::from(wind.x),
                "must be finite and non-zero",
            ))?;
        let l = f64::from(wind_speed).powi(2) / f64::from(GRAVITY);
        // The shortest and longest waves drawn must be representable lengths.
        if !(l * 1e-3 > f64::from(f32::MIN_POSITIVE) && l * 1e3 < f64::from(f32::MAX)) {
            return Err(bad(
                "wind_speed",
                f64::from(wind_speed),
                "too extreme: V^2 / g is not a usable length",
            ));
        }
        let kp = 1.0 / l;
        let (k_lo, k_hi) = (kp / 3.0, 6.0 * kp);
        let log_span = (k_hi / k_lo).ln();
        let mut raw = Vec::with_capacity(count);
        for i in 0..count as u64 {
            let k = k_lo * (uniform(seed, i, 0) as f64 * log_span).exp();
            // Direction: the cos^2 factor of the spectrum, within +-90 degrees of the wind.
            let angle = (uniform(seed, i, 1) as f64 - 0.5) * std::f64::consts::PI;
            let phase = uniform(seed, i, 2) as f64 * std::f64::consts::TAU;
            // Phillips spectrum in wave-vector space: S(k) = exp(-1/(k L)^2) / k^4 cos^2(angle).
            let s = (-1.0 / (k * l).powi(2)).exp() / k.powi(4) * angle.cos().powi(2);
            // pdf of the sample in wave-vector space: (1 / (k log_span)) (1 / pi) / k.
            let pdf = 1.0 / (k * log_span) / std::f64::consts::PI / k;
            let a = (2.0 * s / (count as f64 * pdf)).sqrt();
            let dir = Vec2::from_angle(angle as f32).rotate(w);
            raw.push((dir, k, a, phase));
        }
        // Scale to the significant wave height: Hs = 4 sqrt(sum A^2 / 2).
        let var: f64 = raw.iter().map(|r| r.2 * r.2 / 2.0).sum();
        let scale = if var > 0.0 {
            f64::from(hs) / (4.0 * var.sqrt())
        } else {
            0.0
        };
        let trains = raw
            .into_iter()
            .map(|(dir, k, a, phase)| {
                WaveTrain::new(
                    dir,
                    (std::f64::consts::TAU / k) as f32,
                    (a * scale) as f32,
                    phase as f32,
                )
            })
            .collect();
        Self::new(level, None, trains)
    }

    /// The still level.
    #[must_use]
    pub fn level(&self) -> f32 {
        self.level
    }

    /// The trains, as given.
    pub fn trains(&self) -> impl Iterator<Item = &WaveTrain> {
        self.trains.iter().map(|t| &t.spec)
    }

    /// The total steepness `sum k A / tanh(k h)` (below [`Water::MAX_STEEPNESS`]).
    #[must_use]
    pub fn steepness(&self) -> f32 {
        self.steepness
    }

    /// The angular frequency `w` of train `i`, rad/s.
    ///
    /// # Panics
    /// If `i` is out of range.
    #[must_use]
    pub fn angular_frequency(&self, i: usize) -> f32 {
        self.trains[i].omega
    }

    /// The period `2 pi / w` of train `i`, s.
    ///
    /// # Panics
    /// If `i` is out of range.
    #[must_use]
    pub fn period(&self, i: usize) -> f32 {
        std::f32::consts::TAU / self.trains[i].omega
    }

    /// The position at time `t` of the surface point whose rest position is `p0`.
    #[must_use]
    pub fn position(&self, p0: impl Into<Vec2>, t: f32) -> Vec3 {
        let p0: Vec2 = p0.into();
        let mut p = Vec3::new(p0.x, p0.y, self.level);
        for tr in &self.trains {
            let theta = tr.k * tr.dir.dot(p0) - tr.omega * t + tr.spec.phase;
            let (s, c) = theta.sin_cos();
            let h = tr.spec.amplitude * tr.flatten * s;
            p += Vec3::new(tr.dir.x * h, tr.dir.y * h, -tr.spec.amplitude * c);
        }
        p
    }

    /// The unit upward normal at time `t` of the surface point whose rest position is `p0`, from
    /// the analytic derivatives: `dP/dx0 x dP/dy0`.
    #[must_use]
    pub fn normal(&self, p0: impl Into<Vec2>, t: f32) -> Vec3 {
        let p0: Vec2 = p0.into();
        let mut dx = Vec3::X;
        let mut dy = Vec3::Y;
        for tr in &self.trains {
            let theta = tr.k * tr.dir.dot(p0) - tr.omega * t + tr.spec.phase;
            let (s, c) = theta.sin_cos();
            // d(theta)/dx0 = k D.x, d(theta)/dy0 = k D.y
            let dh = tr.spec.amplitude * tr.flatten * c * tr.k; // horizontal
            let dv = tr.spec.amplitude * s * tr.k; // vertical
            let along = Vec3::new(tr.dir.x * dh, tr.dir.y * dh, dv);
            dx += along * tr.dir.x;
            dy += along * tr.dir.y;
        }
        dx.cross(dy).normalize()
    }

    /// The surface at time `t` as an object: the rest positions of a grid of `nx x ny` cells over
    /// `[min, max]` moved by the waves, each cell split into two triangles facing up, with the
    /// analytic normals as vertex normals. Choose cells shorter than half the shortest wavelength,
    /// or the tessellation cannot follow the waves (triangles may even face down).
    ///
    /// # Errors
    /// As [`surfaces::height_field`](super::surfaces::height_field) for the grid, and
    /// [`Error::NonFiniteVertex`] for a non-finite `t`.
    pub fn mesh(
        &self,
        nx: u32,
        ny: u32,
        min: impl Into<Vec2>,
        max: impl Into<Vec2>,
        t: f32,
        material: Material,
    ) -> Result<Object> {
        let min: Vec2 = min.into();
        let max: Vec2 = max.into();
        let mut rest = Vec::new();
        let obj = super::surfaces::grid(
            nx,
            ny,
            min,
            max,
            |p0| {
                rest.push(p0);
                self.position(p0, t)
            },
            material,
        )?;
        obj.with_normals(rest.iter().map(|&p0| self.normal(p0, t)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dispersion() {
        let w = Water::new(
            0.0,
            Some(2.0),
            vec![WaveTrain::new(Vec2::X, 4.0, 0.01, 0.0)],
        )
        .unwrap();
        let k = std::f32::consts::TAU / 4.0;
        let expect = (GRAVITY * k * (k * 2.0).tanh()).sqrt();
        assert!((w.angular_frequency(0) - expect).abs() < 1e-5);
        // Shallow water: slower than deep water, and orbits wider than tall.
        let deep = Water::new(0.0, None, vec![WaveTrain::new(Vec2::X, 4.0, 0.01, 0.0)]).unwrap();
        assert!(w.angular_frequency(0) < deep.angular_frequency(0));
        assert!(w.steepness() > deep.steepness());
    }
}
