//! Growing a large buffer without doubling it.

/// The least step a buffer grows by, 4 MiB: a small buffer is not copied over and over, and
/// little is reserved past what is written (a large one grows by remapping its pages, not
/// copying them, in the allocators of the usual platforms).
const MIN_STEP_BYTES: usize = 4 << 20;

/// Makes room in `v` for `more` items, of at most `bound` in the end: when it is full, it grows
/// by a sixteenth of its length (not doubling: little is reserved past what is written), by at
/// least `more` items and [`MIN_STEP_BYTES`] (so that a growing buffer is never copied over and
/// over while small), and never past `bound` items.
pub(crate) fn reserve_in_steps<T>(v: &mut Vec<T>, more: usize, bound: usize) {
    if v.capacity() - v.len() >= more {
        return;
    }
    let least = MIN_STEP_BYTES / std::mem::size_of::<T>().max(1);
    let step = (v.len() / 16).max(least).max(more);
    let step = step.min(bound.saturating_sub(v.len())).max(more);
    v.reserve_exact(step);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grows_in_steps_up_to_the_bound() {
        let mut v: Vec<u64> = Vec::new();
        reserve_in_steps(&mut v, 10, 100);
        assert_eq!(v.capacity(), 100);
        let mut v: Vec<u64> = Vec::new();
        let bound = 12 << 20;
        while v.len() < bound {
            let more = 1000.min(bound - v.len());
            reserve_in_steps(&mut v, more, bound);
            assert!(v.capacity() <= bound);
            assert!(v.capacity() - v.len() >= more);
            v.extend(std::iter::repeat_n(0, more));
            // Past the least step, never more than a sixteenth is reserved beyond the length.
            assert!(v.capacity() - v.len() <= (v.len() / 16).max(MIN_STEP_BYTES / 8));
        }
        assert_eq!(v.capacity(), bound);
    }
}
