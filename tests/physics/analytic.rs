//! Analytic scenes with a known answer, worked out in `docs/PHYSICS.md`: a flat water surface
//! (n = 1.33) over a flat floor, lit at normal and at 40 degrees incidence.

use caustics::bake::{BakeOptions, CausticTexture, bake_texture};
use caustics::brdf::Irradiance;
use caustics::photon_map::PhotonMap;
use caustics::scene::{DirectionalLight, Material, ObjectId, Receiver, Scene, surfaces};
use caustics::trace::{TraceOptions, TraceStats, trace_photons};
use glam::{Vec2, Vec3};

const IOR: f64 = 1.33;
const E0: f32 = 1000.0;
/// The floor is [-FLOOR, FLOOR]^2 at z = 0; the water [-1, 1]^2 at z = DEPTH.
const FLOOR: f32 = 2.0;
const DEPTH: f32 = 1.0;

/// Fresnel transmittance of unpolarised light, air to water, written out independently in f64.
fn fresnel_t(theta_i: f64) -> f64 {
    let (n1, n2) = (1.0, IOR);
    let ci = theta_i.cos();
    let st = n1 / n2 * theta_i.sin();
    let ct = (1.0 - st * st).sqrt();
    let rs = ((n1 * ci - n2 * ct) / (n1 * ci + n2 * ct)).powi(2);
    let rp = ((n1 * ct - n2 * ci) / (n1 * ct + n2 * ci)).powi(2);
    1.0 - 0.5 * (rs + rp)
}

/// Irradiance on the floor under flat water lit at `theta` from the vertical (docs/PHYSICS.md):
/// `E0 cos(theta) T(theta)`.
fn expected_floor_irradiance(theta: f64, fresnel: bool) -> f64 {
    f64::from(E0) * theta.cos() * if fresnel { fresnel_t(theta) } else { 1.0 }
}

struct Pool {
    scene: Scene,
    floor: ObjectId,
    /// The horizontal shift of the lit square on the floor.
    shift: f32,
}

fn pool(theta: f64, receiver: Receiver) -> Pool {
    let mut scene = Scene::new();
    scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-1.0),
            Vec2::splat(1.0),
            DEPTH,
            Material::refractive(IOR as f32).unwrap(),
        )
        .unwrap(),
    );
    let floor = scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-FLOOR),
            Vec2::splat(FLOOR),
            0.0,
            Material::Receiver(receiver),
        )
        .unwrap(),
    );
    let d = Vec3::new(theta.sin() as f32, 0.0, -theta.cos() as f32);
    scene.add_light(DirectionalLight::new(d, Vec3::splat(E0)).unwrap());
    let theta_t = (theta.sin() / IOR).asin();
    Pool {
        scene,
        floor,
        shift: DEPTH * theta_t.tan() as f32,
    }
}

fn bake(
    pool: &Pool,
    photons: usize,
    fresnel: bool,
    options: &BakeOptions,
) -> (CausticTexture, TraceStats) {
    let (photons, stats) = trace_photons(
        &pool.scene,
        &TraceOptions::default()
            .photons(photons)
            .seed(11)
            .fresnel(fresnel),
    )
    .map(caustics::trace::PhotonTrace::into_parts)
    .unwrap();
    let map = PhotonMap::build(photons).unwrap();
    (
        bake_texture(&pool.scene, pool.floor, &map, options).unwrap(),
        stats,
    )
}

/// World (x, y) of texel (i, j)'s centre on the floor.
fn texel_xy(tex: &CausticTexture, i: u32, j: u32) -> Vec2 {
    let u = (i as f32 + 0.5) / tex.width() as f32;
    let v = 1.0 - (j as f32 + 0.5) / tex.height() as f32;
    Vec2::new(-FLOOR + 2.0 * FLOOR * u, -FLOOR + 2.0 * FLOOR * v)
}

/// Worst relative error over texels at least `margin` inside the lit square, and how many.
fn interior_error(
    tex: &CausticTexture,
    pool: &Pool,
    expected: f64,
    margin: f32,
) -> (f64, usize, f64) {
    let mut worst = 0.0f64;
    let mut n = 0;
    let mut sum = 0.0;
    for j in 0..tex.height() {
        for i in 0..tex.width() {
            let p = texel_xy(tex, i, j) - Vec2::new(pool.shift, 0.0);
            if p.x.abs() < 1.0 - margin && p.y.abs() < 1.0 - margin {
                let v = f64::from(tex.texel(i, j).x);
                worst = worst.max((v / expected - 1.0).abs());
                sum += v;
                n += 1;
            }
        }
    }
    (worst, n, sum / n as f64 / expected - 1.0)
}

