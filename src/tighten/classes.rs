//! Edge annotations on the rotation system's half-edges: what tightening needs of
//! [`crate::annotation`], in a few bytes per vertex.
//!
//! The construction is the tree-cotree of [`crate::annotation`] (a breadth-first spanning
//! tree T of the vertices, a breadth-first spanning tree C of the faces avoiding T, and the
//! 2g left-over edges `k` with unit classes `e_k`), with one change that saves the edge
//! table: the class of an edge of C is not peeled from the leaves but read off the dual
//! paths. Summing the face relations (the three classes of a face XOR to zero) over the
//! subtree of C below an edge `e` of C gives `e`'s class as the sum of the `e_k` whose
//! edge `k` has exactly one face in that subtree, that is, whose dual cycle (the path in C
//! between the two faces of `k`, closed by `k`) runs through `e`. So every left-over edge
//! walks its two faces up C to their common ancestor and sets its bit on the edges it
//! crosses; the other edges of C and those of T are zero. The cocycle is the one peeling
//! would give: it is the same sum.
//!
//! Edges are named by their half-edges (both directions carry the class); the few edges with
//! a non-zero class (those the dual cycles cross: a few per cent of all edges on fine
//! meshes) are marked in a bitmap over the half-edges with a rank directory, so that the
//! class of a half-edge is a bit test, a popcount and one lookup. Faces are named by the
//! rank of their corner at their smallest vertex, in a second such bitmap.
//!
//! # Memory
//! Kept: 1/4 byte per half-edge for the bitmap and its ranks, 4 bytes per half-edge with a
//! non-zero class, `8 * ceil(2g / 64)` bytes per distinct non-zero class. While built:
//! 8 bytes per face, the breadth-first front, and a list of the dual paths' edges (8 bytes
//! per step).

use crate::storage::Array;
use crate::topology::surface::Surface;

const NONE: u32 = u32::MAX;

/// A set of half-edges with ranks: `rank(h)` is the number of members below `h`.
#[derive(Debug, Clone)]
struct RankedBits {
    bits: Vec<u64>,
    /// Members before each word.
    before: Vec<u32>,
}

impl RankedBits {
    fn new(len: usize) -> Self {
        RankedBits {
            bits: vec![0; len.div_ceil(64)],
            before: Vec::new(),
        }
    }
    fn set(&mut self, i: u32) {
        self.bits[i as usize / 64] |= 1 << (i % 64);
    }
    #[inline]
    fn contains(&self, i: u32) -> bool {
        self.bits[i as usize / 64] >> (i % 64) & 1 == 1
    }
    /// Fills the rank directory once every member is set.
    fn seal(&mut self) {
        let mut n = 0u32;
        self.before = self
            .bits
            .iter()
            .map(|w| {
                let b = n;
                n += w.count_ones();
                b
            })
            .collect();
    }
    #[inline]
    fn rank(&self, i: u32) -> u32 {
        let (w, b) = (i as usize / 64, i % 64);
        self.before[w] + (self.bits[w] & ((1u64 << b) - 1)).count_ones()
    }
}

/// The Z2 homology classes of the edges of one [`Surface`], by half-edge: the class of a
/// cycle is the XOR of its edges' classes, zero iff it is null-homologous.
#[derive(Debug, Clone)]
pub struct Classes {
    genus: usize,
    words: usize,
    /// Half-edges whose edge has a non-zero class (both directions).
    nonzero: RankedBits,
    /// The table row of each member of `nonzero`, by rank.
    row: Array<u32>,
    /// `words` words per row.
    table: Array<u64>,
    zero: Vec<u64>,
}

/// The half-edge from `y` to `x` (`x` a neighbour of `y`).
#[inline]
fn find(s: &Surface, y: u32, x: u32) -> u32 {
    let r = s.half_edges(y);
    r.start
        + s.link[r.start as usize..r.end as usize]
            .iter()
            .position(|&z| z == x)
            .expect("a neighbour's ring holds the vertex") as u32
}

