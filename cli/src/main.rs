//! `caustics-bake`: bakes the caustics of a glTF or OBJ scene into one lightmap per receiver,
//! with no code. `args.rs` reads the flags, `config.rs` the JSON config they override,
//! `bake.rs` loads, traces and bakes, `output.rs` writes the files, `progress.rs` draws the
//! bar, `failure.rs` prints an error's messages once each. See `README.md`.

mod args;
mod bake;
mod config;
mod failure;
mod output;
mod progress;

use std::process::ExitCode;

use clap::Parser;

use crate::args::Args;
use crate::config::Config;
use crate::failure::{Failure, report};

fn main() -> ExitCode {
    let args = Args::parse();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => {
            eprintln!("caustics-bake: {}", report(&failure));
            failure.exit_code()
        }
    }
}

/// The config of the flags (over the `--config` file's), printed or baked.
fn run(args: &Args) -> Result<(), Failure> {
    let mut config = match &args.config {
        Some(path) => Config::read(path)?,
        None => Config::default(),
    };
    args.apply(&mut config)?;
    if args.print_config {
        println!("{}", config.to_json()?);
        return Ok(());
    }
    bake_and_save(&config, args.quiet)
}

/// The whole bake of `config`, with a summary on stderr unless `quiet`.
fn bake_and_save(config: &Config, quiet: bool) -> Result<(), Failure> {
    let say = |line: String| {
        if !quiet {
            eprintln!("{line}");
        }
    };
    let path = config.scene.as_deref().ok_or_else(|| {
        Failure::Usage(
            "no scene file: give it as the first argument, or as \"scene\" in the --config file"
                .into(),
        )
    })?;
    let loaded = bake::load_scene(config, path)?;
    let receivers = bake::receivers(&loaded, &config.receivers)?;
    if loaded.scene.lights().is_empty() {
        return Err(Failure::Usage(
            "the scene has no light: none from the file (or --no-file-lights), and no \
             --sun-direction, --sun-azimuth, --point or --spot"
                .into(),
        ));
    }
    let lights = loaded.scene.lights().len();
    say(format!(
        "{}: meshes {}, receivers to bake {}, lights {lights} (from the file: {:?})",
        path.display(),
        loaded.names.len(),
        receivers.len(),
        loaded.file_lights,
    ));
    for (name, why) in &loaded.refused {
        if receivers.iter().any(|(n, _)| n == name) {
            say(format!(
                "warning: {name:?}: its texture coordinates are not its lightmap ({why}); it is baked over its extents"
            ));
        }
    }
    let textures = bake::bake(config, &loaded.scene, &receivers, quiet)?;
    let names: Vec<String> = receivers.into_iter().map(|(n, _)| n).collect();
    let files = output::save(config, &names, &textures)?;
    for ((name, file), texture) in names.iter().zip(&files).zip(&textures) {
        let mean = texture.mean();
        say(format!(
            "{name:?} -> {} ({}x{}, mean {:.4e} {:.4e} {:.4e} W/(m^2 sr))",
            file.display(),
            texture.width(),
            texture.height(),
            mean.x,
            mean.y,
            mean.z
        ));
    }
    Ok(())
}
