//! Scenes shared by the integration tests.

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
