//! Closed solids, their faces wound outwards: the integration tests' scenes and the timed beam
//! traces' (`benches/beam_time.rs`).

use std::collections::HashMap;

use caustics::scene::{Material, Object};
use glam::Vec3;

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
