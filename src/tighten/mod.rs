//! Step 6: tightening, the paper's Algorithm 2, for the handles and the tunnels at once.
//!
//! Handles span a g-dimensional subspace H of H1(M), tunnels a subspace T, and H1(M) =
//! H + T. Shortest-path trees from a set of roots give canonical loops (an edge `(u, v)` off
//! the tree and the tree paths to `u` and `v`; the part the two paths share cancels, see
//! `tree`); a loop whose class lies in H is a handle candidate, one in T a tunnel
//! candidate, one in neither is dropped. Per family, with the current loops among the
//! candidates, the first g independent candidates by length are the next family (the
//! matroid greedy: the shortest basis of the family's subspace that the candidates hold).
//! One tree serves both families (`coords`).
//!
//! # Which roots
//! The intersection form pairs H and T perfectly and vanishes on each (H and T are
//! isotropic: a handle links nothing pushed outward, so `h . h' = Lk(h, h'+) + Lk(h, h'-)
//! = 0`). So every handle crosses some loop of any tunnel basis an odd number of times, at a
//! vertex, and every tunnel crosses some handle of any handle basis. A loop that is *tight*
//! (each of its arcs up to half its length is a shortest path: the loops of a shortest
//! homology basis are, and so are short loops around thin handles and holes) is a canonical
//! loop of the tree at each of its vertices. Hence the roots are the vertices of the current
//! loops: those of the tunnels, grown to half the longest handle, find every tight handle
//! that could enter the family, and the handles' vertices, grown to half the longest tunnel,
//! every such tunnel. Rounds repeat with the new loops' vertices until no root is left to
//! grow. Intersection numbers depend on classes alone, so a loop of one family whose dual
//! (the sum of the other family's loops it must cross) is spanned by loops rooted in an
//! earlier round, to at least half its length, is already covered by those roots: the new
//! loops need none for it (`Run::along_radii`), and only trees confined to a small band
//! around it still search near it. At that point the result is a fixed point with this
//! guarantee: **every tight loop
//! of the exhaustive answer (below) is among the candidates, so when the exhaustive answer
//! consists of tight loops, the default mode returns a family of the same total length.**
//! Without tightness the guarantee is void; on every shared mesh where the exhaustive mode
//! was run the default comes within 0.1 % of it (docs/benchmarks.md has the table and the
//! command). The default takes the roots along a loop every `refine_spacing * R`, not at
//! every vertex, skips those near a root already grown as far, and follows each loop's best
//! crossing by local windows confined to a band around the loop it found (see
//! `Run::refining_roots`), so the guarantee above holds for `refine_spacing = 0`.
//!
//! `HANTUN_TIGHTEN_DEBUG=1` prints each batch of trees on stderr (roots, radius, settled
//! vertices, seconds) and the time of the steps between them, for benchmarks.
//!
//! The first round starts from Step 5's loops, which are long: a lock step of all roots at
//! one radius `R` that doubles (roots spread along the loops every `spacing * R`, plus
//! Step 3's saddles), stopping as soon as the candidates no longer than `2R` span both
//! families (a canonical loop of length at most `2R` has both ends within `R` of its root,
//! so these are all the candidates of the roots up to that length). Cost follows the
//! answer: balls of the radius of the loops that are sought, at roots near them.
//!
//! # Exhaustive mode
//! [`TightenMode::Exhaustive`] takes every vertex as a root, in the same lock step: the
//! greedy over every canonical loop of the surface, the best that Algorithm 2's candidates
//! can give (for meshes up to about 50K vertices; it measures the default's gap).
//!
//! # Determinism
//! Ties of length are broken by the fixed key `(root, u, v)`, candidates are kept per class
//! by that order whatever thread found them, and trees break their ties by vertex id: the
//! result does not depend on the number of threads.
//!
//! Memory: edge lengths are computed once, 8 bytes a half-edge from the surface's store (the
//! trees' hottest step reads them in order), and classes are looked up by half-edge, so
//! beyond the surface, [`Classes`] and the lengths each thread holds 4 bytes and a bit per
//! vertex and 32 per vertex of the ball it is growing. A candidate that is the best of its
//! class keeps its walk, taken from its tree when that tree is done, so the greedy step
//! does not grow trees again: one walk per class of the pool.

