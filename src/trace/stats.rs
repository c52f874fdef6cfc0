//! What became of a trace's photons: [`TraceStats`], their counts and the power of every fate,
//! and `Counts`, a block's share of them.

use super::Photon;
use super::interface::Losses;
use super::path::Fate;
#[cfg(doc)]
use super::{TraceOptions, trace_photons};
use crate::Rgb;

/// What became of the photons of a [`trace_photons`] run, or of the light of a
/// [`trace_beams`](super::trace_beams) run (there `emitted` counts the cells, `stored` the beams
/// and photons, and the other counts the pieces of cells or elements whose rays ended so).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct TraceStats {
    /// Rays emitted by all lights.
    pub emitted: usize,
    /// Photons stored on receivers.
    pub stored: usize,
    /// Total power emitted, W per channel.
    pub emitted_power: Rgb,
    /// Total power stored on receivers, W per channel.
    pub stored_power: Rgb,
    /// Rays that hit a receiver before any specular event (direct light, not a caustic).
    pub direct: usize,
    /// Photons that left the scene.
    pub escaped: usize,
    /// Photons dropped after [`TraceOptions::max_depth`] specular events.
    pub too_deep: usize,
    /// Photons whose power fell to zero (a black transmittance, grazing incidence, a long path
    /// through an absorbing medium).
    pub absorbed: usize,
    /// The power of the rays that hit a receiver directly, W per channel.
    pub direct_power: Rgb,
    /// The power the photons that left the scene carried out of it, W per channel.
    pub escaped_power: Rgb,
    /// The power of the photons dropped after [`TraceOptions::max_depth`] events, W per channel.
    pub too_deep_power: Rgb,
    /// The power absorbed on the way, W per channel: by the objects' transmittance colours, by
    /// Beer-Lambert absorption inside them ([`Refractive::with_absorption`]), and with it the
    /// photons whose power fell to zero.
    ///
    /// [`Refractive::with_absorption`]: crate::scene::Refractive::with_absorption
    pub absorbed_power: Rgb,
    /// The power Fresnel reflected at the refractions (`1 - T` of each) and that is not traced
    /// (past [`TraceOptions::reflections`]), W per channel. A reflection the roulette leaves
    /// ([`TraceOptions::reflection_roulette`]) is not in it: the ones it follows carry its power,
    /// scaled.
    pub reflected_power: Rgb,
    /// The paths split off at Fresnel reflections and followed ([`TraceOptions::reflections`]):
    /// every path, emitted or split off, ends in one fate, so the counts of the fates add up to
    /// `emitted + branches`. A beam trace follows its reflections in passes of their own and
    /// counts no branches.
    pub branches: usize,
    /// The power of the lights' grids that no beam started from, W per channel: beams from the
    /// elements ([`BeamStart::Elements`](super::BeamStart)) start on the specular elements
    /// alone, so the light that passes beside them (straight onto a receiver or out of the
    /// scene) is not traced. Zero for photons and for beams from the cells.
    pub untraced_power: Rgb,
}

impl TraceStats {
    /// The power of every fate, W per channel: the stored, direct, escaped, too deep, absorbed,
    /// reflected and untraced powers, summed in `f64`. It equals [`emitted_power`](Self::emitted_power)
    /// to within the rounding of each photon's power with every reflection split
    /// ([`TraceOptions::reflection_roulette`] 0), and on average with the roulette.
    #[must_use]
    pub fn accounted_power(&self) -> Rgb {
        [
            self.stored_power,
            self.direct_power,
            self.escaped_power,
            self.too_deep_power,
            self.absorbed_power,
            self.reflected_power,
            self.untraced_power,
        ]
        .iter()
        .map(|p| p.as_dvec3())
        .sum::<glam::DVec3>()
        .as_vec3()
    }
}

/// Counts of the photons not stored, and the power of every fate but storage, W per channel
/// (summed in `f64` photon by photon, in emission order within a block).
#[derive(Clone, Debug, Default)]
pub(super) struct Counts {
    pub(super) direct: usize,
    pub(super) escaped: usize,
    pub(super) too_deep: usize,
    pub(super) absorbed: usize,
    pub(super) direct_power: glam::DVec3,
    pub(super) escaped_power: glam::DVec3,
    pub(super) too_deep_power: glam::DVec3,
    pub(super) absorbed_power: glam::DVec3,
    pub(super) reflected_power: glam::DVec3,
    pub(super) branches: usize,
}

impl Counts {
    /// Adds `other`'s counts and powers: in a fixed order of blocks, for the same bits at any
    /// thread count.
    pub(super) fn add(&mut self, other: &Self) {
        self.direct += other.direct;
        self.escaped += other.escaped;
        self.too_deep += other.too_deep;
        self.absorbed += other.absorbed;
        self.direct_power += other.direct_power;
        self.escaped_power += other.escaped_power;
        self.too_deep_power += other.too_deep_power;
        self.absorbed_power += other.absorbed_power;
        self.reflected_power += other.reflected_power;
        self.branches += other.branches;
    }

