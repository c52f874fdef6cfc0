//! `caustics-bake` run as a user runs it, on the crate's `tests/data/table.gltf` (a table with a
//! `TEXCOORD_1` lightmap, glass on it, a sun and a spot in its `KHR_lights_punctual`): the
//! lightmap it writes, a JSON config against the same flags, and its errors.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The scene the bakes read.
const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../tests/data/table.gltf");

/// The receiver whose lightmap is baked.
const RECEIVER: &str = "Table";

/// Lights of flags beside the file's: a tilted sun and a spot through the scene's glass.
const LIGHTS: [&str; 6] = [
    "--sun-azimuth",
    "30",
    "--sun-elevation",
    "70",
    "--spot",
    "0.3,-0.2,1:-0.3,0.2,-1:10:20:30",
];

/// Runs the binary with `args`.
fn bake(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_caustics-bake"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// A fresh folder of this test's own.
fn folder(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("caustics-bake-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// The flags of a small bake of the table's `TEXCOORD_1` lightmap into `out`, `extra` after
/// them.
fn flags<'a>(out: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![SCENE, "--receiver", RECEIVER, "--texcoord-set", "1"];
    args.extend(["--size", "24", "--out", out.to_str().unwrap(), "-q"]);
    args.extend(extra);
    args
}

fn succeeded(output: &Output) {
    assert!(output.status.success(), "{}", stderr(output));
}

#[test]
fn the_file_lights_bake_an_exr_of_finite_non_negative_texels_with_light() {
    let dir = folder("exr");
    succeeded(&bake(&flags(
        &dir,
        &["--photons", "20000", "--format", "exr"],
    )));
    let image = image::open(dir.join(format!("{RECEIVER}.exr")))
        .unwrap()
        .into_rgb32f();
    assert_eq!(image.dimensions(), (24, 24));
    let texels: Vec<f32> = image.pixels().flat_map(|p| p.0).collect();
    assert!(
        texels.iter().all(|v| v.is_finite() && *v >= 0.0),
        "{texels:?}"
    );
    // The caustics of the glass, not an even wash: most of the table is dark.
    let lit = texels.iter().filter(|v| **v > 0.0).count();
    assert!(
        lit > 30 && lit < texels.len() / 2,
        "{lit} of {} lit",
        texels.len()
    );
    // Without the file's lights there is nothing to bake.
    let unlit = bake(&flags(&dir, &["--photons", "2000", "--no-file-lights"]));
    assert!(
        stderr(&unlit).contains("the scene has no light"),
        "{}",
        stderr(&unlit)
    );
    assert_eq!(unlit.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_json_config_bakes_the_same_bits_as_its_flags() {
    let dir = folder("config");
    let (by_flags, by_config) = (dir.join("flags"), dir.join("config"));
    let options = [&LIGHTS[..], &["--cells", "3000", "--estimator", "Beams"]].concat();
    succeeded(&bake(&flags(&by_flags, &options)));
    let print = [&options[..], &["--print-config"]].concat();
    let printed = bake(&flags(&by_flags, &print));
    succeeded(&printed);
    let mut config: serde_json::Value = serde_json::from_slice(&printed.stdout).unwrap();
    assert_eq!(config["lights"].as_array().unwrap().len(), 2, "{config}");
    assert_eq!(config["file_lights"], true, "{config}");
    assert_eq!(config["beams"]["cells"], 3000, "{config}");
    assert_eq!(config["bake"]["estimator"], "Beams", "{config}");
    config["out"] = by_config.to_str().unwrap().into();
    let file = dir.join("bake.json");
    std::fs::write(&file, config.to_string()).unwrap();
    succeeded(&bake(&["--config", file.to_str().unwrap(), "-q"]));
    let name = format!("{RECEIVER}.exr");
    let a = std::fs::read(by_flags.join(&name)).unwrap();
    let b = std::fs::read(by_config.join(&name)).unwrap();
    assert!(a == b, "the config's lightmap differs from the flags'");
    // And the bake is not black: the lights were all read back.
    let image = image::open(by_config.join(&name)).unwrap().into_rgb32f();
    assert!(image.pixels().any(|p| p.0[0] > 0.0));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_bad_flag_value_is_one_message_naming_the_flag() {
    let output = bake(&[SCENE, "--estimator", "Nope"]);
    assert_eq!(output.status.code(), Some(2));
    let message = stderr(&output);
    assert_eq!(message.matches("error:").count(), 1, "{message}");
    assert_eq!(message.matches("--estimator").count(), 1, "{message}");
    assert!(
        message.contains("Nope") && message.contains("BoundaryCorrected"),
        "{message}"
    );
    let output = bake(&[SCENE, "--receiver", "Nope"]);
    assert_eq!(output.status.code(), Some(2));
    let message = stderr(&output);
    assert_eq!(message.lines().count(), 1, "{message}");
    assert!(message.contains("--receiver \"Nope\""), "{message}");
    assert!(message.contains(&format!("{RECEIVER:?}")), "{message}");
}

#[test]
fn a_missing_scene_file_is_one_message_naming_it() {
    let dir = folder("missing");
    let missing = dir.join("no-such-scene.gltf");
    let output = bake(&[missing.to_str().unwrap()]);
    assert_eq!(output.status.code(), Some(1));
    let message = stderr(&output);
    assert_eq!(message.lines().count(), 1, "{message}");
    assert_eq!(
        message.matches("no-such-scene.gltf").count(),
        1,
        "{message}"
    );
    assert!(
        message.starts_with("caustics-bake: scene file "),
        "{message}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
