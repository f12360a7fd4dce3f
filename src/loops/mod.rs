//! Steps 2 and 3: a cycle basis of the Reeb graph, and its loops on the surface.
//!
//! Step 2 weighs each Reeb arc by the height of its lower node and takes a maximum-weight
//! spanning tree; each of the g arcs left out closes a canonical cycle whose lowest node is the
//! arc's lower node, an up-fork saddle `p_i`. Step 3 lifts each cycle to a closed walk on the
//! mesh (`gamma_i`, through the lifted paths of its arcs) and takes its dual: the contour just
//! above `p_i` on the left-out arc, as the closed walk beside it (`gamma_bar_i`). Together the
//! 2g loops are a basis of H1(M) (property L0 of the paper).
//!
//! A second sweep collects the paths and contours, since only after the first one is it known
//! which arcs and saddles they belong to: the sweep reports its events to a hook, and the
//! lifting that turns them into paths and contours lives here (`lifting.rs`).

pub mod classify;
mod lifting;
pub mod walk;

pub use lifting::{lift, InitialLoops};

use crate::reeb::ReebGraph;
use crate::topology::unionfind::UnionFind;

/// One canonical cycle of the Reeb graph: the left-out arc and the tree path that closes it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReebCycle {
    /// The arc outside the spanning tree.
    pub arc: u32,
    /// The cycle's arcs in order, starting with `arc` traversed upwards; `true` means the
    /// arc is traversed from its lower to its upper node.
    pub arcs: Vec<(u32, bool)>,
}

