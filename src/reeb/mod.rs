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

/// Surfaces of known genus for the unit tests of the sweep and of the lifting.
#[cfg(test)]
pub(crate) mod testing {
    use crate::mesh::Mesh;
    use crate::topology::surface::Surface;

    /// A torus of `m` x `n` grid vertices (the tube's centre circle of radius 3, the tube of
    /// radius 1), each grid square split into two triangles: genus 1 by construction.
    pub(crate) fn torus(m: usize, n: usize) -> Mesh {
        let tau = std::f64::consts::TAU;
        let mut positions = Vec::with_capacity(m * n);
        for i in 0..m {
            for j in 0..n {
                let (u, w) = (tau * i as f64 / m as f64, tau * j as f64 / n as f64);
                let rho = 3.0 + w.cos();
                positions.push([rho * u.cos(), rho * u.sin(), w.sin()]);
            }
        }
        let id = |i: usize, j: usize| ((i % m) * n + j % n) as u32;
        let mut triangles = Vec::with_capacity(2 * m * n);
        for i in 0..m {
            for j in 0..n {
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                triangles.push([a, b, c]);
                triangles.push([a, c, d]);
            }
        }
        Mesh {
            positions: positions.into(),
            triangles: triangles.into(),
            polygons: (2 * m * n) as u64,
        }
    }

    /// `mesh`'s only component, in sweep order along `direction`.
    pub(crate) fn surface(mesh: &Mesh, direction: [f64; 3]) -> Surface {
        let labels = crate::topology::components(mesh);
        assert_eq!(labels.count, 1);
        Surface::extract_ordered(mesh, &labels, 0, "torus".as_ref(), direction).unwrap()
    }

    /// The undirected edges of `mesh`'s triangles in `surface`'s local ids, from the input
    /// triangles (not from the rings the sweep walks).
    pub(crate) fn local_edges(mesh: &Mesh, surface: &Surface) -> Vec<(u32, u32)> {
        let mut local = vec![u32::MAX; mesh.vertex_count()];
        for (l, &g) in surface.global.iter().enumerate() {
            local[g as usize] = l as u32;
        }
        let mut edges = Vec::new();
        for t in mesh.triangles.iter() {
            for s in 0..3 {
                let (a, b) = (local[t[s] as usize], local[t[(s + 1) % 3] as usize]);
                edges.push((a.min(b), a.max(b)));
            }
        }
        edges.sort_unstable();
        edges.dedup();
        edges
    }
}

#[cfg(test)]
mod tests {
    use super::testing::{surface, torus};
    use super::*;

    #[test]
    fn a_surface_is_in_sweep_order_along_its_direction_only() {
        let mesh = torus(8, 5);
        let s = surface(&mesh, DEFAULT_DIRECTION);
        assert!(in_sweep_order(&s, DEFAULT_DIRECTION));
        // The opposite direction reverses every height: no longer non-decreasing.
        let back = DEFAULT_DIRECTION.map(|c| -c);
        assert!(!in_sweep_order(&s, back));
    }
}
