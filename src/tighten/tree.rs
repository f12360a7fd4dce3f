//! One shortest-path tree and its canonical loops.
//!
//! A tree from root `p` grows by Dijkstra up to a radius; every vertex it settles gets the
//! class of its tree path (in the adapted coordinates of [`super::coords`]), shared with its
//! parent when the edge from the parent has class zero (most edges). Every edge `(u, v)`
//! between two settled vertices that is not a tree edge closes a canonical loop. Its two
//! tree paths share the part from the root to their lowest common ancestor `a`; that part
//! cancels (the loop is a Z2 chain), so the loop is `a -> u`, the edge, `v -> a`, of length
//! `d(u) + w(uv) + d(v) - 2 d(a)`: the canonical loop of root `a` for that edge, found by a
//! tree at another root. Candidates are measured by that reduced length, the length of the
//! walk that is written.
//!
//! Ties are broken by vertex id (the heap) and by the smaller parent (equal paths), so a
//! tree depends on the surface and its root alone, and growing it again until two vertices
//! are settled gives their paths in the full tree (this rebuilds a chosen loop's walk).

use super::coords::{family_of, Coords};
use super::Classes;
use rayon::prelude::*;

use crate::storage::Array;
use crate::topology::surface::Surface;

const UNSEEN: u32 = u32::MAX;

/// One vertex the tree has reached.
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
struct Node {
    dist: f64,
    parent: u32,
    /// The half-edge from the parent.
    edge: u32,
    /// The entry of the tree path's class in `class`.
    cls: u32,
    /// Edges from the root; [`UNSEEN`] until settled.
    depth: u32,
    /// A skew-binary jump pointer (Myers 1983): an ancestor such that common ancestors are
    /// found in O(log depth) steps.
    jump: u32,
    _pad: u32,
}

impl Node {
    /// A vertex reached at `dist` from `parent` (`UNSEEN` for a root) by half-edge `edge`,
    /// not settled yet.
    fn reached(dist: f64, parent: u32, edge: u32) -> Node {
        Node {
            dist,
            parent,
            edge,
            cls: 0,
            depth: UNSEEN,
            jump: 0,
            _pad: 0,
        }
    }
}

/// The priority queue of Dijkstra: distances as their bit patterns (non-negative floats
/// order as their bits do), ties by vertex id, so a tree is a function of its root alone.
/// A binary heap: the front of a ball is small and stays in cache, and on rolling_stage it
/// beat a radix heap by a fifth (a radix heap moves an item once per bucket it falls
/// through, and float keys spread over the 52 mantissa bits).
#[derive(Default)]
struct Heap(std::collections::BinaryHeap<std::cmp::Reverse<u128>>);

impl Heap {
    fn clear(&mut self) {
        self.0.clear();
    }

    /// The key is the distance's bits over the vertex id: one integer comparison orders by
    /// distance, then by id.
    #[inline]
    fn push(&mut self, dist: f64, v: u32) {
        debug_assert!(dist >= 0.0);
        self.0.push(std::cmp::Reverse(
            (dist.to_bits() as u128) << 32 | v as u128,
        ));
    }

    #[inline]
    fn pop(&mut self) -> Option<(f64, u32)> {
        let std::cmp::Reverse(k) = self.0.pop()?;
        Some((f64::from_bits((k >> 32) as u64), k as u32))
    }
}

/// The length of the edge from `a` to `b`, computed where it is needed rather than stored
/// per half-edge (8 bytes a half-edge, 48 a vertex).
#[inline]
fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// What an edge at a seal vertex costs on top of its length (0 elsewhere: adding it leaves
/// every other sum bit-identical).
#[inline]
pub(super) fn seal_penalty(s: &Surface, u: usize, v: usize) -> f64 {
    match &s.seals {
        Some(seals) if seals.is_seal(s.global[u]) || seals.is_seal(s.global[v]) => seals.penalty,
        _ => 0.0,
    }
}

/// The weight of edge `(u, v)`: its length, plus the seal penalty.
#[inline]
pub(super) fn edge_weight(s: &Surface, u: u32, v: u32) -> f64 {
    let p = s.positions.points();
    distance(p.get(u as usize), p.get(v as usize)) + seal_penalty(s, u as usize, v as usize)
}

