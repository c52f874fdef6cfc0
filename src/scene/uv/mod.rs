//! Lightmaps through a mesh's own texture coordinates: [`UvMapping`].

mod adjacent;
mod overlap;

use glam::{DVec2, DVec3, Vec2, Vec3};

use super::element::project;
use super::mapping::{SurfaceMapping, SurfacePoint};
use super::object::Object;
use crate::error::{Error, Result};
use crate::geometry::counting_sort;

/// A mapping through texture coordinates given per vertex or per element corner: the mesh's own
/// UV layout (a lightmap atlas of charts), as a renderer samples it.
///
/// Each element is cut into triangles in its plane (a convex element into the fan of its corners
/// `0, k, k + 1`, a concave one by ear clipping; corners on a straight side enclose nothing and
/// are left out); each triangle is
/// mapped affinely between its corners' texture coordinates and its corners' positions, so a
/// texel maps to the point of the surface under it, wherever the surface is curved (a cylinder
/// wall, a bowl, a sphere): the estimators work on the surface itself, and texels on either side
/// of a seam between charts sample the same surface. The triangles' images in texture space are
/// the charts; they must lie in `[0, 1]^2` and not overlap (a texel belongs to one place of the
/// surface), and each must have an area.
///
/// The front of the surface is each element's own side (its corners counter-clockwise seen from
/// the front: [`Element::normal`](super::Element::normal)); charts may be mirrored. With the
/// mapping's inverse and the charts' exact coverage of each texel
/// ([`texel_coverage`](crate::bake::texel_coverage)) the deposit estimators
/// ([`Estimator::Beams`](crate::bake::Estimator::Beams),
/// [`Estimator::Footprint`](crate::bake::Estimator::Footprint)) put each texel's flux over the
/// surface area the texel really covers, so texels cut by a chart's edge are as right as the
/// others, each item weighed against the normal of the element it landed on (a texel may cover
/// two charts of different planes); texels outside every chart are filled by the bake's gutter
/// ([`BakeOptions::gutter`](crate::bake::BakeOptions::gutter)). A footprint's blur
/// ([`BakeOptions::footprint_blur`](crate::bake::BakeOptions::footprint_blur)) spreads a
/// photon past its chart's edge into texels that stand for other places, or for none (that part
/// is dropped): bake lightmaps with no blur, or beams.
///
/// ```
/// use caustics::scene::{surfaces, Material, SurfaceMapping, UvMapping};
/// use glam::Vec2;
/// use std::sync::Arc;
/// # fn main() -> caustics::Result<()> {
/// // A 2 x 1 floor laid out in the left half of its lightmap, u along x and v along y.
/// let floor = surfaces::rectangle(Vec2::ZERO, Vec2::new(2.0, 1.0), 0.0, Material::receiver())?;
/// let uvs: Vec<Vec2> = floor.positions().iter().map(|p| Vec2::new(p.x / 4.0, p.y)).collect();
/// let mapping = UvMapping::per_vertex(&floor, uvs)?;
/// let point = mapping.surface_point(Vec2::new(0.25, 0.5)).unwrap();
/// assert!((point.position - glam::Vec3::new(1.0, 0.5, 0.0)).length() < 1e-6);
/// assert!(mapping.surface_point(Vec2::new(0.75, 0.5)).is_none()); // outside the chart
/// let floor = floor.with_mapping(Arc::new(mapping));
/// # Ok(()) }
/// ```
#[derive(Clone, Debug)]
pub struct UvMapping {
    pub(crate) triangles: Vec<Triangle>,
    /// Per element, its triangles: `first[e]..first[e + 1]`.
    pub(crate) first: Vec<u32>,
    /// Per element, the unit normal of its front.
    pub(crate) normals: Vec<Vec3>,
    /// A `grid x grid` grid over `[0, 1]^2`, each cell listing the triangles whose texture-space
    /// boxes overlap it: `cell_start[c]..cell_start[c + 1]` indexes `cell_items`.
    grid: usize,
    cell_start: Vec<usize>,
    cell_items: Vec<u32>,
    /// Each triangle's neighbours (sharing a corner's position):
    /// `adjacent[adjacent_start[t]..adjacent_start[t + 1]]`.
    pub(crate) adjacent_start: Vec<u32>,
    pub(crate) adjacent: Vec<u32>,
}

