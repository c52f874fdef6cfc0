//! An object's vertex attributes set after it is built: normals and colours, one per vertex.

use glam::{DVec3, Vec3};

use super::element::{Element, normalize_robust};
use super::object::{Object, exact_len};
use crate::Rgb;
use crate::error::{Error, Result, check_colour, check_finite3};

/// A corner's edge shorter than this fraction of its vertex's mean edge length makes the vertex
/// a sliver's, whose normal keeps the area weights.
const SLIVER: f64 = 0.1;

/// The cosine of the largest angle (30 degrees) between a border vertex's normal and its inside
/// neighbour's across which the border normal is carried out: a larger one is a crease.
const CREASE: f32 = 0.866;

/// The vertex normals of an object's polygons (`indices`, split by `elements`): the estimate of
/// the smooth surface they tessellate.
///
/// At each vertex, the sum over the corners there of `(next - v) x (previous - v) / (|next - v|^2
/// |previous - v|^2)` (Max's weights, "Weights for computing vertex normals from facet normals",
/// 1999: exact where a vertex's neighbours lie on a sphere), normalised; where that sum vanishes
/// or turns against the elements, or where a corner's edge is a sliver (shorter than [`SLIVER`]
/// of the vertex's mean edge), the area-weighted mean of the elements' normals. Around a
/// vertex on the mesh's border the corners lie on one side only, so the estimate is that of a
/// point half an edge inside: it is carried out to the vertex by linear extrapolation from the
/// neighbour straight inside it, `2 n(v) - n(inside)` normalised (on a regular grid the
/// one-sided second-order difference, so the border is as accurate as the interior), unless the
/// two normals are more than 30 degrees apart (a crease, [`CREASE`]). Zero for a vertex of no
/// element.
pub(super) fn vertex_normals(
    positions: &[Vec3],
    indices: &[u32],
    elements: &[Element],
) -> Vec<Vec3> {
    // Each pass holds only what it needs, and each buffer is dropped once read: a large mesh's
    // normals cost a few bytes per vertex beside the object rather than several times its own.
    let sliver = slivers(positions, indices, elements);
    let mut weighted = vec![glam::DVec3::ZERO; positions.len()];
    let mut area = vec![Vec3::ZERO; positions.len()];
    each_corner(positions, indices, elements, |e, v, next, previous| {
        let scale = next.length_squared() * previous.length_squared();
        if scale > 0.0 {
            weighted[v] += next.cross(previous) / scale;
        }
        area[v] += e.normal() * e.area();
    });
    let normals: Vec<Vec3> = weighted
        .iter()
        .zip(&area)
        .zip(&sliver)
        .map(|((w, a), &sliver)| {
            let max = w.normalize_or_zero().as_vec3();
            if !sliver && max.is_finite() && max != Vec3::ZERO && max.dot(*a) > 0.0 {
                max
            } else {
                normalize_robust(*a).unwrap_or(Vec3::ZERO)
            }
        })
        .collect();
    drop((weighted, area, sliver));
    at_the_border(positions, indices, elements, normals)
}

/// Which vertices have a corner whose edge is a sliver: shorter than [`SLIVER`] of the vertex's
/// mean edge length. Max's weights grow without bound on a short edge, so such a vertex keeps
/// the elements' area weights.
fn slivers(positions: &[Vec3], indices: &[u32], elements: &[Element]) -> Vec<bool> {
    // Each vertex's mean edge length, against which a corner's edges are judged.
    let mut edges = vec![(0.0f64, 0u32); positions.len()];
    for e in elements {
        let c = &indices[e.corner_range()];
        for k in 0..c.len() {
            let (a, b) = (c[k] as usize, c[(k + 1) % c.len()] as usize);
            let l = (positions[b] - positions[a]).as_dvec3().length();
            for v in [a, b] {
                edges[v].0 += l;
                edges[v].1 += 1;
            }
        }
    }
    let mut sliver = vec![false; positions.len()];
    each_corner(positions, indices, elements, |_, v, next, previous| {
        let mean = edges[v].0 / f64::from(edges[v].1.max(1));
        let short = SLIVER * mean;
        if next.length() < short || previous.length() < short {
            sliver[v] = true;
        }
    });
    sliver
}

