//! The checks of user values shared by the stages: each an `Ok(())` or the [`Error`] naming
//! what was wrong.

use super::{Error, Result};

/// `Ok(())` if every coordinate of `v` is finite, else `err`.
pub(crate) fn check_finite3(v: glam::Vec3, err: impl FnOnce() -> Error) -> Result<()> {
    if v.is_finite() { Ok(()) } else { Err(err()) }
}

/// `Ok(())` if `ok`, else [`Error::InvalidOption`] for the option `name` set to `value`, for
/// `reason`.
pub(crate) fn check_option(
    ok: bool,
    name: &'static str,
    value: f64,
    reason: &'static str,
) -> Result<()> {
    if ok {
        Ok(())
    } else {
        Err(Error::InvalidOption {
            name,
            value,
            reason,
        })
    }
}

/// Validates an RGB colour: finite and non-negative in every channel.
pub(crate) fn check_colour(what: &'static str, c: glam::Vec3) -> Result<()> {
    if c.is_finite() && c.min_element() >= 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidColour {
            what,
            value: c.to_array(),
        })
    }
}

/// Validates an index of refraction: finite and > 0.
pub(crate) fn check_ior(value: f32) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(Error::InvalidIor { value })
    }
}
