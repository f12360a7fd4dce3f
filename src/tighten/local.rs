//! A copy of the surface in Morton order for the trees of a large mesh (see [`Local`]).

use rayon::prelude::*;

use super::Classes;
use crate::topology::surface::Surface;

/// Surfaces at least this large are renumbered for tightening ([`Local`]).
pub(super) const LOCAL_MIN: usize = 1 << 14;

/// A copy of a surface with its vertices in Morton order (a Z curve through the bounding
/// box), for the trees: the sweep's height order puts a vertex's neighbours a level set
/// apart in memory, so on a large mesh every step of Dijkstra missed the caches; in Morton
/// order a ball is a few runs of nearby ids. Costs 44 bytes per vertex while tightening.
pub(super) struct Local {
    pub surface: Surface,
    pub classes: Classes,
    /// `order[new] = old`.
    pub order: Vec<u32>,
    /// `rank[old] = new`.
    pub rank: Vec<u32>,
}

/// Interleaves the low 21 bits of `x` with two zero bits between each.
fn spread(x: u64) -> u64 {
    let mut x = x & 0x1f_ffff;
    x = (x | x << 32) & 0x1f00000000ffff;
    x = (x | x << 16) & 0x1f0000ff0000ff;
    x = (x | x << 8) & 0x100f00f00f00f00f;
    x = (x | x << 4) & 0x10c30c30c30c30c3;
    (x | x << 2) & 0x1249249249249249
}

impl Local {
    pub(super) fn new(s: &Surface, ann: &Classes) -> Local {
        let n = s.vertex_count();
        let p = s.positions.points();
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for i in 0..n {
            let q = p.get(i);
            for k in 0..3 {
                lo[k] = lo[k].min(q[k]);
                hi[k] = hi[k].max(q[k]);
            }
        }
        let scale: Vec<f64> = (0..3)
            .map(|k| {
                if hi[k] > lo[k] {
                    2_097_151.0 / (hi[k] - lo[k])
                } else {
                    0.0
                }
            })
            .collect();
        let mut keyed: Vec<(u64, u32)> = (0..n)
            .into_par_iter()
            .map(|i| {
                let q = p.get(i);
                let c = |k: usize| spread(((q[k] - lo[k]) * scale[k]) as u64);
                (c(0) | c(1) << 1 | c(2) << 2, i as u32)
            })
            .collect();
        keyed.par_sort_unstable();
        let order: Vec<u32> = keyed.into_iter().map(|x| x.1).collect();
        let mut rank = vec![0u32; n];
        for (new, &old) in order.iter().enumerate() {
            rank[old as usize] = new as u32;
        }
        let store = s.store();
        let mut starts: Vec<u32> = Vec::with_capacity(n + 1);
        starts.push(0);
        for &old in &order {
            let d = s.neighbours(old).len() as u32;
            starts.push(starts.last().copied().unwrap_or(0) + d);
        }
        let link: Vec<u32> = order
            .iter()
            .flat_map(|&old| s.neighbours(old).iter().map(|&y| rank[y as usize]))
            .collect();
        // New vertex v's half-edges are old vertex order[v]'s, in the same order.
        let old = order.iter().flat_map(|&o| {
            let first = s.link_start[o as usize];
            first..s.link_start[o as usize + 1]
        });
        let classes = ann.renumbered(link.len(), old);
        let surface = Surface {
            global: store.from_fn(n, |i| s.global[order[i] as usize]),
            positions: crate::mesh::Positions::gather(store, n, |i| p.get(order[i] as usize)),
            triangles: store.with_capacity(0),
            link_start: store.from_vec(starts),
            link: store.from_vec(link),
            reoriented_faces: s.reoriented_faces,
            seals: s.seals,
            span: None,
        };
        Local {
            surface,
            classes,
            order,
            rank,
        }
    }
}