/// The half-edge after `h` (leaving `v`) counter-clockwise around `v`.
#[inline]
fn next(s: &Surface, v: u32, h: u32) -> u32 {
    if h + 1 == s.link_start[v as usize + 1] {
        s.link_start[v as usize]
    } else {
        h + 1
    }
}

/// The source of half-edge `h`.
fn source(s: &Surface, h: u32) -> u32 {
    (s.link_start.partition_point(|&x| x <= h) - 1) as u32
}

/// The face left of half-edge `h` leaving `v`: its id and its corner at its smallest
/// vertex (the half-edge, and that vertex).
fn corner_of(s: &Surface, v: u32, h: u32) -> (u32, u32) {
    let link: &[u32] = &s.link;
    let (w, u) = (link[h as usize], link[next(s, v, h) as usize]);
    if v < w && v < u {
        (h, v)
    } else if w < u {
        (find(s, w, u), w)
    } else {
        (find(s, u, v), u)
    }
}

/// Every face's corner at its smallest vertex: faces are named by their rank here.
fn face_corners(s: &Surface) -> RankedBits {
    let mut corners = RankedBits::new(s.link.len());
    for v in 0..s.vertex_count() as u32 {
        for h in s.half_edges(v) {
            let (c, _) = corner_of(s, v, h);
            if c == h {
                corners.set(h);
            }
        }
    }
    corners.seal();
    corners
}

/// T: breadth-first spanning forest of the vertices, both directions of its edges.
fn vertex_tree(s: &Surface) -> RankedBits {
    let nv = s.vertex_count();
    let link: &[u32] = &s.link;
    let mut in_tree = RankedBits::new(link.len());
    let mut seen = vec![0u64; nv.div_ceil(64)];
    let mut queue: Array<u32> = s.store().with_capacity(nv);
    for root in 0..nv as u32 {
        if seen[root as usize / 64] >> (root % 64) & 1 == 1 {
            continue;
        }
        seen[root as usize / 64] |= 1 << (root % 64);
        queue.clear();
        queue.push(root);
        let mut head = 0;
        while head < queue.len() {
            let v = queue[head];
            head += 1;
            for h in s.half_edges(v) {
                let w = link[h as usize];
                if seen[w as usize / 64] >> (w % 64) & 1 == 0 {
                    seen[w as usize / 64] |= 1 << (w % 64);
                    in_tree.set(h);
                    in_tree.set(find(s, w, v));
                    queue.push(w);
                }
            }
        }
    }
    in_tree
}

/// C, the breadth-first spanning forest of the faces avoiding T.
struct Cotree {
    /// Per face: its parent face (itself for a root).
    parent: Array<u32>,
    /// Per face: the edge to the parent, as its half-edge leaving the smaller end.
    up: Array<u32>,
    /// Both directions of its edges.
    edges: RankedBits,
}

/// Builds C. No depths: the dual paths meet where a walk from one face finds the other's
/// path to the root marked (4 bytes a face less).
fn face_cotree(s: &Surface, corners: &RankedBits, in_tree: &RankedBits) -> Cotree {
    let store = s.store();
    let nf = s.face_count();
    let link: &[u32] = &s.link;
    let mut parent: Array<u32> = store.filled(nf, NONE);
    let mut up: Array<u32> = store.filled(nf, NONE);
    let mut in_cotree = RankedBits::new(link.len());
    // Each queued face as its corner (half-edge, vertex); a FIFO holds only the
    // breadth-first front, not every face (8 bytes a face).
    let mut queue: std::collections::VecDeque<[u32; 2]> = Default::default();
    for a in 0..s.vertex_count() as u32 {
        for hc in s.half_edges(a) {
            if !corners.contains(hc) || parent[corners.rank(hc) as usize] != NONE {
                continue;
            }
            parent[corners.rank(hc) as usize] = corners.rank(hc);
            queue.push_back([hc, a]);
            while let Some([hc, a]) = queue.pop_front() {
                let f = corners.rank(hc);
                let (b, c) = (link[hc as usize], link[next(s, a, hc) as usize]);
                for (x, y) in [(a, b), (b, c), (c, a)] {
                    let side = if x == a { hc } else { find(s, x, y) };
                    if in_tree.contains(side) {
                        continue;
                    }
                    let back = find(s, y, x);
                    let (gc, ga) = corner_of(s, y, back);
                    let g = corners.rank(gc) as usize;
                    if parent[g] == NONE {
                        parent[g] = f;
                        up[g] = if x < y { side } else { back };
                        in_cotree.set(side);
                        in_cotree.set(back);
                        queue.push_back([gc, ga]);
                    }
                }
            }
        }
    }
    Cotree {
        parent,
        up,
        edges: in_cotree,
    }
}

