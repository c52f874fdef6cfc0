//! Bad input gets a clear `Error` naming the problem: never a panic, a NaN or an infinity.

use caustics::Error;
use caustics::bake::{BakeOptions, CausticTexture, ToneMap, bake_texture};
use caustics::photon_map::PhotonMap;
use caustics::scene::{DirectionalLight, Material, Object, Refractive, Scene, surfaces};
use caustics::trace::{BeamOptions, TraceOptions, trace_photons};
use glam::{Vec2, Vec3};

fn square() -> Vec<Vec3> {
    vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y]
}

fn scene() -> (Scene, caustics::scene::ObjectId, caustics::scene::ObjectId) {
    let mut s = Scene::new();
    let water = s.add_object(
        surfaces::rectangle(
            Vec2::ZERO,
            Vec2::ONE,
            1.0,
            Material::refractive(1.33).unwrap(),
        )
        .unwrap(),
    );
    let floor = s
        .add_object(surfaces::rectangle(Vec2::ZERO, Vec2::ONE, 0.0, Material::receiver()).unwrap());
    s.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::ONE).unwrap());
    (s, water, floor)
}

#[test]
fn geometry_errors_name_the_vertex_or_element() {
    let r = Material::receiver;
    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        let mut v = square();
        v[1].x = bad;
        let e = Object::new(v, [[0u32, 1, 2, 3]], r()).unwrap_err();
        assert!(
            matches!(
                e,
                Error::NonFiniteVertex {
                    what: "position",
                    index: 1,
                    ..
                }
            ),
            "{e}"
        );
    }
    let e = Object::new(square(), [vec![0u32, 1]], r()).unwrap_err();
    assert!(
        matches!(
            e,
            Error::TooFewVertices {
                element: 0,
                count: 2
            }
        ),
        "{e}"
    );
    let e = Object::new(square(), [vec![0u32, 1, 2], vec![0, 2, 9]], r()).unwrap_err();
    assert!(
        matches!(
            e,
            Error::VertexIndexOutOfRange {
                element: 1,
                index: 9,
                vertex_count: 4
            }
        ),
        "{e}"
    );
    assert!(
        e.to_string().contains("element 1 refers to vertex 9"),
        "{e}"
    );
    // Zero area: repeated and collinear vertices.
    let e = Object::new(square(), [[0u32, 1, 1]], r()).unwrap_err();
    assert!(matches!(e, Error::DegeneratePolygon { element: 0 }), "{e}");
    let line = vec![Vec3::ZERO, Vec3::X, Vec3::X * 2.0];
    assert!(matches!(
        Object::new(line, [[0u32, 1, 2]], r()),
        Err(Error::DegeneratePolygon { .. })
    ));
    // Far from planar.
    let mut warped = square();
    warped[2].z = 0.2;
    let e = Object::new(warped, [[0u32, 1, 2, 3]], r()).unwrap_err();
    assert!(
        matches!(e, Error::NonPlanarPolygon { element: 0, .. }),
        "{e}"
    );
    // Normals.
    let obj = Object::new(square(), [[0u32, 1, 2, 3]], r()).unwrap();
    assert!(matches!(
        obj.clone().with_normals(vec![Vec3::NAN; 4]),
        Err(Error::NonFiniteVertex { what: "normal", .. })
    ));
    assert!(matches!(
        obj.with_colours(vec![Vec3::splat(-1.0); 4]),
        Err(Error::InvalidColour { .. })
    ));
}

#[test]
fn material_and_light_errors() {
    for ior in [f32::NAN, f32::INFINITY, 0.0, -1.33] {
        assert!(
            matches!(Material::refractive(ior), Err(Error::InvalidIor { .. })),
            "{ior}"
        );
    }
    assert!(matches!(
        Refractive::new(1.5)
            .unwrap()
            .with_transmittance(Vec3::new(1.0, f32::NAN, 1.0)),
        Err(Error::InvalidColour {
            what: "transmittance",
            ..
        })
    ));
    for d in [
        Vec3::ZERO,
        Vec3::new(f32::NAN, 0.0, -1.0),
        Vec3::new(0.0, f32::INFINITY, -1.0),
    ] {
        assert!(
            matches!(
                DirectionalLight::new(d, Vec3::ONE),
                Err(Error::InvalidLightDirection { .. })
            ),
            "{d}"
        );
    }
    // A huge but finite direction is fine.
    assert_eq!(
        DirectionalLight::new(Vec3::new(0.0, 0.0, -1e30), Vec3::ONE)
            .unwrap()
            .direction(),
        Vec3::NEG_Z
    );
    for e in [
        Vec3::new(-1.0, 1.0, 1.0),
        Vec3::splat(f32::NAN),
        Vec3::splat(f32::INFINITY),
    ] {
        assert!(
            matches!(
                DirectionalLight::new(Vec3::NEG_Z, e),
                Err(Error::InvalidColour {
                    what: "irradiance",
                    ..
                })
            ),
            "{e}"
        );
    }
}

