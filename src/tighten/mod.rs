//! Step 6: tightening, the paper's Algorithm 2, for handles and for tunnels alike.
//!
//! A family (g handles, or g tunnels) spans a g-dimensional subspace S of H1(M). Each round
//! grows shortest-path trees from a few base points; every edge `(u, v)` outside a tree
//! closes a canonical loop (the tree paths from the root to `u` and to `v`, and the edge),
//! whose class is `A(u) ^ a(uv) ^ A(v)` with `A(x)` the XOR of the annotations along the tree
//! path to `x` ([`crate::annotation`]). The loops whose class lies in S are candidates; with
//! the current family among them, the first g independent candidates by length are the next
//! family. Rounds stop when the total length stops decreasing.
//!
//! The cost cuts of `../shared/notes/algorithm.md`: a canonical loop shorter than `L` has
//! both ends within `L / 2` of its root, so each tree stops at radius `L / 2` where `L` is
//! the longest loop of the current family (a longer candidate can never be chosen: the
//! current family, all shorter, already spans S); only the shortest candidate of each class
//! is kept; trees are independent and run in parallel. Ties of length are broken by fixed
//! keys (root, edge), so the result does not depend on the number of threads.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

use rayon::prelude::*;

use crate::annotation::Annotation;
use crate::loops::walk;
use crate::topology::surface::Surface;

/// Options of the tightening.
#[derive(Debug, Clone, PartialEq)]
pub struct TightenOptions {
    /// The most rounds to run.
    pub max_rounds: u32,
    /// Stop when a round shortens the total by less than this fraction.
    pub tolerance: f64,
}