/// The edges in neither T nor C, as (half-edge from the smaller end, that end), in
/// half-edge order.
fn leftover_edges(s: &Surface, in_tree: &RankedBits, in_cotree: &RankedBits) -> Vec<(u32, u32)> {
    let link: &[u32] = &s.link;
    let mut leftover = Vec::new();
    for v in 0..s.vertex_count() as u32 {
        for h in s.half_edges(v) {
            if v < link[h as usize] && !in_tree.contains(h) && !in_cotree.contains(h) {
                leftover.push((h, v));
            }
        }
    }
    leftover
}

/// (edge, bit) for every left-over edge and every edge of its dual path: the tree paths from
/// its two faces up to where they meet (the same faces of C are in one tree: the surface is
/// connected through the faces); sorted.
fn dual_path_marks(
    s: &Surface,
    corners: &RankedBits,
    cotree: Cotree,
    leftover: &[(u32, u32)],
) -> Vec<(u32, u32)> {
    let link: &[u32] = &s.link;
    let Cotree { parent, up, edges } = cotree;
    drop(edges);
    let mut marks: Vec<(u32, u32)> = Vec::new();
    let mut on_path = vec![0u64; s.face_count().div_ceil(64)];
    let marked = |m: &[u64], f: u32| m[f as usize / 64] >> (f % 64) & 1 == 1;
    // Marks (or, done again, unmarks) the path from `f` to its root.
    let flip_to_root = |m: &mut [u64], mut f: u32| loop {
        m[f as usize / 64] ^= 1 << (f % 64);
        if parent[f as usize] == f {
            break;
        }
        f = parent[f as usize];
    };
    for (k, &(h, v)) in leftover.iter().enumerate() {
        let k = k as u32;
        marks.push((h, k));
        let w = link[h as usize];
        let (c1, _) = corner_of(s, v, h);
        let (c2, _) = corner_of(s, w, find(s, w, v));
        let (f1, f2) = (corners.rank(c1), corners.rank(c2));
        // Mark f1's path to its root, walk f2's up to the first marked face (where they
        // meet), then f1's up to it; unmark.
        flip_to_root(&mut on_path, f1);
        let mut meet = f2;
        while !marked(&on_path, meet) {
            assert!(
                parent[meet as usize] != meet,
                "classes: the faces of a left-over edge are in two trees of C"
            );
            marks.push((up[meet as usize], k));
            meet = parent[meet as usize];
        }
        let mut f = f1;
        while f != meet {
            marks.push((up[f as usize], k));
            f = parent[f as usize];
        }
        flip_to_root(&mut on_path, f1);
    }
    marks.sort_unstable();
    marks
}

