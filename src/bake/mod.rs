//! Baking: density estimation of the photon map into one texture per receiver.
//!
//! Last stage of `scene -> trace -> photon_map -> bake`.

mod baker;
mod deposit;
mod energy;
mod estimate;
mod gather;
mod options;
mod scatter;
#[cfg(feature = "serde")]
mod serial;
mod texture;

pub use baker::{Baker, bake_texture};
pub use options::{BakeOptions, Estimator};
pub use texture::{CausticTexture, ToneMap, tone_map};
