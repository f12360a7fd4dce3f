//! The edge table: every undirected edge with the faces around it.
//!
//! Built by sorting the three half-edges of every triangle by their vertex pair, rather than
//! by hashing: a sort is one sequential pass over memory that parallelises (rayon), where a
//! hash map of 30M edges is a cache miss per insertion. The sorted order also makes every
//! report independent of the thread count.
//!
//! The table is the largest array of the topology analysis (16 bytes per half-edge, 48 per
//! triangle): its arrays come from a [`Store`] ([`EdgeTable::build_in`]), so that under a
//! memory budget they are a spill file sorted in place, not heap.

use bytemuck::{Pod, Zeroable};
use rayon::prelude::*;

use crate::mesh::VertexId;
use crate::storage::{Array, Store};

/// One side of a triangle: the corner `slot` (0, 1, 2) of `face` starts it, and it runs to
/// the next corner.
///
/// A fixed-width record (16 bytes, no padding), so that tables of them can live in a
/// store's spill files.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq, Pod, Zeroable)]
pub struct HalfEdge {
    /// Undirected key: the smaller vertex in the high half, the larger in the low half.
    pub key: u64,
    /// The triangle.
    pub face: u32,
    /// The corner of `face` that starts this half-edge.
    pub slot: u8,
    /// 1 when the half-edge runs from the smaller to the larger vertex ([`HalfEdge::forward`]).
    forward: u8,
    _pad: [u8; 2],
}

impl HalfEdge {
    /// The half-edge of `face` from its corner `slot`, which holds `a`, to the next corner,
    /// which holds `b`.
    pub fn new(face: u32, slot: u8, a: VertexId, b: VertexId) -> HalfEdge {
        let (lo, hi) = if a < b { (a, b) } else { (b, a) };
        HalfEdge {
            key: ((lo as u64) << 32) | hi as u64,
            face,
            slot,
            forward: (a < b) as u8,
            _pad: [0; 2],
        }
    }
    /// The smaller vertex of the edge.
    pub fn lo(&self) -> VertexId {
        (self.key >> 32) as VertexId
    }
    /// The larger vertex of the edge.
    pub fn hi(&self) -> VertexId {
        self.key as VertexId
    }
    /// True when the half-edge runs from the smaller to the larger vertex.
    pub fn forward(&self) -> bool {
        self.forward != 0
    }
}

/// The key of the triangles left out: above every real key, since a real edge has `lo < hi`,
/// so that the sort puts them last and a truncation drops them.
const LEFT_OUT: u64 = u64::MAX;

/// The half-edges of a set of triangles, grouped by undirected edge.
pub struct EdgeTable {
    /// Half-edges sorted by `(key, face, slot)`.
    pub half_edges: Array<HalfEdge>,
    /// `half_edges[starts[e]..starts[e + 1]]` are the sides of edge `e`.
    pub starts: Array<u32>,
}

impl EdgeTable {
    /// Builds the table of the triangles `faces[i]` for which `keep(i)` holds, on the heap.
    ///
    /// # Complexity
    /// O(F log F) time (a parallel sort of 3F records), 16 bytes per half-edge of memory.
    pub fn build(faces: &[[VertexId; 3]], keep: impl Fn(usize) -> bool + Sync) -> Self {
        EdgeTable::build_in(&Store::in_memory(), faces, keep)
    }

    /// [`EdgeTable::build`] with the table's arrays from `store`: beyond its heap share the
    /// half-edges are a spill file, sorted in place in its pages. The table is the same for
    /// any store.
    ///
    /// # Complexity
    /// As [`EdgeTable::build`]; 16 bytes per half-edge of every face (the ones left out
    /// too, until the sort has put them last) and 4 per edge, from `store`.
    pub fn build_in(
        store: &Store,
        faces: &[[VertexId; 3]],
        keep: impl Fn(usize) -> bool + Sync,
    ) -> Self {
        let mut half_edges: Array<HalfEdge> = store.zeroed(3 * faces.len());
        half_edges
            .par_chunks_mut(3)
            .zip(faces.par_iter())
            .enumerate()
            .for_each(|(f, (out, t))| {
                let kept = keep(f);
                for s in 0..3u8 {
                    out[s as usize] = if kept {
                        HalfEdge::new(f as u32, s, t[s as usize], t[(s as usize + 1) % 3])
                    } else {
                        HalfEdge {
                            key: LEFT_OUT,
                            ..HalfEdge::zeroed()
                        }
                    };
                }
            });
        half_edges.par_sort_unstable_by_key(|h| (h.key, h.face, h.slot));
        let kept = half_edges.partition_point(|h| h.key != LEFT_OUT);
        half_edges.truncate(kept);
        let mut starts: Array<u32> = store.with_capacity(half_edges.len() / 2 + 2);
        for (i, h) in half_edges.iter().enumerate() {
            if i == 0 || half_edges[i - 1].key != h.key {
                starts.push(i as u32);
            }
        }
        starts.push(half_edges.len() as u32);
        EdgeTable { half_edges, starts }
    }

