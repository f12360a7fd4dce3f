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

/// A mesh whose positions are kept in the precision they carry ([`Positions`]): what
/// [`crate::input::read_compact`] gives and what [`crate::pipeline::find_loops_owned`]
/// spends. A PLY of `float` coordinates (what scanners write) is decoded straight into
/// single precision: 12 bytes a vertex instead of 24, and no later pass over the vertices to
/// narrow them (0.15 s of the Reeb stage on 10.9M vertices). The values are the file's
/// exactly, so results are the same bytes as from a [`Mesh`].
#[derive(Debug, Clone, PartialEq)]
pub struct CompactMesh {
    /// Vertex positions, in the order of the input file; single precision whenever every
    /// coordinate is a 32-bit float exactly (the conversions from [`Mesh`] and the readers
    /// see to that; a double array of such values is only larger, not wrong).
    pub positions: Positions,
    /// As [`Mesh::triangles`].
    pub triangles: Array<[VertexId; 3]>,
    /// As [`Mesh::polygons`].
    pub polygons: u64,
}

impl CompactMesh {
    /// The number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// The mesh with its positions in double precision (exact).
    pub fn into_mesh(self) -> Mesh {
        Mesh {
            positions: self.positions.into_double(),
            triangles: self.triangles,
            polygons: self.polygons,
        }
    }
}

impl CompactMesh {
    /// `mesh` as it is, its positions kept in double precision.
    pub(crate) fn from_double(mesh: Mesh) -> CompactMesh {
        CompactMesh {
            positions: Positions::Double(mesh.positions),
            triangles: mesh.triangles,
            polygons: mesh.polygons,
        }
    }
}

impl From<Mesh> for CompactMesh {
    /// Narrows the positions where that is exact ([`Positions::narrow`]).
    fn from(mesh: Mesh) -> CompactMesh {
        CompactMesh {
            positions: Positions::narrow(mesh.positions),
            triangles: mesh.triangles,
            polygons: mesh.polygons,
        }
    }
}

/// Vertex positions kept in the precision they carry: single when every coordinate is a
/// 32-bit float exactly (a PLY of `float` properties, as scanners write), double otherwise.
///
/// Narrowing is exact by construction (each value is checked), so every computation reads
/// the same `f64` values either way, and the results are the same bytes; single precision
/// halves the largest per-vertex array the later steps hold (12 bytes a vertex instead of
/// 24).
#[derive(Debug, Clone, PartialEq)]
pub enum Positions {
    /// Every coordinate is an `f32` exactly.
    Single(Array<[f32; 3]>),
    /// Some coordinate needs an `f64`.
    Double(Array<[f64; 3]>),
}

impl Positions {
    /// The positions `len` of them, `at(i)` each, narrowed to single precision when every
    /// coordinate allows it exactly; arrays from `store`.
    pub fn gather(store: &Store, len: usize, at: impl Fn(usize) -> [f64; 3]) -> Positions {
        // Written optimistically: single precision is the common case, and the array is half
        // the size of the double one. One pass without an exit (which the measured loop ran
        // 0.2 s slower with on 11M vertices); an inexact coordinate makes the double array.
        let mut differ = 0u64;
        let single: Array<[f32; 3]> = store.from_fn(len, |i| {
            let p = at(i);
            let s = p.map(|x| x as f32);
            for k in 0..3 {
                differ |= f64::from(s[k]).to_bits() ^ p[k].to_bits();
            }
            s
        });
        if differ == 0 {
            Positions::Single(single)
        } else {
            drop(single);
            Positions::Double(store.from_fn(len, at))
        }
    }

    /// `positions` narrowed to single precision when every coordinate allows it exactly
    /// (the double array is then freed), else kept as they are.
    pub fn narrow(positions: Array<[f64; 3]>) -> Positions {
        let exact = positions.iter().all(|p| {
            p.iter()
                .all(|&x| f64::from(x as f32).to_bits() == x.to_bits())
        });
        if exact {
            // Checked above: the conversion is exact, no second test.
            let store = positions.store().clone();
            Positions::Single(store.from_fn(positions.len(), |i| positions[i].map(|x| x as f32)))
        } else {
            Positions::Double(positions)
        }
    }

    /// The positions in double precision (exact: single ones widen without rounding).
    pub fn into_double(self) -> Array<[f64; 3]> {
        match self {
            Positions::Single(a) => a.store().clone().from_fn(a.len(), |i| a[i].map(f64::from)),
            Positions::Double(a) => a,
        }
    }

