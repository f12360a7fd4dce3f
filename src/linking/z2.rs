//! Linear algebra over Z2: bit vectors, bit matrices, rank, kernels and inverses.
//!
//! The linking forms of [`super::linking_forms`] are matrices over Z2, and every later use of
//! them (which combinations of loops are handles, which are tunnels, the paper's `L^-1`) is
//! Gaussian elimination over Z2. Rows are packed into `u64` words, so a row operation on a
//! `2g x 2g` matrix of genus a few hundred is a handful of XORs.
//!
//! Elimination always takes the pivot of lowest row index that is still free, column by
//! column from the left, so every result is a function of the input matrix alone.

use std::fmt;

/// A vector over Z2 of fixed length, packed 64 bits to a word (bit `i` is bit `i % 64` of word
/// `i / 64`; the bits past `len` in the last word are always zero).
#[derive(Clone, PartialEq, Eq, Hash, Default)]
pub struct BitVec {
    len: usize,
    words: Vec<u64>,
}

impl BitVec {
    /// The zero vector of length `len`.
    pub fn new(len: usize) -> Self {
        BitVec {
            len,
            words: vec![0; len.div_ceil(64)],
        }
    }

    /// The vector of length `len` whose ones are at `ones`.
    ///
    /// # Panics
    /// If an index is not below `len`.
    pub fn from_ones(len: usize, ones: impl IntoIterator<Item = usize>) -> Self {
        let mut v = BitVec::new(len);
        for i in ones {
            v.set(i, true);
        }
        v
    }

    /// The length (number of coordinates).
    pub fn len(&self) -> usize {
        self.len
    }

    /// True for the vector of length zero.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Coordinate `i`.
    ///
    /// # Panics
    /// If `i >= len`.
    #[inline]
    pub fn get(&self, i: usize) -> bool {
        assert!(i < self.len, "bit {i} out of range {}", self.len);
        self.words[i / 64] >> (i % 64) & 1 == 1
    }

    /// Sets coordinate `i` to `value`.
    ///
    /// # Panics
    /// If `i >= len`.
    #[inline]
    pub fn set(&mut self, i: usize, value: bool) {
        assert!(i < self.len, "bit {i} out of range {}", self.len);
        let mask = 1u64 << (i % 64);
        if value {
            self.words[i / 64] |= mask;
        } else {
            self.words[i / 64] &= !mask;
        }
    }

    /// Flips coordinate `i`.
    ///
    /// # Panics
    /// If `i >= len`.
    #[inline]
    pub fn flip(&mut self, i: usize) {
        assert!(i < self.len, "bit {i} out of range {}", self.len);
        self.words[i / 64] ^= 1u64 << (i % 64);
    }

    /// Adds `other` to `self` (coordinate-wise XOR).
    ///
    /// # Panics
    /// If the lengths differ.
    pub fn xor(&mut self, other: &BitVec) {
        assert_eq!(
            self.len, other.len,
            "xor of bit vectors of different lengths"
        );
        for (a, b) in self.words.iter_mut().zip(&other.words) {
            *a ^= b;
        }
    }

    /// The number of ones.
    pub fn count_ones(&self) -> usize {
        self.words.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// True when every coordinate is zero.
    pub fn is_zero(&self) -> bool {
        self.words.iter().all(|&w| w == 0)
    }

    /// The dot product `sum_i self[i] * other[i]` over Z2.
    ///
    /// # Panics
    /// If the lengths differ.
    pub fn dot(&self, other: &BitVec) -> bool {
        assert_eq!(
            self.len, other.len,
            "dot of bit vectors of different lengths"
        );
        self.words
            .iter()
            .zip(&other.words)
            .fold(0u32, |acc, (a, b)| acc ^ (a & b).count_ones())
            & 1
            == 1
    }

    /// The indices of the ones, in increasing order.
    pub fn iter_ones(&self) -> impl Iterator<Item = usize> + '_ {
        self.words.iter().enumerate().flat_map(|(k, &w)| {
            let mut rest = w;
            std::iter::from_fn(move || {
                if rest == 0 {
                    return None;
                }
                let bit = rest.trailing_zeros() as usize;
                rest &= rest - 1;
                Some(k * 64 + bit)
            })
        })
    }

