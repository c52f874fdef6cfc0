//! The first hits of a directional light's rays: every element seen along the light, listed in
//! the cells of a 2D grid laid over the light's emission grid.
//!
//! A directional light's rays are parallel and start on one plane, so a ray's whole path up to
//! its first hit is known from the point it starts at. Each element's box, projected along the
//! light onto the emission plane (padded against rounding), is listed in the cells it covers,
//! with the least depth along the light at which the element may lie; a cell's list is ordered
//! by that depth. A ray reads its own cell and tests the elements in depth order, up to the first
//! whose least depth lies beyond the nearest hit found: no walk, no per-ray setup.

use rayon::prelude::*;

use super::grid::Shape;
use super::intersect::{ElementTest, Hit, Ray, RaySpace};
use super::packed::{Closest, Packed, element_bounds, magnitude, ray_pad};
use crate::scene::{Aabb, EmissionGrid, ObjectId, Scene};

/// Cells per mean projected element box width, along each axis.
const SPLIT: f64 = 3.0;
/// At most this many cells per element, and in all.
const CELLS_PER_ELEMENT: usize = 8;
const MAX_CELLS: usize = 1 << 24;
/// An element covering more cells than this goes to the list every ray reads (a floor under the
/// water), not into the cells.
const BIG_CELLS: u64 = 256;
/// At most this many cell entries per element: more, and the grid would not serve (elements long
/// across the light); tracing then uses its general structure for first hits too.
const ENTRIES_PER_ELEMENT: usize = 64;
/// At most this many elements in the list every ray reads.
const MAX_BIG: usize = 16;

/// One listed element: the least depth along the light at which it may be hit, measured from
/// the emission plane (padded), and its index in [`DirectionGrid::packed`].
#[derive(Clone, Copy, Debug)]
struct Entry {
    depth: f32,
    index: u32,
}

/// A convex element's edges seen along the light: edge `k`'s signed distance (in world units,
/// positive outside) from the ray starting at emission-grid coordinates `(a, b)` is
/// `a * da[k] + b * db[k] + c[k]`. A ray farther than `margin` inside every edge surely hits
/// the element's plane inside it, and one farther than `margin` outside any edge surely misses
/// it, by either element test: only the rays in between need the test. Elements that are not
/// convex triangles or quads seen along the light have `margin` infinite (always tested).
#[derive(Clone, Copy, Debug)]
struct Edges {
    da: glam::Vec4,
    db: glam::Vec4,
    c: glam::Vec4,
    margin: f32,
}

impl Edges {
    /// Always tested.
    const NONE: Self = Self {
        da: glam::Vec4::ZERO,
        db: glam::Vec4::ZERO,
        c: glam::Vec4::ZERO,
        margin: f32::INFINITY,
    };

    /// The edges of the polygon `corners` (world units, in the plane across the light, origin at
    /// emission-grid coordinates `(0, 0)`), for grid steps `steps`, decided beyond `margin`.
    fn new(corners: &[glam::DVec2], steps: [f64; 2], margin: f64) -> Self {
        let k = corners.len();
        if !(3..=4).contains(&k) {
            return Self::NONE;
        }
        let area: f64 = (0..k)
            .map(|i| corners[i].perp_dot(corners[(i + 1) % k]))
            .sum();
        let sign = area.signum();
        let mut edges = Self {
            da: glam::Vec4::ZERO,
            db: glam::Vec4::ZERO,
            // A missing fourth edge: always far inside.
            c: glam::Vec4::splat(f32::MIN),
            margin: 0.0,
        };
        let mut size = 0f64;
        for i in 0..k {
            let (a, b, next) = (corners[i], corners[(i + 1) % k], corners[(i + 2) % k]);
            let e = b - a;
            let len = e.length();
            // Convex, every turn the same way as the area, none flat.
            if !(len > 0.0) || (e.perp_dot(next - b) * sign <= 0.0) {
                return Self::NONE;
            }
            // Outward unit normal, and the distance of `x` outside: `n . (x - a)`.
            let n = glam::DVec2::new(e.y, -e.x) * (sign / len);
            edges.da[i] = (n.x * steps[0]) as f32;
            edges.db[i] = (n.y * steps[1]) as f32;
            edges.c[i] = (-n.dot(a)) as f32;
            size = size.max(a.abs().max_element());
        }
        // The rounding of the coefficients and of the sums, in `f32`, over coordinates up to
        // the corners' magnitude (the rays that matter are within the element's reach).
        edges.margin = (margin + 16.0 * f64::from(f32::EPSILON) * size) as f32;
        if !(edges.margin.is_finite() && (edges.da + edges.db + edges.c).is_finite()) {
            return Self::NONE;
        }
        edges
    }
}

