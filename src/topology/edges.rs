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
