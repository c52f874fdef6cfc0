//! Bounds on the rounding of `f32` arithmetic.

/// `gamma(n)` (Higham; pbrt's `gamma`): `n u / (1 - n u)`, `u` half an `f32` epsilon, the bound
/// on the relative error of a result of `n` rounded operations.
pub(crate) const fn gamma(n: u32) -> f32 {
    let nu = n as f32 * (f32::EPSILON * 0.5);
    nu / (1.0 - nu)
}

/// The relative widening of a slab test's entry and exit parameters, `2 gamma(3)`: each
/// computed parameter (the direction's reciprocal, a difference and a product: three roundings)
/// is within `gamma(3)` of the exact one (Ize 2013, as in pbrt-v4), so widening both ends by
/// twice that never culls a ray that truly touches the box.
pub(crate) const SLAB_WIDENING: f32 = 2.0 * gamma(3);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gamma_is_the_bound() {
        let u = f64::from(f32::EPSILON) / 2.0;
        for n in [1u32, 2, 3, 8, 64] {
            let exact = n as f64 * u / (1.0 - n as f64 * u);
            assert!((f64::from(gamma(n)) / exact - 1.0).abs() < 1e-6, "{n}");
        }
        // The widening as it is written out where the slab test is: the same bits.
        let written = 2.0 * (3.0 * f32::EPSILON * 0.5) / (1.0 - 3.0 * f32::EPSILON * 0.5);
        assert_eq!(SLAB_WIDENING.to_bits(), written.to_bits());
    }
}