    /// The lowest index of a one, if any.
    pub fn first_one(&self) -> Option<usize> {
        self.iter_ones().next()
    }

    /// The packed words (bits past `len` are zero).
    pub fn words(&self) -> &[u64] {
        &self.words
    }
}

impl fmt::Debug for BitVec {
    /// `[0110...]`, coordinate 0 first.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("[")?;
        for i in 0..self.len {
            f.write_str(if self.get(i) { "1" } else { "0" })?;
        }
        f.write_str("]")
    }
}

/// A `rows x cols` matrix over Z2, stored as one [`BitVec`] per row.
#[derive(Clone, PartialEq, Eq, Hash, Default)]
pub struct BitMatrix {
    rows: usize,
    cols: usize,
    data: Vec<BitVec>,
}

impl BitMatrix {
    /// The zero matrix.
    pub fn new(rows: usize, cols: usize) -> Self {
        BitMatrix {
            rows,
            cols,
            data: vec![BitVec::new(cols); rows],
        }
    }

    /// The `n x n` identity.
    pub fn identity(n: usize) -> Self {
        let mut m = BitMatrix::new(n, n);
        for i in 0..n {
            m.set(i, i, true);
        }
        m
    }

    /// The matrix with entry `(i, j)` equal to `f(i, j)`.
    pub fn from_fn(rows: usize, cols: usize, mut f: impl FnMut(usize, usize) -> bool) -> Self {
        let mut m = BitMatrix::new(rows, cols);
        for i in 0..rows {
            for j in 0..cols {
                if f(i, j) {
                    m.set(i, j, true);
                }
            }
        }
        m
    }

    /// The matrix whose rows are `rows`, each of length `cols`.
    ///
    /// # Panics
    /// If a row's length is not `cols`.
    pub fn from_rows(cols: usize, rows: Vec<BitVec>) -> Self {
        for r in &rows {
            assert_eq!(
                r.len(),
                cols,
                "row of length {} in a matrix of {cols} columns",
                r.len()
            );
        }
        BitMatrix {
            rows: rows.len(),
            cols,
            data: rows,
        }
    }

    /// The number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The number of columns.
    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Entry `(i, j)`.
    ///
    /// # Panics
    /// If the entry is out of range.
    #[inline]
    pub fn get(&self, i: usize, j: usize) -> bool {
        self.data[i].get(j)
    }

    /// Sets entry `(i, j)`.
    ///
    /// # Panics
    /// If the entry is out of range.
    #[inline]
    pub fn set(&mut self, i: usize, j: usize, value: bool) {
        self.data[i].set(j, value)
    }

    /// Flips entry `(i, j)`.
    ///
    /// # Panics
    /// If the entry is out of range.
    #[inline]
    pub fn flip(&mut self, i: usize, j: usize) {
        self.data[i].flip(j)
    }

    /// Row `i`.
    pub fn row(&self, i: usize) -> &BitVec {
        &self.data[i]
    }

    /// Adds row `src` to row `dst` (`dst != src`).
    ///
    /// # Panics
    /// If `dst == src` or either is out of range.
    pub fn xor_row(&mut self, dst: usize, src: usize) {
        assert_ne!(
            dst, src,
            "a row added to itself is zero, not a row operation"
        );
        let (d, s) = if dst < src {
            let (lo, hi) = self.data.split_at_mut(src);
            (&mut lo[dst], &hi[0])
        } else {
            let (lo, hi) = self.data.split_at_mut(dst);
            (&mut hi[0], &lo[src])
        };
        d.xor(s);
    }