#[test]
fn trace_option_errors() {
    let (s, _, _) = scene();
    assert!(matches!(
        trace_photons(&s, &TraceOptions::default().photons(0)).map(|t| t.photons),
        Err(Error::ZeroPhotons)
    ));
    let too_many = TraceOptions::MAX_PHOTONS + 1;
    assert!(matches!(
        trace_photons(&s, &TraceOptions::default().photons(too_many)).map(|t| t.photons),
        Err(Error::TooManyPhotons { .. })
    ));
    assert!(matches!(
        trace_photons(&s, &TraceOptions::default().max_depth(0)).map(|t| t.photons),
        Err(Error::InvalidOption {
            name: "max_depth",
            ..
        })
    ));
    // Past its bound: a trace of light that never settles would not end in a bounded time.
    for depth in [TraceOptions::MAX_DEPTH + 1, u32::MAX] {
        let refused = trace_photons(&s, &TraceOptions::default().max_depth(depth));
        assert!(
            matches!(
                &refused,
                Err(Error::InvalidOption {
                    name: "max_depth",
                    value,
                    ..
                }) if *value == f64::from(depth)
            ),
            "{:?}",
            refused.map(|t| t.stats)
        );
    }
    assert!(
        trace_photons(
            &s,
            &TraceOptions::default().max_depth(TraceOptions::MAX_DEPTH)
        )
        .is_ok()
    );
    assert!(matches!(
        trace_photons(&Scene::new(), &TraceOptions::default()).map(|t| t.photons),
        Err(Error::NoLight)
    ));
    // No refractive object: no caustic photons, not an error.
    let mut only_floor = Scene::new();
    only_floor
        .add_object(surfaces::rectangle(Vec2::ZERO, Vec2::ONE, 0.0, Material::receiver()).unwrap());
    only_floor.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::ONE).unwrap());
    assert!(
        trace_photons(&only_floor, &TraceOptions::default())
            .map(|t| t.photons)
            .unwrap()
            .is_empty()
    );
}

#[test]
fn bake_errors() {
    let (s, water, floor) = scene();
    let map = PhotonMap::build(
        trace_photons(&s, &TraceOptions::default().photons(10_000))
            .unwrap()
            .photons,
    )
    .unwrap();
    let bake = |o: &BakeOptions| bake_texture(&s, floor, &map, o);
    assert!(matches!(
        bake(&BakeOptions::default().neighbours(0)),
        Err(Error::ZeroNeighbours)
    ));
    assert!(matches!(
        bake(&BakeOptions::default().resolution(0, 16)),
        Err(Error::ZeroResolution { .. })
    ));
    assert!(matches!(
        bake(&BakeOptions::default().resolution(16, 0)),
        Err(Error::ZeroResolution { .. })
    ));
    let e = bake(&BakeOptions::default().resolution(100_000, 100_000)).unwrap_err();
    assert!(
        matches!(
            e,
            Error::TextureTooLarge {
                max_texels: BakeOptions::MAX_TEXELS,
                ..
            }
        ),
        "{e}"
    );
    for c in [f32::NAN, -1.0, f32::INFINITY] {
        assert!(matches!(
            bake(&BakeOptions::default().attenuation(c)),
            Err(Error::InvalidOption {
                name: "attenuation",
                ..
            })
        ));
    }
    for r in [0.0, -1.0, f32::NAN] {
        assert!(matches!(
            bake(&BakeOptions::default().max_radius(r)),
            Err(Error::InvalidOption {
                name: "max_radius",
                ..
            })
        ));
    }
    assert!(matches!(
        bake(&BakeOptions::default().min_photons(0)),
        Err(Error::InvalidOption {
            name: "min_photons",
            ..
        })
    ));
    // Baking an object that is not a receiver, or not in the scene.
    assert!(matches!(
        bake_texture(&s, water, &map, &BakeOptions::default()),
        Err(Error::NotAReceiver { object: 0 })
    ));
    let mut bigger = s.clone();
    let extra = bigger
        .add_object(surfaces::rectangle(Vec2::ZERO, Vec2::ONE, 0.0, Material::receiver()).unwrap());
    let e = bake_texture(&s, extra, &map, &BakeOptions::default()).unwrap_err();
    assert!(
        matches!(
            e,
            Error::UnknownObject {
                object: 2,
                count: 2
            }
        ),
        "{e}"
    );
}