/// Step 2: the g canonical cycles of a maximum-weight spanning tree, with arc weights the
/// sweep position (the local id) of the lower node's vertex. Sorted by the position of
/// their lowest vertex.
///
/// # Complexity
/// O(A log A) for the arcs, plus the total length of the cycles.
pub fn cycle_basis(graph: &ReebGraph) -> Vec<ReebCycle> {
    let weight = |a: u32| graph.nodes[graph.arcs[a as usize].lo as usize].vertex;
    let mut arcs: Vec<u32> = (0..graph.arcs.len() as u32).collect();
    // Heaviest first; ties by arc id so that the tree does not depend on anything else.
    arcs.sort_unstable_by_key(|&a| (std::cmp::Reverse(weight(a)), a));
    let mut sets = UnionFind::new(graph.nodes.len());
    let mut in_tree = vec![false; graph.arcs.len()];
    let mut left_out = Vec::new();
    for a in arcs {
        let arc = graph.arcs[a as usize];
        if sets.union(arc.lo, arc.hi) {
            in_tree[a as usize] = true;
        } else {
            left_out.push(a);
        }
    }
    // Root the tree (BFS from node 0) to find tree paths.
    let n = graph.nodes.len();
    let mut adjacency: Vec<Vec<u32>> = vec![Vec::new(); n];
    for (a, arc) in graph.arcs.iter().enumerate() {
        if in_tree[a] {
            adjacency[arc.lo as usize].push(a as u32);
            adjacency[arc.hi as usize].push(a as u32);
        }
    }
    let mut parent_arc = vec![u32::MAX; n];
    let mut depth = vec![u32::MAX; n];
    let mut queue = std::collections::VecDeque::new();
    for root in 0..n {
        if depth[root] != u32::MAX {
            continue;
        }
        depth[root] = 0;
        queue.push_back(root as u32);
        while let Some(x) = queue.pop_front() {
            for &a in &adjacency[x as usize] {
                let arc = graph.arcs[a as usize];
                let y = if arc.lo == x { arc.hi } else { arc.lo };
                if depth[y as usize] == u32::MAX {
                    depth[y as usize] = depth[x as usize] + 1;
                    parent_arc[y as usize] = a;
                    queue.push_back(y);
                }
            }
        }
    }
    let other = |a: u32, x: u32| {
        let arc = graph.arcs[a as usize];
        if arc.lo == x {
            arc.hi
        } else {
            arc.lo
        }
    };
    let mut cycles: Vec<ReebCycle> = left_out
        .into_iter()
        .map(|e| {
            let arc = graph.arcs[e as usize];
            // Tree path from hi back down to lo: climb from both ends to the common ancestor.
            let (mut x, mut y) = (arc.hi, arc.lo);
            let mut from_x: Vec<(u32, bool)> = Vec::new();
            let mut from_y: Vec<(u32, bool)> = Vec::new();
            while x != y {
                if depth[x as usize] >= depth[y as usize] {
                    let a = parent_arc[x as usize];
                    from_x.push((a, graph.arcs[a as usize].lo == x));
                    x = other(a, x);
                } else {
                    let a = parent_arc[y as usize];
                    // Traversed later in the opposite direction (towards y).
                    from_y.push((a, graph.arcs[a as usize].lo != y));
                    y = other(a, y);
                }
            }
            let mut arcs = vec![(e, true)];
            arcs.extend(from_x);
            arcs.extend(from_y.into_iter().rev());
            ReebCycle { arc: e, arcs }
        })
        .collect();
    cycles.sort_by_key(|c| (weight(c.arc), c.arc));
    cycles
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;
    use crate::reeb::{NodeKind, ReebArc, ReebNode};

    /// A connected graph: node `i` at height `i`, a tree of arcs from each node to a lower
    /// one, and extra arcs between any two distinct nodes (parallel arcs allowed, as in Reeb
    /// graphs).
    fn graphs() -> impl Strategy<Value = ReebGraph> {
        (2usize..10)
            .prop_flat_map(|n| {
                (
                    Just(n),
                    proptest::collection::vec(any::<prop::sample::Index>(), n - 1),
                    proptest::collection::vec((0..n, 0..n), 0..8),
                )
            })
            .prop_map(|(n, parents, extra)| {
                let nodes = (0..n as u32)
                    .map(|v| ReebNode {
                        vertex: v,
                        kind: NodeKind::Saddle,
                    })
                    .collect();
                let mut arcs: Vec<ReebArc> = parents
                    .iter()
                    .enumerate()
                    .map(|(i, p)| ReebArc {
                        lo: p.index(i + 1) as u32,
                        hi: i as u32 + 1,
                    })
                    .collect();
                for (a, b) in extra {
                    if a != b {
                        arcs.push(ReebArc {
                            lo: a.min(b) as u32,
                            hi: a.max(b) as u32,
                        });
                    }
                }
                ReebGraph { nodes, arcs }
            })
    }

    proptest! {
        #[test]
        fn cycles_are_closed_and_their_tree_is_a_maximum_one(graph in graphs()) {
            let cycles = cycle_basis(&graph);
            prop_assert_eq!(cycles.len() as i64, graph.cycle_rank());
            let weight = |a: u32| graph.nodes[graph.arcs[a as usize].lo as usize].vertex;
            let mut left_out: Vec<u32> = cycles.iter().map(|c| c.arc).collect();
            left_out.sort_unstable();
            left_out.dedup();
            prop_assert_eq!(left_out.len(), cycles.len(), "distinct left-out arcs");
            for c in &cycles {
                prop_assert_eq!(c.arcs[0], (c.arc, true));
                // A closed walk: each arc starts where the one before it ended.
                let start = graph.arcs[c.arc as usize].lo;
                let mut at = start;
                for &(a, up) in &c.arcs {
                    let arc = graph.arcs[a as usize];
                    let (from, to) = if up { (arc.lo, arc.hi) } else { (arc.hi, arc.lo) };
                    prop_assert_eq!(from, at);
                    at = to;
                }
                prop_assert_eq!(at, start);
                // The rest are tree arcs, each used once, none lighter than the left-out
                // arc (the cycle property of a maximum spanning tree).
                let mut rest: Vec<u32> = c.arcs[1..].iter().map(|&(a, _)| a).collect();
                for &a in &rest {
                    prop_assert!(left_out.binary_search(&a).is_err());
                    prop_assert!(weight(a) >= weight(c.arc));
                }
                let n = rest.len();
                rest.sort_unstable();
                rest.dedup();
                prop_assert_eq!(rest.len(), n);
            }
            // Sorted by the height of their lowest vertex.
            prop_assert!(cycles.windows(2).all(|w| weight(w[0].arc) <= weight(w[1].arc)));
        }
    }
}
