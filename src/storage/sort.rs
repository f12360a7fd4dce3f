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
/// A most-significant-digit radix sort that adapts to the keys: each pass scatters a range of
/// records by the top bits of their first word's offset from the range's smallest first word,
/// into buckets of a few dozen records on average; a bucket that came out larger (the keys
/// are skewed there) gets a pass of its own over its narrower span, and small buckets are
/// sorted by comparisons. Only the first pass runs over the whole array; the later ones run
/// within one bucket, in cache. The heights of a mesh span a narrow range of float bits, so a
/// least-significant-digit radix sort needs five or six passes over the whole array (each a
/// read and a scattered write of all of it) where this needs one. The float bits are not
/// spread evenly (heights near zero take up most of the key space), which is why the passes
/// adapt.
///
/// # Complexity
/// O(n) time for spread-out keys, at worst O(n log n) plus a pass per bit of key; a second
/// array of `records`' size, from the same store.
pub fn sort_pairs(mut records: Array<[u64; 2]>) -> Array<[u64; 2]> {
    let n = records.len();
    // The bucket heads are 32-bit, to keep them in cache.
    if n <= SMALL || n >= u32::MAX as usize {
        records.sort_unstable_by_key(wide);
        return records;
    }
    let Some(pass) = Pass::plan(&records, TOP_BITS) else {
        records.sort_unstable_by_key(|r| r[1]);
        return records;
    };
    let mut out: Array<[u64; 2]> = records.store().zeroed(n);
    let bounds = pass.scatter(&records, &mut out);
    // The input is now free: the later passes use it as their scratch space.
    for w in bounds.windows(2) {
        let range = w[0] as usize..w[1] as usize;
        sort_within(&mut out[range.clone()], &mut records[range]);
    }
    out
}

/// Below this many records a comparison sort is faster than a pass.
const SMALL: usize = 64;
/// The most bits of one pass: 2^16 buckets, whose write heads stay in cache.
const TOP_BITS: u32 = 16;

/// One pass of [`sort_pairs`]: which bits of the first word pick the bucket.
struct Pass {
    lo: u64,
    shift: u32,
    bits: u32,
}

impl Pass {
    /// The pass over `records`, in about `len / 32` buckets (at most `2^max_bits`); `None`
    /// when all first words are equal.
    fn plan(records: &[[u64; 2]], max_bits: u32) -> Option<Pass> {
        let (lo, hi) = records
            .iter()
            .fold((u64::MAX, 0), |(lo, hi), r| (lo.min(r[0]), hi.max(r[0])));
        let span = u64::BITS - (hi - lo).leading_zeros();
        if span == 0 {
            return None;
        }
        let bits = (usize::BITS - records.len().leading_zeros())
            .saturating_sub(5)
            .clamp(1, max_bits)
            .min(span);
        Some(Pass {
            lo,
            shift: span - bits,
            bits,
        })
    }

    /// Scatters `from` into `to` by bucket, keeping the order within each; returns the
    /// buckets' bounds.
    fn scatter(&self, from: &[[u64; 2]], to: &mut [[u64; 2]]) -> Vec<u32> {
        let bucket = |r: &[u64; 2]| ((r[0] - self.lo) >> self.shift) as usize;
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

/// Sorts `data` (one bucket) with `scratch`, of the same length, as room for a pass.
fn sort_within(data: &mut [[u64; 2]], scratch: &mut [[u64; 2]]) {
    if data.len() <= SMALL {
        if data.len() > 1 {
            data.sort_unstable_by_key(wide);
        }
        return;
    }
    let Some(pass) = Pass::plan(data, TOP_BITS) else {
        data.sort_unstable_by_key(|r| r[1]);
        return;
    };
    let bounds = pass.scatter(data, scratch);
    data.copy_from_slice(scratch);
    for w in bounds.windows(2) {
        let range = w[0] as usize..w[1] as usize;
        sort_within(&mut data[range.clone()], &mut scratch[range]);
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
        let low = sort_pairs(store.from_vec(vec![[5, 0], [3, 1], [5, 2], [4, 3]]));
        assert_eq!(&low[..], &[[3, 1], [4, 3], [5, 0], [5, 2]]);
    }
}
