//! Tracing hostile scenes with hostile options: `Ok` with finite photons, or an `Error`.
#![no_main]

mod common;

use arbitrary::Arbitrary;
use caustics::scene::{DirectionalLight, Scene};
use caustics::trace::{Acceleration, ElementTest, Normals, TraceOptions, trace_photons};
use glam::Vec3;
use libfuzzer_sys::fuzz_target;

#[derive(Arbitrary, Debug)]
struct Input {
    objects: Vec<common::RawObject>,
    direction: [f32; 3],
    irradiance: [f32; 3],
    photons: u16,
    seed: u64,
    jitter: bool,
    fresnel: bool,
    max_depth: u8,
    interpolated: bool,
    paper_test: bool,
    brute_force: bool,
    /// The default reflection roulette; else every reflection split, where the powers add up.
    roulette: bool,
}

fuzz_target!(|input: Input| {
    let mut scene = Scene::new();
    for raw in input.objects.iter().take(4) {
        if let Some(o) = raw.build() {
            scene.add_object(o);
        }
    }
    if let Ok(light) = DirectionalLight::new(Vec3::from_array(input.direction), Vec3::from_array(input.irradiance)) {
        scene.add_light(light);
    }
    let options = TraceOptions::default()
        .photons(usize::from(input.photons % 2048))
        .seed(input.seed)
        .jitter(input.jitter)
        .fresnel(input.fresnel)
        .max_depth(u32::from(input.max_depth % 32))
        .normals(if input.interpolated { Normals::Interpolated } else { Normals::Flat })
        .element_test(if input.paper_test { ElementTest::Paper } else { ElementTest::Watertight })
        .acceleration(if input.brute_force { Acceleration::BruteForce } else { Acceleration::Bvh })
        .reflection_roulette(if input.roulette { 0.5 } else { 0.0 });
    if let Ok((photons, stats)) = trace_photons(&scene, &options).map(caustics::trace::PhotonTrace::into_parts) {
        assert_eq!(photons.len(), stats.stored);
        assert!(stats.stored + stats.direct + stats.escaped + stats.too_deep + stats.absorbed == stats.emitted);
        for p in &photons {
            assert!(p.position.is_finite() && p.direction.is_finite() && p.power.is_finite(), "{p:?}");
            assert!(p.power.min_element() >= 0.0);
        }
        if input.roulette {
            // The roulette's choices balance the power on average only.
            return;
        }
        // Energy is never created.
        let stored: f64 = photons.iter().map(|p| f64::from(p.power.x)).sum();
        assert!(stored <= f64::from(stats.emitted_power.x) * (1.0 + 1e-4) + 1e-30);
        // Every fate's power adds up to the power emitted.
        let emitted = stats.emitted_power.as_dvec3();
        let accounted = stats.accounted_power().as_dvec3();
        assert!(((accounted - emitted).abs() - emitted * 1e-4).max_element() <= 1e-30, "{stats:?}");
    }
});