#[test]
fn empty_photon_map_bakes_black() {
    let (s, _, floor) = scene();
    let tex = bake_texture(
        &s,
        floor,
        &PhotonMap::default(),
        &BakeOptions::default().resolution(8, 8),
    )
    .unwrap();
    assert_eq!((tex.width(), tex.height()), (8, 8));
    assert!(tex.image().as_raw().iter().all(|&v| v == 0.0));
}

#[test]
fn outputs_are_finite() {
    // A steep, choppy surface with total internal reflection and grazing rays.
    let mut s = Scene::new();
    s.add_object(
        surfaces::height_field(
            32,
            32,
            Vec2::splat(-1.0),
            Vec2::splat(1.0),
            |x, y| 1.0 + 0.3 * (9.0 * x).sin() * (7.0 * y).cos(),
            Material::refractive(2.4).unwrap(),
        )
        .unwrap(),
    );
    let floor = s.add_object(
        surfaces::rectangle(
            Vec2::splat(-4.0),
            Vec2::splat(4.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    s.add_light(DirectionalLight::new(Vec3::new(1.0, 0.3, -0.4), Vec3::splat(1e4)).unwrap());
    let photons = trace_photons(&s, &TraceOptions::default().photons(50_000))
        .unwrap()
        .photons;
    assert!(!photons.is_empty());
    for p in &photons {
        assert!(
            p.position.is_finite() && p.power.is_finite() && p.direction.is_normalized(),
            "{p:?}"
        );
        assert!(p.power.min_element() >= 0.0);
    }
    let tex = bake_texture(
        &s,
        floor,
        &PhotonMap::build(photons).unwrap(),
        &BakeOptions::default().resolution(64, 64),
    )
    .unwrap();
    assert!(
        tex.image()
            .as_raw()
            .iter()
            .all(|v| v.is_finite() && *v >= 0.0)
    );
}

#[test]
fn more_bake_and_light_errors() {
    let (s, _, floor) = scene();
    let map = PhotonMap::build(
        trace_photons(&s, &TraceOptions::default().photons(10_000))
            .unwrap()
            .photons,
    )
    .unwrap();
    // min_photons above k could never be met: an error, not a black texture.
    let e = bake_texture(
        &s,
        floor,
        &map,
        &BakeOptions::default().neighbours(16).min_photons(17),
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            Error::InvalidOption {
                name: "min_photons",
                ..
            }
        ),
        "{e}"
    );
    // A BRDF that returns garbage is reported, not clamped.
    #[derive(Debug)]
    struct Broken;
    impl caustics::brdf::Brdf for Broken {
        fn eval(&self, _: Vec3, _: Vec3) -> Vec3 {
            Vec3::new(0.1, -0.2, 0.3)
        }
    }
    let mut bad = Scene::new();
    bad.add_object(
        surfaces::rectangle(
            Vec2::ZERO,
            Vec2::ONE,
            1.0,
            Material::refractive(1.33).unwrap(),
        )
        .unwrap(),
    );
    let f = bad.add_object(
        surfaces::rectangle(
            Vec2::ZERO,
            Vec2::ONE,
            0.0,
            Material::Receiver(caustics::scene::Receiver::new().with_brdf(Broken)),
        )
        .unwrap(),
    );
    bad.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::ONE).unwrap());
    let m = PhotonMap::build(
        trace_photons(&bad, &TraceOptions::default().photons(10_000))
            .unwrap()
            .photons,
    )
    .unwrap();
    let e = bake_texture(&bad, f, &m, &BakeOptions::default().resolution(8, 8)).unwrap_err();
    assert!(matches!(e, Error::InvalidBrdfValue { .. }), "{e}");
    // Reversed extents would flip a surface's normal: rejected.
    let e = surfaces::rectangle(Vec2::ONE, Vec2::ZERO, 0.0, Material::receiver()).unwrap_err();
    assert!(matches!(e, Error::InvalidOption { .. }), "{e}");
    let e = surfaces::height_field(
        4,
        4,
        Vec2::new(0.0, 1.0),
        Vec2::new(1.0, 0.0),
        |_, _| 0.0,
        Material::receiver(),
    )
    .unwrap_err();
    assert!(matches!(e, Error::InvalidOption { .. }), "{e}");
}

