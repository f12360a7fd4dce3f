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
//! coordinate projection for coplanar configurations), computed exactly by Shewchuk's
//! adaptive predicates (the `robust` crate): a floating-point filter answers the easy cases
//! and expansion arithmetic the rest. Exactness matters because a touching contact (a vertex
//! on another triangle, coplanar faces) is the rule in CAD meshes and voxel surfaces, and a
//! rounded determinant would turn those into false intersections or miss real ones. The
//! only assumption is that no product of coordinate differences overflows or underflows
//! `f64` (coordinates between about 1e-100 and 1e100 in magnitude, or zero), which readers'
//! finite coordinates from `f32` files always satisfy.
//!
//! The triangle-triangle test rests on one fact: two closed triangles meet exactly when an
//! edge of one meets the other (when they cross, the ends of their common segment lie on
//! their boundaries; when coplanar and one contains the other, its edges are inside). The
//! segment-triangle test is the usual one: the segment's ends against the triangle's plane,
//! then the three signs of the line against the triangle's edges; coplanar segments are
//! decided in a coordinate plane onto which the triangle projects without collapsing.
//!
//! # Search
//! A bounding-volume hierarchy over the triangles: the triangles sorted by the Morton code of
//! their centroid, leaves of [`LEAF`] consecutive triangles, and a balanced binary tree over
//! the leaves in pre-order, so that the tree needs no child pointers. Boxes are `f32`
//! rounded outward, hence conservative. The tree is traversed against itself in parallel;
//! the result (counts and the smallest pair of face indices) does not depend on the order,
//! so it is the same at any thread count.
//!
//! # Complexity
//! O(F log F) for the sort and O(F log F + K) for the traversal on meshes whose triangles
//! are of comparable size (K: pairs of boxes that overlap). Memory: 8 bytes per triangle
//! during the sort, then 4 bytes per triangle and 6 bytes per triangle of tree, all taken
//! from the mesh's [`Store`] (spilled in a bounded run).

use std::ops::Range;

use rayon::prelude::*;
use robust::{Coord, Coord3D};
use serde::Serialize;

use crate::mesh::{Mesh, Points, VertexId};
use crate::storage::{Array, Store};

/// Triangles per leaf of the hierarchy.
pub const LEAF: usize = 8;

/// Below this many leaves, a subtree is traversed on one thread.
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
/// [`crate::CompactMesh`]'s), scratch arrays from `store`.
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
    let acc = (0..leaves)
        .into_par_iter()
        .with_min_len(64)
        .map(|i| ctx.pairs_of_leaf(&root, i))
        .reduce(Acc::default, Acc::merge);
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

fn index_degenerate(t: &[VertexId; 3]) -> bool {
    t[0] == t[1] || t[1] == t[2] || t[0] == t[2]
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

/// A subtree: its nodes in pre-order (the root first) and the leaves it covers.
#[derive(Clone)]
struct Node<'a> {
    nodes: &'a [[f32; 6]],
    leaves: Range<usize>,
}

impl<'a> Node<'a> {
    fn is_leaf(&self) -> bool {
        self.leaves.len() == 1
    }
    fn children(&self) -> (Node<'a>, Node<'a>) {
        let (l, r) = (self.leaves.start, self.leaves.end);
        let kl = (r - l) / 2;
        (
            Node {
                nodes: &self.nodes[1..2 * kl],
                leaves: l..l + kl,
            },
            Node {
                nodes: &self.nodes[2 * kl..],
                leaves: l + kl..r,
            },
        )
    }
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

/// A triangle of a leaf, loaded for the pair tests.
#[derive(Clone, Copy)]
struct Loaded {
    index: u32,
    v: [VertexId; 3],
    p: [[f64; 3]; 3],
    lo: [f64; 3],
    hi: [f64; 3],
}

impl Context<'_> {
    fn leaf(&self, l: usize) -> &[u32] {
        &self.items[l * LEAF..((l + 1) * LEAF).min(self.items.len())]
    }

    fn load(&self, l: usize, out: &mut [Loaded; LEAF]) -> usize {
        let leaf = self.leaf(l);
        for (o, &t) in out.iter_mut().zip(leaf) {
            let v = self.triangles[t as usize];
            let p = v.map(|v| self.positions.get(v as usize));
            let lo = [0, 1, 2].map(|k| p[0][k].min(p[1][k]).min(p[2][k]));
            let hi = [0, 1, 2].map(|k| p[0][k].max(p[1][k]).max(p[2][k]));
            *o = Loaded {
                index: t,
                v,
                p,
                lo,
                hi,
            };
        }
        leaf.len()
    }