    /// The number of undirected edges.
    pub fn len(&self) -> usize {
        self.starts.len() - 1
    }

    /// True when there are no edges.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The sides of edge `e`.
    pub fn sides(&self, e: usize) -> &[HalfEdge] {
        &self.half_edges[self.starts[e] as usize..self.starts[e + 1] as usize]
    }

    /// All edges, each as the slice of its sides.
    pub fn iter(&self) -> impl Iterator<Item = &[HalfEdge]> + '_ {
        let (half_edges, starts): (&[HalfEdge], &[u32]) = (&self.half_edges, &self.starts);
        starts
            .windows(2)
            .map(move |w| &half_edges[w[0] as usize..w[1] as usize])
    }
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;

    use proptest::prelude::*;

    use super::*;

    /// A side as the naive twin lists it: (face, slot, forward).
    type Side = (u32, u8, bool);

    /// The naive twin: every side of every kept triangle, grouped by its vertex pair in a
    /// map, each group in the order of (face, slot).
    fn naive(
        faces: &[[VertexId; 3]],
        keep: impl Fn(usize) -> bool,
    ) -> BTreeMap<(u32, u32), Vec<Side>> {
        let mut map: BTreeMap<(u32, u32), Vec<Side>> = BTreeMap::new();
        for (f, t) in faces.iter().enumerate() {
            if !keep(f) {
                continue;
            }
            for s in 0..3 {
                let (a, b) = (t[s], t[(s + 1) % 3]);
                map.entry((a.min(b), a.max(b)))
                    .or_default()
                    .push((f as u32, s as u8, a < b));
            }
        }
        map
    }

    fn triangles() -> impl Strategy<Value = Vec<[VertexId; 3]>> {
        proptest::collection::vec((0u32..9, 0u32..9, 0u32..9), 0..40).prop_map(|ts| {
            ts.into_iter()
                .filter(|&(a, b, c)| a != b && b != c && a != c)
                .map(|(a, b, c)| [a, b, c])
                .collect()
        })
    }

    proptest! {
        #[test]
        fn table_groups_the_sides_as_a_map_does(faces in triangles(), parity in 0usize..3) {
            let keep = |f: usize| parity == 2 || f % 2 == parity;
            let table = EdgeTable::build(&faces, keep);
            let map = naive(&faces, keep);
            prop_assert_eq!(table.len(), map.len());
            prop_assert_eq!(table.is_empty(), map.is_empty());
            // Edges in increasing (lo, hi), each with its sides in (face, slot) order.
            for (e, ((lo, hi), sides)) in map.iter().enumerate() {
                let got: Vec<Side> = table
                    .sides(e)
                    .iter()
                    .map(|h| {
                        assert_eq!((h.lo(), h.hi()), (*lo, *hi));
                        (h.face, h.slot, h.forward())
                    })
                    .collect();
                prop_assert_eq!(&got, sides);
            }
            prop_assert_eq!(table.iter().count(), map.len());
            // In a store that spills everything: the same table.
            let store = Store::bounded(0, None).unwrap();
            let spilled = EdgeTable::build_in(&store, &faces, keep);
            prop_assert_eq!(&spilled.half_edges[..], &table.half_edges[..]);
            prop_assert_eq!(&spilled.starts[..], &table.starts[..]);
        }
    }

    #[test]
    fn a_tetrahedron_has_six_edges_of_two_sides() {
        let faces = [[0, 1, 2], [0, 3, 1], [1, 3, 2], [0, 2, 3]];
        let table = EdgeTable::build(&faces, |_| true);
        assert_eq!(table.len(), 6);
        for sides in table.iter() {
            assert_eq!(sides.len(), 2);
            // Consistently oriented: the two sides run in opposite directions.
            assert_ne!(sides[0].forward(), sides[1].forward());
        }
    }
}