/// Calls `f(element, vertex, next, previous)` for every corner of every element in order: the
/// corner's vertex and its edges to the next and the previous corner, in `f64`.
fn each_corner(
    positions: &[Vec3],
    indices: &[u32],
    elements: &[Element],
    mut f: impl FnMut(&Element, usize, DVec3, DVec3),
) {
    for e in elements {
        let corners = &indices[e.corner_range()];
        let n = corners.len();
        for k in 0..n {
            let v = corners[k] as usize;
            let p = positions[v].as_dvec3();
            let next = positions[corners[(k + 1) % n] as usize].as_dvec3() - p;
            let previous = positions[corners[(k + n - 1) % n] as usize].as_dvec3() - p;
            f(e, v, next, previous);
        }
    }
}

/// The edges of `indices` (split by `elements`) that belong to one element only: each edge's
/// occurrences listed under its lower vertex (`start` indexes `other`, the upper ends, sorted
/// per vertex), four bytes an occurrence.
struct Edges {
    start: Vec<u32>,
    other: Vec<u32>,
}

impl Edges {
    fn new(vertices: usize, indices: &[u32], elements: &[Element]) -> Self {
        let each = |f: &mut dyn FnMut(u32, u32)| {
            for e in elements {
                let c = &indices[e.corner_range()];
                for k in 0..c.len() {
                    let (a, b) = (c[k], c[(k + 1) % c.len()]);
                    if a != b {
                        f(a.min(b), a.max(b));
                    }
                }
            }
        };
        // Counts, summed so that `start[v]` ends vertex `v`'s list; filling moves it to the start.
        let mut start = vec![0u32; vertices + 1];
        each(&mut |lo, _| start[lo as usize] += 1);
        let mut total = 0u32;
        for s in &mut start {
            total += *s;
            *s = total;
        }
        let mut other = vec![0u32; total as usize];
        each(&mut |lo, hi| {
            start[lo as usize] -= 1;
            other[start[lo as usize] as usize] = hi;
        });
        for v in 0..vertices {
            other[start[v] as usize..start[v + 1] as usize].sort_unstable();
        }
        Self { start, other }
    }

    /// Whether the edge `a`-`b` (`a != b`, an edge of the mesh) belongs to one element only.
    fn single(&self, a: u32, b: u32) -> bool {
        let (lo, hi) = (a.min(b) as usize, a.max(b));
        let list = &self.other[self.start[lo] as usize..self.start[lo + 1] as usize];
        let i = list.partition_point(|&u| u < hi);
        list.get(i + 1) != Some(&hi)
    }
}

/// `normals` with each border vertex's carried out to it (see [`vertex_normals`]): the border is
/// the edges of one element only, the neighbour straight inside a border vertex the one of its
/// corners' neighbours off the border most nearly along the inward direction (within 45
/// degrees of it).
fn at_the_border(
    positions: &[Vec3],
    indices: &[u32],
    elements: &[Element],
    mut normals: Vec<Vec3>,
) -> Vec<Vec3> {
    let edges = Edges::new(positions.len(), indices, elements);
    // Each border vertex's direction along the border (its border edges, as their polygons run).
    let mut along = vec![Vec3::ZERO; positions.len()];
    let mut any = false;
    for e in elements {
        let c = &indices[e.corner_range()];
        for k in 0..c.len() {
            let (a, b) = (c[k], c[(k + 1) % c.len()]);
            if a != b && edges.single(a, b) {
                let d = positions[b as usize] - positions[a as usize];
                along[a as usize] += d;
                along[b as usize] += d;
                any = true;
            }
        }
    }
    drop(edges);
    if !any {
        return normals;
    }
    let border = |v: usize| along[v] != Vec3::ZERO;
    // The neighbour straight inside each border vertex: (cosine to the inward direction, index).
    let mut inside: Vec<(f32, u32)> =
        vec![(std::f32::consts::FRAC_1_SQRT_2, u32::MAX); positions.len()];
    for e in elements {
        let c = &indices[e.corner_range()];
        for k in 0..c.len() {
            let v = c[k] as usize;
            if !border(v) {
                continue;
            }
            // Polygons run counter-clockwise about their normal: the inside is to the left.
            let inward = normals[v].cross(along[v]).normalize_or_zero();
            for u in [c[(k + 1) % c.len()], c[(k + c.len() - 1) % c.len()]] {
                if border(u as usize) {
                    continue;
                }
                let cos = (positions[u as usize] - positions[v])
                    .normalize_or_zero()
                    .dot(inward);
                if cos > inside[v].0 {
                    inside[v] = (cos, u);
                }
            }
        }
    }
    drop(along);
    // Changed in place: only border vertices change, and each reads its own normal and that of
    // a neighbour off the border, which never changes.
    for (v, &(_, u)) in inside.iter().enumerate() {
        if u == u32::MAX {
            continue;
        }
        let (own, their) = (normals[v], normals[u as usize]);
        // Across a crease the two normals are of different surfaces: nothing to carry.
        if own.dot(their) < CREASE {
            continue;
        }
        let carried = (own * 2.0 - their).normalize_or_zero();
        if carried.is_finite() && carried.dot(own) > 0.0 {
            normals[v] = carried;
        }
    }
    normals
}

