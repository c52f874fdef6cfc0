//! A glTF scene to lightmaps, as a renderer's asset pipeline bakes one: loads a `.gltf` or `.glb`
//! file (by default `tests/data/scene.glb`: a floor with lightmap UVs, a glass box above it and
//! a gold mirror) into the crate's Z-up world with [`load::load`], lights it with a sun made in
//! code, traces the photons once, bakes every receiver of the file with [`bake_textures`] and
//! writes each lightmap as a linear float OpenEXR file into `out/gltf/`.
//!
//! ```text
//! cargo run --release --features gltf,exr --example gltf
//! cargo run --release --features gltf,exr --example gltf -- path/to/scene.glb
//! ```
//!
//! Each texel is caustic light only, in the sun's units: see the crate docs' "What the texture
//! holds" for how an engine adds it to its own lighting.

use std::path::{Path, PathBuf};

use caustics::bake::{BakeOptions, bake_textures};
use caustics::photon_map::PhotonMap;
use caustics::scene::load::{self, LoadOptions};
use caustics::scene::{DirectionalLight, Scene};
use caustics::trace::{TraceOptions, trace_photons};

fn main() -> std::process::ExitCode {
    // The error's message (`scene file a.glb: cannot be read: ...`), not its debug form.
    if let Err(error) = run() {
        eprintln!("error: {error}");
        return std::process::ExitCode::FAILURE;
    }
    std::process::ExitCode::SUCCESS
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args_os()
        .nth(1)
        .map_or_else(|| PathBuf::from("tests/data/scene.glb"), PathBuf::from);
    let out = Path::new("out/gltf");
    std::fs::create_dir_all(out)?;

    // The file's meshes, Y-up as glTF is, turned into the crate's Z-up world; its receivers
    // take their texture coordinates as lightmaps.
    let meshes = load::load(&path, &LoadOptions::default())?;
    let mut scene = Scene::new();
    let objects = load::add_to_scene(&mut scene, meshes);
    // A sun a little off the vertical: 1000 W/m^2, with the sun's disc.
    let sun = DirectionalLight::new([0.3, 0.4, -1.0], [1000.0; 3])?
        .with_angular_diameter(DirectionalLight::SUN_ANGULAR_DIAMETER)?;
    scene.add_light(sun);

    // One trace serves every receiver.
    let traced = trace_photons(&scene, &TraceOptions::default().photons(1_000_000))?;
    println!(
        "{}: {} objects, {} photons stored",
        path.display(),
        objects.len(),
        traced.photons.len()
    );
    let map = PhotonMap::build(traced.photons)?;

    let mut receivers = Vec::new();
    for (name, id) in &objects {
        if scene.object(*id)?.material().is_receiver() {
            receivers.push((name, *id));
        }
    }
    let options = BakeOptions::default().resolution(512, 512).neighbours(32);
    let jobs: Vec<_> = receivers.iter().map(|&(_, id)| (id, options)).collect();
    let textures = bake_textures(&scene, &map, &jobs)?;

    for ((name, id), texture) in receivers.iter().zip(&textures) {
        // Names come from the file: keep letters and digits, and the object's index makes
        // each file name unique.
        let stem: String = name
            .chars()
            .map(|c| if c.is_alphanumeric() { c } else { '_' })
            .collect();
        let file = out.join(format!("{stem}_{}.exr", id.index()));
        texture.save_exr(&file)?;
        let mean = texture.mean();
        println!(
            "{}: {} x {} texels, mean {:.2} {:.2} {:.2} W/(m^2 sr)",
            file.display(),
            texture.width(),
            texture.height(),
            mean.x,
            mean.y,
            mean.z
        );
    }
    Ok(())
}