#[test]
fn huge_irradiance_is_an_error_not_an_infinity() {
    let mut s = Scene::new();
    s.add_object(
        surfaces::rectangle(
            Vec2::splat(-1.0),
            Vec2::splat(1.0),
            1.0,
            Material::refractive(1.33).unwrap(),
        )
        .unwrap(),
    );
    let floor = s.add_object(
        surfaces::rectangle(
            Vec2::splat(-1.0),
            Vec2::splat(1.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    s.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(2e38)).unwrap());
    match trace_photons(&s, &TraceOptions::default().photons(10_000)).map(|t| t.photons) {
        Err(e) => assert!(matches!(e, Error::NonFinitePower { light: 0 }), "{e}"),
        Ok(photons) => {
            assert!(photons.iter().all(|p| p.power.is_finite()));
            match bake_texture(
                &s,
                floor,
                &PhotonMap::build(photons).unwrap(),
                &BakeOptions::default().resolution(8, 8),
            ) {
                Err(e) => assert!(matches!(e, Error::NonFiniteEstimate), "{e}"),
                Ok(t) => assert!(t.image().as_raw().iter().all(|v| v.is_finite())),
            }
        }
    }
}

#[test]
fn sizes_past_the_caps_are_errors_before_allocation() {
    // A grid of 2^32 vertices would need 48 GiB: refused up front, not an allocation abort.
    let e = surfaces::height_field(
        65_535,
        65_535,
        Vec2::ZERO,
        Vec2::ONE,
        |_, _| 0.0,
        Material::receiver(),
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            Error::InvalidOption {
                name: "nx * ny",
                ..
            }
        ),
        "{e}"
    );
    let e = bake_texture(
        &scene().0,
        scene().2,
        &PhotonMap::default(),
        &BakeOptions::default().resolution(u32::MAX, u32::MAX),
    )
    .unwrap_err();
    assert!(matches!(e, Error::TextureTooLarge { .. }), "{e}");
    let e = trace_photons(&scene().0, &TraceOptions::default().photons(usize::MAX))
        .map(|t| t.photons)
        .unwrap_err();
    assert!(matches!(e, Error::TooManyPhotons { .. }), "{e}");
}

#[test]
fn neighbour_count_is_capped() {
    let (s, _, floor) = scene();
    let e = bake_texture(
        &s,
        floor,
        &PhotonMap::default(),
        &BakeOptions::default().neighbours(BakeOptions::MAX_NEIGHBOURS + 1),
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            Error::InvalidOption {
                name: "neighbours",
                ..
            }
        ),
        "{e}"
    );
}

/// A write that fails (a full device, a directory that does not exist) is an error, not `Ok`.
#[test]
fn write_errors_are_errors() {
    let (_, _, floor) = scene();
    let texture = CausticTexture::black(floor, 64, 64);
    let missing = std::env::temp_dir()
        .join("caustics-no-such-dir")
        .join("t.png");
    assert!(matches!(
        texture.save_png(&missing, ToneMap::Linear { exposure: 1.0 }),
        Err(Error::Image { .. })
    ));
    assert!(matches!(
        texture.save_hdr(missing.with_extension("hdr")),
        Err(Error::Image { .. })
    ));
    let full = std::path::Path::new("/dev/full");
    if full.exists() {
        let png = texture.save_png(full, ToneMap::Linear { exposure: 1.0 });
        assert!(matches!(png, Err(Error::Image { .. })), "{png:?}");
        let hdr = texture.save_hdr(full);
        assert!(matches!(hdr, Err(Error::Image { .. })), "{hdr:?}");
    }
}

/// Power that lands where no texel gathers enough photons cannot be conserved: an error, not a
/// black texture.
#[test]
fn energy_that_no_texel_holds_is_an_error() {
    let (scene, _, floor) = scene();
    let photons = trace_photons(&scene, &TraceOptions::default().photons(10))
        .unwrap()
        .photons;
    assert!(!photons.is_empty());
    let map = PhotonMap::build(photons).unwrap();
    let options = BakeOptions::default()
        .resolution(8, 8)
        .neighbours(16)
        .min_photons(16)
        .conserve_energy(true);
    let result = bake_texture(&scene, floor, &map, &options);
    assert!(
        matches!(result, Err(Error::NothingToConserve { landed, .. }) if landed > 0.0),
        "{result:?}"
    );
}

/// The exposure of a texture whose only lit texel is subnormal is finite.
#[test]
fn exposure_is_finite_for_a_subnormal_texel() {
    let (_, _, floor) = scene();
    let mut image = image::Rgb32FImage::new(2, 1);
    image.put_pixel(0, 0, image::Rgb([1e-44, 0.0, 0.0]));
    let texture = CausticTexture::from_image(image, floor);
    let exposure = texture.exposure_for_quantile(0.99);
    assert!(exposure.is_finite() && exposure > 0.0, "{exposure}");
}

