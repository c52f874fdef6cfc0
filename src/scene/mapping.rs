//! Texture mappings: from texture coordinates to points on a receiver's surface.
//!
//! The mapping belongs to the surface, not to the bake: the bake asks it where each texel lies.

use std::fmt::Debug;

use glam::{Vec2, Vec3};

use crate::geometry::counting_sort;

use super::element::{dominant_axis, point_in_polygon, project};
use super::object::Object;

/// A point on a surface, as a texel sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// World position.
    pub position: Vec3,
    /// Unit normal of the surface's front side there.
    pub normal: Vec3,
    /// Index of the element of the object the point lies on.
    pub element: u32,
}

/// Maps texture coordinates `uv` in `[0, 1]^2` to points of a surface.
///
/// Texture coordinate conventions (shared by every mapping and by
/// [`bake_texture`](crate::bake::bake_texture)): `u` grows with the texel column, `v` with
/// the distance from the *bottom* row, so row 0 of an image is `v = 1`; texel `(column i, row j)`
/// of a `W x H` texture has its centre at `u = (i + 0.5) / W`, `v = 1 - (j + 0.5) / H`.
///
/// A mapping of one's own: a faceted cylinder wall unwrapped by angle and height, `u` around
/// and `v` up. With its inverse and area the deposit estimators can use it too.
///
/// ```
/// use caustics::bake::{BakeOptions, Baker};
/// use caustics::scene::{Material, Object, Scene, SurfaceMapping, SurfacePoint};
/// use glam::{Vec2, Vec3};
/// use std::f32::consts::TAU;
/// use std::sync::Arc;
///
/// /// `n` flat facets around the z axis, of radius `r` at their corners and height `h`.
/// #[derive(Debug)]
/// struct Unwrapped { n: u32, r: f32, h: f32 }
///
/// impl Unwrapped {
///     fn corner(&self, i: u32) -> Vec3 {
///         let phi = TAU * i as f32 / self.n as f32;
///         Vec3::new(self.r * phi.cos(), self.r * phi.sin(), 0.0)
///     }
///     fn object(&self) -> caustics::Result<Object> {
///         let mut positions = Vec::new();
///         for i in 0..self.n {
///             positions.push(self.corner(i));
///             positions.push(self.corner(i) + Vec3::Z * self.h);
///         }
///         let quads = (0..self.n).map(|i| {
///             let j = (i + 1) % self.n;
///             [2 * i, 2 * j, 2 * j + 1, 2 * i + 1] // counter-clockwise seen from outside
///         });
///         Object::new(positions, quads, Material::receiver())
///     }
/// }
///
/// impl SurfaceMapping for Unwrapped {
///     fn surface_point(&self, uv: Vec2) -> Option<SurfacePoint> {
///         let s = uv.x.clamp(0.0, 1.0) * self.n as f32;
///         let i = (s as u32).min(self.n - 1);
///         let (a, b) = (self.corner(i), self.corner(i + 1));
///         let position = a.lerp(b, s - i as f32) + Vec3::Z * (uv.y.clamp(0.0, 1.0) * self.h);
///         let normal = (a + b).with_z(0.0).normalize();
///         Some(SurfacePoint { position, normal, element: i })
///     }
///     fn texture_coordinates(&self, p: Vec3, element: u32) -> Option<Vec2> {
///         let (a, b) = (self.corner(element), self.corner(element + 1));
///         let t = (p - a).dot(b - a) / (b - a).length_squared();
///         Some(Vec2::new((element as f32 + t) / self.n as f32, p.z / self.h))
///     }
///     fn area_per_uv(&self, _: &SurfacePoint) -> Option<f32> {
///         let width = (self.corner(1) - self.corner(0)).length();
///         Some(width * self.h * self.n as f32)
///     }
/// }
///
/// # fn main() -> caustics::Result<()> {
/// let wall = Unwrapped { n: 32, r: 1.0, h: 0.5 };
/// let object = wall.object()?.with_mapping(Arc::new(Unwrapped { ..wall }));
/// let mut scene = Scene::new();
/// let id = scene.add_object(object);
/// let baker = Baker::new(&scene, id, &BakeOptions::default().resolution(64, 16))?;
/// // The whole texture is on the wall: every texel covers it.
/// assert!(baker.coverage().iter().all(|&c| c == 1.0));
/// let m = scene.object(id)?.surface_mapping().unwrap();
/// let p = m.surface_point(Vec2::new(0.3, 0.5)).unwrap();
/// assert!((m.texture_coordinates(p.position, p.element).unwrap() - Vec2::new(0.3, 0.5)).length() < 1e-5);
/// # Ok(()) }
/// ```
pub trait SurfaceMapping: Send + Sync + Debug {
    /// The surface point at `uv`, or `None` where the texture covers no surface: a finite
    /// position, a unit normal and an element of the receiver (else the bake is
    /// [`Error::InvalidMapping`](crate::Error::InvalidMapping)).
    fn surface_point(&self, uv: Vec2) -> Option<SurfacePoint>;