/// The length of every edge by half-edge (`s.link`'s order), without seal penalties: the
/// trees read one sequential entry per edge they relax instead of two positions and a
/// square root, the hottest step of tightening (8 bytes a half-edge, from the store). The
/// same bits as [`distance`] from either end, since squares of opposite differences are
/// equal.
pub(super) fn lengths(s: &Surface) -> Array<f64> {
    let p = s.positions.points();
    let mut out: Array<f64> = s.store().filled(s.link.len(), 0.0);
    let (link, starts): (&[u32], &[u32]) = (&s.link, &s.link_start);
    out.par_chunks_mut(1 << 14)
        .enumerate()
        .for_each(|(c, chunk)| {
            let first = c << 14;
            // The vertex owning half-edge `first`: the last start at or before it.
            let mut x = starts.partition_point(|&st| st as usize <= first) - 1;
            for (k, l) in chunk.iter_mut().enumerate() {
                let h = first + k;
                while starts[x + 1] as usize <= h {
                    x += 1;
                }
                *l = distance(p.get(x), p.get(link[h] as usize));
            }
        });
    out
}

/// A canonical loop found by a tree: `(family, class, length, u, v)`.
pub(super) struct Found<'a> {
    pub family: usize,
    pub class: &'a [u64],
    pub length: f64,
    pub u: u32,
    pub v: u32,
}

/// Scratch arrays of one shortest-path tree, reused across the trees of a thread; only the
/// entries of the vertices in `nodes` are valid and reset.
///
/// The only per-vertex array is `at`, 4 bytes per vertex from the surface's store; what a
/// reached vertex needs lives in `nodes` (24 bytes a vertex reached), and the classes of the
/// tree paths once per settled vertex whose parent edge has a non-zero class. So a tree's
/// memory follows its ball, not the mesh. All are store arrays: a ball of millions of
/// vertices on a huge mesh spills under a budget instead of staying on the heap.
pub(super) struct Tree<'a> {
    /// The surface's edge lengths by half-edge ([`lengths`]).
    lengths: &'a [f64],
    at: Array<u32>,
    /// The root first; the vertex of any other is the far end of its [`Node::edge`].
    nodes: Array<Node>,
    root: u32,
    class: Array<u64>,
    heap: Heap,
    scratch: Vec<u64>,
    /// The band of a confined growth as a bit set by vertex (allocated at the first).
    mask: Vec<u64>,
    /// Vertices settled by the last growth.
    pub settled: usize,
}

impl<'a> Tree<'a> {
    pub(super) fn new(s: &Surface, lengths: &'a [f64]) -> Self {
        let (store, n) = (s.store(), s.vertex_count());
        Tree {
            lengths,
            at: store.filled(n, UNSEEN),
            nodes: store.with_capacity(0),
            root: UNSEEN,
            class: store.with_capacity(0),
            heap: Heap::default(),
            scratch: Vec::new(),
            mask: Vec::new(),
            settled: 0,
        }
    }

    fn vertex_of(&self, link: &[u32], i: usize) -> u32 {
        if i == 0 {
            self.root
        } else {
            link[self.nodes[i].edge as usize]
        }
    }

    fn reset(&mut self, link: &[u32]) {
        for i in 0..self.nodes.len() {
            let v = self.vertex_of(link, i);
            self.at[v as usize] = UNSEEN;
        }
        self.nodes.clear();
        self.class.clear();
        self.heap.clear();
        self.settled = 0;
    }