/// A radius whose disc area overflows or underflows `f32` is an option error naming it, not a
/// black texture or an error blaming the photons.
#[test]
fn radii_whose_disc_area_is_not_a_normal_f32_are_errors() {
    let (scene, _, floor) = scene();
    let photons = trace_photons(&scene, &TraceOptions::default().photons(1000))
        .unwrap()
        .photons;
    let map = PhotonMap::build(photons).unwrap();
    let base = BakeOptions::default().resolution(8, 8);
    for (options, name) in [
        (base.max_radius(f32::MAX), "max_radius"),
        (base.max_radius(1e-30), "max_radius"),
        (base.splat_radius(f32::MAX), "splat_radius"),
        (base.splat_radius(1e-44), "splat_radius"),
    ] {
        let result = bake_texture(&scene, floor, &map, &options);
        assert!(
            matches!(result, Err(Error::InvalidOption { name: n, .. }) if n == name),
            "{name}: {result:?}"
        );
    }
    assert!(bake_texture(&scene, floor, &map, &base.max_radius(0.5)).is_ok());
}

/// A receiver a few billion units on a side has a finite area and bakes its light; one whose
/// extent overflows `f32` arithmetic is an error naming the element.
#[test]
fn huge_receivers_keep_their_area_or_say_they_are_too_large() {
    let half = Vec2::splat(2e9);
    let floor = surfaces::rectangle(-half, half, 0.0, Material::receiver()).unwrap();
    let area = floor.elements()[0].area();
    assert!(
        area.is_finite() && (area / 1.6e19 - 1.0).abs() < 1e-3,
        "{area}"
    );
    let mut scene = Scene::new();
    scene.add_object(
        surfaces::rectangle(-half, half, 1e8, Material::refractive(1.33).unwrap()).unwrap(),
    );
    let floor = scene.add_object(floor);
    scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::ONE).unwrap());
    let photons = trace_photons(&scene, &TraceOptions::default().photons(20_000))
        .unwrap()
        .photons;
    let map = PhotonMap::build(photons).unwrap();
    let texture = bake_texture(
        &scene,
        floor,
        &map,
        &BakeOptions::default().resolution(8, 8),
    )
    .unwrap();
    // Flat water passes about 98% of the light: radiance 0.98 / pi.
    let mean = texture.mean().x;
    assert!(
        (mean / (0.98 / std::f32::consts::PI) - 1.0).abs() < 0.1,
        "{mean}"
    );
    let far = Vec2::splat(3e19);
    assert!(matches!(
        surfaces::rectangle(-far, far, 0.0, Material::receiver()),
        Err(Error::ElementTooLarge { element: 0, .. })
    ));
}

/// A sliver's error says that it is one, not that its area is zero (a triangle whose third
/// corner lies 1e-11 from its first across a unit diagonal; a long thin rectangle along an axis
/// is no sliver: `a_long_thin_rectangle_is_not_degenerate`).
#[test]
fn slivers_say_so() {
    let corners = vec![
        Vec3::ZERO,
        Vec3::new(1.0, 1.0, 0.0),
        Vec3::new(1e-11, 0.0, 0.0),
    ];
    let sliver = Object::new(corners, [[0u32, 1, 2]], Material::receiver());
    let message = sliver.err().map(|e| e.to_string()).unwrap_or_default();
    assert!(message.contains("sliver"), "{message}");
}

