//! `CausticTexture`: a baked texture in linear float RGB, its 8-bit and file outputs.

use std::path::Path;

use glam::Vec3;
use image::{ImageFormat, Rgb, Rgb32FImage, RgbImage};
use rayon::prelude::*;

use crate::color::linear_to_srgb;
use crate::error::{Error, Result};
use crate::scene::ObjectId;

/// How linear values become displayable 8-bit sRGB.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum ToneMap {
    /// `value * exposure`, clamped to `[0, 1]`.
    Linear {
        /// Scale applied before clamping.
        exposure: f32,
    },
    /// Reinhard's operator on each channel, `x / (1 + x)` with `x = value * exposure`: never
    /// clips, compresses the bright caustic lines.
    Reinhard {
        /// Scale applied before the operator.
        exposure: f32,
    },
}

impl ToneMap {
    #[inline]
    fn apply(self, v: f32) -> f32 {
        match self {
            Self::Linear { exposure } => v * exposure,
            Self::Reinhard { exposure } => {
                let x = (v * exposure).max(0.0);
                x / (1.0 + x)
            }
        }
    }
}

/// Any linear float image (a texture, a composite from
/// [`CausticTexture::light_base`], a rendering) tone-mapped and sRGB-encoded to 8 bits.
#[must_use]
pub fn tone_map(image: &Rgb32FImage, tone: ToneMap) -> RgbImage {
    RgbImage::from_fn(image.width(), image.height(), |x, y| {
        let p = image.get_pixel(x, y).0;
        Rgb(p.map(|v| (linear_to_srgb(tone.apply(v)) * 255.0).round() as u8))
    })
}

/// A baked caustic texture of one receiver: linear float RGB in the units of the receiver's BRDF
/// times the light's irradiance (radiance, W/(m^2 sr), for [`Lambertian`](crate::brdf::Lambertian)).
///
/// It holds caustic light only, no direct light and no shadows, to be added to an engine's own
/// lighting: see [what the texture holds](crate#what-the-texture-holds).
///
/// Texel `(x, y)` is column `x`, row `y`, row 0 at the top; see
/// [`SurfaceMapping`](crate::scene::SurfaceMapping) for where it lies on the surface.
#[derive(Clone, Debug, PartialEq)]
pub struct CausticTexture {
    image: Rgb32FImage,
    object: ObjectId,
}

impl CausticTexture {
    pub(crate) fn new(image: Rgb32FImage, object: ObjectId) -> Self {
        Self { image, object }
    }

    /// Wraps a linear float image (a composite, a texture from elsewhere) as a texture of
    /// receiver `object`, to tone-map and save it like a baked one.
    #[must_use]
    pub fn from_image(image: Rgb32FImage, object: ObjectId) -> Self {
        Self { image, object }
    }

    pub(crate) fn image_mut(&mut self) -> &mut Rgb32FImage {
        &mut self.image
    }

    pub(crate) fn set_object(&mut self, object: ObjectId) {
        self.object = object;
    }

    /// The receiver this texture belongs to.
    #[must_use]
    pub fn object(&self) -> ObjectId {
        self.object
    }

    /// Width in texels.
    #[must_use]
    pub fn width(&self) -> u32 {
        self.image.width()
    }

    /// Height in texels.
    #[must_use]
    pub fn height(&self) -> u32 {
        self.image.height()
    }

    /// The linear float image.
    #[must_use]
    pub fn image(&self) -> &Rgb32FImage {
        &self.image
    }

    /// The linear float image, by value.
    #[must_use]
    pub fn into_image(self) -> Rgb32FImage {
        self.image
    }

    /// Texel `(x, y)` as linear RGB.
    ///
    /// # Panics
    /// If `(x, y)` is outside the texture.
    #[must_use]
    pub fn texel(&self, x: u32, y: u32) -> crate::Rgb {
        glam::Vec3::from_array(self.image.get_pixel(x, y).0)
    }

