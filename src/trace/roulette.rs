//! The Russian roulette on the small Fresnel reflections of photons
//! ([`TraceOptions::reflection_roulette`](super::TraceOptions::reflection_roulette)): each
//! photon's own counter-based draws, and the choice that keeps the estimate unbiased.
//!
//! Below `path.rs`, whose partial reflections ask it.

use crate::Rgb;
use crate::sampling::uniform_hashed;

/// The first coordinate of a photon's random numbers its roulette draws from (0 and 1 place
/// its ray in its cell).
const FIRST_DRAW: u32 = 2;

/// One photon's stream of uniform numbers for the roulette on its partial reflections: draw `k`
/// is a pure function of the trace's seed, the photon's index and `k`, and the photon's paths
/// are followed in one order, so the choices are the same at any thread count.
pub(crate) struct Draws {
    seed_hash: u64,
    index: u64,
    drawn: u32,
}

impl Draws {
    /// The draws of photon `index` under the trace's seed hash.
    pub(crate) fn new(seed_hash: u64, index: u64) -> Self {
        Self {
            seed_hash,
            index,
            drawn: 0,
        }
    }

    /// The next uniform number in `[0, 1)`.
    fn next(&mut self) -> f32 {
        let u = uniform_hashed(
            self.seed_hash,
            self.index,
            FIRST_DRAW.wrapping_add(self.drawn),
        );
        self.drawn = self.drawn.wrapping_add(1);
        u
    }
}

/// The steps of a draw: [`Draws::next`] gives multiples of `1 / DRAW_STEPS`.
const DRAW_STEPS: f32 = 16_777_216.0;

/// The Russian roulette on the part `reflected` a transmitting interface reflects, a fraction
/// `reflectance` of the path's power: the part itself where that is at least `share`, else,
/// with chance about `reflectance / share`, the part scaled by one over that chance, and
/// otherwise nothing. The chance is rounded up to the draws' steps, which makes it exactly the
/// probability that a draw falls below it (and at least one step, so the scale stays finite):
/// the expected power is the part's (unbiased), and a path is followed for a small part only
/// about as often as its share asks.
#[inline(always)]
pub(super) fn roulette(
    share: f32,
    reflectance: f32,
    reflected: Rgb,
    draws: &mut Draws,
) -> Option<Rgb> {
    // `share` 0 (always split), or a part at least `share`: followed as it is.
    if !(reflectance < share) {
        return Some(reflected);
    }
    // `reflectance / share` is below 1, so the chance is at most one; scaling by the steps (a
    // power of two) and rounding up are exact.
    let chance = ((reflectance / share) * DRAW_STEPS).ceil() / DRAW_STEPS;
    (draws.next() < chance).then(|| reflected * (1.0 / chance))
}