/// The first-hit grid of one [`EmissionGrid`]'s rays (see the module docs).
#[derive(Clone, Debug)]
pub(crate) struct DirectionGrid {
    /// The cell size in emission-grid coordinates and its reciprocal, and the cell counts.
    inv: [f32; 2],
    dims: [u32; 2],
    /// Cell `c` (index `j * dims[0] + i`) lists `entries[starts[c]..starts[c + 1]]`, by depth.
    starts: Vec<u32>,
    entries: Vec<Entry>,
    /// The elements every ray reads, by depth.
    big: Vec<Entry>,
    /// The test data and (object, element) of every element listed, and its edges as seen
    /// along the light.
    packed: Vec<Packed>,
    edges: Vec<Edges>,
    ids: Vec<(u32, u32)>,
    /// The largest coordinate magnitude of the scene's elements' boxes.
    scale: f32,
    /// The rounding of a point along a ray, `ray.at(t)`, for any `t` up to the reach of the
    /// grid's rays: 16 ulps of that reach.
    along: f32,
}

impl DirectionGrid {
    /// The grid for the rays of `grid` through `scene`, or `None` where it would not serve
    /// (elements long across the light, too many elements every ray must read, nothing to list,
    /// or anything not finite).
    pub(crate) fn build(scene: &Scene, grid: &EmissionGrid) -> Option<Self> {
        let (nu, nv) = grid.dims();
        let d = grid.direction().as_dvec3();
        let (origin, u_step, v_step) = grid.frame();
        let (origin, u, v) = (origin.as_dvec3(), u_step.as_dvec3(), v_step.as_dvec3());
        let steps = [u.length(), v.length()];
        // The grid coordinates `(a, b)` of the ray through `p` and its parameter there,
        // `p = origin + a u + b v + t d`, solved exactly (Cramer's rule in `f64`): the steps need
        // not be exactly across the light, nor the point differences computed in `f32`.
        let det = u.dot(v.cross(d));
        let coordinates = move |p: glam::DVec3| {
            let q = p - origin;
            glam::DVec3::new(
                q.dot(v.cross(d)) / det,
                u.dot(q.cross(d)) / det,
                u.dot(v.cross(q)) / det,
            )
        };
        let far = grid.point(nu as f32, nv as f32);
        let ids: Vec<(u32, u32)> = scene
            .objects()
            .iter()
            .enumerate()
            .flat_map(|(o, object)| (0..object.elements().len() as u32).map(move |e| (o as u32, e)))
            .collect();
        let boxes: Vec<Aabb> = ids
            .par_iter()
            .map(|&(o, e)| element_bounds(&scene.objects()[o as usize], e as usize))
            .collect();
        let bounds = boxes.iter().fold(Aabb::EMPTY, |a, b| a.union(*b));
        let scale = magnitude(&bounds);
        // Every magnitude a first hit involves: the ray's origin on the emission plane, the
        // elements' coordinates, and the ray parameter (at most the distance across both).
        let reach = f64::from(
            scale
                + grid.point(0.0, 0.0).abs().max_element()
                + far.abs().max_element()
                + (bounds.size().length() + (far - grid.point(0.0, 0.0)).length()),
        );
        // The padding of each projected box and least depth, in world units: far above the
        // rounding of a ray's origin (a few ulps of `reach`), of a hit point's distance from its
        // element's box ([`ray_pad`], 32 ulps of the magnitudes, and `along`) and of the depth
        // and grid coordinates computed here and per ray.
        let pad = 128.0 * f64::from(f32::EPSILON) * reach;
        if !(pad.is_finite() && steps[0] > 0.0 && steps[1] > 0.0 && det.abs() > 0.0)
            || ids.is_empty()
        {
            return None;
        }
        // Each element's projected box in emission-grid coordinates, and least depth, padded.
        let projected: Vec<Option<([f64; 4], f32)>> = boxes
            .par_iter()
            .map(|b| {
                if b.is_empty() {
                    return None;
                }
                let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
                for c in b.corners() {
                    let q = coordinates(c.as_dvec3());
                    for (k, x) in q.to_array().into_iter().enumerate() {
                        lo[k] = lo[k].min(x);
                        hi[k] = hi[k].max(x);
                    }
                }
                let r = [
                    lo[0] - pad / steps[0],
                    hi[0] + pad / steps[0],
                    lo[1] - pad / steps[1],
                    hi[1] + pad / steps[1],
                ];
                // Outside the emission grid: no ray can hit it first.
                let inside = r[1] >= 0.0 && r[0] <= nu as f64 && r[3] >= 0.0 && r[2] <= nv as f64;
                (inside && r.iter().all(|x| x.is_finite())).then(|| (r, (lo[2] - pad) as f32))
            })
            .collect();
        let seen: Vec<usize> = (0..ids.len()).filter(|&i| projected[i].is_some()).collect();
        if seen.is_empty() {
            return None;
        }
        // Cells about a third of the mean projected box, clipped to the emission grid.
        let mut mean = [0f64; 2];
        for &i in &seen {
            let r = projected[i].expect("seen").0;
            mean[0] += r[1].min(nu as f64) - r[0].max(0.0);
            mean[1] += r[3].min(nv as f64) - r[2].max(0.0);
        }
        let cap = (CELLS_PER_ELEMENT * seen.len()).min(MAX_CELLS) as f64;
        let mut dims = [0f64; 2];
        for (k, n) in [nu, nv].into_iter().enumerate() {
            let w = (mean[k] / seen.len() as f64 / SPLIT).max(1e-9);
            dims[k] = (n as f64 / w).round().clamp(1.0, cap);
        }
        if dims[0] * dims[1] > cap {
            let f = (cap / (dims[0] * dims[1])).sqrt();
            dims = dims.map(|x| (x * f).floor().max(1.0));
        }
        let dims = dims.map(|x| x as u32);
        let inv = [dims[0] as f32 / nu as f32, dims[1] as f32 / nv as f32];
        let mut this = Self {
            inv,
            dims,
            starts: Vec::new(),
            entries: Vec::new(),
            big: Vec::new(),
            packed: Vec::new(),
            edges: Vec::new(),
            ids: Vec::new(),
            scale,
            along: 16.0 * f32::EPSILON * reach as f32,
        };
        // Each seen element's cell range; elements by least depth (then index), so that every
        // cell's list comes out in depth order.
        let mut order: Vec<(usize, [u32; 4], f32)> = seen
            .iter()
            .map(|&i| {
                let (r, depth) = projected[i].expect("seen");
                // Rounded outwards into `f32`, then through the rays' own cell function.
                let lo = |x: f64| (x as f32).next_down();
                let hi = |x: f64| (x as f32).next_up();
                let range = [
                    this.cell_of(lo(r[0]), 0),
                    this.cell_of(hi(r[1]), 0),
                    this.cell_of(lo(r[2]), 1),
                    this.cell_of(hi(r[3]), 1),
                ];
                (i, range, depth)
            })
            .collect();
        order.sort_by(|a, b| a.2.total_cmp(&b.2).then(a.0.cmp(&b.0)));
        // Of the cells under each element's box, those its projected polygon meets, grown by the
        // padding, the growth of its box for corners off its plane (a plane point of the
        // element lies within that of its corners' polygon), and the rounding of `cell_of`.
        let slop = 8.0 * f64::from(f32::EPSILON) * (nu.max(nv) as f64 + 1.0);
        let cell_w = [1.0 / f64::from(inv[0]), 1.0 / f64::from(inv[1])];
        let step = steps[0].min(steps[1]);
        let lists: Vec<Option<Vec<u32>>> = order
            .par_iter()
            .map(|&(i, r, _)| {
                if u64::from(r[1] - r[0] + 1) * u64::from(r[3] - r[2] + 1) > BIG_CELLS {
                    return None;
                }
                let (o, e) = ids[i];
                let object = &scene.objects()[o as usize];
                let vertices = object.element_vertices(e as usize);
                let mut corners = Aabb::EMPTY;
                let mut c = Vec::with_capacity(vertices.len());
                for &vertex in vertices {
                    let p = object.positions()[vertex as usize];
                    corners = corners.grow(p);
                    c.push(coordinates(p.as_dvec3()).truncate());
                }
                let b = &boxes[i];
                let growth = f64::from((corners.min - b.min).max_element())
                    .max(f64::from((b.max - corners.max).max_element()))
                    .max(0.0);
                let shape = Shape::polygon(&c, (pad + growth) / step + slop);
                let mut cells = Vec::new();
                for j in r[2]..=r[3] {
                    let (y0, y1) = (f64::from(j) * cell_w[1], f64::from(j + 1) * cell_w[1]);
                    for i in r[0]..=r[1] {
                        let (x0, x1) = (f64::from(i) * cell_w[0], f64::from(i + 1) * cell_w[0]);
                        if shape.meets([x0, y0, x1, y1]) {
                            cells.push(j * dims[0] + i);
                        }
                    }
                }
                Some(cells)
            })
            .collect();
        let cells = dims[0] as usize * dims[1] as usize;
        let mut counts = vec![0u32; cells + 1];
        let mut listed = 0usize;
        for (slot, (list, (_, _, depth))) in lists.iter().zip(&order).enumerate() {
            match list {
                None => this.big.push(Entry {
                    depth: *depth,
                    index: slot as u32,
                }),
                Some(list) => {
                    listed += list.len();
                    for &c in list {
                        counts[c as usize + 1] += 1;
                    }
                }
            }
        }
        if this.big.len() > MAX_BIG || listed > ENTRIES_PER_ELEMENT * seen.len() {
            return None;
        }
        for c in 0..cells {
            counts[c + 1] += counts[c];
        }
        let mut fill = counts.clone();
        let mut entries = vec![
            Entry {
                depth: 0.0,
                index: 0
            };
            listed
        ];
        for (slot, (list, (_, _, depth))) in lists.iter().zip(&order).enumerate() {
            for &c in list.iter().flatten() {
                let at = &mut fill[c as usize];
                entries[*at as usize] = Entry {
                    depth: *depth,
                    index: slot as u32,
                };
                *at += 1;
            }
        }
        this.starts = counts;
        this.entries = entries;
        this.ids = order.iter().map(|&(i, _, _)| ids[i]).collect();
        // How far from the exact answer a ray's decision can be: its origin lies within a few
        // ulps of `magnitude` of the exact point at its grid coordinates; the watertight test's
        // projected corners are rounded by a few ulps of the magnitudes; the paper's hit point
        // by a few ulps of them over the cosine between the ray and the plane. 64 ulps of the
        // magnitude, over that cosine too, bounds them all with a wide margin; a plane point of
        // an element whose corners lie off its plane is within twice its box's growth of them.
        let corners_of_grid = [
            (0.0, 0.0),
            (nu as f32, 0.0),
            (0.0, nv as f32),
            (nu as f32, nv as f32),
        ];
        let magnitude = corners_of_grid
            .iter()
            .map(|&(a, b)| grid.point(a, b).abs().max_element())
            .fold(scale, f32::max);
        let ulps = 64.0 * f64::from(f32::EPSILON) * f64::from(magnitude);
        this.edges = this
            .ids
            .par_iter()
            .map(|&(o, e)| {
                let object = &scene.objects()[o as usize];
                let c: Vec<glam::DVec2> = object
                    .element_vertices(e as usize)
                    .iter()
                    .map(|&vertex| {
                        let q = coordinates(object.positions()[vertex as usize].as_dvec3());
                        glam::DVec2::new(q.x * steps[0], q.y * steps[1])
                    })
                    .collect();
                let n = object.elements()[e as usize].normal().as_dvec3();
                let b = element_bounds(object, e as usize);
                let mut corners = Aabb::EMPTY;
                for &vertex in object.element_vertices(e as usize) {
                    corners = corners.grow(object.positions()[vertex as usize]);
                }
                let growth = f64::from((corners.min - b.min).max_element())
                    .max(f64::from((b.max - corners.max).max_element()))
                    .max(0.0);
                let cos = n.dot(d).abs();
                Edges::new(&c, steps, ulps * (1.0 + 1.0 / cos) + 2.0 * growth)
            })
            .collect();
        this.packed = this
            .ids
            .par_iter()
            .map(|&(o, e)| Packed::new(&scene.objects()[o as usize], e as usize))
            .collect();
        Some(this)
    }

