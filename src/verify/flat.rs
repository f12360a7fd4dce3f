//! Many short sequences (walks, polylines) end to end in one store array.
//!
//! The checker holds thousands of them at once (a basis of 2g fundamental cycles, their
//! push-offs, every loop's push-offs): as one [`Array`] each family is one spill file under a
//! budget, not thousands of small ones (a file descriptor and a page at least each), and
//! only the table of where each sequence starts, one word per sequence, is on the heap.

use bytemuck::Pod;

use crate::storage::{Array, Store};

/// Sequences of records, each a slice of one [`Array`].
pub(super) struct Flat<T: Pod> {
    items: Array<T>,
    /// Sequence `i` is `items[start[i]..start[i + 1]]`.
    start: Vec<usize>,
}

impl<T: Pod> Flat<T> {
    /// No sequences; the records will come from `store`.
    pub fn new(store: &Store) -> Flat<T> {
        Flat {
            items: store.with_capacity(0),
            start: vec![0],
        }
    }

    /// Appends the sequence `xs`.
    pub fn push(&mut self, xs: &[T]) {
        self.items.extend_from_slice(xs);
        self.start.push(self.items.len());
    }

    /// The store of the records.
    pub fn store(&self) -> &Store {
        self.items.store()
    }

    /// The number of sequences.
    pub fn len(&self) -> usize {
        self.start.len() - 1
    }

    /// The number of records of all sequences.
    pub fn total(&self) -> usize {
        self.items.len()
    }

    /// Sequence `i`.
    pub fn get(&self, i: usize) -> &[T] {
        &self.items[self.start[i]..self.start[i + 1]]
    }

    /// Every sequence, in order.
    pub fn iter(&self) -> impl Iterator<Item = &[T]> + '_ {
        let items: &[T] = &self.items;
        self.start.windows(2).map(move |w| &items[w[0]..w[1]])
    }

    /// Sequences `range` as a list of slices (for callers that take `&[C]`).
    pub fn slices(&self, range: std::ops::Range<usize>) -> Vec<&[T]> {
        range.map(|i| self.get(i)).collect()
    }
}