    /// Counts one path's fate, a stored photon pushed onto `stored`.
    #[inline(always)]
    pub(super) fn record(&mut self, fate: Fate, stored: &mut Vec<Photon>) {
        match fate {
            Fate::Stored(p) => stored.push(p),
            Fate::Direct(p) => {
                self.direct += 1;
                self.direct_power += p.as_dvec3();
            }
            Fate::Escaped(p) => {
                self.escaped += 1;
                self.escaped_power += p.as_dvec3();
            }
            Fate::TooDeep(p) => {
                self.too_deep += 1;
                self.too_deep_power += p.as_dvec3();
            }
            Fate::Absorbed => self.absorbed += 1,
            // Only beam passes have paths that do not exist.
            Fate::NoPath | Fate::Elsewhere => {}
        }
    }

    /// Adds what one path lost on its way.
    #[inline(always)]
    pub(super) fn lost(&mut self, losses: &Losses) {
        self.absorbed_power += losses.absorbed.as_dvec3();
        self.reflected_power += losses.reflected.as_dvec3();
    }

    /// Adds the fates of one piece of a beam trace whose rays ended as `ends` (how each ended,
    /// the power it ended with, what it lost on its way), each ray's share of the piece's power
    /// `weight` (W per channel per unit of the power a ray carried). The piece counts under its
    /// first ray's fate.
    pub(super) fn piece<'a>(
        &mut self,
        ends: impl Iterator<Item = (Ended, Rgb, &'a Losses)>,
        weight: Rgb,
    ) {
        for (n, (ended, left, losses)) in ends.enumerate() {
            let power = |p: Rgb| (p * weight).as_dvec3();
            let (count, sum) = match ended {
                Ended::Direct => (&mut self.direct, &mut self.direct_power),
                Ended::Escaped => (&mut self.escaped, &mut self.escaped_power),
                Ended::TooDeep => (&mut self.too_deep, &mut self.too_deep_power),
                Ended::Absorbed => {
                    self.absorbed += usize::from(n == 0);
                    self.absorbed_power += power(losses.absorbed);
                    self.reflected_power += power(losses.reflected);
                    continue;
                }
                Ended::Stored => {
                    self.absorbed_power += power(losses.absorbed);
                    self.reflected_power += power(losses.reflected);
                    continue;
                }
                // A path of a reflection's pass that does not meet it carries none of its light
                // (what it lost is the pass of code 0's), nor one another element's beams carry.
                Ended::Nothing => continue,
            };
            *count += usize::from(n == 0);
            *sum += power(left);
            self.absorbed_power += power(losses.absorbed);
            self.reflected_power += power(losses.reflected);
        }
    }

    /// The stats these counts make with the trace's totals.
    pub(super) fn stats(
        &self,
        emitted: usize,
        emitted_power: glam::DVec3,
        stored: usize,
        stored_power: glam::DVec3,
    ) -> TraceStats {
        TraceStats {
            emitted,
            stored,
            emitted_power: emitted_power.as_vec3(),
            stored_power: stored_power.as_vec3(),
            direct: self.direct,
            escaped: self.escaped,
            too_deep: self.too_deep,
            absorbed: self.absorbed,
            direct_power: self.direct_power.as_vec3(),
            escaped_power: self.escaped_power.as_vec3(),
            too_deep_power: self.too_deep_power.as_vec3(),
            absorbed_power: self.absorbed_power.as_vec3(),
            reflected_power: self.reflected_power.as_vec3(),
            branches: self.branches,
            untraced_power: Rgb::ZERO,
        }
    }
}

/// How a ray of a beam trace ended, for its piece's accounting ([`Counts::piece`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Ended {
    Stored,
    Direct,
    Escaped,
    TooDeep,
    Absorbed,
    /// No path of the pass (a reflection it does not meet), or another element's light.
    Nothing,
}

impl Ended {
    /// How `fate` ended, and the power it ended with.
    pub(super) fn of(fate: &Fate) -> (Self, Rgb) {
        match fate {
            Fate::Stored(p) => (Self::Stored, p.power),
            Fate::Direct(p) => (Self::Direct, *p),
            Fate::Escaped(p) => (Self::Escaped, *p),
            Fate::TooDeep(p) => (Self::TooDeep, *p),
            Fate::Absorbed => (Self::Absorbed, Rgb::ZERO),
            Fate::NoPath | Fate::Elsewhere => (Self::Nothing, Rgb::ZERO),
        }
    }
}
