//! The energy correction
//! ([`BakeOptions::conserve_energy`](super::BakeOptions::conserve_energy)): a gathered texture
//! scaled per channel so that it integrates over the receiver to the power landed on it.

use glam::Vec3;
use rayon::prelude::*;

use super::Baker;
use super::texture::scale_texels;
use crate::error::{Error, Result};
use crate::photon_map::PhotonMap;

impl Baker {
    /// [`BakeOptions::conserve_energy`](super::BakeOptions::conserve_energy): `out` scaled per
    /// channel so that it integrates (each texel's value times its area) to the landed power
    /// times the constant BRDF and the attenuation. Without a constant BRDF or the mapping's
    /// inverse it does nothing, unless asked for `explicit`ly: then it is an error. Power landed
    /// with no texel holding any is an error too ([`Error::NothingToConserve`], or
    /// [`Error::LightOnBack`] when all of it arrives at the back of the receiver's elements),
    /// unless `quiet` (the default of [`Estimator::Auto`](super::Estimator::Auto)): then the
    /// power is the one landed at the front of the receiver's elements, which alone its texels
    /// show, and a channel holding nothing stays as it is.
    pub(super) fn conserve(
        &self,
        photon_map: &PhotonMap,
        out: &mut [f32],
        explicit: bool,
        quiet: bool,
    ) -> Result<()> {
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
        let landed = if quiet {
            // The power landed at the front of the receiver's elements, all a texel shows.
            let parts: Vec<glam::DVec3> = (0..photons.len() as u32)
                .into_par_iter()
                .chunks(4096)
                .map(|items| {
                    items
                        .into_iter()
                        .filter(|&i| {
                            let n = self.normals.get(photons.element(i) as usize);
                            n.is_none_or(|&n| photons.direction(i).dot(n) < 0.0)
                        })
                        .map(|i| photons.power(i).as_dvec3())
                        .sum::<glam::DVec3>()
                })
                .collect();
            parts.iter().sum()
        } else {
            photons.total_power()
        };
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
        if !quiet && (integral.cmpeq(glam::DVec3::ZERO) & want.cmpgt(glam::DVec3::ZERO)).any() {
            // Power landed, and no texel holds any: a black texture would hide it. If none of
            // it arrives at the front of the element it landed on, more photons cannot help.
            let at_front = (0..photons.len() as u32).any(|i| {
                let n = self.normals.get(photons.element(i) as usize);
                photons.power(i).max_element() > 0.0
                    && n.is_none_or(|&n| photons.direction(i).dot(n) < 0.0)
            });
            if !at_front {
                return Err(Error::LightOnBack {
                    object: self.object.index(),
                    landed: landed.element_sum() / 3.0,
                });
            }
            return Err(Error::NothingToConserve {
                object: self.object.index(),
                landed: landed.element_sum() / 3.0,
            });
        }
        let scale = glam::DVec3::select(
            integral.cmpgt(glam::DVec3::ZERO),
            want / integral,
            glam::DVec3::ONE,
        )
        .as_vec3();
        if !scale.is_finite() {
            return Err(Error::NonFiniteEstimate);
        }
        scale_texels(out, scale)
    }
}
