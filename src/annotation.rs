//! Edge annotations: the Z2 homology class of every edge of a closed surface.
//!
//! Tightening (Step 6 of the method) keeps a loop only if its homology class is new, and the
//! checker of `hantun verify` needs the class of every loop it is given; both need a cheap
//! way to say "which class of H1(M; Z2) is this cycle". Annotations give it: every edge gets
//! a vector of 2g bits such that the class of a cycle is the XOR of its edges' vectors
//! (Busaryev, Cabello, Chen, Dey, Wang 2012; the O(g n) construction is the tree-cotree of
//! Eppstein and of Erickson and Whittlesey).
//!
//! # Construction
//! - T: a spanning tree of the vertex graph, by breadth-first search from vertex 0 with the
//!   neighbours of each vertex visited in increasing order, so the result depends only on the
//!   triangles.
//! - C: a spanning tree of the dual graph (faces, joined through shared edges) that uses
//!   only edges not in T, by breadth-first search from face 0 through each face's sides in
//!   order.
//! - The 2g edges in neither tree, numbered by their vertex pair `(lo, hi)` in increasing
//!   order. Left-over edge `k` and the tree paths from its ends close the fundamental cycle
//!   `b_k`; these cycles are a basis of H1(M; Z2).
//!
//! Left-over edge `k` is annotated with the unit vector `e_k`, tree edges with zero, and the
//! edges of C by peeling C from its leaves: the three annotations of a face XOR to zero, so
//! the edge from a face to its parent in C is the XOR of the face's two other edges, whose
//! annotations are known once the face's subtree is done. The result is a cocycle that is
//! `e_k` on `b_k`, hence the coordinates of a cycle's class in the basis `b_1 .. b_2g`; a
//! cycle is null-homologous iff its annotation is zero.
//!
//! A surface of several components gets a spanning forest (one breadth-first search per
//! component, from its smallest vertex) and the same construction; its genus is the sum.
//!
//! Orientation does not matter over Z2: the triangles may be given in any orientation.
//!
//! # Complexity
//! O(F log F) time for the edge table (a parallel sort), O(g F) for the annotations; memory
//! about 50 bytes per edge plus `8 * ceil(2g / 64)` bytes per edge not in T (two thirds of
//! the edges): some 120 MB for a million triangles of genus 176.

use std::fmt;

use rayon::prelude::*;

use crate::storage::{Array, Store};

const NONE: u32 = u32::MAX;

/// A consecutive pair of a walk that is not an edge of the surface.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NotAWalk {
    /// Position in the walk of the first vertex of the pair; the pair is
    /// `(walk[position], walk[(position + 1) % walk.len()])`.
    pub position: usize,
    /// The first vertex of the pair.
    pub from: u32,
    /// The second vertex of the pair.
    pub to: u32,
}

impl fmt::Display for NotAWalk {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "vertices {} and {} (positions {} and next) are not joined by an edge",
            self.from, self.to, self.position
        )
    }
}

impl std::error::Error for NotAWalk {}

/// The annotations of every edge of a closed triangle surface, with the spanning trees they
/// come from.
#[derive(Debug, Clone)]
pub struct Annotation {
    genus: usize,
    words: usize,
    /// Edges as `[lo, hi]`, sorted.
    edges: Array<[u32; 2]>,
    /// The two faces of each edge, the smaller first.
    edge_faces: Array<[u32; 2]>,
    /// The edge of side `k` (corners `k`, `k + 1`) of each face.
    face_edges: Array<[u32; 3]>,
    /// `adj[adj_start[v]..adj_start[v + 1]]`: `(neighbour, edge)` sorted by neighbour.
    adj_start: Array<u32>,
    adj: Array<[u32; 2]>,
    /// Row of `table` holding the edge's annotation; `NONE` for tree edges (zero).
    slot: Array<u32>,
    table: Array<u64>,
    zero: Vec<u64>,
    /// The left-over edge of each basis cycle.
    leftover: Vec<u32>,
    /// Parent of each vertex in T (`NONE` for roots and unused vertices), and its depth.
    parent: Array<u32>,
    depth: Array<u32>,
}

