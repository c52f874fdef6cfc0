//! [`ExtentsMapping`], the paper's mapping: one texture over an object's extents, the default
//! of every receiver.

use glam::{Vec2, Vec3};

use super::element::{dominant_axis, point_in_polygon, project};
use super::mapping::{SurfaceMapping, SurfacePoint};
use super::object::Object;
use crate::geometry::counting_sort;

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
