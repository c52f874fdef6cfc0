//! Lights: what each is (its power, direction, position, cone) and where it sends that power.
//!
//! A directional light sends parallel rays from a plane before the scene
//! (`directional.rs`); point and spot lights send rays from one point over the faces of a cube
//! of directions around it (`point.rs`), a spot's intensity falling off from its axis
//! (`intensity.rs`). The grids of rays a trace sends from each are built by the trace
//! (`trace/emission/`).

mod directional;
mod intensity;
mod point;

pub use directional::DirectionalLight;
pub(crate) use intensity::{Falloff, rectangle_solid_angle, triangle_solid_angle};
pub(crate) use point::{Face, Source};
pub use point::{PointLight, SpotLight};

use glam::{Vec2, Vec3};

use super::aabb::Aabb;
use crate::error::{Error, Result};

/// A light of the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Light {
    /// A distant light: parallel rays of uniform irradiance.
    Directional(DirectionalLight),
    /// Rays in every direction from a point.
    Point(PointLight),
    /// Rays from a point within a cone, falling off smoothly toward its edge.
    Spot(SpotLight),
}

impl From<DirectionalLight> for Light {
    fn from(l: DirectionalLight) -> Self {
        Self::Directional(l)
    }
}

impl From<PointLight> for Light {
    fn from(l: PointLight) -> Self {
        Self::Point(l)
    }
}

impl From<SpotLight> for Light {
    fn from(l: SpotLight) -> Self {
        Self::Spot(l)
    }
}

/// `direction` normalised, scaled first so that a huge but finite direction does not overflow
/// its length.
pub(super) fn unit_direction(direction: Vec3) -> Result<Vec3> {
    (direction / direction.abs().max_element())
        .try_normalize()
        .filter(|_| direction.is_finite())
        .ok_or(Error::InvalidLightDirection {
            value: direction.to_array(),
        })
}

/// Where a box is seen from a light: on a directional light's emission plane, or on each face
/// of a point or spot light's cube of directions.
type Footprint = Vec<Option<(Vec2, Vec2)>>;

impl Light {
    /// `target`'s footprint as this light sees it.
    fn footprint(&self, target: Aabb) -> Footprint {
        match self {
            Self::Directional(l) => {
                let (lo, hi, _) = l.footprint(target);
                vec![Some((lo, hi))]
            }
            Self::Point(l) => l.source().footprints(target),
            Self::Spot(l) => l.source().footprints(target),
        }
    }

    /// The targets this light's rays must cover for the refractive objects' `boxes`: boxes whose
    /// footprints seen from the light overlap are merged into one (their union, until no two
    /// targets overlap), so that no direction is covered twice, and boxes apart stay apart, so
    /// that no ray is spent on the floor between them. Empty boxes are dropped; the order is that
    /// of the first box of each target.
    #[must_use]
    pub(crate) fn emission_targets(&self, boxes: &[Aabb]) -> Vec<Aabb> {
        let overlap = |a: &Footprint, b: &Footprint| {
            a.iter().zip(b).any(|(a, b)| match (a, b) {
                (Some(a), Some(b)) => {
                    a.0.x < b.1.x && b.0.x < a.1.x && a.0.y < b.1.y && b.0.y < a.1.y
                }
                _ => false,
            })
        };
        let mut targets: Vec<(Aabb, Footprint)> = Vec::new();
        for &b in boxes.iter().filter(|b| !b.is_empty()) {
            let mut merged = b;
            let mut print = self.footprint(merged);
            // Absorb every target this one overlaps, until it overlaps none; it takes the place
            // of the first one absorbed, so the order stays that of the first boxes.
            let mut at = None;
            while let Some(k) = targets.iter().position(|t| overlap(&t.1, &print)) {
                let (other, _) = targets.remove(k);
                at = Some(at.map_or(k, |a: usize| a.min(k)));
                merged = merged.union(other);
                print = self.footprint(merged);
            }
            let at = at.unwrap_or(targets.len());
            targets.insert(at, (merged, print));
        }
        targets.into_iter().map(|(b, _)| b).collect()
    }

    /// The power (mean over RGB, in W, computed in f64) this light sends onto `target`'s
    /// bounds (for a spot, from samples of its falloff): what the photons are shared by.
    #[must_use]
    pub(crate) fn power_onto(&self, target: Aabb) -> f64 {
        match self {
            Self::Directional(l) => {
                let (lo, hi, _) = l.footprint(target);
                let a = (hi - lo).max(Vec2::ZERO).as_dvec2();
                a.x * a.y * l.irradiance().as_dvec3().element_sum() / 3.0
            }
            Self::Point(l) => l.source().power_onto(target),
            Self::Spot(l) => l.source().power_onto(target),
        }
    }
}