/// The caps that keep the largest object and the largest grid under the documented memory
/// bound refuse what is past them before the object's buffers grow: more vertices than
/// `Object::MAX_VERTICES`, more corners than `Object::MAX_CORNERS`, a grid of more than
/// `surfaces::MAX_GRID_VERTICES` vertices (2^26 vertices, which the grid accepted, took about
/// 12 GB and aborted under a 9 GiB limit).
#[test]
fn objects_and_grids_past_their_caps_are_refused_before_allocating() {
    use caustics::scene::Object;
    // Zeroed buffers from the allocator: untouched pages, so the test costs no memory.
    let positions = vec![Vec3::ZERO; Object::MAX_VERTICES + 1];
    let e = Object::new(positions, [[0u32, 1, 2]], Material::receiver()).unwrap_err();
    assert!(
        matches!(e, Error::ObjectTooLarge { what: "vertices", count, max }
            if count == Object::MAX_VERTICES + 1 && max == Object::MAX_VERTICES),
        "{e}"
    );
    let positions = vec![Vec3::ZERO, Vec3::X, Vec3::Y];
    let corners = vec![0u32; Object::MAX_CORNERS + 1];
    let e = Object::new(positions, [corners], Material::receiver()).unwrap_err();
    assert!(
        matches!(
            e,
            Error::ObjectTooLarge {
                what: "element corners",
                ..
            }
        ),
        "{e}"
    );
    let side = (surfaces::MAX_GRID_VERTICES as f64).sqrt() as u32;
    // (side + 1)^2 vertices: just past the cap.
    let e = surfaces::height_field(
        side,
        side,
        Vec2::ZERO,
        Vec2::ONE,
        |_, _| 0.0,
        Material::receiver(),
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            Error::InvalidOption {
                name: "nx * ny",
                ..
            }
        ),
        "{e}"
    );
    // A grid's colours are white without being stored.
    let small = surfaces::height_field(
        2,
        2,
        Vec2::ZERO,
        Vec2::ONE,
        |_, _| 0.0,
        Material::receiver(),
    )
    .unwrap();
    assert_eq!(small.colours(), None);
    assert_eq!(small.colour(8), Some(Vec3::ONE));
    assert_eq!(small.colour(9), None);
}

/// A scene past `TraceOptions::MAX_SCENE_ELEMENTS` is refused before any structure is built
/// (the structures of the largest grid, 67 million triangles, took about 13 GB beside it).
#[test]
fn a_scene_past_the_trace_cap_is_refused() {
    use caustics::scene::Object;
    use caustics::trace::{TraceOptions, trace_beams, trace_photons};
    // Half the cap and one more, twice: the same triangle many times over, a cheap object.
    let half = TraceOptions::MAX_SCENE_ELEMENTS / 2 + 1;
    let object = Object::new(
        vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        std::iter::repeat_n([0u32, 1, 2], half),
        Material::receiver(),
    )
    .unwrap();
    let mut scene = Scene::new();
    scene.add_object(object.clone());
    scene.add_object(object);
    scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::ONE).unwrap());
    let options = TraceOptions::default().photons(10);
    let beam_options = BeamOptions::default().cells(10);
    for e in [
        trace_photons(&scene, &options).map(|_| ()).unwrap_err(),
        trace_beams(&scene, &options, &beam_options)
            .map(|_| ())
            .unwrap_err(),
    ] {
        assert!(
            matches!(e, Error::SceneTooLarge { elements, max }
                if elements == 2 * half && max == TraceOptions::MAX_SCENE_ELEMENTS),
            "{e}"
        );
    }
}

