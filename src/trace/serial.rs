//! Serde for [`TraceOptions`] and [`BeamOptions`] (the `serde` feature): every setting, by the
//! names of its builder methods; missing settings take their defaults, unknown ones are an
//! error, and the options read are validated as a trace validates them.

use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::intersect::ElementTest;
use super::options::{Acceleration, BeamOptions, BeamStart, Normals, TraceOptions};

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
}

impl Default for Settings {
    fn default() -> Self {
        TraceOptions::default().into()
    }
}

// Every field named both ways, so that a new option cannot be left out of the record.
impl From<TraceOptions> for Settings {
    fn from(o: TraceOptions) -> Self {
        let TraceOptions {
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
        } = o;
        Self {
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
        }
    }
}

impl From<Settings> for TraceOptions {
    fn from(s: Settings) -> Self {
        let Settings {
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
        } = s;
        Self {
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
        }
    }
}

impl Serialize for TraceOptions {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        Settings::from(*self).serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for TraceOptions {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let options = TraceOptions::from(Settings::deserialize(deserializer)?);
        options
            .validate()
            .map_err(|e| D::Error::custom(format_args!("invalid TraceOptions: {e}")))?;
        Ok(options)
    }
}

#[derive(Serialize, Deserialize)]
#[serde(rename = "BeamOptions", default, deny_unknown_fields)]
struct BeamSettings {
    cells: usize,
    subdivisions: u32,
    start: BeamStart,
}

impl Default for BeamSettings {
    fn default() -> Self {
        let BeamOptions {
            cells,
            subdivisions,
            start,
        } = BeamOptions::default();
        Self {
            cells,
            subdivisions,
            start,
        }
    }
}

impl Serialize for BeamOptions {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let BeamOptions {
            cells,
            subdivisions,
            start,
        } = *self;
        BeamSettings {
            cells,
            subdivisions,
            start,
        }
        .serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for BeamOptions {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let BeamSettings {
            cells,
            subdivisions,
            start,
        } = BeamSettings::deserialize(deserializer)?;
        let options = BeamOptions {
            cells,
            subdivisions,
            start,
        };
        options
            .validate()
            .map_err(|e| D::Error::custom(format_args!("invalid BeamOptions: {e}")))?;
        Ok(options)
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
