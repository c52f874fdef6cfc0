//! The options, lights and materials written to JSON and read back: the same values (bit for
//! bit), the records' form, the defaults of missing settings, and every invalid value refused
//! with a serde error naming it, as the constructors refuse it.

use caustics::bake::{BakeOptions, Estimator};
use caustics::brdf::{Brdf, Irradiance, Lambertian, PaperCosine};
use caustics::scene::{
    Conductor, DirectionalLight, Dispersion, Light, Material, PointLight, Receiver, Refractive,
    SpotLight,
};
use caustics::trace::{Acceleration, BeamOptions, BeamStart, ElementTest, Normals, TraceOptions};
use glam::Vec3;
use serde::Serialize;
use serde::de::DeserializeOwned;

fn round_trip<T: Serialize + DeserializeOwned>(value: &T) -> T {
    let json = serde_json::to_string(value).unwrap();
    serde_json::from_str(&json).unwrap_or_else(|e| panic!("{json} does not read back: {e}"))
}

/// The message of reading `json` as a `T`, which must fail.
fn refused<T: DeserializeOwned + std::fmt::Debug>(json: &str) -> String {
    match serde_json::from_str::<T>(json) {
        Ok(v) => panic!("{json} was read as {v:?}"),
        Err(e) => e.to_string(),
    }
}

fn assert_mentions(message: &str, words: &[&str]) {
    for w in words {
        assert!(message.contains(w), "{message:?} does not mention {w:?}");
    }
}

