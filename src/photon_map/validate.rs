//! What the map accepts, photons and beams alike: finite positions within the cap, finite
//! non-zero directions, finite non-negative powers, and for a beam corners around a convex
//! polygon. Both [`PhotonMap::build`](super::PhotonMap::build) and
//! [`PhotonMap::with_beams`](super::PhotonMap::with_beams) (so
//! [`PhotonMap::build_beams`](super::PhotonMap::build_beams)) check here.

use glam::Vec3;

use crate::geometry::convex_polygon;
use crate::trace::{Beam, Photon};

/// The largest magnitude of a photon coordinate the map accepts
/// ([`PhotonMap::MAX_COORDINATE`](super::PhotonMap::MAX_COORDINATE)).
pub(crate) const MAX_COORDINATE: f32 = 1e18;

/// [`invalid`] is `None`: written without branches, for the pass over every photon.
#[inline]
pub(crate) fn valid(p: &Photon) -> bool {
    let m = MAX_COORDINATE;
    let (a, d, w) = (p.position.abs(), p.direction, p.power);
    // Comparisons fail for NaN; `<= MAX` rejects the infinities.
    let position = (a.x <= m) & (a.y <= m) & (a.z <= m);
    let direction = d.is_finite() & (d.length_squared() != 0.0);
    let power = (w.x >= 0.0)
        & (w.x <= f32::MAX)
        & (w.y >= 0.0)
        & (w.y <= f32::MAX)
        & (w.z >= 0.0)
        & (w.z <= f32::MAX);
    position & direction & power
}

pub(crate) fn invalid(p: &Photon) -> Option<&'static str> {
    if !p.position.is_finite() {
        Some("position not finite")
    } else if p.position.abs().max_element() > MAX_COORDINATE {
        Some("position beyond PhotonMap::MAX_COORDINATE")
    } else if !p.direction.is_finite() || p.direction.length_squared() == 0.0 {
        Some("direction not finite and non-zero")
    } else if !p.power.is_finite() || p.power.min_element() < 0.0 {
        Some("power not finite and non-negative")
    } else {
        None
    }
}

pub(crate) fn invalid_reason(p: &Photon) -> &'static str {
    invalid(p).unwrap_or("invalid")
}

/// Why the map refuses `beam`, a beam traced or given by hand; `None` if it accepts it.
pub(crate) fn beam_invalid_reason(beam: &Beam) -> Option<&'static str> {
    if !beam.corners.iter().all(|c| c.is_finite()) {
        return Some("a corner is not finite");
    }
    if !(beam.power.is_finite() && beam.power.min_element() >= 0.0) {
        return Some("its power is not finite and non-negative");
    }
    if !(beam.direction.is_finite() && beam.direction != Vec3::ZERO) {
        return Some("its direction is not finite and non-zero");
    }
    if !beam.spread.iter().all(|s| s.is_finite()) {
        return Some("its spread is not finite");
    }
    if !convex_polygon(&beam.corners) {
        return Some("its corners do not go around a convex polygon");
    }
    None
}
