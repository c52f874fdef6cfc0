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
                // A term of no strength adds nothing, even at its pole (not `0 x / 0`).
                let n2 = 1.0
                    + b.iter()
                        .zip(&c)
                        .filter(|t| *t.0 != 0.0)
                        .map(|(&b, &c)| f64::from(b) * l2 / (l2 - f64::from(c)))
                        .sum::<f64>();
                n2.max(0.0).sqrt() as f32
            }
        }
    }

    /// Checks that the index is finite and positive over the visible range: a Sellmeier
    /// resonance (the pole of a term at `lambda = sqrt(C_i)`) inside it is refused, and `n²`
    /// is checked positive over the whole range, not at samples only (see
    /// [`Dispersion::sellmeier_positive`]); the index is then sampled every 5 nm for a finite
    /// `f32` value.
    pub(crate) fn validate(&self) -> Result<()> {
        let (lo, hi) = crate::spectrum::VISIBLE;
        if let Self::Sellmeier { b, c } = *self {
            if let Some(&value) = b.iter().chain(&c).find(|v| !v.is_finite()) {
                return Err(Error::InvalidIor { value });
            }
            let range = f64::from(lo) * 1e-3..=f64::from(hi) * 1e-3;
            for (&b, &c) in b.iter().zip(&c) {
                if b != 0.0 && c > 0.0 && range.contains(&f64::from(c).sqrt()) {
                    return Err(Error::InvalidOption {
                        name: "sellmeier_c",
                        value: f64::from(c),
                        reason: "a resonance (the pole of the index at sqrt(C) micrometres) lies \
                                 in the visible range, 380-720 nm, that the bands sample",
                    });
                }
            }
            if !self.sellmeier_positive() {
                return Err(Error::InvalidIor { value: 0.0 });
            }
        }
        for k in 0..=68 {
            let n = self.index(lo + (hi - lo) * k as f32 / 68.0);
            if !(n.is_finite() && n > 0.0) {
                return Err(Error::InvalidIor { value: n });
            }
        }
        Ok(())
    }

    /// For a Sellmeier medium with no pole in the visible range, whether `n²` is positive all
    /// over it, exactly rather than at samples: in `x = lambda²`, `n² = P(x) / Q(x)` with
    /// `Q = prod (x - C_i)` (of constant sign over the range) and `P` the cubic
    /// `Q + sum B_i x prod_(j != i) (x - C_j)`, which keeps one sign over the range if it has
    /// it at the range's ends and at its turning points inside (it is monotone between them):
    /// `n²` is evaluated there.
    fn sellmeier_positive(&self) -> bool {
        let Self::Sellmeier { b, c } = *self else {
            return true;
        };
        let (lo, hi) = crate::spectrum::VISIBLE;
        let (x0, x1) = (
            (f64::from(lo) * 1e-3).powi(2),
            (f64::from(hi) * 1e-3).powi(2),
        );
        let terms: Vec<(f64, f64)> = b
            .iter()
            .zip(&c)
            .filter(|t| *t.0 != 0.0)
            .map(|(&b, &c)| (f64::from(b), f64::from(c)))
            .collect();
        // Polynomials as coefficients, lowest power first.
        let times = |p: &[f64], root: f64| -> Vec<f64> {
            let mut out = vec![0.0; p.len() + 1];
            for (k, &a) in p.iter().enumerate() {
                out[k + 1] += a;
                out[k] -= a * root;
            }
            out
        };
        let mut q = vec![1.0];
        for &(_, c) in &terms {
            q = times(&q, c);
        }
        let mut p = q.clone();
        for (i, &(b, _)) in terms.iter().enumerate() {
            let mut t = vec![0.0, b];
            for (j, &(_, c)) in terms.iter().enumerate() {
                if j != i {
                    t = times(&t, c);
                }
            }
            for (k, a) in t.into_iter().enumerate() {
                p[k] += a;
            }
        }
        // The turning points of `P`: the roots of its derivative, of degree 2 at most.
        let d: Vec<f64> = p
            .iter()
            .enumerate()
            .skip(1)
            .map(|(k, &a)| k as f64 * a)
            .collect();
        let mut points = vec![x0, x1];
        match d.as_slice() {
            [_, b1, a2] if *a2 != 0.0 => {
                let disc = b1 * b1 - 4.0 * a2 * d[0];
                if disc >= 0.0 {
                    let s = disc.sqrt();
                    points.push((-b1 - s) / (2.0 * a2));
                    points.push((-b1 + s) / (2.0 * a2));
                }
            }
            [c0, b1, ..] if *b1 != 0.0 => points.push(-c0 / b1),
            _ => {}
        }
        let n2 = |x: f64| 1.0 + terms.iter().map(|&(b, c)| b * x / (x - c)).sum::<f64>();
        points
            .into_iter()
            .filter(|x| (x0..=x1).contains(x))
            .all(|x| n2(x) > 0.0)
    }
}