use std::cmp::Ordering;
use std::collections::HashMap;

use rayon::prelude::*;

use crate::loops::walk;
use crate::progress::{Observer, Silent};
use crate::topology::surface::Surface;

pub mod classes;
mod coords;
mod local;
mod pairing;
mod roots;
mod tree;
pub use classes::Classes;

use coords::{Coords, Echelon};
use local::{Local, LOCAL_MIN};
use tree::Tree;

/// How roots are chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TightenMode {
    /// Roots on the current loops, round after round (see the module docs).
    #[default]
    Fast,
    /// Every vertex a root: the best family Algorithm 2's candidates hold. Costs a tree per
    /// vertex; meant for meshes up to about 50K vertices, as a reference.
    Exhaustive,
}

/// Options of the tightening.
#[derive(Debug, Clone, PartialEq)]
pub struct TightenOptions {
    /// How roots are chosen.
    pub mode: TightenMode,
    /// The most rounds to run after the first (the lock step).
    pub max_rounds: u32,
    /// The first round's roots: a net with spacing `spacing * R` for radius `R`, then
    /// along the loops of the families found, as far apart.
    pub spacing: f64,
    /// Later rounds' roots along the current loops, every `refine_spacing * R` for the
    /// radius `R` they are grown to (0: every vertex).
    pub refine_spacing: f64,
}

impl Default for TightenOptions {
    fn default() -> Self {
        TightenOptions {
            mode: TightenMode::Fast,
            max_rounds: 100,
            spacing: 1.0,
            refine_spacing: 0.125,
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
    /// Total length before.
    pub before: f64,
    /// Total length after.
    pub after: f64,
}

/// The length tightening minimises: Euclidean, plus a penalty on the edges of seals (cones
/// over the input's holes) so that loops go around a hole rather than across it.
fn walks_length(s: &Surface, w: &Walks) -> f64 {
    match s.seals {
        None => w.iter().map(|x| walk::length(&s.positions, x)).sum(),
        Some(_) => w
            .iter()
            .map(|x| {
                (0..x.len())
                    .map(|i| tree::edge_weight(s, x[i], x[(i + 1) % x.len()]))
                    .sum::<f64>()
            })
            .sum(),
    }
}

fn walks_class(s: &Surface, ann: &Classes, w: &Walks) -> Vec<u64> {
    let mut c = vec![0u64; ann.words()];
    for x in w {
        coords::xor(
            &mut c,
            &ann.walk_class(s, x)
                .expect("loops are closed walks on the surface"),
        );
    }
    c
}

/// A canonical loop kept as the best of its class: its length, the key that rebuilds it
/// (and breaks ties), and its walk, taken from its tree when that tree is done.
#[derive(Debug, Clone, PartialEq)]
struct Cand {
    length: f64,
    root: u32,
    u: u32,
    v: u32,
    /// The band the tree was confined to ([`NO_BAND`]: none).
    band: u32,
    /// The closed walk (`None` until its tree has finished growing).
    walk: Option<std::sync::Arc<[u32]>>,
}

/// The band of a tree that was not confined.
const NO_BAND: u32 = u32::MAX;

/// A refining window, as a fraction of the spacing of the roots along a loop.
const WINDOW: f64 = 0.25;
/// The width of the band that confines the trees refining a loop, as a fraction of its
/// length (3/16: a quarter settled a twentieth more on heptoroid for the same totals on
/// every shared mesh, an eighth lost 0.003 % on rolling_stage's handles).
const BAND: f64 = 0.1875;
/// The width of the band of a local search around a loop whose dual was rooted before, as
/// a fraction of its length (narrower bands pass [`LOCAL_BAND`] more often and cost more).
const LOCAL_WIDTH: f64 = 0.25;
/// How near (as a fraction of the spacing) a root already grown makes a new one needless.
const NEAR: f64 = 0.5;
/// The largest band (as a fraction of the surface's vertices) in which a loop whose dual
/// was rooted before is still searched near (`Run::refining_roots`).
const LOCAL_BAND: f64 = 0.1;

impl Cand {
    fn key(&self) -> (u32, u32, u32, u32) {
        (self.root, self.u, self.v, self.band)
    }
    fn cmp(&self, o: &Self) -> Ordering {
        self.length
            .total_cmp(&o.length)
            .then(self.key().cmp(&o.key()))
    }
}

/// A loop the greedy step may choose: its length, its key (`(u32::MAX, i, 0, 0)` for
/// current loop `i`), its class, its walk when its tree gave it.
type Choice<'a> = (
    f64,
    (u32, u32, u32, u32),
    &'a [u64],
    Option<&'a std::sync::Arc<[u32]>>,
);

/// Which roots a level of the lock step grows: from the run, the radius, which families are
/// complete and the level.
type LevelRoots<'a> = dyn Fn(&Run<'_>, f64, &[bool], u32) -> Vec<u32> + 'a;

