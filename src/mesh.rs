//! The triangle mesh as the rest of the pipeline sees it.
//!
//! A mesh is two flat arrays: vertex positions in the order of the input file, and triangles
//! as triples of 0-based vertex indices, in the order of the input file's faces (a polygon
//! becomes a fan of triangles in place). Indices are `u32`: the readers refuse files with more
//! than `u32::MAX` vertices or triangles with a clear error, which halves the memory of every
//! index array against `usize`.

use crate::storage::{Array, Store};

/// A vertex index into [`Mesh::positions`].
pub type VertexId = u32;

/// A triangle mesh: positions and triangles, as read from a file.
///
/// Both arrays come from one [`Store`] (the reader's), so that a
/// bounded run keeps them in spill files; `Vec`s convert with `.into()`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions, in the order of the input file.
    pub positions: Array<[f64; 3]>,
    /// Triangles as vertex indices, in the order of the input file's faces; a polygon with
    /// `n` corners is fanned from its first corner into `n - 2` triangles.
    pub triangles: Array<[VertexId; 3]>,
    /// How many faces (polygons) the file lists; equal to `triangles.len()` for a pure
    /// triangle mesh.
    pub polygons: u64,
}

impl Mesh {
    /// An empty mesh whose arrays come from `store`.
    pub fn new_in(store: &Store) -> Mesh {
        Mesh {
            positions: store.with_capacity(0),
            triangles: store.with_capacity(0),
            polygons: 0,
        }
    }

    /// The number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Appends the polygon `corners` as a fan of triangles from its first corner.
    ///
    /// The caller has checked that there are at least three corners and that every index
    /// is in range.
    pub(crate) fn push_polygon(&mut self, corners: &[VertexId]) {
        let first = corners[0];
        for pair in corners[1..].windows(2) {
            self.triangles.push([first, pair[0], pair[1]]);
        }
        self.polygons += 1;
    }
}