/// One triangle of an element's fan, with its corners in space and in texture space.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Triangle {
    pub(crate) element: u32,
    pub(crate) position: [Vec3; 3],
    pub(crate) uv: [Vec2; 3],
    /// Surface area per unit texture area.
    pub(crate) jacobian: f64,
}

impl Triangle {
    /// Barycentric coordinates of `uv` in texture space.
    pub(crate) fn barycentric_uv(&self, uv: DVec2) -> [f64; 3] {
        let [a, b, c] = self.uv.map(|p| p.as_dvec2());
        let d = (b - a).perp_dot(c - a);
        let s = (uv - a).perp_dot(c - a) / d;
        let t = (b - a).perp_dot(uv - a) / d;
        [1.0 - s - t, s, t]
    }

    /// Barycentric coordinates of the projection of `p` onto the triangle's plane.
    pub(crate) fn barycentric_3d(&self, p: DVec3) -> [f64; 3] {
        let [a, b, c] = self.position.map(|p| p.as_dvec3());
        let n = (b - a).cross(c - a);
        let nn = n.length_squared();
        let s = (p - a).cross(c - a).dot(n) / nn;
        let t = (b - a).cross(p - a).dot(n) / nn;
        [1.0 - s - t, s, t]
    }

    fn position_at(&self, w: [f64; 3]) -> Vec3 {
        let [a, b, c] = self.position.map(|p| p.as_dvec3());
        (a * w[0] + b * w[1] + c * w[2]).as_vec3()
    }

    pub(crate) fn uv_at(&self, w: [f64; 3]) -> DVec2 {
        let [a, b, c] = self.uv.map(|p| p.as_dvec2());
        a * w[0] + b * w[1] + c * w[2]
    }
}

/// How far inside a triangle barycentric coordinates put a point: their least.
pub(crate) fn inside(w: [f64; 3]) -> f64 {
    w[0].min(w[1]).min(w[2])
}

/// Points this far outside a triangle (in barycentric terms) still count as on it: texture
/// coordinates on a shared edge, or rounded just past a chart's border.
pub(crate) const EDGE_TOLERANCE: f64 = 1e-9;

impl UvMapping {
    /// The smallest area of a triangle's image in texture space (of the unit square `[0, 1]^2`):
    /// `f32::EPSILON` squared, about `1.4e-14`, the square of the rounding of a texture
    /// coordinate near 1. A smaller triangle (a subnormal one) is under a millionth of the
    /// smallest texel a bake makes (`1 / BakeOptions::MAX_TEXELS` of the square), and a chart
    /// of such triangles bakes black: it is refused.
    pub const MIN_TRIANGLE_AREA: f32 = f32::EPSILON * f32::EPSILON;

    /// The mapping of `object` through texture coordinates given per vertex (`uvs[v]` for vertex
    /// `v`, as [`Object::positions`]), in the crate's convention (`v` up from the bottom row; see
    /// [`SurfaceMapping`]).
    ///
    /// # Errors
    /// [`Error::AttributeCount`] unless there is one per vertex; as [`UvMapping::per_corner`].
    pub fn per_vertex(
        object: &Object,
        uvs: impl IntoIterator<Item = impl Into<Vec2>>,
    ) -> Result<Self> {
        let uvs = collect_uvs(uvs, object.positions().len());
        if uvs.len() != object.positions().len() {
            return Err(object.error(Error::AttributeCount {
                what: "texture coordinates",
                got: uvs.len(),
                expected: object.positions().len(),
            }));
        }
        let corners: Vec<Vec2> = (0..object.elements().len())
            .flat_map(|e| object.element_vertices(e).iter().map(|&v| uvs[v as usize]))
            .collect();
        Self::per_corner(object, corners)
    }

