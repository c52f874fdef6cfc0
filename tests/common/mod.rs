//! Scenes shared by the integration tests: the closed solids of the workspace's
//! `caustics-examples` (`examples/common/shapes.rs`).
#![allow(unused_imports, dead_code)] // each test uses its own part

pub use caustics_examples::shapes::{cuboid, icosphere};

use glam::DVec3;

/// Snell's law and the Fresnel transmittance in f64, written apart from the crate's own: unit
/// `d` from index `n1` through a plane of unit normal `n` (facing either way) into `n2`. The
/// refracted unit direction, the cosine of incidence and the fraction of power transmitted,
/// or `None` past the critical angle.
pub fn refracted(d: DVec3, n: DVec3, n1: f64, n2: f64) -> Option<(DVec3, f64, f64)> {
    let n = if d.dot(n) > 0.0 { -n } else { n };
    let cos_i = (-d.dot(n)).clamp(0.0, 1.0);
    let eta = n1 / n2;
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    let rp = (n2 * cos_i - n1 * cos_t) / (n2 * cos_i + n1 * cos_t);
    let direction = (eta * d + (eta * cos_i - cos_t) * n).normalize();
    Some((direction, cos_i, 1.0 - 0.5 * (rs * rs + rp * rp)))
}

/// A uniform number in `[0, 1)` for sample `index`, coordinate `dimension`, under `seed`: a pure
/// function (SplitMix64's finaliser over the three), so that a test's random scene is the same
/// on every run.
pub fn uniform(seed: u64, index: u64, dimension: u32) -> f32 {
    let mix = |mut z: u64| {
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    };
    let h = mix(mix(seed ^ 0x9e37_79b9_7f4a_7c15)
        .wrapping_add(index.wrapping_mul(0xd1b5_4a32_d192_ed03))
        .wrapping_add(u64::from(dimension).wrapping_mul(0x8cb9_2ba7_2f3d_8dd7)));
    // The top 24 bits: exact in an f32 and strictly below 1.
    (h >> 40) as f32 * (1.0 / 16_777_216.0)
}

/// The relative RMS difference of `a` from `b`: `sqrt(sum (a - b)^2 / sum b^2)`.
pub fn relative_rms(a: &[f64], b: &[f64]) -> f64 {
    let num: f64 = a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum();
    let den: f64 = b.iter().map(|y| y * y).sum();
    (num / den).sqrt()
}