    /// The cell column (`k = 0`) or row (`k = 1`) of emission-grid coordinate `x`, clamped to
    /// the grid: monotone in `x`, so the build and the rays agree on which cells an interval
    /// meets.
    #[inline(always)]
    fn cell_of(&self, x: f32, k: usize) -> u32 {
        // `as` saturates: a negative or NaN coordinate gives 0.
        ((x * self.inv[k]) as u32).min(self.dims[k] - 1)
    }

    /// The nearest hit of `ray`, a ray of the emission grid this was built for starting at its
    /// emission-grid coordinates `ab`, by `test`; `space` is the ray's [`RaySpace`].
    #[inline]
    pub(crate) fn closest(
        &self,
        scene: &Scene,
        ray: &Ray,
        space: &RaySpace,
        ab: (f32, f32),
        test: ElementTest,
    ) -> Option<Hit> {
        match (test, space.kz()) {
            (ElementTest::Paper, _) => self.closest_as::<false, 2>(scene, ray, space, ab),
            (ElementTest::Watertight, 0) => self.closest_as::<true, 0>(scene, ray, space, ab),
            (ElementTest::Watertight, 1) => self.closest_as::<true, 1>(scene, ray, space, ab),
            (ElementTest::Watertight, _) => self.closest_as::<true, 2>(scene, ray, space, ab),
        }
    }