    /// The inverse of [`SurfaceMapping::surface_point`]: the texture coordinates of `point`, a
    /// point of the surface's element `element`, or `None` where the mapping has no inverse
    /// there. The estimators that deposit flux into the texture rather than gathering it at
    /// texel centres ([`Estimator::Footprint`](crate::bake::Estimator::Footprint),
    /// [`Estimator::Beams`](crate::bake::Estimator::Beams)) need it, with
    /// [`SurfaceMapping::area_per_uv`]. The default has none.
    fn texture_coordinates(&self, point: Vec3, element: u32) -> Option<Vec2> {
        let _ = (point, element);
        None
    }

    /// The surface area that a unit area of texture coordinates covers at `point` (the
    /// Jacobian of the mapping), or `None` if unknown: with it a flux deposited in texture space
    /// becomes an irradiance. Mappings with [`SurfaceMapping::texture_coordinates`] give it too.
    fn area_per_uv(&self, point: &SurfacePoint) -> Option<f32> {
        let _ = point;
        None
    }

    /// What each texel of a `width x height` texture covers, row by row (row 0 at `v = 1`): the
    /// surface point it samples, the fraction of it on the surface and the surface area under
    /// it; `None` for a texel outside the surface. A mapping whose surface has edges inside the
    /// texture (a lightmap's charts) gives it, so that texels cut by an edge are baked over the
    /// area they truly cover and those off every chart are known
    /// ([`Baker::coverage`](crate::bake::Baker::coverage)). The default (`None`) has the bake
    /// sample each texel's centre through [`SurfaceMapping::surface_point`], with the area
    /// [`SurfaceMapping::area_per_uv`] gives there.
    fn coverage(&self, width: u32, height: u32) -> Option<Vec<Option<TexelCoverage>>> {
        let _ = (width, height);
        None
    }

    /// `polygon`, a convex polygon on the surface at element `element` (a beam's footprint,
    /// corner after corner; a triangle repeats its third), in texture coordinates, cut where the
    /// mapping is not one affine map across it (an edge between charts, a seam): pieces of up
    /// to four corners each, a triangle repeating its third, with the fraction of the polygon's
    /// area each holds, appended to `pieces`. Returns `false` (the default) where the mapping
    /// does not cut polygons: the bake then maps the corners one by one through
    /// [`SurfaceMapping::texture_coordinates`], right for a mapping affine across each polygon.
    fn split_polygon(
        &self,
        polygon: &[Vec3; 4],
        element: u32,
        pieces: &mut Vec<([Vec2; 4], f32)>,
    ) -> bool {
        let _ = (polygon, element, pieces);
        false
    }
}

/// What one texel covers of a surface ([`SurfaceMapping::coverage`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TexelCoverage {
    /// The surface point the texel samples: under its centre where that is on the surface, else
    /// inside the part of the texel that is.
    pub point: SurfacePoint,
    /// The fraction of the texel's texture area on the surface, in `(0, 1]`.
    pub fraction: f32,
    /// The surface area under the texel (scene units squared), `> 0`.
    pub area: f32,
}

/// The paper's mapping: one non-repeating texture stretched over the object's extents.
///
/// The object is projected along its dominant axis `a` (the largest component of its summed,
/// area-weighted element normals); `u` runs along the next axis and `v` along the one after, in
/// cyclic order (axis z: `u` = x, `v` = y; axis x: `u` = y, `v` = z; axis y: `u` = z, `v` = x), over
/// the object's bounding box. A texel maps to the point of the object's surface under it along `a`;
/// where several elements lie under one texel, the front-most one (furthest along the object's
/// facing direction) wins. Seen from the front (from `+a` for a floor facing `+a`), a texture
/// laid out as an image is unmirrored, `u` to the right and `v` up. For an object facing `-a`, it
/// is the mirror image.
#[derive(Clone, Debug)]
pub struct ExtentsMapping {
    axis: usize,
    facing: f32,
    lo: Vec2,
    hi: Vec2,
    /// Per element: normal, plane offset, and range in `corners`.
    planes: Vec<(Vec3, f32, u32, u32)>,
    /// Element corners projected along `axis`.
    corners: Vec<Vec2>,
    /// A uniform grid of cells over `[lo, hi]`, each listing the elements whose projected
    /// bounds overlap it: `cell_start[c]..cell_start[c + 1]` indexes `cell_items`.
    grid: usize,
    cell_start: Vec<usize>,
    cell_items: Vec<u32>,
}

