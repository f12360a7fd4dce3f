//! One closed component as the loop computation needs it: oriented outward, with its
//! rotation system, its vertices numbered in sweep order.
//!
//! The Reeb sweep walks around each vertex in the cyclic order of its neighbours, and the
//! push-offs of Step 4 must know which side of the surface is the exterior. A [`Surface`] is
//! a closed, connected, orientable 2-manifold component with local vertex ids, triangles
//! oriented counter-clockwise seen from outside, and for every vertex its neighbours in that
//! counter-clockwise order.
//!
//! Local ids follow the height along the sweep direction ([`Surface::extract_ordered`]; ties
//! by input id), so that the sweep, the union-finds and the shortest-path trees walk the
//! arrays nearly front to back: on a 20M-triangle mesh, coherent access is what keeps the
//! sweep at memory speed instead of cache-miss speed. [`Surface::extract`] keeps the input
//! order instead (ties of any later height then break by input id all the same).
//!
//! The rotation system is built in linear time straight from the input orientation (each
//! face `(a, b, c)` says that around `a`, `b` is followed by `c`), which also checks that the
//! component is closed, manifold and consistently oriented. Only when that check fails does
//! the extraction fall back to the general path: a sort of all edges, which names the first
//! boundary or non-manifold edge, and a parity union-find that re-orients faces.
//!
//! [`Surface::extract_all`] builds every component at once and in sweep positions from the
//! start (the faces bucketed by the height of their lowest vertex, the components found from
//! the rings in sweep order): on a 20M-triangle mesh, where the file's order and the sweep's
//! are unrelated, that keeps the writes within a moving window instead of one cache miss per
//! half-edge.
//!
//! The code: the public constructors here; the general path, one component at a time, in
//! `general`; the fast path in `consistent` (the sweep order, the faces bucketed, the
//! surfaces split and oriented), with the rings chained and the components found in `rings`;
//! orientation (the enclosed volume, the lowest vertex) in `orient`.

mod consistent;
mod coords;
mod general;
mod orient;
mod rings;
#[cfg(test)]
mod tests;

use crate::error::Result;
use crate::mesh::{CompactMesh, Mesh, Positions, VertexId};
use crate::storage::{Array, Store};
use crate::topology::Components;

/// A closed, connected, orientable, outward-oriented triangle surface with its rotation
/// system.
///
/// Half-edge `h` in `link_start[v]..link_start[v + 1]` runs from `v` to `link[h]`; the
/// neighbours of `v` are listed counter-clockwise seen from outside, so that triangle
/// `(v, link[h], link[h + 1])` (cyclically) is a face.
#[derive(Debug, Clone)]
pub struct Surface {
    /// The input vertex id of each local vertex.
    pub global: Array<VertexId>,
    /// Positions of the local vertices (single precision when the input's are exactly).
    pub positions: Positions,
    /// Triangles in local ids, counter-clockwise seen from outside. Empty for the surfaces
    /// of [`Surface::extract_all`] (the pipeline's), which keep only the rings: later steps
    /// walk the rings, and [`Surface::faces`] lists the same faces.
    pub triangles: Array<[u32; 3]>,
    /// CSR offsets of each vertex's neighbours in `link`.
    pub link_start: Array<u32>,
    /// Neighbours of every vertex, counter-clockwise.
    pub link: Array<u32>,
    /// Faces whose orientation disagreed with the majority and were flipped.
    pub reoriented_faces: u64,
    /// The seal vertices when holes of the input were sealed ([`crate::topology::holes`]),
    /// in the ids of `global`.
    pub seals: Option<crate::topology::holes::Seals>,
    /// An upper bound on [`Surface::edge_span`] when the extraction measured one on the way
    /// (for the rings as extracted: their neighbour sets, which reorientation keeps).
    pub(crate) span: Option<u32>,
}

/// Orderable bits of a height: the order of [`f64::total_cmp`] as an integer order.
fn height_key(h: f64) -> u64 {
    let b = h.to_bits();
    if b >> 63 == 1 {
        !b
    } else {
        b | 1 << 63
    }
}

/// The height whose [`height_key`] is `k`.
#[cfg(test)]
fn key_height(k: u64) -> f64 {
    f64::from_bits(if k >> 63 == 1 { k & !(1 << 63) } else { !k })
}

impl Surface {
    /// The largest difference between the local ids of an edge's two ends (or an upper
    /// bound on it, measured during the extraction): how far below a vertex its lower
    /// neighbours can be, which sizes the sweep's ring buffer of vertex slots.
    pub fn edge_span(&self) -> u32 {
        self.span.unwrap_or_else(|| {
            let (link, start) = (&self.link, &self.link_start);
            (0..start.len().saturating_sub(1))
                .map(|v| {
                    let ring = &link[start[v] as usize..start[v + 1] as usize];
                    ring.iter().fold(v as u32, |a, &w| a.max(w)) - v as u32
                })
                .max()
                .unwrap_or(0)
        })
    }

    /// The number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// The store the surface's arrays come from (where later stages put theirs).
    pub fn store(&self) -> &Store {
        self.positions.store()
    }

