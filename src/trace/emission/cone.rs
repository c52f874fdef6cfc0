//! A spot's cone on a face of its light's cube of directions: the part of a polygon of the
//! face that lies inside the cone, and the light a polygon of directions sends (the intensity's
//! falloff integrated over its solid angle), so that a spot's cells and beams carry the power
//! the cone sends through them at any size, its edge cut rather than sampled.
//!
//! The cone's edge is the polyhedral cone of [`CONE_SIDES`] planes through the light, of the
//! circular cone's solid angle to within `1e-8` of it for cones up to tens of degrees: on every
//! face a plane through the light is a line, so a polygon is clipped to the cone by half-planes
//! wherever its face lies.

use glam::{DVec2, DVec3, Vec3};

use super::grid::Radial;
use crate::Rgb;
use crate::geometry::clip_half_space;
use crate::scene::{Falloff, rectangle_solid_angle, triangle_solid_angle};

/// The sides of the polyhedral cone that stands for a spot's edge.
pub(crate) const CONE_SIDES: usize = 256;

/// Sub-triangles per side of a triangle at most, over which a smooth falloff is integrated
/// where the triangle spans its band.
const MOST_STEPS: usize = 16;

/// Sub-triangles per side of a triangle as wide (in angle) as a smooth falloff's band.
const STEPS_PER_BAND: f64 = 16.0;

/// The angular radius of a polygon sampled [`MOST_STEPS`] times per side across the edge of a
/// cone of a right angle, which is not clipped.
const HALF_SPACE_SPAN: f64 = 0.5;

/// How a polygon of directions lies against a cone about the spot's axis.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Against {
    Inside,
    Outside,
    Across,
}

impl Radial {
    /// The light cell `(i, j)` sends as a beam: the intensity times the cell's solid angle
    /// (exact), times a spot's falloff: one inside its inner cone, none outside its outer one,
    /// and between (a cell across the edge, or in the band of a smooth one) the falloff
    /// integrated over the part of the cell inside the cone ([`Radial::falloff_solid_angle`]),
    /// so that a spot's cells carry its exact power at any size; `None` where that is zero.
    pub(super) fn cell_light(&self, [i, j]: [usize; 2]) -> Option<Rgb> {
        let x0 = self.lo.x + i as f64 * self.step.x;
        let y0 = self.lo.y + j as f64 * self.step.y;
        let rectangle = || rectangle_solid_angle(x0, x0 + self.step.x, y0, y0 + self.step.y);
        let Falloff::Cone { axis, .. } = self.falloff else {
            return Some(self.intensity * rectangle() as f32);
        };
        let c = f64::from(self.direction(i as f32 + 0.5, j as f32 + 0.5).dot(axis));
        let omega = if c >= self.rim[0] {
            rectangle()
        } else if c <= self.rim[1] {
            return None;
        } else {
            let (x1, y1) = (x0 + self.step.x, y0 + self.step.y);
            let cell = [
                DVec2::new(x0, y0),
                DVec2::new(x1, y0),
                DVec2::new(x1, y1),
                DVec2::new(x0, y1),
            ];
            self.falloff_solid_angle(&cell, false)
        };
        (omega > 0.0).then(|| self.intensity * omega as f32)
    }

    /// The cosines from the spot's axis past which a cell's centre puts the whole cell inside
    /// its inner cone (`[0]`) or outside its outer cone (`[1]`): a cell's directions lie within
    /// half its diagonal (on the plane at unit distance) of its centre's.
    pub(super) fn rim(&self) -> [f64; 2] {
        let Falloff::Cone {
            cos_inner,
            cos_outer,
            ..
        } = self.falloff
        else {
            return [f64::NEG_INFINITY, f64::NEG_INFINITY];
        };
        // The centre's cosine is an `f32`'s: a margin for its rounding.
        let (half, margin) = (0.5 * self.step.length(), 1e-6);
        let inner = f64::from(cos_inner).clamp(-1.0, 1.0).acos() - half;
        let outer = f64::from(cos_outer).clamp(-1.0, 1.0).acos() + half;
        [
            if inner > 0.0 {
                inner.cos() + margin
            } else {
                f64::INFINITY
            },
            if outer < std::f64::consts::PI {
                outer.cos() - margin
            } else {
                f64::NEG_INFINITY
            },
        ]
    }

