//! The on-surface half of the linking engine: reduced walks, the rotation system around
//! their vertices, left push-offs as sequences of crossed edges, the points of the pushed
//! curves on either side of the surface, and combinatorial intersection numbers.
//!
//! Everything here is exact except [`pushed_point`]: the left push-off of a walk is described
//! by which mesh edges it crosses, so intersection numbers are integer counts, and only the
//! final placement of the pushed curves in space uses floating point.

use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::geometry::{add, cross, norm, scale, sub, V3};
use crate::mesh::Points;
use crate::storage::{Array, Store};

/// One record of the edge table of [`crossing_counts`]: ordered as the tuple
/// `(key, walk, net)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
struct Net {
    key: u64,
    walk: u32,
    net: i32,
}

/// The undirected edge `{a, b}` as one key, smaller vertex in the high half.
#[inline]
pub(super) fn edge_key(a: u32, b: u32) -> u64 {
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    ((lo as u64) << 32) | hi as u64
}

/// [`reduce_walk`] without a copy when the walk is reduced already (as lifted and tightened
/// loops are): the walks of a long basis are a tenth of the linking step's memory.
pub(super) fn reduced(walk: &[u32]) -> std::borrow::Cow<'_, [u32]> {
    if is_reduced(walk) {
        std::borrow::Cow::Borrowed(walk)
    } else {
        std::borrow::Cow::Owned(reduce_walk(walk))
    }
}

/// Whether [`reduce_walk`] leaves `walk` as it is: at least three vertices, none equal to the
/// next or to the one after it, cyclically (no repeat, no backtrack, across the closing step
/// too).
fn is_reduced(walk: &[u32]) -> bool {
    let n = walk.len();
    n >= 3 && (0..n).all(|k| walk[k] != walk[(k + 1) % n] && walk[k] != walk[(k + 2) % n])
}

/// Reduces a closed walk: drops a vertex that repeats its predecessor and cancels every
/// backtrack `x -> y -> x`, including those across the closing step. A walk that cancels
/// to fewer than three vertices is the zero chain and comes back empty.
///
/// Backtracks must go first because the left push-off turns around every vertex of the walk
/// between its incoming and outgoing edge, which is undefined when they coincide; removing
/// them does not change the walk's class (an edge used back and forth is zero).
pub(super) fn reduce_walk(walk: &[u32]) -> Vec<u32> {
    let mut s: Vec<u32> = Vec::with_capacity(walk.len());
    for &x in walk {
        if s.last() == Some(&x) {
            continue;
        }
        if s.len() >= 2 && s[s.len() - 2] == x {
            s.pop();
            continue;
        }
        s.push(x);
    }
    // The linear pass leaves the interior reduced; only the two vertices next to the
    // closing step can still be repeats or backtracks.
    let (mut i, mut j) = (0, s.len());
    loop {
        if j - i >= 2 && s[i] == s[j - 1] {
            j -= 1;
        } else if j - i >= 3 && s[j - 1] == s[i + 1] {
            // Backtrack at s[i].
            i += 1;
            j -= 1;
        } else if j - i >= 3 && s[j - 2] == s[i] {
            // Backtrack at s[j - 1].
            j -= 2;
        } else {
            break;
        }
    }
    if j - i < 3 {
        return Vec::new();
    }
    s.truncate(j);
    s.drain(..i);
    s
}

/// The rotation system of the mesh around a set of vertices (the hubs): for each hub `h`,
/// every face corner `(h, v, w)` in counterclockwise order seen from outside, sorted by `v`.
/// The face after edge `(h, v)` turning counterclockwise around `h` is `(h, v, w)`, and the
/// next edge is `(h, w)`.
///
/// Only the walks' vertices are hubs, so the memory follows the walks, not the mesh: one
/// pass over the triangles collects their corners.
pub(super) struct Corners {
    hubs: Vec<u32>,
    starts: Vec<u32>,
    next: Vec<[u32; 2]>,
}