impl Annotation {
    /// Builds the tree-cotree and the annotations of the surface `triangles` over the
    /// vertices `0..positions_len`.
    ///
    /// Vertices that no triangle uses are allowed and ignored. The triangles must form a
    /// closed 2-manifold (every edge on exactly two triangles; a surface of several
    /// components is handled as described in the [module docs](self)); their orientation
    /// is not used.
    ///
    /// # Panics
    /// If a triangle repeats a vertex or has an index `>= positions_len`, or an edge does
    /// not lie on exactly two triangles, or there are more than `u32::MAX - 1` edges. Check
    /// the surface first ([`crate::topology::analyze`]).
    ///
    /// # Complexity
    /// O(F log F + g F) time; memory as in the [module docs](self).
    pub fn new(positions_len: usize, triangles: &[[u32; 3]]) -> Annotation {
        Annotation::new_in(&Store::in_memory(), positions_len, triangles)
    }

    /// [`Annotation::new`] with its arrays (and the temporary ones) from `store`.
    ///
    /// # Panics
    /// As [`Annotation::new`].
    pub fn new_in(store: &Store, positions_len: usize, triangles: &[[u32; 3]]) -> Annotation {
        let nv = positions_len;
        let nf = triangles.len();
        assert!(
            3 * nf / 2 < NONE as usize,
            "annotation: too many edges for u32 ids"
        );
        let EdgeTable {
            edges,
            edge_faces,
            face_edges,
        } = EdgeTable::new_in(store, nv, triangles);
        let ne = edges.len();
        let (adj_start, adj) = adjacency(store, nv, &edges);
        let VertexTree {
            parent,
            depth,
            in_tree,
        } = VertexTree::new_in(store, &adj_start, &adj, ne);
        let DualTree {
            order,
            up_edge,
            in_cotree,
        } = DualTree::new_in(store, &face_edges, &edge_faces, &in_tree);

        let leftover: Vec<u32> = (0..ne as u32)
            .filter(|&e| in_tree[e as usize] == 0 && in_cotree[e as usize] == 0)
            .collect();
        assert!(
            leftover.len() % 2 == 0,
            "annotation: odd number of left-over edges (not a closed orientable surface)"
        );
        let genus = leftover.len() / 2;
        let words = leftover.len().div_ceil(64);

        let (mut slot, table) = unit_rows(store, &in_tree, &leftover, words);
        drop(in_tree);
        drop(in_cotree);
        let table = peel_cotree(table, &slot, words, &face_edges, &order, &up_edge);
        drop(order);
        drop(up_edge);
        let table = keep_nonzero_rows(store, table, &mut slot, words);

        let ann = Annotation {
            genus,
            words,
            edges,
            edge_faces,
            face_edges,
            adj_start,
            adj,
            slot,
            table,
            zero: vec![0; words],
            leftover,
            parent,
            depth,
        };
        debug_assert!(
            (0..nf).all(|f| ann.face_is_cocycle(f)),
            "annotation: a face's edges do not XOR to zero"
        );
        ann
    }

    fn face_is_cocycle(&self, f: usize) -> bool {
        let mut x = self.zero.clone();
        for &e in &self.face_edges[f] {
            xor_into(&mut x, self.class_of(e as usize));
        }
        is_zero(&x)
    }

    /// The genus of the surface (the sum over components); annotations have `2 * genus()`
    /// bits.
    pub fn genus(&self) -> usize {
        self.genus
    }

    /// The number of `u64` words of every annotation: `ceil(2 * genus() / 64)`. Bit `k` of
    /// a class is bit `k % 64` of word `k / 64`.
    pub fn words(&self) -> usize {
        self.words
    }

    /// The number of edges.
    pub fn edge_count(&self) -> usize {
        self.edges.len()
    }

    /// Edge `e` as `[lo, hi]` (`lo < hi`); edges are numbered in increasing order of
    /// that pair.
    pub fn edge(&self, e: usize) -> [u32; 2] {
        self.edges[e]
    }

    /// The id of the edge joining `u` and `v`, if there is one (either order).
    ///
    /// # Complexity
    /// O(log deg u).
    pub fn edge_id(&self, u: u32, v: u32) -> Option<usize> {
        let u = u as usize;
        if u + 1 >= self.adj_start.len() {
            return None;
        }
        let list = &self.adj[self.adj_start[u] as usize..self.adj_start[u + 1] as usize];
        list.binary_search_by_key(&v, |&[w, _]| w)
            .ok()
            .map(|i| list[i][1] as usize)
    }

