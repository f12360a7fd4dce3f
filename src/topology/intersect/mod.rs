//! Self-intersections: pairs of triangles that meet where the mesh's connectivity says they
//! should not.
//!
//! Handle and tunnel loops are defined for an *embedded* surface, one that bounds a solid.
//! A mesh whose triangles pass through each other is only immersed: its "inside" and
//! "outside" are not well defined, and neither are its handles and tunnels. This module finds
//! the pairs of triangles that prove a mesh is not embedded:
//!
//! - two triangles that share no vertex and have a common point;
//! - two triangles that share exactly one vertex and have a common point other than it;
//! - two triangles that share an edge and are folded onto each other (coplanar, on the same
//!   side of the edge), so that they overlap in more than the edge.
//!
//! Triangles that repeat a vertex index (degenerate faces) and duplicate faces (the same
//! three vertices) are left out: `hantun info` counts them on their own. Faces of zero area
//! with three distinct vertices (collinear corners) are counted apart as well; a pair that
//! shares a vertex or an edge with such a face is not tested, because "more than the shared
//! part" has no clean meaning there, while pairs that share nothing are tested as usual.
//!
//! # Exactness
//! Every decision is a sign of an orientation determinant (`orient3d`, and `orient2d` on a
//! coordinate projection for coplanar configurations), computed exactly. Exactness matters
//! because a touching contact (a vertex on another triangle, coplanar faces) is the rule in
//! CAD meshes and voxel surfaces, and a rounded determinant would turn those into false
//! intersections or miss real ones. Two kernels compute the signs (`exact`): when every
//! coordinate is an integer multiple of one power of two and within 2^40 of its steps from
//! zero (most meshes of `f32` coordinates, generated lattices and CAD parts among them),
//! `i128` arithmetic on those integers, exact by its bounds; otherwise Shewchuk's adaptive
//! predicates (the `robust` crate), whose floating-point filter answers the easy cases and
//! expansion arithmetic the rest. The latter was most of the search's time on voxel-like
//! surfaces, where the determinants of flat neighbourhoods are exactly zero and every one
//! went to the expansions. The only assumption is that no product of coordinate
//! differences overflows or underflows `f64` (coordinates between about 1e-100 and 1e100 in
//! magnitude, or zero), which readers' finite coordinates from `f32` files always satisfy.
//!
//! The triangle-triangle test (`geometry`) rests on one fact: two closed triangles meet
//! exactly when an edge of one meets the other, with shortcuts for coplanar pairs; the
//! first version of it is kept as the tests' naive twin.
//!
//! # Search
//! A bounding-volume hierarchy over the triangles: the triangles sorted by the Morton code of
//! their centroid, leaves of [`LEAF`] consecutive triangles, and a balanced binary tree over
//! the leaves in pre-order, so that the tree needs no child pointers. Boxes are `f32`
//! rounded outward, hence conservative. The tree is traversed against itself in parallel,
//! one query per block of consecutive leaves; the result (counts and the smallest pair of
//! face indices) does not depend on the order, so it is the same at any thread count.
//!
//! # Complexity
//! O(F log F) for the sort and O(F log F + K) for the traversal on meshes whose triangles
//! are of comparable size (K: pairs of boxes that overlap). Memory: 8 bytes per triangle
//! during the sort, then 4 bytes per triangle and 6 bytes per triangle of tree, all taken
//! from the mesh's [`Store`] (spilled in a bounded run).

use std::ops::Range;

mod exact;
mod geometry;
#[cfg(test)]
mod naive;
#[cfg(test)]
mod tests;

use rayon::prelude::*;
use serde::Serialize;

use exact::{Float, Grid, Kernel};
use geometry::{index_degenerate, Tri};

use crate::mesh::{Mesh, Points, VertexId};
use crate::storage::{Array, Store};

/// Triangles per leaf of the hierarchy.
pub const LEAF: usize = 8;

/// Leaves per block of the traversal: the tree is queried once per block, with the block's
/// box, and a leaf it finds is loaded once for the whole block (a query per leaf walked the
/// top of the tree eight times as often, and loaded its neighbours as often).
const BLOCK: usize = 16;
const _: () = assert!(BLOCK <= 32, "a block's leaves are the bits of a u32");

