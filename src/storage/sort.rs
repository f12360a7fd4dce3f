//! Sorting arrays larger than the memory budget: sorted runs, then a k-way merge; and a
//! bucket sort of key pairs for when they fit.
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

/// Sorts `records` in lexicographic order.
///
/// A most-significant-digit radix sort that adapts to the keys: a pass scatters a range of
/// records by the top bits of their first word's offset from the range's smallest first word.
/// The first pass, over the whole array, makes buckets of a few dozen records on average; each
/// bucket of more than a few records then gets a pass of its own over its narrower span, in
/// cache, into twice as many buckets as it has records (which also copes with keys that are
/// skewed there); the last few records of a bucket are sorted by insertion. The heights of a
/// mesh span a narrow range of float bits, so a least-significant-digit radix sort needs five
/// or six passes over the whole array (each a read and a scattered write of all of it) where
/// this needs one. The float bits are not spread evenly (heights near zero take up most of the
/// key space), which is why the passes adapt and why [`sort_pairs_spread`] exists.
///
/// # Complexity
/// O(n) time for spread-out keys, at worst O(n log n) plus a pass per bit of key; a second
/// array of `records`' size, from the same store.
pub fn sort_pairs(records: Array<[u64; 2]>) -> Array<[u64; 2]> {
    sort_pairs_spread(records, |x| x)
}

/// [`sort_pairs`] with the first pass by `spread` of the first words, which must not decrease
/// as they increase: a map that spreads the caller's keys more evenly than their bits do
/// (heights, linearly in their value), so that the first pass alone leaves buckets small
/// enough to finish within a few kilobytes each.
pub fn sort_pairs_spread(
    mut records: Array<[u64; 2]>,
    spread: impl Fn(u64) -> u64,
) -> Array<[u64; 2]> {
    let n = records.len();
    // The bucket heads are 32-bit, to keep them in cache.
    if n <= SMALL || n >= u32::MAX as usize {
        records.sort_unstable_by_key(wide);
        return records;
    }
    let key = |r: &[u64; 2]| spread(r[0]);
    // About 32 records per bucket, at most 2^TOP_BITS buckets: their write heads stay in
    // cache while the records stream from and to memory.
    let bits = log2(n).saturating_sub(5).min(TOP_BITS);
    let Some(pass) = Pass::plan(&records, bits, key) else {
        // One bucket: the later passes find the spread of the keys themselves.
        let mut scratch: Array<[u64; 2]> = records.store().zeroed(n);
        sort_within(&mut records, &mut scratch);
        return records;
    };
    let mut out: Array<[u64; 2]> = records.store().zeroed(n);
    let bounds = pass.scatter(&records, &mut out, key);
    let largest = bounds.windows(2).map(|w| w[1] - w[0]).max().unwrap_or(0) as usize;
    if largest <= 1 << 16 {
        // Scratch space that stays in cache; the input's pages would each be a miss.
        drop(records);
        let mut scratch = vec![[0u64; 2]; largest];
        for w in bounds.windows(2) {
            let range = w[0] as usize..w[1] as usize;
            let len = range.len();
            sort_within(&mut out[range], &mut scratch[..len]);
        }
    } else {
        // Skewed keys: the input is free, and the later passes use it as their scratch.
        for w in bounds.windows(2) {
            let range = w[0] as usize..w[1] as usize;
            sort_within(&mut out[range.clone()], &mut records[range]);
        }
    }
    out
}

/// Up to this many records an insertion sort is faster than a pass.
const SMALL: usize = 8;
/// The most bits of one pass: 2^16 buckets, whose write heads stay in cache.
const TOP_BITS: u32 = 16;

/// One pass of [`sort_pairs`]: which bits of the first word pick the bucket.
struct Pass {
    lo: u64,
    shift: u32,
    bits: u32,
}

impl Pass {
    /// The pass over `records` by `key` into `2^bits` buckets (fewer where the keys span
    /// fewer bits); `None` when all keys are equal.
    fn plan(records: &[[u64; 2]], bits: u32, key: impl Fn(&[u64; 2]) -> u64) -> Option<Pass> {
        let (lo, hi) = records.iter().fold((u64::MAX, 0), |(lo, hi), r| {
            let k = key(r);
            (lo.min(k), hi.max(k))
        });
        let span = u64::BITS - (hi - lo).leading_zeros();
        if span == 0 {
            return None;
        }
        let bits = bits.clamp(1, span);
        Some(Pass {
            lo,
            shift: span - bits,
            bits,
        })
    }

