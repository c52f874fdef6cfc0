//! Progress reporting and cancellation of tracing and baking, from another thread.

use std::sync::Arc;
use std::time::Duration;

use caustics::Error;
use caustics::bake::{BakeOptions, Baker, CausticTexture};
use caustics::photon_map::PhotonMap;
use caustics::progress::Progress;
use caustics::scene::{DirectionalLight, Material, ObjectId, Scene, surfaces};
use caustics::trace::{BeamOptions, TraceOptions, trace_photons, trace_photons_with_progress};
use glam::{Vec2, Vec3};

fn pool() -> (Scene, ObjectId) {
    let mut s = Scene::new();
    let water = surfaces::height_field(
        64,
        64,
        Vec2::splat(-2.0),
        Vec2::splat(2.0),
        |x, y| 1.0 + 0.03 * (5.0 * x).sin() * (4.0 * y).cos(),
        Material::refractive(1.33).unwrap(),
    )
    .unwrap();
    s.add_object(water);
    let floor = s.add_object(
        surfaces::rectangle(
            Vec2::splat(-3.0),
            Vec2::splat(3.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    s.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(100.0)).unwrap());
    (s, floor)
}

#[test]
fn progress_reaches_the_total_and_changes_nothing() {
    let (scene, floor) = pool();
    let options = TraceOptions::default().photons(50_000);
    let progress = Progress::new();
    let (with, stats) = trace_photons_with_progress(&scene, &options, &progress)
        .unwrap()
        .into_parts();
    assert_eq!(progress.total(), stats.emitted as u64);
    assert_eq!(progress.done(), progress.total());
    assert_eq!(progress.fraction(), 1.0);
    let (without, _) = trace_photons(&scene, &options).unwrap().into_parts();
    assert_eq!(with, without);
    let baker = Baker::new(&scene, floor, &BakeOptions::default().resolution(40, 30)).unwrap();
    let map = PhotonMap::build(with).unwrap();
    let mut tex = CausticTexture::black(floor, 40, 30);
    baker.bake_with_progress(&map, &mut tex, &progress).unwrap();
    assert_eq!((progress.done(), progress.total()), (1200, 1200));
    assert_eq!(tex, baker.bake(&map).unwrap());
}

/// A beam trace reports its cells (from the elements and from the cells, with a reflection
/// pass) through the same driver as photons: the progress reaches the total, the beams are the
/// same bits as without it, and a cancelled progress stops the trace.
#[test]
fn beam_progress_reaches_the_total_changes_nothing_and_cancels() {
    use caustics::trace::{BeamStart, trace_beams, trace_beams_with_progress};
    let (scene, _) = pool();
    let options = TraceOptions::default();
    for start in [BeamStart::Elements, BeamStart::Cells] {
        let beams = BeamOptions::default().cells(3_000).start(start);
        let progress = Progress::new();
        let with = trace_beams_with_progress(&scene, &options, &beams, &progress).unwrap();
        assert!(progress.total() > 0, "{start:?}");
        assert_eq!(progress.done(), progress.total(), "{start:?}");
        assert_eq!(
            with,
            trace_beams(&scene, &options, &beams).unwrap(),
            "{start:?}"
        );
        progress.cancel();
        let cancelled = trace_beams_with_progress(&scene, &options, &beams, &progress);
        assert!(matches!(cancelled, Err(Error::Cancelled)), "{start:?}");
    }
}

#[test]
fn cancelling_from_another_thread_stops_with_an_error_and_no_partial_result() {
    let (scene, floor) = pool();
    // Enough photons that tracing lasts well beyond the moment of cancelling.
    let options = TraceOptions::default().photons(20_000_000);
    let progress = Arc::new(Progress::new());
    let watcher = Arc::clone(&progress);
    let canceller = std::thread::spawn(move || {
        while watcher.done() == 0 {
            std::thread::sleep(Duration::from_millis(1));
        }
        watcher.cancel();
    });
    let result = trace_photons_with_progress(&scene, &options, &progress)
        .map(caustics::trace::PhotonTrace::into_parts);
    canceller.join().unwrap();
    assert!(
        matches!(result, Err(Error::Cancelled)),
        "{:?}",
        result.map(|r| r.1)
    );
    assert!(
        progress.done() < progress.total(),
        "stopped early: {} of {}",
        progress.done(),
        progress.total()
    );

    // Baking: cancelled before it starts, the texture is left all zero, not partly baked.
    let map = PhotonMap::build(
        trace_photons(&scene, &TraceOptions::default().photons(20_000))
            .map(caustics::trace::PhotonTrace::into_parts)
            .unwrap()
            .0,
    )
    .unwrap();
    let baker = Baker::new(&scene, floor, &BakeOptions::default().resolution(64, 64)).unwrap();
    let mut tex = baker.bake(&map).unwrap();
    assert!(tex.mean().x > 0.0);
    let stop = Progress::new();
    stop.cancel();
    assert!(matches!(
        baker.bake_with_progress(&map, &mut tex, &stop),
        Err(Error::Cancelled)
    ));
    assert_eq!(tex.mean(), Vec3::ZERO);
}

#[test]
fn a_reset_progress_can_be_reused() {
    let (scene, _) = pool();
    let progress = Progress::new();
    progress.cancel();
    assert!(matches!(
        trace_photons_with_progress(&scene, &TraceOptions::default().photons(1000), &progress)
            .map(caustics::trace::PhotonTrace::into_parts),
        Err(Error::Cancelled)
    ));
    progress.reset();
    assert!(!progress.is_cancelled());
    assert!(
        trace_photons_with_progress(&scene, &TraceOptions::default().photons(1000), &progress)
            .map(caustics::trace::PhotonTrace::into_parts)
            .is_ok()
    );
    assert_eq!(progress.fraction(), 1.0);
}

/// A BRDF that cancels a bake at its first evaluation and counts the evaluations: how much of
/// the texture the bake still deposits after it is cancelled.
#[derive(Debug)]
struct CancelAtFirst {
    progress: Arc<Progress>,
    evaluations: Arc<std::sync::atomic::AtomicUsize>,
}

impl caustics::brdf::Brdf for CancelAtFirst {
    fn eval(&self, _incident: Vec3, _normal: Vec3) -> caustics::Rgb {
        self.progress.cancel();
        self.evaluations
            .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        Vec3::splat(1.0 / std::f32::consts::PI)
    }
}

/// The estimators that deposit (Beams, Footprint) look at the flag band by band: cancelled at
/// the first texel, a bake of a large texture stops after the bands already under way, and the
/// texture is left all zero. (The deposit used to run to the end before reporting `Cancelled`.)
#[test]
fn cancelling_a_deposit_stops_it_band_by_band() {
    use caustics::bake::Estimator;
    use caustics::scene::Receiver;
    use caustics::trace::trace_beams;
    let progress = Arc::new(Progress::new());
    let evaluations = Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let brdf = CancelAtFirst {
        progress: Arc::clone(&progress),
        evaluations: Arc::clone(&evaluations),
    };
    let mut scene = Scene::new();
    scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-1.0),
            Vec2::splat(1.0),
            1.0,
            Material::refractive(1.33).unwrap(),
        )
        .unwrap(),
    );
    let floor = scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-1.0),
            Vec2::splat(1.0),
            0.0,
            Material::Receiver(Receiver::new().with_brdf(brdf)),
        )
        .unwrap(),
    );
    scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(100.0)).unwrap());
    let beams = PhotonMap::build_beams(
        trace_beams(
            &scene,
            &TraceOptions::default(),
            &BeamOptions::default().cells(4096),
        )
        .unwrap(),
    )
    .unwrap();
    let photons = PhotonMap::build(
        trace_photons(&scene, &TraceOptions::default().photons(400_000))
            .unwrap()
            .photons,
    )
    .unwrap();
    let (width, height) = (256, 512);
    for (estimator, map) in [(Estimator::Beams, &beams), (Estimator::Footprint, &photons)] {
        progress.reset();
        evaluations.store(0, std::sync::atomic::Ordering::Relaxed);
        let options = BakeOptions::default()
            .resolution(width, height)
            .estimator(estimator);
        let baker = Baker::new(&scene, floor, &options).unwrap();
        let mut tex = CausticTexture::black(floor, width, height);
        let result = baker.bake_with_progress(map, &mut tex, &progress);
        assert!(matches!(result, Err(Error::Cancelled)), "{estimator:?}");
        assert_eq!(tex.mean(), Vec3::ZERO);
        // Each deposit under the light evaluates the BRDF; a whole bake would evaluate it at least
        // once per texel. Bands under way when the flag went up finish: a few of them, never most.
        let evaluations = evaluations.load(std::sync::atomic::Ordering::Relaxed);
        let texels = (width * height) as usize;
        assert!(
            evaluations < texels / 4,
            "{estimator:?}: {evaluations} evaluations of {texels} texels after cancelling"
        );
        assert!(progress.done() < progress.total());
    }
}