/// Per family: the best candidate of each class (adapted coordinates).
type Pool = Vec<HashMap<Box<[u64]>, Cand>>;

/// Keeps `c` if it is the best of its class in `map`; returns whether it was kept.
fn offer(map: &mut HashMap<Box<[u64]>, Cand>, class: &[u64], c: Cand) -> bool {
    match map.get_mut(class) {
        Some(b) => {
            if c.cmp(b) == Ordering::Less {
                *b = c;
                return true;
            }
            false
        }
        None => {
            map.insert(class.into(), c);
            true
        }
    }
}

fn merge(mut a: Pool, b: Pool) -> Pool {
    for (ma, mb) in a.iter_mut().zip(b) {
        for (k, c) in mb {
            offer(ma, &k, c);
        }
    }
    a
}

/// The roots of a refining round: free, and confined to bands.
struct Refining {
    roots: Vec<(u32, f64)>,
    confined: Vec<(u32, f64, u32)>,
}

/// One family in the making.
struct Family {
    loops: Vec<Walks>,
    lengths: Vec<f64>,
    /// Adapted coordinates of each loop's class.
    classes: Vec<Vec<u64>>,
    /// The root each loop was found from (`u32::MAX`: not found by a tree).
    roots: Vec<u32>,
    /// The key of the candidate each loop was built from (`Cand::key`; for a loop not
    /// found by a tree, one no candidate has).
    keys: Vec<(u32, u32, u32, u32)>,
    before: f64,
}

impl Family {
    fn total(&self) -> f64 {
        self.lengths.iter().sum()
    }
    /// Candidates at least this long can never enter the family: it already holds g
    /// independent loops that are all shorter.
    fn limit(&self) -> f64 {
        self.lengths.iter().cloned().fold(0.0, f64::max) * (1.0 + 1e-12)
    }
}

struct Run<'a> {
    s: &'a Surface,
    /// Edge lengths by half-edge ([`tree::lengths`]).
    lengths: crate::storage::Array<f64>,
    ann: &'a Classes,
    coords: Coords,
    families: Vec<Family>,
    pool: Pool,
    /// The radius each root was grown to.
    grown: HashMap<u32, f64>,
    /// The radius each root was grown to within a band.
    confined: HashMap<u32, f64>,
    /// The bands trees were confined to, each as the loop and the width that make it
    /// (`Tree::band`): kept small, made again where needed.
    bands: Vec<(Walks, f64)>,
    /// Per vertex of a loop: the vertices of that loop in its window, and the radius, to be
    /// grown when the vertex, as a root, finds a loop that is chosen.
    windows: HashMap<u32, Vec<(u32, f64)>>,
    /// Per family: the classes of the loops whose roots were grown in a refining round,
    /// with the radius they were grown to (see [`Run::along_radii`]).
    rooted: Vec<Vec<(Vec<u64>, f64)>>,
    observer: &'a dyn Observer,
}