    /// The neighbours of `v`, counter-clockwise.
    pub fn neighbours(&self, v: u32) -> &[u32] {
        &self.link[self.link_start[v as usize] as usize..self.link_start[v as usize + 1] as usize]
    }

    /// The half-edges leaving `v`.
    pub fn half_edges(&self, v: u32) -> std::ops::Range<u32> {
        self.link_start[v as usize]..self.link_start[v as usize + 1]
    }

    /// The number of faces: a third of the half-edges (known without `triangles`).
    pub fn face_count(&self) -> usize {
        self.link.len() / 3
    }

    /// The faces from the rings, each once from its smallest vertex, counter-clockwise seen
    /// from outside: `(v, link[h], link[h + 1])` with `v` below both (the faces of
    /// `triangles`, when the surface has the list, up to their order and first corner).
    pub fn faces(&self) -> impl Iterator<Item = [u32; 3]> + '_ {
        orient::ring_faces(&self.link_start, &self.link)
    }

    /// The genus, from the Euler characteristic of a closed orientable surface.
    pub fn genus(&self) -> u32 {
        let chi =
            self.vertex_count() as i64 - self.link.len() as i64 / 2 + self.face_count() as i64;
        ((2 - chi) / 2) as u32
    }

    /// Extracts component `component` of `mesh` (numbered by [`crate::topology::components`]),
    /// local ids in the order of the input ids.
    ///
    /// # Errors
    /// An input error naming the first offending element when the component is not a closed
    /// orientable 2-manifold (boundary edge, edge with more than two faces, vertex whose
    /// faces form several fans, odd cycle of orientations).
    ///
    /// # Complexity
    /// Linear time and about 30 bytes per triangle when the component is consistently
    /// oriented; otherwise O(F log F) time (a sort of half-edges) and about 60 bytes per
    /// triangle more.
    pub fn extract(
        mesh: &Mesh,
        labels: &Components,
        component: u32,
        path: &std::path::Path,
    ) -> Result<Surface> {
        general::build(mesh, labels, component, path, None)
    }

    /// [`Surface::extract`] with local ids in the order of height along the unit vector
    /// `direction` (ties by input id): local id = sweep position.
    ///
    /// # Errors
    /// As [`Surface::extract`].
    ///
    /// # Complexity
    /// As [`Surface::extract`], plus a sort of 16-byte keys (sorted runs and a merge when
    /// they exceed the store's budget).
    pub fn extract_ordered(
        mesh: &Mesh,
        labels: &Components,
        component: u32,
        path: &std::path::Path,
        direction: [f64; 3],
    ) -> Result<Surface> {
        general::build(mesh, labels, component, path, Some(direction))
    }

    /// Every component of `mesh` at once (numbered as by [`crate::topology::components`]),
    /// each with local ids in sweep order as [`Surface::extract_ordered`] gives them.
    ///
    /// When the mesh is closed, manifold and consistently oriented everywhere, the surfaces
    /// are built in sweep order directly, for all components in one pass over each array, and
    /// the components come out of the rings in sweep order, at a fraction of the cost of a
    /// union-find over the faces in input order; otherwise [`Surface::extract_all_general`]
    /// extracts each component (and names the offending element or re-orients). The
    /// surfaces' `triangles` are left empty: the rings are the surface ([`Surface::faces`]),
    /// and not writing the list saves 12 bytes a face and 0.15 s on 21.87M triangles.
    ///
    /// # Errors
    /// As [`Surface::extract`], for the first offending component.
    pub fn extract_all(
        mesh: &Mesh,
        path: &std::path::Path,
        direction: [f64; 3],
    ) -> Result<Vec<Surface>> {
        match consistent::extract_all_consistent(mesh, direction) {
            Some(surfaces) => Ok(surfaces),
            None => Surface::extract_all_general(mesh, path, direction),
        }
    }

    /// The fast path of [`Surface::extract_all`] alone, on a mesh it owns, as
    /// [`crate::pipeline::find_loops_owned`] runs it: the positions read in the precision
    /// they carry ([`CompactMesh`]), the triangles mapped to sweep positions in place and
    /// freed once bucketed, which takes 8 bytes a face off the extraction's peak and one of
    /// the two passes that map the faces. `Err` gives the mesh back for the general path
    /// ([`Surface::extract_all_general`]), its triangles in their input order and ids, its
    /// positions the same values in double precision.
    pub fn extract_all_closed_owned(
        mesh: CompactMesh,
        direction: [f64; 3],
    ) -> std::result::Result<Vec<Surface>, Box<Mesh>> {
        consistent::extract_owned(mesh, direction)
    }

    /// The general path of [`Surface::extract_all`], without trying the fast one first (for
    /// a caller whose [`Surface::extract_all_closed_owned`] gave its mesh back).
    ///
    /// # Errors
    /// As [`Surface::extract_all`].
    pub fn extract_all_general(
        mesh: &Mesh,
        path: &std::path::Path,
        direction: [f64; 3],
    ) -> Result<Vec<Surface>> {
        let labels = crate::topology::components(mesh);
        (0..labels.count)
            .map(|c| {
                let mut s = Surface::extract_ordered(mesh, &labels, c, path, direction)?;
                s.triangles = s.store().with_capacity(0);
                Ok(s)
            })
            .collect()
    }
}