    /// The pairs of leaf `i` with itself and with every leaf `j > i` whose box meets its
    /// own: each pair of leaves once, each leaf loaded once as the query.
    fn pairs_of_leaf(&self, root: &Node, i: usize) -> Acc {
        let mut acc = Acc::default();
        let mut mine = [EMPTY; LEAF];
        let k = self.load(i, &mut mine);
        let mine = &mine[..k];
        for (a, s) in mine.iter().enumerate() {
            for t in &mine[a + 1..] {
                test_pair(s, t, &mut acc);
            }
        }
        let mut lo = mine[0].lo;
        let mut hi = mine[0].hi;
        for t in mine {
            for c in 0..3 {
                lo[c] = lo[c].min(t.lo[c]);
                hi[c] = hi[c].max(t.hi[c]);
            }
        }
        let mut other = [EMPTY; LEAF];
        self.query(root.clone(), &lo, &hi, i, &mut |j| {
            let k = self.load(j, &mut other);
            for t in &other[..k] {
                if !(0..3).all(|c| t.lo[c] <= hi[c] && lo[c] <= t.hi[c]) {
                    continue;
                }
                for s in mine {
                    test_pair(s, t, &mut acc);
                }
            }
        });
        acc
    }

    /// Calls `f` with every leaf `j > after` of `n` whose box meets `[lo, hi]`.
    fn query(
        &self,
        n: Node,
        lo: &[f64; 3],
        hi: &[f64; 3],
        after: usize,
        f: &mut impl FnMut(usize),
    ) {
        if n.leaves.end <= after + 1 {
            return;
        }
        let b = &n.nodes[0];
        if !(0..3).all(|c| b[c] as f64 <= hi[c] && lo[c] <= b[c + 3] as f64) {
            return;
        }
        if n.is_leaf() {
            f(n.leaves.start);
            return;
        }
        let (l, r) = n.children();
        self.query(l, lo, hi, after, f);
        self.query(r, lo, hi, after, f);
    }
}

const EMPTY: Loaded = Loaded {
    index: 0,
    v: [0; 3],
    p: [[0.0; 3]; 3],
    lo: [0.0; 3],
    hi: [0.0; 3],
};

/// Tests one candidate pair and records it in `acc` when it intersects.
fn test_pair(s: &Loaded, t: &Loaded, acc: &mut Acc) {
    if !(0..3).all(|k| s.lo[k] <= t.hi[k] && t.lo[k] <= s.hi[k]) {
        return;
    }
    if let Some(shared) = intersecting(&s.v, &s.p, &t.v, &t.p) {
        acc.add(s.index, t.index, shared);
    }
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
    if index_degenerate(va) || index_degenerate(vb) {
        return None;
    }
    // Positions of the shared vertices: (corner in a, corner in b).
    let mut shared = [(0usize, 0usize); 3];
    let mut n = 0;
    for (i, a) in va.iter().enumerate() {
        for (j, b) in vb.iter().enumerate() {
            if a == b {
                shared[n] = (i, j);
                n += 1;
            }
        }
    }
    let hit = match n {
        0 => triangles_meet(pa, pb),
        1 => {
            // When the other two corners of one triangle are strictly on one side of the
            // other's plane, all of it but the shared vertex is.
            let (i, j) = shared[0];
            let (a1, a2) = (pa[(i + 1) % 3], pa[(i + 2) % 3]);
            let (b1, b2) = (pb[(j + 1) % 3], pb[(j + 2) % 3]);
            let s1 = orient3d(pa[0], pa[1], pa[2], b1);
            let s2 = orient3d(pa[0], pa[1], pa[2], b2);
            if s1 * s2 > 0 {
                return None;
            }
            let coplanar = s1 == 0 && s2 == 0;
            if !coplanar {
                let t1 = orient3d(pb[0], pb[1], pb[2], a1);
                let t2 = orient3d(pb[0], pb[1], pb[2], a2);
                if t1 * t2 > 0 {
                    return None;
                }
            }
            let (Some(ka), Some(_)) = (plane_axis(pa), plane_axis(pb)) else {
                return None;
            };
            // The sides opposite the shared vertex: the triangles meet beyond it exactly
            // when one of these meets the other triangle.
            if coplanar {
                segment_meets_triangle_2d(a1, a2, pb, ka)
                    || segment_meets_triangle_2d(b1, b2, pa, ka)
            } else {
                segment_meets_triangle(a1, a2, pb) || segment_meets_triangle(b1, b2, pa)
            }
        }
        2 => {
            let (i0, _) = shared[0];
            let (i1, _) = shared[1];
            let oa = pa[3 - i0 - i1];
            let ob_corner = (0..3).find(|&j| j != shared[0].1 && j != shared[1].1);
            let ob = pb[ob_corner.expect("a triangle has a third corner")];
            let (u, v) = (pa[i0], pa[i1]);
            // Transversal or flat neighbours meet in the edge only; folded ones overlap.
            if orient3d(u, v, oa, ob) != 0 {
                false
            } else if zero_area(pa) || zero_area(pb) {
                return None;
            } else {
                let k = plane_axis(pa).expect("a triangle of non-zero area has a plane axis");
                orient2d(u, v, oa, k) == orient2d(u, v, ob, k)
            }
        }
        _ => return None,
    };
    hit.then_some(n as u8)
}