/// The class table from the sorted marks: one row per distinct non-zero class, in order of
/// the first half-edge that has it, the half-edges with a non-zero class, and each one's
/// row. Edges along a trunk of C that the same dual paths cross share their class, so the
/// distinct classes are far fewer than the edges that carry one (on the 1M-triangle
/// genus-176 lattice, 1,040 rows for 56,056 edges: 50 KB instead of 2.7 MB, and as much
/// again in tightening's projected rows).
fn rows(s: &Surface, marks: Vec<(u32, u32)>, words: usize) -> (Array<u64>, RankedBits, Array<u32>) {
    let store = s.store();
    let link: &[u32] = &s.link;
    let mut table: Array<u64> = store.with_capacity(0);
    let mut distinct: std::collections::HashMap<Vec<u64>, u32> = Default::default();
    let mut owners: Vec<(u32, u32)> = Vec::new(); // (half-edge, row), both directions
    for group in marks.chunk_by(|a, b| a.0 == b.0) {
        let mut x = vec![0u64; words];
        for &(_, k) in group {
            x[k as usize / 64] ^= 1 << (k % 64);
        }
        if x.iter().all(|&w| w == 0) {
            continue;
        }
        let next = (table.len() / words) as u32;
        let r = *distinct.entry(x).or_insert_with_key(|x| {
            table.extend_from_slice(x);
            next
        });
        let h = group[0].0;
        let v = source(s, h);
        owners.push((h, r));
        owners.push((find(s, link[h as usize], v), r));
    }
    drop(marks);
    drop(distinct);
    owners.sort_unstable();
    let mut nonzero = RankedBits::new(link.len());
    for &(h, _) in &owners {
        nonzero.set(h);
    }
    nonzero.seal();
    let row: Array<u32> = store.collect(owners.iter().map(|&(_, r)| r));
    (table, nonzero, row)
}

impl Classes {
    /// The same classes on a copy of the surface whose half-edges are renumbered: `old`
    /// yields the old half-edge of each new half-edge in order, `half_edges` of them.
    pub(crate) fn renumbered(&self, half_edges: usize, old: impl Iterator<Item = u32>) -> Classes {
        let mut nonzero = RankedBits::new(half_edges);
        let mut rows = Vec::new();
        for (h, o) in old.enumerate().take(half_edges) {
            if let Some(r) = self.row(o) {
                nonzero.set(h as u32);
                rows.push(r as u32);
            }
        }
        nonzero.seal();
        Classes {
            genus: self.genus,
            words: self.words,
            nonzero,
            row: self.row.store().from_vec(rows),
            table: self.table.clone(),
            zero: self.zero.clone(),
        }
    }

    /// The classes of the edges of `s`, with its arrays from `s`'s store.
    ///
    /// # Panics
    /// If the number of left-over edges is not twice the genus, or the faces are not one
    /// tree of C (not a connected closed orientable surface; a [`Surface`] always is one).
    pub fn new(s: &Surface) -> Classes {
        let corners = face_corners(s);
        let in_tree = vertex_tree(s);
        let cotree = face_cotree(s, &corners, &in_tree);
        let leftover = leftover_edges(s, &in_tree, &cotree.edges);
        drop(in_tree);
        assert!(
            leftover.len() % 2 == 0 && leftover.len() == 2 * s.genus() as usize,
            "classes: {} left-over edges on a surface of genus {}",
            leftover.len(),
            s.genus()
        );
        let genus = leftover.len() / 2;
        let words = leftover.len().div_ceil(64);
        let marks = dual_path_marks(s, &corners, cotree, &leftover);
        let (table, nonzero, row) = rows(s, marks, words);
        Classes {
            genus,
            words,
            nonzero,
            row,
            table,
            zero: vec![0; words],
        }
    }

    /// The genus; classes have `2 * genus()` bits.
    pub fn genus(&self) -> usize {
        self.genus
    }

    /// The number of `u64` words of every class: `ceil(2 * genus() / 64)`.
    pub fn words(&self) -> usize {
        self.words
    }

    /// The number of distinct non-zero classes (rows of the table; edges share them).
    pub fn nonzero_rows(&self) -> usize {
        self.table.len() / self.words.max(1)
    }

    /// The row of half-edge `h`'s class among the non-zero ones (`None`: zero).
    #[inline]
    pub fn row(&self, h: u32) -> Option<usize> {
        if self.nonzero.contains(h) {
            Some(self.row[self.nonzero.rank(h) as usize] as usize)
        } else {
            None
        }
    }