impl ExtentsMapping {
    /// The extents mapping of `object`.
    #[must_use]
    pub fn new(object: &Object) -> Self {
        let summed: Vec3 = object
            .elements()
            .iter()
            .map(|e| e.normal() * e.area())
            .sum();
        let axis = usize::from(dominant_axis(summed));
        let facing = if summed[axis] < 0.0 { -1.0 } else { 1.0 };
        let b = object.bounds();
        let (lo, hi) = (project(b.min, axis), project(b.max, axis));
        let mut planes = Vec::with_capacity(object.elements().len());
        let mut corners = Vec::new();
        let mut boxes = Vec::with_capacity(object.elements().len());
        for (i, e) in object.elements().iter().enumerate() {
            let start = corners.len() as u32;
            let mut bmin = Vec2::INFINITY;
            let mut bmax = Vec2::NEG_INFINITY;
            for &v in object.element_vertices(i) {
                let c = project(object.positions()[v as usize], axis);
                bmin = bmin.min(c);
                bmax = bmax.max(c);
                corners.push(c);
            }
            planes.push((e.normal(), e.offset(), start, corners.len() as u32));
            boxes.push((bmin, bmax));
        }
        // About one cell per element, coarsened while the bins (an element in every cell its box
        // overlaps) would exceed a budget linear in the element count: overlapping large elements
        // must not make the index quadratic.
        let elements = object.elements().len();
        let budget = 16 * elements + (1 << 20);
        let mut grid = ((elements as f64).sqrt().ceil() as usize).clamp(1, 1024);
        while grid > 1 {
            let total: usize = boxes
                .iter()
                .map(|&(bmin, bmax)| {
                    let (a, b) = (cell(bmin, lo, hi, grid), cell(bmax, lo, hi, grid));
                    (b.0 - a.0 + 1) * (b.1 - a.1 + 1)
                })
                .fold(0usize, usize::saturating_add);
            if total <= budget {
                break;
            }
            grid /= 2;
        }
        let mut mapping = Self {
            axis,
            facing,
            lo,
            hi,
            planes,
            corners,
            grid,
            cell_start: Vec::new(),
            cell_items: Vec::new(),
        };
        // Bin the elements: each into the cells its box covers.
        let ranges: Vec<_> = boxes
            .iter()
            .map(|&(bmin, bmax)| (mapping.cell_of(bmin), mapping.cell_of(bmax)))
            .collect();
        let (starts, items) = counting_sort(grid * grid, ranges.len(), |e| {
            let ((x0, y0), (x1, y1)) = ranges[e];
            (y0..=y1).flat_map(move |y| (x0..=x1).map(move |x| y * grid + x))
        });
        mapping.cell_start = starts;
        mapping.cell_items = items;
        mapping
    }

    /// The projection axis (0 = x, 1 = y, 2 = z).
    #[must_use]
    pub fn axis(&self) -> usize {
        self.axis
    }

    /// The projected extents: `uv = (0, 0)` maps to `min`, `(1, 1)` to `max`.
    #[must_use]
    pub fn extents(&self) -> (Vec2, Vec2) {
        (self.lo, self.hi)
    }

    fn cell_of(&self, p: Vec2) -> (usize, usize) {
        cell(p, self.lo, self.hi, self.grid)
    }
}

/// The cell of a `grid x grid` grid over `[lo, hi]` holding `p` (clamped to the grid).
fn cell(p: Vec2, lo: Vec2, hi: Vec2, grid: usize) -> (usize, usize) {
    let size = (hi - lo).max(Vec2::splat(f32::MIN_POSITIVE));
    let g = (grid - 1) as f32;
    let c = ((p - lo) / size * grid as f32).clamp(Vec2::ZERO, Vec2::splat(g));
    (c.x as usize, c.y as usize)
}

impl SurfaceMapping for ExtentsMapping {
    /// The projection of `point` along the axis, scaled to the extents; `None` if the extents
    /// have no area.
    fn texture_coordinates(&self, point: Vec3, _element: u32) -> Option<Vec2> {
        let size = self.hi - self.lo;
        if !(size.x > 0.0 && size.y > 0.0) {
            return None;
        }
        let uv = (project(point, self.axis) - self.lo) / size;
        uv.is_finite().then_some(uv)
    }

