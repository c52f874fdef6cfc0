//! A game engine's glam (0.30, bevy 0.17's and 0.18's) passed straight into the API through
//! mint: the values it builds, and a whole trace and bake, are the same bits as with the crate's
//! own glam 0.34.

use caustics::bake::{BakeOptions, bake_texture};
use caustics::brdf::Lambertian;
use caustics::mint;
use caustics::photon_map::PhotonMap;
use caustics::scene::water::{Water, WaveTrain};
use caustics::scene::{
    Aabb, Conductor, DirectionalLight, Material, Object, PointLight, Refractive, Scene, SpotLight,
    surfaces, textures,
};
use caustics::trace::{TraceOptions, trace_photons};
use glam::{Vec2, Vec3};
use glam_030 as engine;

/// An engine vector as the API takes it.
fn m3(v: engine::Vec3) -> mint::Vector3<f32> {
    mint::Vector3::from(v)
}

fn m2(v: engine::Vec2) -> mint::Vector2<f32> {
    mint::Vector2::from(v)
}

/// A result back in the engine's glam.
fn back(v: Vec3) -> engine::Vec3 {
    engine::Vec3::from(mint::Vector3::<f32>::from(v))
}

#[test]
fn lights_take_engine_vectors() {
    let d = engine::Vec3::new(0.2, -0.1, -1.0);
    let sun = DirectionalLight::new(m3(d), m3(engine::Vec3::splat(1000.0))).unwrap();
    let native = DirectionalLight::new(Vec3::new(0.2, -0.1, -1.0), Vec3::splat(1000.0)).unwrap();
    assert_eq!(sun, native);
    assert_eq!(back(sun.direction()), d.normalize());

    let p = engine::Vec3::new(0.5, 0.0, 3.0);
    let lamp = PointLight::new(m3(p), m3(engine::Vec3::splat(50.0))).unwrap();
    assert_eq!(
        lamp,
        PointLight::new(Vec3::new(0.5, 0.0, 3.0), Vec3::splat(50.0)).unwrap()
    );

    let spot = SpotLight::new(
        m3(p),
        m3(engine::Vec3::NEG_Z),
        m3(engine::Vec3::ONE),
        0.3,
        0.4,
    );
    let spot = spot.unwrap();
    let native = SpotLight::new(Vec3::new(0.5, 0.0, 3.0), Vec3::NEG_Z, Vec3::ONE, 0.3, 0.4);
    assert_eq!(spot, native.unwrap());
    assert_eq!(spot.falloff(m3(engine::Vec3::NEG_Z)), 1.0);

    // Bad input through mint is the same error as through glam.
    let zero = DirectionalLight::new(m3(engine::Vec3::ZERO), m3(engine::Vec3::ONE));
    assert!(matches!(
        zero,
        Err(caustics::Error::InvalidLightDirection { .. })
    ));
}

#[test]
fn materials_take_engine_colours() {
    let sigma = engine::Vec3::new(0.45, 0.07, 0.02);
    let water = Refractive::new(1.33)
        .unwrap()
        .with_absorption(m3(sigma))
        .unwrap()
        .with_transmittance(m3(engine::Vec3::new(0.9, 1.0, 1.0)))
        .unwrap();
    assert_eq!(back(water.absorption()), sigma);
    let gold = Conductor::new(
        m3(engine::Vec3::new(0.18, 0.42, 1.37)),
        m3(engine::Vec3::new(3.42, 2.35, 1.77)),
    )
    .unwrap();
    assert_eq!(
        gold,
        Conductor::new(Vec3::new(0.18, 0.42, 1.37), Vec3::new(3.42, 2.35, 1.77)).unwrap()
    );
    let grey = Lambertian::new(m3(engine::Vec3::splat(0.5)));
    assert_eq!(grey.albedo, Vec3::splat(0.5));
    let tiles = textures::tiles(
        16,
        16,
        2,
        0.1,
        m3(engine::Vec3::new(0.3, 0.6, 0.7)),
        m3(engine::Vec3::splat(0.8)),
    );
    assert_eq!(tiles.get_pixel(4, 4).0, [0.3, 0.6, 0.7]);
}

