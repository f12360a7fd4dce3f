//! The edge table: every undirected edge with the faces around it.
//!
//! Built by sorting the three half-edges of every triangle by their vertex pair, rather than
//! by hashing: a sort is one sequential pass over memory that parallelises (rayon), where a
//! hash map of 30M edges is a cache miss per insertion. The sorted order also makes every
//! report independent of the thread count.

use rayon::prelude::*;

use crate::mesh::VertexId;

/// One side of a triangle: the corner `slot` (0, 1, 2) of `face` starts it, and it runs to
/// the next corner.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HalfEdge {
    /// Undirected key: the smaller vertex in the high half, the larger in the low half.
    pub key: u64,
    /// The triangle.
    pub face: u32,
    /// The corner of `face` that starts this half-edge.
    pub slot: u8,
    /// True when the half-edge runs from the smaller to the larger vertex.
    pub forward: bool,
}

impl HalfEdge {
    /// The smaller vertex of the edge.
    pub fn lo(&self) -> VertexId {
        (self.key >> 32) as VertexId
    }
    /// The larger vertex of the edge.
    pub fn hi(&self) -> VertexId {
        self.key as VertexId
    }
}

/// The half-edges of a set of triangles, grouped by undirected edge.
pub struct EdgeTable {
    /// Half-edges sorted by `(key, face, slot)`.
    pub half_edges: Vec<HalfEdge>,
    /// `half_edges[starts[e]..starts[e + 1]]` are the sides of edge `e`.
    pub starts: Vec<u32>,
}

impl EdgeTable {
    /// Builds the table of the triangles `faces[i]` for which `keep(i)` holds.
    ///
    /// # Complexity
    /// O(F log F) time (a parallel sort of 3F records), 16 bytes per half-edge of memory.
    pub fn build(faces: &[[VertexId; 3]], keep: impl Fn(usize) -> bool + Sync) -> Self {
        let mut half_edges: Vec<HalfEdge> = faces
            .par_iter()
            .enumerate()
            .filter(|(i, _)| keep(*i))
            .flat_map_iter(|(f, t)| {
                (0..3u8).map(move |s| {
                    let a = t[s as usize];
                    let b = t[(s as usize + 1) % 3];
                    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
                    HalfEdge {
                        key: ((lo as u64) << 32) | hi as u64,
                        face: f as u32,
                        slot: s,
                        forward: a < b,
                    }
                })
            })
            .collect();
        half_edges.par_sort_unstable_by_key(|h| (h.key, h.face, h.slot));
        let mut starts = Vec::with_capacity(half_edges.len() / 2 + 2);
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
        self.starts
            .windows(2)
            .map(|w| &self.half_edges[w[0] as usize..w[1] as usize])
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
                        (h.face, h.slot, h.forward)
                    })
                    .collect();
                prop_assert_eq!(&got, sides);
            }
            prop_assert_eq!(table.iter().count(), map.len());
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
            assert_ne!(sides[0].forward, sides[1].forward);
        }
    }
}
