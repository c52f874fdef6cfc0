//! The physics of the pipeline, checked against closed forms, brute force and conservation:
//! one test binary, so that the suite links once for all of them (each module was a file of its
//! own under `tests/`).

#[path = "../common/mod.rs"]
mod common;

mod acceleration;
mod analytic;
mod bake;
mod beams;
mod coherent;
mod conservation;
mod curved;
mod discs;
mod dispersion;
mod emission;
mod estimators;
mod flux;
mod lightmaps;
mod lights;
mod media;
mod mirrors;
mod normals;
mod offsets;
mod photon_map;
mod reflection;
mod water;