#[test]
fn objects_take_lists_of_engine_vectors() {
    let corners = [
        engine::Vec3::new(0.0, 0.0, 0.0),
        engine::Vec3::new(1.0, 0.0, 0.0),
        engine::Vec3::new(1.0, 1.0, 0.2),
        engine::Vec3::new(0.0, 1.0, 0.2),
    ];
    let positions: Vec<mint::Vector3<f32>> = corners.iter().map(|&p| m3(p)).collect();
    let quad = Object::new(positions, [[0u32, 1, 2, 3]], Material::receiver())
        .unwrap()
        .with_normals(corners.iter().map(|_| m3(engine::Vec3::Z)))
        .unwrap()
        .with_colours(vec![m3(engine::Vec3::ONE); 4])
        .unwrap();
    let native_corners: Vec<Vec3> = corners
        .iter()
        .map(|p| Vec3::from_array(p.to_array()))
        .collect();
    let native = Object::new(
        native_corners.clone(),
        [[0u32, 1, 2, 3]],
        Material::receiver(),
    )
    .unwrap()
    .with_normals(vec![Vec3::Z; 4])
    .unwrap();
    assert_eq!(quad.positions(), native.positions());
    assert_eq!(quad.normals(), native.normals());
    assert_eq!(quad.elements()[0].normal(), native.elements()[0].normal());
    let at = m3(engine::Vec3::new(0.5, 0.5, 0.1));
    assert_eq!(quad.interpolated_normal(0, at), Vec3::Z);
    let bounds = Aabb::from_points(corners.iter().map(|&p| m3(p)));
    assert_eq!(bounds, Aabb::from_points(native_corners.iter().copied()));
    assert_eq!(
        bounds.grow(m3(engine::Vec3::splat(2.0))).max,
        Vec3::splat(2.0)
    );

    // A list of the wrong length is the same error as with glam's vectors.
    let short = native.clone().with_normals(vec![m3(engine::Vec3::Z); 3]);
    assert!(matches!(
        short,
        Err(caustics::Error::AttributeCount {
            got: 3,
            expected: 4,
            ..
        })
    ));
}

#[test]
fn surfaces_and_water_take_engine_vectors() {
    let (lo, hi) = (engine::Vec2::splat(-1.0), engine::Vec2::splat(1.0));
    let rect = surfaces::rectangle(m2(lo), m2(hi), 0.5, Material::receiver()).unwrap();
    let native = surfaces::rectangle(Vec2::splat(-1.0), Vec2::ONE, 0.5, Material::receiver());
    assert_eq!(rect.positions(), native.unwrap().positions());

    let height = |x: f32, y: f32| 1.0 + 0.1 * (3.0 * x + y).sin();
    let field = surfaces::height_field(8, 8, m2(lo), m2(hi), height, Material::receiver());
    let native =
        surfaces::height_field(8, 8, Vec2::NEG_ONE, Vec2::ONE, height, Material::receiver());
    assert_eq!(field.unwrap().positions(), native.unwrap().positions());

    // The grid's closure may return the engine's vectors too.
    let place = |p: Vec2| m3(engine::Vec3::new(p.x, p.y, 0.25 * p.x * p.y));
    let grid = surfaces::grid(4, 4, m2(lo), m2(hi), place, Material::receiver()).unwrap();
    let native = surfaces::grid(
        4,
        4,
        Vec2::NEG_ONE,
        Vec2::ONE,
        |p| p.extend(0.25 * p.x * p.y),
        Material::receiver(),
    );
    assert_eq!(grid.positions(), native.unwrap().positions());

    let train = WaveTrain::new(m2(engine::Vec2::new(1.0, 0.3)), 2.0, 0.05, 0.0);
    assert_eq!(train, WaveTrain::new(Vec2::new(1.0, 0.3), 2.0, 0.05, 0.0));
    let water = Water::new(1.0, Some(2.0), vec![train]).unwrap();
    let p0 = engine::Vec2::new(0.3, -0.2);
    assert_eq!(
        water.position(m2(p0), 0.5),
        water.position(Vec2::new(0.3, -0.2), 0.5)
    );
    assert_eq!(
        water.normal(m2(p0), 0.5),
        water.normal(Vec2::new(0.3, -0.2), 0.5)
    );
    let mesh = water.mesh(
        4,
        4,
        m2(lo),
        m2(hi),
        0.5,
        Material::refractive(1.33).unwrap(),
    );
    let native = water.mesh(
        4,
        4,
        Vec2::NEG_ONE,
        Vec2::ONE,
        0.5,
        Material::refractive(1.33).unwrap(),
    );
    assert_eq!(mesh.unwrap().normals(), native.unwrap().normals());
    let sea = Water::phillips(1.0, m2(engine::Vec2::X), 5.0, 0.1, 8, 7).unwrap();
    let native = Water::phillips(1.0, Vec2::X, 5.0, 0.1, 8, 7).unwrap();
    assert_eq!(sea.trains().count(), native.trains().count());
    assert_eq!(
        sea.position(Vec2::ZERO, 1.0),
        native.position(Vec2::ZERO, 1.0)
    );
}