    /// A borrowed view for hot loops: [`AnnotationView::class_of`] without the arrays'
    /// per-access backing check.
    pub fn view(&self) -> AnnotationView<'_> {
        AnnotationView {
            words: self.words,
            slot: &self.slot,
            table: &self.table,
            zero: &self.zero,
        }
    }

    /// The row of edge `e`'s annotation among the non-zero ones (`None`: zero). Rows are
    /// numbered `0..nonzero_rows()` in increasing order of edge id.
    #[inline]
    pub fn row(&self, e: usize) -> Option<usize> {
        match self.slot[e] {
            NONE => None,
            r => Some(r as usize),
        }
    }

    /// The number of edges with a non-zero annotation.
    pub fn nonzero_rows(&self) -> usize {
        self.table.len() / self.words.max(1)
    }

    /// The annotation of edge `e`.
    pub fn class_of(&self, e: usize) -> &[u64] {
        match self.slot[e] {
            NONE => &self.zero,
            r => &self.table[r as usize * self.words..(r as usize + 1) * self.words],
        }
    }

    /// The annotation of the edge `(u, v)` (either order), or `None` if `u` and `v` are not
    /// joined by an edge.
    pub fn edge_class(&self, u: u32, v: u32) -> Option<&[u64]> {
        self.edge_id(u, v).map(|e| self.class_of(e))
    }

    /// The class of the closed walk `walk` (`walk[i]` to `walk[i + 1]`, and the last
    /// vertex back to the first): the XOR of its edges' annotations, zero iff the walk is
    /// null-homologous. The empty walk has class zero; a one-vertex walk is not a walk
    /// (there is no loop edge).
    ///
    /// # Errors
    /// [`NotAWalk`] naming the first consecutive pair that is not an edge.
    ///
    /// # Complexity
    /// O(n (log d + g / 32)) for a walk of `n` vertices of degree at most `d`.
    pub fn walk_class(&self, walk: &[u32]) -> Result<Vec<u64>, NotAWalk> {
        let mut class = self.zero.clone();
        let n = walk.len();
        for i in 0..n {
            let (from, to) = (walk[i], walk[(i + 1) % n]);
            let e = self.edge_id(from, to).ok_or(NotAWalk {
                position: i,
                from,
                to,
            })?;
            xor_into(&mut class, self.class_of(e));
        }
        Ok(class)
    }

    /// The fundamental cycles `b_0 .. b_{2g-1}` as closed vertex walks: `b_k` is left-over
    /// edge `k`, `(u, v)` with `u < v`, closed by the tree paths from `u` and `v` to their
    /// lowest common ancestor; it starts at `u`, follows the tree up and down to `v` and
    /// returns to `u` through the left-over edge. Each is a simple cycle of class `e_k`.
    ///
    /// # Complexity
    /// O(g D) for a tree of depth `D`.
    pub fn basis_cycles(&self) -> Vec<Vec<u32>> {
        self.leftover
            .iter()
            .map(|&e| {
                let [a, b] = self.edges[e as usize];
                self.tree_path(a, b)
            })
            .collect()
    }

    /// The path in T from `u` to `v` (both included), through their lowest common
    /// ancestor; `u` and `v` must be in the same component.
    fn tree_path(&self, mut u: u32, mut v: u32) -> Vec<u32> {
        let (mut up, mut down) = (vec![u], vec![v]);
        while u != v {
            if self.depth[u as usize] >= self.depth[v as usize] {
                u = self.parent[u as usize];
                up.push(u);
            } else {
                v = self.parent[v as usize];
                down.push(v);
            }
        }
        // `up` and `down` both end at the common ancestor.
        down.pop();
        up.extend(down.into_iter().rev());
        up
    }

    /// The two faces of edge `e`, the smaller first.
    pub(crate) fn edge_faces(&self, e: usize) -> [u32; 2] {
        self.edge_faces[e]
    }
}

/// The edges of a closed surface and their incidences, the ground every later step of the
/// construction (both trees, the peeling, the queries) walks on.
struct EdgeTable {
    /// Edges as `[lo, hi]`, sorted.
    edges: Array<[u32; 2]>,
    /// The two faces of each edge, the smaller first.
    edge_faces: Array<[u32; 2]>,
    /// The edge of side `k` (corners `k`, `k + 1`) of each face.
    face_edges: Array<[u32; 3]>,
}