impl Run<'_> {
    fn limits(&self) -> Vec<f64> {
        self.families.iter().map(Family::limit).collect()
    }

    /// Grows the trees of `roots` (each with its radius) that have not been grown that far
    /// and pools their candidates; returns how many were grown.
    fn grow(&mut self, roots: Vec<(u32, f64)>) -> usize {
        self.grow_banded(roots, Vec::new())
    }

    /// [`Run::grow`] with roots confined to a band (`(root, radius, band)`, an index into
    /// `self.bands`) besides the free ones.
    fn grow_banded(&mut self, roots: Vec<(u32, f64)>, confined: Vec<(u32, f64, u32)>) -> usize {
        let mut todo: Vec<(u32, f64, u32)> = roots
            .into_iter()
            .filter(|&(p, r)| self.grown.get(&p).map_or(true, |&g| g < r))
            .map(|(p, r)| (p, r, NO_BAND))
            .collect();
        todo.sort_by(|a, b| a.0.cmp(&b.0).then(b.1.total_cmp(&a.1)));
        todo.dedup_by_key(|x| x.0);
        for &(p, r, _) in &todo {
            self.grown.insert(p, r);
        }
        let mut banded: Vec<(u32, f64, u32)> = confined
            .into_iter()
            .filter(|&(p, r, _)| {
                self.grown.get(&p).map_or(true, |&g| g < r)
                    && self.confined.get(&p).map_or(true, |&g| g < r)
            })
            .collect();
        banded.sort_by(|a, b| a.0.cmp(&b.0).then(b.1.total_cmp(&a.1)).then(a.2.cmp(&b.2)));
        banded.dedup_by_key(|x| x.0);
        for &(p, r, _) in &banded {
            self.confined.insert(p, r);
        }
        banded.sort_by_key(|x| (x.2, x.0));
        todo.extend(banded);
        // One job per free root, and one per band with all its roots: a band is made where
        // its trees grow, so a thread holds one band at a time, not every band of the batch.
        let mut jobs: Vec<(u32, Vec<(u32, f64)>)> = Vec::new();
        for &(p, r, b) in &todo {
            match jobs.last_mut() {
                Some((lb, roots)) if b != NO_BAND && *lb == b => roots.push((p, r)),
                _ => jobs.push((b, vec![(p, r)])),
            }
        }
        let limits = self.limits();
        let (s, ann, coords, observer) = (self.s, self.ann, &self.coords, self.observer);
        let bands = &self.bands;
        let lengths: &[f64] = &self.lengths;
        let nf = self.families.len();
        observer.add_work(todo.len() as u64);
        let settled = std::sync::atomic::AtomicUsize::new(0);
        let free_settled = std::sync::atomic::AtomicUsize::new(0);
        let nfree = todo.iter().filter(|x| x.2 == NO_BAND).count();
        let t0 = std::time::Instant::now();
        let best = &self.pool;
        let found: Pool = jobs
            .par_iter()
            .fold(
                || (None::<Tree>, vec![HashMap::new(); nf]),
                |(t, mut pool), (band, roots)| {
                    let mut t = t.unwrap_or_else(|| Tree::new(s, lengths));
                    let members = bands.get(*band as usize).map(|(l, w)| t.band(s, l, *w));
                    // The classes whose best (in this fold) the tree found: their walks are
                    // taken from it once it is done, instead of growing it again to choose.
                    let mut fresh: Vec<(usize, Box<[u64]>)> = Vec::new();
                    for &(root, radius) in roots {
                        let mut emit = |f: tree::Found<'_>| {
                            let c = Cand {
                                length: f.length,
                                root,
                                u: f.u,
                                v: f.v,
                                band: *band,
                                walk: None,
                            };
                            // Only what beats the best before this batch can matter.
                            let beaten = best[f.family]
                                .get(f.class)
                                .map_or(true, |b| c.cmp(b) == Ordering::Less);
                            if beaten && offer(&mut pool[f.family], f.class, c) {
                                fresh.push((f.family, f.class.into()));
                            }
                        };
                        let with = Some((coords, &limits[..]));
                        let members = members.as_deref();
                        t.grow_emitting(s, ann, with, root, radius, None, members, &mut emit);
                        for (f, class) in fresh.drain(..) {
                            let c = pool[f].get_mut(&class).expect("offered above");
                            if c.walk.is_none() && c.root == root && c.band == *band {
                                c.walk = Some(t.loop_of(c.u, c.v).into());
                            }
                        }
                        settled.fetch_add(t.settled, std::sync::atomic::Ordering::Relaxed);
                        if members.is_none() {
                            free_settled.fetch_add(t.settled, std::sync::atomic::Ordering::Relaxed);
                        }
                        observer.advance(1);
                    }
                    (Some(t), pool)
                },
            )
            .map(|(_, pool)| pool)
            .reduce(|| vec![HashMap::new(); nf], merge);
        self.pool = merge(std::mem::take(&mut self.pool), found);
        if std::env::var_os("HANTUN_TIGHTEN_DEBUG").is_some() {
            let rmax = todo.iter().map(|x| x.1).fold(0.0, f64::max);
            eprintln!(
                "grow: {} roots ({nfree} free), radius <= {rmax:.4}, {} settled ({} free), {:.3} s, pool {:?}, limits {:?}",
                todo.len(),
                settled.into_inner(),
                free_settled.into_inner(),
                t0.elapsed().as_secs_f64(),
                self.pool.iter().map(|m| m.len()).collect::<Vec<_>>(),
                limits
            );
        }
        todo.len()
    }

    /// Whether the candidates (and current loops) no longer than `length` span family `f`.
    fn spanned_within(&self, f: usize, length: f64) -> bool {
        let fam = &self.families[f];
        let g = fam.loops.len();
        let mut e = Echelon::default();
        for (c, &l) in fam.classes.iter().zip(&fam.lengths) {
            if l <= length {
                e.insert(c);
            }
        }
        let mut by_length: Vec<(&Box<[u64]>, &Cand)> = self.pool[f]
            .iter()
            .filter(|(_, c)| c.length <= length)
            .collect();
        by_length.sort_by(|a, b| a.1.cmp(b.1));
        for (k, _) in by_length {
            if e.rank() == g {
                break;
            }
            e.insert(k);
        }
        e.rank() == g
    }

    /// The greedy step for every family. Returns whether any family got shorter.
    fn choose(&mut self) -> bool {
        let mut changed = false;
        for f in 0..self.families.len() {
            changed |= self.choose_family(f);
        }
        if std::env::var_os("HANTUN_TIGHTEN_DEBUG").is_some() {
            let totals: Vec<f64> = self.families.iter().map(Family::total).collect();
            eprintln!("totals: {totals:?}");
        }
        changed
    }

    /// The greedy step for family `f`: the first g independent candidates by length, their
    /// walks rebuilt. Returns whether the family got shorter.
    fn choose_family(&mut self, f: usize) -> bool {
        let mut changed = false;
        {
            let fam = &self.families[f];
            let g = fam.loops.len();
            let limit = fam.limit();
            // (length, key, class, walk): current loops after canonical ones of equal length.
            let mut all: Vec<Choice<'_>> = fam
                .lengths
                .iter()
                .zip(&fam.classes)
                .enumerate()
                .map(|(i, (&l, c))| (l, (u32::MAX, i as u32, 0, 0), &c[..], None))
                .collect();
            all.extend(
                self.pool[f]
                    .iter()
                    .filter(|(_, c)| c.length < limit)
                    .map(|(k, c)| (c.length, c.key(), &k[..], c.walk.as_ref())),
            );
            all.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            let mut e = Echelon::default();
            let mut picked = Vec::with_capacity(g);
            for (_, key, class, walk) in all {
                if picked.len() == g {
                    break;
                }
                if e.insert(class) {
                    picked.push((key, class.to_vec(), walk.cloned()));
                }
            }
            let (s, ann, bands) = (self.s, self.ann, &self.bands);
            let lengths: &[f64] = &self.lengths;
            // A candidate chosen before keeps its walk: rebuilding it would grow its tree
            // again for the same path.
            let kept: HashMap<(u32, u32, u32, u32), usize> =
                fam.keys.iter().enumerate().map(|(i, &k)| (k, i)).collect();
            let walks: Vec<Walks> = picked
                .par_iter()
                .map_init(
                    || None,
                    |t: &mut Option<Tree>, (key @ (root, u, v, band), _, walk)| {
                        if *root == u32::MAX {
                            fam.loops[*u as usize].clone()
                        } else if let Some(&i) = kept.get(key) {
                            fam.loops[i].clone()
                        } else if let Some(w) = walk {
                            vec![w.to_vec()]
                        } else {
                            let t = t.get_or_insert_with(|| Tree::new(s, lengths));
                            let band = bands.get(*band as usize).map(|(l, w)| t.band(s, l, *w));
                            vec![t.walk(s, ann, *root, *u, *v, band.as_deref())]
                        }
                    },
                )
                .collect();
            let lengths: Vec<f64> = walks.iter().map(|w| walks_length(s, w)).collect();
            let total: f64 = lengths.iter().sum();
            if picked.len() == g && total < fam.total() * (1.0 - 1e-12) {
                changed = true;
                let fam = &mut self.families[f];
                fam.roots = picked.iter().map(|((r, _, _, _), _, _)| *r).collect();
                fam.keys = picked.iter().map(|(k, _, _)| *k).collect();
                fam.classes = picked.into_iter().map(|(_, c, _)| c).collect();
                fam.loops = walks;
                fam.lengths = lengths;
            }
        }
        changed
    }

    /// The lock step: every root in `roots(R)` grown to `R`, `R` doubling from `start`, until
    /// the candidates no longer than `2R` span every family; a family spanned is chosen at
    /// once, so that the next levels root on its (short) loops. Returns the levels run.
    fn lock_step(&mut self, start: f64, roots: &LevelRoots<'_>) -> u32 {
        let top = self.limits().into_iter().fold(0.0, f64::max) / 2.0;
        let mut r = start.min(top);
        let mut levels = 0;
        let mut complete = vec![false; self.families.len()];
        loop {
            let t0 = std::time::Instant::now();
            let batch: Vec<(u32, f64)> = roots(self, r, &complete, levels)
                .into_iter()
                .map(|p| (p, r))
                .collect();
            debug_time("level roots", t0);
            levels += 1;
            self.grow(batch);
            for (f, done) in complete.iter_mut().enumerate() {
                if !*done && self.spanned_within(f, 2.0 * r) {
                    *done = true;
                    let t0 = std::time::Instant::now();
                    self.choose_family(f);
                    debug_time("choose", t0);
                }
            }
            if complete.iter().all(|&c| c) || r >= top {
                return levels;
            }
            r = (2.0 * r).min(top);
        }
    }
}