    /// The direction (not of unit length) through the face's point of plane coordinates `p`.
    #[inline]
    pub(super) fn towards(&self, p: DVec2) -> DVec3 {
        self.axis.as_dvec3() + self.e1.as_dvec3() * p.x + self.e2.as_dvec3() * p.y
    }

    /// The plane coordinates of grid coordinates `q`.
    #[inline]
    pub(super) fn plane(&self, q: DVec2) -> DVec2 {
        self.lo + q * self.step
    }

    /// The exact solid angle of the convex polygon `p` of plane coordinates.
    fn solid_angle(&self, p: &[DVec2]) -> f64 {
        let Some(&first) = p.first() else {
            return 0.0;
        };
        let d0 = self.towards(first);
        p.windows(2)
            .skip(1)
            .map(|w| triangle_solid_angle(d0, self.towards(w[0]), self.towards(w[1])))
            .sum()
    }

    /// The light the convex polygon `p` of plane coordinates sends, per unit intensity: the
    /// falloff integrated over its solid angle. `clipped`: `p` is known to lie inside the cone
    /// (clipped to it, [`Radial::clip_to_cone`]); otherwise the part outside is cut away first.
    pub(super) fn falloff_solid_angle(&self, p: &[DVec2], clipped: bool) -> f64 {
        let Falloff::Cone {
            axis,
            cos_inner,
            cos_outer,
        } = self.falloff
        else {
            return self.solid_angle(p);
        };
        let axis = axis.as_dvec3();
        let mut cut = Vec::new();
        let mut seen = disc(self, p);
        // A cone of a right angle or more is not clipped ([`Radial::clip_to_cone`]): a polygon
        // across its edge has its falloff sampled instead.
        let clippable = cos_outer > 0.0;
        let mut within = clipped && clippable;
        let p = if within {
            p
        } else {
            match against(seen, axis, f64::from(cos_outer)) {
                Against::Outside => return 0.0,
                Against::Inside => {
                    within = true;
                    p
                }
                Against::Across if clippable => {
                    self.clip_to_cone(p, &mut cut);
                    seen = disc(self, &cut);
                    within = true;
                    &cut
                }
                Against::Across => p,
            }
        };
        if p.len() < 3 {
            return 0.0;
        }
        // A hard edge sends full intensity over all the cone; a smooth one where inside the inner.
        if within
            && (cos_inner == cos_outer
                || against(seen, axis, f64::from(cos_inner)) == Against::Inside)
        {
            return self.solid_angle(p);
        }
        // Across the band (or an edge not clipped): the falloff integrated over sub-triangles of
        // each fan triangle, as many as the polygon's angular size against the band's width asks.
        let band = f64::from(cos_outer).acos() - f64::from(cos_inner).acos();
        let steps = if within {
            ((STEPS_PER_BAND * seen.1 / band).ceil() as usize).clamp(1, MOST_STEPS)
        } else {
            // Sampled across a half-space's edge: as finely as a large polygon needs.
            ((MOST_STEPS as f64 * seen.1 / HALF_SPACE_SPAN).ceil() as usize).clamp(2, MOST_STEPS)
        };
        let falloff = |d: Vec3| {
            if within {
                self.falloff.at_within(d)
            } else {
                self.falloff.at(d)
            }
        };
        let mut sum = 0.0;
        for k in 1..p.len() - 1 {
            let t = [p[0], p[k], p[k + 1]];
            let at = |i: usize, j: usize| {
                let (a, b) = (i as f64 / steps as f64, j as f64 / steps as f64);
                self.towards(t[0] + (t[1] - t[0]) * a + (t[2] - t[0]) * b)
            };
            for j in 0..steps {
                for i in 0..steps - j {
                    let up = [at(i, j), at(i + 1, j), at(i, j + 1)];
                    let down = [at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)];
                    let count = if i + j + 1 < steps { 2 } else { 1 };
                    for d in [up, down].into_iter().take(count) {
                        let centroid = (d[0].normalize() + d[1].normalize() + d[2].normalize())
                            .normalize()
                            .as_vec3();
                        let f = f64::from(falloff(centroid));
                        if f > 0.0 {
                            sum += f * triangle_solid_angle(d[0], d[1], d[2]);
                        }
                    }
                }
            }
        }
        sum
    }

    /// The part of the convex polygon `p` (plane coordinates) inside the spot's polyhedral cone,
    /// into `out`; all of `p` for a light without a cone.
    pub(super) fn clip_to_cone(&self, p: &[DVec2], out: &mut Vec<DVec2>) {
        out.clear();
        out.extend_from_slice(p);
        let Falloff::Cone {
            axis, cos_outer, ..
        } = self.falloff
        else {
            return;
        };
        if p.len() < 3 {
            return;
        }
        let w = axis.as_dvec3();
        let cos = f64::from(cos_outer);
        let seen = disc(self, p);
        // A cone of a right angle or more is a half-space or more: cut by nothing here.
        if !(cos > 0.0) || against(seen, w, cos) == Against::Inside {
            return;
        }
        let (u, v) = w.any_orthonormal_pair();
        let n = CONE_SIDES as f64;
        let turn = std::f64::consts::TAU / n;
        // The polygon of the rim's directions on the plane at unit distance along the axis has
        // the circle's area: `n r'^2 sin(turn) / 2 = pi r^2`.
        let radius = (1.0 - cos * cos).max(0.0).sqrt() / cos
            * (std::f64::consts::TAU / (n * turn.sin())).sqrt();
        let rim = |k: usize| {
            let (s, c) = (turn * k as f64).sin_cos();
            w + (u * c + v * s) * radius
        };
        // A direction is inside the polyhedral cone if inside the plane of its own sector of
        // azimuths about the axis: only the sectors the polygon's azimuths reach can cut it.
        let (centre, spread) = seen;
        let from_axis = centre.dot(w).clamp(-1.0, 1.0).acos();
        let sectors = if spread < from_axis && spread < 0.5 * std::f64::consts::PI {
            let azimuth = centre.dot(v).atan2(centre.dot(u));
            let half = (spread.sin() / from_axis.sin()).clamp(0.0, 1.0).asin();
            let first = ((azimuth - half) / turn).floor() as i64 - 1;
            let last = ((azimuth + half) / turn).floor() as i64 + 1;
            (first, (last - first + 1).min(CONE_SIDES as i64))
        } else {
            (0, CONE_SIDES as i64)
        };
        let (axis, e1, e2) = (self.axis.as_dvec3(), self.e1.as_dvec3(), self.e2.as_dvec3());
        let mut spare = Vec::with_capacity(p.len() + 4);
        for s in 0..sectors.1 {
            let k = (sectors.0 + s).rem_euclid(CONE_SIDES as i64) as usize;
            let normal = rim(k).cross(rim((k + 1) % CONE_SIDES));
            let normal = if normal.dot(w) < 0.0 { -normal } else { normal };
            // The plane through the light as a line of the face: `a x + b y + c >= 0` inside.
            let (a, b, c) = (normal.dot(e1), normal.dot(e2), normal.dot(axis));
            let side = |q: DVec2| a * q.x + b * q.y + c;
            if out.iter().all(|&q| side(q) >= 0.0) {
                continue;
            }
            std::mem::swap(out, &mut spare);
            clip_half_space(&spare, side, out);
            if out.is_empty() {
                return;
            }
        }
    }
}

