//! Colour helpers: the sRGB transfer function between 8-bit textures and linear RGB.
//!
//! A leaf module. Everything the crate computes is linear RGB (`Rgb`, in the light's units);
//! 8-bit images are sRGB-encoded, as image viewers and GPUs expect.
//!
//! A painted texture is decoded to linear albedo before it lights anything, and a linear value
//! is encoded again only for display:
//!
//! ```
//! use caustics::color::{decode_srgb, linear_to_srgb, srgb_to_linear};
//! // An 8-bit mid grey of a painted texture is about a fifth of white in linear light.
//! let albedo = decode_srgb(&image::RgbImage::from_pixel(1, 1, image::Rgb([128; 3])));
//! let grey = albedo.get_pixel(0, 0).0[0];
//! assert!((grey - 0.216).abs() < 1e-3, "{grey}");
//! assert_eq!(srgb_to_linear(128.0 / 255.0), grey);
//! // Encoding gives the mid grey back; linear values past white clip to white.
//! assert!((linear_to_srgb(grey) * 255.0 - 128.0).abs() < 1e-2);
//! assert_eq!(linear_to_srgb(3.0), linear_to_srgb(1.0));
//! ```

use image::{Rgb32FImage, RgbImage};

/// The sRGB decoding of one channel in `[0, 1]` to linear.
#[inline]
#[must_use]
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.040_45 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The sRGB encoding of one linear channel; the input is clamped to `[0, 1]` first.
#[inline]
#[must_use]
pub fn linear_to_srgb(c: f32) -> f32 {
    let c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Decodes an 8-bit sRGB image (a photo or painted texture) into linear float RGB.
///
/// ```
/// let img = image::RgbImage::from_pixel(2, 2, image::Rgb([255, 0, 188]));
/// let lin = caustics::color::decode_srgb(&img);
/// assert_eq!(lin.get_pixel(0, 0).0[0], 1.0);
/// assert!((lin.get_pixel(1, 1).0[2] - 0.5).abs() < 0.01);
/// ```
#[must_use]
pub fn decode_srgb(img: &RgbImage) -> Rgb32FImage {
    Rgb32FImage::from_fn(img.width(), img.height(), |x, y| {
        let p = img.get_pixel(x, y).0;
        image::Rgb(p.map(|c| srgb_to_linear(f32::from(c) / 255.0)))
    })
}

/// Loads an 8-bit sRGB image file (PNG, the codec this crate compiles in for reading textures;
/// enable more formats of `image` in your own build) and decodes it into linear float RGB, for
/// example as a receiver's base texture. Not for float files (HDR), which are linear already.
///
/// # Errors
/// [`Error::Image`](crate::Error::Image) if the file cannot be read or decoded.
pub fn load_srgb(path: impl AsRef<std::path::Path>) -> crate::Result<Rgb32FImage> {
    let path = path.as_ref();
    let img = image::open(path).map_err(|source| crate::Error::Image {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(decode_srgb(&img.to_rgb8()))
}

/// `img` resampled bilinearly to `width x height` (texel centres aligned, edges clamped), for
/// example to bring a base texture to the size of a caustic texture before a composite.
///
/// ```
/// let img = image::Rgb32FImage::from_fn(2, 1, |x, _| image::Rgb([x as f32; 3]));
/// let wide = caustics::color::resample(&img, 4, 1);
/// assert_eq!(wide.get_pixel(0, 0).0[0], 0.0);
/// assert_eq!(wide.get_pixel(3, 0).0[0], 1.0);
/// assert_eq!(wide.get_pixel(1, 0).0[0], 0.25);
/// ```
#[must_use]
pub fn resample(img: &Rgb32FImage, width: u32, height: u32) -> Rgb32FImage {
    if img.width() == 0 || img.height() == 0 {
        return Rgb32FImage::new(width, height);
    }
    let (sw, sh) = (img.width() as f32, img.height() as f32);
    Rgb32FImage::from_fn(width, height, |x, y| {
        let fx = ((x as f32 + 0.5) * sw / width as f32 - 0.5).clamp(0.0, sw - 1.0);
        let fy = ((y as f32 + 0.5) * sh / height as f32 - 0.5).clamp(0.0, sh - 1.0);
        let (x0, y0) = (fx.floor() as u32, fy.floor() as u32);
        let (x1, y1) = (
            (x0 + 1).min(img.width() - 1),
            (y0 + 1).min(img.height() - 1),
        );
        let (tx, ty) = (fx - x0 as f32, fy - y0 as f32);
        let p = |x, y| img.get_pixel(x, y).0;
        let mut out = [0.0; 3];
        for (c, o) in out.iter_mut().enumerate() {
            let top = p(x0, y0)[c] * (1.0 - tx) + p(x1, y0)[c] * tx;
            let bottom = p(x0, y1)[c] * (1.0 - tx) + p(x1, y1)[c] * tx;
            *o = top * (1.0 - ty) + bottom * ty;
        }
        image::Rgb(out)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn load_a_png() {
        let dir = std::env::temp_dir().join(format!("caustics-color-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("base.png");
        RgbImage::from_pixel(3, 2, image::Rgb([255, 188, 0]))
            .save(&path)
            .unwrap();
        let lin = load_srgb(&path).unwrap();
        assert_eq!(lin.dimensions(), (3, 2));
        let p = lin.get_pixel(2, 1).0;
        assert!((p[0] - 1.0).abs() < 1e-6 && (p[1] - 0.5).abs() < 0.01 && p[2] == 0.0);
        assert!(matches!(
            load_srgb(dir.join("missing.png")),
            Err(crate::Error::Image { .. })
        ));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn round_trip() {
        for i in 0..=255u8 {
            let c = f32::from(i) / 255.0;
            let back = linear_to_srgb(srgb_to_linear(c));
            assert!((back - c).abs() < 1e-5, "{i}");
        }
        assert_eq!(linear_to_srgb(f32::NAN), 0.0);
        assert!((linear_to_srgb(7.0) - 1.0).abs() < 1e-6);
    }
}