const CASES: [(f64, bool); 4] = [(0.0, true), (0.0, false), (40.0, true), (40.0, false)];

/// The floor texture under flat water is uniform and equals `E0 cos(theta) T(theta) / pi`
/// (white Lambertian floor): every interior texel within 2% once the estimate has converged
/// (k = 1024, the estimate alone), and the mean of the default k = 16 estimate within 1%.
#[test]
fn flat_water_floor_is_uniform_and_matches_the_analytic_value() {
    for (theta_deg, fresnel) in CASES {
        let theta = theta_deg.to_radians();
        let p = pool(theta, Receiver::new());
        let expected = expected_floor_irradiance(theta, fresnel) / std::f64::consts::PI;
        let (tex, stats) = bake(
            &p,
            1_000_000,
            fresnel,
            // The estimate alone: the default's scale to the landed power would take the
            // excess of the large discs over the lit square's edge from every texel.
            &BakeOptions::default()
                .resolution(128, 128)
                .neighbours(1024)
                .conserve_energy(false),
        );
        assert!(stats.stored > 990_000, "{stats:?}");
        let (worst, n, mean) = interior_error(&tex, &p, expected, 0.1);
        println!(
            "theta {theta_deg}, fresnel {fresnel}: expected {expected:.3}, k = 1024: worst texel {:.2}%, mean {:+.3}% over {n} texels",
            worst * 100.0,
            mean * 100.0
        );
        assert!(n > 2500);
        assert!(
            worst < 0.02,
            "worst interior texel off by {:.2}%",
            worst * 100.0
        );

        let (tex, _) = bake(
            &p,
            1_000_000,
            fresnel,
            &BakeOptions::default().resolution(128, 128),
        );
        let (_, _, mean) = interior_error(&tex, &p, expected, 0.1);
        println!("  k = 16: mean {:+.3}%", mean * 100.0);
        assert!(mean.abs() < 0.01, "mean off by {:.2}%", mean * 100.0);
    }
}

/// The paper's estimate, which counts the boundary photon fully, is biased high by about 1/(2k):
/// the correction is what brings the default to the analytic value.
#[test]
fn paper_estimate_is_biased_by_the_boundary_photon() {
    let p = pool(0.0, Receiver::new());
    let expected = expected_floor_irradiance(0.0, true) / std::f64::consts::PI;
    let options = BakeOptions::default()
        .resolution(128, 128)
        .estimator(caustics::bake::Estimator::Paper);
    let (tex, _) = bake(&p, 1_000_000, true, &options);
    let (_, _, mean) = interior_error(&tex, &p, expected, 0.1);
    println!("paper estimate, k = 16: mean {:+.3}%", mean * 100.0);
    assert!(mean > 0.02 && mean < 0.05, "bias {:.2}%", mean * 100.0);
}

/// Energy: the baked irradiance integrated over the floor equals the stored photons' power.
#[test]
fn baked_irradiance_integrates_to_the_stored_power() {
    for (theta_deg, fresnel) in [(0.0, true), (40.0, true)] {
        let p = pool(
            f64::to_radians(theta_deg),
            Receiver::new().with_brdf(Irradiance),
        );
        let (res, k) = (512u32, 32usize);
        let (tex, stats) = bake(
            &p,
            2_000_000,
            fresnel,
            &BakeOptions::default().resolution(res, res).neighbours(k),
        );
        let texel_area = (2.0 * f64::from(FLOOR) / f64::from(res)).powi(2);
        let integral: f64 =
            tex.image().pixels().map(|p| f64::from(p.0[0])).sum::<f64>() * texel_area;
        let stored = f64::from(stats.stored_power.x);
        let ratio = integral / stored;
        println!(
            "theta {theta_deg}: integral {integral:.2} W, stored {stored:.2} W, ratio {ratio:.5}"
        );
        assert!((ratio - 1.0).abs() < 0.01, "ratio {ratio}");
        // And the stored power is what the water transmits of the emitted power.
        let t = if fresnel {
            fresnel_t(f64::to_radians(theta_deg))
        } else {
            1.0
        };
        let transmitted = f64::from(stats.emitted_power.x) * t;
        assert!((stored / transmitted - 1.0).abs() < 1e-4);
    }
}