/// Water over a floor under a tilted sun, every vector given by `v3` and `v2`.
fn pool(
    v3: impl Fn(f32, f32, f32) -> Scene3,
    v2: impl Fn(f32, f32) -> Scene2,
) -> (Scene, caustics::scene::ObjectId) {
    let mut scene = Scene::new();
    let (lo, hi) = (v2(-1.0, -1.0), v2(1.0, 1.0));
    let water = surfaces::height_field(
        16,
        16,
        lo.clone(),
        hi.clone(),
        |x, y| 1.0 + 0.05 * (4.0 * x + 2.0 * y).sin(),
        Material::refractive(1.33).unwrap(),
    )
    .unwrap();
    scene.add_object(water);
    let floor = scene.add_object(surfaces::rectangle(lo, hi, 0.0, Material::receiver()).unwrap());
    scene.add_light(DirectionalLight::new(v3(0.1, 0.05, -1.0), v3(1000.0, 900.0, 800.0)).unwrap());
    scene.add_light(PointLight::new(v3(0.0, 0.0, 4.0), v3(40.0, 40.0, 40.0)).unwrap());
    (scene, floor)
}

/// A vector of either glam, as the API takes it.
#[derive(Clone)]
enum Scene3 {
    Native(Vec3),
    Engine(mint::Vector3<f32>),
}

impl From<Scene3> for Vec3 {
    fn from(v: Scene3) -> Self {
        match v {
            Scene3::Native(v) => v,
            Scene3::Engine(v) => v.into(),
        }
    }
}

#[derive(Clone)]
enum Scene2 {
    Native(Vec2),
    Engine(mint::Vector2<f32>),
}

impl From<Scene2> for Vec2 {
    fn from(v: Scene2) -> Self {
        match v {
            Scene2::Native(v) => v,
            Scene2::Engine(v) => v.into(),
        }
    }
}

#[test]
fn a_scene_of_engine_vectors_traces_and_bakes_the_same_bits() {
    let (native, floor) = pool(
        |x, y, z| Scene3::Native(Vec3::new(x, y, z)),
        |x, y| Scene2::Native(Vec2::new(x, y)),
    );
    let (engine_scene, engine_floor) = pool(
        |x, y, z| Scene3::Engine(m3(engine::Vec3::new(x, y, z))),
        |x, y| Scene2::Engine(m2(engine::Vec2::new(x, y))),
    );
    let trace = TraceOptions::default().photons(20_000);
    let a = trace_photons(&native, &trace).unwrap().photons;
    let b = trace_photons(&engine_scene, &trace).unwrap().photons;
    assert!(!a.is_empty());
    assert_eq!(a, b);
    let (ma, mb) = (PhotonMap::build(a).unwrap(), PhotonMap::build(b).unwrap());

    // The map's queries take the engine's points.
    let q = engine::Vec3::new(0.1, 0.2, 0.0);
    let native_q = Vec3::new(0.1, 0.2, 0.0);
    let (near, r) = mb.nearest(m3(q), 8);
    let (near_native, r_native) = ma.nearest(native_q, 8);
    assert_eq!(r, r_native);
    assert_eq!(near.len(), 8);
    assert_eq!(near, near_native);
    assert_eq!(mb.within(m3(q), r), ma.within(native_q, r));
    let (on, _) = mb.nearest_on(engine_floor, m3(q), 8, 1.0);
    assert_eq!(on, ma.nearest_on(floor, native_q, 8, 1.0).0);

    let bake = BakeOptions::default().resolution(16, 16);
    let ta = bake_texture(&native, floor, &ma, &bake).unwrap();
    let tb = bake_texture(&engine_scene, engine_floor, &mb, &bake).unwrap();
    assert_eq!(ta.image().as_raw(), tb.image().as_raw());
    assert!(ta.texel(8, 8).x > 0.0);

    // And the texture lit by an engine's ambient colour.
    let base = caustics::scene::textures::tiles(16, 16, 2, 0.1, Vec3::splat(0.5), Vec3::ONE);
    let lit = tb.light_base(&base, m3(engine::Vec3::splat(2.0))).unwrap();
    assert_eq!(lit, ta.light_base(&base, Vec3::splat(2.0)).unwrap());
}