impl EdgeTable {
    /// Numbers the edges by their sorted vertex pair, so that the numbering, and with it every
    /// tree built on it, depends only on the triangles.
    ///
    /// # Panics
    /// On a triangle out of range or degenerate, and on an edge not on exactly two triangles.
    fn new_in(store: &Store, nv: usize, triangles: &[[u32; 3]]) -> EdgeTable {
        let nf = triangles.len();
        // Half-edges keyed by their vertex pair: a sort groups the two sides of each edge.
        let mut half: Array<[u64; 2]> = store.zeroed(3 * nf);
        half.par_chunks_mut(3)
            .zip(triangles.par_iter())
            .enumerate()
            .for_each(|(f, (out, t))| {
                assert!(
                    t.iter().all(|&v| (v as usize) < nv),
                    "annotation: triangle {f} {t:?} has a vertex out of range"
                );
                assert!(
                    t[0] != t[1] && t[1] != t[2] && t[0] != t[2],
                    "annotation: triangle {f} {t:?} is degenerate"
                );
                for k in 0..3 {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    let (lo, hi) = (a.min(b), a.max(b));
                    out[k] = [((lo as u64) << 32) | hi as u64, (f * 3 + k) as u64];
                }
            });
        half.par_sort_unstable();
        let ne = half.len() / 2;
        let mut edges: Array<[u32; 2]> = store.with_capacity(ne);
        let mut edge_faces: Array<[u32; 2]> = store.with_capacity(ne);
        let mut face_edges: Array<[u32; 3]> = store.filled(nf, [NONE; 3]);
        let mut i = 0;
        while i < half.len() {
            let key = half[i][0];
            let mut j = i + 1;
            while j < half.len() && half[j][0] == key {
                j += 1;
            }
            let (lo, hi) = ((key >> 32) as u32, key as u32);
            assert!(
                j - i == 2,
                "annotation: edge ({lo}, {hi}) lies on {} triangles, not 2",
                j - i
            );
            let e = edges.len() as u32;
            edges.push([lo, hi]);
            let (f0, f1) = ((half[i][1] / 3) as u32, (half[i + 1][1] / 3) as u32);
            edge_faces.push([f0, f1]);
            face_edges[f0 as usize][(half[i][1] % 3) as usize] = e;
            face_edges[f1 as usize][(half[i + 1][1] % 3) as usize] = e;
            i = j;
        }
        EdgeTable {
            edges,
            edge_faces,
            face_edges,
        }
    }
}

/// The `(neighbour, edge)` lists of every vertex, as `(adj_start, adj)`: the breadth-first
/// search of T and the walk queries need a vertex's edges without a search of the table.
///
/// Edges come sorted by (lo, hi), so every list is filled in increasing order of neighbour
/// (first the smaller neighbours, as `hi`, then the larger), which makes T depend only on the
/// triangles.
fn adjacency(store: &Store, nv: usize, edges: &[[u32; 2]]) -> (Array<u32>, Array<[u32; 2]>) {
    let mut adj_start: Array<u32> = store.zeroed(nv + 1);
    for &[a, b] in edges.iter() {
        adj_start[a as usize + 1] += 1;
        adj_start[b as usize + 1] += 1;
    }
    for v in 0..nv {
        adj_start[v + 1] += adj_start[v];
    }
    let mut fill: Array<u32> = store.from_fn(nv, |v| adj_start[v]);
    let mut adj: Array<[u32; 2]> = store.zeroed(2 * edges.len());
    for (e, &[a, b]) in edges.iter().enumerate() {
        adj[fill[a as usize] as usize] = [b, e as u32];
        fill[a as usize] += 1;
        adj[fill[b as usize] as usize] = [a, e as u32];
        fill[b as usize] += 1;
    }
    (adj_start, adj)
}

/// T, the breadth-first spanning forest of the vertex graph: its paths close the basis cycles,
/// and its edges are the ones annotated zero.
struct VertexTree {
    /// Parent of each vertex (`NONE` for roots and unused vertices).
    parent: Array<u32>,
    /// Depth of each vertex below its root.
    depth: Array<u32>,
    /// 1 for the edges of T.
    in_tree: Array<u8>,
}

impl VertexTree {
    /// One search per component, from its smallest vertex; vertices on no edge are skipped.
    fn new_in(store: &Store, adj_start: &[u32], adj: &[[u32; 2]], ne: usize) -> VertexTree {
        let nv = adj_start.len() - 1;
        let mut parent: Array<u32> = store.filled(nv, NONE);
        let mut depth: Array<u32> = store.zeroed(nv);
        let mut seen: Array<u8> = store.zeroed(nv);
        let mut in_tree: Array<u8> = store.zeroed(ne);
        let mut queue: Array<u32> = store.with_capacity(nv);
        for root in 0..nv {
            if seen[root] != 0 || adj_start[root] == adj_start[root + 1] {
                continue;
            }
            seen[root] = 1;
            queue.clear();
            queue.push(root as u32);
            let mut head = 0;
            while head < queue.len() {
                let v = queue[head] as usize;
                head += 1;
                for &[w, e] in &adj[adj_start[v] as usize..adj_start[v + 1] as usize] {
                    if seen[w as usize] == 0 {
                        seen[w as usize] = 1;
                        parent[w as usize] = v as u32;
                        depth[w as usize] = depth[v] + 1;
                        in_tree[e as usize] = 1;
                        queue.push(w);
                    }
                }
            }
        }
        VertexTree {
            parent,
            depth,
            in_tree,
        }
    }
}