    /// The mean of all texels, per channel.
    #[must_use]
    pub fn mean(&self) -> crate::Rgb {
        let n = self.image.pixels().len().max(1) as f64;
        let mut sum = [0f64; 3];
        for p in self.image.pixels() {
            for (s, &c) in sum.iter_mut().zip(&p.0) {
                *s += f64::from(c);
            }
        }
        glam::Vec3::new(
            (sum[0] / n) as f32,
            (sum[1] / n) as f32,
            (sum[2] / n) as f32,
        )
    }

    /// The exposure that maps the `quantile` (in `[0, 1]`) of the texels' brightest channel to 1,
    /// for [`ToneMap`]; 1 for an all-black texture. Always finite: for a texel too dim for its
    /// reciprocal to be an `f32` (a subnormal), the largest finite exposure.
    #[must_use]
    pub fn exposure_for_quantile(&self, quantile: f32) -> f32 {
        let mut v: Vec<f32> = self
            .image
            .pixels()
            .map(|p| p.0[0].max(p.0[1]).max(p.0[2]))
            .filter(|&x| x > 0.0)
            .collect();
        if v.is_empty() {
            return 1.0;
        }
        let q = if quantile.is_nan() {
            1.0
        } else {
            quantile.clamp(0.0, 1.0)
        };
        let i = ((v.len() - 1) as f32 * q).round() as usize;
        let (_, x, _) = v.select_nth_unstable_by(i, f32::total_cmp);
        (1.0 / *x).min(f32::MAX)
    }

    /// The texture tone-mapped and sRGB-encoded to 8 bits.
    #[must_use]
    pub fn to_rgb8(&self, tone: ToneMap) -> RgbImage {
        tone_map(&self.image, tone)
    }

    /// The paper's composite: this caustic texture added texel by texel to `base` (linear RGB of
    /// the same size, see [`crate::color::resample`] for one of another size, for example the receiver's
    /// [`base_texture`](crate::scene::Receiver::base_texture)). The sum stays linear and
    /// unclamped (HDR); tone-map or clamp it for display.
    ///
    /// ```
    /// use caustics::{bake::{bake_texture, BakeOptions}, photon_map::PhotonMap, scene::*};
    /// # fn main() -> caustics::Result<()> {
    /// let mut scene = Scene::new();
    /// let floor = scene.add_object(surfaces::rectangle(glam::Vec2::ZERO, glam::Vec2::ONE, 0.0, Material::receiver())?);
    /// // An empty photon map bakes to black.
    /// let tex = bake_texture(&scene, floor, &PhotonMap::default(), &BakeOptions::default().resolution(2, 2))?;
    /// let base = image::Rgb32FImage::from_pixel(2, 2, image::Rgb([0.2, 0.3, 0.4]));
    /// let sum = tex.add_to_base(&base)?;
    /// assert_eq!(sum.get_pixel(1, 1).0, [0.2, 0.3, 0.4]); // a black caustic adds nothing
    /// # Ok(()) }
    /// ```
    ///
    /// # Errors
    /// [`Error::SizeMismatch`] if `base` has another size.
    pub fn add_to_base(&self, base: &Rgb32FImage) -> Result<Rgb32FImage> {
        if base.dimensions() != self.image.dimensions() {
            return Err(Error::SizeMismatch {
                expected: self.image.dimensions(),
                got: base.dimensions(),
            });
        }
        let mut out = base.clone();
        for (o, c) in out.pixels_mut().zip(self.image.pixels()) {
            for k in 0..3 {
                o.0[k] += c.0[k];
            }
        }
        Ok(out)
    }