    /// The transpose.
    pub fn transpose(&self) -> BitMatrix {
        let mut t = BitMatrix::new(self.cols, self.rows);
        for (i, row) in self.data.iter().enumerate() {
            for j in row.iter_ones() {
                t.set(j, i, true);
            }
        }
        t
    }

    /// The product `self * other`.
    ///
    /// # Complexity
    /// O(rows x cols(self) x cols(other) / 64) word operations.
    ///
    /// # Panics
    /// If `self.cols() != other.rows()`.
    pub fn mul(&self, other: &BitMatrix) -> BitMatrix {
        assert_eq!(
            self.cols, other.rows,
            "product of a {}x{} and a {}x{} matrix",
            self.rows, self.cols, other.rows, other.cols
        );
        let data = self
            .data
            .iter()
            .map(|row| {
                let mut out = BitVec::new(other.cols);
                for k in row.iter_ones() {
                    out.xor(&other.data[k]);
                }
                out
            })
            .collect();
        BitMatrix {
            rows: self.rows,
            cols: other.cols,
            data,
        }
    }

    /// The sum `self + other` (entry-wise XOR).
    ///
    /// # Panics
    /// If the shapes differ.
    pub fn add(&self, other: &BitMatrix) -> BitMatrix {
        assert_eq!(
            (self.rows, self.cols),
            (other.rows, other.cols),
            "sum of matrices of different shapes"
        );
        let mut out = self.clone();
        for (a, b) in out.data.iter_mut().zip(&other.data) {
            a.xor(b);
        }
        out
    }

    /// True when every entry is zero.
    pub fn is_zero(&self) -> bool {
        self.data.iter().all(BitVec::is_zero)
    }

    /// The matrix of the rows `rows` and columns `cols` of `self`, in the given orders.
    ///
    /// # Panics
    /// If an index is out of range.
    pub fn submatrix(&self, rows: &[usize], cols: &[usize]) -> BitMatrix {
        BitMatrix::from_fn(rows.len(), cols.len(), |i, j| self.get(rows[i], cols[j]))
    }
}

impl fmt::Debug for BitMatrix {
    /// One line of `0`/`1` per row.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "BitMatrix {}x{}", self.rows, self.cols)?;
        for row in &self.data {
            writeln!(f, "  {row:?}")?;
        }
        Ok(())
    }
}

/// Row reduction of `rows` (each `cols` long), optionally recording in `track[r]` which
/// original rows were added into row `r`. Returns, for each pivot found, `(column, row)`;
/// rows that received no pivot are zero afterwards.
///
/// Column by column from the left, the pivot is the free row of lowest index with a one in
/// that column; it is then cleared from every other free row (`full == false`) or from every
/// other row (`full == true`, Gauss-Jordan).
fn eliminate(
    rows: &mut [BitVec],
    cols: usize,
    mut track: Option<&mut [BitVec]>,
    full: bool,
) -> Vec<(usize, usize)> {
    let n = rows.len();
    let mut used = vec![false; n];
    let mut pivots = Vec::new();
    for c in 0..cols {
        let Some(p) = (0..n).find(|&r| !used[r] && rows[r].get(c)) else {
            continue;
        };
        used[p] = true;
        pivots.push((c, p));
        let pivot_row = rows[p].clone();
        let pivot_track = track.as_ref().map(|t| t[p].clone());
        for r in 0..n {
            if r != p && (full || !used[r]) && rows[r].get(c) {
                rows[r].xor(&pivot_row);
                if let (Some(t), Some(pt)) = (track.as_deref_mut(), &pivot_track) {
                    t[r].xor(pt);
                }
            }
        }
    }
    pivots
}

/// The rank of `a` over Z2.
///
/// # Complexity
/// O(rows^2 x cols / 64) word operations.
pub fn rank(a: &BitMatrix) -> usize {
    let mut rows = a.data.clone();
    eliminate(&mut rows, a.cols, None, false).len()
}

