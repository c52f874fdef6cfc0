//! The beam trace's caps ([`TraceOptions::MAX_BEAM_RAYS`], [`TraceOptions::MAX_BEAM_OUTPUT`])
//! and its pieces of wide rows, with smaller limits than the documented ones.

use glam::{Vec2, Vec3};

use crate::Error;
use crate::scene::{DirectionalLight, Material, Scene, surfaces};
use crate::trace::beam::{Limits, trace_beams_within};
use crate::trace::{
    BeamOptions, BeamTrace, TraceOptions, beam_cost, trace_beams, trace_beams_with_progress,
};

/// A jagged surface whose cells part ways and subdivide, over a floor.
fn jagged() -> Scene {
    let mut scene = Scene::new();
    let (lo, hi) = (Vec2::splat(-1.0), Vec2::splat(1.0));
    scene.add_object(
        surfaces::height_field(
            24,
            24,
            lo,
            hi,
            |x, y| 1.0 + 0.08 * (9.0 * x).sin() * (7.0 * y).cos() + 0.03 * (23.0 * x * y).sin(),
            Material::refractive(1.5).unwrap(),
        )
        .unwrap(),
    );
    scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-2.0),
            Vec2::splat(2.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    scene.add_light(DirectionalLight::new(Vec3::new(0.2, -0.1, -1.0), Vec3::splat(10.0)).unwrap());
    scene
}

pub(super) fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// A trace that needs one ray (or one beam) more than its cap fails with `BeamBudget` at any
/// thread count; one exactly at its cap gives the uncapped trace's bits.
#[test]
fn a_trace_past_its_budget_fails_cleanly_at_any_thread_count() {
    let scene = jagged();
    let (options, beams) = (
        TraceOptions::default(),
        BeamOptions::default().cells(3000).subdivisions(4),
    );
    let full = trace_beams(&scene, &options, &beams).unwrap();
    let made = full.beams.len() + full.photons.len();
    assert!(
        full.rays > 4 * full.cells,
        "the cells subdivide: {} rays",
        full.rays
    );
    let limits = Limits::default();
    for (capped, what) in [
        (
            Limits {
                rays: full.rays - 1,
                ..limits
            },
            "rays",
        ),
        (
            Limits {
                output: made - 1,
                ..limits
            },
            "beams and photons",
        ),
    ] {
        for threads in [1, 3] {
            let got = in_pool(threads, || {
                trace_beams_within(&scene, &options, &beams, None, capped)
            });
            assert!(
                matches!(got, Err(Error::BeamBudget { what: w, .. }) if w == what),
                "{what}, {threads} threads: {:?}",
                got.map(|t| t.rays)
            );
        }
    }
    let exact = Limits {
        rays: full.rays,
        output: made,
        ..limits
    };
    for threads in [1, 3] {
        let got: BeamTrace = in_pool(threads, || {
            trace_beams_within(&scene, &options, &beams, None, exact)
        })
        .unwrap();
        assert!(
            got == full,
            "{threads} threads: the trace at its caps differs"
        );
    }
}