    /// Row `r` of the table.
    #[inline]
    pub fn row_class(&self, r: usize) -> &[u64] {
        &self.table[r * self.words..(r + 1) * self.words]
    }

    /// The class of half-edge `h`'s edge.
    #[inline]
    pub fn class_of(&self, h: u32) -> &[u64] {
        match self.row(h) {
            None => &self.zero,
            Some(r) => self.row_class(r),
        }
    }

    /// The class of the closed walk `walk` on `s` (the last vertex back to the first), or
    /// `None` when two consecutive vertices are not joined by an edge.
    pub fn walk_class(&self, s: &Surface, walk: &[u32]) -> Option<Vec<u64>> {
        let mut class = self.zero.clone();
        let n = walk.len();
        for i in 0..n {
            let (from, to) = (walk[i], walk[(i + 1) % n]);
            let r = s.half_edges(from);
            let ring = &s.link[r.start as usize..r.end as usize];
            let h = r.start + ring.iter().position(|&z| z == to)? as u32;
            for (a, b) in class.iter_mut().zip(self.class_of(h)) {
                *a ^= b;
            }
        }
        Some(class)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::annotation::{self, Annotation};
    use crate::mesh::Mesh;
    use crate::topology::{components, surface::Surface};
    use hantun_gen::{GridParams, Shape, TorusParams};

    fn surface_of(s: &Shape) -> Surface {
        let mesh = Mesh {
            polygons: s.faces.len() as u64,
            positions: s.positions.clone().into(),
            triangles: s.faces.clone().into(),
        };
        Surface::extract(&mesh, &components(&mesh), 0, "t".as_ref()).unwrap()
    }

    /// The classes agree with the edge-table annotation up to a change of basis: the
    /// fundamental cycles of that annotation (a basis of H1) get independent classes here,
    /// and every face boundary and every cycle's double is null.
    fn check(name: &str, shape: &Shape) {
        let s = surface_of(shape);
        let c = Classes::new(&s);
        let a = Annotation::new(s.vertex_count(), &s.triangles);
        assert_eq!(c.genus(), a.genus(), "{name}");
        assert_eq!(c.genus(), shape.genus as usize, "{name}");
        for t in s.triangles.iter() {
            let x = c.walk_class(&s, t).unwrap();
            assert!(annotation::is_zero(&x), "{name}: face {t:?}");
        }
        let basis = a.basis_cycles();
        let classes: Vec<Vec<u64>> = basis.iter().map(|b| c.walk_class(&s, b).unwrap()).collect();
        assert_eq!(annotation::rank(&classes), 2 * c.genus(), "{name}");
        // Sums: the class of two cycles walked one after the other (through a shared
        // vertex when they meet) is the XOR, in both annotations alike.
        for (i, b) in basis.iter().enumerate().take(6) {
            let twice: Vec<u32> = b.iter().chain(b).copied().collect();
            assert!(annotation::is_zero(&c.walk_class(&s, &twice).unwrap()));
            assert!(!annotation::is_zero(&classes[i]), "{name}: basis cycle {i}");
        }
        // Not a walk.
        assert_eq!(c.walk_class(&s, &[0, 0]), None);
        assert!(c.nonzero_rows() >= 2 * c.genus());
        assert!(c.nonzero_rows() < s.link.len() / 2, "{name}");
    }

    #[test]
    fn classes_are_a_basis_like_the_edge_table_annotation() {
        check(
            "torus",
            &hantun_gen::torus(&TorusParams {
                nu: 12,
                nv: 7,
                ..TorusParams::default()
            }),
        );
        check(
            "lattice 2x2x1",
            &hantun_gen::lattice(&GridParams::lattice(2, 2, 1)),
        );
        // More than 64 bits: several words.
        check(
            "lattice 3x2x2",
            &hantun_gen::lattice(&GridParams::lattice(3, 2, 2)),
        );
    }
}