/// Below this many leaves, a subtree is built on one thread.
const SEQUENTIAL_LEAVES: usize = 256;

/// The self-intersections of a mesh, as `hantun info --json` prints them.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct SelfIntersections {
    /// Pairs of intersecting triangles, of the three kinds below.
    pub pairs: u64,
    /// Pairs that share no vertex and have a common point.
    pub pairs_sharing_no_vertex: u64,
    /// Pairs that share one vertex and have a common point other than it.
    pub pairs_sharing_a_vertex: u64,
    /// Pairs that share an edge and are folded onto each other (coplanar, same side).
    pub pairs_sharing_an_edge: u64,
    /// The smallest intersecting pair `[i, j]`, `i < j`, by triangle index (the face index of
    /// the file for a pure triangle mesh), or `null`.
    pub first_pair: Option<[u32; 2]>,
    /// How many vertices the first pair shares (0, 1 or 2).
    pub first_pair_shared_vertices: Option<u8>,
    /// Triangles with three distinct vertices on one line (zero area).
    pub zero_area_faces: u64,
    /// The first of them, by triangle index.
    pub first_zero_area_face: Option<u32>,
}

impl SelfIntersections {
    /// True when some pair of triangles intersects.
    pub fn self_intersecting(&self) -> bool {
        self.pairs > 0
    }
}

/// Words for the kind of a pair that shares `shared` vertices, for messages.
pub fn describe_shared(shared: u8) -> &'static str {
    match shared {
        0 => "they share no vertex",
        1 => "they share one vertex and meet elsewhere too",
        _ => "they share an edge and are folded onto each other",
    }
}

/// Finds the intersecting pairs of triangles of `mesh`.
///
/// # Complexity
/// See the [module documentation](self): O(F log F) time for meshes of evenly sized
/// triangles, at most 20 bytes per triangle at once, from the mesh's store.
pub fn self_intersections(mesh: &Mesh) -> SelfIntersections {
    self_intersections_of(
        (&mesh.positions).into(),
        &mesh.triangles,
        mesh.positions.store(),
    )
}