    /// The mapping of `object` through texture coordinates given per element corner: the
    /// corners of element 0 in order, then those of element 1, and so on (a seam's vertex gets a
    /// coordinate per chart).
    ///
    /// # Errors
    /// [`Error::AttributeCount`] unless there is one per corner; [`Error::InvalidUvs`] for a
    /// coordinate that is not finite or lies outside `[0, 1]^2`, or a triangle whose image in
    /// texture space has no area or less than [`UvMapping::MIN_TRIANGLE_AREA`];
    /// [`Error::OverlappingUvs`] where two triangles' images overlap.
    pub fn per_corner(
        object: &Object,
        uvs: impl IntoIterator<Item = impl Into<Vec2>>,
    ) -> Result<Self> {
        let count: usize = (0..object.elements().len())
            .map(|e| object.element_vertices(e).len())
            .sum();
        let uvs = collect_uvs(uvs, count);
        if uvs.len() != count {
            return Err(object.error(Error::AttributeCount {
                what: "texture coordinates per corner",
                got: uvs.len(),
                expected: count,
            }));
        }
        let elements = object.elements().len();
        let mut triangles = Vec::with_capacity(count.saturating_sub(2 * elements));
        let mut first = Vec::with_capacity(object.elements().len() + 1);
        let mut normals = Vec::with_capacity(object.elements().len());
        let mut at = 0;
        for (e, element) in object.elements().iter().enumerate() {
            first.push(triangles.len() as u32);
            normals.push(element.normal());
            let corners = object.element_vertices(e).len();
            let corner_uvs = &uvs[at..at + corners];
            at += corners;
            element_triangles(object, e, corner_uvs, &mut triangles)?;
        }
        first.push(triangles.len() as u32);
        Self::indexed(object, triangles, first, normals)
    }

    /// The mapping of `object`'s `triangles` (element `e`'s at `first[e]..first[e + 1]`, its
    /// normal `normals[e]`), with the grid that finds a texture point's triangles and each
    /// triangle's neighbours across edges.
    ///
    /// # Errors
    /// [`Error::OverlappingUvs`] where two triangles' images overlap.
    fn indexed(
        object: &Object,
        triangles: Vec<Triangle>,
        first: Vec<u32>,
        normals: Vec<Vec3>,
    ) -> Result<Self> {
        let grid = ((triangles.len() as f64).sqrt().ceil() as usize).clamp(1, 1024);
        let ranges: Vec<_> = triangles
            .iter()
            .map(|t| {
                let (lo, hi) = uv_box(t);
                (cell_of(lo, grid), cell_of(hi, grid))
            })
            .collect();
        let (cell_start, cell_items) = counting_sort(grid * grid, ranges.len(), |t| {
            let ((x0, y0), (x1, y1)) = ranges[t];
            (y0..=y1).flat_map(move |y| (x0..=x1).map(move |x| y * grid + x))
        });
        let (adjacent_start, adjacent) = adjacent::neighbours(&triangles);
        let mapping = Self {
            triangles,
            first,
            normals,
            grid,
            cell_start,
            cell_items,
            adjacent_start,
            adjacent,
        };
        if let Some((a, b)) = mapping.first_overlap() {
            return Err(object.error(Error::OverlappingUvs {
                elements: (a as usize, b as usize),
            }));
        }
        Ok(mapping)
    }

    /// The triangles of the cell holding `uv`.
    fn cell_items(&self, uv: DVec2) -> &[u32] {
        let (x, y) = cell_of(uv, self.grid);
        let c = y * self.grid + x;
        &self.cell_items[self.cell_start[c]..self.cell_start[c + 1]]
    }

    /// The triangle of `element` the point `p` lies on (the one it is furthest inside), with its
    /// barycentric coordinates.
    pub(crate) fn triangle_at(&self, p: Vec3, element: u32) -> Option<(&Triangle, [f64; 3])> {
        let range = self.first.get(element as usize)?..self.first.get(element as usize + 1)?;
        let tris = &self.triangles[*range.start as usize..*range.end as usize];
        let p = p.as_dvec3();
        tris.iter()
            .map(|t| (t, t.barycentric_3d(p)))
            .max_by(|a, b| inside(a.1).total_cmp(&inside(b.1)))
    }

    pub(crate) fn surface_point_on(&self, t: &Triangle, w: [f64; 3]) -> SurfacePoint {
        SurfacePoint {
            position: t.position_at(w),
            normal: self.normals[t.element as usize],
            element: t.element,
        }
    }
}