/// A grid of long rows traced in pieces of rows gives the bits of whole rows, in emission
/// order.
#[test]
fn wide_rows_traced_in_pieces_give_the_same_bits() {
    let mut scene = Scene::new();
    // A long strip of wavy glass: the light's grid has rows of many cells.
    scene.add_object(
        surfaces::height_field(
            400,
            4,
            Vec2::new(-40.0, -0.5),
            Vec2::new(40.0, 0.5),
            |x, y| 1.0 + 0.05 * (3.0 * x).sin() + 0.02 * (5.0 * y).cos(),
            Material::refractive(1.33).unwrap(),
        )
        .unwrap(),
    );
    scene.add_object(
        surfaces::rectangle(
            Vec2::new(-42.0, -2.0),
            Vec2::new(42.0, 2.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    scene.add_light(DirectionalLight::new(Vec3::new(0.1, 0.05, -1.0), Vec3::splat(10.0)).unwrap());
    let (options, beams) = (
        TraceOptions::default(),
        BeamOptions::default().cells(40_000).subdivisions(2),
    );
    let whole = trace_beams_within(
        &scene,
        &options,
        &beams,
        None,
        Limits {
            wide: usize::MAX,
            ..Limits::default()
        },
    )
    .unwrap();
    assert!(!whole.beams.is_empty());
    for wide in [1, 7, 64] {
        let pieces = trace_beams_within(
            &scene,
            &options,
            &beams,
            None,
            Limits {
                wide,
                ..Limits::default()
            },
        )
        .unwrap();
        // The same beams and photons in the same order; the corner rays a piece shares with
        // the next are traced by both.
        assert!(pieces.beams == whole.beams, "beams, pieces of {wide} cells");
        assert!(
            pieces.photons == whole.photons,
            "photons, pieces of {wide} cells"
        );
        assert_eq!(
            (
                pieces.cells,
                pieces.stats.emitted_power,
                pieces.stats.stored_power
            ),
            (
                whole.cells,
                whole.stats.emitted_power,
                whole.stats.stored_power
            )
        );
        assert!(pieces.rays >= whole.rays);
    }
}

/// A trace whose cells' corner rays, or whose elements' lattices, alone pass the ray cap is
/// refused before a ray is traced: its progress never advances (a trace refused as it went
/// would first finish the bands within the cap).
#[test]
fn a_trace_that_must_pass_its_ray_cap_is_refused_before_it_starts() {
    use crate::progress::Progress;
    use crate::trace::BeamStart;
    let scene = jagged();
    for start in [BeamStart::Cells, BeamStart::Elements] {
        let options = TraceOptions::default();
        let beams = BeamOptions::default()
            .cells(3000)
            .subdivisions(0)
            .start(start);
        let full = trace_beams(&scene, &options, &beams).unwrap();
        let least = beam_cost(&scene, &options, &beams).unwrap().rays;
        assert!(
            least >= full.cells && least <= full.rays,
            "{start:?}: at least {least} of {} rays",
            full.rays
        );
        // At the least rays the trace may still pass as it goes; one fewer, it cannot start.
        let progress = Progress::new();
        let capped = Limits {
            rays: least - 1,
            ..Limits::default()
        };
        let got = trace_beams_within(&scene, &options, &beams, Some(&progress), capped);
        assert!(
            matches!(got, Err(Error::BeamCost { light: 0, light_rays, rays, max })
                if rays == least && light_rays == least && max == least - 1),
            "{start:?}: {:?}",
            got.map(|t| t.rays)
        );
        assert_eq!(
            progress.done(),
            0,
            "{start:?}: traced before it was refused"
        );
    }
}

/// With the documented cap: a trace of the most cells, each a beam of its own, is refused at
/// once, and so is a sun of the most directions over a fine glass ball.
#[test]
fn the_largest_traces_past_the_cap_are_refused_at_once() {
    use crate::progress::Progress;
    use crate::trace::BeamStart;
    let scene = jagged();
    let progress = Progress::new();
    let beams = BeamOptions::default()
        .cells(TraceOptions::MAX_PHOTONS)
        .start(BeamStart::Cells);
    let got = trace_beams_with_progress(&scene, &TraceOptions::default(), &beams, &progress);
    assert!(
        matches!(got, Err(Error::BeamCost { max, .. }) if max == TraceOptions::MAX_BEAM_RAYS),
        "{:?}",
        got.map(|t| t.rays)
    );
    assert_eq!(progress.done(), 0);

    // A sun of the most directions costs what its centre's parallel light does: its beams
    // are spread by the disc's image, not traced per direction.
    let with = |light: DirectionalLight| {
        let mut scene = jagged();
        scene.add_light(light);
        beam_cost(
            &scene,
            &TraceOptions::default(),
            &BeamOptions::default().cells(100_000),
        )
        .unwrap()
    };
    let parallel = DirectionalLight::new(Vec3::new(0.2, -0.1, -1.0), Vec3::splat(10.0)).unwrap();
    let disc = parallel
        .with_angular_diameter(DirectionalLight::SUN_ANGULAR_DIAMETER)
        .unwrap()
        .with_disc_directions(DirectionalLight::MAX_DISC_DIRECTIONS)
        .unwrap();
    assert_eq!(with(disc), with(parallel));
}

/// A flat pane of `n x n` elements (or one quadrilateral) over a larger floor.
pub(super) fn pane(n: Option<u32>) -> Scene {
    let mut scene = Scene::new();
    let (lo, hi) = (Vec2::splat(-1.0), Vec2::splat(1.0));
    let glass = Material::refractive(1.5).unwrap();
    scene.add_object(
        match n {
            Some(n) => surfaces::height_field(n, n, lo, hi, |_, _| 1.0, glass),
            None => surfaces::rectangle(lo, hi, 1.0, glass),
        }
        .unwrap(),
    );
    let floor = surfaces::rectangle(
        Vec2::splat(-3.0),
        Vec2::splat(3.0),
        0.0,
        Material::receiver(),
    );
    scene.add_object(floor.unwrap());
    scene
}

/// A sun of `directions` directions of its disc, a little off the vertical.
fn sun(directions: u32) -> DirectionalLight {
    DirectionalLight::new(Vec3::new(0.1, -0.05, -1.0), Vec3::splat(10.0))
        .unwrap()
        .with_angular_diameter(DirectionalLight::SUN_ANGULAR_DIAMETER)
        .unwrap()
        .with_disc_directions(directions)
        .unwrap()
}

/// Where no piece splits (a flat pane, its rays all taking one path onto the floor), the
/// estimate is the rays the trace takes from the elements (one pane and many, a parallel light
/// and a disc, two lights each counted); from the cells (whole bands of rows, and rows in
/// pieces), a part of them.
#[test]
fn the_estimate_is_the_rays_traced_where_no_piece_splits() {
    use crate::trace::BeamStart;
    // The pass of the transmitted light alone: a Fresnel reflection followed is a pass of its
    // own, on top of the first.
    let options = TraceOptions::default().reflections(0);
    let parallel = || DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(10.0)).unwrap();
    let mut cases = Vec::new();
    for n in [1, 6] {
        for disc in [false, true] {
            let mut scene = pane(Some(n));
            if disc {
                scene.add_light(sun(7));
            } else {
                scene.add_light(parallel());
            }
            cases.push((scene, BeamStart::Elements, Limits::default()));
        }
    }
    let mut two = pane(Some(6));
    two.add_light(parallel());
    two.add_light(sun(3));
    cases.push((two, BeamStart::Elements, Limits::default()));
    for wide in [Limits::default().wide, 7] {
        // One quadrilateral: every corner ray meets the one element.
        let mut scene = pane(None);
        scene.add_light(DirectionalLight::new(Vec3::new(0.1, 0.2, -1.0), Vec3::ONE).unwrap());
        let limits = Limits {
            wide,
            ..Limits::default()
        };
        cases.push((scene, BeamStart::Cells, limits));
    }
    for (k, (scene, start, limits)) in cases.iter().enumerate() {
        for cells in [50, 2000] {
            let beams = BeamOptions::default()
                .cells(cells)
                .subdivisions(3)
                .start(*start);
            let cost = beam_cost(scene, &options, &beams).unwrap();
            let traced = trace_beams_within(scene, &options, &beams, None, *limits).unwrap();
            let at_limits = super::super::beam::first_pass_of(scene, &options, &beams, *limits);
            if *start == BeamStart::Elements {
                assert!(
                    traced.photons.is_empty() && !traced.beams.is_empty(),
                    "case {k}, {cells} cells: a piece split"
                );
                assert_eq!(at_limits.rays, traced.rays, "case {k}, {cells} cells");
            } else {
                // Cells that the pane's outline crosses (its oblique image does not fill the
                // grid) are probed and subdivided where their rays part: the first pass is a
                // part of the rays, never more.
                assert!(!traced.beams.is_empty(), "case {k}, {cells} cells");
                assert!(at_limits.rays <= traced.rays, "case {k}, {cells} cells");
            }
            assert_eq!(cost.budget, TraceOptions::MAX_BEAM_RAYS);
            assert!(cost.within_budget());
            assert_eq!(cost.lights.len(), scene.lights().len());
            assert_eq!(cost.lights.iter().sum::<usize>(), cost.rays);
            assert!(cost.lights.iter().all(|&r| r > 0), "case {k}: {cost:?}");
            if limits.wide == Limits::default().wide {
                assert_eq!(cost, at_limits, "case {k}, {cells} cells");
            }
        }
    }
}

/// A sun's disc costs beams from the elements the first pass of its centre's parallel light
/// (its beams are spread by the disc's image, not traced per direction): one whose first pass
/// passes the budget is refused before a ray is traced (the progress started on the job and
/// never advanced), while the same sun within the budget, and at it exactly, gives the bits of
/// the trace without a cap.
#[test]
fn a_sun_disc_past_the_budget_is_refused_before_a_ray_is_traced() {
    use crate::progress::Progress;
    let mut scene = pane(Some(8));
    scene.add_light(sun(16));
    let options = TraceOptions::default();
    // Fewer cells than elements: each element is a beam of three rays in every direction.
    let beams = BeamOptions::default().cells(100);
    let cost = beam_cost(&scene, &options, &beams).unwrap();
    let mut parallel = pane(Some(8));
    parallel
        .add_light(DirectionalLight::new(Vec3::new(0.1, -0.05, -1.0), Vec3::splat(10.0)).unwrap());
    let one = beam_cost(&parallel, &options, &beams).unwrap();
    assert_eq!(cost, one, "the disc costs its centre's parallel light");
    let full = trace_beams(&scene, &options, &beams).unwrap();
    assert!(full.rays >= cost.rays);
    for threads in [1, 3] {
        let progress = Progress::new();
        let capped = Limits {
            rays: cost.rays - 1,
            ..Limits::default()
        };
        let got = in_pool(threads, || {
            trace_beams_within(&scene, &options, &beams, Some(&progress), capped)
        });
        assert!(
            matches!(got, Err(Error::BeamCost { light: 0, light_rays, rays, max })
                if light_rays == cost.rays && rays == cost.rays && max == cost.rays - 1),
            "{threads} threads: {:?}",
            got.map(|t| t.rays)
        );
        assert!(progress.total() > 0, "the job was counted");
        assert_eq!(
            progress.done(),
            0,
            "{threads} threads: traced before it was refused"
        );
        let within = Limits {
            rays: full.rays,
            ..Limits::default()
        };
        let got = in_pool(threads, || {
            trace_beams_within(&scene, &options, &beams, None, within)
        })
        .unwrap();
        assert!(
            got == full,
            "{threads} threads: the trace within the budget differs"
        );
    }
    let message = Error::BeamCost {
        light: 0,
        light_rays: cost.rays,
        rays: cost.rays,
        max: cost.rays - 1,
    }
    .to_string();
    let rays = format!("{} rays", cost.rays);
    for word in ["light 0", &rays, "BeamOptions::cells", "photons"] {
        assert!(message.contains(word), "{message}");
    }
}
