//! The first ray of a path from a light's emission grid: its origin and direction, and what the
//! path loop knows of it (its ray space, its coordinates on the grid, the grid's wavelength, the
//! element a beam's ray is aimed at). Photons and beams start their rays here.

use glam::Vec3;

use super::emission::EmissionGrid;
use super::intersect::{Ray, RaySpace};
use super::layer::Seed;
use super::path::FirstRay;

/// A parallel grid's ray space and reciprocal direction, shared by all its rays (computed once
/// per grid, the ray space moved to each origin); `None` for rays from a point.
pub(crate) fn parallel_space(grid: &EmissionGrid) -> Option<(RaySpace, Vec3)> {
    grid.parallel_direction().map(|direction| {
        (
            RaySpace::new(&Ray::new(grid.point(0.0, 0.0), direction)),
            direction.recip(),
        )
    })
}

/// The ray of `grid` from grid coordinates `ab`, and what the path loop knows of it as its
/// first ray: its ray space (from `parallel`, the grid's [`parallel_space`], where it has one),
/// its coordinates on the grid, the grid's wavelength, and the element it is aimed at, if any.
pub(crate) fn emitted_ray(
    grid: &EmissionGrid,
    ab: (f32, f32),
    parallel: Option<(RaySpace, Vec3)>,
    seed: Option<Seed>,
) -> (Ray, FirstRay) {
    let (origin, direction) = grid.ray_at(ab.0, ab.1);
    let ray = Ray::new(origin, direction);
    let (space, inv) = match parallel {
        Some((space, inv)) => (space.moved_to(origin), inv),
        None => (RaySpace::new(&ray), direction.recip()),
    };
    let first = FirstRay {
        space,
        inv,
        grid_coordinates: ab,
        wavelength: grid.wavelength(),
        seed,
    };
    (ray, first)
}