/// `normals` checked (finite, then non-zero) and scaled to unit length in place.
fn unit_normals(mut normals: Vec<Vec3>) -> Result<Vec<Vec3>> {
    for (index, n) in normals.iter().enumerate() {
        check_finite3(*n, || Error::NonFiniteVertex {
            what: "normal",
            index,
            value: n.to_array(),
        })?;
    }
    for (index, n) in normals.iter_mut().enumerate() {
        *n = normalize_robust(*n).ok_or(Error::ZeroNormal { index })?;
    }
    Ok(normals)
}

impl Object {
    /// Replaces the vertex normals (one per vertex, any non-zero length: they are normalised).
    ///
    /// # Errors
    /// [`Error::AttributeCount`], [`Error::NonFiniteVertex`] or [`Error::ZeroNormal`] (inside an
    /// [`Error::InObject`] for a named object).
    pub fn with_normals(
        mut self,
        normals: impl IntoIterator<Item = impl Into<Vec3>>,
    ) -> Result<Self> {
        let normals = self
            .collect_attribute("normals", normals)
            .and_then(unit_normals)
            .map_err(|e| self.error(e))?;
        self.normals = normals;
        Ok(self)
    }

    /// Replaces the vertex colours (linear RGB, one per vertex). They are carried for renderers
    /// (the object's base colour), not used by the caustic estimate.
    ///
    /// # Errors
    /// [`Error::AttributeCount`] or [`Error::InvalidColour`] (inside an [`Error::InObject`] for
    /// a named object).
    pub fn with_colours(
        mut self,
        colours: impl IntoIterator<Item = impl Into<Rgb>>,
    ) -> Result<Self> {
        let colours = self
            .collect_attribute("colours", colours)
            .and_then(|colours| {
                colours
                    .iter()
                    .try_for_each(|c| check_colour("vertex colour", *c))
                    .map(|()| colours)
            })
            .map_err(|e| self.error(e))?;
        self.colours = Some(colours);
        Ok(self)
    }

