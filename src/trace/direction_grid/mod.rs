//! The first hits of a directional light's rays: every element seen along the light, listed in
//! the cells of a 2D grid laid over the light's emission grid.
//!
//! A directional light's rays are parallel and start on one plane, so a ray's whole path up to
//! its first hit is known from the point it starts at. Each element's polygon, projected along
//! the light onto the emission plane (padded against rounding), is listed in the cells it meets,
//! with the least depth along the light at which the element may be hit; a cell's list is
//! ordered by that depth. The element's edges seen along the light decide most rays without the
//! element test. A ray reads its own cell and tests the elements in depth order, up to the first
//! whose least depth lies beyond the nearest hit found: no walk, no per-ray setup.

use glam::Vec3;

mod build;

use super::intersect::{Hit, Kernel, Ray};
use super::packed::{Closest, plane_t, test_element};
use super::query::{Query, Visit};
use crate::geometry::Edges;
#[cfg(doc)]
use crate::trace::emission::EmissionGrid;

/// One listed element: the least depth along the light at which it may be hit, measured from
/// the emission plane (padded), and its index in [`DirectionGrid::ids`].
#[derive(Clone, Copy, Debug)]
struct Entry {
    depth: f32,
    index: u32,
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
    /// The (object, element) of every element listed, its plane (normal and offset) and its
    /// edges as seen along the light.
    ids: Vec<(u32, u32)>,
    planes: Vec<(Vec3, f32)>,
    edges: Vec<Edges>,
}

impl DirectionGrid {
    /// The cell column (`k = 0`) or row (`k = 1`) of emission-grid coordinate `x`, clamped to
    /// the grid: monotone in `x`, so the build and the rays agree on which cells an interval
    /// meets.
    #[inline(always)]
    fn cell_of(&self, x: f32, k: usize) -> u32 {
        // `as` saturates: a negative or NaN coordinate gives 0.
        ((x * self.inv[k]) as u32).min(self.dims[k] - 1)
    }

    /// The nearest hit of `query`, whose ray is a ray of the emission grid this was built for
    /// starting at its emission-grid coordinates `ab` ([`EmissionGrid::point`]): the same hit as
    /// [`BruteForce`](super::BruteForce)'s, ties included.
    #[inline]
    pub(crate) fn closest(&self, query: &Query<'_>, ab: (f32, f32)) -> Option<Hit> {
        query.dispatch(FirstHit { grid: self, ab })
    }

    /// Offers `best` the hits of the elements of `list` (by depth), up to the first whose least
    /// depth lies beyond the nearest hit: its hits, and all later ones', would be farther.
    #[inline(always)]
    fn offer_list<K: Kernel>(
        &self,
        query: &Query<'_>,
        (a, b): (f32, f32),
        list: &[Entry],
        best: &mut Closest<'_>,
    ) {
        for entry in list {
            if entry.depth > best.t {
                break;
            }
            let i = entry.index as usize;
            let (outside, inside) = self.edges[i].decide(a, b);
            if outside {
                // Surely missed.
                continue;
            }
            let (o, e) = self.ids[i];
            if inside {
                // Surely inside every edge: the test's answer is its plane's `t` (computed as
                // the tests compute it), if in range.
                let (n, offset) = self.planes[i];
                let t = plane_t(n, offset, query.ray);
                if t > query.ray.t_min && t < best.t_max() {
                    best.offer(t, (o, e));
                }
                continue;
            }
            if let Some(t) = self.test::<K>(query, i, best.t_max()) {
                best.offer(t, (o, e));
            }
        }
    }

    /// The element test of listed element `i` (a ray the edges do not decide, rare: out of the
    /// loop, which keeps its registers).
    #[cold]
    #[inline(never)]
    fn test<K: Kernel>(&self, query: &Query<'_>, i: usize, t_max: f32) -> Option<f32> {
        let (o, e) = self.ids[i];
        let object = &query.scene.objects()[o as usize];
        let ray = Ray {
            t_max,
            ..*query.ray
        };
        test_element::<K>(&ray, &query.space, object, e as usize)
    }

    /// The number of cells, cell entries and elements every ray reads (for tests and docs).
    #[allow(dead_code)]
    pub(crate) fn size(&self) -> (usize, usize, usize) {
        (self.starts.len() - 1, self.entries.len(), self.big.len())
    }
}

/// [`DirectionGrid::closest`]'s work.
struct FirstHit<'g> {
    grid: &'g DirectionGrid,
    ab: (f32, f32),
}

impl Visit for FirstHit<'_> {
    type Output = Option<Hit>;

    /// The ray's own cell's list, then the list every ray reads.
    #[inline(never)]
    fn visit<K: Kernel>(self, query: &Query<'_>) -> Option<Hit> {
        let grid = self.grid;
        let (a, b) = self.ab;
        let mut best = query.closest();
        let c = (grid.cell_of(b, 1) * grid.dims[0] + grid.cell_of(a, 0)) as usize;
        let (first, end) = (grid.starts[c] as usize, grid.starts[c + 1] as usize);
        for list in [&grid.entries[first..end], &grid.big[..]] {
            grid.offer_list::<K>(query, self.ab, list, &mut best);
        }
        best.hit(query.ray)
    }
}