impl Corners {
    /// Collects the corners of the walks' vertices, and checks every triangle's indices.
    ///
    /// # Complexity
    /// O(F) time over all triangles (parallel), O(V / 8) bytes for a membership bitmap, and
    /// 12 bytes per corner at a walk vertex.
    pub(super) fn build<W: AsRef<[u32]>>(
        nv: usize,
        triangles: &[[u32; 3]],
        walks: &[W],
    ) -> Result<Self> {
        if let Some(f) = triangles.par_iter().position_first(|t| {
            t.iter().any(|&v| v as usize >= nv) || t[0] == t[1] || t[1] == t[2] || t[0] == t[2]
        }) {
            return Err(Error::Internal(format!(
                "linking: triangle {f} {:?} repeats a vertex or names one beyond the {nv} vertices",
                triangles[f]
            )));
        }
        let mut marked = vec![0u64; nv.div_ceil(64)];
        for &v in walks.iter().flat_map(|w| w.as_ref()) {
            marked[v as usize / 64] |= 1 << (v % 64);
        }
        let is_hub = |v: u32| marked[v as usize / 64] >> (v % 64) & 1 == 1;
        let mut corners: Vec<[u32; 3]> = if walks.iter().all(|w| w.as_ref().is_empty()) {
            Vec::new()
        } else {
            triangles
                .par_iter()
                .flat_map_iter(|t| {
                    (0..3).filter_map(move |k| {
                        let h = t[k];
                        is_hub(h).then(|| [h, t[(k + 1) % 3], t[(k + 2) % 3]])
                    })
                })
                .collect()
        };
        corners.par_sort_unstable();
        let mut hubs = Vec::new();
        let mut starts = Vec::new();
        for (i, c) in corners.iter().enumerate() {
            if i == 0 || corners[i - 1][0] != c[0] {
                hubs.push(c[0]);
                starts.push(i as u32);
            } else if corners[i - 1][1] == c[1] {
                return Err(Error::Internal(format!(
                    "linking: the directed edge {} -> {} is in two triangles: the mesh is not a \
                     consistently oriented 2-manifold there",
                    c[0], c[1]
                )));
            }
        }
        starts.push(corners.len() as u32);
        let next = corners.into_iter().map(|[_, v, w]| [v, w]).collect();
        Ok(Corners { hubs, starts, next })
    }

    /// The corners around `hub`, sorted by their first edge's far end.
    fn fan(&self, hub: u32) -> Option<&[[u32; 2]]> {
        let k = self.hubs.binary_search(&hub).ok()?;
        Some(&self.next[self.starts[k] as usize..self.starts[k + 1] as usize])
    }
}

/// Where the linking engine turns around a vertex: a surface's own rotation system, or the
/// corners of a triangle list at the walks' vertices.
pub(super) enum Rotation<'a> {
    /// CSR rings: the neighbours of `v`, counterclockwise seen from outside, are
    /// `link[starts[v]..starts[v + 1]]` (nothing to build: the pipeline's surfaces have them).
    Rings { starts: &'a [u32], link: &'a [u32] },
    /// Collected from triangles ([`Corners::build`]).
    Corners(Corners),
}

