//! A beam of a sun's disc in the bake ([`Beam::spread`](crate::trace::Beam::spread)): its
//! footprint moved over the disc's image, each copy carrying an equal share of its flux, so
//! that the texture holds the footprint convolved with the image of a disc of uniform radiance.
//!
//! The copies stand at points of the unit disc that each stand for an equal area of it: a
//! sunflower spiral (radii `sqrt((k + 1/2) / m)`, the golden angle between neighbours) pressed
//! into a quarter of the disc and turned through each of the four quarters. Their density is
//! even over the disc, their mean is its centre and their second moments are the disc's
//! (isotropic, mean squared radius 1/2) at any count, so the copies keep the footprint's centroid
//! and add the disc's spread to its second moments exactly; neighbouring copies are about
//! [`SPACING`] texels apart, up to [`MOST`] copies. The copies are made band by band as the
//! texture's rows are summed, never stored.

use std::sync::OnceLock;

use glam::{DVec2, Vec2};

use crate::sampling::GOLDEN_ANGLE;

/// Texels between neighbouring copies, about: each stands for this square of the image.
pub(super) const SPACING: f64 = 0.35;

/// The most copies.
pub(super) const MOST: usize = 512;

/// The area of the image of the unit disc under `[a, b]` (texel coordinates) as the copies
/// see it: `|det [a b]| pi`, or for an image drawn out towards a segment the area of the
/// segment's length by [`SPACING`], so that copies still fall [`SPACING`] apart along it.
pub(super) fn area([a, b]: [Vec2; 2]) -> f64 {
    let (a, b) = (a.as_dvec2(), b.as_dvec2());
    // The larger singular value of [a b]: the image's larger semi-axis.
    let (p, q, r) = (a.length_squared(), a.dot(b), b.length_squared());
    let major = (0.5 * (p + r) + (0.25 * (p - r) * (p - r) + q * q).sqrt()).sqrt();
    let ellipse = (a.x * b.y - a.y * b.x).abs() * std::f64::consts::PI;
    ellipse.max(2.0 * major * SPACING)
}

/// The copies for an image of `area` texels ([`area`]): one per [`SPACING`] squared of it, in fours,
/// at least 4 (for an image far smaller than a texel) and at most [`MOST`] (for one not finite).
pub(super) fn count(area: f64) -> usize {
    let quarters = (area / (SPACING * SPACING) / 4.0).ceil();
    if quarters.is_nan() || quarters >= (MOST / 4) as f64 {
        MOST
    } else {
        4 * (quarters as usize).max(1)
    }
}

/// Calls `f` with each copy of the polygon `corners` moved over the image `spread` of the
/// disc ([`count`] of them, in a fixed order) and the share of the flux each carries: the
/// polygon itself, all of it, for no spread.
pub(super) fn each_copy(
    corners: &[DVec2; 4],
    spread: [Vec2; 2],
    mut f: impl FnMut(&[DVec2; 4], f64),
) {
    if spread == [Vec2::ZERO; 2] {
        f(corners, 1.0);
        return;
    }
    let points = points(count(area(spread)));
    let share = 1.0 / points.len() as f64;
    let (a, b) = (spread[0].as_dvec2(), spread[1].as_dvec2());
    for p in points {
        let offset = a * p.x + b * p.y;
        f(&corners.map(|c| c + offset), share);
    }
}

/// The `n` points of the unit disc the copies stand at (`n` a multiple of 4 up to [`MOST`]),
/// worked out once for each count.
fn points(n: usize) -> &'static [DVec2] {
    static TABLES: [OnceLock<Box<[DVec2]>>; MOST / 4] = [const { OnceLock::new() }; MOST / 4];
    let m = (n / 4).clamp(1, MOST / 4);
    TABLES[m - 1].get_or_init(|| {
        let mut out = Vec::with_capacity(4 * m);
        for k in 0..m {
            let r = ((k as f64 + 0.5) / m as f64).sqrt();
            let turn = (k as f64 * f64::from(GOLDEN_ANGLE)).rem_euclid(std::f64::consts::TAU) / 4.0;
            for quarter in 0..4 {
                let angle = turn + f64::from(quarter) * std::f64::consts::FRAC_PI_2;
                let (sin, cos) = angle.sin_cos();
                out.push(DVec2::new(r * cos, r * sin));
            }
        }
        out.into_boxed_slice()
    })
}

/// How far, in rows, a copy reaches beyond the polygon: the image's half-height.
pub(super) fn reach_in_rows([a, b]: [Vec2; 2]) -> f32 {
    a.y.hypot(b.y)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The copies' offsets have the centre as their mean and the disc's second moments
    /// (`M M^T / 4` for the image `M` of the unit disc), and their shares sum to one, at every
    /// size from far below a texel to past the most copies.
    #[test]
    fn copies_keep_the_centroid_and_add_the_disc_s_second_moments() {
        let zero = [DVec2::ZERO; 4];
        for (a, b) in [
            (Vec2::new(0.01, 0.0), Vec2::new(0.0, 0.01)),
            (Vec2::new(0.3, 0.1), Vec2::new(-0.05, 0.2)),
            (Vec2::new(3.4, 0.0), Vec2::new(0.2, 3.0)),
            (Vec2::new(40.0, 5.0), Vec2::new(-5.0, 30.0)),
        ] {
            let (mut n, mut share, mut mean, mut xx, mut xy, mut yy) =
                (0, 0.0, DVec2::ZERO, 0.0, 0.0, 0.0);
            each_copy(&zero, [a, b], |c, s| {
                let o = c[0];
                n += 1;
                share += s;
                mean += o * s;
                xx += o.x * o.x * s;
                xy += o.x * o.y * s;
                yy += o.y * o.y * s;
            });
            let (a, b) = (a.as_dvec2(), b.as_dvec2());
            let want = [
                (a.x * a.x + b.x * b.x) / 4.0,
                (a.x * a.y + b.x * b.y) / 4.0,
                (a.y * a.y + b.y * b.y) / 4.0,
            ];
            let scale = want[0].max(want[2]);
            assert!((4..=MOST).contains(&n), "{n}");
            assert!((share - 1.0).abs() < 1e-12, "{share}");
            assert!(mean.length() < 1e-9 * scale.sqrt().max(1.0), "{mean}");
            for (got, want) in [xx, xy, yy].into_iter().zip(want) {
                assert!((got - want).abs() < 1e-9 * scale, "{got} vs {want}");
            }
        }
    }

    #[test]
    fn one_copy_stands_for_about_the_spacing_squared_up_to_the_most() {
        for area in [0.01, 1.0, 10.0, 36.3, 60.0] {
            let n = count(area);
            assert!(n.is_multiple_of(4) && n >= 4);
            assert!(area / n as f64 <= SPACING * SPACING + 1e-12, "{area}: {n}");
            assert!(
                n == 4 || area / ((n - 4) as f64) > SPACING * SPACING,
                "{area}: {n}"
            );
        }
        assert_eq!(count(f64::INFINITY), MOST);
        assert_eq!(count(f64::NAN), MOST);
        assert_eq!(count(1e9), MOST);
        assert_eq!(count(MOST as f64 * SPACING * SPACING), MOST);
    }
}