/// Pushes onto `triangles` element `e` of `object` cut into triangles in its plane (its
/// dominant axis' projection: concave elements and corners on a straight side too), with its
/// corners' texture coordinates `corner_uvs`; a triangle of no surface is left out.
///
/// # Errors
/// [`Error::InvalidUvs`] for a coordinate that is not finite or lies outside `[0, 1]^2`, or a
/// triangle whose image in texture space has no area or less than
/// [`UvMapping::MIN_TRIANGLE_AREA`].
fn element_triangles(
    object: &Object,
    e: usize,
    corner_uvs: &[Vec2],
    triangles: &mut Vec<Triangle>,
) -> Result<()> {
    let element = &object.elements()[e];
    let vertices = object.element_vertices(e);
    if corner_uvs
        .iter()
        .any(|uv| !(uv.is_finite() && uv.cmpge(Vec2::ZERO).all() && uv.cmple(Vec2::ONE).all()))
    {
        return Err(object.error(Error::InvalidUvs {
            element: e,
            reason: "a texture coordinate is not finite or lies outside [0, 1]",
        }));
    }
    let position = |k: usize| object.positions()[vertices[k] as usize];
    // Cut in the element's plane (its dominant axis' projection): concave elements and
    // corners on a straight side too.
    let flat: Vec<DVec2> = (0..vertices.len())
        .map(|k| project(position(k), element.dominant_axis()).as_dvec2())
        .collect();
    for [i, j, k] in crate::geometry::triangulate(&flat) {
        let p = [position(i), position(j), position(k)];
        let uv = [corner_uvs[i], corner_uvs[j], corner_uvs[k]];
        let [a, b, c] = uv.map(|u| u.as_dvec2());
        let uv_area = 0.5 * (b - a).perp_dot(c - a).abs();
        let [pa, pb, pc] = p.map(|q| q.as_dvec3());
        let area = 0.5 * (pb - pa).cross(pc - pa).length();
        // An image too small against its own extent for its corners' `f32` rounding.
        let extent = (a.max(b).max(c) - a.min(b).min(c)).max_element();
        if !(uv_area > 1e-12 * extent * extent && uv_area > 0.0) {
            return Err(object.error(Error::InvalidUvs {
                element: e,
                reason: "the texture coordinates of its corners enclose no area",
            }));
        }
        if uv_area < f64::from(UvMapping::MIN_TRIANGLE_AREA) {
            return Err(object.error(Error::InvalidUvs {
                element: e,
                reason: "a triangle's image in texture space is too small to bake (below \
                         UvMapping::MIN_TRIANGLE_AREA)",
            }));
        }
        if !(area > 0.0) {
            continue; // no surface: nothing lands on it
        }
        triangles.push(Triangle {
            element: e as u32,
            position: p,
            uv,
            jacobian: area / uv_area,
        });
    }
    Ok(())
}

/// At most one past `expected` of `uvs`, converted: a list that never ends is refused too.
fn collect_uvs(uvs: impl IntoIterator<Item = impl Into<Vec2>>, expected: usize) -> Vec<Vec2> {
    uvs.into_iter()
        .take(expected.saturating_add(1))
        .map(Into::into)
        .collect()
}

/// A triangle's box in texture space.
pub(crate) fn uv_box(t: &Triangle) -> (DVec2, DVec2) {
    let [a, b, c] = t.uv.map(|p| p.as_dvec2());
    (a.min(b).min(c), a.max(b).max(c))
}

/// The cell of a `grid x grid` grid over `[0, 1]^2` holding `uv` (clamped to the grid).
fn cell_of(uv: DVec2, grid: usize) -> (usize, usize) {
    let g = grid as f64;
    let c = (uv * g).clamp(DVec2::ZERO, DVec2::splat(g - 1.0));
    (c.x as usize, c.y as usize)
}

impl SurfaceMapping for UvMapping {
    fn surface_point(&self, uv: Vec2) -> Option<SurfacePoint> {
        if !uv.is_finite() {
            return None;
        }
        let uv = uv.as_dvec2();
        let (t, w) = self
            .cell_items(uv)
            .iter()
            .map(|&i| {
                let t = &self.triangles[i as usize];
                (t, t.barycentric_uv(uv))
            })
            .filter(|(_, w)| inside(*w) >= -EDGE_TOLERANCE)
            .max_by(|a, b| inside(a.1).total_cmp(&inside(b.1)))?;
        Some(self.surface_point_on(t, w))
    }

    /// The texture coordinates of the point of `element`'s triangles nearest `point` (by its
    /// barycentric coordinates in the triangle it is furthest inside).
    fn texture_coordinates(&self, point: Vec3, element: u32) -> Option<Vec2> {
        let (t, w) = self.triangle_at(point, element)?;
        let uv = t.uv_at(w).as_vec2();
        uv.is_finite().then_some(uv)
    }

    /// The area of the triangle holding the point over the area of its image in texture space.
    fn area_per_uv(&self, point: &SurfacePoint) -> Option<f32> {
        let (t, _) = self.triangle_at(point.position, point.element)?;
        let j = t.jacobian as f32;
        (j.is_finite() && j > 0.0).then_some(j)
    }
}

#[cfg(test)]
mod tests;
