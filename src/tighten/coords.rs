//! Classes in coordinates adapted to the families: one change of basis of H1(M) so that
//! "is this loop a handle, a tunnel, or neither" is a look at which block of its
//! coordinates is non-zero.
//!
//! Handles span a subspace H of H1(M) and tunnels a subspace T, each of dimension g, and
//! H1(M) = H + T (Theorem 2.1 of the paper). In the basis made of the current handles
//! followed by the current tunnels, a class `x` has a handle block and a tunnel block:
//! `x` is in H iff its tunnel block is zero, in T iff its handle block is zero. So one
//! shortest-path tree tests each of its canonical loops against both families at once, with
//! one vector per tree path instead of one projection per family. A single family (a
//! subspace S of dimension below 2g) is completed by unit vectors that are not in S; that
//! block belongs to no family.

use crate::linking::z2;
use crate::storage::Array;
use crate::tighten::Classes;

/// XORs `x` into `acc`.
#[inline]
pub(super) fn xor(acc: &mut [u64], x: &[u64]) {
    for (a, b) in acc.iter_mut().zip(x) {
        *a ^= *b;
    }
}

/// A subspace of Z2^n in echelon form: membership and independence tests.
#[derive(Debug, Clone, Default)]
pub(super) struct Echelon {
    rows: Vec<(usize, Vec<u64>)>, // (pivot bit, row)
}

impl Echelon {
    fn reduce(&self, x: &mut [u64]) {
        for (p, r) in &self.rows {
            if x[p / 64] >> (p % 64) & 1 == 1 {
                xor(x, r);
            }
        }
    }

    /// Adds `x` if independent; returns whether it was.
    pub(super) fn insert(&mut self, x: &[u64]) -> bool {
        let mut y = x.to_vec();
        self.reduce(&mut y);
        let Some(p) = (0..y.len() * 64).find(|&b| y[b / 64] >> (b % 64) & 1 == 1) else {
            return false;
        };
        // Rows stay reduced on every pivot, so that `reduce` is one pass.
        for (_, r) in &mut self.rows {
            if r[p / 64] >> (p % 64) & 1 == 1 {
                xor(r, &y);
            }
        }
        self.rows.push((p, y));
        true
    }

    /// Whether `x` lies in the subspace.
    pub(super) fn contains(&self, x: &[u64]) -> bool {
        let mut y = x.to_vec();
        self.reduce(&mut y);
        y.iter().all(|&w| w == 0)
    }

    /// The dimension.
    pub(super) fn rank(&self) -> usize {
        self.rows.len()
    }
}

/// The adapted coordinates of every edge class of a [`Classes`] table.
pub(super) struct Coords {
    /// Words per class (as in [`Classes::words`]).
    pub words: usize,
    /// Per non-zero class row of [`Classes`]: its adapted coordinates.
    pub rows: Array<u64>,
    /// The coordinate range of each family.
    pub blocks: Vec<std::ops::Range<usize>>,
    /// Inverse of the basis matrix: row `j` is the adapted coordinates of unit class `e_j`.
    inverse: Vec<Vec<u64>>,
}

/// Which family, if any, a class in adapted coordinates belongs to: the one block that is
/// non-zero, when every other coordinate is zero.
#[inline]
pub(super) fn family_of(blocks: &[std::ops::Range<usize>], x: &[u64]) -> Option<usize> {
    let mut found = None;
    let mut covered = 0usize;
    for (f, b) in blocks.iter().enumerate() {
        if any_in(x, b.clone()) {
            if found.is_some() {
                return None;
            }
            found = Some(f);
        }
        covered += b.len();
    }
    let f = found?;
    // The complement block (a single family's completion) must be zero too.
    let total = x.len() * 64;
    if covered < total && any_in(x, covered..total) {
        return None;
    }
    Some(f)
}

/// Whether any bit in `range` of `x` is set.
#[inline]
fn any_in(x: &[u64], range: std::ops::Range<usize>) -> bool {
    if range.is_empty() {
        return false;
    }
    let (a, b) = (range.start, range.end);
    let (wa, wb) = (a / 64, (b - 1) / 64);
    x[wa..=wb].iter().enumerate().any(|(i, &word)| {
        let w = wa + i;
        let mut m = u64::MAX;
        if w == wa {
            m &= u64::MAX << (a % 64);
        }
        if w == wb && b % 64 != 0 {
            m &= u64::MAX >> (64 - b % 64);
        }
        word & m != 0
    })
}

