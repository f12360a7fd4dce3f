//! Step 3: the cycles of the Reeb graph mapped back to the surface, and their duals.
//!
//! Which arcs and saddles the loops need is known only once the Reeb graph is built, so the
//! lifting is a second sweep ([`crate::reeb::sweep::run_with`]) with a [`Lifting`] as its hook.
//! Each wanted arc's path starts at the arc's lower node vertex and tracks one crossed edge
//! of the arc's contour: when a regular vertex consumes that edge the path steps up to the
//! vertex and tracks the first of its upper star edges; when the arc ends, the path follows
//! the contour's lower shadow to the critical vertex's star and steps up to it. The dual of a
//! left-out arc is the lower shadow of the contour just above the arc's lower node.

use super::{walk, ReebCycle};
use crate::reeb::sweep::{self, Level, SweepHook, SweepStats};
use crate::reeb::ReebGraph;
use crate::topology::surface::Surface;

const NIL: u32 = u32::MAX;

/// What the second sweep collects: lifted paths of chosen arcs, and dual contours at chosen
/// arcs' births.
#[derive(Debug, Clone, Default)]
struct Lifting {
    /// Per arc: whether to build its path.
    want_path: Vec<bool>,
    /// Per arc: whether to capture its first contour (a dual loop).
    want_dual: Vec<bool>,
    /// Per arc: the path from the arc's lower node vertex to its upper node vertex.
    paths: Vec<Vec<u32>>,
    /// Per arc: the lower shadow of the contour just above its lower node (a closed walk).
    duals: Vec<Vec<u32>>,
    /// Per arc: the tracked crossed edge, whose lower vertex is the path's tip.
    tracked: Vec<u32>,
    /// Per level-set item: the arc that tracks it (NIL for none, or past the end).
    tracker_of: Vec<u32>,
}

impl Lifting {
    /// Collect the paths of arcs with `want_path[a]` and the first contours of arcs with
    /// `want_dual[a]`.
    fn new(want_path: Vec<bool>, want_dual: Vec<bool>) -> Self {
        let n = want_path.len();
        Lifting {
            want_path,
            want_dual,
            paths: vec![Vec::new(); n],
            duals: vec![Vec::new(); n],
            tracked: vec![NIL; n],
            tracker_of: Vec::new(),
        }
    }

    fn path_wanted(&self, arc: u32) -> bool {
        self.want_path.get(arc as usize).copied().unwrap_or(false)
    }

    fn tracker(&self, item: u32) -> u32 {
        self.tracker_of.get(item as usize).copied().unwrap_or(NIL)
    }

    fn set_tracker(&mut self, item: u32, arc: u32) {
        let i = item as usize;
        if i >= self.tracker_of.len() {
            self.tracker_of.resize(i + 1, NIL);
        }
        self.tracker_of[i] = arc;
    }
}

/// Lower shadow of the contour through `start`: the lower vertices of its edges in order,
/// consecutive repeats removed. Consecutive edges share a triangle, so their lower vertices
/// are equal or joined by an edge below the level: the result is a closed walk next to the
/// contour, homologous to it.
fn shadow(level: Level<'_>, start: u32) -> Vec<u32> {
    let mut walk: Vec<u32> = Vec::new();
    let mut it = start;
    loop {
        let w = level.lower(it);
        if walk.last() != Some(&w) {
            walk.push(w);
        }
        it = level.next(it);
        if it == start {
            break;
        }
    }
    while walk.len() > 1 && walk.first() == walk.last() {
        walk.pop();
    }
    walk
}

impl SweepHook for Lifting {
    /// The tracked edge of a lifted path may be consumed here: the path steps up to `v` and
    /// tracks `v`'s first upper star edge.
    fn regular(&mut self, v: u32, level: Level<'_>, first: u32, len: usize) {
        let mut advanced = NIL;
        let mut it = first;
        for _ in 0..len {
            let a = self.tracker(it);
            if a != NIL {
                self.set_tracker(it, NIL);
                self.paths[a as usize].push(v);
                advanced = a;
            }
            it = level.next(it);
        }
        if advanced != NIL {
            self.tracked[advanced as usize] = first;
            self.set_tracker(first, advanced);
        }
    }

    /// Completes the arc's lifted path to `v`: if the tracked edge runs into `v` the path just
    /// steps up; otherwise it follows the contour's lower shadow to `v`'s star first.
    fn arc_ends(&mut self, v: u32, arc: u32, level: Level<'_>, _star_item: u32) {
        if !self.path_wanted(arc) {
            return;
        }
        let t = self.tracked[arc as usize];
        let mut tail: Vec<u32> = Vec::new();
        let mut it = t;
        while level.upper(it) != v {
            it = level.next(it);
            tail.push(level.lower(it));
        }
        self.set_tracker(t, NIL);
        self.tracked[arc as usize] = NIL;
        let path = &mut self.paths[arc as usize];
        for w in tail {
            if path.last() != Some(&w) {
                path.push(w);
            }
        }
        path.push(v);
    }

