//! Step 6: tightening, the paper's Algorithm 2, for handles and for tunnels alike.
//!
//! A family (g handles, or g tunnels) spans a g-dimensional subspace S of H1(M). Each round
//! grows shortest-path trees from a few base points; every edge `(u, v)` outside a tree
//! closes a canonical loop (the tree paths from the root to `u` and to `v`, and the edge),
//! whose class is `A(u) ^ a(uv) ^ A(v)` with `A(x)` the XOR of the annotations along the tree
//! path to `x` ([`classes`]: the annotations of [`crate::annotation`] on the rotation
//! system's half-edges, without an edge table). The loops whose class lies in S are candidates; with
//! the current family among them, the first g independent candidates by length are the next
//! family. Rounds stop when the total length stops decreasing.
//!
//! The cost cuts of `../shared/notes/algorithm.md`: a canonical loop shorter than `L` has
//! both ends within `L / 2` of its root, so each tree stops at radius `L / 2` where `L` is
//! the longest loop of the current family (a longer candidate can never be chosen: the
//! current family, all shorter, already spans S); only the shortest candidate of each class
//! is kept; trees are independent and run in parallel. Ties of length are broken by fixed
//! keys (root, edge), so the result does not depend on the number of threads.
//!
//! Memory: edge lengths are computed where they are needed, from the positions (the
//! same formula, so the same bits, as a stored length), and classes are looked up by
//! half-edge, so beyond the surface and [`Classes`] each thread holds 20 bytes per vertex
//! for its tree and the classes of the ball it is growing.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

use rayon::prelude::*;

use crate::linking::z2;
use crate::loops::walk;
use crate::mesh::Points;
use crate::progress::{Observer, Silent};
use crate::storage::{Array, Store};
use crate::topology::surface::Surface;

pub mod classes;
pub use classes::Classes;

/// Options of the tightening.
#[derive(Debug, Clone, PartialEq)]
pub struct TightenOptions {
    /// The most rounds to run.
    pub max_rounds: u32,
    /// Stop when a round shortens the total by less than this fraction.
    pub tolerance: f64,
    /// Base points taken on each current loop for the next round (the paper takes 2).
    pub base_points_per_loop: usize,
    /// Roots spread over the whole surface, used in every round.
    pub spread_points: usize,
}

impl Default for TightenOptions {
    fn default() -> Self {
        TightenOptions {
            max_rounds: 100,
            tolerance: 1e-9,
            // Measured on the shared meshes (docs/benchmarks.md): 2 per loop and no spread
            // roots, as in the paper, leave handles up to 1.3x longer than the original
            // program's best run; 8 and 256 beat it on every mesh.
            base_points_per_loop: 8,
            spread_points: 256,
        }
    }
}

/// A loop as closed walks (Z2: several pieces sum).
pub type Walks = Vec<Vec<u32>>;

/// What tightening did to one family.
#[derive(Debug, Clone, PartialEq)]
pub struct Tightened {
    /// The new family, in order of length.
    pub loops: Vec<Walks>,
    /// Rounds run.
    pub rounds: u32,
    /// Total length before and after.
    pub before: f64,
    /// Total length after.
    pub after: f64,
}

fn xor(acc: &mut [u64], x: &[u64]) {
    for (a, b) in acc.iter_mut().zip(x) {
        *a ^= *b;
    }
}

/// A subspace of Z2^n in echelon form: membership and independence tests.
#[derive(Debug, Clone, Default)]
struct Echelon {
    rows: Vec<(usize, Vec<u64>)>, // (pivot bit, row)
}

impl Echelon {
    fn reduce(&self, x: &mut [u64]) {
        for (p, r) in &self.rows {
            if x[p / 64] >> (p % 64) & 1 == 1 {
                xor(x, r);
            }
        }
    }
    /// Adds `x` if independent; returns whether it was.
    fn insert(&mut self, x: &[u64]) -> bool {
        let mut y = x.to_vec();
        self.reduce(&mut y);
        let Some(p) = (0..y.len() * 64).find(|&b| y[b / 64] >> (b % 64) & 1 == 1) else {
            return false;
        };
        // Keep rows fully reduced on pivots so that `reduce` is one pass.
        for (_, r) in &mut self.rows {
            if r[p / 64] >> (p % 64) & 1 == 1 {
                xor(r, &y);
            }
        }
        self.rows.push((p, y));
        true
    }
}