    /// Grows the tree from `root` up to `radius`, with the class of every tree path when
    /// `coords` is given; with `until = Some([u, v])`, only until both are settled; within
    /// `band` (its vertices) when one is given. Calls `emit` with every canonical
    /// loop whose class lies in one family and whose (reduced) length is below that
    /// family's limit (`limits`, with the coordinates): each non-tree edge is looked at
    /// once, when its second end is settled, in the pass that relaxes it.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn grow_emitting(
        &mut self,
        s: &Surface,
        ann: &Classes,
        coords: Option<(&Coords, &[f64])>,
        root: u32,
        radius: f64,
        until: Option<[u32; 2]>,
        band: Option<&[u32]>,
        emit: &mut dyn FnMut(Found<'_>),
    ) {
        let mut mask = std::mem::take(&mut self.mask);
        if let Some(b) = band {
            mask.resize(s.vertex_count().div_ceil(64), 0);
            for &v in b {
                mask[v as usize / 64] |= 1 << (v % 64);
            }
        }
        let confined = band.is_some();
        let band = band.map(|_| &mask[..]);
        self.grow_in(s, ann, coords, root, radius, until, band, emit);
        if confined {
            mask.fill(0);
        }
        self.mask = mask;
    }

    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn grow_in(
        &mut self,
        s: &Surface,
        ann: &Classes,
        with: Option<(&Coords, &[f64])>,
        root: u32,
        radius: f64,
        until: Option<[u32; 2]>,
        band: Option<&[u64]>,
        emit: &mut dyn FnMut(Found<'_>),
    ) {
        self.reset(&s.link);
        self.root = root;
        let mut waiting = until.map_or(0, |[u, v]| 1 + (u != v) as usize);
        let coords = with.map(|c| c.0);
        let limits: &[f64] = with.map_or(&[], |c| c.1);
        let scan = !limits.is_empty();
        let w = coords.map_or(0, |c| c.words);
        let mut xw = std::mem::take(&mut self.scratch);
        xw.resize(w, 0);
        // Plain slices for the hot loop: an `Array` dereference checks its backing, and the
        // compiler cannot hoist that check out of a loop that writes through `self`.
        let Tree {
            at,
            nodes,
            class,
            heap,
            settled,
            lengths,
            ..
        } = self;
        let lengths: &[f64] = lengths;
        let at: &mut [u32] = at;
        let (link, starts): (&[u32], &[u32]) = (&s.link, &s.link_start);
        let sealed = s.seals.is_some();
        let ctx = Scan {
            s,
            ann,
            coords,
            limits,
            w,
            sealed,
            lengths,
        };
        at[root as usize] = 0;
        nodes.push(Node::reached(0.0, UNSEEN, 0));
        for _ in 0..w {
            class.push(0);
        }
        heap.push(0.0, root);
        while let Some((d, x)) = heap.pop() {
            let xi = x as usize;
            let tx = at[xi] as usize;
            let n = nodes[tx];
            if n.depth != UNSEEN || d > n.dist {
                continue;
            }
            if d > radius {
                break;
            }
            *settled += 1;
            settle(nodes, at, class, coords, ann, w, tx);
            if let Some([u, v]) = until {
                if x == u || x == v {
                    waiting -= 1;
                    if waiting == 0 {
                        break;
                    }
                }
            }
            for h in starts[xi]..starts[xi + 1] {
                let y = link[h as usize];
                let yi = y as usize;
                let ty = at[yi];
                if ty != UNSEEN && nodes[ty as usize].depth != UNSEEN {
                    if scan {
                        let ends = Ends {
                            x,
                            y,
                            tx,
                            ty: ty as usize,
                            h,
                        };
                        close(&ctx, nodes, at, class, &mut xw, ends, emit);
                    }
                    continue;
                }
                if let Some(b) = band {
                    if b[yi / 64] >> (yi % 64) & 1 == 0 {
                        continue;
                    }
                }
                let mut nd = d + lengths[h as usize];
                if sealed {
                    nd += seal_penalty(s, xi, yi);
                }
                // Past the radius a vertex is never settled: neither queued nor kept.
                if nd > radius {
                    continue;
                }
                if ty == UNSEEN {
                    at[yi] = nodes.len() as u32;
                    nodes.push(Node::reached(nd, x, h));
                    heap.push(nd, y);
                } else {
                    let n = &mut nodes[ty as usize];
                    if nd < n.dist || (nd == n.dist && x < n.parent) {
                        n.dist = nd;
                        n.parent = x;
                        n.edge = h;
                        heap.push(nd, y);
                    }
                }
            }
        }
        self.scratch = xw;
    }

    /// The vertices within `width` (along edges) of the vertices of `l`, in id order: a
    /// corridor to which the trees that refine loop `l` are confined. A multi-source
    /// Dijkstra in this tree's scratch, which it leaves empty.
    pub(super) fn band(&mut self, s: &Surface, l: &[Vec<u32>], width: f64) -> Vec<u32> {
        self.band_within(s, l, width, usize::MAX)
            .expect("a band of any size is kept")
    }

    /// [`Tree::band`], or `None` as soon as it holds more than `max` vertices.
    pub(super) fn band_within(
        &mut self,
        s: &Surface,
        l: &[Vec<u32>],
        width: f64,
        max: usize,
    ) -> Option<Vec<u32>> {
        self.band_in(s, l, width, max)
    }

    #[inline(always)]
    fn band_in(&mut self, s: &Surface, l: &[Vec<u32>], width: f64, max: usize) -> Option<Vec<u32>> {
        self.reset(&s.link);
        let (link, starts): (&[u32], &[u32]) = (&s.link, &s.link_start);
        let sealed = s.seals.is_some();
        let node = |dist: f64| Node::reached(dist, UNSEEN, 0);
        let Tree {
            at,
            nodes,
            heap,
            lengths,
            ..
        } = self;
        let at: &mut [u32] = at;
        let lengths: &[f64] = lengths;
        // Every vertex reached, to reset `at` (the nodes do not name their vertices here).
        let mut reached = Vec::new();
        for w in l {
            for &v in w {
                if at[v as usize] == UNSEEN {
                    at[v as usize] = nodes.len() as u32;
                    nodes.push(node(0.0));
                    reached.push(v);
                    heap.push(0.0, v);
                }
            }
        }
        let mut out = Vec::new();
        while let Some((d, x)) = heap.pop() {
            let xi = x as usize;
            let tx = at[xi] as usize;
            if nodes[tx].depth != UNSEEN || d > nodes[tx].dist {
                continue;
            }
            nodes[tx].depth = 0;
            out.push(x);
            if out.len() > max {
                break;
            }
            for h in starts[xi]..starts[xi + 1] {
                let y = link[h as usize];
                let yi = y as usize;
                // The sum of `edge_weight`, inlined.
                let mut nd = d + lengths[h as usize];
                if sealed {
                    nd += seal_penalty(s, xi, yi);
                }
                if nd > width {
                    continue;
                }
                let ty = at[yi];
                if ty == UNSEEN {
                    at[yi] = nodes.len() as u32;
                    nodes.push(node(nd));
                    reached.push(y);
                    heap.push(nd, y);
                } else if nd < nodes[ty as usize].dist {
                    nodes[ty as usize].dist = nd;
                    heap.push(nd, y);
                }
            }
        }
        for v in reached {
            at[v as usize] = UNSEEN;
        }
        nodes.clear();
        heap.clear();
        if out.len() > max {
            return None;
        }
        out.sort_unstable();
        Some(out)
    }

    /// The tree path from `x` up to the root, `x` first.
    fn path_to_root(&self, mut x: u32) -> Vec<u32> {
        let mut p = vec![x];
        loop {
            let n = self.nodes[self.at[x as usize] as usize];
            if n.parent == UNSEEN {
                break;
            }
            x = n.parent;
            p.push(x);
        }
        p
    }

    /// The closed walk of the canonical loop of edge `(u, v)` in the tree at `root`, grown
    /// only as far as `u` and `v`: from their common ancestor to `u`, the edge, and back
    /// from `v`.
    pub(super) fn walk(
        &mut self,
        s: &Surface,
        ann: &Classes,
        root: u32,
        u: u32,
        v: u32,
        band: Option<&[u32]>,
    ) -> Vec<u32> {
        let until = Some([u, v]);
        self.grow_emitting(s, ann, None, root, f64::INFINITY, until, band, &mut |_| {});
        self.loop_of(u, v)
    }

    /// The closed walk of the canonical loop of edge `(u, v)`, both settled in this tree.
    pub(super) fn loop_of(&self, u: u32, v: u32) -> Vec<u32> {
        let mut a = self.path_to_root(u);
        let mut b = self.path_to_root(v);
        // Drop the shared part above the common ancestor (keep the ancestor once).
        while a.len() >= 2 && b.len() >= 2 && a[a.len() - 2] == b[b.len() - 2] {
            a.pop();
            b.pop();
        }
        a.reverse(); // ancestor .. u
        a.extend(&b[..b.len() - 1]); // v .. just below the ancestor
        crate::loops::walk::reduce(a)
    }
}

/// What the test of a non-tree edge reads and never changes.
struct Scan<'a> {
    s: &'a Surface,
    ann: &'a Classes,
    coords: Option<&'a Coords>,
    limits: &'a [f64],
    /// Words of a class.
    w: usize,
    sealed: bool,
    lengths: &'a [f64],
}