    /// Scatters `from` into `to` by bucket, keeping the order within each; returns the
    /// buckets' bounds.
    fn scatter(
        &self,
        from: &[[u64; 2]],
        to: &mut [[u64; 2]],
        key: impl Fn(&[u64; 2]) -> u64,
    ) -> Vec<u32> {
        let bucket = |r: &[u64; 2]| ((key(r) - self.lo) >> self.shift) as usize;
        let mut next = vec![0u32; (1 << self.bits) + 1];
        for r in from {
            next[bucket(r) + 1] += 1;
        }
        for b in 0..1 << self.bits {
            next[b + 1] += next[b];
        }
        let bounds = next.clone();
        for r in from {
            let at = &mut next[bucket(r)];
            to[*at as usize] = *r;
            *at += 1;
        }
        bounds
    }
}

/// Sorts `data` in lexicographic order with `scratch`, of the same length, as room for a
/// pass: for runs that fit in cache (the buckets of a first pass over a larger array).
///
/// # Complexity
/// O(n) time for keys spread out over their range, O(n log n) at worst; no memory besides
/// `scratch` and the pass's bucket heads.
pub fn sort_pairs_in(data: &mut [[u64; 2]], scratch: &mut [[u64; 2]]) {
    sort_within(data, scratch);
}

/// Sorts `data` (one bucket) with `scratch`, of the same length, as room for a pass.
///
/// The bucket is in cache, so a pass into about as many buckets as records is cheap, and it
/// leaves records out of order only within the small buckets: one insertion sort over the
/// whole run then finishes them with few moves. Buckets too large for that (skewed keys) get a
/// pass of their own first.
fn sort_within(data: &mut [[u64; 2]], scratch: &mut [[u64; 2]]) {
    if data.len() <= SMALL {
        insertion_sort(data);
        return;
    }
    let first = |r: &[u64; 2]| r[0];
    let bits = (log2(data.len()) - 1).min(TOP_BITS);
    let Some(pass) = Pass::plan(data, bits, first) else {
        data.sort_unstable_by_key(|r| r[1]);
        return;
    };
    let bounds = pass.scatter(data, scratch, first);
    for w in bounds.windows(2) {
        if w[1] - w[0] > SMALL as u32 {
            let range = w[0] as usize..w[1] as usize;
            sort_within(&mut scratch[range.clone()], &mut data[range]);
        }
    }
    insertion_sort(scratch);
    data.copy_from_slice(scratch);
}

/// The number of bits of `n`: floor(log2(n)) + 1 for n > 0.
fn log2(n: usize) -> u32 {
    usize::BITS - n.leading_zeros()
}

fn insertion_sort(data: &mut [[u64; 2]]) {
    for i in 1..data.len() {
        let x = data[i];
        let mut j = i;
        while j > 0 && wide(&data[j - 1]) > wide(&x) {
            data[j] = data[j - 1];
            j -= 1;
        }
        data[j] = x;
    }
}

/// A record as one integer, so that comparisons do not branch on the first word.
#[inline]
fn wide(r: &[u64; 2]) -> u128 {
    (r[0] as u128) << 64 | r[1] as u128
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
    fn the_bucket_sort_orders_every_digit() {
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
        let a_copy = a.to_vec();
        let mut expect = a.to_vec();
        expect.sort_unstable();
        let sorted = sort_pairs(a);
        assert_eq!(&sorted[..], &expect[..]);
        // A first word that is the same everywhere: one bucket, ordered by the second.
        let same: Array<[u64; 2]> = store.from_fn(5000, |i| [7, (i as u64 * 7919) % 5000]);
        let same = sort_pairs(same);
        assert!(same.iter().enumerate().all(|(i, r)| *r == [7, i as u64]));
        // Small and skewed: a few outliers far from a dense cluster.
        let mut skew: Vec<[u64; 2]> = (0..3000u64)
            .map(|i| [(1 << 40) | ((i * 31) % 97), i])
            .collect();
        skew.extend([[u64::MAX, 0], [0, 1], [5, 2]]);
        let mut expect = skew.clone();
        expect.sort_unstable();
        assert_eq!(&sort_pairs(store.from_vec(skew))[..], &expect[..]);
        // A spread that is coarse (many keys to one value) or constant still sorts.
        let mut expect = a_copy.clone();
        expect.sort_unstable();
        let coarse = sort_pairs_spread(store.from_vec(a_copy.clone()), |x| x >> 60);
        assert_eq!(&coarse[..], &expect[..]);
        let flat = sort_pairs_spread(store.from_vec(a_copy), |_| 1);
        assert_eq!(&flat[..], &expect[..]);
        let low = sort_pairs(store.from_vec(vec![[5, 0], [3, 1], [5, 2], [4, 3]]));
        assert_eq!(&low[..], &[[3, 1], [4, 3], [5, 0], [5, 2]]);
    }
}