/// The unit mean of the polygon `p`'s corner directions, and the largest angle between it and
/// a corner's direction: every direction of the (convex, planar) polygon lies within that
/// angle of the mean.
fn disc(r: &Radial, p: &[DVec2]) -> (DVec3, f64) {
    let unit = |q: &DVec2| r.towards(*q).normalize();
    let centre = p.iter().map(unit).sum::<DVec3>().normalize();
    let cos = p.iter().fold(1.0f64, |m, q| m.min(unit(q).dot(centre)));
    (centre, cos.clamp(-1.0, 1.0).acos())
}

/// How a polygon of angular disc `(centre, radius)` ([`disc`]) lies against the cone of cosine
/// `cos` about unit `axis` (a polygon straddling the cone's edge, or too near to tell, is
/// across it).
fn against((centre, radius): (DVec3, f64), axis: DVec3, cos: f64) -> Against {
    let from_axis = centre.dot(axis).clamp(-1.0, 1.0).acos();
    let edge = cos.clamp(-1.0, 1.0).acos();
    // A hair of slack either way: rounding never calls a polygon across the edge inside it.
    let slack = 1e-9;
    if from_axis + radius < edge - slack {
        Against::Inside
    } else if from_axis - radius > edge + slack {
        Against::Outside
    } else {
        Against::Across
    }
}