/// A non-tree edge between two settled vertices: its ends, their nodes, its half-edge.
struct Ends {
    x: u32,
    y: u32,
    tx: usize,
    ty: usize,
    h: u32,
}

/// Settles node `tx`: its depth, its jump pointer and its tree path's class (the parent's,
/// plus the edge's when that is not zero).
#[inline(always)]
fn settle(
    nodes: &mut [Node],
    at: &[u32],
    class: &mut Array<u64>,
    coords: Option<&Coords>,
    ann: &Classes,
    w: usize,
    tx: usize,
) {
    let n = nodes[tx];
    if n.parent == UNSEEN {
        nodes[tx].depth = 0;
        nodes[tx].jump = 0;
        return;
    }
    let pi = at[n.parent as usize];
    let np = nodes[pi as usize];
    let j = np.jump as usize;
    let nj = nodes[j];
    // Myers' rule: jump twice as far when the parent's two jumps are equal.
    let jump = if np.depth - nj.depth == nj.depth - nodes[nj.jump as usize].depth {
        nj.jump
    } else {
        pi
    };
    let cls = match (coords, ann.row(n.edge)) {
        (None, _) => 0,
        // A zero edge: the parent's path class.
        (Some(_), None) => np.cls,
        (Some(c), Some(r)) => {
            let base = np.cls as usize * w;
            for (k, &x) in c.row(r).iter().enumerate() {
                let y = class[base + k] ^ x;
                class.push(y);
            }
            (class.len() / w - 1) as u32
        }
    };
    let m = &mut nodes[tx];
    m.depth = np.depth + 1;
    m.jump = jump;
    m.cls = cls;
}

