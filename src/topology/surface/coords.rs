//! Positions as the extraction reads them, one instance per precision.

use crate::mesh::Positions;
use crate::storage::Store;

/// Positions as the extraction reads them: one instance of it per precision, so that its
/// passes over all the vertices carry no test of the precision (measured: 0.15 s of 3.1 on
/// 21.87M triangles, through [`Points`]).
pub(super) trait Coords: Copy {
    fn len(&self) -> usize;
    fn at(&self, i: usize) -> [f64; 3];
    fn each(&self) -> impl Iterator<Item = [f64; 3]> + '_;
    /// The positions of `order`, in that order.
    fn gather(&self, store: &Store, order: &[u32]) -> Positions;
}

impl Coords for &[[f64; 3]] {
    fn len(&self) -> usize {
        <[_]>::len(self)
    }
    #[inline]
    fn at(&self, i: usize) -> [f64; 3] {
        self[i]
    }
    fn each(&self) -> impl Iterator<Item = [f64; 3]> + '_ {
        self.iter().copied()
    }
    fn gather(&self, store: &Store, order: &[u32]) -> Positions {
        // Gathered rather than scattered: random reads overlap, random writes to fresh
        // memory do not.
        Positions::gather(store, order.len(), |i| self[order[i] as usize])
    }
}

impl Coords for &[[f32; 3]] {
    fn len(&self) -> usize {
        <[_]>::len(self)
    }
    #[inline]
    fn at(&self, i: usize) -> [f64; 3] {
        self[i].map(f64::from)
    }
    fn each(&self) -> impl Iterator<Item = [f64; 3]> + '_ {
        self.iter().map(|p| p.map(f64::from))
    }
    fn gather(&self, store: &Store, order: &[u32]) -> Positions {
        Positions::Single(store.from_fn(order.len(), |i| self[order[i] as usize]))
    }
}
