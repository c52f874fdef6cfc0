//! A grid's pass of beams: the tracer set up for one grid and one code of reflections, then
//! its beams started from the elements (`elements.rs`) or its cells traced band of rows by
//! band in parallel, their corner rays on the grid's border moved just inside it.

use glam::Vec2;

use super::share::Share;
use super::tracer::Tracer;
use super::visibility::Occluders;
use super::{BAND, Band, BeamWork, Budget};
use crate::error::Result;
use crate::trace::path::Structures;
use crate::trace::query::Accelerator;
use crate::trace::{driver, first};

/// The beams and photons of `grid`'s paths of `code` ([`Split::Code`]), started from the
/// elements ([`BeamStart::Elements`](crate::trace::BeamStart::Elements), a parallel grid) or from the cells band of rows by band in
/// parallel (on a grid wider than [`WIDE`] cells, piece of a row by piece), within `budget`;
/// and the most partial reflections any of its rays met. The pass is worth `worth` units of the
/// progress, reported as its cells (pieces) are done; every pass checks for cancellation. A grid
/// traced from its cells asks `occluders` (the grid's, built once for its passes) where its
/// rays pass an element between them. A pass of a reflection started from the elements traces
/// only the pieces whose rays in the pass of code 0 met enough partial reflections (`reach`,
/// [`Tracer::beams_from_elements`]).
pub(super) fn trace_grid<I: Accelerator>(
    work: &BeamWork<'_>,
    structures: Structures<'_, I>,
    occluders: Option<&Occluders>,
    (code, reach): (u32, Option<&[u32]>),
    worth: u64,
) -> Result<(Vec<Band>, u32)> {
    let BeamWork {
        scene,
        options,
        beams,
        grid,
        pieces,
        progress,
        budget,
    } = *work;
    let partial = std::sync::atomic::AtomicU32::new(0);
    let tracer = Tracer {
        finest: 0.5 * 0.25f32.powi(beams.subdivisions as i32),
        subdivisions: beams.subdivisions,
        code,
        partial: &partial,
        scene,
        structures,
        options,
        grid,
        parallel: first::parallel_space(grid),
        share: Share::new(progress, worth, grid.len() as u64),
        occluders,
    };
    if let Some(pieces) = pieces {
        let bands = tracer.beams_from_elements(pieces, reach, budget, progress)?;
        return Ok((bands, partial.into_inner()));
    }
    let (nu, nv) = grid.dims();
    // The pieces of work: `BAND` whole rows, or on a wide grid one row's run of `WIDE` cells.
    let wide = budget.limits.wide;
    let (rows_per, cols_per) = if nu > wide { (1, wide) } else { (BAND, nu) };
    let across = nu.div_ceil(cols_per.max(1));
    let piece = |w: usize| {
        let (b, c) = (w / across, w % across);
        let rows = b * rows_per..((b + 1) * rows_per).min(nv);
        let cols = c * cols_per..((c + 1) * cols_per).min(nu);
        (rows, cols)
    };
    let mut bands = Vec::new();
    driver::drive(
        driver::Blocks {
            count: nv.div_ceil(rows_per) * across,
            progress,
            // Reported cell by cell instead ([`Tracer::share`]).
            units: |_| 0,
        },
        |w| {
            let (rows, cols) = piece(w);
            tracer.cells(rows, cols, budget)
        },
        |band| bands.push(band),
    )?;
    Ok((bands, partial.into_inner()))
}

impl<I: Accelerator> Tracer<'_, I> {
    /// The beams and photons of the cells `rows x cols` of the grid, within `budget`, each cell
    /// reported to the progress once done.
    fn cells(
        &self,
        rows: std::ops::Range<usize>,
        cols: std::ops::Range<usize>,
        budget: &Budget,
    ) -> Result<Band> {
        let width = cols.len();
        let mut band = self.band();
        // The corner rays of the piece's cells, row by row, those on the grid's border traced
        // from just inside it ([`inside`]).
        let (nu, nv) = self.grid.dims();
        let mut corners = Vec::with_capacity((width + 1) * (rows.len() + 1));
        for j in rows.start..=rows.end {
            for i in cols.start..=cols.end {
                corners.push(self.corner(inside(i, nu), inside(j, nv), &mut band.arena));
            }
        }
        band.rays += corners.len();
        budget.spend(corners.len(), 0)?;
        for j in 0..rows.len() {
            for i in 0..width {
                let done = (rows.start + j) * nu + cols.start + i;
                // A spot's cells outside its cone carry nothing.
                let Some(factor) = self.grid.cell_factor([cols.start + i, rows.start + j]) else {
                    self.share.done(done)?;
                    continue;
                };
                band.factor = factor;
                let (rays, made) = (band.rays, band.beams.len() + band.photons.len());
                let at = |di: usize, dj: usize| corners[(j + dj) * (width + 1) + i + di];
                self.cell([at(0, 0), at(1, 0), at(1, 1), at(0, 1)], &mut band);
                budget.spend(
                    band.rays - rays,
                    band.beams.len() + band.photons.len() - made,
                )?;
                self.share.done(done)?;
            }
        }
        Ok(band)
    }
}

/// How far inside the grid, as a fraction of a cell, the corner rays on its border start.
const BORDER: f32 = 1e-3;

/// The grid coordinate of corner `k` of a side of `n` cells, moved just inside the grid at its
/// ends (`0` and `n`): a grid spans its target's bounds, so an object that fills it has its
/// outline right under the border's rays, where an intersection test's tie rule may let a ray
/// pass an element's edge. Such a ray would miss the object while its cell lies over it, and
/// the cell would give the object's light up as missed. A ray a hair inside meets the object;
/// the sliver between it and the border carries its cell's power as the rest of the cell does.
fn inside(k: usize, n: usize) -> f32 {
    let far = n as f32;
    if k == 0 {
        BORDER.min(0.5 * far)
    } else if k == n {
        // One step down where the grid is too wide for the fraction to show in `f32`.
        let nudged = far - BORDER;
        if nudged < far {
            nudged
        } else {
            f32::from_bits(far.to_bits() - 1)
        }
    } else {
        k as f32
    }
}

/// Grid coordinates `q` of a cell's corner, or of a point on a side between two corners, with
/// a coordinate moved just inside the grid ([`inside`]) put back on the grid's border, of
/// `dims` cells: the part of a border cell an element covers is clipped from the whole cell,
/// whose flux it shares, not from the corners' rays' triangle.
pub(super) fn on_border(q: Vec2, (nu, nv): (usize, usize)) -> glam::DVec2 {
    let back = |x: f32, n: usize| {
        if x == inside(0, n) {
            0.0
        } else if x == inside(n, n) {
            n as f64
        } else {
            f64::from(x)
        }
    };
    glam::DVec2::new(back(q.x, nu), back(q.y, nv))
}
