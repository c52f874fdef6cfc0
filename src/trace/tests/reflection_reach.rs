//! The passes of the Fresnel reflections of beams from the elements trace only the pieces whose
//! rays met enough partial reflections in the pass of the transmitted light: against tracing
//! every piece in every pass (the brute force), the same beams, photons and fates bit for bit,
//! with fewer rays, at any thread count.

use glam::{Vec2, Vec3};

use super::beam_limits::in_pool;
use crate::scene::{
    DirectionalLight, Light, Material, Object, PointLight, Scene, SpotLight, surfaces,
};
use crate::trace::beam::{Limits, trace_beams_within};
use crate::trace::{BeamOptions, BeamTrace, Normals, TraceOptions};

/// A closed glass box between `lo` and `hi`, its faces wound outwards.
fn glass_box(lo: Vec3, hi: Vec3) -> Object {
    let c = |i: u32| {
        Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        )
    };
    let faces: [[u32; 4]; 6] = [
        [0, 2, 3, 1],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 6, 7, 3],
        [0, 4, 6, 2],
        [1, 3, 7, 5],
    ];
    Object::new((0..8).map(c), faces, Material::refractive(1.5).unwrap()).unwrap()
}

/// Wavy water over a glass box over a floor, lit by `light`: paths through up to four partial
/// reflections, some pieces' rays meeting far fewer than others'.
fn scene(light: Light) -> Scene {
    let mut scene = Scene::new();
    scene.add_object(
        surfaces::height_field(
            12,
            12,
            Vec2::splat(-1.0),
            Vec2::splat(1.0),
            |x, y| 1.4 + 0.06 * (7.0 * x).sin() * (5.0 * y).cos(),
            Material::refractive(1.33).unwrap(),
        )
        .unwrap(),
    );
    scene.add_object(glass_box(
        Vec3::new(-0.3, -0.4, 0.3),
        Vec3::new(0.5, 0.2, 0.7),
    ));
    scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-3.0),
            Vec2::splat(3.0),
            0.0,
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
        PointLight::new(Vec3::new(0.2, 0.1, 4.0), Vec3::splat(40.0))
            .unwrap()
            .into(),
        SpotLight::new(
            Vec3::new(-0.3, 0.2, 4.0),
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
