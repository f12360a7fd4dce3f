//! Sorting arrays larger than the memory budget: sorted runs, then a k-way merge; and a
//! radix sort of keyed records for when they fit.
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

/// Sorts `records` by their first word, stably: records with equal first words keep their
/// order, so records made in increasing second word come out in lexicographic order.
///
/// A least-significant-digit radix sort in 11-bit digits; a digit that is the same in every
/// record is skipped. On the 10.9M height keys of a 20M-triangle mesh it takes a third of the
/// time of a comparison sort: each pass streams the records once, where a comparison sort
/// branches unpredictably on every comparison.
///
/// # Complexity
/// O(n) time; a second array of `records`' size, from the same store.
pub fn radix_sort_by_first(records: Array<[u64; 2]>) -> Array<[u64; 2]> {
    const BITS: u32 = 11;
    const DIGITS: u32 = 64_u32.div_ceil(BITS);
    const BUCKETS: usize = 1 << BITS;
    let n = records.len();
    let digit = |r: &[u64; 2], d: u32| ((r[0] >> (d * BITS)) as usize) & (BUCKETS - 1);
    let mut counts = vec![[0usize; BUCKETS]; DIGITS as usize];
    for r in records.iter() {
        for d in 0..DIGITS {
            counts[d as usize][digit(r, d)] += 1;
        }
    }
    let mut src = records;
    let mut dst: Option<Array<[u64; 2]>> = None;
    for d in 0..DIGITS {
        let count = &counts[d as usize];
        if count.contains(&n) {
            continue;
        }
        let mut next = [0usize; BUCKETS];
        let mut sum = 0;
        for (b, &c) in count.iter().enumerate() {
            next[b] = sum;
            sum += c;
        }
        let mut out = dst.take().unwrap_or_else(|| src.store().zeroed(n));
        for r in src.iter() {
            let b = digit(r, d);
            out[next[b]] = *r;
            next[b] += 1;
        }
        dst = Some(std::mem::replace(&mut src, out));
    }
    src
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

    #[test]
    fn the_radix_sort_is_stable_and_orders_every_digit() {
        let store = Store::in_memory();
        // Keys that differ in every digit (the top one too), with many repeats, and a second
        // word that counts up: the result must be the lexicographic order.
        let n = 200_000u64;
        let a: Array<[u64; 2]> = store.from_fn(n as usize, |i| {
            let x = (i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) % 60_001;
            [
                x.wrapping_mul(0x0123_4567_89AB_CDEF) | (x & 1) << 63,
                i as u64,
            ]
        });
        let mut expect = a.to_vec();
        expect.sort_unstable();
        let sorted = radix_sort_by_first(a);
        assert_eq!(&sorted[..], &expect[..]);
        // A key that is the same everywhere skips every pass and keeps the order.
        let same = radix_sort_by_first(store.from_vec(vec![[7, 2], [7, 0], [7, 1]]));
        assert_eq!(&same[..], &[[7, 2], [7, 0], [7, 1]]);
        // Only low digits differ.
        let low = radix_sort_by_first(store.from_vec(vec![[5, 0], [3, 1], [5, 2], [4, 3]]));
        assert_eq!(&low[..], &[[3, 1], [4, 3], [5, 0], [5, 2]]);
    }
}
