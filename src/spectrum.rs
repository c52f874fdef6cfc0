//! Light by wavelength: the CIE 1931 colour-matching functions and the bands of the visible
//! spectrum a dispersive trace is split into, each with the linear-RGB weight that turns its
//! share of a white light back into colour.
//!
//! Public are the bands ([`bands`], [`Band`]): what a dispersive trace's photons carry. The
//! colour-matching functions behind them are the crate's own.
//!
//! A leaf module. The colour-matching functions are the multi-lobe Gaussian fits of Wyman,
//! Sloan and Shirley (*Simple Analytic Approximations to the CIE XYZ Color Matching Functions*,
//! JCGT 2013), within a few percent of the tabulated 2-degree observer; XYZ goes to linear sRGB
//! (Rec. 709 primaries, D65 white) by the standard matrix.
//!
//! The bands a dispersive trace of [`TraceOptions::spectral_bands`](crate::trace::TraceOptions::spectral_bands)
//! bands uses, and the wavelength each is refracted at:
//!
//! ```
//! use caustics::scene::Dispersion;
//! use caustics::spectrum::bands;
//! let bands = bands(16);
//! // Side by side from violet to red, without gap or overlap.
//! assert_eq!((bands[0].range.0, bands[15].range.1), (380.0, 720.0));
//! assert!(bands.windows(2).all(|b| b[0].range.1 == b[1].range.0));
//! // Glass bends violet more than red: the spread a prism shows.
//! let flint = Dispersion::FLINT;
//! assert!(flint.index(bands[0].wavelength) > flint.index(bands[15].wavelength));
//! ```

use glam::{DVec3, Vec3};

use crate::Rgb;

/// The visible range the bands cover, in nanometres.
pub(crate) const VISIBLE: (f32, f32) = (380.0, 720.0);

/// One band of the visible spectrum: its centre and range (nm), and the linear-RGB weight of
/// its share of an equal-energy white light. Made by [`bands`].
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct Band {
    /// The band's centre, nm: the wavelength its photons refract at.
    pub wavelength: f32,
    /// The band's range, nm.
    pub range: (f32, f32),
    /// The band's colour: what multiplies a white light's power for the band's photons. The
    /// weights of all the bands of a split sum to one per channel.
    pub weight: Rgb,
}

fn lobe(x: f64, mu: f64, below: f64, above: f64) -> f64 {
    let s = if x < mu { below } else { above };
    let t = (x - mu) / s;
    (-0.5 * t * t).exp()
}

/// The CIE 1931 2-degree colour-matching functions `(x̄, ȳ, z̄)` at `wavelength` nm (the
/// multi-lobe fit).
#[must_use]
fn cie_xyz(wavelength: f32) -> Vec3 {
    let l = f64::from(wavelength);
    let x = 1.056 * lobe(l, 599.8, 37.9, 31.0) + 0.362 * lobe(l, 442.0, 16.0, 26.7)
        - 0.065 * lobe(l, 501.1, 20.4, 26.2);
    let y = 0.821 * lobe(l, 568.8, 46.9, 40.5) + 0.286 * lobe(l, 530.9, 16.3, 31.1);
    let z = 1.217 * lobe(l, 437.0, 11.8, 36.0) + 0.681 * lobe(l, 459.0, 26.0, 13.8);
    DVec3::new(x, y, z).as_vec3()
}

/// CIE XYZ to linear sRGB (Rec. 709 primaries, D65 white).
#[must_use]
fn xyz_to_linear_srgb(xyz: Vec3) -> Rgb {
    let m = glam::Mat3::from_cols_array(&[
        3.240_6, -0.968_9, 0.055_7, //
        -1.537_2, 1.875_8, -0.204_0, //
        -0.498_6, 0.041_5, 1.057_0,
    ]);
    m * xyz
}

/// The visible spectrum (380 to 720 nm) cut into `n` bands of equal width, each with its colour:
/// the colour-matching functions integrated over the band (in f64, 1 nm steps), turned to
/// linear sRGB, clipped at zero (a narrow band's colour lies outside the sRGB gamut), then
/// scaled per channel so that the weights of all bands sum to one: a white light split into
/// the bands and traced without dispersion gives back its own power in every channel. One band
/// is white light at 550 nm.
///
/// ```
/// use caustics::spectrum::bands;
/// let b = bands(8);
/// let sum: glam::Vec3 = b.iter().map(|b| b.weight).sum();
/// assert!((sum - glam::Vec3::ONE).abs().max_element() < 1e-6);
/// assert!(b[0].weight.z > b[0].weight.x); // violet
/// assert!(b[7].weight.x > b[7].weight.z); // red
/// ```
#[must_use]
pub fn bands(n: usize) -> Vec<Band> {
    let n = n.max(1);
    let (lo, hi) = VISIBLE;
    let width = (hi - lo) / n as f32;
    if n == 1 {
        return vec![Band {
            wavelength: 550.0,
            range: VISIBLE,
            weight: Vec3::ONE,
        }];
    }
    let mut raw: Vec<DVec3> = (0..n)
        .map(|b| {
            let (a, z) = (lo + b as f32 * width, lo + (b + 1) as f32 * width);
            let steps = ((z - a).ceil() as usize).max(1);
            let h = f64::from(z - a) / steps as f64;
            let xyz: DVec3 = (0..steps)
                .map(|i| cie_xyz(a + (i as f64 + 0.5) as f32 * h as f32).as_dvec3() * h)
                .sum();
            xyz_to_linear_srgb(xyz.as_vec3()).max(Vec3::ZERO).as_dvec3()
        })
        .collect();
    let total: DVec3 = raw.iter().copied().sum();
    for w in &mut raw {
        *w /= total;
    }
    raw.iter()
        .enumerate()
        .map(|(b, w)| {
            let (a, z) = (lo + b as f32 * width, lo + (b + 1) as f32 * width);
            Band {
                wavelength: 0.5 * (a + z),
                range: (a, z),
                weight: w.as_vec3(),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colour_matching_functions_and_white() {
        let green = cie_xyz(555.0);
        assert!((green.y - 1.0).abs() < 0.02); // ȳ peaks at 555 nm
        assert!(cie_xyz(450.0).z > cie_xyz(450.0).x);
        // D65 white (Y = 1) is sRGB white.
        let white = xyz_to_linear_srgb(Vec3::new(0.950_47, 1.0, 1.088_83));
        assert!((white - Vec3::ONE).abs().max_element() < 1e-3);
    }
}
