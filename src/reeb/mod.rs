//! Step 1: the Reeb graph of the height function, by a sweep over the level sets.
//!
//! The height of a vertex is its position along a direction; ties are broken by vertex
//! index (simulation of simplicity), so that the piecewise-linear function is generic. A
//! surface comes numbered in that order (its local id is its sweep position: see
//! [`crate::topology::surface`]; [`in_sweep_order`] checks it), and the sweep consumes the
//! vertices by local id and keeps only the current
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

/// Whether the local ids of `surface` are its sweep order along `direction`: heights never
/// decrease from one id to the next. Ties keep the order of input ids (simulation of
/// simplicity), which the extraction gives them; the sweep needs only the heights.
///
/// # Complexity
/// O(n) time, no allocation.
pub fn in_sweep_order(surface: &Surface, direction: [f64; 3]) -> bool {
    let height = |p: [f64; 3]| p[0] * direction[0] + p[1] * direction[1] + p[2] * direction[2];
    let points = surface.positions.points();
    (1..points.len()).all(|v| height(points.get(v - 1)) <= height(points.get(v)))
}
