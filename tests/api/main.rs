//! The API's promises: errors for bad input, hostile inputs refused, progress and cancellation,
//! the same bits at any thread count, the up axis, the scene loaders (features `obj`, `gltf`)
//! and EXR output (feature `exr`). One test binary, so that the suite links once for all of them.

#[path = "../common/mod.rs"]
mod common;

mod determinism;
mod errors;
mod exr;
mod hostile;
mod load;
mod progress;
mod up_axis;