#[test]
fn trace_options_round_trip_and_default_what_is_missing() {
    let options = TraceOptions::default()
        .photons(250_000)
        .seed(7)
        .jitter(false)
        .fresnel(false)
        .max_depth(9)
        .acceleration(Acceleration::PerLight)
        .normals(Normals::Interpolated)
        .element_test(ElementTest::Paper)
        .spectral_bands(24)
        .reflections(2);
    assert_eq!(round_trip(&options), options);
    let json = serde_json::to_value(options).unwrap();
    assert_eq!(json["acceleration"], "PerLight");
    assert_eq!(json["element_test"], "Paper");
    assert_eq!(json["photons"], 250_000);

    let read: TraceOptions =
        serde_json::from_str(r#"{"photons": 5000, "normals": "Interpolated"}"#).unwrap();
    assert_eq!(
        read,
        TraceOptions::default()
            .photons(5000)
            .normals(Normals::Interpolated)
    );
    assert_eq!(
        serde_json::from_str::<TraceOptions>("{}").unwrap(),
        TraceOptions::default()
    );
}

#[test]
fn beam_options_round_trip_and_refuse_invalid_settings() {
    let beams = BeamOptions::default()
        .cells(20_000)
        .subdivisions(5)
        .start(BeamStart::Cells);
    assert_eq!(round_trip(&beams), beams);
    let json = serde_json::to_value(beams).unwrap();
    assert_eq!(json["cells"], 20_000);
    assert_eq!(json["start"], "Cells");
    assert_eq!(
        serde_json::from_str::<BeamOptions>(r#"{"subdivisions": 2}"#).unwrap(),
        BeamOptions::default().subdivisions(2)
    );
    assert_mentions(
        &refused::<BeamOptions>(r#"{"subdivisions": 9}"#),
        &["BeamOptions", "subdivisions"],
    );
    assert_mentions(
        &refused::<BeamOptions>(r#"{"cells": 0}"#),
        &["BeamOptions", "cells"],
    );
    assert_mentions(
        &refused::<BeamOptions>(r#"{"photons": 10}"#),
        &["unknown field", "photons"],
    );
}

#[test]
fn trace_options_refuse_invalid_settings() {
    assert_mentions(
        &refused::<TraceOptions>(r#"{"photons": 0}"#),
        &["TraceOptions", "photon count"],
    );
    assert_mentions(
        &refused::<TraceOptions>(r#"{"spectral_bands": 0}"#),
        &["spectral_bands"],
    );
    assert_mentions(
        &refused::<TraceOptions>(r#"{"reflections": 9}"#),
        &["reflections"],
    );
    assert_mentions(
        &refused::<TraceOptions>(r#"{"max_depth": 0}"#),
        &["max_depth"],
    );
    assert_mentions(
        &refused::<TraceOptions>(r#"{"beam_subdivisions": 3}"#),
        &["unknown field", "beam_subdivisions"],
    );
    assert_mentions(
        &refused::<TraceOptions>(r#"{"photon": 10}"#),
        &["unknown field", "photon"],
    );
    assert_mentions(
        &refused::<TraceOptions>(r#"{"acceleration": "Fast"}"#),
        &["Fast"],
    );
}

#[test]
fn bake_options_round_trip_and_leave_out_the_automatic_settings() {
    let options = BakeOptions::default()
        .resolution(512, 128)
        .neighbours(32)
        .attenuation(1.5)
        .min_photons(4)
        .max_radius(0.25)
        .estimator(Estimator::BoundaryCorrected)
        .splat_radius(0.125)
        .coherent(false)
        .footprint_blur(1.5)
        .conserve_energy(false);
    assert_eq!(round_trip(&options), options);
    let automatic = serde_json::to_value(BakeOptions::default()).unwrap();
    for key in [
        "min_photons",
        "max_radius",
        "splat_radius",
        "conserve_energy",
    ] {
        assert!(
            automatic.get(key).is_none(),
            "{key} written while automatic: {automatic}"
        );
    }
    assert_eq!(automatic["estimator"], "Auto");
    assert_eq!(round_trip(&BakeOptions::default()), BakeOptions::default());
    for e in [
        Estimator::Auto,
        Estimator::Paper,
        Estimator::BoundaryCorrected,
        Estimator::Splat,
        Estimator::Footprint,
        Estimator::Beams,
    ] {
        assert_eq!(serde_json::to_value(e).unwrap(), e.name());
        assert_eq!(round_trip(&e), e);
    }
    let read: BakeOptions =
        serde_json::from_str(r#"{"width": 64, "height": 32, "estimator": "Beams"}"#).unwrap();
    assert_eq!(
        read,
        BakeOptions::default()
            .resolution(64, 32)
            .estimator(Estimator::Beams)
    );
}

#[test]
fn bake_options_refuse_invalid_settings() {
    assert_mentions(
        &refused::<BakeOptions>(r#"{"width": 0}"#),
        &["BakeOptions", "resolution 0x256"],
    );
    assert_mentions(
        &refused::<BakeOptions>(r#"{"width": 10000, "height": 10000}"#),
        &["texels"],
    );
    assert_mentions(
        &refused::<BakeOptions>(r#"{"neighbours": 0}"#),
        &["neighbours"],
    );
    assert_mentions(
        &refused::<BakeOptions>(r#"{"attenuation": -1.0}"#),
        &["attenuation"],
    );
    assert_mentions(
        &refused::<BakeOptions>(r#"{"max_radius": 0.0}"#),
        &["max_radius"],
    );
    assert_mentions(
        &refused::<BakeOptions>(r#"{"splat_radius": -2.0}"#),
        &["splat_radius"],
    );
    assert_mentions(
        &refused::<BakeOptions>(r#"{"footprint_blur": 4.0}"#),
        &["footprint_blur"],
    );
    assert_mentions(
        &refused::<BakeOptions>(r#"{"min_photons": 17}"#),
        &["min_photons"],
    );
    // Too large for an f32: read as infinity, then refused.
    assert_mentions(
        &refused::<BakeOptions>(r#"{"attenuation": 1e39}"#),
        &["attenuation"],
    );
    assert_mentions(
        &refused::<BakeOptions>(r#"{"estimator": "Best"}"#),
        &["Best"],
    );
}

#[test]
fn lights_round_trip_bit_for_bit() {
    let sun = DirectionalLight::new(Vec3::new(0.3, -0.2, -1.0), Vec3::new(1000.0, 950.0, 900.0))
        .unwrap()
        .with_angular_diameter(DirectionalLight::SUN_ANGULAR_DIAMETER)
        .unwrap()
        .with_disc_directions(64)
        .unwrap();
    assert_eq!(round_trip(&sun), sun);
    let lamp = PointLight::new(Vec3::new(0.5, 1.0, 3.0), Vec3::splat(40.0)).unwrap();
    assert_eq!(round_trip(&lamp), lamp);
    let spot = SpotLight::new(
        Vec3::Z * 3.0,
        Vec3::new(0.1, 0.2, -1.0),
        Vec3::ONE,
        0.3,
        0.4,
    )
    .unwrap();
    assert_eq!(round_trip(&spot), spot);
    for light in [Light::from(sun), Light::from(lamp), Light::from(spot)] {
        assert_eq!(round_trip(&light), light);
    }
    // Directions the constructor normalised are read back with their bits, whatever they are.
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0
    };
    for _ in 0..2000 {
        let d = Vec3::new(next(), next(), next());
        if d.length() < 1e-3 {
            continue;
        }
        let sun = DirectionalLight::new(d, Vec3::ONE).unwrap();
        assert_eq!(round_trip(&sun).direction(), sun.direction(), "{d}");
        let spot = SpotLight::new(Vec3::ZERO, d, Vec3::ONE, 0.2, 0.5).unwrap();
        assert_eq!(round_trip(&spot).direction(), spot.direction(), "{d}");
    }
}

#[test]
fn lights_read_from_json_are_built_by_their_constructors() {
    let json = r#"{"Directional": {"direction": [0.0, 0.0, -2.0], "irradiance": [1000.0, 1000.0, 1000.0]}}"#;
    let light: Light = serde_json::from_str(json).unwrap();
    assert_eq!(
        light,
        Light::from(DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(1000.0)).unwrap())
    );
    let written = serde_json::to_value(light).unwrap();
    assert_eq!(
        written["Directional"]["direction"],
        serde_json::json!([0.0, 0.0, -1.0])
    );
    assert_eq!(written["Directional"]["angular_diameter"], 0.0);

    let bad = r#"{"direction": [0.0, 0.0, -1.0], "irradiance": [1000.0, -1.0, 1000.0]}"#;
    assert_mentions(
        &refused::<DirectionalLight>(bad),
        &["DirectionalLight", "irradiance", "-1.0"],
    );
    let zero = r#"{"direction": [0.0, 0.0, 0.0], "irradiance": [1.0, 1.0, 1.0]}"#;
    assert_mentions(&refused::<DirectionalLight>(zero), &["light direction"]);
    let wide = r#"{"direction": [0.0, 0.0, -1.0], "irradiance": [1.0, 1.0, 1.0], "angular_diameter": 2.0}"#;
    assert_mentions(&refused::<DirectionalLight>(wide), &["angular_diameter"]);
    let none =
        r#"{"direction": [0.0, 0.0, -1.0], "irradiance": [1.0, 1.0, 1.0], "disc_directions": 0}"#;
    assert_mentions(&refused::<DirectionalLight>(none), &["disc_directions"]);
    for many in ["4097", "100000", "4294967295"] {
        let json = format!(
            r#"{{"direction": [0.0, 0.0, -1.0], "irradiance": [1.0, 1.0, 1.0], "disc_directions": {many}}}"#
        );
        assert_mentions(
            &refused::<DirectionalLight>(&json),
            &["disc_directions", many, "MAX_DISC_DIRECTIONS"],
        );
    }
    let most = format!(
        r#"{{"direction": [0.0, 0.0, -1.0], "irradiance": [1.0, 1.0, 1.0], "disc_directions": {}}}"#,
        DirectionalLight::MAX_DISC_DIRECTIONS
    );
    let read: DirectionalLight = serde_json::from_str(&most).unwrap();
    assert_eq!(
        read.disc_directions(),
        DirectionalLight::MAX_DISC_DIRECTIONS
    );
    let far = r#"{"position": [1e39, 0.0, 0.0], "intensity": [1.0, 1.0, 1.0]}"#;
    assert_mentions(
        &refused::<PointLight>(far),
        &["PointLight", "light position"],
    );
    let cone = r#"{"position": [0.0, 0.0, 1.0], "direction": [0.0, 0.0, -1.0], "intensity": [1.0, 1.0, 1.0], "inner_angle": 0.5, "outer_angle": 0.4}"#;
    assert_mentions(&refused::<SpotLight>(cone), &["SpotLight", "cone angles"]);
    let typo = r#"{"position": [0.0, 0.0, 1.0], "intensty": [1.0, 1.0, 1.0]}"#;
    assert_mentions(&refused::<PointLight>(typo), &["unknown field", "intensty"]);
    assert_mentions(&refused::<Light>(r#"{"Area": {}}"#), &["Area"]);
}

/// A material's JSON after a round trip: materials hold BRDFs behind `dyn`, so they are compared
/// by what they write.
fn rewritten(material: &Material) -> serde_json::Value {
    serde_json::to_value(round_trip(material)).unwrap()
}

#[test]
fn materials_round_trip() {
    let water = Refractive::new(1.33)
        .unwrap()
        .with_transmittance(Vec3::new(0.9, 0.95, 1.0))
        .unwrap()
        .with_absorption(Vec3::new(0.45, 0.07, 0.02))
        .unwrap();
    assert_eq!(round_trip(&water), water);
    let flint = Refractive::dispersive(Dispersion::FLINT).unwrap();
    assert_eq!(round_trip(&flint), flint);
    let json = serde_json::to_value(&flint).unwrap();
    assert!(json.get("ior").is_none(), "{json}");
    assert!(json["dispersion"].get("Sellmeier").is_some(), "{json}");
    for d in [Dispersion::WATER, Dispersion::BK7, Dispersion::DIAMOND] {
        assert_eq!(round_trip(&d), d);
    }
    for c in [
        Conductor::gold(),
        Conductor::perfect(),
        Conductor::new(Vec3::ONE, Vec3::ZERO).unwrap(),
    ] {
        assert_eq!(round_trip(&c), c);
    }
    assert_eq!(
        serde_json::to_value(Conductor::perfect()).unwrap(),
        "Perfect"
    );

    let receivers = [
        Receiver::new(),
        Receiver::new().with_brdf(Lambertian::new(Vec3::new(0.8, 0.6, 0.4))),
        Receiver::new().with_brdf(PaperCosine),
        Receiver::new().with_brdf(Irradiance),
    ];
    for r in &receivers {
        let back = round_trip(r);
        assert_eq!(format!("{:?}", back.brdf()), format!("{:?}", r.brdf()));
        let (n, d) = (Vec3::Z, Vec3::new(0.0, 0.6, -0.8));
        assert_eq!(back.brdf().eval(d, n), r.brdf().eval(d, n));
    }
    let materials = [
        Material::Refractive(water),
        Material::Refractive(flint),
        Material::Receiver(receivers[1].clone()),
        Material::Conductor(Conductor::copper()),
        Material::ReceivingConductor(Conductor::silver(), receivers[2].clone()),
    ];
    for m in &materials {
        assert_eq!(rewritten(m), serde_json::to_value(m).unwrap());
    }
    let glass: Material = serde_json::from_str(r#"{"Refractive": {"ior": 1.5}}"#).unwrap();
    let Material::Refractive(glass) = glass else {
        panic!("not refractive: {glass:?}")
    };
    assert_eq!(glass, Refractive::new(1.5).unwrap());
    let floor: Material = serde_json::from_str(r#"{"Receiver": {}}"#).unwrap();
    assert_eq!(format!("{floor:?}"), format!("{:?}", Material::receiver()));
}

#[test]
fn materials_refuse_invalid_values() {
    for ior in ["0.0", "-1.33", "1e39"] {
        let json = format!(r#"{{"ior": {ior}}}"#);
        assert_mentions(
            &refused::<Refractive>(&json),
            &["Refractive", "index of refraction"],
        );
    }
    assert_mentions(
        &refused::<Refractive>(r#"{"ior": 1.5, "transmittance": [1.0, -0.5, 1.0]}"#),
        &["transmittance"],
    );
    assert_mentions(
        &refused::<Refractive>(r#"{"ior": 1.5, "absorption": [1e39, 0.0, 0.0]}"#),
        &["absorption"],
    );
    assert_mentions(
        &refused::<Refractive>(r#"{"transmittance": [1.0, 1.0, 1.0]}"#),
        &["`ior` or `dispersion`"],
    );
    assert_mentions(
        &refused::<Refractive>(r#"{"ior": 1.5, "dispersion": {"Cauchy": {"a": 1.5, "b": 0.004}}}"#),
        &["not both"],
    );
    // An index that is negative in the visible spectrum.
    assert_mentions(
        &refused::<Dispersion>(r#"{"Cauchy": {"a": -3.0, "b": 0.004}}"#),
        &["Dispersion", "index of refraction"],
    );
    assert_mentions(
        &refused::<Conductor>(r#"{"Complex": {"eta": [0.2, -0.4, 1.3], "k": [3.4, 2.3, 1.7]}}"#),
        &["Conductor", "conductor eta"],
    );
    assert_mentions(
        &refused::<Conductor>(r#"{"Complex": {"eta": [0.0, 0.0, 0.0], "k": [0.0, 0.0, 0.0]}}"#),
        &["eta + k"],
    );
    assert_mentions(
        &refused::<Receiver>(r#"{"brdf": {"Lambertian": {"albedo": [0.5, -0.1, 0.5]}}}"#),
        &["Receiver", "albedo"],
    );
    assert_mentions(&refused::<Receiver>(r#"{"brdf": "Phong"}"#), &["Phong"]);
    assert_mentions(
        &refused::<Material>(r#"{"Glass": {"ior": 1.5}}"#),
        &["Glass"],
    );
}

/// A BRDF the crate does not ship.
#[derive(Debug)]
struct Sheen;

impl Brdf for Sheen {
    fn eval(&self, incident: Vec3, normal: Vec3) -> Vec3 {
        Vec3::splat(1.0 - incident.dot(normal).abs())
    }
}

#[test]
fn what_is_not_a_setting_is_a_serde_error_not_a_silent_loss() {
    let custom = Receiver::new().with_brdf(Sheen);
    let err = serde_json::to_string(&custom).unwrap_err().to_string();
    assert_mentions(&err, &["Receiver", "Sheen", "cannot be serialized"]);
    let textured = Receiver::new().with_base_texture(image::Rgb32FImage::new(8, 4));
    let err = serde_json::to_string(&textured).unwrap_err().to_string();
    assert_mentions(&err, &["base texture", "8 x 4", "not serialized"]);
    // Inside a material too.
    let err = serde_json::to_string(&Material::ReceivingConductor(Conductor::gold(), custom));
    assert_mentions(&err.unwrap_err().to_string(), &["Sheen"]);
}
