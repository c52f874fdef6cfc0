//! Dispersion: a prism spreads white light by Snell's law at each band's index; without
//! dispersion the bands add up to the white light's own result.

use caustics::bake::{BakeOptions, Estimator, bake_texture};
use caustics::photon_map::PhotonMap;
use caustics::scene::{
    DirectionalLight, Dispersion, Material, Object, ObjectId, Refractive, Scene, surfaces,
};
use caustics::spectrum::bands;
use caustics::trace::{BeamOptions, TraceOptions, trace_beams, trace_photons};
use glam::{DVec3, Vec2, Vec3};

/// An equilateral prism, its cross-section in the x-z plane turned 18 degrees clockwise, from
/// y = -1 to 1; a blocker before its base (a receiver stops the light that would enter there)
/// and a screen at x = 4 catching what leaves its right face. Light along +x.
fn prism(medium: Refractive) -> (Scene, ObjectId) {
    let turn = -18f32.to_radians();
    let (s, c) = turn.sin_cos();
    let rot = |x: f32, z: f32| (x * c - z * s, x * s + z * c);
    let corners = [rot(0.0, 0.0), rot(1.0, 0.0), rot(0.5, 0.75f32.sqrt())];
    let mut positions = Vec::new();
    for y in [-1.0, 1.0] {
        for (x, z) in corners {
            positions.push(Vec3::new(x, y, z));
        }
    }
    // Vertices 0-2 at y = -1, 3-5 at y = 1; faces wound outwards.
    let faces = vec![
        vec![0, 3, 4, 1], // base
        vec![1, 4, 5, 2], // right face
        vec![2, 5, 3, 0], // left face
        vec![0, 1, 2],    // end at y = -1
        vec![3, 5, 4],    // end at y = 1
    ];
    let mut scene = Scene::new();
    scene.add_object(Object::new(positions, faces, Material::Refractive(medium)).unwrap());
    let wall = |x: f32, z0: f32, z1: f32| {
        Object::new(
            vec![
                Vec3::new(x, -2.0, z0),
                Vec3::new(x, 2.0, z0),
                Vec3::new(x, 2.0, z1),
                Vec3::new(x, -2.0, z1),
            ],
            vec![vec![0, 1, 2, 3]],
            Material::receiver(),
        )
        .unwrap()
    };
    scene.add_object(wall(-0.5, -1.0, 0.0));
    let screen = scene.add_object(wall(4.0, -8.0, 4.0));
    scene.add_light(DirectionalLight::new(Vec3::X, Vec3::splat(100.0)).unwrap());
    (scene, screen)
}

/// Snell's law in f64: `d` through a plane of unit normal `n` (facing either way) from index
/// `n1` into `n2`.
fn snell(d: DVec3, n: DVec3, n1: f64, n2: f64) -> DVec3 {
    let n = if d.dot(n) > 0.0 { -n } else { n };
    let cos_i = -d.dot(n);
    let eta = n1 / n2;
    let cos_t = (1.0 - eta * eta * (1.0 - cos_i * cos_i)).sqrt();
    (eta * d + (eta * cos_i - cos_t) * n).normalize()
}