/// The length tightening minimises: Euclidean, plus a penalty on the edges of seals (cones
/// over the input's holes) so that loops go around a hole rather than across it.
fn edge_length(s: &Surface, u: u32, v: u32) -> f64 {
    let (a, b) = (s.positions.get(u as usize), s.positions.get(v as usize));
    let d = ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt();
    match &s.seals {
        Some(seals)
            if seals.is_seal(s.global[u as usize]) || seals.is_seal(s.global[v as usize]) =>
        {
            d + seals.penalty
        }
        _ => d,
    }
}

fn walks_length(s: &Surface, w: &Walks) -> f64 {
    match s.seals {
        None => w.iter().map(|x| walk::length(&s.positions, x)).sum(),
        Some(_) => w
            .iter()
            .map(|x| {
                (0..x.len())
                    .map(|i| edge_length(s, x[i], x[(i + 1) % x.len()]))
                    .sum::<f64>()
            })
            .sum(),
    }
}

fn walks_class(s: &Surface, ann: &Classes, w: &Walks) -> Vec<u64> {
    let mut c = vec![0u64; ann.words()];
    for x in w {
        xor(
            &mut c,
            &ann.walk_class(s, x)
                .expect("loops are closed walks on the surface"),
        );
    }
    c
}

/// A candidate loop: its length, its tie-breaking key, its class, and how to build it.
#[derive(Debug, Clone)]
struct Candidate {
    length: f64,
    /// `(root, u, v)` for a canonical loop; `(u32::MAX, i, 0)` for current loop `i`.
    key: (u32, u32, u32),
    class: Vec<u64>,
}