impl Default for TightenOptions {
    fn default() -> Self {
        TightenOptions {
            max_rounds: 100,
            tolerance: 1e-9,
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
    fn contains(&self, x: &[u64]) -> bool {
        let mut y = x.to_vec();
        self.reduce(&mut y);
        y.iter().all(|&w| w == 0)
    }
}

fn edge_length(s: &Surface, u: u32, v: u32) -> f64 {
    let (a, b) = (s.positions[u as usize], s.positions[v as usize]);
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn walks_length(s: &Surface, w: &Walks) -> f64 {
    w.iter().map(|x| walk::length(&s.positions, x)).sum()
}

fn walks_class(ann: &Annotation, w: &Walks) -> Vec<u64> {
    let mut c = vec![0u64; ann.words()];
    for x in w {
        xor(
            &mut c,
            &ann.walk_class(x)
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

/// A shortest-path tree from `root`, up to `radius`, with path annotations.
struct Tree {
    /// Settled vertices in order of distance.
    settled: Vec<u32>,
    dist: HashMap<u32, f64>,
    parent: HashMap<u32, u32>,
    class: HashMap<u32, Vec<u64>>,
}

fn grow(s: &Surface, ann: &Annotation, root: u32, radius: f64) -> Tree {
    let mut dist: HashMap<u32, f64> = HashMap::new();
    let mut parent: HashMap<u32, u32> = HashMap::new();
    let mut class: HashMap<u32, Vec<u64>> = HashMap::new();
    let mut settled = Vec::new();
    let mut done: HashMap<u32, ()> = HashMap::new();
    let mut heap = BinaryHeap::new();
    dist.insert(root, 0.0);
    heap.push(Queued(0.0, root));
    while let Some(Queued(d, x)) = heap.pop() {
        if done.contains_key(&x) || d > dist[&x] {
            continue;
        }
        if d > radius {
            break;
        }
        done.insert(x, ());
        settled.push(x);
        let c = match parent.get(&x) {
            None => vec![0u64; ann.words()],
            Some(&p) => {
                let mut c = class[&p].clone();
                xor(&mut c, ann.edge_class(p, x).expect("tree edges are edges"));
                c
            }
        };
        class.insert(x, c);
        for &y in s.neighbours(x) {
            if done.contains_key(&y) {
                continue;
            }
            let nd = d + edge_length(s, x, y);
            let better = match dist.get(&y) {
                None => true,
                // Ties by the parent's id, so the tree is a function of the input alone.
                Some(&old) => nd < old || (nd == old && x < parent[&y]),
            };
            if better {
                dist.insert(y, nd);
                parent.insert(y, x);
                heap.push(Queued(nd, y));
            }
        }
    }
    Tree {
        settled,
        dist,
        parent,
        class,
    }
}

/// The tree path from `x` up to the root, `x` first.
fn path_to_root(t: &Tree, mut x: u32) -> Vec<u32> {
    let mut p = vec![x];
    while let Some(&y) = t.parent.get(&x) {
        p.push(y);
        x = y;
    }
    p
}

/// The shortest canonical candidates of each class of `span` from the tree at `root`.
fn candidates(
    s: &Surface,
    ann: &Annotation,
    span: &Echelon,
    root: u32,
    limit: f64,
) -> Vec<Candidate> {
    let t = grow(s, ann, root, limit / 2.0);
    let mut best: HashMap<Vec<u64>, Candidate> = HashMap::new();
    for &u in &t.settled {
        let du = t.dist[&u];
        for &v in s.neighbours(u) {
            if v <= u || !t.class.contains_key(&v) {
                continue;
            }
            if t.parent.get(&v) == Some(&u) || t.parent.get(&u) == Some(&v) {
                continue;
            }
            let length = du + edge_length(s, u, v) + t.dist[&v];
            if length >= limit {
                continue;
            }
            let mut c = t.class[&u].clone();
            xor(&mut c, &t.class[&v]);
            xor(
                &mut c,
                ann.edge_class(u, v).expect("neighbours share an edge"),
            );
            if c.iter().all(|&w| w == 0) || !span.contains(&c) {
                continue;
            }
            let cand = Candidate {
                length,
                key: (root, u, v),
                class: c.clone(),
            };
            match best.get(&c) {
                Some(b) if b.cmp(&cand) != Ordering::Greater => {}
                _ => {
                    best.insert(c, cand);
                }
            }
        }
    }
    let mut out: Vec<Candidate> = best.into_values().collect();
    out.sort_by(|a, b| a.cmp(b));
    out
}

/// Builds the closed walk of canonical candidate `(root, u, v)`.
fn materialize(s: &Surface, ann: &Annotation, root: u32, u: u32, v: u32, limit: f64) -> Vec<u32> {
    let t = grow(s, ann, root, limit / 2.0);
    let mut w = path_to_root(&t, u);
    w.reverse(); // root .. u
    let back = path_to_root(&t, v); // v .. root
    w.extend(&back[..back.len() - 1]);
    walk::reduce(w)
}

/// Base points for the next round: two vertices of each loop, spread along it, shifted a
/// little each round so that new trees are tried.
fn base_points(family: &[Walks], round: u32) -> Vec<u32> {
    let mut points = Vec::new();
    for l in family {
        let w = &l[0];
        let n = w.len();
        let phase = (round as usize * 7) % n.max(1);
        points.push(w[phase % n]);
        points.push(w[(phase + n / 2) % n]);
    }
    points.sort_unstable();
    points.dedup();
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
    ann: &Annotation,
    family: &[Walks],
    seeds: &[u32],
    options: &TightenOptions,
) -> Tightened {
    let g = family.len();
    let mut span = Echelon::default();
    for l in family {
        span.insert(&walks_class(ann, l));
    }
    let mut current: Vec<Walks> = family.to_vec();
    let before: f64 = current.iter().map(|l| walks_length(s, l)).sum();
    let mut total = before;
    let mut rounds = 0;
    let mut points: Vec<u32> = seeds.to_vec();
    points.sort_unstable();
    points.dedup();
    while rounds < options.max_rounds {
        rounds += 1;
        let lengths: Vec<f64> = current.iter().map(|l| walks_length(s, l)).collect();
        let limit = lengths.iter().cloned().fold(0.0, f64::max) * (1.0 + 1e-12);
        let mut all: Vec<Candidate> = current
            .iter()
            .enumerate()
            .map(|(i, l)| Candidate {
                length: lengths[i],
                key: (u32::MAX, i as u32, 0),
                class: walks_class(ann, l),
            })
            .collect();
        let found: Vec<Vec<Candidate>> = points
            .par_iter()
            .map(|&p| candidates(s, ann, &span, p, limit))
            .collect();
        all.extend(found.into_iter().flatten());
        all.sort_by(|a, b| a.cmp(b));
        let mut chosen = Echelon::default();
        let mut next: Vec<(Candidate, Walks)> = Vec::new();
        for c in all {
            if next.len() == g {
                break;
            }
            if chosen.insert(&c.class) {
                let w = if c.key.0 == u32::MAX {
                    current[c.key.1 as usize].clone()
                } else {
                    vec![materialize(s, ann, c.key.0, c.key.1, c.key.2, limit)]
                };
                next.push((c, w));
            }
        }
        let new_total: f64 = next.iter().map(|(_, w)| walks_length(s, w)).sum();
        if next.len() < g || new_total >= total * (1.0 - options.tolerance) {
            break;
        }
        total = new_total;
        current = next.into_iter().map(|(_, w)| w).collect();
        points = base_points(&current, rounds);
    }
    current.sort_by(|a, b| walks_length(s, a).total_cmp(&walks_length(s, b)));
    Tightened {
        loops: current,
        rounds,
        before,
        after: total,
    }
}