/// Tessellated flat water (a 32 x 32 grid of quads split into triangles), light straight down, no
/// jitter. With 16 x 16 rays every ray passes exactly through a vertex shared by six triangles
/// (ray and vertex coordinates are multiples of 1/16, exact in binary); with 128 x 128 rays a
/// quarter pass exactly along the shared diagonals. None may slip through between elements or be counted
/// twice, with the BVH or the brute-force loop.
#[test]
fn no_photon_slips_between_elements() {
    let mut scene = Scene::new();
    let water = surfaces::height_field(
        32,
        32,
        Vec2::splat(-1.0),
        Vec2::splat(1.0),
        |_, _| DEPTH,
        Material::refractive(IOR as f32).unwrap(),
    )
    .unwrap();
    scene.add_object(water);
    let floor = scene.add_object(
        surfaces::rectangle(
            Vec2::splat(-1.0),
            Vec2::splat(1.0),
            0.0,
            Material::receiver(),
        )
        .unwrap(),
    );
    scene.add_light(DirectionalLight::new(Vec3::NEG_Z, Vec3::splat(E0)).unwrap());
    for side in [16usize, 128] {
        for acceleration in [
            caustics::trace::Acceleration::Auto,
            caustics::trace::Acceleration::Bvh,
            caustics::trace::Acceleration::BruteForce,
        ] {
            let options = TraceOptions::default()
                .photons(side * side)
                .jitter(false)
                .acceleration(acceleration);
            let (photons, stats) = trace_photons(&scene, &options).unwrap().into_parts();
            assert_eq!(stats.emitted, side * side);
            assert_eq!(stats.direct, 0, "{side} {acceleration:?}: {stats:?}");
            assert_eq!(
                stats.stored, stats.emitted,
                "{side} {acceleration:?}: {stats:?}"
            );
            // Each photon counted once: the stored power is the emitted power times T(0).
            let t = fresnel_t(0.0);
            let ratio = f64::from(stats.stored_power.x) / (f64::from(stats.emitted_power.x) * t);
            assert!((ratio - 1.0).abs() < 1e-5, "{ratio}");
            assert!(photons.iter().all(|p| p.object == floor));
        }
    }
}

/// The fixed-radius splat: unbiased on the flat pool (its mean within 1%), its noise set by the
/// photons in its disc, and its texture integrating to the stored power.
#[test]
fn splat_estimate_matches_the_analytic_value_and_conserves_power() {
    let p = pool(0.0, Receiver::new());
    let expected = expected_floor_irradiance(0.0, true) / std::f64::consts::PI;
    for k_equivalent in [16usize, 64] {
        let options = BakeOptions::default()
            .resolution(128, 128)
            .neighbours(k_equivalent)
            .estimator(caustics::bake::Estimator::Splat);
        let (tex, _) = bake(&p, 1_000_000, true, &options);
        let (worst, n, mean) = interior_error(&tex, &p, expected, 0.1);
        println!(
            "splat, radius holding {k_equivalent} photons on average: mean {:+.3}%, worst of {n} \
             interior texels {:.2}%",
            mean * 100.0,
            worst * 100.0
        );
        assert!(mean.abs() < 0.01, "mean off by {:.2}%", mean * 100.0);
        assert!(worst < 0.15, "worst {:.2}%", worst * 100.0);
    }
    let p = pool(0.0, Receiver::new().with_brdf(Irradiance));
    let res = 256u32;
    let (tex, stats) = bake(
        &p,
        1_000_000,
        true,
        &BakeOptions::default()
            .resolution(res, res)
            .estimator(caustics::bake::Estimator::Splat),
    );
    let texel_area = (2.0 * f64::from(FLOOR) / f64::from(res)).powi(2);
    let integral: f64 = tex.image().pixels().map(|p| f64::from(p.0[0])).sum::<f64>() * texel_area;
    let ratio = integral / f64::from(stats.stored_power.x);
    println!("splat: integral / stored power {ratio:.5}");
    assert!((ratio - 1.0).abs() < 0.01, "ratio {ratio}");
}
