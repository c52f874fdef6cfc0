//! The methods the library is measured against, each giving the bake's estimate at texel centres:
//! the paper's linear nearest-neighbour scan, and plain per-texel queries on one 3D kd-tree.
//!
//! Both use the library's boundary-corrected estimate for a white Lambertian receiver: the `k`
//! nearest photons' power, the farthest counted half (`Estimator::BoundaryCorrected`), times
//! `1 / pi`, over `pi r^2`. Every photon of the pool lands on the floor from above, so no photon needs the
//! bake's front-facing filter here.

use caustics::Rgb;
use caustics::photon_map::Photon;
use caustics::scene::{ExtentsMapping, ObjectId, Scene, SurfaceMapping};
use glam::{Vec2, Vec3};
use kiddo::{ImmutableKdTree, SquaredEuclidean};
use rayon::prelude::*;

/// The world positions of the texel centres of a `size x size` texture over `object`, in texel
/// order (row 0 first), as the bake places them (`u = (i + 0.5) / W`, `v = 1 - (j + 0.5) / H`);
/// `None` where the texture covers no surface.
pub fn texel_centres(
    scene: &Scene,
    object: ObjectId,
    size: u32,
) -> caustics::Result<Vec<Option<Vec3>>> {
    let mapping = ExtentsMapping::new(scene.object(object)?);
    let n = size as f32;
    Ok((0..size * size)
        .into_par_iter()
        .map(|t| {
            let (i, j) = (t % size, t / size);
            let uv = Vec2::new((i as f32 + 0.5) / n, 1.0 - (j as f32 + 0.5) / n);
            mapping.surface_point(uv).map(|p| p.position)
        })
        .collect())
}

/// The estimate from `k` photons sorted nearest first, given their powers and the squared
/// distance to the farthest.
fn estimate(powers: impl Iterator<Item = Rgb>, k: usize, r2: f32) -> Rgb {
    let mut sum = Vec3::ZERO;
    for (i, p) in powers.enumerate() {
        sum += if i + 1 == k { 0.5 * p } else { p };
    }
    sum * (std::f32::consts::FRAC_1_PI / (std::f32::consts::PI * r2))
}

/// The paper's gather: for each point, every photon is scanned, keeping the `k` nearest in a
/// sorted list. In parallel over the points.
pub fn linear_scan(photons: &[Photon], points: &[Vec3], k: usize) -> Vec<Rgb> {
    points
        .par_iter()
        .map_init(
            || Vec::with_capacity(k + 1),
            |best: &mut Vec<(f32, u32)>, &x| {
                best.clear();
                for (i, p) in photons.iter().enumerate() {
                    let d2 = p.position.distance_squared(x);
                    if best.len() == k && d2 >= best[k - 1].0 {
                        continue;
                    }
                    let at = best.partition_point(|b| b.0 <= d2);
                    best.insert(at, (d2, i as u32));
                    best.truncate(k);
                }
                if best.len() < k {
                    return Vec3::ZERO;
                }
                let r2 = best[k - 1].0;
                estimate(best.iter().map(|&(_, i)| photons[i as usize].power), k, r2)
            },
        )
        .collect()
}

/// Per-texel queries on a 3D kd-tree: one kiddo `ImmutableKdTree<f32, 3>` over every photon's
/// position, then a k-nearest query at each point (`None` points give zero). Builds the tree
/// and queries in parallel over the points.
pub fn kd_tree_3d(photons: &[Photon], points: &[Option<Vec3>], k: usize) -> Vec<Rgb> {
    let positions: Vec<[f32; 3]> = photons.iter().map(|p| p.position.to_array()).collect();
    let tree: ImmutableKdTree<f32, 3> =
        ImmutableKdTree::new_from_slice(&positions).expect("finite photon positions build a tree");
    let k_nz = std::num::NonZeroUsize::new(k.min(photons.len()).max(1)).expect("k >= 1");
    points
        .par_iter()
        .map(|x| {
            let Some(x) = x else {
                return Vec3::ZERO;
            };
            let found = tree
                .query(&x.to_array())
                .nearest_n::<SquaredEuclidean<f32>>(k_nz)
                .execute();
            if found.len() < k {
                return Vec3::ZERO;
            }
            let r2 = found[k - 1].distance;
            estimate(found.iter().map(|f| photons[f.item as usize].power), k, r2)
        })
        .collect()
}