/// C, the breadth-first spanning forest of the dual graph through edges not in T: the edges it
/// leaves over are the 2g generators, and its shape is the order of the peeling.
struct DualTree {
    /// The faces in the order the search reached them: a face comes after its parent.
    order: Array<u32>,
    /// The edge from each face to its parent face in C (`NONE` for roots).
    up_edge: Array<u32>,
    /// 1 for the edges of C.
    in_cotree: Array<u8>,
}

impl DualTree {
    /// One search per component of the dual graph, from its smallest face, through each
    /// face's sides in order.
    fn new_in(
        store: &Store,
        face_edges: &[[u32; 3]],
        edge_faces: &[[u32; 2]],
        in_tree: &[u8],
    ) -> DualTree {
        let nf = face_edges.len();
        let mut face_seen: Array<u8> = store.zeroed(nf);
        let mut up_edge: Array<u32> = store.filled(nf, NONE);
        let mut in_cotree: Array<u8> = store.zeroed(in_tree.len());
        let mut order: Array<u32> = store.with_capacity(nf);
        for root in 0..nf {
            if face_seen[root] != 0 {
                continue;
            }
            face_seen[root] = 1;
            let start = order.len();
            order.push(root as u32);
            let mut head = start;
            while head < order.len() {
                let f = order[head] as usize;
                head += 1;
                for &e in &face_edges[f] {
                    if in_tree[e as usize] != 0 {
                        continue;
                    }
                    let [a, b] = edge_faces[e as usize];
                    let g = if a as usize == f { b } else { a };
                    if face_seen[g as usize] == 0 {
                        face_seen[g as usize] = 1;
                        up_edge[g as usize] = e;
                        in_cotree[e as usize] = 1;
                        order.push(g);
                    }
                }
            }
        }
        DualTree {
            order,
            up_edge,
            in_cotree,
        }
    }
}

/// A table row for every edge not in T (`slot`, `NONE` for tree edges, which are zero), with
/// the unit vector `e_k` on left-over edge `k` and zero elsewhere: the start of the peeling.
fn unit_rows(
    store: &Store,
    in_tree: &[u8],
    leftover: &[u32],
    words: usize,
) -> (Array<u32>, Array<u64>) {
    let ne = in_tree.len();
    let mut slot: Array<u32> = store.filled(ne, NONE);
    let mut rows = 0u32;
    for e in 0..ne {
        if in_tree[e] == 0 {
            slot[e] = rows;
            rows += 1;
        }
    }
    let mut table: Array<u64> = store.zeroed(rows as usize * words);
    for (k, &e) in leftover.iter().enumerate() {
        table[slot[e as usize] as usize * words + k / 64] |= 1 << (k % 64);
    }
    (slot, table)
}

/// Fills the rows of C's edges by peeling C from its leaves: a face's three annotations XOR
/// to zero, so the edge to its parent is the XOR of its two others, known once the face's
/// subtree is done (a face comes after its parent in `order`).
fn peel_cotree(
    mut table: Array<u64>,
    slot: &[u32],
    words: usize,
    face_edges: &[[u32; 3]],
    order: &[u32],
    up_edge: &[u32],
) -> Array<u64> {
    for &f in order.iter().rev() {
        let up = up_edge[f as usize];
        if up == NONE {
            continue;
        }
        let target = slot[up as usize] as usize * words;
        let others: Vec<u32> = face_edges[f as usize]
            .iter()
            .copied()
            .filter(|&e| e != up && slot[e as usize] != NONE)
            .map(|e| slot[e as usize])
            .collect();
        for w in 0..words {
            let mut x = 0;
            for &r in &others {
                x ^= table[r as usize * words + w];
            }
            table[target + w] = x;
        }
    }
    table
}

