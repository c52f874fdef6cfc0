//! What the light sees of each element (`visibility.rs`) against a brute-force oracle: the
//! element a ray meets first, point by point.

use glam::{DVec2, Vec3};

use super::elements::pieces;
use super::shells::hidden_sides_of;
use super::visibility::{Depth, seen};
use crate::scene::{DirectionalLight, Material, Object, ObjectId, Scene};
use crate::trace::TraceOptions;
use crate::trace::emission::light_grids;

/// Where `p` is against triangle `t`: `Some(true)` inside by more than `margin`, `Some(false)`
/// outside by more than it, `None` on its outline.
fn inside(t: &[DVec2; 3], p: DVec2, margin: f64) -> Option<bool> {
    let s = (t[1] - t[0]).perp_dot(t[2] - t[0]).signum();
    let d = (0..3)
        .map(|k| {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            (b - a).perp_dot(p - a) * s / (b - a).length()
        })
        .fold(f64::MAX, f64::min);
    if d > margin {
        Some(true)
    } else if d < -margin {
        Some(false)
    } else {
        None
    }
}

/// A scrambled heap of triangles (some crossing each other, some on top of others), every
/// one its own open glass sheet, and a floor.
fn heap(seed: u64) -> Scene {
    let mut scene = Scene::new();
    let mut state = seed;
    let mut next = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((state >> 33) as f32) / (1u64 << 31) as f32
    };
    for _ in 0..24 {
        let c = Vec3::new(next() * 2.0 - 1.0, next() * 2.0 - 1.0, 1.0 + next());
        let r = 0.1 + 0.5 * next();
        let corner =
            |n: &mut dyn FnMut() -> f32| c + Vec3::new(n() - 0.5, n() - 0.5, n() - 0.5) * 2.0 * r;
        let t = [corner(&mut next), corner(&mut next), corner(&mut next)];
        if let Ok(o) = Object::new(t, [[0u32, 1, 2]], Material::refractive(1.5).unwrap()) {
            scene.add_object(o);
        }
    }
    scene.add_object(
        crate::scene::surfaces::rectangle(
            glam::Vec2::splat(-3.0),
            glam::Vec2::splat(3.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    scene.add_light(DirectionalLight::new(Vec3::new(0.3, -0.2, -1.0), Vec3::splat(1.0)).unwrap());
    scene
}

/// At points over the grid, the pieces the light sees are those of the element a ray from
/// there meets first: exactly one piece holds the point if an element does, of that element.
#[test]
fn the_pieces_hold_each_point_once_for_the_element_met_first() {
    for seed in 1..6 {
        let scene = heap(seed);
        let grids = light_grids(
            &scene,
            &TraceOptions::default(),
            (400, "cells"),
            crate::trace::emission::Discs::Spread,
            None,
        )
        .unwrap()
        .unwrap();
        let grid = &grids[0].0;
        let hidden = hidden_sides_of(&scene);
        let pieces = pieces(&scene, grid, &hidden);
        // Every element's triangle on the grid's plane with its depths.
        let mut elements = Vec::new();
        let (mut q, mut t) = (Vec::new(), Vec::new());
        for (i, o) in scene.objects().iter().enumerate() {
            for e in 0..o.elements().len() {
                seen(grid, o, e, &mut q, &mut t);
                for [a, b, c] in crate::geometry::triangulate(&q) {
                    elements.push((
                        (ObjectId(i as u32), e as u32),
                        [q[a], q[b], q[c]],
                        [t[a], t[b], t[c]],
                    ));
                }
            }
        }
        let (nu, nv) = grid.dims();
        let (mut checked, mut covered, mut overlaps) = (0, 0, 0);
        for j in 0..120 {
            for i in 0..120 {
                let p = DVec2::new(
                    (i as f64 + 0.37) / 120.0 * nu as f64,
                    (j as f64 + 0.61) / 120.0 * nv as f64,
                );
                // The element met first, unless the point is on an outline or two depths tie.
                let mut hits = Vec::new();
                let mut unsure = false;
                for (id, tri, depth) in &elements {
                    match inside(tri, p, 1e-6) {
                        None => unsure = true,
                        Some(false) => {}
                        Some(true) => {
                            let d = Depth::through(tri, *depth).unwrap().at(p);
                            hits.push((d, *id));
                        }
                    }
                }
                hits.sort_by(|a, b| a.0.total_cmp(&b.0));
                if unsure || (hits.len() > 1 && hits[1].0 - hits[0].0 < 1e-5) {
                    continue;
                }
                let first = hits
                    .first()
                    .map(|h| h.1)
                    .filter(|id| scene.objects()[id.0.0 as usize].material().is_specular());
                let mut holding = Vec::new();
                for piece in &pieces {
                    match inside(&piece.t, p, 1e-6) {
                        None => unsure = true,
                        Some(true) => holding.push(piece.seed),
                        Some(false) => {}
                    }
                }
                if unsure {
                    continue;
                }
                checked += 1;
                covered += usize::from(first.is_some());
                // Points where elements overlap: a piece uncut would hold them twice.
                overlaps += usize::from(hits.len() > 1 && first.is_some());
                assert_eq!(
                    holding,
                    first.into_iter().collect::<Vec<_>>(),
                    "heap {seed}, point {p}: pieces {holding:?}, met first {first:?}"
                );
            }
        }
        assert!(
            checked > 10_000 && covered > 1_000 && overlaps > 200,
            "{checked} points, {covered} under an element, {overlaps} under two or more"
        );
    }
}