/// [`self_intersections`] of the triangles over positions of either precision (a
/// [`crate::mesh::CompactMesh`]'s), scratch arrays from `store`.
pub fn self_intersections_of(
    positions: Points,
    triangles: &[[VertexId; 3]],
    store: &Store,
) -> SelfIntersections {
    let mut report = SelfIntersections::default();

    // Zero-area faces, and the box of the kept triangles for the Morton codes.
    let corners = |t: &[VertexId; 3]| t.map(|v| positions.get(v as usize));
    let (zero, first_zero) = triangles
        .par_iter()
        .enumerate()
        .filter(|(_, t)| !index_degenerate(t) && zero_area(&corners(t)))
        .map(|(i, _)| (1u64, i as u32))
        .reduce(|| (0, u32::MAX), |a, b| (a.0 + b.0, a.1.min(b.1)));
    report.zero_area_faces = zero;
    report.first_zero_area_face = (zero > 0).then_some(first_zero);

    let Some(bounds) = (0..positions.len())
        .into_par_iter()
        .map(|i| {
            let p = positions.get(i);
            (p, p)
        })
        .reduce_with(|a, b| {
            (
                [0, 1, 2].map(|k| a.0[k].min(b.0[k])),
                [0, 1, 2].map(|k| a.1[k].max(b.1[k])),
            )
        })
    else {
        return report;
    };

    // Sort the kept triangles by the Morton code of their centroid (ties by index, so the
    // order is deterministic). One u64 a triangle: the index in the low `index_bits`, the
    // code's top `63 - index_bits` bits above it (at least 10 a coordinate, for 2^32
    // triangles; 14 for a million), which halves the peak of the check (measured on the
    // 1M-triangle lattice: it was the largest of `hantun loops` once the surface was
    // extracted in place). The search finds the same pairs at any code precision.
    // Degenerate triangles get the top bit and are cut off after the sort.
    let kept = triangles
        .par_iter()
        .filter(|t| !index_degenerate(t))
        .count();
    let index_bits = 64 - (triangles.len() as u64).leading_zeros();
    let index_mask = (1u64 << index_bits) - 1;
    let mut keys: Array<u64> = store.zeroed(triangles.len());
    let scale = [0, 1, 2].map(|k| {
        let ext = bounds.1[k] - bounds.0[k];
        if ext > 0.0 {
            ((1u64 << 21) as f64 - 1.0) / ext
        } else {
            0.0
        }
    });
    keys.par_iter_mut()
        .zip(triangles.par_iter())
        .enumerate()
        .for_each(|(i, (key, t))| {
            if index_degenerate(t) {
                *key = 1 << 63 | i as u64;
                return;
            }
            let c = corners(t);
            let q = [0, 1, 2].map(|k| {
                let centroid = (c[0][k] + c[1][k] + c[2][k]) / 3.0;
                (((centroid - bounds.0[k]) * scale[k]).max(0.0) as u64).min((1 << 21) - 1)
            });
            let code = spread(q[0]) | spread(q[1]) << 1 | spread(q[2]) << 2;
            *key = code & !index_mask | i as u64;
        });
    keys.par_sort_unstable();
    let mut items: Array<u32> = store.zeroed(kept);
    items
        .par_iter_mut()
        .zip(keys[..kept].par_iter())
        .for_each(|(it, k)| *it = (k & index_mask) as u32);
    drop(keys);

    let leaves = kept.div_ceil(LEAF);
    if leaves == 0 {
        return report;
    }
    let mut nodes: Array<[f32; 6]> = store.zeroed(2 * leaves - 1);
    let ctx = Context {
        positions,
        triangles,
        items: &items,
    };
    build(&ctx, &mut nodes, 0..leaves);
    let root = Node {
        nodes: &nodes,
        leaves: 0..leaves,
    };
    let grid = (0..positions.len())
        .into_par_iter()
        .with_min_len(4096)
        .fold(
            || Some((i32::MAX, i32::MIN)),
            |acc, i| {
                let e = exact::grid_exponents(positions.get(i).into_iter())?;
                Some(exact::merge_exponents(acc?, e))
            },
        )
        .reduce(
            || Some((i32::MAX, i32::MIN)),
            |a, b| Some(exact::merge_exponents(a?, b?)),
        )
        .and_then(|(low, high)| Grid::from_exponents(low, high));
    let acc = match grid {
        Some(g) => ctx.traverse(g, &root, leaves),
        None => ctx.traverse(Float, &root, leaves),
    };
    report.pairs_sharing_no_vertex = acc.counts[0];
    report.pairs_sharing_a_vertex = acc.counts[1];
    report.pairs_sharing_an_edge = acc.counts[2];
    report.pairs = acc.counts.iter().sum();
    if let Some((i, j, s)) = acc.first {
        report.first_pair = Some([i, j]);
        report.first_pair_shared_vertices = Some(s);
    }
    report
}

/// Spreads the low 21 bits of `x` to every third bit.
fn spread(x: u64) -> u64 {
    let mut x = x & 0x1f_ffff;
    x = (x | x << 32) & 0x1f_0000_0000_ffff;
    x = (x | x << 16) & 0x1f_0000_ff00_00ff;
    x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
    x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
    x = (x | x << 2) & 0x1249_2492_4924_9249;
    x
}

/// The largest `f32` not above `x`.
fn f32_down(x: f64) -> f32 {
    let f = x as f32;
    if (f as f64) > x {
        next_toward_neg_inf(f)
    } else {
        f
    }
}

/// The smallest `f32` not below `x`.
fn f32_up(x: f64) -> f32 {
    let f = x as f32;
    if (f as f64) < x {
        -next_toward_neg_inf(-f)
    } else {
        f
    }
}

/// The next `f32` toward negative infinity (`f` is finite or `+inf`, and above `x` for
/// some finite `x`, so it is never `-inf`).
fn next_toward_neg_inf(f: f32) -> f32 {
    if f == 0.0 {
        -f32::from_bits(1)
    } else if f > 0.0 {
        f32::from_bits(f.to_bits() - 1)
    } else {
        f32::from_bits(f.to_bits() + 1)
    }
}

struct Context<'a> {
    positions: Points<'a>,
    triangles: &'a [[VertexId; 3]],
    /// Kept triangles in Morton order; leaf `l` is `items[l * LEAF..]`, at most `LEAF` long.
    items: &'a [u32],
}