/// Drops the zero rows of `table` and renumbers `slot` to match: only the edges that a dual
/// cycle crosses have a non-zero annotation (a few per cent of them on fine meshes), so the
/// compact table is what the queries keep.
fn keep_nonzero_rows(
    store: &Store,
    mut table: Array<u64>,
    slot: &mut [u32],
    words: usize,
) -> Array<u64> {
    let mut nonzero = 0u32;
    for s in slot.iter_mut() {
        let r = *s;
        if r == NONE {
            continue;
        }
        let row = r as usize * words..(r as usize + 1) * words;
        if table[row.clone()].iter().all(|&x| x == 0) {
            *s = NONE;
        } else {
            let to = nonzero as usize * words;
            table.copy_within(row, to);
            *s = nonzero;
            nonzero += 1;
        }
    }
    let mut t = store.with_capacity(nonzero as usize * words);
    t.extend_from_slice(&table[..nonzero as usize * words]);
    t
}

/// The annotations of an [`Annotation`] as plain slices.
#[derive(Debug, Clone, Copy)]
pub struct AnnotationView<'a> {
    words: usize,
    slot: &'a [u32],
    table: &'a [u64],
    zero: &'a [u64],
}

impl<'a> AnnotationView<'a> {
    /// The row of edge `e`'s annotation, as [`Annotation::row`].
    #[inline]
    pub fn row(&self, e: usize) -> Option<usize> {
        match self.slot[e] {
            NONE => None,
            r => Some(r as usize),
        }
    }

    /// The annotation of edge `e`, as [`Annotation::class_of`].
    #[inline]
    pub fn class_of(&self, e: usize) -> &'a [u64] {
        match self.slot[e] {
            NONE => self.zero,
            r => &self.table[r as usize * self.words..(r as usize + 1) * self.words],
        }
    }
}

/// `acc ^= x`, word by word.
pub(crate) fn xor_into(acc: &mut [u64], x: &[u64]) {
    for (a, b) in acc.iter_mut().zip(x) {
        *a ^= b;
    }
}

/// True when every bit is zero.
pub(crate) fn is_zero(x: &[u64]) -> bool {
    x.iter().all(|&w| w == 0)
}

/// The rank over Z2 of a set of bit vectors of equal length (Gaussian elimination).
pub(crate) fn rank(vectors: &[Vec<u64>]) -> usize {
    // Rows reduced so far, each with the index of its leading bit.
    let mut basis: Vec<(usize, Vec<u64>)> = Vec::new();
    for v in vectors {
        let mut x = v.clone();
        for (lead, row) in &basis {
            if x[lead / 64] >> (lead % 64) & 1 == 1 {
                xor_into(&mut x, row);
            }
        }
        if let Some(lead) = lowest_bit(&x) {
            // Keep the basis reduced at the new lead so later pivots stay independent.
            for (_, row) in basis.iter_mut() {
                if row[lead / 64] >> (lead % 64) & 1 == 1 {
                    xor_into(row, &x);
                }
            }
            basis.push((lead, x));
        }
    }
    basis.len()
}

/// A basis of the combinations that sum to zero: the bit vectors `x` (bit `j` for
/// `rows[j]`) with `XOR of rows[j] over the bits of x = 0`, each of `ceil(rows.len() / 64)`
/// words, in a fixed order (Gaussian elimination in row order).
pub(crate) fn kernel(rows: &[Vec<u64>]) -> Vec<Vec<u64>> {
    let words = rows.len().div_ceil(64);
    // Reduced rows: (leading bit, value, combination of input rows that gives it).
    let mut basis: Vec<(usize, Vec<u64>, Vec<u64>)> = Vec::new();
    let mut out = Vec::new();
    for (j, r) in rows.iter().enumerate() {
        let mut x = r.clone();
        let mut c = vec![0u64; words];
        c[j / 64] |= 1 << (j % 64);
        for (lead, row, comb) in &basis {
            if x[lead / 64] >> (lead % 64) & 1 == 1 {
                xor_into(&mut x, row);
                xor_into(&mut c, comb);
            }
        }
        match lowest_bit(&x) {
            None => out.push(c),
            Some(lead) => {
                for (_, row, comb) in basis.iter_mut() {
                    if row[lead / 64] >> (lead % 64) & 1 == 1 {
                        xor_into(row, &x);
                        xor_into(comb, &c);
                    }
                }
                basis.push((lead, x, c));
            }
        }
    }
    out
}

fn lowest_bit(x: &[u64]) -> Option<usize> {
    x.iter()
        .enumerate()
        .find(|(_, &w)| w != 0)
        .map(|(i, w)| i * 64 + w.trailing_zeros() as usize)
}

#[cfg(test)]
mod tests {
    use super::*;
    use hantun_gen::{GridParams, Shape, TorusParams};

    fn bit(x: &[u64], k: usize) -> bool {
        x[k / 64] >> (k % 64) & 1 == 1
    }