    /// [`DirectionGrid::closest`] with the test fixed at compile time: the nearest hit of `ray`, a ray of the emission grid this was built for starting at its
    /// emission-grid coordinates `(a, b)` ([`EmissionGrid::point`]), by the watertight test if
    /// `WATERTIGHT` (`space` being the ray's [`RaySpace`], whose `kz` is `KZ`), else the paper's:
    /// the same hit as [`BruteForce`](super::BruteForce)'s, ties included.
    #[inline(never)]
    fn closest_as<const WATERTIGHT: bool, const KZ: usize>(
        &self,
        scene: &Scene,
        ray: &Ray,
        space: &RaySpace,
        (a, b): (f32, f32),
    ) -> Option<Hit> {
        let mut best = Closest::new(ray);
        let c = (self.cell_of(b, 1) * self.dims[0] + self.cell_of(a, 0)) as usize;
        let (first, end) = (self.starts[c] as usize, self.starts[c + 1] as usize);
        for list in [&self.entries[first..end], &self.big[..]] {
            self.test_list::<WATERTIGHT, KZ>(scene, ray, space, (a, b), list, &mut best);
        }
        best.id.map(|(o, e)| Hit {
            t: best.t,
            position: ray.at(best.t),
            object: ObjectId(o),
            element: e,
        })
    }