impl Rotation<'_> {
    /// The ring of `hub`, counterclockwise, when `hub` is a vertex of it.
    fn ring(&self, hub: u32) -> Option<&[u32]> {
        match self {
            Rotation::Rings { starts, link } => {
                let v = hub as usize;
                (v + 1 < starts.len()).then(|| &link[starts[v] as usize..starts[v + 1] as usize])
            }
            Rotation::Corners(_) => None,
        }
    }

    /// The number of faces at `hub` (`None`: in none).
    fn degree(&self, hub: u32) -> Option<usize> {
        match self {
            Rotation::Rings { .. } => self.ring(hub).map(<[u32]>::len).filter(|&d| d > 0),
            Rotation::Corners(c) => c.fan(hub).map(<[[u32; 2]]>::len),
        }
    }

    /// The vertex after `x` turning counterclockwise around `hub`: `(hub, x, after)` is a
    /// face.
    fn after(&self, hub: u32, x: u32) -> Option<u32> {
        match self {
            Rotation::Rings { .. } => {
                let r = self.ring(hub)?;
                let k = r.iter().position(|&y| y == x)?;
                Some(r[(k + 1) % r.len()])
            }
            Rotation::Corners(c) => {
                let fan = c.fan(hub)?;
                let k = fan.binary_search_by_key(&x, |c| c[0]).ok()?;
                Some(fan[k][1])
            }
        }
    }

    /// The third vertices `(cw, ccw)` of the faces `(hub, cw, rim)` and `(hub, rim, ccw)`.
    pub(super) fn sides(&self, hub: u32, rim: u32) -> Option<(u32, u32)> {
        match self {
            Rotation::Rings { .. } => {
                let r = self.ring(hub)?;
                let k = r.iter().position(|&y| y == rim)?;
                Some((r[(k + r.len() - 1) % r.len()], r[(k + 1) % r.len()]))
            }
            Rotation::Corners(c) => {
                let fan = c.fan(hub)?;
                let ccw = self.after(hub, rim)?;
                let cw = fan.iter().find(|c| c[1] == rim)?[0];
                Some((cw, ccw))
            }
        }
    }

    /// The left push-off of the reduced closed walk `walk` (cycle number `cycle`, for errors),
    /// as the cyclic sequence of mesh edges it crosses.
    ///
    /// At each vertex `v` of the walk, with previous vertex `p` and next vertex `q`, the faces
    /// on the left of the walk are those met turning counterclockwise (seen from outside)
    /// around `v` from the edge `(v, q)` to the edge `(v, p)`. The push-off runs through them
    /// in the opposite order, from the left face of `p -> v` to the left face of `v -> q`,
    /// crossing each edge `(v, w)` strictly between. Consecutive crossings always share a
    /// face, and two consecutive crossings of one edge (in and straight back out) cancel.
    ///
    /// # Complexity
    /// O(sum of the fan sizes x degree).
    pub(super) fn left_crossings(&self, cycle: usize, walk: &[u32]) -> Result<Vec<Crossing>> {
        let n = walk.len();
        let mut out = Vec::with_capacity(2 * n);
        let mut ring = Vec::new();
        for i in 0..n {
            let (p, v, q) = (walk[(i + n - 1) % n], walk[i], walk[(i + 1) % n]);
            let degree = self.degree(v).ok_or_else(|| {
                Error::Internal(format!(
                    "linking: cycle {cycle}: vertex {v} is in no triangle"
                ))
            })?;
            // ring = [q, w_1, ..., w_r, p], counterclockwise around v.
            ring.clear();
            ring.push(q);
            let mut cur = self.after(v, q).ok_or_else(|| {
                Error::Internal(format!(
                    "linking: cycle {cycle}: consecutive vertices {v} and {q} are not joined by \
                     an edge with a triangle on its left (not a mesh edge, or the mesh is not \
                     closed and consistently oriented there)"
                ))
            })?;
            loop {
                ring.push(cur);
                if cur == p {
                    break;
                }
                if ring.len() > degree + 1 {
                    return Err(Error::Internal(format!(
                        "linking: cycle {cycle}: turning around vertex {v} from {q} never \
                         reaches {p} (the walk's previous vertex): ({p}, {v}) is not a mesh \
                         edge, or the mesh is not a manifold at {v}"
                    )));
                }
                cur = self.after(v, cur).ok_or_else(|| {
                    Error::Internal(format!(
                        "linking: cycle {cycle}: the mesh is not closed at edge ({v}, {cur})"
                    ))
                })?;
            }
            for k in (1..ring.len() - 1).rev() {
                out.push(Crossing {
                    hub: v,
                    rim: ring[k],
                });
            }
        }
        Ok(cancel_returns(out))
    }
}

/// One crossing of a left push-off with the mesh edge `(hub, rim)`, which it crosses
/// turning clockwise around `hub` (seen from outside): from the face `(hub, rim, ccw)` into
/// the face `(hub, cw, rim)` (both counterclockwise), where `cw` and `ccw` are the
/// neighbours of `rim` around `hub` ([`Rotation::sides`]). Eight bytes: a long basis crosses
/// about two edges per walk edge, and the faces are looked up again when a point is made.
#[derive(Clone, Copy, Debug, PartialEq, Eq, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub(super) struct Crossing {
    /// The walk vertex the push-off is turning around.
    pub hub: u32,
    /// The far end of the crossed edge.
    pub rim: u32,
}

impl Crossing {
    fn edge(&self) -> u64 {
        edge_key(self.hub, self.rim)
    }
}

