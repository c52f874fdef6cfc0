//! Progress and cancellation of long work (tracing, baking), shared with another thread.
//!
//! A leaf module. A [`Progress`] is handed by reference to the `_with_progress` form of every long
//! call: [`trace_photons_with_progress`](crate::trace::trace_photons_with_progress),
//! [`trace_beams_with_progress`](crate::trace::trace_beams_with_progress),
//! [`Baker::bake_with_progress`](crate::bake::Baker::bake_with_progress) and
//! [`bake_textures_with_progress`](crate::bake::bake_textures_with_progress); another thread may poll
//! [`Progress::fraction`] and call [`Progress::cancel`], after which the work stops soon and returns
//! [`Error::Cancelled`](crate::Error::Cancelled), never a partial result.
//!
//! ```
//! use std::sync::Arc;
//! use caustics::progress::Progress;
//! let progress = Arc::new(Progress::new());
//! let watcher = Arc::clone(&progress);
//! let ui = std::thread::spawn(move || watcher.fraction()); // poll from anywhere
//! assert!(ui.join().unwrap() <= 1.0);
//! progress.cancel();
//! assert!(progress.is_cancelled());
//! ```

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// Counts of work done, and a cancellation flag; every method takes `&self` and may be called
/// from any thread.
#[derive(Debug, Default)]
pub struct Progress {
    done: AtomicU64,
    total: AtomicU64,
    cancelled: AtomicBool,
    /// How the current job advanced, for the crate's tests.
    #[cfg(test)]
    pub(crate) steps: Steps,
}

/// How a job's progress advanced: the steps it took, the largest, and whether it ever passed
/// its total. A hook for the crate's tests, which check that long work reports as it goes.
#[cfg(test)]
#[derive(Debug, Default)]
pub(crate) struct Steps {
    /// The calls that advanced the progress by at least a unit.
    pub(crate) count: AtomicU64,
    /// The most units one call advanced it by.
    pub(crate) largest: AtomicU64,
    /// The progress went past its total at some step.
    pub(crate) passed: AtomicBool,
}

#[cfg(test)]
impl Steps {
    /// A step of `n` units from `before` done, of a job of `total`.
    fn record(&self, before: u64, n: u64, total: u64) {
        if n > 0 {
            self.count.fetch_add(1, Ordering::Relaxed);
            self.largest.fetch_max(n, Ordering::Relaxed);
            if before + n > total {
                self.passed.store(true, Ordering::Relaxed);
            }
        }
    }
}

impl Progress {
    /// Fresh progress: nothing done, nothing to do, not cancelled.
    #[must_use]
    pub fn new() -> Self {
        Self::default()
    }

    /// Asks the work to stop. It stops within one block of work (a few thousand photons, a cell
    /// of beams, a row of texels) and returns `Error::Cancelled`.
    pub fn cancel(&self) {
        self.cancelled.store(true, Ordering::Relaxed);
    }

    /// Clears the counts and the cancellation, to reuse the progress for another job (a cancelled
    /// progress stays cancelled, and cancels every job it is given, until reset).
    pub fn reset(&self) {
        self.done.store(0, Ordering::Relaxed);
        self.total.store(0, Ordering::Relaxed);
        self.cancelled.store(false, Ordering::Relaxed);
    }

    /// `true` once [`Progress::cancel`] was called.
    #[must_use]
    pub fn is_cancelled(&self) -> bool {
        self.cancelled.load(Ordering::Relaxed)
    }

    /// Units of work done so far (photons traced, cells of beams traced, texels baked).
    #[must_use]
    pub fn done(&self) -> u64 {
        self.done.load(Ordering::Relaxed)
    }

    /// Units of work of the current job.
    #[must_use]
    pub fn total(&self) -> u64 {
        self.total.load(Ordering::Relaxed)
    }

    /// `done / total` in `[0, 1]` (0 before any job started, and for a job with nothing to do).
    #[must_use]
    pub fn fraction(&self) -> f32 {
        let (d, t) = (self.done(), self.total());
        if t == 0 {
            0.0
        } else {
            (d as f64 / t as f64).min(1.0) as f32
        }
    }

    /// Starts a job of `total` units.
    pub(crate) fn start(&self, total: u64) {
        self.done.store(0, Ordering::Relaxed);
        self.total.store(total, Ordering::Relaxed);
        #[cfg(test)]
        {
            self.steps.count.store(0, Ordering::Relaxed);
            self.steps.largest.store(0, Ordering::Relaxed);
            self.steps.passed.store(false, Ordering::Relaxed);
        }
    }

    /// Adds `n` units done.
    pub(crate) fn advance(&self, n: u64) {
        let before = self.done.fetch_add(n, Ordering::Relaxed);
        #[cfg(test)]
        self.steps.record(before, n, self.total());
        #[cfg(not(test))]
        let _ = before;
    }

    /// `Err(Cancelled)` once cancelled.
    pub(crate) fn check(&self) -> crate::Result<()> {
        if self.is_cancelled() {
            Err(crate::Error::Cancelled)
        } else {
            Ok(())
        }
    }
}