/// A subtree: its nodes in pre-order (the root first) and the leaves it covers. The node of
/// leaves `l..r` is followed by its left child's subtree (leaves `l..l + (r - l) / 2`, in
/// `2 * ((r - l) / 2) - 1` nodes), then its right child's.
struct Node<'a> {
    nodes: &'a [[f32; 6]],
    leaves: Range<usize>,
}

/// Fills the boxes of the subtree over `leaves` (pre-order in `nodes`) and returns its box.
fn build(ctx: &Context, nodes: &mut [[f32; 6]], leaves: Range<usize>) -> [f32; 6] {
    let b = if leaves.len() == 1 {
        let mut b = [
            f32::INFINITY,
            f32::INFINITY,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NEG_INFINITY,
            f32::NEG_INFINITY,
        ];
        for &t in ctx.leaf(leaves.start) {
            for v in ctx.triangles[t as usize] {
                let p = ctx.positions.get(v as usize);
                for k in 0..3 {
                    b[k] = b[k].min(f32_down(p[k]));
                    b[k + 3] = b[k + 3].max(f32_up(p[k]));
                }
            }
        }
        b
    } else {
        let kl = leaves.len() / 2;
        let rest = &mut nodes[1..];
        let (left, right) = rest.split_at_mut(2 * kl - 1);
        let (ll, rl) = (
            leaves.start..leaves.start + kl,
            leaves.start + kl..leaves.end,
        );
        let (a, c) = if leaves.len() > SEQUENTIAL_LEAVES {
            rayon::join(|| build(ctx, left, ll), || build(ctx, right, rl))
        } else {
            (build(ctx, left, ll), build(ctx, right, rl))
        };
        [
            a[0].min(c[0]),
            a[1].min(c[1]),
            a[2].min(c[2]),
            a[3].max(c[3]),
            a[4].max(c[4]),
            a[5].max(c[5]),
        ]
    };
    nodes[0] = b;
    b
}

/// Counts by the number of shared vertices, and the smallest pair with its kind.
#[derive(Default, Clone, Copy)]
struct Acc {
    counts: [u64; 3],
    first: Option<(u32, u32, u8)>,
}

impl Acc {
    fn merge(mut self, o: Acc) -> Acc {
        for k in 0..3 {
            self.counts[k] += o.counts[k];
        }
        self.first = match (self.first, o.first) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        self
    }
    fn add(&mut self, i: u32, j: u32, shared: u8) {
        self.counts[shared as usize] += 1;
        let p = (i.min(j), i.max(j), shared);
        self.first = Some(self.first.map_or(p, |f| f.min(p)));
    }
}

/// A triangle of a leaf, loaded for the pair tests: its box (in the input's coordinates)
/// and the triangle in the kernel's terms (its plane made only once a pair needs it).
struct Loaded<K: Kernel> {
    index: u32,
    lo: [f64; 3],
    hi: [f64; 3],
    /// The corners as read.
    p: [[f64; 3]; 3],
    tri: Tri<K>,
}

impl<K: Kernel> Loaded<K> {
    /// Makes the triangle in the kernel's terms, with its plane.
    fn prepare(&mut self, kernel: K) {
        self.tri.p = self.p.map(|p| kernel.point(p));
        self.tri.prepare();
    }
}

impl<K: Kernel> Clone for Loaded<K> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<K: Kernel> Copy for Loaded<K> {}

impl<K: Kernel> Default for Loaded<K> {
    fn default() -> Self {
        Loaded {
            index: 0,
            lo: [0.0; 3],
            hi: [0.0; 3],
            p: [[0.0; 3]; 3],
            tri: Tri::default(),
        }
    }
}

