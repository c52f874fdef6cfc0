//! Scenes shared by the integration tests.

#![allow(dead_code)]

use std::collections::HashMap;

use caustics::scene::{Material, Object};
use glam::{DVec3, Vec3};

/// A closed box from `lo` to `hi`, its six faces wound outwards.
pub fn cuboid(lo: Vec3, hi: Vec3, material: Material) -> Object {
    let p = |x: bool, y: bool, z: bool| {
        Vec3::new(
            if x { hi.x } else { lo.x },
            if y { hi.y } else { lo.y },
            if z { hi.z } else { lo.z },
        )
    };
    let positions: Vec<Vec3> = (0..8)
        .map(|i| p(i & 1 != 0, i & 2 != 0, i & 4 != 0))
        .collect();
    let faces: Vec<Vec<u32>> = vec![
        vec![0, 2, 3, 1], // z = lo, facing -z
        vec![4, 5, 7, 6], // z = hi, facing +z
        vec![0, 1, 5, 4], // y = lo, facing -y
        vec![2, 6, 7, 3], // y = hi, facing +y
        vec![0, 4, 6, 2], // x = lo, facing -x
        vec![1, 3, 7, 5], // x = hi, facing +x
    ];
    Object::new(positions, faces, material).unwrap()
}

/// An icosphere: an icosahedron subdivided `levels` times, of radius `r` about `centre`, its
/// faces wound outwards.
pub fn icosphere(levels: u32, centre: Vec3, r: f32, material: Material) -> Object {
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut positions: Vec<Vec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| Vec3::new(x, y, z).normalize())
    .collect();
    let mut faces: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut mid = HashMap::new();
        let mut midpoint = |a: u32, b: u32, positions: &mut Vec<Vec3>| {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                positions.push(((positions[a as usize] + positions[b as usize]) * 0.5).normalize());
                positions.len() as u32 - 1
            })
        };
        let mut next = Vec::with_capacity(faces.len() * 4);
        for [a, b, c] in faces {
            let (ab, bc, ca) = (
                midpoint(a, b, &mut positions),
                midpoint(b, c, &mut positions),
                midpoint(c, a, &mut positions),
            );
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    let positions: Vec<_> = positions.into_iter().map(|p| centre + p * r).collect();
    Object::new(positions, faces, material).unwrap()
}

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
