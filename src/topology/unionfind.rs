//! A compact union-find over `u32` ids, with path halving and union by size.

use crate::storage::{Array, Store};

/// Disjoint sets over `0..n`.
#[derive(Debug, Clone)]
pub struct UnionFind {
    parent: Array<u32>,
    size: Array<u32>,
}

impl UnionFind {
    /// `n` singleton sets.
    pub fn new(n: usize) -> Self {
        UnionFind::new_in(&Store::in_memory(), n)
    }

    /// `n` singleton sets, the arrays from `store`.
    pub fn new_in(store: &Store, n: usize) -> Self {
        UnionFind {
            parent: store.from_fn(n, |i| i as u32),
            size: store.filled(n, 1),
        }
    }

    /// The representative of `x`'s set.
    #[inline]
    pub fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let grand = self.parent[self.parent[x as usize] as usize];
            self.parent[x as usize] = grand;
            x = grand;
        }
        x
    }

    /// Merges the sets of `a` and `b`; returns false when they were already one set.
    #[inline]
    pub fn union(&mut self, a: u32, b: u32) -> bool {
        let (mut a, mut b) = (self.find(a), self.find(b));
        if a == b {
            return false;
        }
        if self.size[a as usize] < self.size[b as usize] {
            std::mem::swap(&mut a, &mut b);
        }
        self.parent[b as usize] = a;
        self.size[a as usize] += self.size[b as usize];
        true
    }
}

/// Disjoint sets that also keep, for each element, a Z2 parity relative to its
/// representative: used to orient faces consistently (parity 1 = flip the face).
#[derive(Debug, Clone)]
pub struct ParityUnionFind {
    parent: Array<u32>,
    parity: Array<u8>,
}

impl ParityUnionFind {
    /// `n` singleton sets, each of parity 0.
    pub fn new(n: usize) -> Self {
        ParityUnionFind::new_in(&Store::in_memory(), n)
    }

    /// `n` singleton sets of parity 0, the arrays from `store` (5 bytes per element).
    pub fn new_in(store: &Store, n: usize) -> Self {
        ParityUnionFind {
            parent: store.from_fn(n, |i| i as u32),
            parity: store.zeroed(n),
        }
    }

    /// The representative of `x` and the parity of `x` relative to it.
    pub fn find(&mut self, x: u32) -> (u32, u8) {
        // Two passes: find the root and the parity, then compress the path.
        let mut root = x;
        let mut p = 0u8;
        while self.parent[root as usize] != root {
            p ^= self.parity[root as usize];
            root = self.parent[root as usize];
        }
        let mut y = x;
        let mut py = p;
        while self.parent[y as usize] != root && y != root {
            let next = self.parent[y as usize];
            let pn = py ^ self.parity[y as usize];
            self.parent[y as usize] = root;
            self.parity[y as usize] = py;
            y = next;
            py = pn;
        }
        (root, p)
    }

    /// Records that `a` and `b` differ by parity `rel`. Returns false when this contradicts
    /// what is already known (the sets are joined already with the other parity).
    pub fn union(&mut self, a: u32, b: u32, rel: u8) -> bool {
        let (ra, pa) = self.find(a);
        let (rb, pb) = self.find(b);
        if ra == rb {
            return pa ^ pb == rel;
        }
        self.parent[rb as usize] = ra;
        self.parity[rb as usize] = pa ^ pb ^ rel;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parity_detects_odd_cycle() {
        let mut u = ParityUnionFind::new(3);
        assert!(u.union(0, 1, 1));
        assert!(u.union(1, 2, 1));
        assert_eq!(u.find(2).1 ^ u.find(0).1, 0);
        assert!(!u.union(0, 2, 1));
        assert!(u.union(0, 2, 0));
    }

    #[test]
    fn union_find_counts_sets() {
        let mut u = UnionFind::new(5);
        assert!(u.union(0, 1));
        assert!(u.union(3, 4));
        assert!(!u.union(1, 0));
        let roots: std::collections::BTreeSet<u32> = (0..5).map(|i| u.find(i)).collect();
        assert_eq!(roots.len(), 3);
    }
}
