//! Flat versus interpolated normals for refraction.

use caustics::scene::{DirectionalLight, Material, Object, Scene, surfaces};
use caustics::trace::{Normals, Photon, TraceOptions, trace_photons};
use glam::{Vec2, Vec3};

fn pool(water: Object) -> Scene {
    let mut scene = Scene::new();
    scene.add_object(water);
    // Two flat glass plates beside the water, above and below any wave, fix the refractive
    // bounds, so that scenes with different tessellations of the water get the same grid of rays.
    for z in [1.4, 1.6] {
        let plate = surfaces::rectangle(
            Vec2::new(2.5, 0.0),
            Vec2::new(3.0, 2.0),
            z,
            Material::refractive(1.5).unwrap(),
        )
        .unwrap();
        scene.add_object(plate);
    }
    scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-4.0),
            Vec2::splat(6.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(1000.0)).unwrap());
    scene
}

fn trace(scene: &Scene, normals: Normals) -> Vec<Photon> {
    trace_photons(
        scene,
        &TraceOptions::default()
            .photons(20_000)
            .jitter(false)
            .normals(normals),
    )
    .map(|t| t.photons)
    .unwrap()
}

#[test]
fn interpolation_reproduces_vertex_normals_and_is_linear_between() {
    let tri = Object::new(
        vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        [[0u32, 1, 2]],
        Material::refractive(1.5).unwrap(),
    )
    .unwrap()
    .with_normals(vec![
        Vec3::Z,
        Vec3::new(0.6, 0.0, 0.8),
        Vec3::new(0.0, 0.6, 0.8),
    ])
    .unwrap();
    assert!((tri.interpolated_normal(0, Vec3::ZERO) - Vec3::Z).length() < 1e-6);
    assert!((tri.interpolated_normal(0, Vec3::X) - Vec3::new(0.6, 0.0, 0.8)).length() < 1e-6);
    let mid = tri.interpolated_normal(0, Vec3::new(0.5, 0.0, 0.0));
    assert!((mid - (Vec3::Z + Vec3::new(0.6, 0.0, 0.8)).normalize()).length() < 1e-6);
    // A quad: interpolated over the fan triangle holding the point.
    let quad = Object::new(
        vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
        [[0u32, 1, 2, 3]],
        Material::receiver(),
    )
    .unwrap()
    .with_normals(vec![
        Vec3::Z,
        Vec3::Z,
        Vec3::new(0.0, 0.6, 0.8),
        Vec3::new(0.0, 0.6, 0.8),
    ])
    .unwrap();
    let n = quad.interpolated_normal(0, Vec3::new(0.9, 0.1, 0.0));
    assert!(n.y > 0.0 && n.y < 0.6, "{n}");
}

#[test]
fn flat_surfaces_refract_the_same_either_way() {
    let flat = surfaces::height_field(
        16,
        16,
        Vec2::ZERO,
        Vec2::splat(2.0),
        |_, _| 1.5,
        Material::refractive(1.33).unwrap(),
    )
    .unwrap();
    let scene = pool(flat);
    assert_eq!(
        trace(&scene, Normals::Flat),
        trace(&scene, Normals::Interpolated)
    );
}

/// On a coarse tessellation of a smooth wave, interpolated normals land photons much closer to
/// where a fine tessellation sends them than flat normals do.
#[test]
fn interpolated_normals_approach_the_smooth_surface() {
    // A height field (its edges do not move, unlike a Gerstner mesh's) with analytic normals.
    let (a, k) = (0.05f32, Vec2::new(5.0, 1.5));
    let height = move |x: f32, y: f32| 1.5 + a * (k.dot(Vec2::new(x, y))).sin();
    let mesh = |n: u32| {
        let m = surfaces::height_field(
            n,
            n,
            Vec2::ZERO,
            Vec2::splat(2.0),
            height,
            Material::refractive(1.33).unwrap(),
        )
        .unwrap();
        let normals: Vec<_> = m
            .positions()
            .iter()
            .map(|p| {
                let slope = k * a * (k.dot(Vec2::new(p.x, p.y))).cos();
                Vec3::new(-slope.x, -slope.y, 1.0).normalize()
            })
            .collect();
        m.with_normals(normals).unwrap()
    };
    let fine = trace(&pool(mesh(512)), Normals::Interpolated);
    let coarse = pool(mesh(12));
    let flat = trace(&coarse, Normals::Flat);
    let smooth = trace(&coarse, Normals::Interpolated);
    // The same emission grid in every run: photon i is the same ray.
    assert_eq!(fine.len(), flat.len());
    assert_eq!(fine.len(), smooth.len());
    let err = |a: &[Photon]| {
        a.iter()
            .zip(&fine)
            .map(|(p, q)| f64::from((p.position - q.position).length()))
            .sum::<f64>()
            / a.len() as f64
    };
    let (e_flat, e_smooth) = (err(&flat), err(&smooth));
    println!(
        "mean landing error vs a 512^2 mesh: flat {e_flat:.5} m, interpolated {e_smooth:.5} m"
    );
    assert!(
        e_smooth < 0.5 * e_flat,
        "flat {e_flat}, interpolated {e_smooth}"
    );
}