/// The sign of the exact orientation of `d` against the plane `a, b, c`.
fn orient3d(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> i8 {
    let c3 = |p: [f64; 3]| Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    };
    sign(robust::orient3d(c3(a), c3(b), c3(c), c3(d)))
}

/// The sign of the exact orientation of `a, b, c` projected along axis `k` (dropping
/// coordinate `k`, keeping the other two in cyclic order).
fn orient2d(a: [f64; 3], b: [f64; 3], c: [f64; 3], k: usize) -> i8 {
    let c2 = |p: [f64; 3]| Coord {
        x: p[(k + 1) % 3],
        y: p[(k + 2) % 3],
    };
    sign(robust::orient2d(c2(a), c2(b), c2(c)))
}

fn sign(x: f64) -> i8 {
    if x > 0.0 {
        1
    } else if x < 0.0 {
        -1
    } else {
        0
    }
}

/// An axis along which the triangle projects to a triangle of non-zero area (so that the
/// projection is one-to-one on its plane), or `None` when its corners are collinear.
fn plane_axis(t: &[[f64; 3]; 3]) -> Option<usize> {
    (0..3).find(|&k| orient2d(t[0], t[1], t[2], k) != 0)
}

/// Whether the corners are collinear (or coincide): the triangle has zero area.
fn zero_area(t: &[[f64; 3]; 3]) -> bool {
    plane_axis(t).is_none()
}

/// Strict sides `+1`/`-1` of a set of signs: (some positive, some negative).
fn mixed(signs: &[i8]) -> bool {
    signs.iter().any(|&s| s > 0) && signs.iter().any(|&s| s < 0)
}

/// Whether two closed triangles have a common point.
pub fn triangles_meet(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> bool {
    // Quick rejection: one triangle strictly on one side of the other's plane.
    for (s, t) in [(a, b), (b, a)] {
        if let Some(k) = plane_axis(s) {
            let o = t.map(|p| orient3d(s[0], s[1], s[2], p));
            if o.iter().all(|&x| x > 0) || o.iter().all(|&x| x < 0) {
                return false;
            }
            if o == [0; 3] {
                return coplanar_triangles_meet(a, b, k);
            }
        }
    }
    (0..3).any(|i| segment_meets_triangle(a[i], a[(i + 1) % 3], b))
        || (0..3).any(|i| segment_meets_triangle(b[i], b[(i + 1) % 3], a))
}

/// Whether two triangles in one plane meet, decided in the projection along `k` (one-to-one
/// on the plane): sides that cross, or a corner of one inside the other.
fn coplanar_triangles_meet(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3], k: usize) -> bool {
    (0..3).any(|i| (0..3).any(|j| segments_meet_2d(a[i], a[(i + 1) % 3], b[j], b[(j + 1) % 3], k)))
        || inside_2d(a[0], b, k)
        || inside_2d(b[0], a, k)
}

/// Whether `x`, in the plane of `t`, is in the closed triangle `t`; in the projection along
/// `k`. A triangle of zero area contains nothing here (its sides are tested as segments).
fn inside_2d(x: [f64; 3], t: &[[f64; 3]; 3], k: usize) -> bool {
    let [a, b, c] = *t;
    let o = [
        orient2d(a, b, x, k),
        orient2d(b, c, x, k),
        orient2d(c, a, x, k),
    ];
    orient2d(a, b, c, k) != 0 && !mixed(&o)
}

