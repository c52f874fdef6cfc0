//! A counting sort of items into buckets.

/// Items `0..items` sorted into `buckets` buckets by counting: `each(item)` lists the buckets the
/// item goes in (it is called twice per item: to count, then to fill). Returns `(starts, list)`:
/// bucket `b` holds `list[starts[b]..starts[b + 1]]`, its items in increasing order.
pub(crate) fn counting_sort<I: IntoIterator<Item = usize>>(
    buckets: usize,
    items: usize,
    each: impl Fn(usize) -> I,
) -> (Vec<usize>, Vec<u32>) {
    let mut starts = vec![0usize; buckets + 1];
    for item in 0..items {
        for b in each(item) {
            starts[b + 1] += 1;
        }
    }
    for b in 0..buckets {
        starts[b + 1] += starts[b];
    }
    let mut fill = starts.clone();
    let mut list = vec![0u32; starts[buckets]];
    for item in 0..items {
        for b in each(item) {
            list[fill[b]] = item as u32;
            fill[b] += 1;
        }
    }
    (starts, list)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn an_empty_sort() {
        assert_eq!(counting_sort(3, 0, |_| [0]), (vec![0; 4], Vec::new()));
        assert_eq!(counting_sort(0, 5, |_| []), (vec![0], Vec::new()));
    }

    proptest! {
        /// Each bucket lists, in order, the items that name it: the oracle filters every item
        /// for every bucket.
        #[test]
        fn buckets_hold_their_items_in_order(
            lists in proptest::collection::vec(proptest::collection::vec(0usize..12, 0..5), 0..40),
        ) {
            let (starts, list) = counting_sort(12, lists.len(), |i| lists[i].clone());
            prop_assert_eq!(starts.len(), 13);
            for b in 0..12 {
                let expected: Vec<u32> = (0..lists.len())
                    .flat_map(|i| lists[i].iter().filter(|&&c| c == b).map(move |_| i as u32))
                    .collect();
                prop_assert_eq!(&list[starts[b]..starts[b + 1]], &expected[..]);
            }
        }
    }
}