/// Found by the `bake` fuzz target: a bake keeping the energy of two photons
/// of huge power on a receiver a few nanometres wide returned `Ok` with texels that are not
/// finite (the scale to the landed power was finite, the texels times it overflowed). Now an
/// error, or finite texels.
#[test]
fn keeping_the_energy_never_returns_a_texel_that_is_not_finite() {
    use caustics::bake::{BakeOptions, Estimator, bake_texture};
    use caustics::photon_map::PhotonMap;
    use caustics::trace::Photon;
    let mut scene = Scene::new();
    let floor = scene.add_object(
        surfaces::rectangle(
            Vec2::new(2.661_617_2e-32, 6.646_346_4e-33),
            Vec2::new(3.676_830_4e-9, 1.037_237_7e-8),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    let photon = |p: [f32; 3], d: [f32; 3], w: [f32; 3]| Photon {
        position: Vec3::new(p[0], p[1], 0.0),
        direction: Vec3::from_array(d),
        power: Vec3::from_array(w),
        object: floor,
        element: 0,
    };
    let map = PhotonMap::build(vec![
        photon(
            [3.601e-42, 0.0, 7.450_581e-9],
            [1.037_237_7e-8, 1.037_237_7e-8, -11_668_234.0],
            [7.175_673e35, 0.0, 1.862_645_1e-9],
        ),
        photon(
            [2.578_485_2e-9, 2.578_485_2e-9, 8.572_464_5e-33],
            [8.954_231_7e-13, 1.071_021_05e-8, -33_605_830.0],
            [4e-45, 7.346_84e-40, 0.0],
        ),
    ])
    .unwrap();
    let options = BakeOptions::default()
        .resolution(10, 3)
        .neighbours(1)
        .attenuation(2.842_171e-14)
        .estimator(Estimator::BoundaryCorrected)
        .conserve_energy(true);
    match bake_texture(&scene, floor, &map, &options) {
        Ok(t) => assert!(
            t.image()
                .as_raw()
                .iter()
                .all(|v| v.is_finite() && *v >= 0.0),
            "{:?}",
            t.image().as_raw()
        ),
        Err(e) => assert!(matches!(e, Error::NonFiniteEstimate), "{e}"),
    }
}

#[test]
fn errors_about_a_named_object_name_it_and_the_element() {
    // Element 3 of four is degenerate (three collinear vertices).
    let mut positions = square();
    positions.push(Vec3::new(2.0, 0.0, 0.0));
    let polygons = [[0u32, 1, 2], [0, 2, 3], [0, 1, 3], [0, 1, 4]];
    let e = Object::named("Cup", positions.clone(), polygons, Material::receiver()).unwrap_err();
    let Error::InObject { object, error } = &e else {
        panic!("not named: {e}");
    };
    assert_eq!(object, "Cup");
    assert!(
        matches!(**error, Error::DegeneratePolygon { element: 3 }),
        "{error}"
    );
    assert_eq!(e.object_name(), Some("Cup"));
    assert!(matches!(
        e.without_object(),
        Error::DegeneratePolygon { element: 3 }
    ));
    assert!(
        e.to_string()
            .starts_with("object \"Cup\": element 3 has zero or vanishing area"),
        "{e}"
    );
    // The message holds the element's error, so it is not repeated as a source: a printer of
    // the chain shows it once.
    assert!(std::error::Error::source(&e).is_none());

    // An object without a name keeps the plain variant, as before.
    let plain = Object::new(positions, polygons, Material::receiver()).unwrap_err();
    assert!(matches!(plain, Error::DegeneratePolygon { element: 3 }));
    assert_eq!(plain.object_name(), None);
    assert!(matches!(
        plain.without_object(),
        Error::DegeneratePolygon { element: 3 }
    ));
}

#[test]
fn a_named_object_names_itself_in_every_check_after_construction() {
    let quad = Object::new(square(), [[0u32, 1, 2, 3]], Material::receiver())
        .unwrap()
        .with_name("Table top");
    assert_eq!(quad.name(), Some("Table top"));
    let e = quad
        .clone()
        .with_normals(vec![Vec3::Z, Vec3::Z, Vec3::ZERO, Vec3::Z])
        .unwrap_err();
    assert_eq!(e.object_name(), Some("Table top"));
    assert!(matches!(e.without_object(), Error::ZeroNormal { index: 2 }));
    let e = quad.clone().with_element_ior(5, 1.5).unwrap_err();
    assert!(
        matches!(
            e.without_object(),
            Error::UnknownElement {
                element: 5,
                count: 1
            }
        ),
        "{e}"
    );
    assert!(
        e.to_string()
            .starts_with("object \"Table top\": element 5 does not exist"),
        "{e}"
    );
    let e = quad
        .clone()
        .with_colours(vec![Vec3::ONE, Vec3::NEG_ONE, Vec3::ONE, Vec3::ONE])
        .unwrap_err();
    assert!(matches!(
        e.without_object(),
        Error::InvalidColour {
            what: "vertex colour",
            ..
        }
    ));
    assert_eq!(e.object_name(), Some("Table top"));
    // Other checks still pass and keep the name.
    let ok = quad.with_element_ior(0, 1.5).unwrap();
    assert_eq!(ok.name(), Some("Table top"));
    // A named construction with a non-planar quad names it too.
    let mut warped = square();
    warped[2].z = 0.5;
    let e = Object::named("Warped", warped, [[0u32, 1, 2, 3]], Material::receiver()).unwrap_err();
    assert!(matches!(
        e.without_object(),
        Error::NonPlanarPolygon { element: 0, .. }
    ));
    assert_eq!(e.object_name(), Some("Warped"));
}

/// A passive medium passes at most all the light it gets: a transmittance above 1 in any
/// channel (a gain, which let a finite trace sum to an infinite stored power) is refused, read
/// from serde or set in code alike; 0 and 1 are its bounds.
#[test]
fn a_transmittance_above_one_is_refused() {
    let glass = || Refractive::new(1.5).unwrap();
    for bad in [
        Vec3::splat(f32::MAX),
        Vec3::new(1.0, 1.5, 1.0),
        Vec3::new(1.0 + f32::EPSILON, 0.0, 0.0),
    ] {
        let e = glass().with_transmittance(bad).unwrap_err();
        assert!(
            matches!(
                e,
                Error::InvalidOption {
                    name: "transmittance",
                    ..
                }
            ),
            "{bad}: {e:?}"
        );
        assert!(e.to_string().contains("[0, 1]"), "{e}");
    }
    for good in [Vec3::ZERO, Vec3::ONE, Vec3::new(0.9, 0.5, 1.0)] {
        assert_eq!(
            glass().with_transmittance(good).unwrap().transmittance(),
            good
        );
    }
    // Glass of the most transmitting colour under a light near the largest irradiance: every
    // statistic finite.
    let mut scene = Scene::new();
    let clear = Material::Refractive(glass().with_transmittance(Vec3::ONE).unwrap());
    scene.add_object(surfaces::rectangle(Vec2::ZERO, Vec2::ONE, 1.0, clear).unwrap());
    scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-2.0),
            Vec2::splat(3.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(f32::MAX / 8.0)).unwrap());
    let traced = trace_photons(&scene, &TraceOptions::default().photons(2_000)).unwrap();
    let s = traced.stats;
    assert!(s.stored > 0);
    for p in [s.emitted_power, s.stored_power, s.accounted_power()] {
        assert!(p.is_finite(), "{s:?}");
    }
}