impl Candidate {
    fn cmp(&self, other: &Self) -> Ordering {
        self.length
            .total_cmp(&other.length)
            .then(self.key.cmp(&other.key))
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Queued(f64, u32);
impl Eq for Queued {}
impl PartialOrd for Queued {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Queued {
    // A min-heap on (distance, vertex).
    fn cmp(&self, o: &Self) -> Ordering {
        o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
    }
}

/// The linear test "is this class in the family's span S": the g functionals that vanish on
/// S, applied to every edge's annotation once, so that a candidate's test is a XOR of three
/// short vectors instead of an elimination.
struct Projection {
    /// Words per projected vector.
    words: usize,
    /// Per non-zero class row (see [`Classes::row`]): its projection.
    edge: Array<u64>,
}

impl Projection {
    fn new(store: &Store, ann: &Classes, span: &Echelon, g: usize) -> Projection {
        let n = 2 * ann.genus();
        let rows: Vec<z2::BitVec> = span
            .rows
            .iter()
            .map(|(_, r)| {
                z2::BitVec::from_ones(n, (0..n).filter(|&b| r[b / 64] >> (b % 64) & 1 == 1))
            })
            .collect();
        // Functionals f with s . f = 0 for every s in S: the kernel of the g x 2g matrix.
        let s = z2::BitMatrix::from_rows(n, rows);
        let functionals = z2::left_kernel(&s.transpose());
        debug_assert_eq!(functionals.len(), n - g);
        let words = functionals.len().div_ceil(64).max(1);
        let fs: Vec<&[u64]> = functionals.iter().map(|f| f.words()).collect();
        let mut edge: Array<u64> = store.zeroed(ann.nonzero_rows() * words);
        edge.par_chunks_mut(words).enumerate().for_each(|(r, out)| {
            let a = ann.row_class(r);
            for (k, f) in fs.iter().enumerate() {
                let parity = a
                    .iter()
                    .zip(f.iter())
                    .map(|(x, y)| (x & y).count_ones())
                    .sum::<u32>()
                    & 1;
                out[k / 64] |= (parity as u64) << (k % 64);
            }
        });
        Projection { words, edge }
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
fn seal_penalty(s: &Surface, u: usize, v: usize) -> f64 {
    match &s.seals {
        Some(seals) if seals.is_seal(s.global[u]) || seals.is_seal(s.global[v]) => seals.penalty,
        _ => 0.0,
    }
}

/// One vertex the tree has reached.
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
struct Node {
    dist: f64,
    parent: u32,
    /// The half-edge from the parent.
    edge: u32,
    /// Position in `settled` (`u32::MAX`: not settled).
    slot: u32,
    /// The entry of the tree path's classes in `class` and `proj`, shared with the parent
    /// when the edge from it has class zero (most edges: a few per cent carry a class).
    cls: u32,
}

/// Scratch arrays of one shortest-path tree, reused across trees of a thread; only the
/// entries of the vertices in `nodes` are valid and reset.
///
/// The only per-vertex array is `at`, 4 bytes per vertex from the surface's store; what a
/// vertex of the tree needs (its distance, parent, settling order and classes) lives in
/// `nodes`, 24 bytes per vertex reached (and 4 in `settled`), and the classes of the tree
/// paths (`8 * (words + pwords)` bytes each) once per settled vertex whose parent edge has a
/// non-zero class, shared down the tree otherwise. So a tree's memory follows its radius,
/// not the mesh: two threads' trees on a 1M-vertex mesh cost 8 bytes per vertex instead of
/// 40, and a ball of 90K vertices on the genus-176 lattice 2.5 MB instead of 9 MB.
struct Scratch {
    /// Index in `nodes` of each vertex reached (`u32::MAX`: not reached).
    at: Array<u32>,
    /// The root first; the vertex of any other is the far end of its [`Node::edge`] (so no
    /// list of the vertices reached is kept for the reset). A store array, as are the
    /// others: a ball reaches up to 2.8M vertices on the 21.87M-triangle lattice, 67 MB a
    /// thread that spills under a budget instead of staying on the heap.
    nodes: Array<Node>,
    root: u32,
    /// Full classes of tree paths, by [`Node::cls`] (a store array: a ball of millions of
    /// vertices on a huge mesh spills rather than exhausting the budget).
    class: Array<u64>,
    /// Projected classes of tree paths, by [`Node::cls`].
    proj: Array<u64>,
    settled: Array<u32>,
}

const UNSEEN: u32 = u32::MAX;

impl Scratch {
    fn new(s: &Surface) -> Self {
        let (store, n) = (s.store(), s.vertex_count());
        Scratch {
            at: store.filled(n, UNSEEN),
            nodes: store.with_capacity(0),
            root: UNSEEN,
            class: store.with_capacity(0),
            proj: store.with_capacity(0),
            settled: store.with_capacity(0),
        }
    }

    fn reset(&mut self, link: &[u32]) {
        for (i, n) in self.nodes.iter().enumerate() {
            let v = if i == 0 {
                self.root
            } else {
                link[n.edge as usize]
            };
            self.at[v as usize] = UNSEEN;
        }
        self.nodes.clear();
        self.class.clear();
        self.proj.clear();
        self.settled.clear();
    }

    /// The node of a vertex the tree has reached.
    #[inline]
    fn node(&self, v: u32) -> Option<&Node> {
        match self.at[v as usize] {
            UNSEEN => None,
            i => Some(&self.nodes[i as usize]),
        }
    }

    /// Grows the shortest-path tree from `root` up to `radius` (ties by vertex id, and of
    /// equal paths by the smaller parent, so the tree depends on the input alone), with the
    /// class of every tree path; or, with `until = Some([u, v])`, only until `u` and `v` are
    /// both settled and without the classes: a settled vertex's tree path is final, so the paths
    /// to `u` and `v` are those of the full tree (this rebuilds a chosen candidate's walk).
    #[allow(clippy::too_many_arguments)]
    fn grow_until(
        &mut self,
        s: &Surface,
        ann: &Classes,
        proj: &Projection,
        root: u32,
        radius: f64,
        until: Option<[u32; 2]>,
    ) {
        self.reset(&s.link);
        self.root = root;
        let mut waiting = until.map_or(0, |[u, v]| 1 + (u != v) as usize);
        let (w, pw) = (ann.words(), proj.words);
        // Plain slices for the hot loop: an `Array` dereference checks its backing, and
        // the compiler cannot hoist that check out of a loop that writes through `self`.
        let Scratch {
            at,
            nodes,
            class,
            proj: pclass,
            settled,
            ..
        } = self;
        let at: &mut [u32] = at;
        let (link, starts, positions): (&[u32], &[u32], Points) =
            (&s.link, &s.link_start, s.positions.points());
        let pedge: &[u64] = &proj.edge;
        let mut heap = BinaryHeap::new();
        at[root as usize] = 0;
        nodes.push(Node {
            dist: 0.0,
            parent: UNSEEN,
            edge: 0,
            slot: UNSEEN,
            cls: 0,
        });
        heap.push(Queued(0.0, root));
        while let Some(Queued(d, x)) = heap.pop() {
            let xi = x as usize;
            let tx = at[xi] as usize;
            let Node {
                dist,
                parent: p,
                edge: e,
                slot,
                ..
            } = nodes[tx];
            if slot != UNSEEN || d > dist {
                continue;
            }
            if d > radius {
                break;
            }
            nodes[tx].slot = settled.len() as u32;
            settled.push(x);
            if let Some([u, v]) = until {
                if x == u || x == v {
                    waiting -= 1;
                    if waiting == 0 {
                        break;
                    }
                }
            }
            if until.is_some() {
                // No classes needed.
            } else if p == UNSEEN {
                for _ in 0..w {
                    class.push(0);
                }
                for _ in 0..pw {
                    pclass.push(0);
                }
            } else {
                let pi = nodes[at[p as usize] as usize].cls as usize;
                nodes[tx].cls = match ann.row(e) {
                    // A zero edge: the parent's path classes.
                    None => pi as u32,
                    Some(r) => {
                        let a = ann.row_class(r);
                        for (k, &x) in a.iter().enumerate() {
                            let y = class[pi * w + k] ^ x;
                            class.push(y);
                        }
                        for k in 0..pw {
                            let y = pclass[pi * pw + k] ^ pedge[r * pw + k];
                            pclass.push(y);
                        }
                        (class.len() / w.max(1) - 1) as u32
                    }
                };
            }
            let px = positions.get(xi);
            for h in starts[xi]..starts[xi + 1] {
                let y = link[h as usize];
                let yi = y as usize;
                let ty = at[yi];
                if ty != UNSEEN && nodes[ty as usize].slot != UNSEEN {
                    continue;
                }
                let nd = d + distance(px, positions.get(yi)) + seal_penalty(s, xi, yi);
                if ty == UNSEEN {
                    at[yi] = nodes.len() as u32;
                    nodes.push(Node {
                        dist: nd,
                        parent: x,
                        edge: h,
                        slot: UNSEEN,
                        cls: 0,
                    });
                    heap.push(Queued(nd, y));
                } else {
                    let n = &mut nodes[ty as usize];
                    if nd < n.dist || (nd == n.dist && x < n.parent) {
                        n.dist = nd;
                        n.parent = x;
                        n.edge = h;
                        heap.push(Queued(nd, y));
                    }
                }
            }
        }
    }

    /// The tree path from `x` up to the root, `x` first.
    fn path_to_root(&self, mut x: u32) -> Vec<u32> {
        let mut p = vec![x];
        while let Some(n) = self.node(x).filter(|n| n.parent != UNSEEN) {
            x = n.parent;
            p.push(x);
        }
        p
    }
}

/// The shortest canonical candidate of each class of the span, from the tree at `root`.
fn candidates(
    s: &Surface,
    ann: &Classes,
    proj: &Projection,
    t: &mut Scratch,
    root: u32,
    limit: f64,
) -> Vec<Candidate> {
    t.grow_until(s, ann, proj, root, limit / 2.0, None);
    let (w, pw) = (ann.words(), proj.words);
    let (link, starts, positions): (&[u32], &[u32], Points) =
        (&s.link, &s.link_start, s.positions.points());
    let (at, nodes): (&[u32], &[Node]) = (&t.at, &t.nodes);
    let pedge: &[u64] = &proj.edge;
    let mut best: HashMap<Vec<u64>, Candidate> = HashMap::new();
    for &u in &t.settled {
        let ui = u as usize;
        let nu = nodes[at[ui] as usize];
        let (du, su) = (nu.dist, nu.cls as usize);
        for h in starts[ui]..starts[ui + 1] {
            let v = link[h as usize];
            let vi = v as usize;
            if v <= u || at[vi] == UNSEEN || nu.parent == v {
                continue;
            }
            let nv = nodes[at[vi] as usize];
            if nv.slot == UNSEEN || nv.parent == u {
                continue;
            }
            // Both tree paths of one class across an edge of class zero (most pairs): the
            // loop is null, known before its length is measured.
            let row = ann.row(h);
            if su == nv.cls as usize && row.is_none() {
                continue;
            }
            let length = du
                + distance(positions.get(ui), positions.get(vi))
                + seal_penalty(s, ui, vi)
                + nv.dist;
            if length >= limit {
                continue;
            }
            let e = h;
            let sv = nv.cls as usize;
            // In the span iff the projection vanishes.
            let pe = |k: usize| row.map_or(0, |r| pedge[r * pw + k]);
            if (0..pw).any(|k| t.proj[su * pw + k] ^ t.proj[sv * pw + k] ^ pe(k) != 0) {
                continue;
            }
            // Most edges close null loops: test for zero before allocating the class.
            let a = ann.class_of(e);
            let class_word = |k: usize| t.class[su * w + k] ^ t.class[sv * w + k] ^ a[k];
            if (0..w).all(|k| class_word(k) == 0) {
                continue;
            }
            let c: Vec<u64> = (0..w).map(class_word).collect();
            let cand = Candidate {
                length,
                key: (root, u, v),
                class: c,
            };
            match best.get(&cand.class) {
                Some(b) if b.cmp(&cand) != Ordering::Greater => {}
                _ => {
                    best.insert(cand.class.clone(), cand);
                }
            }
        }
    }
    let mut out: Vec<Candidate> = best.into_values().collect();
    out.sort_by(|a, b| a.cmp(b));
    out
}

/// Builds the closed walk of canonical candidate `(root, u, v)`.
fn materialize(
    s: &Surface,
    ann: &Classes,
    proj: &Projection,
    t: &mut Scratch,
    key: (u32, u32, u32),
    limit: f64,
) -> Vec<u32> {
    let (root, u, v) = key;
    t.grow_until(s, ann, proj, root, limit / 2.0, Some([u, v]));
    let mut w = t.path_to_root(u);
    w.reverse(); // root .. u
    let back = t.path_to_root(v); // v .. root
    w.extend(&back[..back.len() - 1]);
    walk::reduce(w)
}

/// Base points for the next round: up to `per_loop` vertices of each loop, evenly spread
/// along it and shifted a little each round so that new trees are tried.
fn base_points(family: &[Walks], round: u32, per_loop: usize) -> Vec<u32> {
    let mut points = Vec::new();
    for l in family {
        for w in l {
            let n = w.len();
            let k = per_loop.min(n).max(1);
            let phase = round as usize % n.max(1);
            for i in 0..k {
                points.push(w[(phase + i * n / k) % n]);
            }
        }
    }
    points.sort_unstable();
    points.dedup();
    points
}

/// `k` vertices spread over the surface by farthest-point sampling (Euclidean, from vertex
/// 0): roots for trees away from the current loops, where a shorter loop of the same classes
/// may lie that no tree on the current loops can reach.
fn spread_points(s: &Surface, k: usize) -> Vec<u32> {
    let n = s.vertex_count();
    if n == 0 || k == 0 {
        return Vec::new();
    }
    let d2 = |a: [f64; 3], b: [f64; 3]| {
        (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)
    };
    let mut nearest: Array<f64> = s.store().filled(n, f64::INFINITY);
    let mut points = Vec::with_capacity(k);
    let mut next = 0u32;
    let at = s.positions.points();
    for _ in 0..k.min(n) {
        points.push(next);
        let p = s.positions.get(next as usize);
        let mut far = (0.0, 0u32);
        for (v, d) in nearest.iter_mut().enumerate() {
            *d = d.min(d2(p, at.get(v)));
            if *d > far.0 {
                far = (*d, v as u32);
            }
        }
        next = far.1;
    }
    points
}

/// Tightens one family whose classes span a subspace of H1(M); `seeds` are the base points of
/// the first round (the lowest points of the loops, in the paper).
///
/// # Complexity
/// Per round: one radius-bounded Dijkstra per base point (O(b log b) for a ball of b
/// vertices), O(g / 32) per candidate edge for its class; candidates are kept one per class.
pub fn tighten(
    s: &Surface,
    ann: &Classes,
    family: &[Walks],
    seeds: &[u32],
    options: &TightenOptions,
) -> Tightened {
    tighten_observed(s, ann, family, seeds, options, &Silent)
}

/// [`tighten`], reporting each round's trees to `observer` (as work added, then done).
pub fn tighten_observed(
    s: &Surface,
    ann: &Classes,
    family: &[Walks],
    seeds: &[u32],
    options: &TightenOptions,
    observer: &dyn Observer,
) -> Tightened {
    let g = family.len();
    let mut span = Echelon::default();
    for l in family {
        span.insert(&walks_class(s, ann, l));
    }
    let mut current: Vec<Walks> = family.to_vec();
    let before: f64 = current.iter().map(|l| walks_length(s, l)).sum();
    let mut total = before;
    let mut rounds = 0;
    let proj = Projection::new(s.store(), ann, &span, g);
    // A root's candidates change from round to round only through the limit, so the best
    // candidate of each class found so far is pooled, and a root is grown again only when
    // the limit has grown past the one it was grown with.
    let mut pool: HashMap<Vec<u64>, Candidate> = HashMap::new();
    // By root: the roots are few (seeds, base points, spread points), a map beats an array
    // of the mesh's size.
    let mut grown_with: HashMap<u32, f64> = HashMap::new();
    let spread = spread_points(s, options.spread_points);
    let mut pending: Vec<u32> = seeds.to_vec();
    // Radius schedule: Step 5's loops can be very long, and full trees from every root would
    // cost O(roots x n); short loops are what is sought, so the limit starts at a few times
    // the shortest loop and doubles each round up to the longest loop (a candidate longer
    // than that can never be chosen).
    let shortest = current
        .iter()
        .map(|l| walks_length(s, l))
        .fold(f64::INFINITY, f64::min);
    let mut reach = 1.5 * shortest;
    while rounds < options.max_rounds {
        rounds += 1;
        let lengths: Vec<f64> = current.iter().map(|l| walks_length(s, l)).collect();
        let longest = lengths.iter().cloned().fold(0.0, f64::max) * (1.0 + 1e-12);
        let limit = longest.min(reach);
        if rounds > 1 {
            // Spread roots from round 2 on, once round 1 has shortened the loops; each is
            // grown again only when the limit has grown.
            pending.extend(&spread);
        }
        pending.sort_unstable();
        pending.dedup();
        let roots: Vec<u32> = pending
            .drain(..)
            .filter(|p| grown_with.get(p).map_or(true, |&l| l < limit))
            .collect();
        for &p in &roots {
            grown_with.insert(p, limit);
        }
        observer.add_work(roots.len() as u64);
        let found: Vec<Vec<Candidate>> = roots
            .par_iter()
            .map_init(
                || Scratch::new(s),
                |t, &p| {
                    let c = candidates(s, ann, &proj, t, p, limit);
                    observer.advance(1);
                    c
                },
            )
            .collect();
        for c in found.into_iter().flatten() {
            match pool.get(&c.class) {
                Some(b) if b.cmp(&c) != Ordering::Greater => {}
                _ => {
                    pool.insert(c.class.clone(), c);
                }
            }
        }
        let mut all: Vec<Candidate> = current
            .iter()
            .enumerate()
            .map(|(i, l)| Candidate {
                length: lengths[i],
                key: (u32::MAX, i as u32, 0),
                class: walks_class(s, ann, l),
            })
            .collect();
        all.extend(pool.values().filter(|c| c.length < longest).cloned());
        all.sort_by(|a, b| a.cmp(b));
        let mut chosen = Echelon::default();
        let mut picked: Vec<Candidate> = Vec::new();
        for c in all {
            if picked.len() == g {
                break;
            }
            if chosen.insert(&c.class) {
                picked.push(c);
            }
        }
        // The walks of the new candidates, one tree each, in parallel.
        let walks: Vec<Walks> = picked
            .par_iter()
            .map_init(
                || None,
                |t: &mut Option<Scratch>, c| {
                    if c.key.0 == u32::MAX {
                        current[c.key.1 as usize].clone()
                    } else {
                        let t = t.get_or_insert_with(|| Scratch::new(s));
                        vec![materialize(s, ann, &proj, t, c.key, c.length * 2.0)]
                    }
                },
            )
            .collect();
        let next: Vec<(Candidate, Walks)> = picked.into_iter().zip(walks).collect();
        let new_total: f64 = next.iter().map(|(_, w)| walks_length(s, w)).sum();
        let improved = next.len() == g && new_total < total * (1.0 - options.tolerance);
        if improved {
            total = new_total;
            current = next.into_iter().map(|(_, w)| w).collect();
            pending = base_points(&current, rounds, options.base_points_per_loop);
        } else if rounds == 1 {
            // The spread roots have not been tried yet.
            pending = base_points(&current, rounds, options.base_points_per_loop);
        } else if reach < longest {
            // Nothing shorter within this radius: deepen, and grow the roots seen so far
            // again with the larger limit.
            reach *= 2.0;
            pending = base_points(&current, rounds, options.base_points_per_loop);
            pending.extend(seeds);
        } else {
            break;
        }
    }
    current.sort_by(|a, b| walks_length(s, a).total_cmp(&walks_length(s, b)));
    Tightened {
        loops: current,
        rounds,
        before,
        after: total,
    }
}
