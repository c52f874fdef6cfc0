//! Tracing hostile scenes as beams and baking them: `Ok` with finite beams whose power was
//! emitted, a texture that is finite, non-negative and integrates to the power that landed on
//! the floor's front; or an `Error`.
#![no_main]

mod common;

use arbitrary::Arbitrary;
use caustics::bake::{BakeOptions, Estimator, bake_texture};
use caustics::photon_map::PhotonMap;
use caustics::scene::{DirectionalLight, Material, Scene, surfaces};
use caustics::trace::{BeamOptions, Normals, TraceOptions, trace_beams};
use glam::{Vec2, Vec3};
use libfuzzer_sys::fuzz_target;

#[derive(Arbitrary, Debug)]
struct Input {
    /// Water over the floor: a height field of up to 16 x 16 cells with these heights.
    water: Option<(u8, u8, Vec<f32>, f32)>,
    objects: Vec<common::RawObject>,
    floor: [f32; 4],
    direction: [f32; 3],
    irradiance: [f32; 3],
    cells: u16,
    subdivisions: u8,
    fresnel: bool,
    max_depth: u8,
    interpolated: bool,
    width: u8,
    height: u8,
}

fuzz_target!(|input: Input| {
    let mut scene = Scene::new();
    if let Some((nx, ny, heights, ior)) = &input.water {
        let (nx, ny) = (u32::from(nx % 16) + 1, u32::from(ny % 16) + 1);
        let at = |x: f32, y: f32| {
            let i = ((x + 1.0) * 7.5).round().abs() as usize + 17 * ((y + 1.0) * 7.5).round().abs() as usize;
            heights.get(i % heights.len().max(1)).copied().unwrap_or(1.0)
        };
        let Ok(material) = Material::refractive(*ior) else { return };
        if let Ok(w) = surfaces::height_field(nx, ny, Vec2::splat(-1.0), Vec2::splat(1.0), at, material) {
            scene.add_object(w);
        }
    }
    for raw in input.objects.iter().take(2) {
        if let Some(o) = raw.build() {
            scene.add_object(o);
        }
    }
    let (lo, hi) = (Vec2::new(input.floor[0], input.floor[1]), Vec2::new(input.floor[2], input.floor[3]));
    let Ok(floor) = surfaces::rectangle(lo, hi, 0.0, Material::receiver()) else { return };
    let floor = scene.add_object(floor);
    if let Ok(light) = DirectionalLight::new(Vec3::from_array(input.direction), Vec3::from_array(input.irradiance)) {
        scene.add_light(light);
    }
    // Bounded so that a run stays fast: at most 512 cells of 2 x 4^4 pieces each (the budget
    // itself is tested in the crate, at smaller caps).
    let beams = BeamOptions::default()
        .cells(usize::from(input.cells % 512))
        .subdivisions(u32::from(input.subdivisions % 5));
    let options = TraceOptions::default()
        .fresnel(input.fresnel)
        .max_depth(u32::from(input.max_depth % 32))
        .normals(if input.interpolated { Normals::Interpolated } else { Normals::Flat });
    let Ok(traced) = trace_beams(&scene, &options, &beams) else { return };
    let finite = |v: Vec3| v.is_finite() && v.min_element() >= 0.0;
    for b in &traced.beams {
        assert!(b.corners.iter().all(|c| c.is_finite()) && b.direction.is_finite(), "{b:?}");
        assert!(finite(b.power), "{b:?}");
    }
    for p in &traced.photons {
        assert!(p.position.is_finite() && p.direction.is_finite() && finite(p.power), "{p:?}");
    }
    // Energy is never created.
    let stored: f64 = traced.beams.iter().map(|b| f64::from(b.power.x)).sum::<f64>()
        + traced.photons.iter().map(|p| f64::from(p.power.x)).sum::<f64>();
    let emitted = f64::from(traced.stats.emitted_power.x);
    assert!(stored <= emitted * (1.0 + 1e-4) + 1e-30, "stored {stored} of {emitted}");
    // What lands on the floor's front (it faces +z); light arriving from below is stored but
    // not baked.
    let on_floor: f64 = traced.beams.iter().filter(|b| b.object == floor && b.direction.z < 0.0).map(|b| f64::from(b.power.x)).sum::<f64>()
        + traced.photons.iter().filter(|p| p.object == floor && p.direction.z < 0.0).map(|p| f64::from(p.power.x)).sum::<f64>();
    let Ok(map) = PhotonMap::build_beams(traced) else { return };
    let (w, h) = (u32::from(input.width % 24) + 1, u32::from(input.height % 24) + 1);
    let bake = BakeOptions::default().resolution(w, h).estimator(Estimator::Beams);
    let Ok(texture) = bake_texture(&scene, floor, &map, &bake) else { return };
    assert!(texture.image().as_raw().iter().all(|v| v.is_finite() && *v >= 0.0));
    // The floor is the whole texture: its radiance (E / pi) times the texel area sums to the flux.
    let area = f64::from(hi.x - lo.x) * f64::from(hi.y - lo.y) / f64::from(w * h);
    let flux: f64 = texture.image().pixels().map(|p| f64::from(p.0[0])).sum::<f64>() * area * std::f64::consts::PI;
    if area.is_finite() && on_floor.is_finite() && flux.is_finite() {
        assert!((flux - on_floor).abs() <= 1e-3 * on_floor.max(flux) + 1e-30, "baked {flux} of {on_floor} landed");
    }
});
