//! Procedural surfaces: flat rectangles and height fields (water surfaces, terrain).
//!
//! These face +z, the crate's up; [`UpAxis`](super::UpAxis) builds the same surfaces facing +y
//! for a Y-up world ([`UpAxis::rectangle`](super::UpAxis::rectangle) and its siblings).
//!
//! A floor and the rippled water over it, the usual pair:
//!
//! ```
//! use caustics::scene::{surfaces, Material};
//! # fn main() -> caustics::Result<()> {
//! let floor = surfaces::rectangle((-2.0, -1.0), (2.0, 1.0), 0.0, Material::receiver())?;
//! assert_eq!((floor.elements().len(), floor.area()), (1, 8.0));
//! let ripples = |x: f32, y: f32| 0.5 + 0.02 * (3.0 * x + y).cos();
//! let water = surfaces::height_field(32, 16, (-2.0, -1.0), (2.0, 1.0), ripples, Material::refractive(1.33)?)?;
//! assert_eq!(water.elements().len(), 2 * 32 * 16);
//! // Its vertex normals are the ripples' own: tilted, but gently.
//! assert!(water.normals().iter().all(|n| n.z > 0.99));
//! assert!(water.normals().iter().any(|n| n.z < 0.9995));
//! # Ok(()) }
//! ```

use glam::{Vec2, Vec3};

use super::{Material, Object};
use crate::error::{Error, Result};

/// A flat rectangle `[min, max]` in x and y at height `z`, facing +z: one quad element.
///
/// # Errors
/// [`Error::InvalidOption`] unless `min < max` on both axes (so the rectangle faces +z), and
/// [`Error::NonFiniteVertex`] for a non-finite `z`.
pub fn rectangle(
    min: impl Into<Vec2>,
    max: impl Into<Vec2>,
    z: f32,
    material: Material,
) -> Result<Object> {
    let min: Vec2 = min.into();
    let max: Vec2 = max.into();
    check_extents(min, max)?;
    Object::new(
        vec![
            Vec3::new(min.x, min.y, z),
            Vec3::new(max.x, min.y, z),
            Vec3::new(max.x, max.y, z),
            Vec3::new(min.x, max.y, z),
        ],
        [[0u32, 1, 2, 3]],
        material,
    )
}

/// A height field `z = height(x, y)` over `[min, max]`, sampled on `(nx + 1) x (ny + 1)` vertices
/// and split into `2 nx ny` triangles facing +z (each grid quad cut along the same diagonal).
///
/// Vertex normals are the surface's own, `(-dh/dx, -dh/dy, 1)` normalised, from `height` by
/// differences over a sixteenth of a cell: central inside, one-sided of second order at the
/// border, so `height` is never called outside `[min, max]`. Their error is that of those
/// differences, far below the tessellation's (see [`Object::new`] for normals estimated from
/// the triangles, which a vertex keeps where its differences are not finite). Replace them
/// through [`Object::with_normals`].
///
/// ```
/// use caustics::scene::{surfaces, Material};
/// use glam::Vec2;
/// # fn main() -> caustics::Result<()> {
/// let water = surfaces::height_field(16, 16, Vec2::ZERO, Vec2::ONE, |x, y| 1.0 + 0.01 * (6.0 * x).sin() * y, Material::refractive(1.33)?)?;
/// assert_eq!(water.elements().len(), 2 * 16 * 16);
/// # Ok(()) }
/// ```
///
/// # Errors
/// [`Error::InvalidOption`] for `nx` or `ny` zero, a grid over [`MAX_GRID_VERTICES`], or unless
/// `min < max` on both axes (so the surface faces +z); any error of [`Object::new`] (a non-finite
/// height, a cell too small for `f32`).
pub fn height_field(
    nx: u32,
    ny: u32,
    min: impl Into<Vec2>,
    max: impl Into<Vec2>,
    height: impl Fn(f32, f32) -> f32,
    material: Material,
) -> Result<Object> {
    let min: Vec2 = min.into();
    let max: Vec2 = max.into();
    let object = grid(
        nx,
        ny,
        min,
        max,
        |p| Vec3::new(p.x, p.y, height(p.x, p.y)),
        material,
    )?;
    with_height_normals(object, Vec3::truncate, (nx, ny), (min, max), height, |n| n)
}

