//! Scene construction from raw vertices and indices: `Ok` with finite planes, or an `Error`.
#![no_main]

mod common;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|raw: common::RawObject| {
    if let Some(object) = raw.build() {
        common::check_object(&object);
        if let Some(m) = object.surface_mapping() {
            for uv in [glam::Vec2::ZERO, glam::Vec2::splat(0.5), glam::Vec2::ONE, glam::Vec2::new(0.3, 0.9)] {
                if let Some(p) = m.surface_point(uv) {
                    assert!(p.position.is_finite() && p.normal.is_finite());
                }
            }
        }
        for e in 0..object.elements().len() {
            let c = object.positions()[object.element_vertices(e)[0] as usize];
            assert!(object.interpolated_normal(e, c).is_finite());
        }
    }
});