#[cfg(test)]
mod tests {
    use glam::{DVec2, Vec3};

    use super::super::grid::{EmissionGrid, Radial};
    use crate::scene::{Aabb, SpotLight};

    /// The power a spot's beams carry over every face of its cube of directions, each face
    /// in `n x n` cells.
    fn beam_power(spot: &SpotLight, n: usize) -> f64 {
        let source = spot.source();
        let everything = Aabb::from_points([Vec3::splat(-1e3), Vec3::splat(1e3)]);
        source
            .faces
            .iter()
            .filter_map(|f| {
                let (lo, hi) = source.footprint(f, everything)?;
                let (lo, hi) = (lo.as_dvec2(), hi.as_dvec2());
                let radial = Radial {
                    centre: source.centre,
                    axis: f.axis,
                    e1: f.e1,
                    e2: f.e2,
                    lo,
                    step: (hi - lo) / DVec2::splat(n as f64),
                    intensity: source.intensity,
                    falloff: source.falloff,
                    rim: [0.0; 2],
                };
                Some(EmissionGrid::radial(radial, (n, n)).beam_power().x)
            })
            .sum()
    }

    #[test]
    fn a_spot_s_cells_send_its_cone_s_power_at_any_size() {
        let right = std::f32::consts::FRAC_PI_2;
        for (inner, outer) in [
            (0.3f32, 0.3f32),
            (0.2, 0.6),
            (1.0, 1.0),
            (0.8, right),
            (right, right),
        ] {
            let spot = SpotLight::new(Vec3::ZERO, Vec3::NEG_Z, Vec3::ONE, inner, outer).unwrap();
            let (ci, co) = (f64::from(inner.cos()), f64::from(outer.cos()));
            // Full inside the inner cone, a smoothstep of the cosine between (half its width).
            let exact = std::f64::consts::TAU * ((1.0 - ci) + 0.5 * (ci - co));
            // A half-space's edge is sampled rather than cut.
            // A smooth falloff is integrated by the centroid rule on up to 16 x 16 sub-triangles
            // of each cell's half (at 2 x 2 cells a face, 5e-4 off).
            let tolerance = if co <= 0.0 {
                2e-3
            } else if inner == outer {
                1e-5
            } else {
                1e-3
            };
            for n in [2, 5, 16, 64] {
                let got = beam_power(&spot, n);
                assert!(
                    (got / exact - 1.0).abs() < tolerance,
                    "{inner} to {outer} rad, {n} x {n} cells a face: {got} against {exact}"
                );
            }
        }
    }
}