/// Tests the canonical loop of a non-tree edge between two settled vertices: emits it when
/// its class lies in one family and it is shorter than that family's limit.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn close(
    ctx: &Scan<'_>,
    nodes: &[Node],
    at: &[u32],
    class: &[u64],
    xw: &mut [u64],
    e: Ends,
    emit: &mut dyn FnMut(Found<'_>),
) {
    let Ends { x, y, tx, ty, h } = e;
    let (xi, yi) = (x as usize, y as usize);
    let w = ctx.w;
    let (nx, ny) = (nodes[tx], nodes[ty]);
    if y == nx.parent || ny.parent == x {
        return;
    }
    // Both tree paths of one class across an edge of class zero (most
    // pairs): the loop is null, known before anything is measured.
    let row = ctx.ann.row(h);
    if nx.cls == ny.cls && row.is_none() {
        return;
    }
    let (cx, cy) = (nx.cls as usize * w, ny.cls as usize * w);
    for (k, z) in xw.iter_mut().enumerate() {
        *z = class[cx + k] ^ class[cy + k];
    }
    if let (Some(r), Some(c)) = (row, ctx.coords) {
        for (a, b) in xw.iter_mut().zip(c.row(r)) {
            *a ^= *b;
        }
    }
    let Some(family) = ctx.coords.and_then(|c| family_of(&c.blocks, xw)) else {
        return;
    };
    let (lo, hi) = if x < y { (xi, yi) } else { (yi, xi) };
    let mut edge = ctx.lengths[h as usize];
    if ctx.sealed {
        edge += seal_penalty(ctx.s, lo, hi);
    }
    // Summed from the smaller vertex, as a scan by vertex would: the
    // same bits whichever end settles last.
    let (nu, nv) = if x < y { (nx, ny) } else { (ny, nx) };
    let full = nu.dist + edge + nv.dist;
    // Even the largest cancellation leaves it too long.
    if full - 2.0 * nx.dist.min(ny.dist) >= ctx.limits[family] {
        return;
    }
    let a = ancestor(nodes, at, tx, ty);
    let length = full - 2.0 * nodes[a].dist;
    if length < ctx.limits[family] {
        emit(Found {
            family,
            class: xw,
            length,
            u: x.min(y),
            v: x.max(y),
        });
    }
}