    /// The physical composite: a receiver of albedo `base` (linear RGB, the same size) lit by the
    /// caustic and by an `ambient` light, `base * (caustic + ambient)` per channel.
    ///
    /// For this to be the reflected radiance, bake the caustic for a *white* Lambertian receiver
    /// (albedo 1, the default), whose texel is `E / pi`, and give `ambient` in the same units: the
    /// radiance a white surface would reflect under the other light of the scene (sky, scattered
    /// light), `E_ambient / pi`. The result is linear and unclamped (HDR).
    ///
    /// # Errors
    /// [`Error::SizeMismatch`] if `base` has another size; [`Error::InvalidColour`] for a negative
    /// or non-finite `ambient`.
    pub fn light_base(
        &self,
        base: &Rgb32FImage,
        ambient: impl Into<crate::Rgb>,
    ) -> Result<Rgb32FImage> {
        let ambient: crate::Rgb = ambient.into();
        crate::error::check_colour("ambient", ambient)?;
        let mut out = self.add_to_base(&Rgb32FImage::from_pixel(
            self.width(),
            self.height(),
            Rgb(ambient.to_array()),
        ))?;
        if base.dimensions() != out.dimensions() {
            return Err(Error::SizeMismatch {
                expected: out.dimensions(),
                got: base.dimensions(),
            });
        }
        for (o, b) in out.pixels_mut().zip(base.pixels()) {
            for (oc, bc) in o.0.iter_mut().zip(b.0) {
                *oc *= bc;
            }
        }
        Ok(out)
    }

    /// Writes the texture as an 8-bit sRGB PNG, tone-mapped with `tone`.
    ///
    /// # Errors
    /// [`Error::Image`] if the file cannot be written.
    pub fn save_png(&self, path: impl AsRef<Path>, tone: ToneMap) -> Result<()> {
        let image = self.to_rgb8(tone);
        write_file(path.as_ref(), |out| image.write_to(out, ImageFormat::Png))
    }

    /// Writes the linear float texture, unclamped, as a Radiance HDR (`.hdr`) file.
    ///
    /// # Errors
    /// [`Error::Image`] if the file cannot be written.
    pub fn save_hdr(&self, path: impl AsRef<Path>) -> Result<()> {
        write_file(path.as_ref(), |out| {
            self.image.write_to(out, ImageFormat::Hdr)
        })
    }

    /// Writes the linear float texture, unclamped and at full `f32` precision, as an OpenEXR
    /// (`.exr`) file of three channels R, G, B: what compositors and engines read as linear HDR,
    /// without the shared exponent of [`CausticTexture::save_hdr`]. Needs the `exr` feature.
    ///
    /// ```
    /// use caustics::bake::CausticTexture;
    /// use caustics::scene::{surfaces, Material, Scene};
    /// # fn main() -> caustics::Result<()> {
    /// let mut scene = Scene::new();
    /// let floor = scene.add_object(surfaces::rectangle(glam::Vec2::ZERO, glam::Vec2::ONE, 0.0, Material::receiver())?);
    /// let path = std::env::temp_dir().join(format!("caustics-doc-{}.exr", std::process::id()));
    /// CausticTexture::black(floor, 4, 2).save_exr(&path)?;
    /// let back = image::open(&path).unwrap().into_rgb32f();
    /// assert_eq!(back.dimensions(), (4, 2));
    /// # std::fs::remove_file(&path).unwrap();
    /// # Ok(()) }
    /// ```
    ///
    /// # Errors
    /// [`Error::Image`] if the file cannot be written.
    #[cfg(feature = "exr")]
    pub fn save_exr(&self, path: impl AsRef<Path>) -> Result<()> {
        write_file(path.as_ref(), |out| {
            self.image.write_to(out, ImageFormat::OpenExr)
        })
    }

    /// An all-black texture (what an empty photon map bakes to). It allocates 12 bytes per texel:
    /// keep `width x height` within [`BakeOptions::MAX_TEXELS`](super::BakeOptions::MAX_TEXELS).
    #[must_use]
    pub fn black(object: ObjectId, width: u32, height: u32) -> Self {
        Self::new(Rgb32FImage::new(width, height), object)
    }
}