    /// The extents' area over the cosine between the surface's normal and the axis.
    fn area_per_uv(&self, point: &SurfacePoint) -> Option<f32> {
        let size = self.hi - self.lo;
        let cos = point.normal[self.axis].abs();
        let area = size.x * size.y / cos;
        (area.is_finite() && area > 0.0).then_some(area)
    }

    fn surface_point(&self, uv: Vec2) -> Option<SurfacePoint> {
        if !uv.is_finite() {
            return None;
        }
        let p = self.lo + uv * (self.hi - self.lo);
        let (cx, cy) = self.cell_of(p);
        let cell = cy * self.grid + cx;
        let items = &self.cell_items[self.cell_start[cell]..self.cell_start[cell + 1]];
        let mut best: Option<(f32, SurfacePoint)> = None;
        for &e in items {
            let (n, d, s, t) = self.planes[e as usize];
            if n[self.axis].abs() < 1e-6 {
                continue; // edge-on to the projection: covers no area
            }
            if !point_in_polygon(p, &self.corners[s as usize..t as usize]) {
                continue;
            }
            let (a, b) = ((self.axis + 1) % 3, (self.axis + 2) % 3);
            let mut q = Vec3::ZERO;
            q[a] = p.x;
            q[b] = p.y;
            q[self.axis] = -(n[a] * p.x + n[b] * p.y + d) / n[self.axis];
            let key = q[self.axis] * self.facing;
            if best.is_none_or(|(k, _)| key > k) {
                let normal = if n[self.axis] * self.facing >= 0.0 {
                    n
                } else {
                    -n
                };
                best = Some((
                    key,
                    SurfacePoint {
                        position: q,
                        normal,
                        element: e,
                    },
                ));
            }
        }
        best.map(|(_, sp)| sp)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Material;

    #[test]
    fn floor_mapping_axes() {
        let floor = Object::new(
            vec![
                Vec3::new(-1.0, -2.0, 0.5),
                Vec3::new(3.0, -2.0, 0.5),
                Vec3::new(3.0, 2.0, 0.5),
                Vec3::new(-1.0, 2.0, 0.5),
            ],
            [[0u32, 1, 2, 3]],
            Material::receiver(),
        )
        .unwrap();
        let m = floor.surface_mapping().unwrap();
        let p = m.surface_point(Vec2::new(0.25, 0.75)).unwrap();
        assert!((p.position - Vec3::new(0.0, 1.0, 0.5)).length() < 1e-6);
        assert_eq!(p.normal, Vec3::Z);
        assert_eq!(p.element, 0);
    }

    #[test]
    fn overlapping_elements_keep_the_index_linear() {
        // 4000 full-size quads stacked: a fine grid would bin each into every cell (16M entries).
        let n = 4000u32;
        let mut positions = Vec::new();
        let mut quads = Vec::new();
        for i in 0..n {
            let z = i as f32 * 1e-3;
            positions.extend([
                Vec3::new(0.0, 0.0, z),
                Vec3::new(1.0, 0.0, z),
                Vec3::new(1.0, 1.0, z),
                Vec3::new(0.0, 1.0, z),
            ]);
            quads.push([4 * i, 4 * i + 1, 4 * i + 2, 4 * i + 3]);
        }
        let obj = Object::new(positions, quads, Material::receiver()).unwrap();
        let m = ExtentsMapping::new(&obj);
        assert!(
            m.cell_items.len() <= 16 * n as usize + (1 << 20),
            "{}",
            m.cell_items.len()
        );
        let top = m.surface_point(Vec2::splat(0.5)).unwrap();
        assert_eq!(top.element, n - 1);
    }

    #[test]
    fn front_most_element_wins_and_holes_are_none() {
        // Two stacked horizontal triangles covering the lower-left half of the unit square.
        let obj = Object::new(
            vec![
                Vec3::new(0.0, 0.0, 0.0),
                Vec3::new(1.0, 0.0, 0.0),
                Vec3::new(0.0, 1.0, 0.0),
                Vec3::new(0.0, 0.0, 1.0),
                Vec3::new(1.0, 0.0, 1.0),
                Vec3::new(0.0, 1.0, 1.0),
            ],
            [[0u32, 1, 2], [3, 4, 5]],
            Material::receiver(),
        )
        .unwrap();
        let m = obj.surface_mapping().unwrap();
        let p = m.surface_point(Vec2::new(0.2, 0.2)).unwrap();
        assert_eq!(p.element, 1);
        assert!((p.position.z - 1.0).abs() < 1e-6);
        assert!(m.surface_point(Vec2::new(0.9, 0.9)).is_none());
    }
}
