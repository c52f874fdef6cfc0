//! The Fournier-Reeves water surface: mean height, period, analytic normals, the cusp limit, and
//! the irregular (Phillips) sea.

use caustics::Error;
use caustics::scene::Material;
use caustics::scene::water::{GRAVITY, Water, WaveTrain};
use glam::{Vec2, Vec3};
use proptest::prelude::*;

fn one_train(depth: Option<f32>) -> Water {
    Water::new(
        1.0,
        depth,
        vec![WaveTrain::new(Vec2::new(0.6, 0.8), 2.0, 0.1, 0.4)],
    )
    .unwrap()
}

fn several() -> Water {
    Water::new(
        1.0,
        Some(3.0),
        vec![
            WaveTrain::new(Vec2::X, 2.0, 0.05, 0.0),
            WaveTrain::new(Vec2::new(0.3, 1.0), 1.3, 0.03, 1.0),
            WaveTrain::new(Vec2::new(-1.0, 0.4), 0.7, 0.01, 2.0),
        ],
    )
    .unwrap()
}

#[test]
fn mean_height() {
    // A single train along x, sampled over one wavelength of rest positions.
    let w = Water::new(1.0, None, vec![WaveTrain::new(Vec2::X, 2.0, 0.1, 0.4)]).unwrap();
    let n = 4096;
    let pts: Vec<Vec3> = (0..n)
        .map(|i| w.position(Vec2::new(2.0 * i as f32 / n as f32, 0.3), 0.7))
        .collect();
    // Over the rest positions (the particles), the mean height is the still level exactly.
    let lagrangian: f64 = pts.iter().map(|p| f64::from(p.z)).sum::<f64>() / n as f64;
    assert!((lagrangian - 1.0).abs() < 1e-5, "{lagrangian}");
    // Over horizontal position (what a gauge at a fixed place sees), a trochoid sits lower by
    // k a A / 2: sharp crests, broad troughs. Integrate z dx around the closed period.
    let mut area = 0.0f64;
    for i in 0..n {
        let (p, q) = (pts[i], pts[(i + 1) % n]);
        let dx = if i + 1 == n {
            q.x + 2.0 - p.x
        } else {
            q.x - p.x
        };
        area += 0.5 * f64::from(p.z + q.z) * f64::from(dx);
    }
    let eulerian = area / 2.0;
    let k = std::f64::consts::TAU / 2.0;
    let expected = 1.0 - k * 0.1 * 0.1 / 2.0;
    assert!(
        (eulerian - expected).abs() < 1e-4,
        "{eulerian} vs {expected}"
    );
}

#[test]
fn period_in_time_is_two_pi_over_omega() {
    for depth in [None, Some(0.5), Some(5.0)] {
        let w = one_train(depth);
        let k = std::f32::consts::TAU / 2.0;
        let omega = match depth {
            None => (GRAVITY * k).sqrt(),
            Some(h) => (GRAVITY * k * (k * h).tanh()).sqrt(),
        };
        assert!((w.angular_frequency(0) - omega).abs() < 1e-5);
        let period = w.period(0);
        assert!((period - std::f32::consts::TAU / omega).abs() < 1e-5);
        for p0 in [Vec2::ZERO, Vec2::new(0.37, -1.2), Vec2::new(3.0, 2.0)] {
            let a = w.position(p0, 0.25);
            let b = w.position(p0, 0.25 + period);
            assert!((a - b).length() < 1e-5, "{a} vs {b}");
            // Half a period later the point is at the other end of its orbit.
            let c = w.position(p0, 0.25 + 0.5 * period);
            assert!((a - c).length() > 0.1, "{a} vs {c}");
        }
    }
}

