//! The bake a config asks for: the scene loaded with its lights, the receivers chosen, one trace
//! (photons or beams) for them all, then `bake_textures` over every receiver.

use std::path::Path;

use caustics::bake::{BakeOptions, CausticTexture, bake_textures_with_progress};
use caustics::photon_map::PhotonMap;
use caustics::scene::load::{self, LoadOptions};
use caustics::scene::{ObjectId, Scene};
use caustics::trace::{trace_beams_with_progress, trace_photons_with_progress};

use crate::config::Config;
use crate::failure::Failure;
use crate::progress;

/// The scene of a config, ready to trace.
pub struct Loaded {
    /// The meshes and every light.
    pub scene: Scene,
    /// Each mesh's name and object, in the file's order.
    pub names: Vec<(String, ObjectId)>,
    /// Why a mesh's texture coordinates were not made its lightmap, by mesh name.
    pub refused: Vec<(String, String)>,
    /// The names of the scene's lights that came from the file.
    pub file_lights: Vec<String>,
}

/// Loads the config's scene: its meshes in the config's world, its receivers white unless
/// `keep_albedo`, its lights unless `!file_lights`, and the config's lights.
pub fn load_scene(config: &Config, path: &Path) -> Result<Loaded, Failure> {
    let mut options = LoadOptions::default()
        .up_axis(config.up.axis())
        .keep_albedo(config.keep_albedo);
    if let Some(set) = config.texcoord_set {
        options = options.texcoord_set(set);
    }
    if let Some(lumens_per_watt) = config.lumens_per_watt {
        options = options.lumens_per_watt(lumens_per_watt);
    }
    let mut file = load::load_scene(path, &options)?;
    let refused = file
        .meshes
        .iter()
        .filter_map(|m| Some((m.name.clone(), m.uv_lightmap_refused.clone()?)))
        .collect();
    if !config.file_lights {
        file.lights.clear();
    }
    let file_lights = file.lights.iter().map(|l| l.name.clone()).collect();
    let (mut scene, names) = file.into_scene();
    for light in &config.lights {
        scene.add_light(*light);
    }
    Ok(Loaded {
        scene,
        names,
        refused,
        file_lights,
    })
}

/// The receivers to bake: those named (each mesh of that name), in the order named, or every
/// receiver of the scene in the file's order.
pub fn receivers(loaded: &Loaded, wanted: &[String]) -> Result<Vec<(String, ObjectId)>, Failure> {
    let is_receiver = |id: ObjectId| -> Result<bool, Failure> {
        Ok(loaded.scene.object(id)?.material().is_receiver())
    };
    let mut all = Vec::new();
    for (name, id) in &loaded.names {
        if is_receiver(*id)? {
            all.push((name.clone(), *id));
        }
    }
    if wanted.is_empty() {
        return match all.is_empty() {
            true => Err(Failure::Usage("the scene has no receiver to bake".into())),
            false => Ok(all),
        };
    }
    let list = || {
        all.iter()
            .map(|(n, _)| format!("{n:?}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut chosen: Vec<(String, ObjectId)> = Vec::new();
    for name in wanted {
        let meshes: Vec<_> = loaded.names.iter().filter(|(n, _)| n == name).collect();
        if meshes.is_empty() {
            let message = format!(
                "--receiver {name:?}: the scene has no mesh of that name; its receivers: {}",
                list()
            );
            return Err(Failure::Usage(message));
        }
        for (n, id) in meshes {
            if !is_receiver(*id)? {
                let message = format!(
                    "--receiver {name:?}: that mesh is not a receiver; the scene's receivers: {}",
                    list()
                );
                return Err(Failure::Usage(message));
            }
            if !chosen.iter().any(|(_, c)| c == id) {
                chosen.push((n.clone(), *id));
            }
        }
    }
    Ok(chosen)
}

/// One trace for every receiver (beams when the config has beam options, photons otherwise),
/// then every receiver baked from it with the config's bake options.
pub fn bake(
    config: &Config,
    scene: &Scene,
    receivers: &[(String, ObjectId)],
    quiet: bool,
) -> Result<Vec<CausticTexture>, Failure> {
    let map = match config.beams {
        Some(beams) => {
            let traced = progress::run("trace", quiet, |p| {
                trace_beams_with_progress(scene, &config.trace, &beams, p)
            })?;
            PhotonMap::build_beams(traced)?
        }
        None => {
            let traced = progress::run("trace", quiet, |p| {
                trace_photons_with_progress(scene, &config.trace, p)
            })?;
            PhotonMap::build(traced.photons)?
        }
    };
    let jobs: Vec<(ObjectId, BakeOptions)> =
        receivers.iter().map(|(_, id)| (*id, config.bake)).collect();
    let textures = progress::run("bake", quiet, |p| {
        bake_textures_with_progress(scene, &map, &jobs, p)
    })?;
    Ok(textures)
}