/// With `HANTUN_TIGHTEN_DEBUG`, prints the time since `t0` of a step other than the trees.
fn debug_time(what: &str, t0: std::time::Instant) {
    if std::env::var_os("HANTUN_TIGHTEN_DEBUG").is_some() {
        eprintln!("{what}: {:.3} s", t0.elapsed().as_secs_f64());
    }
}

/// The mean edge weight: the scale the lock step starts from.
fn mean_edge(s: &Surface) -> f64 {
    let n = s.vertex_count() as u32;
    let (sum, count) = (0..n)
        .into_par_iter()
        .map(|v| {
            s.neighbours(v)
                .iter()
                .filter(|&&w| w > v)
                .fold((0.0, 0usize), |(a, c), &w| {
                    (a + tree::edge_weight(s, v, w), c + 1)
                })
        })
        .reduce(|| (0.0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
    if count == 0 {
        0.0
    } else {
        sum / count as f64
    }
}

/// Tightens one family whose classes span a subspace of H1(M); `seeds` are extra roots of
/// the first round (Step 3's saddles and the loops' lowest points, in the pipeline).
pub fn tighten(
    s: &Surface,
    ann: &Classes,
    family: &[Walks],
    seeds: &[u32],
    options: &TightenOptions,
) -> Tightened {
    tighten_families(s, ann, &[family.to_vec()], seeds, options, &Silent)
        .pop()
        .expect("one family in, one out")
}

/// Tightens several families at once, with one set of trees (the handles and the tunnels
/// of a component, whose spans are independent: their classes are tested together, see
/// the module docs); reports each batch of trees to `observer` (as work added, then done).
///
/// # Complexity
/// Per tree, a radius-bounded Dijkstra (O(b log b) for a ball of b vertices) and O(g / 32)
/// per candidate edge for its class; candidates are kept one per class.
pub fn tighten_families(
    s: &Surface,
    ann: &Classes,
    families: &[Vec<Walks>],
    seeds: &[u32],
    options: &TightenOptions,
    observer: &dyn Observer,
) -> Vec<Tightened> {
    if s.vertex_count() < LOCAL_MIN {
        return tighten_in_place(s, ann, families, seeds, options, observer);
    }
    let t0 = std::time::Instant::now();
    let local = Local::new(s, ann);
    debug_time("local copy", t0);
    let to = |w: &Vec<u32>, map: &[u32]| w.iter().map(|&v| map[v as usize]).collect();
    let families: Vec<Vec<Walks>> = families
        .iter()
        .map(|f| {
            f.iter()
                .map(|l| l.iter().map(|w| to(w, &local.rank)).collect())
                .collect()
        })
        .collect();
    let seeds: Vec<u32> = seeds.iter().map(|&v| local.rank[v as usize]).collect();
    let mut out = tighten_in_place(
        &local.surface,
        &local.classes,
        &families,
        &seeds,
        options,
        observer,
    );
    for t in &mut out {
        for l in &mut t.loops {
            for w in l.iter_mut() {
                *w = to(w, &local.order);
            }
        }
    }
    out
}

fn tighten_in_place(
    s: &Surface,
    ann: &Classes,
    families: &[Vec<Walks>],
    seeds: &[u32],
    options: &TightenOptions,
    observer: &dyn Observer,
) -> Vec<Tightened> {
    let classes: Vec<Vec<Vec<u64>>> = families
        .iter()
        .map(|f| f.iter().map(|l| walks_class(s, ann, l)).collect())
        .collect();
    let Some(coords) = Coords::new(ann, &classes, s.store()) else {
        // Spans that overlap (never for handles and tunnels): one family at a time.
        return families
            .iter()
            .flat_map(|f| {
                tighten_families(s, ann, std::slice::from_ref(f), seeds, options, observer)
            })
            .collect();
    };
    let fams: Vec<Family> = families
        .iter()
        .zip(classes)
        .map(|(loops, cls)| {
            let lengths: Vec<f64> = loops.iter().map(|l| walks_length(s, l)).collect();
            Family {
                before: lengths.iter().sum(),
                classes: cls.iter().map(|c| coords.of(c)).collect(),
                roots: vec![u32::MAX; loops.len()],
                keys: vec![(u32::MAX, u32::MAX, u32::MAX, u32::MAX); loops.len()],
                loops: loops.clone(),
                lengths,
            }
        })
        .collect();
    let nf = fams.len();
    let mut run = Run {
        s,
        lengths: tree::lengths(s),
        ann,
        coords,
        families: fams,
        pool: vec![HashMap::new(); nf],
        grown: HashMap::new(),
        confined: HashMap::new(),
        bands: Vec::new(),
        windows: HashMap::new(),
        rooted: vec![Vec::new(); nf],
        observer,
    };
    let mut rounds = 0;
    let start = 4.0 * mean_edge(s);
    if run.families.iter().all(|f| !f.loops.is_empty()) && start > 0.0 {
        match options.mode {
            TightenMode::Exhaustive => {
                let n = s.vertex_count() as u32;
                rounds += run.lock_step(start, &|_, _, _, _| (0..n).collect());
                run.choose();
            }
            TightenMode::Fast => {
                let spacing = options.spacing;
                rounds += run.lock_step(start, &|run: &Run, r, complete, level| {
                    // Loops of a family are found from the loops of the others (that cross
                    // them), once one family is complete; before that from a net.
                    let mut roots = if level == 0 {
                        seeds.to_vec()
                    } else {
                        Vec::new()
                    };
                    if !complete.iter().any(|&c| c) {
                        roots.extend(tree::net(run.s, &run.lengths, spacing * r));
                    } else {
                        for f in (0..nf).filter(|&f| complete[f]) {
                            roots.extend(run.along(f, spacing * r));
                        }
                    }
                    roots
                });
                let t0 = std::time::Instant::now();
                run.choose();
                debug_time("choose", t0);
                for _ in 0..options.max_rounds {
                    let t0 = std::time::Instant::now();
                    let roots = run.refining_roots(options.refine_spacing);
                    debug_time("refining roots", t0);
                    let Refining { roots, confined } = roots;
                    if run.grow_banded(roots, confined) == 0 {
                        break;
                    }
                    rounds += 1;
                    let t0 = std::time::Instant::now();
                    run.choose();
                    debug_time("choose", t0);
                }
            }
        }
    }
    run.families
        .into_iter()
        .map(|f| {
            let after = f.total();
            let mut loops: Vec<(f64, Walks)> = f.lengths.into_iter().zip(f.loops).collect();
            loops.sort_by(|a, b| a.0.total_cmp(&b.0));
            Tightened {
                loops: loops.into_iter().map(|x| x.1).collect(),
                rounds,
                before: f.before,
                after,
            }
        })
        .collect()
}