    fn arc_starts(&mut self, v: u32, arc: u32, level: Level<'_>, item: u32) {
        if self.want_dual.get(arc as usize).copied().unwrap_or(false) {
            self.duals[arc as usize] = shadow(level, item);
        }
        if self.path_wanted(arc) {
            self.paths[arc as usize] = vec![v];
            self.tracked[arc as usize] = item;
            self.set_tracker(item, arc);
        }
    }
}

/// The loops of Step 3 for one surface.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InitialLoops {
    /// The lowest vertex `p_i` of each cycle (an up-fork saddle), in increasing height.
    pub saddles: Vec<u32>,
    /// The lifted loops `gamma_i`, closed walks of local vertex ids.
    pub lifted: Vec<Vec<u32>>,
    /// The dual loops `gamma_bar_i`, closed walks beside the contour just above `p_i`.
    pub dual: Vec<Vec<u32>>,
    /// Figures of the second sweep.
    pub stats: SweepStats,
}

/// Step 3: lifts `cycles` to the surface and finds their dual contours, by a second sweep
/// in the surface's sweep order.
///
/// # Complexity
/// That of the sweep, plus the length of the paths and contours collected.
pub fn lift(surface: &Surface, graph: &ReebGraph, cycles: &[ReebCycle]) -> InitialLoops {
    let mut want_path = vec![false; graph.arcs.len()];
    let mut want_dual = vec![false; graph.arcs.len()];
    for c in cycles {
        want_dual[c.arc as usize] = true;
        for &(a, _) in &c.arcs {
            want_path[a as usize] = true;
        }
    }
    let mut lifting = Lifting::new(want_path, want_dual);
    let (_, stats) = sweep::run_with(surface, &mut lifting);
    let mut lifted = Vec::with_capacity(cycles.len());
    let mut dual = Vec::with_capacity(cycles.len());
    let mut saddles = Vec::with_capacity(cycles.len());
    for c in cycles {
        let mut w: Vec<u32> = Vec::new();
        for &(a, up) in &c.arcs {
            let path = &lifting.paths[a as usize];
            let mut piece: Vec<u32> = path.clone();
            if !up {
                piece.reverse();
            }
            for v in piece {
                if w.last() != Some(&v) {
                    w.push(v);
                }
            }
        }
        lifted.push(walk::reduce(w));
        dual.push(walk::reduce(lifting.duals[c.arc as usize].clone()));
        saddles.push(graph.nodes[graph.arcs[c.arc as usize].lo as usize].vertex);
    }
    InitialLoops {
        saddles,
        lifted,
        dual,
        stats,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::annotation::Annotation;
    use crate::loops::cycle_basis;
    use crate::reeb::testing::{surface, torus};
    use crate::reeb::DEFAULT_DIRECTION;

    /// The lifted loop and the dual loop of a torus: closed walks of its edges whose homology
    /// classes, by the tree-cotree annotation (not the sweep), are nonzero and distinct, so
    /// that together they are a basis of H1; and the dual lies below its saddle.
    #[test]
    fn a_torus_lifts_to_a_basis_of_its_homology() {
        for (m, n, dir) in [
            (9, 5, DEFAULT_DIRECTION),
            (12, 4, [0.0, 0.6, 0.8]),
            (7, 6, [0.8, 0.0, -0.6]),
        ] {
            let mesh = torus(m, n);
            let s = surface(&mesh, dir);
            let (graph, _) = sweep::run(&s);
            let cycles = cycle_basis(&graph);
            assert_eq!(cycles.len(), 1);
            let loops = lift(&s, &graph, &cycles);
            assert_eq!(loops.saddles.len(), 1);
            // The input triangles in local ids.
            let mut local = vec![0u32; mesh.vertex_count()];
            for (l, &g) in s.global.iter().enumerate() {
                local[g as usize] = l as u32;
            }
            let triangles: Vec<[u32; 3]> = mesh
                .triangles
                .iter()
                .map(|t| t.map(|v| local[v as usize]))
                .collect();
            let annotation = Annotation::new(s.vertex_count(), &triangles);
            assert_eq!(annotation.genus(), 1);
            let lifted = annotation
                .walk_class(&loops.lifted[0])
                .expect("a closed walk");
            let dual = annotation
                .walk_class(&loops.dual[0])
                .expect("a closed walk");
            assert!(
                lifted.iter().any(|&w| w != 0),
                "{m}x{n}: lifted loop is not null"
            );
            assert!(
                dual.iter().any(|&w| w != 0),
                "{m}x{n}: dual loop is not null"
            );
            assert_ne!(lifted, dual, "{m}x{n}: the two loops are independent");
            let saddle = loops.saddles[0];
            assert!(loops.dual[0].iter().all(|&v| v <= saddle), "{m}x{n}");
        }
    }
}