impl Context<'_> {
    /// The pairs of every block (see [`Context::pairs_of_block`]), in parallel.
    fn traverse<K: Kernel>(&self, kernel: K, root: &Node, leaves: usize) -> Acc {
        (0..leaves.div_ceil(BLOCK))
            .into_par_iter()
            .with_min_len(8)
            .map(|b| self.pairs_of_block(kernel, root, b))
            .reduce(Acc::default, Acc::merge)
    }

    fn leaf(&self, l: usize) -> &[u32] {
        &self.items[l * LEAF..((l + 1) * LEAF).min(self.items.len())]
    }

    /// Loads leaf `l` into `out`, not yet prepared (see [`Loaded::prepare`]); returns its
    /// length.
    fn load<K: Kernel>(&self, l: usize, out: &mut [Loaded<K>]) -> usize {
        let leaf = self.leaf(l);
        for (o, &t) in out.iter_mut().zip(leaf) {
            let v = self.triangles[t as usize];
            let p = v.map(|v| self.positions.get(v as usize));
            o.index = t;
            o.lo = [0, 1, 2].map(|k| p[0][k].min(p[1][k]).min(p[2][k]));
            o.hi = [0, 1, 2].map(|k| p[0][k].max(p[1][k]).max(p[2][k]));
            o.p = p;
            o.tri.v = v;
        }
        leaf.len()
    }

    /// The pairs of block `b` (leaves `b * BLOCK..`, at most `BLOCK`, loaded once) with
    /// itself and with every leaf after it whose box meets its own: each pair of triangles
    /// once, and one query of the tree for the whole block.
    fn pairs_of_block<K: Kernel>(&self, kernel: K, root: &Node, b: usize) -> Acc {
        let mut acc = Acc::default();
        let leaves = b * BLOCK..((b + 1) * BLOCK).min(root.leaves.end);
        let count = leaves.len();
        let mut mine = [Loaded::<K>::default(); LEAF * BLOCK];
        // Leaf x of the block is mine[bounds[x]..bounds[x + 1]], its box boxes[x].
        let mut bounds = [0usize; BLOCK + 1];
        let mut boxes = [([0.0; 3], [0.0; 3]); BLOCK];
        for (x, l) in leaves.clone().enumerate() {
            let at = bounds[x];
            let k = self.load(l, &mut mine[at..at + LEAF]);
            for t in &mut mine[at..at + k] {
                t.prepare(kernel);
            }
            boxes[x] = box_of(&mine[at..at + k]);
            bounds[x + 1] = at + k;
        }
        let leaf = |x: usize| &mine[bounds[x]..bounds[x + 1]];
        for x in 0..count {
            let sx = leaf(x);
            for (a, s) in sx.iter().enumerate() {
                for t in &sx[a + 1..] {
                    if boxes_meet(s, t) {
                        test_pair(s, t, &mut acc);
                    }
                }
            }
            for y in x + 1..count {
                if !box_meets(&boxes[x], &boxes[y]) {
                    continue;
                }
                for s in sx {
                    for t in leaf(y) {
                        if boxes_meet(s, t) {
                            test_pair(s, t, &mut acc);
                        }
                    }
                }
            }
        }
        let whole = box_of(&mine[..bounds[count]]);
        let mut other = [Loaded::<K>::default(); LEAF];
        self.query(root, &whole.0, &whole.1, leaves.end - 1, &mut |j, b| {
            // The block's leaves that leaf j's box meets (its `f32` box holds its
            // triangles'): only their triangles can meet j's.
            let jb = (
                [b[0], b[1], b[2]].map(f64::from),
                [b[3], b[4], b[5]].map(f64::from),
            );
            let near: u32 = (0..count)
                .filter(|&x| box_meets(&jb, &boxes[x]))
                .fold(0, |m, x| m | 1 << x);
            if near == 0 {
                return;
            }
            let k = self.load(j, &mut other);
            for t in &mut other[..k] {
                if !box_meets(&(t.lo, t.hi), &whole) {
                    continue;
                }
                let mut prepared = false;
                let tb = (t.lo, t.hi);
                for x in (0..count).filter(|&x| near >> x & 1 == 1 && box_meets(&tb, &boxes[x])) {
                    for s in leaf(x) {
                        if boxes_meet(s, t) {
                            if !prepared {
                                t.prepare(kernel);
                                prepared = true;
                            }
                            test_pair(s, t, &mut acc);
                        }
                    }
                }
            }
        });
        acc
    }

    /// Calls `f` with every leaf `j > after` of `root` whose box meets `[lo, hi]`, and that
    /// box, in increasing order.
    fn query(
        &self,
        root: &Node,
        lo: &[f64; 3],
        hi: &[f64; 3],
        after: usize,
        f: &mut impl FnMut(usize, &[f32; 6]),
    ) {
        // The query box rounded outward to `f32`, like the tree's: it lets through every
        // node the exact comparison would (and perhaps a few more, which the triangles'
        // own boxes then turn away).
        let lo = lo.map(f32_down);
        let hi = hi.map(f32_up);
        let node_meets = |b: &[f32; 6]| meets(&lo, &hi, &[b[0], b[1], b[2]], &[b[3], b[4], b[5]]);
        // Subtrees still to visit, as (node, first leaf, end of leaves); the tree is balanced,
        // so its depth is below 64.
        let mut stack = [(0usize, 0usize, 0usize); 64];
        stack[0] = (0, root.leaves.start, root.leaves.end);
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let (at, l, r) = stack[top];
            if r <= after + 1 || !node_meets(&root.nodes[at]) {
                continue;
            }
            if r - l == 1 {
                f(l, &root.nodes[at]);
                continue;
            }
            let kl = (r - l) / 2;
            // The right child first, so that the left one is visited first.
            stack[top] = (at + 2 * kl, l + kl, r);
            stack[top + 1] = (at + 1, l, l + kl);
            top += 2;
        }
    }
}

