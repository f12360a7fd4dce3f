//! The fast path's rings and components: each vertex's successor pairs chained into its
//! ring, and the components found by a union-find over the rings in sweep order.

use crate::storage::{Array, Store};

/// Chains the successor pairs `from << 32 | to` of one vertex into its ring, starting at the
/// neighbour of smallest input id (`order` gives it), as the rotation system of the input ids
/// has it: the faces and the sweep's first items then come out as they always have. `None`
/// when the pairs are not one cycle in which each neighbour comes once (a boundary, a
/// non-manifold edge or vertex, or faces oriented against each other).
#[inline(always)]
pub(super) fn chain(group: &mut [u64], order: &[u32], ring: &mut [u32]) -> Option<()> {
    let d = group.len();
    if d <= 8 {
        return chain_small::<8>(group, order, ring);
    }
    if d <= 16 {
        return chain_small::<16>(group, order, ring);
    }
    let from = |p: u64| (p >> 32) as u32;
    let start = group
        .iter()
        .map(|&p| from(p))
        .min_by_key(|&w| order[w as usize])?;
    // The successor of x: a scan without branches for small rings, a search otherwise. Which
    // of two equal `from`s a scan finds does not matter: a repeated `from` makes the chain
    // come back to an earlier neighbour before `d` steps, or never, and fail either way.
    const SMALL: usize = 16;
    let mut small = [u64::MAX; SMALL];
    if d <= SMALL {
        small[..d].copy_from_slice(group);
    } else {
        group.sort_unstable();
    }
    let successor = |x: u32| -> Option<u32> {
        if d <= SMALL {
            let mut found = u64::MAX;
            for &p in &small[..d] {
                if from(p) == x {
                    found = p;
                }
            }
            (found != u64::MAX).then_some(found as u32)
        } else {
            let i = group.partition_point(|&p| from(p) < x);
            group.get(i).filter(|&&p| from(p) == x).map(|&p| p as u32)
        }
    };
    let mut x = start;
    for (k, slot) in ring.iter_mut().enumerate() {
        *slot = x;
        x = successor(x)?;
        // Back at the start before all d faces were passed: several cycles (or a repeated
        // neighbour); not back after d: no cycle through the start.
        if (x == start) != (k + 1 == d) {
            return None;
        }
    }
    Some(())
}

/// [`chain`] for rings of at most `W` neighbours: every pair's successor found at once, by
/// comparisons of fixed length that compile to a few vector instructions, and then a walk
/// over the pairs' indices. The result is the same, `None` included: a walk that passes every
/// pair once before it is back at the start can only exist when the `from`s are distinct
/// (two equal ones would have the same predecessor index, the lowest match), and then each
/// pair's successor is the one the scan finds.
#[inline(always)]
fn chain_small<const W: usize>(group: &[u64], order: &[u32], ring: &mut [u32]) -> Option<()> {
    let d = group.len();
    // Sweep positions are below u32::MAX, so the padding matches nothing.
    let mut from = [u32::MAX; W];
    let mut to = [u32::MAX; W];
    for (k, &p) in group.iter().enumerate() {
        from[k] = (p >> 32) as u32;
        to[k] = p as u32;
    }
    let mut next = [0u8; W];
    for (n, &t) in next.iter_mut().zip(&to) {
        let mut m = 0u32;
        for (j, &f) in from.iter().enumerate() {
            m |= ((f == t) as u32) << j;
        }
        // 32 when nothing matches: not a pair's index.
        *n = m.trailing_zeros() as u8;
    }
    // The first pair of smallest input id, as `min_by_key` picks it.
    let mut start = 0;
    let mut best = order[*from.first()? as usize];
    for (k, &f) in from.iter().enumerate().take(d).skip(1) {
        let o = order[f as usize];
        if o < best {
            (best, start) = (o, k);
        }
    }
    let mut x = start;
    for (k, slot) in ring.iter_mut().enumerate() {
        *slot = from[x];
        x = next[x] as usize;
        if x >= d || (x == start) != (k + 1 == d) {
            return None;
        }
    }
    Some(())
}

