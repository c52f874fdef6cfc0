//! Serde for [`TraceOptions`] and [`BeamOptions`] (the `serde` feature): every setting, by the
//! names of its builder methods; missing settings take their defaults, unknown ones are an
//! error, and the options read are validated as a trace validates them.

use serde::{Deserialize, Serialize, Serializer};

use super::intersect::ElementTest;
use super::options::{Acceleration, Normals, TraceOptions};
use crate::serial::settings_record;

#[derive(Serialize, Deserialize)]
#[serde(rename = "TraceOptions", default, deny_unknown_fields)]
struct Settings {
    photons: usize,
    seed: u64,
    jitter: bool,
    fresnel: bool,
    max_depth: u32,
    acceleration: Acceleration,
    normals: Normals,
    element_test: ElementTest,
    spectral_bands: u32,
    reflections: u32,
    reflection_roulette: f32,
}

impl Default for Settings {
    fn default() -> Self {
        Self::of(&TraceOptions::default())
    }
}

settings_record!(TraceOptions {
    photons,
    seed,
    jitter,
    fresnel,
    max_depth,
    acceleration,
    normals,
    element_test,
    spectral_bands,
    reflections,
    reflection_roulette,
});

impl Serialize for TraceOptions {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        Settings::of(self).serialize(serializer)
    }
}

/// Serde for [`BeamOptions`](super::BeamOptions), its record apart from the trace options'.
mod beams {
    use serde::{Deserialize, Serialize, Serializer};

    use super::super::options::{BeamOptions, BeamStart};
    use crate::serial::settings_record;

    #[derive(Serialize, Deserialize)]
    #[serde(rename = "BeamOptions", default, deny_unknown_fields)]
    struct Settings {
        cells: usize,
        subdivisions: u32,
        start: BeamStart,
    }

    impl Default for Settings {
        fn default() -> Self {
            Self::of(&BeamOptions::default())
        }
    }

    settings_record!(BeamOptions {
        cells,
        subdivisions,
        start,
    });

    impl Serialize for BeamOptions {
        fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
            Settings::of(self).serialize(serializer)
        }
    }
}

#[cfg(test)]
mod tests {
    use serde::Deserialize;
    use serde::de::value::{Error, MapDeserializer};

    use super::TraceOptions;

    fn read(max_depth: u32) -> Result<TraceOptions, Error> {
        TraceOptions::deserialize(MapDeserializer::<_, Error>::new(
            [("max_depth", max_depth)].into_iter(),
        ))
    }

    #[test]
    fn a_max_depth_past_its_bound_is_refused_when_read() {
        let at = read(TraceOptions::MAX_DEPTH).unwrap();
        assert_eq!(
            at,
            TraceOptions::default().max_depth(TraceOptions::MAX_DEPTH)
        );
        for depth in [TraceOptions::MAX_DEPTH + 1, u32::MAX] {
            let message = read(depth).unwrap_err().to_string();
            assert!(
                message.contains("max_depth") && message.contains("MAX_DEPTH (1000)"),
                "{message}"
            );
        }
    }
}
