//! A beam trace's budget: the rays traced and the beams and photons made, against their caps,
//! added cell by cell (piece by piece) by every band.

use std::sync::atomic::{AtomicUsize, Ordering};

use crate::error::{Error, Result};
use crate::trace::TraceOptions;

/// The rays traced and the beams and photons made so far by every band of a trace, against
/// [`TraceOptions::MAX_BEAM_RAYS`] and [`TraceOptions::MAX_BEAM_OUTPUT`]. Each band adds its
/// counts cell by cell and stops once a total passes its cap; the totals only grow, so whether a
/// trace passes a cap does not depend on the order in which bands run.
pub(super) struct Budget {
    pub(super) limits: Limits,
    rays: AtomicUsize,
    output: AtomicUsize,
}

/// The caps of a beam trace, and the row width past which rows are cut in pieces: the
/// documented constants, smaller in tests. `every_piece` traces every piece of elements in
/// every pass of a reflection, the brute force that the passes' skipping of pieces whose rays
/// met too few partial reflections is checked against (tests only).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Limits {
    pub(crate) rays: usize,
    pub(crate) output: usize,
    pub(crate) wide: usize,
    pub(crate) every_piece: bool,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            rays: TraceOptions::MAX_BEAM_RAYS,
            output: TraceOptions::MAX_BEAM_OUTPUT,
            wide: super::tracer::WIDE,
            every_piece: false,
        }
    }
}

impl Budget {
    pub(super) fn new(limits: Limits) -> Self {
        Self {
            limits,
            rays: AtomicUsize::new(0),
            output: AtomicUsize::new(0),
        }
    }

    /// Adds a cell's `rays` and `output`; an error once a total passes its cap.
    pub(super) fn spend(&self, rays: usize, output: usize) -> Result<()> {
        let over = |total: &AtomicUsize, n: usize, max: usize| {
            n > 0 && total.fetch_add(n, Ordering::Relaxed) + n > max
        };
        if over(&self.rays, rays, self.limits.rays) {
            return Err(Error::BeamBudget {
                what: "rays",
                max: self.limits.rays,
            });
        }
        if over(&self.output, output, self.limits.output) {
            return Err(Error::BeamBudget {
                what: "beams and photons",
                max: self.limits.output,
            });
        }
        Ok(())
    }
}