    /// Offers `best` the hits of the elements of `list` (by depth), up to the first whose least
    /// depth lies beyond the nearest hit: its hits, and all later ones', would be farther.
    #[inline(always)]
    fn test_list<const WATERTIGHT: bool, const KZ: usize>(
        &self,
        scene: &Scene,
        ray: &Ray,
        space: &RaySpace,
        (a, b): (f32, f32),
        list: &[Entry],
        best: &mut Closest,
    ) {
        for entry in list {
            if entry.depth > best.t {
                break;
            }
            let i = entry.index as usize;
            let edges = &self.edges[i];
            let f = edges.da * a + edges.db * b + edges.c;
            let m = edges.margin;
            if f.cmpgt(glam::Vec4::splat(m)).any() {
                // Surely outside an edge: surely missed.
                continue;
            }
            let (o, e) = self.ids[i];
            let p = &self.packed[i];
            if f.cmplt(glam::Vec4::splat(-m)).all() {
                // Surely inside every edge: the test's answer is its plane's `t`, if in range.
                let t = p.plane_t(ray);

                if t > ray.t_min && t < best.t_max() {
                    best.offer(t, (o, e));
                }
                continue;
            }
            if let Some(t) = self.test_as::<WATERTIGHT, KZ>(scene, ray, space, i, best.t_max()) {
                best.offer(t, (o, e));
            }
        }
    }

    /// The element test of listed element `i` for `ray` (a ray the edges do not decide, rare:
    /// out of the loop, which keeps its registers).
    #[cold]
    #[inline(never)]
    fn test_as<const WATERTIGHT: bool, const KZ: usize>(
        &self,
        scene: &Scene,
        ray: &Ray,
        space: &RaySpace,
        i: usize,
        t_max: f32,
    ) -> Option<f32> {
        let (o, e) = self.ids[i];
        let object = &scene.objects()[o as usize];
        // The box test's padding: a computed hit point lies within `ray_pad` of its element's
        // box, and `ray.at` rounds it by a few ulps of `t` more.
        let pad = ray_pad(ray, self.scale) + self.along;
        self.packed[i].test_boxed_as::<WATERTIGHT, KZ>(ray, space, t_max, pad, object, e as usize)
    }

    /// The number of cells, cell entries and elements every ray reads (for tests and docs).
    #[allow(dead_code)]
    pub(crate) fn size(&self) -> (usize, usize, usize) {
        (self.starts.len() - 1, self.entries.len(), self.big.len())
    }
}