#[test]
fn shallow_orbits_are_flattened_ellipses() {
    let h = 0.5;
    let w = one_train(Some(h));
    let k = std::f32::consts::TAU / 2.0;
    // Track a particle over one period: vertical extent 2A, horizontal 2A / tanh(k h).
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for i in 0..1000 {
        let p = w.position(Vec2::ZERO, w.period(0) * i as f32 / 1000.0);
        lo = lo.min(p);
        hi = hi.max(p);
    }
    let vertical = hi.z - lo.z;
    let horizontal = (Vec2::new(hi.x - lo.x, hi.y - lo.y)).length();
    assert!((vertical - 0.2).abs() < 1e-3, "{vertical}");
    assert!(
        (horizontal - 0.2 / (k * h).tanh()).abs() < 2e-3,
        "{horizontal}"
    );
}

proptest! {
    #[test]
    fn analytic_normals_match_finite_differences(x in -5.0f32..5.0, y in -5.0f32..5.0, t in 0.0f32..10.0) {
        let w = several();
        let p0 = Vec2::new(x, y);
        let h = 1e-3;
        let dx = (w.position(p0 + Vec2::X * h, t) - w.position(p0 - Vec2::X * h, t)) / (2.0 * h);
        let dy = (w.position(p0 + Vec2::Y * h, t) - w.position(p0 - Vec2::Y * h, t)) / (2.0 * h);
        let fd = dx.cross(dy).normalize();
        let n = w.normal(p0, t);
        prop_assert!((n - fd).length() < 2e-3, "{n} vs {fd}");
        prop_assert!(n.z > 0.0);
    }
}

#[test]
fn mesh_carries_the_analytic_normals() {
    let w = several();
    let mesh = w
        .mesh(
            8,
            8,
            Vec2::ZERO,
            Vec2::splat(2.0),
            0.5,
            Material::refractive(1.33).unwrap(),
        )
        .unwrap();
    // Vertex (i, j) of the grid is the rest point (i / 4, j / 4).
    for (v, (p, n)) in mesh.positions().iter().zip(mesh.normals()).enumerate() {
        let p0 = Vec2::new((v % 9) as f32 / 4.0, (v / 9) as f32 / 4.0);
        assert!((*p - w.position(p0, 0.5)).length() < 1e-5);
        assert!((*n - w.normal(p0, 0.5)).length() < 1e-5);
    }
}

#[test]
fn steepness_past_the_cusp_is_an_error() {
    let k = std::f32::consts::TAU / 2.0;
    let ok = Water::new(0.0, None, vec![WaveTrain::new(Vec2::X, 2.0, 0.99 / k, 0.0)]);
    assert!(ok.is_ok());
    let e = Water::new(0.0, None, vec![WaveTrain::new(Vec2::X, 2.0, 1.01 / k, 0.0)]).unwrap_err();
    assert!(matches!(e, Error::TooSteep { .. }), "{e}");
    assert!(e.to_string().contains("too steep"), "{e}");
    // Summed over trains.
    let half = WaveTrain::new(Vec2::Y, 2.0, 0.51 / k, 0.0);
    assert!(matches!(
        Water::new(0.0, None, vec![half, half]),
        Err(Error::TooSteep { .. })
    ));
    // Legal in deep water, past the cusp in shallow water, where orbits widen by 1 / tanh(k h).
    let train = WaveTrain::new(Vec2::X, 2.0, 0.8 / k, 0.0);
    assert!(Water::new(0.0, None, vec![train]).is_ok());
    assert!(matches!(
        Water::new(0.0, Some(0.2), vec![train]),
        Err(Error::TooSteep { .. })
    ));
    // Other bad values.
    for bad in [
        WaveTrain::new(Vec2::ZERO, 2.0, 0.1, 0.0),
        WaveTrain::new(Vec2::X, 0.0, 0.1, 0.0),
        WaveTrain::new(Vec2::X, 2.0, -0.1, 0.0),
        WaveTrain::new(Vec2::X, f32::NAN, 0.1, 0.0),
    ] {
        assert!(
            matches!(
                Water::new(0.0, None, vec![bad]),
                Err(Error::InvalidOption { .. })
            ),
            "{bad:?}"
        );
    }
    assert!(matches!(
        Water::new(0.0, Some(-1.0), vec![]),
        Err(Error::InvalidOption { name: "depth", .. })
    ));
}