    /// A view for reading.
    #[inline]
    pub fn points(&self) -> Points<'_> {
        match self {
            Positions::Single(a) => Points::Single(a),
            Positions::Double(a) => Points::Double(a),
        }
    }

    /// The number of vertices.
    #[inline]
    pub fn len(&self) -> usize {
        self.points().len()
    }

    /// Whether there are no vertices.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The position of vertex `i`.
    #[inline]
    pub fn get(&self, i: usize) -> [f64; 3] {
        self.points().get(i)
    }

    /// The store the array lives in.
    pub fn store(&self) -> &Store {
        match self {
            Positions::Single(a) => a.store(),
            Positions::Double(a) => a.store(),
        }
    }

    /// All positions in double precision.
    pub fn to_vec(&self) -> Vec<[f64; 3]> {
        self.points().iter().collect()
    }
}

/// Read access to positions of either precision, as `f64` (see [`Positions`]); a plain
/// slice of `[f64; 3]` converts with `.into()`.
#[derive(Debug, Clone, Copy)]
pub enum Points<'a> {
    /// Single-precision coordinates.
    Single(&'a [[f32; 3]]),
    /// Double-precision coordinates.
    Double(&'a [[f64; 3]]),
}

impl<'a> Points<'a> {
    /// The position of vertex `i`.
    ///
    /// # Panics
    /// If `i` is out of range.
    #[inline]
    pub fn get(&self, i: usize) -> [f64; 3] {
        match self {
            Points::Single(a) => a[i].map(f64::from),
            Points::Double(a) => a[i],
        }
    }

    /// The number of vertices.
    #[inline]
    pub fn len(&self) -> usize {
        match self {
            Points::Single(a) => a.len(),
            Points::Double(a) => a.len(),
        }
    }

    /// Whether there are no vertices.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The positions in order, as `f64`.
    pub fn iter(self) -> impl Iterator<Item = [f64; 3]> + 'a {
        (0..self.len()).map(move |i| self.get(i))
    }
}

impl<'a> From<&'a [[f64; 3]]> for Points<'a> {
    fn from(p: &'a [[f64; 3]]) -> Self {
        Points::Double(p)
    }
}

impl<'a> From<&'a Vec<[f64; 3]>> for Points<'a> {
    fn from(p: &'a Vec<[f64; 3]>) -> Self {
        Points::Double(p)
    }
}

impl<'a> From<&'a Array<[f64; 3]>> for Points<'a> {
    fn from(p: &'a Array<[f64; 3]>) -> Self {
        Points::Double(p)
    }
}

impl<'a> From<&'a Positions> for Points<'a> {
    fn from(p: &'a Positions) -> Self {
        p.points()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_narrow_only_when_exact() {
        let store = Store::in_memory();
        let exact = [[0.5, -1.25, 3.0], [2f64.powi(100), 0.0, -0.0]];
        let p = Positions::gather(&store, 2, |i| exact[i]);
        assert!(matches!(p, Positions::Single(_)));
        assert_eq!(p.to_vec(), exact.to_vec());
        // -0.0 keeps its sign: it compares equal to 0.0 but is another value.
        assert_eq!(p.get(1)[2].to_bits(), (-0.0f64).to_bits());
        let inexact = [[0.5, 0.1, 3.0], [1.0, 2.0, 3.0]];
        let q = Positions::gather(&store, 2, |i| inexact[i]);
        assert!(matches!(q, Positions::Double(_)));
        assert_eq!(q.to_vec(), inexact.to_vec());
        // Beyond f32's range, or below its smallest subnormal: double.
        for bad in [1e300, 1e-300] {
            let r = Positions::gather(&store, 1, |_| [bad, 0.0, 0.0]);
            assert!(matches!(r, Positions::Double(_)));
        }
        assert!(Positions::gather(&store, 0, |_| unreachable!()).is_empty());
        // Narrowing an array, and back.
        let a: Array<[f64; 3]> = store.from_vec(exact.to_vec());
        let n = Positions::narrow(a.clone());
        assert!(matches!(n, Positions::Single(_)));
        assert_eq!(n.into_double(), a);
        let b: Array<[f64; 3]> = store.from_vec(inexact.to_vec());
        assert_eq!(Positions::narrow(b.clone()), Positions::Double(b));
    }
}
