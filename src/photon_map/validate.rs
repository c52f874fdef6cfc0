//! Which photons the map accepts: finite positions within the cap, unit directions, finite
//! non-negative powers.

#[allow(clippy::wildcard_imports)]
use super::*;

/// [`invalid`] is `None`: written without branches, for the pass over every photon.
#[inline]
pub(crate) fn valid(p: &Photon) -> bool {
    let m = PhotonMap::MAX_COORDINATE;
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
    } else if p.position.abs().max_element() > PhotonMap::MAX_COORDINATE {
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
