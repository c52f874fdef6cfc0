//! Seeded, counter-based random numbers.
//!
//! Every random number is a pure function of `(seed, index, dimension)`, never of a thread's
//! state, so a parallel run gives the same bits whatever the scheduling and thread count
//! (the approach of pbrt-v4's indexed samplers). It depends on nothing else of the crate but the
//! leaf `geometry` module, which holds the mix.

use crate::geometry::GOLDEN_GAMMA;

/// The golden angle, about `pi (3 - sqrt 5)`: successive points of a sunflower spiral turn by
/// it (a sun disc's directions for photons, its copies in the bake of beams).
pub(crate) const GOLDEN_ANGLE: f32 = 2.399_963_3;

/// The SplitMix64 finaliser: a bijective 64-bit mix with full avalanche.
#[inline]
#[must_use]
pub(crate) fn mix64(z: u64) -> u64 {
    crate::geometry::mix64(z)
}

/// A uniform number in `[0, 1)` for sample `index`, coordinate `dimension`, under `seed`.
///
/// The result has 24 random bits, the precision of an `f32` in `[0, 1)`, and is strictly below 1.
#[inline]
#[must_use]
pub(crate) fn uniform(seed: u64, index: u64, dimension: u32) -> f32 {
    uniform_hashed(hash_seed(seed), index, dimension)
}

/// The part of [`uniform`] that depends on the seed alone, computed once for many indices.
#[inline]
pub(crate) fn hash_seed(seed: u64) -> u64 {
    mix64(seed ^ GOLDEN_GAMMA)
}

/// [`uniform`] from the seed's [`hash_seed`]: the same value.
#[inline]
pub(crate) fn uniform_hashed(seed_hash: u64, index: u64, dimension: u32) -> f32 {
    let h = mix64(
        seed_hash
            .wrapping_add(index.wrapping_mul(0xd1b5_4a32_d192_ed03))
            .wrapping_add(u64::from(dimension).wrapping_mul(0x8cb9_2ba7_2f3d_8dd7)),
    );
    // Top 24 bits -> [0, 1) exactly representable in f32.
    (h >> 40) as f32 * (1.0 / 16_777_216.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mix64_is_splitmix64_and_uniform_a_pure_function() {
        assert_eq!(mix64(0x9e37_79b9_7f4a_7c15), 0xe220_a839_7b1d_cdaf); // SplitMix64's first output
        let a = uniform(7, 12, 0);
        assert!((0.0..1.0).contains(&a));
        assert_eq!(a, uniform(7, 12, 0));
        assert_ne!(a, uniform(7, 12, 1));
    }

    #[test]
    fn uniform_is_in_range_and_roughly_uniform() {
        let n = 100_000;
        let mut sum = 0.0f64;
        let mut buckets = [0u32; 10];
        for i in 0..n {
            let u = uniform(3, i, 0);
            assert!((0.0..1.0).contains(&u));
            sum += f64::from(u);
            buckets[(u * 10.0) as usize] += 1;
        }
        let mean = sum / n as f64;
        assert!((mean - 0.5).abs() < 0.01, "mean {mean}");
        for b in buckets {
            assert!((9_000..11_000).contains(&b), "bucket {b}");
        }
    }

    #[test]
    fn seeds_and_dimensions_decorrelate() {
        let same = (0..1000)
            .filter(|&i| uniform(1, i, 0) == uniform(2, i, 0))
            .count();
        assert!(same < 3);
    }
}