/// The node index of the lowest common ancestor of the settled nodes `a` and `b`: up to the
/// same depth, then up together, by jump pointers where they stay below the ancestor.
fn ancestor(nodes: &[Node], at: &[u32], mut a: usize, mut b: usize) -> usize {
    let parent = |i: usize| at[nodes[i].parent as usize] as usize;
    if nodes[a].depth < nodes[b].depth {
        std::mem::swap(&mut a, &mut b);
    }
    let db = nodes[b].depth;
    while nodes[a].depth > db {
        let j = nodes[a].jump as usize;
        a = if nodes[j].depth >= db { j } else { parent(a) };
    }
    while a != b {
        let (ja, jb) = (nodes[a].jump as usize, nodes[b].jump as usize);
        if ja != jb {
            a = ja;
            b = jb;
        } else {
            a = parent(a);
            b = parent(b);
        }
    }
    a
}

/// Whether some vertex within `delta` (along edges) of `p` satisfies `hit`.
pub(super) fn any_within(
    s: &Surface,
    lengths: &[f64],
    p: u32,
    delta: f64,
    hit: impl Fn(u32) -> bool,
) -> bool {
    let mut near: std::collections::HashMap<u32, f64> = std::collections::HashMap::new();
    let mut heap = Heap::default();
    heap.clear();
    near.insert(p, 0.0);
    heap.push(0.0, p);
    let (link, starts): (&[u32], &[u32]) = (&s.link, &s.link_start);
    while let Some((d, x)) = heap.pop() {
        if d > near[&x] {
            continue;
        }
        if hit(x) {
            return true;
        }
        let xi = x as usize;
        for h in starts[xi]..starts[xi + 1] {
            let y = link[h as usize];
            let nd = d + lengths[h as usize] + seal_penalty(s, xi, y as usize);
            if nd <= delta && near.get(&y).map_or(true, |&e| nd < e) {
                near.insert(y, nd);
                heap.push(nd, y);
            }
        }
    }
    false
}

/// A net of roots: every vertex within `delta` (along edges) of a root. Vertices are taken
/// in id order (the sweep order, so roots come in height bands) and one becomes a root when
/// no root so far is within `delta`; a multi-source Dijkstra from the roots so far, pruned
/// where it does not bring a vertex closer, keeps each vertex's distance to the nearest.
pub(super) fn net(s: &Surface, lengths: &[f64], delta: f64) -> Vec<u32> {
    let n = s.vertex_count();
    let mut near: Array<f64> = s.store().filled(n, f64::INFINITY);
    let mut heap = Heap::default();
    let mut roots = Vec::new();
    let (link, starts): (&[u32], &[u32]) = (&s.link, &s.link_start);
    for v in 0..n {
        if near[v] <= delta {
            continue;
        }
        roots.push(v as u32);
        heap.clear();
        near[v] = 0.0;
        heap.push(0.0, v as u32);
        while let Some((d, x)) = heap.pop() {
            let xi = x as usize;
            if d > near[xi] {
                continue;
            }
            for h in starts[xi]..starts[xi + 1] {
                let y = link[h as usize];
                let nd = d + lengths[h as usize] + seal_penalty(s, xi, y as usize);
                if nd <= delta && nd < near[y as usize] {
                    near[y as usize] = nd;
                    heap.push(nd, y);
                }
            }
        }
    }
    roots
}