impl Coords {
    /// Coordinates adapted to `families` (each a list of classes in the coordinates of
    /// `ann`); `None` when their spans are not independent (then each family needs its own).
    pub(super) fn new(
        ann: &Classes,
        families: &[Vec<Vec<u64>>],
        store: &crate::storage::Store,
    ) -> Option<Coords> {
        let n = 2 * ann.genus();
        let words = ann.words();
        let to_bits = |c: &[u64]| {
            z2::BitVec::from_ones(n, (0..n).filter(|&b| c[b / 64] >> (b % 64) & 1 == 1))
        };
        let mut basis: Vec<z2::BitVec> = Vec::with_capacity(n);
        let mut blocks = Vec::new();
        let mut span = Echelon::default();
        for f in families {
            let start = basis.len();
            for c in f {
                if !span.insert(c) {
                    return None;
                }
                basis.push(to_bits(c));
            }
            blocks.push(start..basis.len());
        }
        for b in 0..n {
            let mut e = vec![0u64; words];
            e[b / 64] |= 1 << (b % 64);
            if span.insert(&e) {
                basis.push(to_bits(&e));
            }
        }
        debug_assert_eq!(basis.len(), n);
        let m = z2::BitMatrix::from_rows(n, basis);
        let inv = z2::inverse(&m).expect("a basis is invertible");
        let inverse: Vec<Vec<u64>> = (0..n)
            .map(|j| {
                let mut w = inv.row(j).words().to_vec();
                w.resize(words, 0);
                w
            })
            .collect();
        let mut rows: Array<u64> = store.zeroed(ann.nonzero_rows() * words);
        for r in 0..ann.nonzero_rows() {
            let x = convert(&inverse, words, ann.row_class(r));
            rows[r * words..(r + 1) * words].copy_from_slice(&x);
        }
        Some(Coords {
            words,
            rows,
            blocks,
            inverse,
        })
    }

    /// The adapted coordinates of a class given in the coordinates of [`Classes`].
    pub(super) fn of(&self, class: &[u64]) -> Vec<u64> {
        convert(&self.inverse, self.words, class)
    }

    /// The adapted coordinates of non-zero class row `r`.
    #[inline]
    pub(super) fn row(&self, r: usize) -> &[u64] {
        &self.rows[r * self.words..(r + 1) * self.words]
    }
}

/// `x = c B^-1`: the sum of the inverse's rows at the ones of `c`.
fn convert(inverse: &[Vec<u64>], words: usize, c: &[u64]) -> Vec<u64> {
    let mut x = vec![0u64; words];
    for (j, row) in inverse.iter().enumerate() {
        if c[j / 64] >> (j % 64) & 1 == 1 {
            xor(&mut x, row);
        }
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn family_of_reads_the_one_non_zero_block() {
        let blocks = vec![0..3, 3..70];
        assert_eq!(family_of(&blocks, &[0b101, 0]), Some(0));
        assert_eq!(family_of(&blocks, &[0b1000, 0]), Some(1));
        assert_eq!(family_of(&blocks, &[0, 1 << 5]), Some(1));
        assert_eq!(family_of(&blocks, &[0b1001, 0]), None);
        assert_eq!(family_of(&blocks, &[0, 0]), None);
        // Bits past both blocks: the complement of a single family.
        assert_eq!(family_of(&blocks, &[0b1, 1 << 7]), None);
        let single = vec![std::ops::Range { start: 0, end: 3 }];
        assert_eq!(family_of(&single, &[0b10]), Some(0));
        assert_eq!(family_of(&single, &[0b1010]), None);
    }

    #[test]
    fn echelon_counts_independent_vectors() {
        let mut e = Echelon::default();
        assert!(e.insert(&[0b011]));
        assert!(e.insert(&[0b110]));
        assert!(!e.insert(&[0b101]));
        assert!(!e.insert(&[0]));
        assert!(e.insert(&[0b100]));
        assert_eq!(e.rank(), 3);
    }
}