    /// One value per vertex from `values`, converted to glam's `Vec3`; at most one past the
    /// vertex count is taken, so a list that never ends is an error too.
    pub(super) fn collect_attribute(
        &self,
        what: &'static str,
        values: impl IntoIterator<Item = impl Into<Vec3>>,
    ) -> Result<Vec<Vec3>> {
        let expected = self.positions.len();
        let values = values.into_iter();
        let announced = exact_len(&values);
        let values: Vec<Vec3> = values.take(expected + 1).map(Into::into).collect();
        if values.len() == expected {
            Ok(values)
        } else {
            Err(Error::AttributeCount {
                what,
                got: announced.unwrap_or(values.len()),
                expected,
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{Material, surfaces};
    use glam::Vec2;

    /// Gentle waves, and their exact normal at `p`.
    fn waves(x: f32, y: f32) -> f32 {
        0.05 * (1.6 * x + 0.3 * y).sin() + 0.03 * (1.1 * y).cos()
    }

    fn truth(p: Vec3) -> Vec3 {
        let u = 1.6 * p.x + 0.3 * p.y;
        let dx = 0.08 * u.cos();
        let dy = 0.015 * u.cos() - 0.033 * (1.1 * p.y).sin();
        Vec3::new(-dx, -dy, 1.0).normalize()
    }

    /// The largest angle (degrees, in f64) between `object`'s vertex normals and the exact ones,
    /// on the border (`true`) or inside it.
    fn worst(object: &Object, border: bool) -> f64 {
        object
            .positions()
            .iter()
            .zip(object.normals())
            .filter(|(p, _)| (p.x.abs() > 4.99 || p.y.abs() > 4.99) == border)
            .map(|(p, n)| {
                let (n, t) = (n.as_dvec3(), truth(*p).as_dvec3());
                n.cross(t).length().atan2(n.dot(t)).to_degrees()
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn a_height_field_carries_its_surface_s_own_normals() {
        for n in [16, 32, 64] {
            let o = surfaces::height_field(
                n,
                n,
                Vec2::splat(-5.0),
                Vec2::splat(5.0),
                waves,
                Material::receiver(),
            )
            .unwrap();
            let (inside, border) = (worst(&o, false), worst(&o, true));
            assert!(
                inside < 0.01 && border < 0.01,
                "{n}: {inside} inside, {border} on the border"
            );
        }
    }

    #[test]
    fn mesh_normals_are_of_second_order_inside_and_on_the_border() {
        // The same waves built from their triangles alone, the normals estimated from them.
        let mesh = |n: u32| {
            surfaces::grid(
                n,
                n,
                Vec2::splat(-5.0),
                Vec2::splat(5.0),
                |p| Vec3::new(p.x, p.y, waves(p.x, p.y)),
                Material::receiver(),
            )
            .unwrap()
        };
        let errors: Vec<(f64, f64)> = [16, 32, 64]
            .iter()
            .map(|&n| {
                let o = mesh(n);
                (worst(&o, false), worst(&o, true))
            })
            .collect();
        for w in errors.windows(2) {
            // Halving the cells quarters a second-order error, halves a first-order one.
            assert!(w[1].0 < w[0].0 / 3.0, "inside {errors:?}");
            assert!(w[1].1 < w[0].1 / 2.5, "border {errors:?}");
        }
    }

    #[test]
    fn max_s_weights_are_exact_on_a_sphere() {
        // An irregular fan of triangles around the pole of a unit sphere: every neighbour on it.
        let ring = [0.3f32, 1.1, 2.0, 2.6, 3.9, 4.4, 5.5];
        let mut positions = vec![Vec3::Z];
        for (k, &a) in ring.iter().enumerate() {
            let polar = 0.2 + 0.05 * k as f32;
            positions.push(Vec3::new(
                polar.sin() * a.cos(),
                polar.sin() * a.sin(),
                polar.cos(),
            ));
        }
        let n = ring.len() as u32;
        let fan: Vec<[u32; 3]> = (0..n).map(|k| [0, 1 + k, 1 + (k + 1) % n]).collect();
        let o = Object::new(positions, fan, Material::receiver()).unwrap();
        let error = o.normals()[0].as_dvec3().cross(glam::DVec3::Z).length();
        assert!(error < 1e-5, "{error}");
    }

    #[test]
    fn a_sliver_does_not_take_over_a_vertex_normal() {
        // A flat fan of six triangles around the origin, one of them cut at a point 1 mm from
        // the centre and 0.2 mm above the plane.
        let mut positions = vec![Vec3::ZERO];
        for k in 0..6 {
            let a = k as f32 * std::f32::consts::FRAC_PI_3;
            positions.push(Vec3::new(a.cos(), a.sin(), 0.0));
        }
        positions.push(Vec3::new(0.001, 0.0005, 0.0002));
        let mut faces = vec![[0u32, 1, 7], [7, 1, 2], [0, 7, 2]];
        faces.extend((1..6).map(|k| [0, 1 + k, 1 + (k + 1) % 6]));
        let o = Object::new(positions, faces, Material::receiver()).unwrap();
        let angle = o.normals()[0].angle_between(Vec3::Z).to_degrees();
        assert!(angle < 1.0, "{angle} degrees");
    }
}