/// A basis of the left kernel `{x : x^T a = 0}` (vectors of length `a.rows()`).
///
/// Each basis vector records a combination of rows of `a` that sums to zero: the rows that
/// received no pivot, with the pivot rows that were added to them. The basis has
/// `a.rows() - rank(a)` vectors, listed by the index of the row they came from, so the
/// result depends only on `a`.
///
/// # Complexity
/// O(rows^2 x (rows + cols) / 64) word operations.
pub fn left_kernel(a: &BitMatrix) -> Vec<BitVec> {
    let n = a.rows;
    let mut rows = a.data.clone();
    let mut track: Vec<BitVec> = (0..n).map(|i| BitVec::from_ones(n, [i])).collect();
    let pivots = eliminate(&mut rows, a.cols, Some(&mut track), false);
    let mut is_pivot = vec![false; n];
    for &(_, r) in &pivots {
        is_pivot[r] = true;
    }
    (0..n)
        .filter(|&r| !is_pivot[r])
        .map(|r| track[r].clone())
        .collect()
}

/// The inverse of the square matrix `a` over Z2, or `None` when `a` is singular.
///
/// # Complexity
/// O(n^3 / 64) word operations.
///
/// # Panics
/// If `a` is not square.
pub fn inverse(a: &BitMatrix) -> Option<BitMatrix> {
    assert_eq!(
        a.rows, a.cols,
        "inverse of a non-square {}x{} matrix",
        a.rows, a.cols
    );
    let n = a.rows;
    let mut rows = a.data.clone();
    let mut track: Vec<BitVec> = (0..n).map(|i| BitVec::from_ones(n, [i])).collect();
    let pivots = eliminate(&mut rows, n, Some(&mut track), true);
    if pivots.len() < n {
        return None;
    }
    // After full elimination the pivot row of column c is e_c, so its record is row c of
    // the inverse.
    let mut inv = vec![BitVec::new(n); n];
    for (c, r) in pivots {
        inv[c] = std::mem::take(&mut track[r]);
    }
    Some(BitMatrix::from_rows(n, inv))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// SplitMix64: a small deterministic generator, so the tests need no dependency.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            z ^ (z >> 31)
        }
        fn matrix(&mut self, rows: usize, cols: usize, density: u64) -> BitMatrix {
            BitMatrix::from_fn(rows, cols, |_, _| self.next() % 100 < density)
        }
    }

    /// Rank by a different method: the size of the span of the rows, built greedily with a
    /// reduced basis keyed by leading bit (independent of `eliminate`).
    fn rank_by_span(a: &BitMatrix) -> usize {
        let mut basis: Vec<BitVec> = Vec::new();
        for r in 0..a.rows() {
            let mut v = a.row(r).clone();
            while let Some(lead) = v.first_one() {
                match basis.iter().find(|b| b.first_one() == Some(lead)) {
                    Some(b) => v.xor(b),
                    None => {
                        basis.push(v);
                        break;
                    }
                }
            }
        }
        basis.len()
    }

    #[test]
    fn bit_vector_basics() {
        let mut v = BitVec::new(130);
        assert!(v.is_zero() && v.len() == 130 && !v.is_empty());
        v.set(0, true);
        v.set(64, true);
        v.set(129, true);
        v.flip(3);
        v.flip(3);
        assert_eq!(v.iter_ones().collect::<Vec<_>>(), vec![0, 64, 129]);
        assert_eq!(v.count_ones(), 3);
        let w = BitVec::from_ones(130, [64, 100]);
        assert!(v.dot(&w));
        v.xor(&w);
        assert_eq!(v.iter_ones().collect::<Vec<_>>(), vec![0, 100, 129]);
        assert!(v.dot(&w));
        assert!(!v.dot(&BitVec::from_ones(130, [1, 100, 129])));
        assert_eq!(format!("{:?}", BitVec::from_ones(4, [1, 2])), "[0110]");
        assert!(BitVec::new(0).is_empty());
    }

    #[test]
    fn matrix_basics() {
        let mut rng = Rng(1);
        let a = rng.matrix(7, 70, 50);
        assert_eq!(a.transpose().transpose(), a);
        for i in 0..7 {
            for j in 0..70 {
                assert_eq!(a.get(i, j), a.transpose().get(j, i));
            }
        }
        let mut b = a.clone();
        b.xor_row(2, 5);
        b.xor_row(5, 2);
        for j in 0..70 {
            assert_eq!(b.get(5, j), a.get(2, j));
            assert_eq!(b.get(2, j), a.get(2, j) ^ a.get(5, j));
        }
        assert!(a.add(&a).is_zero());
        assert_eq!(BitMatrix::identity(7).mul(&a), a);
        // The product by the definition.
        let c = rng.matrix(70, 9, 30);
        let p = a.mul(&c);
        for i in 0..7 {
            for j in 0..9 {
                let want = (0..70).filter(|&k| a.get(i, k) && c.get(k, j)).count() % 2 == 1;
                assert_eq!(p.get(i, j), want);
            }
        }
        assert_eq!(a.submatrix(&[3, 1], &[0, 69]).get(1, 1), a.get(1, 69));
    }

    #[test]
    fn inverse_of_random_matrices() {
        let mut rng = Rng(2);
        let (mut invertible, mut singular) = (0, 0);
        for n in [1usize, 2, 3, 5, 17, 64, 65, 130] {
            for _ in 0..6 {
                let a = rng.matrix(n, n, 50);
                match inverse(&a) {
                    Some(inv) => {
                        invertible += 1;
                        assert_eq!(a.mul(&inv), BitMatrix::identity(n), "n = {n}");
                        assert_eq!(inv.mul(&a), BitMatrix::identity(n), "n = {n}");
                        assert_eq!(rank(&a), n);
                    }
                    None => {
                        singular += 1;
                        assert!(rank(&a) < n);
                        assert!(!left_kernel(&a).is_empty());
                    }
                }
            }
        }
        // About 29% of random square matrices over Z2 are invertible: both branches ran.
        assert!(invertible > 5 && singular > 5, "{invertible} {singular}");
        assert!(inverse(&BitMatrix::new(4, 4)).is_none());
        assert_eq!(
            inverse(&BitMatrix::identity(3)),
            Some(BitMatrix::identity(3))
        );
    }

    #[test]
    fn kernels_and_rank_of_random_matrices() {
        let mut rng = Rng(3);
        for (rows, cols, density) in [
            (5, 3, 50),
            (3, 5, 50),
            (40, 40, 5),
            (100, 30, 50),
            (64, 200, 2),
            (129, 70, 50),
        ] {
            let mut a = rng.matrix(rows, cols, density);
            // Force dependent rows.
            if rows > 4 {
                a.xor_row(rows - 1, 0);
                let copy = a.row(1).clone();
                a.data[rows - 2] = copy;
            }
            let r = rank(&a);
            assert_eq!(r, rank_by_span(&a), "{rows}x{cols}");
            assert_eq!(r, rank(&a.transpose()), "row rank = column rank");
            let ker = left_kernel(&a);
            // Rank-nullity.
            assert_eq!(ker.len() + r, rows, "{rows}x{cols}");
            // In the kernel...
            let k = BitMatrix::from_rows(rows, ker.clone());
            if !ker.is_empty() {
                assert!(k.mul(&a).is_zero(), "{rows}x{cols}");
            }
            // ...and independent.
            assert_eq!(rank(&k), ker.len());
            // Deterministic.
            assert_eq!(left_kernel(&a), ker);
        }
        assert!(left_kernel(&BitMatrix::identity(5)).is_empty());
        assert_eq!(left_kernel(&BitMatrix::new(3, 2)).len(), 3);
        assert_eq!(rank(&BitMatrix::new(0, 4)), 0);
    }
}