/// Cancels consecutive crossings of the same edge (cyclically): the curve entered a face and
/// left it at once through the same edge, so dropping both keeps a curve homotopic to it
/// whose consecutive crossings still share a face.
fn cancel_returns(mut s: Vec<Crossing>) -> Vec<Crossing> {
    // In place, as a stack growing from the front: the read index never falls behind.
    let mut top = 0;
    for r in 0..s.len() {
        let c = s[r];
        if top > 0 && s[top - 1].edge() == c.edge() {
            top -= 1;
        } else {
            s[top] = c;
            top += 1;
        }
    }
    s.truncate(top);
    let (mut i, mut j) = (0, s.len());
    while j - i >= 2 && s[i].edge() == s[j - 1].edge() {
        i += 1;
        j -= 1;
    }
    s.truncate(j);
    s.drain(..i);
    // These lists live through the whole linking step (8 bytes per crossing), and the
    // cancelled crossings are often a third of those collected.
    s.shrink_to_fit();
    s
}

/// The points of the pushed curves at a crossing: the midpoint of the crossed edge moved by
/// `+eps` (into the exterior) and `-eps` (into the interior) along the outer bisector of its
/// two faces (the normalized sum of their unit outward normals). `positions` are taken
/// relative to `center`, to keep the coordinates small.
///
/// `eps = rel * h`, where `h` is the smaller of the two faces' least altitudes: a push much
/// shorter than the faces' own size keeps each pushed segment (between two crossings, which
/// share a face) inside the thin prism over that face, on its side of the surface.
///
/// Returns `None` for a face of zero area or two faces folded onto each other, where no
/// outward direction exists.
pub(super) fn pushed_point(
    positions: Points,
    center: V3,
    rotation: &Rotation,
    c: &Crossing,
    rel: f64,
) -> Option<(V3, V3)> {
    let at = |v: u32| sub(positions.get(v as usize), center);
    let (cw, ccw) = rotation.sides(c.hub, c.rim)?;
    let (h, r, a, b) = (at(c.hub), at(c.rim), at(cw), at(ccw));
    // Faces (h, a, r) and (h, r, b), counterclockwise: their normals point outward.
    let n1 = cross(sub(a, h), sub(r, h));
    let n2 = cross(sub(r, h), sub(b, h));
    let (l1, l2) = (norm(n1), norm(n2));
    let longest = |p: V3, q: V3, s: V3| norm(sub(p, q)).max(norm(sub(q, s))).max(norm(sub(s, p)));
    // Least altitude = 2 area / longest side.
    let alt = (l1 / longest(h, a, r)).min(l2 / longest(h, r, b));
    if !(alt > 0.0 && alt.is_finite()) {
        return None;
    }
    let bis = add(scale(n1, 1.0 / l1), scale(n2, 1.0 / l2));
    let lb = norm(bis);
    if !lb.is_finite() || lb <= 1e-9 {
        return None;
    }
    let step = scale(bis, rel * alt / lb);
    let mid = scale(add(h, r), 0.5);
    Some((add(mid, step), sub(mid, step)))
}