/// A long thin rectangle of area 1 (1e6 by 1e-6, along an axis, its corners exact in `f32`)
/// is a valid element: the degeneracy test is relative to the extents it spans, not to its
/// diagonal squared. A sliver (a corner 1e-11 from another across a unit length) and
/// collinear corners are still refused.
#[test]
fn a_long_thin_rectangle_is_not_degenerate() {
    for (lo, hi) in [
        (Vec2::ZERO, Vec2::new(1e6, 1e-6)),
        (Vec2::ZERO, Vec2::new(1e-6, 1e6)),
    ] {
        let object = surfaces::rectangle(lo, hi, 0.0, Material::receiver()).unwrap();
        let area: f32 = object.elements().iter().map(|e| e.area()).sum();
        let want = (hi.x - lo.x) * (hi.y - lo.y);
        assert!((area - want).abs() < 1e-3 * want, "{lo} {hi}: {area}");
        assert!(object.elements()[0].normal().abs_diff_eq(Vec3::Z, 1e-6));
    }
    let thin = vec![
        Vec3::ZERO,
        Vec3::new(1e6, 0.0, 0.0),
        Vec3::new(1e6, 0.0, 1e-6),
        Vec3::new(0.0, 0.0, 1e-6),
    ];
    assert!(Object::new(thin, [[0u32, 1, 2, 3]], Material::receiver()).is_ok());
    for sliver in [
        vec![
            Vec3::ZERO,
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(1e-11, 0.0, 0.0),
        ],
        vec![Vec3::ZERO, Vec3::ONE, Vec3::splat(2.0)],
        vec![
            Vec3::ZERO,
            Vec3::new(1e6, 1e6, 0.0),
            Vec3::new(1e6, 1e6, 0.0),
        ],
    ] {
        let e = Object::new(sliver.clone(), [[0u32, 1, 2]], Material::receiver()).unwrap_err();
        assert!(
            matches!(e, Error::DegeneratePolygon { element: 0 }),
            "{sliver:?}: {e:?}"
        );
    }
}

/// All the light on the back of a one-sided receiver (its element facing away from the
/// light): the energy correction says so, rather than advising more photons.
#[test]
fn light_only_on_the_back_of_a_receiver_is_named_as_such() {
    let mut s = Scene::new();
    s.add_object(
        surfaces::rectangle(
            Vec2::ZERO,
            Vec2::ONE,
            1.0,
            Material::refractive(1.33).unwrap(),
        )
        .unwrap(),
    );
    // Wound clockwise seen from above: its front faces down, away from the light.
    let down = vec![Vec3::ZERO, Vec3::Y, Vec3::new(1.0, 1.0, 0.0), Vec3::X];
    let floor = s.add_object(Object::new(down, [[0u32, 1, 2, 3]], Material::receiver()).unwrap());
    assert!(s.object(floor).unwrap().elements()[0].normal().z < 0.0);
    s.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::ONE).unwrap());
    let photons = trace_photons(&s, &TraceOptions::default().photons(2_000))
        .unwrap()
        .photons;
    assert!(photons.len() > 1_000);
    let map = PhotonMap::build(photons).unwrap();
    let options = BakeOptions::default()
        .resolution(8, 8)
        .estimator(caustics::bake::Estimator::BoundaryCorrected)
        .conserve_energy(true);
    let e = bake_texture(&s, floor, &map, &options).unwrap_err();
    assert!(
        matches!(e, Error::LightOnBack { object, landed } if object == floor.index() && landed > 0.0),
        "{e:?}"
    );
    let message = e.to_string();
    assert!(
        message.contains("back") && !message.contains("more photons"),
        "{message}"
    );
}
