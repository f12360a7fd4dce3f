//! Sorting arrays larger than the memory budget: sorted runs, then a k-way merge.
//!
//! A run is a slice of the array small enough to sort within the budget; it is sorted in
//! place (in the spill file's pages when the array is spilled, touching only that run's
//! pages at a time). The runs are then merged through a heap of their heads into a new array
//! of the same store, reading each run front to back, so that the kernel streams both files.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use bytemuck::Pod;

use super::Array;

/// Sorts `records` (unstably; equal records are indistinguishable for the keys used here),
/// with runs of at most `run_bytes` bytes. Returns the sorted array: `records` itself when it
/// fits one run, a merged copy from the same store otherwise.
pub fn sort_records<T: Pod + Ord + Send>(mut records: Array<T>, run_bytes: u64) -> Array<T> {
    let size = std::mem::size_of::<T>().max(1) as u64;
    let run = ((run_bytes / size) as usize).max(1 << 12);
    if records.len() <= run {
        records.sort_unstable();
        return records;
    }
    for chunk in records.chunks_mut(run) {
        chunk.sort_unstable();
    }
    let runs: Vec<&[T]> = records.chunks(run).collect();
    let mut out: Array<T> = records.store().with_capacity(records.len());
    let mut next: Vec<usize> = vec![1; runs.len()];
    let mut heads: BinaryHeap<Reverse<(T, usize)>> = runs
        .iter()
        .enumerate()
        .map(|(i, r)| Reverse((r[0], i)))
        .collect();
    while let Some(Reverse((x, i))) = heads.pop() {
        out.push(x);
        if let Some(&y) = runs[i].get(next[i]) {
            next[i] += 1;
            heads.push(Reverse((y, i)));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::storage::Store;

    #[test]
    fn runs_and_merge_give_the_sorted_sequence() {
        let store = Store::bounded(1 << 12, None).unwrap();
        let n = 100_003u64;
        // A scrambled permutation with repeats.
        let a: Array<[u64; 2]> = store.from_fn(n as usize, |i| {
            let x = (i as u64).wrapping_mul(2_654_435_761) % 50_000;
            [x, i as u64 % 7]
        });
        let mut expect = a.to_vec();
        expect.sort_unstable();
        let sorted = sort_records(a, 64 << 10);
        assert!(sorted.is_spilled());
        assert_eq!(&sorted[..], &expect[..]);
        let small = sort_records(store.from_vec(vec![3u32, 1, 2]), 1 << 20);
        assert_eq!(&small[..], &[1, 2, 3]);
    }
}