/// Whether segment `p q`, in the plane of `t`, meets the closed triangle `t` (of non-zero
/// area in the projection along `k`).
fn segment_meets_triangle_2d(p: [f64; 3], q: [f64; 3], t: &[[f64; 3]; 3], k: usize) -> bool {
    inside_2d(p, t, k)
        || inside_2d(q, t, k)
        || (0..3).any(|i| segments_meet_2d(p, q, t[i], t[(i + 1) % 3], k))
}

/// Whether the closed segment `p q` meets the closed triangle `t` (which may have zero
/// area, and the segment zero length).
pub fn segment_meets_triangle(p: [f64; 3], q: [f64; 3], t: &[[f64; 3]; 3]) -> bool {
    let [a, b, c] = *t;
    let Some(k) = plane_axis(t) else {
        // A triangle of zero area is the union of its sides.
        return (0..3).any(|i| segments_meet(p, q, t[i], t[(i + 1) % 3]));
    };
    let (op, oq) = (orient3d(a, b, c, p), orient3d(a, b, c, q));
    if op * oq > 0 {
        return false;
    }
    if op == 0 && oq == 0 {
        // In the plane: an end inside, or a crossing with a side.
        return segment_meets_triangle_2d(p, q, t, k);
    }
    // The segment reaches the plane at one point; the line through it pierces the closed
    // triangle when it passes on no two different sides of its edges.
    !mixed(&[
        orient3d(p, q, a, b),
        orient3d(p, q, b, c),
        orient3d(p, q, c, a),
    ])
}

/// Whether the closed segments `p q` and `r s` (in space) meet.
fn segments_meet(p: [f64; 3], q: [f64; 3], r: [f64; 3], s: [f64; 3]) -> bool {
    if orient3d(p, q, r, s) != 0 {
        return false;
    }
    // Coplanar: a coordinate plane onto which a non-collinear triple projects one-to-one.
    for t in [[p, q, r], [p, q, s], [p, r, s], [q, r, s]] {
        if let Some(k) = plane_axis(&t) {
            return segments_meet_2d(p, q, r, s, k);
        }
    }
    // All four on one line: compare along it, in lexicographic order.
    collinear_overlap(p, q, r, s, |x: [f64; 3]| x)
}

/// Whether segments `p q` and `r s`, in one plane, meet; decided in the projection along
/// axis `k`, which must be one-to-one on that plane (or on their common line).
fn segments_meet_2d(p: [f64; 3], q: [f64; 3], r: [f64; 3], s: [f64; 3], k: usize) -> bool {
    let (o1, o2) = (orient2d(p, q, r, k), orient2d(p, q, s, k));
    let (o3, o4) = (orient2d(r, s, p, k), orient2d(r, s, q, k));
    if o1 * o2 > 0 || o3 * o4 > 0 {
        return false;
    }
    if o1 == 0 && o2 == 0 && o3 == 0 && o4 == 0 {
        return collinear_overlap(p, q, r, s, |x: [f64; 3]| {
            [x[(k + 1) % 3], x[(k + 2) % 3], 0.0]
        });
    }
    true
}

/// Whether collinear segments `p q` and `r s` overlap, comparing `key` of the points in
/// lexicographic order (which orders any line consistently).
fn collinear_overlap(
    p: [f64; 3],
    q: [f64; 3],
    r: [f64; 3],
    s: [f64; 3],
    key: impl Fn([f64; 3]) -> [f64; 3],
) -> bool {
    let lex = |a: [f64; 3], b: [f64; 3]| {
        a.partial_cmp(&b)
            .expect("coordinates are finite, so they compare")
    };
    let (kp, kq, kr, ks) = (key(p), key(q), key(r), key(s));
    let (lo1, hi1) = if lex(kp, kq).is_le() {
        (kp, kq)
    } else {
        (kq, kp)
    };
    let (lo2, hi2) = if lex(kr, ks).is_le() {
        (kr, ks)
    } else {
        (ks, kr)
    };
    let lo = if lex(lo1, lo2).is_ge() { lo1 } else { lo2 };
    let hi = if lex(hi1, hi2).is_le() { hi1 } else { hi2 };
    lex(lo, hi).is_le()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spread_interleaves() {
        assert_eq!(spread(0b111), 0b1001001);
        assert_eq!(spread(0x1f_ffff).count_ones(), 21);
    }

    #[test]
    fn f32_rounding_is_outward() {
        for x in [0.1f64, -0.1, 1e-50, -1e-50, 3.0, 1e39, -1e39] {
            assert!((f32_down(x) as f64) <= x, "{x}");
            assert!((f32_up(x) as f64) >= x, "{x}");
        }
    }
}
