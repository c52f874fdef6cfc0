//! Serde for [`TraceOptions`] (the `serde` feature): every setting, by the names of its
//! builder methods; missing settings take their defaults, unknown ones are an error, and the
//! options read are validated as a trace validates them.
//!
//! A [`Progress`](crate::progress::Progress) is a live handle shared with another thread, not a
//! setting: options holding one are not written (a serde error says so), and options read hold
//! none.

use serde::ser::Error as _;
use serde::{Deserialize, Serialize, Serializer};

use super::intersect::ElementTest;
use super::options::{Acceleration, BeamStart, Normals, TraceOptions};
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
    beam_subdivisions: u32,
    beam_start: BeamStart,
    spectral_bands: u32,
    reflections: u32,
}

impl Default for Settings {
    fn default() -> Self {
        Self::of(&TraceOptions::default())
    }
}

settings_record!(TraceOptions<'_> {
    photons,
    seed,
    jitter,
    fresnel,
    max_depth,
    acceleration,
    normals,
    element_test,
    beam_subdivisions,
    beam_start,
    spectral_bands,
    reflections,
} live { progress });

impl Serialize for TraceOptions<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        if self.progress.is_some() {
            return Err(S::Error::custom(
                "TraceOptions: a Progress is a live handle, not a setting, and is not \
                 serialized: write the options before attaching it",
            ));
        }
        Settings::of(self).serialize(serializer)
    }
}

#[cfg(test)]
mod tests {
    use serde::Deserialize;
    use serde::de::value::{Error, MapDeserializer};

    use super::TraceOptions;

    fn read(max_depth: u32) -> Result<TraceOptions<'static>, Error> {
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