    fn unit(words: usize, k: usize) -> Vec<u64> {
        let mut v = vec![0; words];
        v[k / 64] |= 1 << (k % 64);
        v
    }

    fn check_shape(name: &str, s: &Shape) -> Annotation {
        let a = Annotation::new(s.positions.len(), &s.faces);
        assert_eq!(a.genus(), s.genus as usize, "{name}: genus");
        let basis = a.basis_cycles();
        assert_eq!(basis.len(), 2 * a.genus(), "{name}");
        for (k, b) in basis.iter().enumerate() {
            let c = a.walk_class(b).unwrap();
            assert_eq!(c, unit(a.words(), k), "{name}: basis cycle {k}");
            let mut sorted = b.clone();
            sorted.sort_unstable();
            sorted.dedup();
            assert_eq!(sorted.len(), b.len(), "{name}: basis cycle {k} is simple");
            // The cycle followed twice is null.
            let twice: Vec<u32> = b.iter().chain(b.iter()).copied().collect();
            assert!(is_zero(&a.walk_class(&twice).unwrap()), "{name}");
        }
        // Every face boundary is null.
        for t in &s.faces {
            assert!(is_zero(&a.walk_class(t).unwrap()), "{name}: face {t:?}");
        }
        // Classes add: b_0 + b_1 walked as one closed walk through a tree path.
        if basis.len() >= 2 {
            let (b0, b1) = (&basis[0], &basis[1]);
            let path = a.tree_path(b0[0], b1[0]);
            let mut walk = b0.clone();
            walk.push(b0[0]);
            walk.extend(&path[1..]);
            walk.extend(&b1[1..]);
            walk.push(b1[0]);
            walk.extend(path.iter().rev().skip(1).take(path.len().saturating_sub(2)));
            let mut want = unit(a.words(), 0);
            xor_into(&mut want, &unit(a.words(), 1));
            assert_eq!(a.walk_class(&dedup_stutter(walk)).unwrap(), want, "{name}");
        }
        a
    }

    /// Removes consecutive repeats (a walk that stays put is not a walk).
    fn dedup_stutter(mut w: Vec<u32>) -> Vec<u32> {
        w.dedup();
        while w.len() > 1 && w.first() == w.last() {
            w.pop();
        }
        w
    }

    #[test]
    fn torus_rings_have_distinct_nonzero_classes() {
        let p = TorusParams {
            nu: 12,
            nv: 8,
            ..TorusParams::default()
        };
        let s = hantun_gen::torus(&p);
        let a = check_shape("torus", &s);
        let (nu, nv) = (p.nu, p.nv);
        // Vertex (i, j) is i * nv + j: ring i is a meridian, j fixed a longitude.
        let meridian = |i: u32| (0..nv).map(|j| i * nv + j).collect::<Vec<_>>();
        let longitude = |j: u32| (0..nu).map(|i| i * nv + j).collect::<Vec<_>>();
        let m: Vec<Vec<u64>> = (0..nu)
            .map(|i| a.walk_class(&meridian(i)).unwrap())
            .collect();
        let l: Vec<Vec<u64>> = (0..nv)
            .map(|j| a.walk_class(&longitude(j)).unwrap())
            .collect();
        assert!(!is_zero(&m[0]) && !is_zero(&l[0]));
        assert_ne!(m[0], l[0]);
        // All meridians are homologous, and all longitudes.
        assert!(m.iter().all(|c| *c == m[0]));
        assert!(l.iter().all(|c| *c == l[0]));
        assert_eq!(rank(&[m[0].clone(), l[0].clone()]), 2);
        let mut both = m[0].clone();
        xor_into(&mut both, &l[0]);
        assert!(!is_zero(&both));
        // Reversal does not change a class over Z2.
        let mut rev = meridian(3);
        rev.reverse();
        assert_eq!(a.walk_class(&rev).unwrap(), m[0]);
    }

    #[test]
    fn plates_and_lattices() {
        for (name, p) in [
            ("plate 1x1", GridParams::plate(1, 1)),
            ("plate 2x1", GridParams::plate(2, 1)),
            ("plate 3x2", GridParams::plate(3, 2)),
            ("lattice 1x1x1", GridParams::lattice(1, 1, 1)),
            ("lattice 2x2x1", GridParams::lattice(2, 2, 1)),
        ] {
            let s = if p.c > 0 {
                hantun_gen::lattice(&p)
            } else {
                hantun_gen::plate(&p)
            };
            check_shape(name, &s);
        }
        // Over 64 bits: several words per class.
        let s = hantun_gen::lattice(&GridParams::lattice(2, 2, 2));
        let a = check_shape("lattice 2x2x2", &s);
        assert_eq!(a.genus(), 28);
        assert_eq!(a.words(), 1);
        let s = hantun_gen::lattice(&GridParams::lattice(3, 2, 2));
        let a = check_shape("lattice 3x2x2", &s);
        assert!(a.words() >= 2, "{}", a.genus());
        let basis = a.basis_cycles();
        let last = 2 * a.genus() - 1;
        assert!(bit(&a.walk_class(&basis[last]).unwrap(), last));
    }