#[test]
fn phillips_sea_is_seeded_irregular_and_has_the_asked_height() {
    let sea = Water::phillips(2.0, Vec2::new(1.0, 0.3), 4.0, 0.12, 96, 7).unwrap();
    assert_eq!(sea.trains().count(), 96);
    assert!(sea.steepness() < Water::MAX_STEEPNESS);
    // Deterministic in the seed.
    assert_eq!(
        sea,
        Water::phillips(2.0, Vec2::new(1.0, 0.3), 4.0, 0.12, 96, 7).unwrap()
    );
    assert_ne!(
        sea,
        Water::phillips(2.0, Vec2::new(1.0, 0.3), 4.0, 0.12, 96, 8).unwrap()
    );
    // Significant wave height: 4 standard deviations of the height over a wide area.
    let mut sum = 0.0f64;
    let mut sum2 = 0.0f64;
    let n = 200;
    for j in 0..n {
        for i in 0..n {
            let z = f64::from(
                sea.position(Vec2::new(i as f32 * 0.37, j as f32 * 0.41), 0.0)
                    .z,
            ) - 2.0;
            sum += z;
            sum2 += z * z;
        }
    }
    let m = (n * n) as f64;
    let hs = 4.0 * (sum2 / m - (sum / m).powi(2)).sqrt();
    assert!((hs - 0.12).abs() < 0.015, "Hs {hs}");
    // Many directions and wavelengths, not one regular train.
    let wavelengths: Vec<f32> = sea.trains().map(|t| t.wavelength).collect();
    let (lo, hi) = wavelengths
        .iter()
        .fold((f32::MAX, 0.0f32), |(a, b), &w| (a.min(w), b.max(w)));
    assert!(hi / lo > 5.0, "{lo} {hi}");
    // Too rough a sea for its waves is an error, not a folded surface.
    assert!(matches!(
        Water::phillips(2.0, Vec2::X, 4.0, 5.0, 96, 7),
        Err(Error::TooSteep { .. })
    ));
}

#[test]
fn hostile_sea_parameters_are_errors_not_panics() {
    let e = Water::phillips(0.0, Vec2::X, 2.0, 0.05, usize::MAX, 1).unwrap_err();
    assert!(
        matches!(e, Error::InvalidOption { name: "count", .. }),
        "{e}"
    );
    for v in [1e-25f32, 1e25, f32::NAN, 0.0, -1.0] {
        let e = Water::phillips(0.0, Vec2::X, v, 0.05, 8, 1).unwrap_err();
        assert!(
            matches!(
                e,
                Error::InvalidOption {
                    name: "wind_speed",
                    ..
                }
            ),
            "{v}: {e}"
        );
    }
    assert!(matches!(
        Water::phillips(0.0, Vec2::ZERO, 2.0, 0.05, 8, 1),
        Err(Error::InvalidOption { name: "wind", .. })
    ));
    assert!(matches!(
        Water::phillips(0.0, Vec2::X, 2.0, f32::INFINITY, 8, 1),
        Err(Error::InvalidOption { name: "hs", .. })
    ));
    // Procedural textures take any sizes.
    let sand = caustics::scene::textures::sand(4, 4, 1 << 31, 0);
    assert!(sand.as_raw().iter().all(|v| v.is_finite() && *v > 0.0));
    assert_eq!(
        caustics::scene::textures::sand(0, 0, 0, 0).dimensions(),
        (0, 0)
    );
    assert_eq!(
        caustics::scene::textures::tiles(0, 5, 0, f32::NAN, Vec3::ONE, Vec3::ZERO).dimensions(),
        (0, 5)
    );
}