/// `bake_textures_with_progress`: the progress reaches every receiver's texels and the textures
/// are `bake_textures`' bits; cancelled from another thread once it has begun, it stops with
/// `Cancelled` before baking every receiver.
#[test]
fn baking_several_textures_reports_progress_and_can_be_cancelled() {
    use caustics::bake::{Estimator, bake_textures, bake_textures_with_progress};
    use caustics::trace::trace_beams;
    let (mut scene, floor) = pool();
    let wall = scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-3.0),
            Vec2::splat(3.0),
            -0.5,
            Material::receiver(),
        )
        .unwrap(),
    );
    let photons = trace_photons(&scene, &TraceOptions::default().photons(20_000))
        .unwrap()
        .into_parts()
        .0;
    let map = PhotonMap::build(photons).unwrap();
    let receivers = [
        (floor, BakeOptions::default().resolution(40, 30)),
        (wall, BakeOptions::default().resolution(16, 8).gutter(4)),
        (
            floor,
            BakeOptions::default()
                .resolution(24, 24)
                .estimator(Estimator::Footprint),
        ),
    ];
    let progress = Progress::new();
    let with = bake_textures_with_progress(&scene, &map, &receivers, &progress).unwrap();
    assert_eq!(progress.total(), 40 * 30 + 16 * 8 + 24 * 24);
    assert_eq!(progress.done(), progress.total());
    assert_eq!(progress.fraction(), 1.0);
    assert_eq!(with, bake_textures(&scene, &map, &receivers).unwrap());

    // Cancelled before it starts.
    let stop = Progress::new();
    stop.cancel();
    assert!(matches!(
        bake_textures_with_progress(&scene, &map, &receivers, &stop),
        Err(Error::Cancelled)
    ));
    assert_eq!(stop.done(), 0);

    // Cancelled from another thread as soon as it has baked anything: many receivers of a
    // large beams map, so the bake lasts well beyond the moment of cancelling.
    let beams = PhotonMap::build_beams(
        trace_beams(
            &scene,
            &TraceOptions::default(),
            &BeamOptions::default().cells(20_000),
        )
        .unwrap(),
    )
    .unwrap();
    let many: Vec<_> = (0..64)
        .map(|_| (floor, BakeOptions::default().resolution(256, 256)))
        .collect();
    let progress = Arc::new(Progress::new());
    let watcher = Arc::clone(&progress);
    let canceller = std::thread::spawn(move || {
        while watcher.done() == 0 {
            std::thread::sleep(Duration::from_millis(1));
        }
        watcher.cancel();
    });
    let result = bake_textures_with_progress(&scene, &beams, &many, &progress);
    canceller.join().unwrap();
    assert!(matches!(result, Err(Error::Cancelled)), "not cancelled");
    assert!(
        progress.done() < progress.total(),
        "stopped early: {} of {}",
        progress.done(),
        progress.total()
    );
}
