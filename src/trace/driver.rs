//! The one driver of every trace: photons and beams alike are cut into blocks (of photons, of
//! rows of cells, of pieces of elements), traced in parallel by a pool of workers that take the
//! blocks in index order, and joined in that order, so the result is the same bits at any
//! thread count. The driver checks for cancellation before each block, reports each block's
//! work to the progress, and stops at the first error a block returns (a beam budget passed).
//!
//! Each block is joined as soon as those before it are: a block finished out of order waits
//! beside the output until then, so the output is written once and only those few wait.

use std::collections::BTreeMap;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering::Relaxed};

use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::progress::Progress;

/// The work of one trace: how many blocks, and what each is worth to the progress.
pub(crate) struct Blocks<'p, W> {
    /// The number of blocks.
    pub(crate) count: usize,
    /// The progress the blocks report to, if any.
    pub(crate) progress: Option<&'p Progress>,
    /// The work units (photons, cells) block `b` advances the progress by.
    pub(crate) units: W,
}

/// Traces block `0..blocks.count` with `trace`, in parallel, and hands each result to `join` in
/// block order. Cancellation is checked before each block is taken; the first error (a
/// cancellation, or a block's own) stops the workers, and the error of the lowest block that
/// failed is returned.
pub(crate) fn drive<T, W, F, J>(blocks: Blocks<'_, W>, trace: F, join: J) -> Result<()>
where
    T: Send,
    W: Fn(usize) -> u64 + Sync,
    F: Fn(usize) -> Result<T> + Sync,
    J: FnMut(T) + Send,
{
    let Blocks {
        count,
        progress,
        units,
    } = blocks;
    let joined = Mutex::new(Joined {
        join,
        next: 0,
        waiting: BTreeMap::new(),
        error: None,
    });
    let handed = AtomicUsize::new(0);
    let stop = AtomicBool::new(false);
    let workers = rayon::current_num_threads().min(count);
    (0..workers).into_par_iter().for_each(|_| {
        loop {
            let b = handed.fetch_add(1, Relaxed);
            if b >= count || stop.load(Relaxed) {
                return;
            }
            let traced = progress
                .map_or(Ok(()), Progress::check)
                .and_then(|()| trace(b));
            if traced.is_ok()
                && let Some(p) = progress
            {
                p.advance(units(b));
            }
            let mut guard = joined
                .lock()
                .expect("no tracing thread panics holding the lock");
            match traced {
                Ok(out) => guard.offer(b, out),
                Err(e) => {
                    stop.store(true, Relaxed);
                    guard.fail(b, e);
                }
            }
        }
    });
    let j = joined
        .into_inner()
        .expect("no tracing thread panics holding the lock");
    match j.error {
        Some((_, e)) => Err(e),
        None => {
            debug_assert!(j.next == count && j.waiting.is_empty());
            Ok(())
        }
    }
}

/// The blocks traced so far, joined in block order.
struct Joined<T, J> {
    join: J,
    /// The block to join next.
    next: usize,
    /// Blocks finished before `next`, by index.
    waiting: BTreeMap<usize, T>,
    /// The lowest block that failed, and its error.
    error: Option<(usize, Error)>,
}

impl<T, J: FnMut(T)> Joined<T, J> {
    /// Block `b`'s result: joined now if it is the next, with any waiting after it; kept until
    /// then otherwise.
    fn offer(&mut self, b: usize, out: T) {
        if self.error.is_some() {
            return;
        }
        if b != self.next {
            self.waiting.insert(b, out);
            return;
        }
        (self.join)(out);
        self.next += 1;
        while let Some(out) = self.waiting.remove(&self.next) {
            (self.join)(out);
            self.next += 1;
        }
    }

    /// Block `b` failed with `e`: the lowest failure's error is kept, and nothing is joined
    /// any more.
    fn fail(&mut self, b: usize, e: Error) {
        if self.error.as_ref().is_none_or(|(first, _)| b < *first) {
            self.error = Some((b, e));
        }
        self.waiting.clear();
    }
}
