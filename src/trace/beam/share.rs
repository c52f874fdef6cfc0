//! The progress of a beam trace, reported as the work is done.
//!
//! The job is each grid's cells ([`EmissionGrid::len`]), counted once for its pass of the
//! transmitted light (code 0) and, where Fresnel reflections are followed, once more for its
//! passes of the reflections, shared between them: how many there are is known only once the
//! pass of code 0 is done, so their share is reserved up front and split between them then (or
//! reported at once where no ray met a partial reflection). Each pass reports its share item by
//! item (a cell, a piece of an element) as each is done, an item's units being the difference of
//! the share's running floor at its ends: the items of a pass add up to its share exactly,
//! whatever the order in which threads finish them, so the progress reaches its total exactly
//! when the trace is done, never passes it, and never goes back.

use std::ops::Range;

use crate::error::Result;
use crate::progress::Progress;
use crate::trace::TraceOptions;
use crate::trace::emission::EmissionGrid;

/// The units the whole beam trace of `grids` is worth: each grid's cells, twice where
/// `options` follow Fresnel reflections.
pub(super) fn job<'g>(
    options: &TraceOptions,
    grids: impl Iterator<Item = &'g EmissionGrid>,
) -> u64 {
    let cells: u64 = grids.map(|g| g.len() as u64).sum();
    if reflected(options) { 2 * cells } else { cells }
}

/// `true` where the trace has passes of the Fresnel reflections, whose share of the job is
/// reserved up front.
fn reflected(options: &TraceOptions) -> bool {
    options.reflections > 0 && options.fresnel
}

/// Pass `m`'s share of the `reserved` units set aside for a grid's reflections
/// ([`reflection_reserve`]), where `passes` of them run: the passes' shares add up to it.
pub(super) fn reflection_share(reserved: u64, m: u32, passes: u32) -> u64 {
    let (m, passes, reserved) = (u128::from(m), u128::from(passes), u128::from(reserved));
    ((reserved * (m + 1) / passes) - (reserved * m / passes)) as u64
}

/// The units set aside for the passes of `grid`'s reflections under `options` (0 where they
/// are not followed).
pub(super) fn reflection_reserve(options: &TraceOptions, grid: &EmissionGrid) -> u64 {
    if reflected(options) {
        grid.len() as u64
    } else {
        0
    }
}

/// What one pass of a grid is worth to the progress, over the items (cells, or pieces of
/// elements) it is done in.
#[derive(Clone, Copy)]
pub(super) struct Share<'a> {
    progress: Option<&'a Progress>,
    /// The units the pass is worth.
    worth: u64,
    /// The items it is done in.
    items: u64,
}

impl<'a> Share<'a> {
    /// A pass worth `worth` units of `progress`, done in `items` items (reported at once where
    /// there are none).
    pub(super) fn new(progress: Option<&'a Progress>, worth: u64, items: u64) -> Self {
        // A pass of no items is done at once.
        if items == 0
            && let Some(p) = progress
        {
            p.advance(worth);
        }
        Self {
            progress,
            worth,
            items,
        }
    }

    /// The same pass done in `items` items instead (known once the work is cut).
    pub(super) fn over(self, items: usize) -> Self {
        Self::new(self.progress, self.worth, items as u64)
    }

    /// The units of items `done`: the difference of the share's running floor at its ends.
    pub(super) fn units(&self, done: Range<u64>) -> u64 {
        if self.items == 0 {
            return 0;
        }
        let at = |k: u64| {
            u128::from(self.worth) * u128::from(k.min(self.items)) / u128::from(self.items)
        };
        (at(done.end) - at(done.start.min(done.end))) as u64
    }

    /// Item `item` is done: its units reported, then `Err(Cancelled)` once the progress is
    /// cancelled, so a long block stops soon after.
    pub(super) fn done(&self, item: usize) -> Result<()> {
        let Some(p) = self.progress else {
            return Ok(());
        };
        let item = item as u64;
        let n = self.units(item..item + 1);
        if n > 0 {
            p.advance(n);
        }
        p.check()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The items of a share add up to it exactly, in any order, and each is at most the share's
    /// ceiling per item; the reflections' shares add up to what was reserved.
    #[test]
    fn shares_add_up_exactly() {
        for (worth, items) in [
            (0, 5),
            (7, 3),
            (3, 7),
            (1000, 1000),
            (1, 64),
            (u64::MAX / 3, 17),
        ] {
            let share = Share::new(None, worth, items);
            let each: Vec<u64> = (0..items).map(|k| share.units(k..k + 1)).collect();
            assert_eq!(each.iter().sum::<u64>(), worth, "{worth} over {items}");
            let most = worth.div_ceil(items);
            assert!(
                each.iter().all(|&n| n <= most),
                "{worth} over {items}: {each:?}"
            );
            assert_eq!(share.units(0..items), worth);
        }
        for (reserved, passes) in [(0, 1), (10, 3), (3, 10), (1 << 40, 32)] {
            let sum: u64 = (0..passes)
                .map(|m| reflection_share(reserved, m, passes))
                .sum();
            assert_eq!(sum, reserved, "{reserved} over {passes} passes");
        }
    }

    /// A share reports to its progress item by item, then checks for cancellation; one of no
    /// items reports itself whole at once.
    #[test]
    fn a_share_reports_item_by_item() {
        let progress = Progress::new();
        progress.start(10);
        let share = Share::new(Some(&progress), 6, 4);
        let mut seen = Vec::new();
        for k in [2, 0, 3, 1] {
            share.done(k).unwrap();
            seen.push(progress.done());
        }
        assert_eq!(seen, [1, 2, 4, 6]);
        Share::new(Some(&progress), 4, 0);
        assert_eq!(progress.done(), progress.total());
        progress.cancel();
        assert!(matches!(share.done(0), Err(crate::Error::Cancelled)));
    }
}
