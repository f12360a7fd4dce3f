//! Step 1: the Reeb graph of the height function, by a sweep over the level sets.
//!
//! The height of a vertex is its position along a direction; ties are broken by vertex
//! index (simulation of simplicity), so that the piecewise-linear function is generic. The
//! sweep consumes vertices in height order ([`height_order`]) and keeps only the current
//! level set: the edges it crosses, grouped into contours ([`sweep`]). Each change in the
//! number of contours is a critical point and a node of the Reeb graph; the families of
//! contours between them are its arcs.
//!
//! For a closed orientable surface of genus g the Reeb graph has exactly g independent
//! cycles; [`ReebGraph::cycle_rank`] checks that invariant on every input.

pub mod sweep;

use crate::topology::surface::Surface;

/// A fixed generic direction, used when the caller names none: no coordinate axis and no
/// simple ratio, because CAD meshes have many equal heights along the axes.
pub const DEFAULT_DIRECTION: [f64; 3] = [0.280_168_3, 0.475_913_2, 0.833_659_7];

/// What a node of the Reeb graph is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NodeKind {
    /// A contour is born.
    Minimum,
    /// A contour dies.
    Maximum,
    /// Contours split, merge or both (a saddle, possibly a multiple one).
    Saddle,
}

/// A node of the Reeb graph: a critical vertex.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReebNode {
    /// The critical vertex (local id of the surface).
    pub vertex: u32,
    /// Its kind.
    pub kind: NodeKind,
}

/// An arc of the Reeb graph: a family of contours from node `lo` up to node `hi`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReebArc {
    /// The lower node.
    pub lo: u32,
    /// The upper node.
    pub hi: u32,
}

/// The Reeb graph of a height function on a closed surface.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct ReebGraph {
    /// Nodes, in the order the sweep met them (increasing height).
    pub nodes: Vec<ReebNode>,
    /// Arcs, in the order the sweep opened them.
    pub arcs: Vec<ReebArc>,
}

impl ReebGraph {
    /// The number of independent cycles, `arcs - nodes + components` (the graph of a
    /// connected surface is connected).
    pub fn cycle_rank(&self) -> i64 {
        self.arcs.len() as i64 - self.nodes.len() as i64 + 1
    }
}

/// The heights and the sweep order of the vertices of `surface` along `direction`.
///
/// Returns `(order, rank)`: `order[i]` is the i-th lowest vertex and `rank[v]` its position;
/// ties of height are broken by vertex id.
///
/// # Complexity
/// O(n log n) time (a parallel sort), 16 bytes per vertex.
pub fn height_order(surface: &Surface, direction: [f64; 3]) -> (Vec<u32>, Vec<u32>) {
    use rayon::prelude::*;
    let height = |p: [f64; 3]| p[0] * direction[0] + p[1] * direction[1] + p[2] * direction[2];
    let points = surface.positions.points();
    let mut keyed: Vec<(f64, u32)> = (0..points.len())
        .into_par_iter()
        .map(|v| (height(points.get(v)), v as u32))
        .collect();
    keyed.par_sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let order: Vec<u32> = keyed.iter().map(|k| k.1).collect();
    let mut rank = vec![0u32; order.len()];
    for (i, &v) in order.iter().enumerate() {
        rank[v as usize] = i as u32;
    }
    (order, rank)
}