/// Tests one candidate pair and records it in `acc` when it intersects.
fn test_pair<K: Kernel>(s: &Loaded<K>, t: &Loaded<K>, acc: &mut Acc) {
    if let Some(shared) = geometry::intersecting(&s.tri, &t.tri) {
        acc.add(s.index, t.index, shared);
    }
}

/// The box of loaded triangles (not empty).
fn box_of<K: Kernel>(ts: &[Loaded<K>]) -> ([f64; 3], [f64; 3]) {
    let mut lo = ts[0].lo;
    let mut hi = ts[0].hi;
    for t in ts {
        for c in 0..3 {
            lo[c] = lo[c].min(t.lo[c]);
            hi[c] = hi[c].max(t.hi[c]);
        }
    }
    (lo, hi)
}

/// Whether two boxes `(lo, hi)` meet.
fn box_meets(a: &([f64; 3], [f64; 3]), b: &([f64; 3], [f64; 3])) -> bool {
    meets(&a.0, &a.1, &b.0, &b.1)
}

/// Whether the boxes of two loaded triangles meet.
fn boxes_meet<K: Kernel>(s: &Loaded<K>, t: &Loaded<K>) -> bool {
    meets(&s.lo, &s.hi, &t.lo, &t.hi)
}

/// Whether boxes `[alo, ahi]` and `[blo, bhi]` meet. All six comparisons, without
/// branches: most candidates are near misses, which would mispredict.
#[inline]
fn meets<T: PartialOrd>(alo: &[T; 3], ahi: &[T; 3], blo: &[T; 3], bhi: &[T; 3]) -> bool {
    (alo[0] <= bhi[0])
        & (blo[0] <= ahi[0])
        & (alo[1] <= bhi[1])
        & (blo[1] <= ahi[1])
        & (alo[2] <= bhi[2])
        & (blo[2] <= ahi[2])
}

/// Whether two triangles (vertex indices and positions) intersect in more than they share:
/// `Some(number of shared vertices)` if they do. Triangles that repeat an index, or share
/// all three vertices, are never reported.
pub fn intersecting(
    va: &[VertexId; 3],
    pa: &[[f64; 3]; 3],
    vb: &[VertexId; 3],
    pb: &[[f64; 3]; 3],
) -> Option<u8> {
    geometry::intersecting::<Float>(&Tri::new(*va, *pa), &Tri::new(*vb, *pb))
}

/// Whether two closed triangles have a common point.
pub fn triangles_meet(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> bool {
    geometry::triangles_meet::<Float>(&Tri::new([0, 1, 2], *a), &Tri::new([3, 4, 5], *b))
}

/// Whether the closed segment `p q` meets the closed triangle `t` (which may have zero
/// area, and the segment zero length).
pub fn segment_meets_triangle(p: [f64; 3], q: [f64; 3], t: &[[f64; 3]; 3]) -> bool {
    geometry::segment_meets_triangle::<Float>(p, q, &Tri::new([0, 1, 2], *t), None)
}

/// Whether the corners are collinear (or coincide): the triangle has zero area.
fn zero_area(t: &[[f64; 3]; 3]) -> bool {
    Float::axis(&(), t).is_none()
}
