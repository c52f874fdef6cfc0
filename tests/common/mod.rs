//! Scenes shared by the integration tests: the closed solids of the workspace's
//! `caustics-examples` (`examples/common/shapes.rs`).
#![allow(unused_imports)] // each test uses its own part

pub use caustics_examples::shapes::{cuboid, icosphere};
