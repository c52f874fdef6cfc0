//! Baking through a hostile user `SurfaceMapping` (points off the surface, normals of any
//! length, NaN and infinite coordinates and areas, coordinates outside the texture) with every
//! estimator: `Ok` with a finite, non-negative texture, or an `Error`; never a panic.
#![no_main]

use std::sync::Arc;

use arbitrary::Arbitrary;
use caustics::bake::{BakeOptions, Estimator, bake_texture};
use caustics::photon_map::PhotonMap;
use caustics::scene::{DirectionalLight, ExtentsMapping, Material, Scene, SurfaceMapping, SurfacePoint, surfaces};
use caustics::trace::{BeamOptions, TraceOptions, trace_beams, trace_photons};
use glam::{Vec2, Vec3};
use libfuzzer_sys::fuzz_target;

/// What the mapping does, texel by texel: the floor's own mapping, bent by these values.
#[derive(Arbitrary, Clone, Debug)]
struct Hostile {
    /// Values the mapping returns in turn (hashed by the coordinates asked for).
    values: Vec<f32>,
    /// Per query kind: 0 the true answer, 1 a value from `values`, 2 `None`.
    point: u8,
    normal: u8,
    element: u8,
    inverse: u8,
    area: u8,
}

#[derive(Debug)]
struct Mapping {
    inner: ExtentsMapping,
    hostile: Hostile,
}

impl Mapping {
    fn value(&self, at: f32, salt: u32) -> f32 {
        let v = &self.hostile.values;
        if v.is_empty() {
            return 0.0;
        }
        let i = (at.to_bits() ^ salt.wrapping_mul(0x9e37_79b9)) as usize % v.len();
        v[i]
    }
}

impl SurfaceMapping for Mapping {
    fn surface_point(&self, uv: Vec2) -> Option<SurfacePoint> {
        let mut sp = self.inner.surface_point(uv)?;
        let key = uv.x + 3.0 * uv.y;
        match self.hostile.point % 3 {
            1 => sp.position = Vec3::new(self.value(key, 1), self.value(key, 2), self.value(key, 3)),
            2 if self.value(key, 4) > 0.0 => return None,
            _ => {}
        }
        if self.hostile.normal % 2 == 1 {
            sp.normal = Vec3::new(self.value(key, 5), self.value(key, 6), self.value(key, 7));
        }
        if self.hostile.element % 2 == 1 {
            sp.element = self.value(key, 8).to_bits();
        }
        Some(sp)
    }

    fn texture_coordinates(&self, point: Vec3, element: u32) -> Option<Vec2> {
        let key = point.x + 5.0 * point.y;
        match self.hostile.inverse % 3 {
            1 => Some(Vec2::new(self.value(key, 9), self.value(key, 10))),
            2 => None,
            _ => self.inner.texture_coordinates(point, element),
        }
    }

    fn area_per_uv(&self, point: &SurfacePoint) -> Option<f32> {
        match self.hostile.area % 3 {
            1 => Some(self.value(point.position.x, 11)),
            2 => None,
            _ => self.inner.area_per_uv(point),
        }
    }
}

#[derive(Arbitrary, Debug)]
struct Input {
    hostile: Hostile,
    estimator: u8,
    beams: bool,
    width: u8,
    height: u8,
    conserve: Option<bool>,
}

fuzz_target!(|input: Input| {
    let mut scene = Scene::new();
    let (lo, hi) = (Vec2::splat(-1.0), Vec2::splat(1.0));
    let wavy = surfaces::height_field(8, 8, lo, hi, |x, y| 1.0 + 0.05 * (4.0 * x).sin() * (3.0 * y).cos(), Material::refractive(1.33).unwrap()).unwrap();
    scene.add_object(wavy);
    let floor = surfaces::rectangle(Vec2::splat(-1.5), Vec2::splat(1.5), 0.0, Material::receiver()).unwrap();
    let mapping = Mapping { inner: ExtentsMapping::new(&floor), hostile: input.hostile.clone() };
    let floor = scene.add_object(floor.with_mapping(Arc::new(mapping)));
    scene.add_light(DirectionalLight::new(Vec3::new(0.2, 0.1, -1.0), Vec3::splat(100.0)).unwrap());
    let options = TraceOptions::default().photons(600);
    let map = if input.beams {
        PhotonMap::build_beams(trace_beams(&scene, &options, &BeamOptions::default()).unwrap()).unwrap()
    } else {
        PhotonMap::build(trace_photons(&scene, &options).unwrap().photons).unwrap()
    };
    let estimator = [
        Estimator::Auto,
        Estimator::Paper,
        Estimator::BoundaryCorrected,
        Estimator::Splat,
        Estimator::Footprint,
        Estimator::Beams,
    ][usize::from(input.estimator % 6)];
    let mut bake = BakeOptions::default()
        .resolution(u32::from(input.width % 24) + 1, u32::from(input.height % 24) + 1)
        .estimator(estimator);
    if let Some(c) = input.conserve {
        bake = bake.conserve_energy(c);
    }
    if let Ok(texture) = bake_texture(&scene, floor, &map, &bake) {
        assert!(texture.image().as_raw().iter().all(|v| v.is_finite() && *v >= 0.0), "{estimator:?}");
    }
});
