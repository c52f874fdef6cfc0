//! The progress of a beam trace: it reaches its total exactly when the trace is done (the passes
//! of the Fresnel reflections counted in it), never passes it, and advances cell by cell (piece
//! by piece of the elements) rather than block by block; the trace's bits do not depend on it.
//! The steps are read through the progress's test hook ([`Steps`](crate::progress::Steps)),
//! whose counts do not depend on the threads' timing.

use std::sync::atomic::Ordering::Relaxed;

use glam::{Vec2, Vec3};

use super::beam_limits::{in_pool, pane};
use super::watertight::gridded_cube;
use crate::progress::Progress;
use crate::scene::{DirectionalLight, Light, Material, PointLight, Scene, SpotLight, surfaces};
use crate::trace::{BeamOptions, BeamStart, BeamTrace, TraceOptions};
use crate::trace::{trace_beams, trace_beams_with_progress};

/// A glass cube (of quads, `[-1, 1]^3`) over a floor: a path meets two partial reflections
/// (entering, leaving), so with reflections followed a grid has two passes of them.
fn glass_box(light: impl Into<Light>) -> Scene {
    let mut scene = Scene::new();
    scene.add_object(gridded_cube(1, false));
    let floor = surfaces::rectangle(
        Vec2::splat(-5.0),
        Vec2::splat(5.0),
        -2.0,
        Material::receiver(),
    );
    scene.add_object(floor.unwrap());
    scene.add_light(light);
    scene
}

/// A flat pane of 8 x 8 quads (128 triangles) over a floor, lit from a little off the vertical.
fn lit_pane() -> Scene {
    let mut scene = pane(Some(8));
    scene.add_light(oblique());
    scene
}

fn oblique() -> DirectionalLight {
    DirectionalLight::new(Vec3::new(0.2, -0.1, -1.0), Vec3::splat(10.0)).unwrap()
}

/// The trace with a progress, checked to be the bits of the trace without one, its progress
/// at its total exactly (never past it on the way), the job every cell once, twice with
/// reflections followed.
fn traced(scene: &Scene, options: &TraceOptions, beams: &BeamOptions) -> (BeamTrace, Progress) {
    let progress = Progress::new();
    let with = trace_beams_with_progress(scene, options, beams, &progress).unwrap();
    let without = trace_beams(scene, options, beams).unwrap();
    assert!(with == without, "the progress changed the trace");
    let what = format!("{:?}, {} reflections", beams.start, options.reflections);
    assert_eq!(progress.done(), progress.total(), "{what}");
    assert!(
        !progress.steps.passed.load(Relaxed),
        "{what}: past the total"
    );
    let times = 1 + u64::from(options.reflections > 0);
    assert_eq!(progress.total(), times * with.cells as u64, "{what}");
    (with, progress)
}

/// Every light kind, from the cells and from the elements, with reflections followed and not:
/// the progress is at its total when the trace returns, and not before its last pass.
#[test]
fn a_beam_trace_ends_at_its_total_exactly() {
    let lights: [Light; 4] = [
        oblique().into(),
        oblique()
            .with_angular_diameter(DirectionalLight::SUN_ANGULAR_DIAMETER)
            .unwrap()
            .with_disc_directions(4)
            .unwrap()
            .into(),
        PointLight::new(Vec3::new(0.3, 0.2, 4.0), Vec3::splat(20.0))
            .unwrap()
            .into(),
        // A narrow cone: many of its cells lie outside it and carry nothing.
        SpotLight::new(
            Vec3::new(0.0, 0.0, 4.0),
            Vec3::NEG_Z,
            Vec3::splat(20.0),
            0.05,
            0.1,
        )
        .unwrap()
        .into(),
    ];
    for light in lights {
        for start in [BeamStart::Cells, BeamStart::Elements] {
            for reflections in [0, 1] {
                let scene = glass_box(light);
                let options = TraceOptions::default().reflections(reflections);
                let beams = BeamOptions::default().cells(300).start(start);
                let (trace, _) = traced(&scene, &options, &beams);
                assert!(!trace.beams.is_empty());
            }
        }
    }
}

/// From the cells, every cell is a step of its own: each of the grid's cells one unit in the
/// pass of the transmitted light, and the cells again shared between the two passes of the
/// reflections (each cell at most one unit), at any thread count.
#[test]
fn beams_from_cells_report_cell_by_cell() {
    let cases = [
        (glass_box(oblique()), 1),
        (glass_box(oblique()), 0),
        (
            glass_box(PointLight::new(Vec3::new(0.3, 0.2, 4.0), Vec3::splat(20.0)).unwrap()),
            0,
        ),
    ];
    for (scene, reflections) in cases {
        for threads in [1, 3] {
            let options = TraceOptions::default().reflections(reflections);
            let beams = BeamOptions::default().cells(400).start(BeamStart::Cells);
            let (trace, progress) = in_pool(threads, || traced(&scene, &options, &beams));
            let steps = progress.steps.count.load(Relaxed);
            assert_eq!(
                steps,
                progress.total(),
                "{threads} threads, {reflections} reflections: {steps} steps for {} cells",
                trace.cells
            );
            assert_eq!(progress.steps.largest.load(Relaxed), 1);
        }
    }
}

/// From the elements, every piece is a step of its own: the pane's 128 triangles are each a
/// piece (none is larger than a block of cells), so the pass of the transmitted light takes a
/// step for each, and with reflections the pass of the reflection as many again.
#[test]
fn beams_from_elements_report_piece_by_piece() {
    let scene = lit_pane();
    for reflections in [0, 1] {
        let options = TraceOptions::default().reflections(reflections);
        let beams = BeamOptions::default().cells(1000);
        let (trace, progress) = in_pool(2, || traced(&scene, &options, &beams));
        let passes = 1 + u64::from(reflections);
        let steps = progress.steps.count.load(Relaxed);
        let largest = progress.steps.largest.load(Relaxed);
        assert!(
            steps >= passes * 128,
            "{reflections} reflections: {steps} steps"
        );
        assert!(
            largest <= (trace.cells as u64).div_ceil(128),
            "{reflections} reflections: a step of {largest} of {} cells",
            trace.cells
        );
    }
}