/// Signed intersection numbers: entry `(i, j)` (row-major, `m x m`) is the sum, over the
/// crossings `(hub, rim)` of walk `j`'s left push-off, of the number of times walk `i` runs
/// `hub -> rim` minus the number of times it runs `rim -> hub`.
///
/// The push-off meets the mesh's edges only at the crossed edges' midpoints, and walk `i`
/// runs along edges, so these are all the points where the two curves meet; this is the
/// algebraic intersection number of walk `j` with walk `i` (the push-off is homologous to
/// walk `j`), with the sign +1 when (tangent of `j`, tangent of `i`, outward normal) is
/// right-handed.
///
/// # Complexity
/// O(L log L) time for walks of total length `L` plus O(C log L) for `C` crossings in all,
/// O(L + m^2) memory.
pub(super) fn crossing_counts<'c, W: AsRef<[u32]>>(
    walks: &[W],
    crossings: impl Fn(usize) -> &'c [Crossing] + Sync,
    store: &Store,
) -> Vec<i64> {
    let m = walks.len();
    // (edge, walk, net runs from the smaller to the larger vertex): 16 bytes a walk edge,
    // merged in place, since this table lives beside all the crossings; a store array, so
    // that a bounded run keeps it in a spill file rather than cutting the basis in blocks.
    let mut net: Array<Net> = store.with_capacity(walks.iter().map(|w| w.as_ref().len()).sum());
    for (i, w) in walks.iter().enumerate() {
        let w = w.as_ref();
        let n = w.len();
        net.extend((0..n).map(|k| {
            let (x, y) = (w[k], w[(k + 1) % n]);
            Net {
                key: edge_key(x, y),
                walk: i as u32,
                net: if x < y { 1 } else { -1 },
            }
        }));
    }
    net.par_sort_unstable();
    let mut top = 0;
    for r in 0..net.len() {
        let x = net[r];
        if top > 0 && (net[top - 1].key, net[top - 1].walk) == (x.key, x.walk) {
            net[top - 1].net += x.net;
        } else {
            net[top] = x;
            top += 1;
        }
    }
    let mut kept = 0;
    for r in 0..top {
        if net[r].net != 0 {
            net[kept] = net[r];
            kept += 1;
        }
    }
    net.truncate(kept);
    let net = &net[..];
    let columns: Vec<Vec<i64>> = (0..m)
        .into_par_iter()
        .map(|j| {
            let mut col = vec![0i64; m];
            for c in crossings(j) {
                let key = c.edge();
                let dir = if c.hub < c.rim { 1 } else { -1 };
                let from = net.partition_point(|r| r.key < key);
                for r in net[from..].iter().take_while(|r| r.key == key) {
                    col[r.walk as usize] += dir * i64::from(r.net);
                }
            }
            col
        })
        .collect();
    let mut out = vec![0i64; m * m];
    for (j, col) in columns.iter().enumerate() {
        for (i, &v) in col.iter().enumerate() {
            out[i * m + j] = v;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn walks_reduce_to_their_cancelled_form() {
        assert_eq!(reduce_walk(&[1, 2, 3]), vec![1, 2, 3]);
        assert_eq!(reduce_walk(&[1, 2, 3, 1]), vec![1, 2, 3]);
        assert_eq!(reduce_walk(&[1, 1, 2, 2, 3, 3]), vec![1, 2, 3]);
        // A spur in the middle, a nested spur, and spurs across the closing step.
        assert_eq!(reduce_walk(&[1, 2, 9, 2, 3]), vec![1, 2, 3]);
        assert_eq!(reduce_walk(&[1, 2, 8, 9, 8, 2, 3]), vec![1, 2, 3]);
        assert_eq!(reduce_walk(&[9, 1, 2, 3, 1]), vec![1, 2, 3]);
        assert_eq!(reduce_walk(&[1, 2, 3, 1, 9]), vec![1, 2, 3]);
        assert_eq!(reduce_walk(&[8, 9, 8, 1, 2, 3, 1]), vec![1, 2, 3]);
        // Zero chains.
        assert!(reduce_walk(&[]).is_empty());
        assert!(reduce_walk(&[4]).is_empty());
        assert!(reduce_walk(&[4, 5]).is_empty());
        assert!(reduce_walk(&[4, 5, 4]).is_empty());
        assert!(reduce_walk(&[4, 5, 6, 5]).is_empty());
        assert!(reduce_walk(&[4, 5, 6, 7, 6, 5]).is_empty());
        // A walk through a vertex twice is not a backtrack.
        assert_eq!(reduce_walk(&[1, 2, 3, 1, 4, 5]), vec![1, 2, 3, 1, 4, 5]);
    }

    /// An octahedron, counterclockwise from outside: vertices +-x (0, 1), +-y (2, 3), +-z (4, 5).
    fn octahedron() -> (Vec<V3>, Vec<[u32; 3]>) {
        let p = vec![
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
        ];
        let mut f = Vec::new();
        for (a, b) in [(0u32, 2u32), (2, 1), (1, 3), (3, 0)] {
            f.push([a, b, 4]);
            f.push([b, a, 5]);
        }
        (p, f)
    }

    /// The CCW rings of a closed triangle list, by chaining each vertex's corners.
    fn rings(f: &[[u32; 3]]) -> (Vec<u32>, Vec<u32>) {
        let n = f.iter().flatten().max().map_or(0, |&m| m as usize + 1);
        let mut corners: Vec<Vec<[u32; 2]>> = vec![Vec::new(); n];
        for t in f {
            for k in 0..3 {
                corners[t[k] as usize].push([t[(k + 1) % 3], t[(k + 2) % 3]]);
            }
        }
        let (mut starts, mut link) = (vec![0u32], Vec::new());
        for c in &corners {
            let mut x = c[0][0];
            for _ in 0..c.len() {
                link.push(x);
                x = c.iter().find(|p| p[0] == x).unwrap()[1];
            }
            starts.push(link.len() as u32);
        }
        (starts, link)
    }

    #[test]
    fn left_push_of_the_equator() {
        let (p, f) = octahedron();
        // The equator 0 -> 2 -> 1 -> 3 turns counterclockwise about +z, so its left side is
        // the top: each vertex's fan there is two faces, one crossed edge, to the apex 4.
        let walk = vec![0, 2, 1, 3];
        let corners =
            Rotation::Corners(Corners::build(p.len(), &f, std::slice::from_ref(&walk)).unwrap());
        let cs = corners.left_crossings(0, &walk).unwrap();
        let crossed: Vec<(u32, u32)> = cs.iter().map(|c| (c.hub, c.rim)).collect();
        assert_eq!(crossed, vec![(0, 4), (2, 4), (1, 4), (3, 4)]);
        // Entering (hub, cw, rim) from (hub, rim, ccw): at vertex 0 from face (0, 4, 3) into
        // face (0, 2, 4).
        assert_eq!(corners.sides(cs[0].hub, cs[0].rim), Some((2, 3)));
        // The same from the rings of the octahedron.
        let (starts, link) = rings(&f);
        let rings = Rotation::Rings {
            starts: &starts,
            link: &link,
        };
        assert_eq!(rings.left_crossings(0, &walk).unwrap(), cs);
        assert_eq!(rings.sides(0, 4), Some((2, 3)));
        for c in &cs {
            let (plus, minus) = pushed_point((&p).into(), [0.0; 3], &corners, c, 1e-3).unwrap();
            // Above the edge midpoint, outward (away from the origin) and inward.
            assert!(norm(plus) > norm(minus));
            let mid = scale(add(p[c.hub as usize], p[c.rim as usize]), 0.5);
            assert!((norm(sub(plus, mid)) - norm(sub(minus, mid))).abs() < 1e-15);
            // eps = 1e-3 of the faces' altitude, sqrt(3/2).
            assert!((norm(sub(plus, mid)) - 1e-3 * 1.5f64.sqrt()).abs() < 1e-12);
        }
        // Reversed, the left side is the bottom.
        let rev = vec![3, 1, 2, 0];
        let cs = corners.left_crossings(0, &rev).unwrap();
        assert!(cs.iter().all(|c| c.rim == 5));
        // A meridian 0 -> 4 -> 1 -> 5 meets the equator's push-off at the midpoints of
        // (0, 4), which it runs hub -> rim, and (1, 4), which it runs rim -> hub: net zero, as
        // every intersection number on a sphere.
        let meridian = vec![0, 4, 1, 5];
        let walks = vec![walk.clone(), meridian.clone()];
        let corners = Rotation::Corners(Corners::build(p.len(), &f, &walks).unwrap());
        let crossings: Vec<Vec<Crossing>> = walks
            .iter()
            .enumerate()
            .map(|(k, w)| corners.left_crossings(k, w).unwrap())
            .collect();
        let j = crossing_counts(&walks, |k| &crossings[k][..], &Store::in_memory());
        assert_eq!(j, vec![0, 0, 0, 0]);
    }

    #[test]
    fn bad_walks_and_meshes_are_reported() {
        let (p, f) = octahedron();
        // 0 and 1 are opposite: not an edge.
        let walk = vec![0, 1, 2];
        let corners =
            Rotation::Corners(Corners::build(p.len(), &f, std::slice::from_ref(&walk)).unwrap());
        let err = corners.left_crossings(7, &walk).unwrap_err().to_string();
        assert!(
            err.contains("cycle 7") && err.contains("not joined"),
            "{err}"
        );
        // An open mesh: drop a face.
        let walk = vec![0, 2, 1, 3];
        let corners = Rotation::Corners(
            Corners::build(p.len(), &f[1..], std::slice::from_ref(&walk)).unwrap(),
        );
        assert!(corners.left_crossings(0, &walk).is_err());
        // A flipped face duplicates a directed edge.
        let mut g = f.clone();
        g[0].swap(0, 1);
        assert!(Corners::build(p.len(), &g, std::slice::from_ref(&walk)).is_err());
        // Indices out of range, degenerate triangles.
        assert!(Corners::build::<Vec<u32>>(3, &f, &[]).is_err());
        assert!(Corners::build::<Vec<u32>>(6, &[[0, 0, 1]], &[]).is_err());
    }
}
