//! Serde for [`BakeOptions`] (the `serde` feature): every setting, by the names of its builder
//! methods (`resolution` as `width` and `height`); missing settings take their defaults, the
//! automatic ones (`min_photons`, `max_radius`, `splat_radius`, `conserve_energy`) are left out
//! while automatic, unknown settings are an error, and the options read are validated as a bake
//! validates them.

use serde::{Deserialize, Serialize, Serializer};

use super::options::{BakeOptions, Estimator};
use crate::serial::settings_record;

#[derive(Serialize, Deserialize)]
#[serde(rename = "BakeOptions", default, deny_unknown_fields)]
struct Settings {
    width: u32,
    height: u32,
    neighbours: usize,
    attenuation: f32,
    #[serde(skip_serializing_if = "Option::is_none")]
    min_photons: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    max_radius: Option<f32>,
    estimator: Estimator,
    #[serde(skip_serializing_if = "Option::is_none")]
    splat_radius: Option<f32>,
    coherent: bool,
    footprint_blur: f32,
    #[serde(skip_serializing_if = "Option::is_none")]
    conserve_energy: Option<bool>,
    gutter: u32,
}

impl Default for Settings {
    fn default() -> Self {
        Self::of(&BakeOptions::default())
    }
}

settings_record!(BakeOptions {
    width,
    height,
    neighbours,
    attenuation,
    min_photons,
    max_radius,
    estimator,
    splat_radius,
    coherent,
    footprint_blur,
    conserve_energy,
    gutter,
});

impl Serialize for BakeOptions {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        Settings::of(self).serialize(serializer)
    }
}
