//! The bake's settings as one record, `Config`: what a `--config` JSON file holds, what the flags
//! override, and what `--print-config` writes. Its parts are the crate's own serde types
//! (`TraceOptions`, `BeamOptions`, `BakeOptions`, `Light`), read through their constructors, so
//! a bad value in the file is an error naming it.

use std::fs;
use std::path::{Path, PathBuf};

use caustics::bake::BakeOptions;
use caustics::scene::{Light, UpAxis};
use caustics::trace::{BeamOptions, TraceOptions};
use clap::ValueEnum;
use serde::{Deserialize, Serialize};

use crate::failure::Failure;

/// The world the scene is loaded into, and the flags' and the config's lights are in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Up {
    /// The crate's Z-up world: the file's Y-up axes turned, `(x, y, z) -> (x, -z, y)`.
    #[default]
    Z,
    /// The file's own Y-up axes.
    Y,
}

impl Up {
    /// The loader's name for this world.
    pub fn axis(self) -> UpAxis {
        match self {
            Self::Z => UpAxis::Z,
            Self::Y => UpAxis::Y,
        }
    }
}

/// The lightmaps' file format.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    /// OpenEXR, linear 32-bit float RGB, unclamped.
    #[default]
    Exr,
    /// Radiance HDR, linear RGB with a shared exponent, unclamped.
    Hdr,
    /// 8-bit sRGB PNG, tone-mapped linearly by `exposure`.
    Png,
}

impl Format {
    /// The file extension, without the dot.
    pub fn extension(self) -> &'static str {
        match self {
            Self::Exr => "exr",
            Self::Hdr => "hdr",
            Self::Png => "png",
        }
    }
}

/// Everything a bake needs. Missing fields take their defaults; unknown fields are an error.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// The scene file (.gltf, .glb or .obj), relative to the working directory.
    pub scene: Option<PathBuf>,
    /// The receivers to bake, by mesh name; empty for every receiver of the scene.
    pub receivers: Vec<String>,
    /// The world the scene and the lights are in.
    pub up: Up,
    /// Whether the file's own lights (glTF `KHR_lights_punctual`) light the scene.
    pub file_lights: bool,
    /// The lights added to the file's: in the world of `up`, in the crate's units.
    pub lights: Vec<Light>,
    /// The glTF texture coordinate set of the lightmaps (`TEXCOORD_n`); the loader's default
    /// when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub texcoord_set: Option<u32>,
    /// The luminous efficacy (lm/W) that turns the file's photometric lights into the crate's
    /// radiometric ones; the loader's default (683) when absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lumens_per_watt: Option<f32>,
    /// Whether receivers keep the file's albedo (the texels are then albedo x E / pi) instead of
    /// baking light only, as a white Lambertian.
    pub keep_albedo: bool,
    /// The photon trace; with `beams`, the trace of the beams.
    pub trace: TraceOptions,
    /// Beams instead of photons when present (the `Auto` estimator then bakes the beams).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub beams: Option<BeamOptions>,
    /// The bake of every receiver: its estimator, its size.
    pub bake: BakeOptions,
    /// The files' format.
    pub format: Format,
    /// The folder the lightmaps are written to, one file per receiver named after it.
    pub out: PathBuf,
    /// The PNG output's exposure (a texel of `1 / exposure` is white); when absent, the one that
    /// maps the brightest receiver's 99th percentile to white, the same for every receiver.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub exposure: Option<f32>,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            scene: None,
            receivers: Vec::new(),
            up: Up::Z,
            file_lights: true,
            lights: Vec::new(),
            texcoord_set: None,
            lumens_per_watt: None,
            keep_albedo: false,
            trace: TraceOptions::default(),
            beams: None,
            bake: BakeOptions::default(),
            format: Format::Exr,
            out: PathBuf::from("lightmaps"),
            exposure: None,
        }
    }
}

impl Config {
    /// The config of the JSON file at `path`.
    pub fn read(path: &Path) -> Result<Self, Failure> {
        let text = fs::read_to_string(path).map_err(|error| Failure::Read {
            path: path.to_path_buf(),
            error,
        })?;
        serde_json::from_str(&text).map_err(|error| Failure::Config {
            path: path.to_path_buf(),
            error,
        })
    }

    /// The config as pretty JSON, as `--print-config` writes it.
    pub fn to_json(&self) -> Result<String, Failure> {
        serde_json::to_string_pretty(self).map_err(|e| {
            Failure::Usage(format!("--print-config: the config cannot be written: {e}"))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use caustics::scene::DirectionalLight;

    #[test]
    fn a_config_written_reads_back_equal() {
        let sun = DirectionalLight::new([0.3, -0.2, -1.0], [900.0, 950.0, 1000.0]).unwrap();
        let config = Config {
            scene: Some("scene.glb".into()),
            receivers: vec!["Floor".into()],
            lights: vec![sun.into()],
            texcoord_set: Some(1),
            beams: Some(BeamOptions::default().cells(500)),
            ..Config::default()
        };
        let back: Config = serde_json::from_str(&config.to_json().unwrap()).unwrap();
        assert_eq!(back, config);
    }

    #[test]
    fn an_unknown_field_and_a_bad_value_are_named() {
        let e = serde_json::from_str::<Config>(r#"{"photon": 5}"#).unwrap_err();
        assert!(e.to_string().contains("unknown field `photon`"), "{e}");
        let e = serde_json::from_str::<Config>(r#"{"bake": {"estimator": "Nope"}}"#).unwrap_err();
        assert!(e.to_string().contains("Nope"), "{e}");
    }
}
