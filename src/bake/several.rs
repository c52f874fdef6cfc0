//! The bakes of several receivers from one photon map ([`bake_textures`]), each with a baker
//! made for it, the progress started once on all their texels.

use super::baker::Baker;
#[cfg(doc)]
use super::baker::bake_texture;
use super::{BakeOptions, CausticTexture};
#[cfg(doc)]
use crate::error::Error;
use crate::error::Result;
use crate::photon_map::PhotonMap;
use crate::progress::Progress;
use crate::scene::{ObjectId, Scene};

/// Bakes several receivers of `scene` from one photon map, so one trace serves them all (the
/// floor and four walls of a pool, a table and the wall behind it): each receiver with its own
/// options (its lightmap's resolution, its estimator), the textures in the order given. As
/// [`bake_texture`] for each; several bakes of one receiver are allowed.
///
/// ```
/// use caustics::bake::{bake_textures, BakeOptions, Estimator};
/// use caustics::photon_map::PhotonMap;
/// use caustics::scene::{surfaces, DirectionalLight, Material, Scene};
/// use caustics::trace::{trace_beams, BeamOptions, TraceOptions};
/// use glam::{Vec2, Vec3};
/// # fn main() -> caustics::Result<()> {
/// let mut scene = Scene::new();
/// scene.add_object(surfaces::rectangle(Vec2::splat(-1.0), Vec2::splat(1.0), 1.0, Material::refractive(1.33)?)?);
/// let left = scene.add_object(surfaces::rectangle(Vec2::new(-1.0, -1.0), Vec2::new(0.0, 1.0), 0.0, Material::receiver())?);
/// let right = scene.add_object(surfaces::rectangle(Vec2::new(0.0, -1.0), Vec2::new(1.0, 1.0), 0.0, Material::receiver())?);
/// scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(1000.0))?);
/// let map = PhotonMap::build_beams(trace_beams(&scene, &TraceOptions::default(), &BeamOptions::default().cells(4096))?)?;
/// let options = BakeOptions::default().estimator(Estimator::Beams);
/// let textures = bake_textures(&scene, &map, &[(left, options.resolution(16, 32)), (right, options.resolution(8, 16))])?;
/// assert_eq!(textures[1].width(), 8);
/// // The same irradiance through the same water on both halves.
/// assert!((textures[0].mean().x - textures[1].mean().x).abs() < 1e-3 * textures[0].mean().x);
/// # Ok(()) }
/// ```
///
/// # Errors
/// The first error of [`bake_texture`] among the receivers, in the order given.
pub fn bake_textures(
    scene: &Scene,
    photon_map: &PhotonMap,
    receivers: &[(ObjectId, BakeOptions)],
) -> Result<Vec<CausticTexture>> {
    bake_all(scene, photon_map, receivers, None)
}

/// [`bake_textures`], reporting to `progress` (texels baked of all the receivers' texels) and
/// stopping with [`Error::Cancelled`] soon after [`Progress::cancel`], as
/// [`Baker::bake_with_progress`] and [`trace_photons_with_progress`](crate::trace::trace_photons_with_progress)
/// do: no texture is returned after a cancellation. The textures are the same bits as without a
/// progress.
///
/// ```
/// use caustics::bake::{bake_textures_with_progress, BakeOptions};
/// use caustics::photon_map::PhotonMap;
/// use caustics::progress::Progress;
/// use caustics::scene::{surfaces, Material, Scene};
/// use glam::Vec2;
/// # fn main() -> caustics::Result<()> {
/// let mut scene = Scene::new();
/// let floor = scene.add_object(surfaces::rectangle(Vec2::ZERO, Vec2::ONE, 0.0, Material::receiver())?);
/// let receivers = [(floor, BakeOptions::default().resolution(8, 8))];
/// let progress = Progress::new();
/// bake_textures_with_progress(&scene, &PhotonMap::default(), &receivers, &progress)?;
/// assert_eq!(progress.fraction(), 1.0);
/// progress.cancel();
/// let cancelled = bake_textures_with_progress(&scene, &PhotonMap::default(), &receivers, &progress);
/// assert!(matches!(cancelled, Err(caustics::Error::Cancelled)));
/// # Ok(()) }
/// ```
///
/// # Errors
/// As [`bake_textures`], and [`Error::Cancelled`].
pub fn bake_textures_with_progress(
    scene: &Scene,
    photon_map: &PhotonMap,
    receivers: &[(ObjectId, BakeOptions)],
    progress: &Progress,
) -> Result<Vec<CausticTexture>> {
    bake_all(scene, photon_map, receivers, Some(progress))
}

/// The bakes of [`bake_textures`], the progress started once on every receiver's texels.
fn bake_all(
    scene: &Scene,
    photon_map: &PhotonMap,
    receivers: &[(ObjectId, BakeOptions)],
    progress: Option<&Progress>,
) -> Result<Vec<CausticTexture>> {
    if let Some(p) = progress {
        let texels = receivers
            .iter()
            .map(|(_, o)| u64::from(o.width) * u64::from(o.height))
            .sum();
        p.start(texels);
        p.check()?;
    }
    receivers
        .iter()
        .map(|(object, options)| {
            let baker = Baker::new(scene, *object, options)?;
            if let Some(p) = progress {
                p.check()?;
            }
            let mut out = CausticTexture::black(baker.object, options.width, options.height);
            baker.bake_impl(photon_map, &mut out, progress, false)?;
            Ok(out)
        })
        .collect()
}