/// One step of the union-find over the rings in sweep positions: joins `v` (ring `ring`) to
/// its lower neighbours, which were met recently and whose sets' roots are at hand. Called
/// for every vertex in increasing order; `parent` is read and written only below `v` and at
/// `v`, which lets its array hold other data above `v` until then.
///
/// One lower neighbour per run of them is enough: consecutive neighbours share an edge, so
/// the lower ones of a run are joined already (by induction, the sets are the components of
/// the vertices below `v`).
#[inline(always)]
pub(super) fn join_lower(parent: &mut [u32], v: usize, ring: &[u32]) {
    // Roots are the lowest vertices of their sets, so parents only point down.
    let find = |parent: &mut [u32], mut x: u32| {
        while parent[x as usize] != x {
            let grand = parent[parent[x as usize] as usize];
            parent[x as usize] = grand;
            x = grand;
        }
        x
    };
    // Higher vertices have not been joined yet: v is alone until here.
    parent[v] = v as u32;
    let mut root = v as u32;
    let mut join = |parent: &mut [u32], w: u32| {
        let r = find(parent, w);
        if r != root {
            let (lo, hi) = (r.min(root), r.max(root));
            parent[hi as usize] = lo;
            root = lo;
        }
    };
    let d = ring.len();
    if d > 64 || d == 0 {
        for &w in ring {
            if (w as usize) < v {
                join(parent, w);
            }
        }
        return;
    }
    let mut low = 0u64;
    for (k, &w) in ring.iter().enumerate() {
        low |= (((w as usize) < v) as u64) << k;
    }
    let full = u64::MAX >> (64 - d);
    // The first neighbour of each run (one run that goes all around: any).
    let mut firsts = if low == full {
        1
    } else {
        low & !(low << 1 | low >> (d - 1)) & full
    };
    while firsts != 0 {
        let k = firsts.trailing_zeros() as usize;
        firsts &= firsts - 1;
        join(parent, ring[k]);
    }
}

/// Where the components' first faces in the input order are found.
pub(super) enum FirstFaces<'a> {
    /// The input triangles in input ids, and the sweep position of each input vertex.
    Input(&'a [[u32; 3]], &'a [u32]),
    /// The faces bucketed in sweep positions, the bucket of each input face in input order,
    /// where each bucket starts, and the number of the degenerate faces' bucket.
    Bucketed(&'a [[u32; 3]], &'a [u16], &'a [usize], usize),
}

/// The components of the rings in sweep positions, from the union-find of [`join_lower`] run
/// over every vertex: their number, and each vertex's, numbered in the order of each
/// component's first face in the input (as [`crate::topology::components`] numbers them).
pub(super) fn components_in_sweep_order(
    store: &Store,
    faces: FirstFaces,
    mut sets: Array<u32>,
) -> (u32, Array<u32>) {
    let n = sets.len();
    let parent: &mut [u32] = &mut sets;
    // Every parent is below its vertex, so one pass up gives every vertex its root.
    let mut count = 0u32;
    for i in 0..n {
        parent[i] = parent[parent[i] as usize];
        count += (parent[i] == i as u32) as u32;
    }
    if count > 1 {
        let mut label: Array<u32> = store.filled(n, u32::MAX);
        match faces {
            FirstFaces::Input(triangles, rank) => {
                let mut next = 0;
                for t in triangles {
                    if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                        let r = parent[rank[t[0] as usize] as usize] as usize;
                        if label[r] == u32::MAX {
                            label[r] = next;
                            next += 1;
                            if next == count {
                                break;
                            }
                        }
                    }
                }
            }
            FirstFaces::Bucketed(faces, tags, bounds, degenerate) => {
                // The input faces in input order, found by replaying the stable scatter.
                let mut next = bounds.to_vec();
                let mut seen = 0;
                for &tag in tags {
                    let b = tag as usize;
                    let t = faces[next[b]];
                    next[b] += 1;
                    if b == degenerate {
                        continue;
                    }
                    let r = parent[t[0] as usize] as usize;
                    if label[r] == u32::MAX {
                        label[r] = seen;
                        seen += 1;
                        if seen == count {
                            break;
                        }
                    }
                }
            }
        }
        for p in parent.iter_mut() {
            *p = label[*p as usize];
        }
    }
    (count, sets)
}