    #[test]
    fn edges_and_errors() {
        // A tetrahedron, orientation mixed on purpose: genus 0, no bits.
        let t = [[0, 1, 2], [0, 1, 3], [1, 2, 3], [0, 2, 3]];
        let a = Annotation::new(4, &t);
        assert_eq!((a.genus(), a.words(), a.edge_count()), (0, 0, 6));
        assert!(a.basis_cycles().is_empty());
        assert_eq!(a.edge_class(2, 1), Some(&[][..]));
        assert_eq!(a.edge_id(1, 2), a.edge_id(2, 1));
        assert_eq!(a.edge_class(0, 0), None);
        assert_eq!(a.edge_class(0, 9), None);
        assert_eq!(a.edge_class(9, 0), None);
        assert_eq!(a.walk_class(&[]), Ok(vec![]));
        assert_eq!(
            a.walk_class(&[0]),
            Err(NotAWalk {
                position: 0,
                from: 0,
                to: 0
            })
        );
        assert_eq!(a.walk_class(&[0, 1, 2, 3]), Ok(vec![]));
        let e = a.walk_class(&[0, 1, 7]).unwrap_err();
        assert_eq!((e.position, e.from, e.to), (1, 1, 7));
        assert!(e.to_string().contains("not joined"));
    }

    #[test]
    fn two_components_and_unused_vertices() {
        // Two tori side by side, vertex 0 unused: genus adds up, classes stay separate.
        let s = hantun_gen::torus(&TorusParams {
            nu: 6,
            nv: 5,
            ..TorusParams::default()
        });
        let n = s.positions.len() as u32;
        let mut faces: Vec<[u32; 3]> = s.faces.iter().map(|t| t.map(|v| v + 1)).collect();
        faces.extend(s.faces.iter().map(|t| t.map(|v| v + 1 + n)));
        let a = Annotation::new(2 * n as usize + 1, &faces);
        assert_eq!(a.genus(), 2);
        let ring = |off: u32| (0..5).map(|j| off + j).collect::<Vec<u32>>();
        let (c0, c1) = (
            a.walk_class(&ring(1)).unwrap(),
            a.walk_class(&ring(1 + n)).unwrap(),
        );
        assert!(!is_zero(&c0) && !is_zero(&c1) && c0 != c1);
        for (k, b) in a.basis_cycles().iter().enumerate() {
            assert_eq!(a.walk_class(b).unwrap(), unit(1, k));
        }
    }

    #[test]
    fn rank_of_bit_vectors() {
        let v = |x: u64| vec![x, 0];
        assert_eq!(rank(&[]), 0);
        assert_eq!(rank(&[v(0)]), 0);
        assert_eq!(rank(&[v(1), v(2), v(3)]), 2);
        assert_eq!(rank(&[v(3), v(5), v(6)]), 2);
        assert_eq!(rank(&[v(3), v(5), v(7)]), 3);
        assert_eq!(rank(&[vec![0, 1], vec![1, 1], vec![1, 0]]), 2);
    }

    #[test]
    fn kernel_of_bit_vectors() {
        let rows: Vec<Vec<u64>> = [3u64, 5, 6, 0, 1].iter().map(|&x| vec![x]).collect();
        let k = kernel(&rows);
        // 3 ^ 5 ^ 6 = 0 and row 3 is zero: two independent relations.
        assert_eq!(k.len(), 2);
        for x in &k {
            let mut sum = vec![0u64];
            for (j, r) in rows.iter().enumerate() {
                if x[0] >> j & 1 == 1 {
                    xor_into(&mut sum, r);
                }
            }
            assert!(is_zero(&sum) && !is_zero(x));
        }
        assert_eq!(rank(&k), 2);
        assert!(kernel(&[vec![1], vec![2]]).is_empty());
    }

    #[test]
    #[should_panic(expected = "lies on 1 triangles")]
    fn open_surface_panics() {
        Annotation::new(3, &[[0, 1, 2]]);
    }
}
