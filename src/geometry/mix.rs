//! The SplitMix64 mix (Steele, Lea and Flood 2014): a bijective 64-bit mix with full avalanche,
//! for hashing paths and for counter-based random numbers.

/// The golden-ratio increment of SplitMix64's state: `2^64 / phi`, odd.
pub(crate) const GOLDEN_GAMMA: u64 = 0x9e37_79b9_7f4a_7c15;

/// The SplitMix64 finaliser: a bijective 64-bit mix with full avalanche.
#[inline]
#[must_use]
pub(crate) const fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Mixes `value` into the hash `key`: one SplitMix64 step from the state `key ^ value`.
#[inline]
#[must_use]
pub(crate) const fn mix_into(key: u64, value: u64) -> u64 {
    mix64((key ^ value).wrapping_add(GOLDEN_GAMMA))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// The inverse of `x ^= x >> s`.
    fn unshift(x: u64, s: u32) -> u64 {
        let mut y = x;
        let mut k = s;
        while k < 64 {
            y = x ^ (y >> s);
            k += s;
        }
        y
    }

    /// The inverse of an odd `a` modulo `2^64` (Newton's iteration).
    fn inverse(a: u64) -> u64 {
        let mut x = a;
        for _ in 0..6 {
            x = x.wrapping_mul(2u64.wrapping_sub(a.wrapping_mul(x)));
        }
        x
    }

    fn unmix64(z: u64) -> u64 {
        let z = unshift(z, 31);
        let z = unshift(z.wrapping_mul(inverse(0x94d0_49bb_1331_11eb)), 27);
        unshift(z.wrapping_mul(inverse(0xbf58_476d_1ce4_e5b9)), 30)
    }

    /// The first outputs of the reference SplitMix64 generator from state 0: each the
    /// finaliser of the state after one more increment.
    #[test]
    fn reference_outputs() {
        let expected = [
            0xe220_a839_7b1d_cdaf,
            0x6e78_9e6a_a1b9_65f4,
            0x06c4_5d18_8009_454f,
        ];
        let mut state = 0u64;
        for e in expected {
            state = state.wrapping_add(GOLDEN_GAMMA);
            assert_eq!(mix64(state), e);
        }
        assert_eq!(mix_into(0, 0), expected[0]);
    }

    proptest! {
        /// The finaliser is a bijection: it has an inverse.
        #[test]
        fn the_finaliser_inverts(z: u64) {
            prop_assert_eq!(unmix64(mix64(z)), z);
            prop_assert_eq!(mix64(unmix64(z)), z);
        }

        /// A step is the finaliser of the incremented state, and one flipped bit of the value
        /// flips about half the bits of the result.
        #[test]
        fn a_step_is_the_finaliser_and_avalanches(key: u64, value: u64, bit in 0u32..64) {
            prop_assert_eq!(mix_into(key, value), mix64((key ^ value).wrapping_add(GOLDEN_GAMMA)));
            let flipped = (mix_into(key, value) ^ mix_into(key, value ^ (1 << bit))).count_ones();
            prop_assert!((8..=56).contains(&flipped), "{}", flipped);
        }
    }
}
