//! Procedural surfaces and composites from hostile parameters: water (Fournier-Reeves trains,
//! Phillips seas, meshes at any time), height fields with any heights, replacing objects, reusable
//! bakes, and the composites with base textures. `Ok` with finite outputs, or an `Error`.
#![no_main]

use arbitrary::Arbitrary;
use caustics::bake::{BakeOptions, Baker, CausticTexture};
use caustics::photon_map::PhotonMap;
use caustics::scene::water::{Water, WaveTrain};
use caustics::scene::{Material, Scene, surfaces};
use glam::{Vec2, Vec3};
use libfuzzer_sys::fuzz_target;

#[derive(Arbitrary, Debug)]
struct Input {
    level: f32,
    depth: Option<f32>,
    trains: Vec<([f32; 2], f32, f32, f32)>,
    grid: (u8, u8),
    extent: [f32; 4],
    time: f32,
    wind: [f32; 2],
    wind_speed: f32,
    hs: f32,
    count: u16,
    seed: u64,
    heights: Vec<f32>,
    base: Vec<[f32; 3]>,
    ambient: [f32; 3],
}

fuzz_target!(|input: Input| {
    let (lo, hi) = (Vec2::new(input.extent[0], input.extent[1]), Vec2::new(input.extent[2], input.extent[3]));
    let (nx, ny) = (u32::from(input.grid.0 % 24), u32::from(input.grid.1 % 24));
    let trains = input.trains.iter().take(16).map(|(d, l, a, p)| WaveTrain::new(Vec2::from_array(*d), *l, *a, *p)).collect();
    if let Ok(water) = Water::new(input.level, input.depth, trains) {
        assert!(water.steepness() < Water::MAX_STEEPNESS);
        if let Ok(mesh) = water.mesh(nx, ny, lo, hi, input.time, Material::receiver()) {
            assert!(mesh.positions().iter().all(|p| p.is_finite()));
            assert!(mesh.normals().iter().all(|n| n.is_finite()));
        }
    }
    if let Ok(sea) = Water::phillips(input.level, Vec2::from_array(input.wind), input.wind_speed, input.hs, usize::from(input.count % 512), input.seed) {
        assert!(sea.trains().all(|t| t.wavelength.is_finite() && t.amplitude.is_finite()));
        let p = sea.position(Vec2::new(0.3, 0.7), 0.0);
        assert!(p.is_finite() || !input.level.is_finite());
    }
    let heights = input.heights.clone();
    let field = surfaces::height_field(nx, ny, lo, hi, |x, y| heights.get(((x.abs() + y.abs()) as usize) % heights.len().max(1)).copied().unwrap_or(0.0), Material::receiver());
    let mut scene = Scene::new();
    let Ok(floor) = surfaces::rectangle(lo, hi, 0.0, Material::receiver()) else { return };
    let id = scene.add_object(floor);
    if let Ok(f) = field {
        let old = scene.replace_object(id, f).expect("the id is the scene's");
        assert_eq!(old.elements().len(), 1);
    }
    let Ok(baker) = Baker::new(&scene, id, &BakeOptions::default().resolution(8, 8)) else { return };
    let mut tex = CausticTexture::black(id, 8, 8);
    baker.bake_into(&PhotonMap::default(), &mut tex).expect("an empty map bakes");
    let base = image::Rgb32FImage::from_fn(8, 8, |x, y| image::Rgb(input.base.get((x + 8 * y) as usize).copied().unwrap_or([0.5; 3])));
    if let Ok(sum) = tex.add_to_base(&base) {
        assert_eq!(sum.dimensions(), (8, 8));
    }
    if let Ok(lit) = tex.light_base(&base, Vec3::from_array(input.ambient)) {
        assert_eq!(lit.dimensions(), (8, 8));
    }
});