/// `object`, a grid of `nx x ny` cells over `[min, max]` whose vertices' rest points are `rest`
/// of their positions (exactly: the grid's points are read back from the vertices rather than
/// held in a list of their own), with the normals of the height field `z = height(x, y)` at
/// them (see [`height_field`]), each turned by `turn`; a vertex keeps its own where they are
/// not finite.
pub(crate) fn with_height_normals(
    object: Object,
    rest: impl Fn(Vec3) -> Vec2,
    (nx, ny): (u32, u32),
    (min, max): (Vec2, Vec2),
    height: impl Fn(f32, f32) -> f32,
    turn: impl Fn(Vec3) -> Vec3,
) -> Result<Object> {
    let step = (max - min) / Vec2::new(nx as f32, ny as f32) / 16.0;
    // The derivative along `axis` at `p` (its coordinate on that axis `at`, in `[lo, hi]`): of
    // the parabola through three samples `d` apart, about `p` inside and on the inner side at
    // the border, at the coordinates the samples were taken at (after rounding).
    let slope = |p: Vec2, axis: Vec2, at: f32, lo: f32, hi: f32, d: f32| {
        let ks: [f32; 3] = if at - d < lo {
            [0.0, 1.0, 2.0]
        } else if at + d > hi {
            [0.0, -1.0, -2.0]
        } else {
            [-1.0, 0.0, 1.0]
        };
        let q = ks.map(|k| p + axis * (k * d));
        let t = q.map(|q| f64::from(q.dot(axis)));
        let h = q.map(|q| f64::from(height(q.x, q.y)));
        let x = f64::from(at);
        let mut derivative = 0.0;
        for i in 0..3 {
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            derivative += h[i] * ((x - t[j]) + (x - t[k])) / ((t[i] - t[j]) * (t[i] - t[k]));
        }
        derivative as f32
    };
    let normals: Vec<Vec3> = object
        .positions()
        .iter()
        .zip(object.normals())
        .map(|(&position, &mesh)| {
            let p = rest(position);
            let dx = slope(p, Vec2::X, p.x, min.x, max.x, step.x);
            let dy = slope(p, Vec2::Y, p.y, min.y, max.y, step.y);
            let n = Vec3::new(-dx, -dy, 1.0).normalize();
            if n.is_finite() { turn(n) } else { mesh }
        })
        .collect();
    object.with_normals(normals)
}

/// The most vertices [`grid`] (and so [`height_field`] and
/// [`Water::mesh`](super::water::Water::mesh)) builds: 2^25, so that its triangles stay within
/// [`Object::MAX_ELEMENTS`] and the largest grid within the 8 GiB bound of
/// `docs/RELIABILITY.md`; checked before anything is allocated.
pub const MAX_GRID_VERTICES: u64 = 1 << 25;

/// A displaced grid: the `(nx + 1) x (ny + 1)` rest points of a regular grid over `[min, max]`
/// (row by row, x fastest) mapped by `place` to 3D, each cell split into two triangles along the
/// same diagonal, counter-clockwise as seen from +z for an undisplaced grid. The building block of
/// [`height_field`] and of [`Water::mesh`](super::water::Water::mesh).
///
/// # Errors
/// As [`height_field`].
pub fn grid<P: Into<Vec3>>(
    nx: u32,
    ny: u32,
    min: impl Into<Vec2>,
    max: impl Into<Vec2>,
    mut place: impl FnMut(Vec2) -> P,
    material: Material,
) -> Result<Object> {
    let min: Vec2 = min.into();
    let max: Vec2 = max.into();
    for (name, n) in [("nx", nx), ("ny", ny)] {
        if n == 0 {
            return Err(Error::InvalidOption {
                name,
                value: 0.0,
                reason: "a grid needs at least one cell per side",
            });
        }
    }
    check_extents(min, max)?;
    let vertices = (u64::from(nx) + 1) * (u64::from(ny) + 1);
    if vertices > MAX_GRID_VERTICES {
        return Err(Error::InvalidOption {
            name: "nx * ny",
            value: vertices as f64,
            reason: "a grid has at most MAX_GRID_VERTICES (2^25) vertices",
        });
    }
    let step = (max - min) / Vec2::new(nx as f32, ny as f32);
    let mut positions = Vec::with_capacity(vertices as usize);
    for j in 0..=ny {
        for i in 0..=nx {
            let x = if i == nx {
                max.x
            } else {
                min.x + step.x * i as f32
            };
            let y = if j == ny {
                max.y
            } else {
                min.y + step.y * j as f32
            };
            positions.push(place(Vec2::new(x, y)).into());
        }
    }
    let row = nx + 1;
    // The triangles made as the object takes them (an exact-size iterator, so its buffers are
    // sized once), never held as a list of their own.
    let cells = u64::from(nx) * u64::from(ny);
    let triangles = (0..2 * cells).map(move |t| {
        let cell = t / 2;
        let (i, j) = ((cell % u64::from(nx)) as u32, (cell / u64::from(nx)) as u32);
        let a = j * row + i;
        let (b, c, d) = (a + 1, a + row + 1, a + row);
        if t % 2 == 0 { [a, b, c] } else { [a, c, d] }
    });
    Object::new(positions, triangles, material)
}

/// `min < max` on both axes, both finite: the surface faces +z and has an area.
fn check_extents(min: Vec2, max: Vec2) -> Result<()> {
    for (name, lo, hi) in [
        ("min.x, max.x", min.x, max.x),
        ("min.y, max.y", min.y, max.y),
    ] {
        if !(lo < hi && lo.is_finite() && hi.is_finite()) {
            return Err(Error::InvalidOption {
                name,
                value: f64::from(hi - lo),
                reason: "extents must be finite with min < max (the surface faces +z)",
            });
        }
    }
    Ok(())
}
