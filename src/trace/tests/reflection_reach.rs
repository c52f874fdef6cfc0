//! The passes of the Fresnel reflections of beams from the elements trace only the pieces whose
//! rays met enough partial reflections in the pass of the transmitted light: against tracing
//! every piece in every pass (the brute force), the same beams, photons and fates bit for bit,
//! with fewer rays, at any thread count.

use glam::{Vec2, Vec3};

use super::beam_limits::in_pool;
use super::watertight::gridded_cube;
use crate::scene::{DirectionalLight, Light, Material, PointLight, Scene, SpotLight, surfaces};
use crate::trace::beam::{Limits, trace_beams_within};
use crate::trace::{BeamOptions, BeamTrace, Normals, TraceOptions};

/// Wavy water wider than a glass cube ([-1, 1]^3, of quads) under it, over a floor, lit by
/// `light`: paths through the water alone meet two partial reflections, paths through the
/// cube too up to four, so the pieces' rays meet different numbers of them.
fn scene(light: Light) -> Scene {
    let mut scene = Scene::new();
    scene.add_object(
        surfaces::height_field(
            12,
            12,
            Vec2::splat(-2.0),
            Vec2::splat(2.0),
            |x, y| 1.6 + 0.1 * (3.5 * x).sin() * (2.5 * y).cos(),
            Material::refractive(1.33).unwrap(),
        )
        .unwrap(),
    );
    scene.add_object(gridded_cube(1, false));
    scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-5.0),
            Vec2::splat(5.0),
            -2.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    scene.add_light(light);
    scene
}

/// Everything of a trace but its ray count.
fn same_but_rays(a: &BeamTrace, b: &BeamTrace) -> bool {
    a.beams == b.beams && a.photons == b.photons && a.stats == b.stats && a.cells == b.cells
}

#[test]
fn reflection_passes_skip_only_pieces_that_carry_nothing_in_them() {
    let sun = DirectionalLight::new(Vec3::new(0.3, -0.2, -1.0), Vec3::splat(10.0)).unwrap();
    let lights: [Light; 3] = [
        sun.into(),
        PointLight::new(Vec3::new(0.4, 0.2, 6.0), Vec3::splat(40.0))
            .unwrap()
            .into(),
        SpotLight::new(
            Vec3::new(-0.6, 0.4, 6.0),
            Vec3::new(0.1, -0.05, -1.0),
            Vec3::splat(40.0),
            0.2,
            0.4,
        )
        .unwrap()
        .into(),
    ];
    let mut saved = 0;
    for light in lights {
        let scene = scene(light);
        for normals in [Normals::Flat, Normals::Interpolated] {
            let options = TraceOptions::default().normals(normals);
            let beams = BeamOptions::default().cells(400);
            let every = Limits {
                every_piece: true,
                ..Limits::default()
            };
            let brute = trace_beams_within(&scene, &options, &beams, None, every).unwrap();
            assert!(!brute.beams.is_empty());
            for threads in [1, 3] {
                let got = in_pool(threads, || {
                    trace_beams_within(&scene, &options, &beams, None, Limits::default())
                })
                .unwrap();
                assert!(
                    same_but_rays(&got, &brute),
                    "{normals:?}, {threads} threads: the trace differs from every piece's"
                );
                assert!(got.rays <= brute.rays);
                saved += brute.rays - got.rays;
            }
        }
    }
    assert!(saved > 0, "some pass skipped a piece");
}
