//! How a medium's index of refraction varies with wavelength: Cauchy's and Sellmeier's
//! formulas, with presets for water and common glasses.

use crate::error::{Error, Result};

/// A medium's index of refraction as a function of the wavelength `lambda` (in micrometres in
/// the formulas; the API takes nanometres).
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Dispersion {
    /// Cauchy's formula `n = a + b / lambda²`.
    Cauchy {
        /// The index's constant term.
        a: f32,
        /// The coefficient of `1 / lambda²`, µm².
        b: f32,
    },
    /// Sellmeier's formula `n² = 1 + sum_i B_i lambda² / (lambda² - C_i)`.
    Sellmeier {
        /// The strengths `B_i` of the three resonances.
        b: [f32; 3],
        /// Their wavelengths squared `C_i`, µm².
        c: [f32; 3],
    },
}

impl Dispersion {
    /// Water at room temperature (a Cauchy fit through its index at the F, D and C lines:
    /// 1.337, 1.333, 1.331).
    pub const WATER: Self = Self::Cauchy {
        a: 1.323_7,
        b: 0.003_14,
    };
    /// Schott N-BK7, the common crown glass (n_d = 1.5168).
    pub const BK7: Self = Self::Sellmeier {
        b: [1.039_612, 0.231_792_34, 1.010_469_5],
        c: [0.006_000_699, 0.020_017_914, 103.560_65],
    };
    /// Schott F2, a flint glass (n_d = 1.620), dispersing about twice as much as BK7.
    pub const FLINT: Self = Self::Sellmeier {
        b: [1.345_333_6, 0.209_073_18, 0.937_357_2],
        c: [0.009_977_439, 0.047_045_077, 111.886_77],
    };
    /// Diamond (n_d = 2.417).
    pub const DIAMOND: Self = Self::Sellmeier {
        b: [4.335_6, 0.330_6, 0.0],
        c: [0.011_236, 0.030_625, 0.0],
    };

    /// The index at `wavelength` nm.
    ///
    /// ```
    /// use caustics::scene::Dispersion;
    /// let n = Dispersion::BK7.index(587.56);
    /// assert!((n - 1.5168).abs() < 1e-4);
    /// assert!(Dispersion::BK7.index(450.0) > Dispersion::BK7.index(650.0));
    /// ```
    #[must_use]
    pub fn index(&self, wavelength: f32) -> f32 {
        let l = f64::from(wavelength) * 1e-3;
        let l2 = l * l;
        match *self {
            Self::Cauchy { a, b } => (f64::from(a) + f64::from(b) / l2) as f32,
            Self::Sellmeier { b, c } => {
                let n2 = 1.0
                    + b.iter()
                        .zip(&c)
                        .map(|(&b, &c)| f64::from(b) * l2 / (l2 - f64::from(c)))
                        .sum::<f64>();
                n2.max(0.0).sqrt() as f32
            }
        }
    }

    /// Checks that the index is finite and positive over the visible range.
    pub(crate) fn validate(&self) -> Result<()> {
        let (lo, hi) = crate::spectrum::VISIBLE;
        for k in 0..=68 {
            let n = self.index(lo + (hi - lo) * k as f32 / 68.0);
            if !(n.is_finite() && n > 0.0) {
                return Err(Error::InvalidIor { value: n });
            }
        }
        Ok(())
    }
}