#[test]
fn a_prism_deviates_each_band_by_snells_law_at_its_index() {
    let dispersion = Dispersion::FLINT;
    let (scene, screen) = prism(Refractive::dispersive(dispersion).unwrap());
    let n_bands = 16;
    // Without Fresnel every photon carries its cell's power times its band's colour, which
    // tells its band.
    let options = TraceOptions::default()
        .photons(64_000)
        .spectral_bands(n_bands)
        .fresnel(false);
    let traced = trace_photons(&scene, &options).unwrap();
    let split = bands(n_bands as usize);
    // The faces' outward normals, as the scene has them. A ray goes in by the left face and
    // out by the right one; or, entering near the base's edge, it meets the base inside first,
    // is totally reflected there and then leaves by the right face (at the incidence it came
    // in with: that path does not disperse).
    let object = &scene.objects()[0];
    let normal = |e: usize| object.elements()[e].normal().as_dvec3();
    let (base, right, left) = (normal(0), normal(1), normal(2));
    let mirror = |d: DVec3, n: DVec3| d - 2.0 * d.dot(n) * n;
    let expected: Vec<[DVec3; 2]> = split
        .iter()
        .map(|b| {
            let n = f64::from(dispersion.index(b.wavelength));
            let inside = snell(DVec3::X, left, 1.0, n);
            [
                snell(inside, right, n, 1.0),
                snell(mirror(inside, base), right, n, 1.0),
            ]
        })
        .collect();
    let cell = traced.stats.emitted_power.x * n_bands as f32 / traced.stats.emitted as f32;
    let mut seen = vec![[0usize; 2]; split.len()];
    for p in traced.photons.iter().filter(|p| p.object == screen) {
        let b = (0..split.len())
            .min_by(|&a, &b| {
                let d = |k: usize| (split[k].weight * cell - p.power).length();
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        assert!((split[b].weight * cell - p.power).length() < 1e-3 * p.power.length());
        let angles = expected[b].map(|e| p.direction.as_dvec3().angle_between(e).to_degrees());
        let path = if angles[0] < angles[1] { 0 } else { 1 };
        seen[b][path] += 1;
        assert!(
            angles[path] < 0.01,
            "band {b} ({} nm): {} degrees off Snell's law",
            split[b].wavelength,
            angles[path]
        );
    }
    assert!(seen.iter().all(|s| s[0] > 1000 && s[1] > 100), "{seen:?}");
    let expected: Vec<DVec3> = expected.iter().map(|e| e[0]).collect();
    // Violet is bent more than red.
    let deviation = |d: DVec3| d.z.atan2(d.x).to_degrees().abs();
    assert!(deviation(expected[0]) > deviation(expected[split.len() - 1]) + 1.0);
}

#[test]
fn without_dispersion_the_bands_add_up_to_white_light() {
    // A medium that does not disperse, split into bands: each band's grid is the white light's
    // grid, so each band's photons are the white light's, in its colour, and the bands' powers
    // add up to the white light's.
    let scene = |medium: Refractive| {
        let mut scene = Scene::new();
        scene.add_object(
            surfaces::height_field(
                8,
                8,
                Vec2::NEG_ONE,
                Vec2::ONE,
                |x, y| 1.0 + 0.05 * (2.0 * x).sin() + 0.03 * (3.0 * y).cos(),
                Material::Refractive(medium),
            )
            .unwrap(),
        );
        let floor = scene.add_object(
            surfaces::rectangle(
                Vec2::splat(-1.5),
                Vec2::splat(1.5),
                0.0,
                Material::receiver(),
            )
            .unwrap(),
        );
        scene.add_light(
            DirectionalLight::new(Vec3::new(0.1, 0.2, -1.0), Vec3::splat(50.0)).unwrap(),
        );
        (scene, floor)
    };
    let bands_n = 8;
    let (white, floor) = scene(Refractive::new(1.4).unwrap());
    let flat = Dispersion::Cauchy { a: 1.4, b: 0.0 };
    let (split, _) = scene(Refractive::dispersive(flat).unwrap());
    let options = TraceOptions::default().photons(5_000).jitter(false);
    let beam_options = BeamOptions::default().cells(5_000);
    let split_options = options
        .photons(5_000 * bands_n)
        .spectral_bands(bands_n as u32);
    let one = trace_photons(&white, &options).unwrap().photons;
    let all = trace_photons(&split, &split_options).unwrap().photons;
    assert_eq!(all.len(), one.len() * bands_n);
    let weights = bands(bands_n);
    for (i, p) in one.iter().enumerate() {
        let mut sum = Vec3::ZERO;
        for (b, band) in weights.iter().enumerate() {
            let q = &all[b * one.len() + i];
            assert_eq!((q.position, q.direction), (p.position, p.direction));
            assert!((q.power - p.power * band.weight).abs().max_element() <= 1e-6 * p.power.x);
            sum += q.power;
        }
        assert!((sum / p.power - 1.0).abs().max_element() < 1e-5);
    }
    // The beams' textures too.
    let bake = |scene: &Scene, options: &TraceOptions| {
        let map =
            PhotonMap::build_beams(trace_beams(scene, options, &beam_options).unwrap()).unwrap();
        let bake = BakeOptions::default()
            .resolution(32, 32)
            .estimator(Estimator::Beams);
        bake_texture(scene, floor, &map, &bake).unwrap()
    };
    let (a, b) = (bake(&white, &options), bake(&split, &split_options));
    let worst = (0..32 * 32)
        .map(|i| {
            (a.texel(i % 32, i / 32) - b.texel(i % 32, i / 32))
                .abs()
                .max_element()
        })
        .fold(0.0f32, f32::max);
    assert!(worst < 1e-4 * a.mean().max_element(), "{worst}");
    // A scene without a dispersive medium is not split, whatever the option says.
    let (scene, _) = prism(Refractive::new(1.5).unwrap());
    let one = trace_photons(&scene, &TraceOptions::default().photons(5_000)).unwrap();
    let many = trace_photons(
        &scene,
        &TraceOptions::default().photons(5_000).spectral_bands(16),
    )
    .unwrap();
    assert_eq!(one, many);
}

/// A Sellmeier resonance (a pole of the index at `sqrt(C)`) anywhere inside the visible range
/// is refused, found analytically: one between the 5 nm steps of a sampled check (here at
/// 502.5 nm) would give its band an index of 0, or of hundreds. Resonances outside the range
/// (the glasses' own, in the ultraviolet and infrared) are fine.
#[test]
fn a_sellmeier_resonance_inside_the_visible_range_is_refused() {
    for pole_nm in [502.5f32, 381.0, 719.9, 600.0] {
        let c = (pole_nm * 1e-3).powi(2);
        let medium = Dispersion::Sellmeier {
            b: [1.039_612, 0.231_792_34, 0.01],
            c: [0.006_000_699, 0.020_017_914, c],
        };
        let e = Refractive::dispersive(medium).unwrap_err();
        assert!(
            matches!(
                e,
                caustics::Error::InvalidOption {
                    name: "sellmeier_c",
                    ..
                }
            ),
            "{pole_nm}: {e:?}"
        );
        assert!(e.to_string().contains("visible"), "{e}");
    }
    // A resonance just below the range, strong enough to take n^2 below zero at its end: refused
    // as well.
    let dip = Dispersion::Sellmeier {
        b: [-0.9, 0.0, 0.0],
        c: [0.14, 0.0, 0.0],
    };
    assert!(Refractive::dispersive(dip).is_err());
    for good in [
        Dispersion::BK7,
        Dispersion::FLINT,
        Dispersion::DIAMOND,
        Dispersion::WATER,
    ] {
        let medium = Refractive::dispersive(good).unwrap();
        for b in bands(64) {
            let n = medium.ior_at(Some(b.wavelength));
            assert!(n > 1.3 && n < 2.5, "{good:?} {}: {n}", b.wavelength);
        }
    }
}

/// A dispersive trace sends at least one photon per spectral band: fewer photons than bands
/// asked for is an error saying so, not a trace of more photons than asked.
#[test]
fn fewer_photons_than_spectral_bands_is_an_error() {
    let (scene, _) = prism(Refractive::dispersive(Dispersion::FLINT).unwrap());
    for (photons, bands) in [(1, 64), (63, 64), (7, 8)] {
        let options = TraceOptions::default()
            .photons(photons)
            .spectral_bands(bands);
        let beam_options = BeamOptions::default().cells(photons);
        let e = trace_photons(&scene, &options).unwrap_err();
        assert!(
            matches!(
                e,
                caustics::Error::InvalidOption {
                    name: "photons",
                    ..
                }
            ),
            "{photons} {bands}: {e:?}"
        );
        assert!(e.to_string().contains("spectral_bands"), "{e}");
        assert!(trace_beams(&scene, &options, &beam_options).is_err());
    }
    let options = TraceOptions::default().photons(64).spectral_bands(64);
    let traced = trace_photons(&scene, &options).unwrap();
    assert!(traced.stats.emitted <= 64, "{}", traced.stats.emitted);
}
