//! Procedural base textures for receivers (the paper's textured sea floor), in linear RGB albedo.
//!
//! Each is a pure function of its arguments (and seed), laid out like every texture of the crate
//! (see [`SurfaceMapping`](super::SurfaceMapping)): to be given to
//! [`Receiver::with_base_texture`](super::Receiver::with_base_texture) and composited with
//! [`CausticTexture::add_to_base`](crate::bake::CausticTexture::add_to_base) or
//! [`CausticTexture::light_base`](crate::bake::CausticTexture::light_base). A user's own image
//! works the same way, through [`crate::color::load_srgb`].
//!
//! ```
//! use caustics::bake::CausticTexture;
//! use caustics::scene::{surfaces, textures, Material, Receiver, Scene};
//! # fn main() -> caustics::Result<()> {
//! let sand = textures::sand(32, 32, 4, 7);
//! let mut scene = Scene::new();
//! let material = Material::Receiver(Receiver::new().with_base_texture(sand));
//! let floor = scene.add_object(surfaces::rectangle((0.0, 0.0), (1.0, 1.0), 0.0, material)?);
//! // A caustic (here one bright texel of one) lights the sand's albedo, with an ambient of 1.
//! let mut caustic = image::Rgb32FImage::new(32, 32);
//! caustic.put_pixel(5, 5, image::Rgb([10.0; 3]));
//! let base = scene.object(floor)?.material().receiver_part().and_then(|r| r.base_texture()).unwrap();
//! let lit = CausticTexture::from_image(caustic, floor).light_base(base, [1.0; 3])?;
//! let (sand_at, lit_at) = (base.get_pixel(5, 5).0[0], lit.get_pixel(5, 5).0[0]);
//! assert_eq!(lit_at, 11.0 * sand_at);
//! assert_eq!(lit.get_pixel(6, 5).0[0], base.get_pixel(6, 5).0[0]); // ambient alone
//! # Ok(()) }
//! ```

use glam::Vec3;
use image::{Rgb, Rgb32FImage};

use crate::sampling::mix64;

/// Smooth value noise in `[0, 1)` on an integer lattice of period `period`, at `(x, y)` in lattice
/// units.
fn value_noise(x: f32, y: f32, period: u32, seed: u64) -> f32 {
    let lattice = |i: i64, j: i64| {
        let (i, j) = (
            i.rem_euclid(i64::from(period)),
            j.rem_euclid(i64::from(period)),
        );
        (mix64(seed ^ mix64((i as u64) << 32 | j as u64)) >> 40) as f32 / 16_777_216.0
    };
    let (fx, fy) = (x.floor(), y.floor());
    let (tx, ty) = (x - fx, y - fy);
    let (sx, sy) = (tx * tx * (3.0 - 2.0 * tx), ty * ty * (3.0 - 2.0 * ty));
    let (i, j) = (fx as i64, fy as i64);
    let a = lattice(i, j) + (lattice(i + 1, j) - lattice(i, j)) * sx;
    let b = lattice(i, j + 1) + (lattice(i + 1, j + 1) - lattice(i, j + 1)) * sx;
    a + (b - a) * sy
}

/// Sand: a warm albedo (about 0.55 to 0.72 in red) with four octaves of seeded value noise, tiling
/// seamlessly. `grain` is the number of coarsest noise cells across the texture (1 to 2^24).
///
/// ```
/// let sand = caustics::scene::textures::sand(64, 64, 8, 1);
/// let p = sand.get_pixel(10, 20).0;
/// assert!(p[0] > p[2] && p[0] < 1.0); // warm, and a valid albedo
/// ```
///
/// Allocates 12 bytes per texel; keep the size within
/// [`BakeOptions::MAX_TEXELS`](crate::bake::BakeOptions::MAX_TEXELS).
#[must_use]
pub fn sand(width: u32, height: u32, grain: u32, seed: u64) -> Rgb32FImage {
    // Three octaves above the coarsest must still fit in a u32 lattice.
    let grain = grain.clamp(1, 1 << 24);
    let base = Vec3::new(0.72, 0.56, 0.32);
    Rgb32FImage::from_fn(width, height, |x, y| {
        let (u, v) = (x as f32 / width as f32, y as f32 / height as f32);
        let mut n = 0.0;
        let mut amp = 0.5;
        let mut cells = grain;
        for octave in 0..4 {
            n += amp * value_noise(u * cells as f32, v * cells as f32, cells, seed + octave);
            amp *= 0.5;
            cells *= 2;
        }
        // n in [0, 0.9375): albedo from 0.75x to 1.0x of the base colour.
        let c = base * (0.75 + 0.27 * n);
        Rgb(c.to_array())
    })
}

/// Pool tiles: `count x count` square tiles of albedo `tile`, separated by grout lines of albedo
/// `grout` covering `grout_width` (a fraction of a tile, e.g. 0.06) on each tile's edges.
///
/// ```
/// use glam::Vec3;
/// let t = caustics::scene::textures::tiles(64, 64, 4, 0.1, Vec3::new(0.3, 0.6, 0.7), Vec3::splat(0.8));
/// assert_eq!(t.get_pixel(0, 0).0, [0.8, 0.8, 0.8]); // grout on the edge
/// assert_eq!(t.get_pixel(8, 8).0, [0.3, 0.6, 0.7]); // tile inside
/// ```
#[must_use]
pub fn tiles(
    width: u32,
    height: u32,
    count: u32,
    grout_width: f32,
    tile: impl Into<Vec3>,
    grout: impl Into<Vec3>,
) -> Rgb32FImage {
    let tile: Vec3 = tile.into();
    let grout: Vec3 = grout.into();
    let count = count.max(1) as f32;
    let g = grout_width.clamp(0.0, 0.5);
    Rgb32FImage::from_fn(width, height, |x, y| {
        let fu = ((x as f32 + 0.5) / width as f32 * count).fract();
        let fv = ((y as f32 + 0.5) / height as f32 * count).fract();
        let edge = fu < g || fu > 1.0 - g || fv < g || fv > 1.0 - g;
        Rgb(if edge { grout } else { tile }.to_array())
    })
}