/// Encodes an image into memory with `encode`, then writes it to `path` in one call whose every
/// error is returned (a full device, a vanished directory): a buffered writer dropped at the end
/// of an encoder would lose its last write's error.
fn write_file(
    path: &Path,
    encode: impl FnOnce(&mut std::io::Cursor<Vec<u8>>) -> image::ImageResult<()>,
) -> Result<()> {
    let mut bytes = std::io::Cursor::new(Vec::new());
    encode(&mut bytes)
        .and_then(|()| std::fs::write(path, bytes.into_inner()).map_err(image::ImageError::IoError))
        .map_err(|source| Error::Image {
            path: path.to_path_buf(),
            source,
        })
}

/// Multiplies every RGB texel of `texels` by `factor`, per channel: an error,
/// [`Error::NonFiniteEstimate`], if a texel is then not finite (a finite factor can still carry
/// a texel past `f32::MAX`: huge powers on a tiny receiver), never an infinite texel.
pub(super) fn scale_texels(texels: &mut [f32], factor: Vec3) -> Result<()> {
    if factor != Vec3::ONE {
        texels.par_chunks_mut(3).for_each(|t| {
            let v = Vec3::from_slice(t) * factor;
            t.copy_from_slice(&v.to_array());
        });
    }
    if texels.par_iter().any(|v| !v.is_finite()) {
        return Err(Error::NonFiniteEstimate);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tex(values: &[[f32; 3]]) -> CausticTexture {
        let mut img = Rgb32FImage::new(values.len() as u32, 1);
        for (i, v) in values.iter().enumerate() {
            img.put_pixel(i as u32, 0, Rgb(*v));
        }
        CausticTexture::new(img, ObjectId(0))
    }

    #[test]
    fn composite_adds_in_hdr() {
        let t = tex(&[[0.5, 1.0, 2.0], [0.0, 0.0, 0.25]]);
        let base = Rgb32FImage::from_pixel(2, 1, Rgb([0.25, 0.5, 0.75]));
        let sum = t.add_to_base(&base).unwrap();
        assert_eq!(sum.get_pixel(0, 0).0, [0.75, 1.5, 2.75]);
        assert_eq!(sum.get_pixel(1, 0).0, [0.25, 0.5, 1.0]);
        assert!(matches!(
            t.add_to_base(&Rgb32FImage::new(3, 1)),
            Err(Error::SizeMismatch { .. })
        ));
    }

    #[test]
    fn physical_composite_multiplies_albedo() {
        let t = tex(&[[0.5, 1.0, 2.0], [0.0, 0.0, 0.0]]);
        let albedo = Rgb32FImage::from_pixel(2, 1, Rgb([0.5, 0.25, 1.0]));
        let lit = t.light_base(&albedo, glam::Vec3::splat(0.5)).unwrap();
        assert_eq!(lit.get_pixel(0, 0).0, [0.5, 0.375, 2.5]);
        assert_eq!(lit.get_pixel(1, 0).0, [0.25, 0.125, 0.5]);
        assert!(
            t.light_base(&Rgb32FImage::new(1, 1), glam::Vec3::ZERO)
                .is_err()
        );
        assert!(t.light_base(&albedo, glam::Vec3::splat(-1.0)).is_err());
    }

    #[test]
    fn tone_maps() {
        let t = tex(&[[0.0, 0.5, 4.0]]);
        let lin = t.to_rgb8(ToneMap::Linear { exposure: 1.0 });
        assert_eq!(lin.get_pixel(0, 0).0, [0, 188, 255]);
        let r = t.to_rgb8(ToneMap::Reinhard { exposure: 1.0 });
        // 4 / 5 = 0.8 linear -> 231 in sRGB.
        assert_eq!(r.get_pixel(0, 0).0[2], 231);
        assert!((t.exposure_for_quantile(1.0) - 0.25).abs() < 1e-6);
    }
}
