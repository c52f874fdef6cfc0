//! The oracle tests of the accelerators and the element tests, inside the crate since the
//! structures they check are private: every accelerator against brute force, bit for bit; the
//! paper's element test against independent ones; the watertight test on closed meshes; the
//! beam trace's budget, its pieces of wide rows and its progress; the memoised first events of
//! every material.

mod accelerator_fields;
mod accelerators;
mod beam_limits;
mod beam_progress;
mod first_events;
mod intersection;
mod reflection_reach;
mod twisted;
mod watertight;
