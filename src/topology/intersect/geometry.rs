//! The triangle-pair test, over either [`Kernel`].
//!
//! The test rests on one fact: two closed triangles meet exactly when an edge of one meets
//! the other (when they cross, the ends of their common segment lie on their boundaries;
//! when coplanar and one contains the other, its edges are inside). The segment-triangle
//! test is the usual one: the segment's ends against the triangle's plane, then the three
//! signs of the line against the triangle's edges; coplanar segments are decided in a
//! coordinate plane onto which the triangle projects without collapsing.
//!
//! Two shortcuts decide the coplanar cases that flat neighbourhoods are made of, with fewer
//! predicates than the segment tests (and with the same answers; the tests compare them
//! with the plain segment tests of the first version):
//!
//! - Two coplanar triangles of non-zero area are disjoint exactly when the line of a side
//!   of one has the other's three corners strictly beyond it (the separating-axis theorem
//!   for convex polygons: compact disjoint convex sets are strictly separated by a line
//!   parallel to a side of one of them, and that side's own line then separates).
//! - Two coplanar triangles of non-zero area that share one vertex `o` meet elsewhere
//!   exactly when their angles at `o` overlap in more than `o` (near `o` each triangle is
//!   its angle), that is, when a side of one at `o` lies in the other's closed angle: each
//!   is a pair of orientation signs around `o`.
//!
//! Triangles come with their plane (see [`Kernel::plane`]) and their projection axis, made
//! once per triangle rather than once per pair, and the sides of one triangle's corners
//! against the other's plane are found once and reused by the segment tests.

use super::exact::Kernel;
use crate::mesh::VertexId;

/// A triangle ready for the pair test.
pub struct Tri<K: Kernel> {
    /// Vertex indices.
    pub v: [VertexId; 3],
    /// Corners.
    pub p: [K::P; 3],
    /// Its plane.
    pub plane: K::Plane,
    /// [`Kernel::axis`].
    pub axis: Option<(usize, i8)>,
}

impl<K: Kernel> Clone for Tri<K> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<K: Kernel> Copy for Tri<K> {}

impl<K: Kernel> Default for Tri<K> {
    fn default() -> Self {
        Tri {
            v: [0; 3],
            p: Default::default(),
            plane: Default::default(),
            axis: None,
        }
    }
}

impl<K: Kernel> Tri<K> {
    /// The triangle with indices `v` and corners `p`.
    pub fn new(v: [VertexId; 3], p: [K::P; 3]) -> Tri<K> {
        let mut t = Tri {
            v,
            p,
            ..Tri::default()
        };
        t.prepare();
        t
    }

    /// Makes the plane and the axis of the corners `p`.
    pub fn prepare(&mut self) {
        self.plane = K::plane(&self.p);
        self.axis = K::axis(&self.plane, &self.p);
    }

    /// `orient3d(p[0], p[1], p[2], q)`.
    fn side(&self, q: K::P) -> i8 {
        K::side(&self.plane, &self.p, q)
    }

    /// The orientation of the corners projected along `k`.
    fn orient2d(&self, k: usize) -> i8 {
        match self.axis {
            Some((a, s)) if a == k => s,
            _ => K::orient2d(self.p[0], self.p[1], self.p[2], k),
        }
    }
}

/// Whether two triangles intersect in more than they share: `Some(number of shared
/// vertices)` if they do. Triangles that repeat an index, or share all three vertices,
/// are never reported.
pub fn intersecting<K: Kernel>(a: &Tri<K>, b: &Tri<K>) -> Option<u8> {
    if index_degenerate(&a.v) || index_degenerate(&b.v) {
        return None;
    }
    // Positions of the shared vertices: (corner in a, corner in b).
    let mut shared = [(0usize, 0usize); 3];
    let mut n = 0;
    for (i, x) in a.v.iter().enumerate() {
        for (j, y) in b.v.iter().enumerate() {
            if x == y {
                shared[n] = (i, j);
                n += 1;
            }
        }
    }
    let hit = match n {
        0 => triangles_meet(a, b),
        1 => share_a_vertex(a, b, shared[0])?,
        2 => {
            let (i0, j0) = shared[0];
            let (i1, j1) = shared[1];
            let ob = b.p[3 - j0 - j1];
            let (u, v) = (a.p[i0], a.p[i1]);
            // Transversal or flat neighbours meet in the edge only; folded ones overlap.
            // (`orient3d(u, v, oa, ob)` is `a`'s side of `ob` up to the sign of a
            // permutation.)
            if a.side(ob) != 0 {
                false
            } else if a.axis.is_none() || b.axis.is_none() {
                return None;
            } else {
                // `u, v, oa` are `a`'s corners, turning as `a` does when `u` is followed
                // by `v` in `a`.
                let (k, turn) = a.axis.expect("checked above");
                let turn = if i1 == (i0 + 1) % 3 { turn } else { -turn };
                turn == K::orient2d(u, v, ob, k)
            }
        }
        _ => return None,
    };
    hit.then_some(n as u8)
}

/// The test of [`intersecting`] for triangles that share exactly the vertex at corners
/// `(i, j)`: whether they meet beyond it, or `None` when one has zero area.
fn share_a_vertex<K: Kernel>(a: &Tri<K>, b: &Tri<K>, (i, j): (usize, usize)) -> Option<bool> {
    // When the other two corners of one triangle are strictly on one side of the other's
    // plane, all of it but the shared vertex is.
    let (a1, a2) = (a.p[(i + 1) % 3], a.p[(i + 2) % 3]);
    let (b1, b2) = (b.p[(j + 1) % 3], b.p[(j + 2) % 3]);
    let (s1, s2) = (a.side(b1), a.side(b2));
    if s1 * s2 > 0 {
        return Some(false);
    }
    let coplanar = s1 == 0 && s2 == 0;
    let (mut t1, mut t2) = (0, 0);
    if !coplanar {
        (t1, t2) = (b.side(a1), b.side(a2));
        if t1 * t2 > 0 {
            return Some(false);
        }
    }
    let (Some((ka, _)), Some(_)) = (a.axis, b.axis) else {
        return None;
    };
    if coplanar {
        // `o, a1, a2` is a rotation of `a`'s corners, so it turns as `a` does (and so for
        // `b`, when its own axis is `ka`).
        let sa = a.orient2d(ka);
        let sb = b.orient2d(ka);
        return Some(angles_overlap::<K>(
            a.p[i],
            [a1, a2],
            [b1, b2],
            ka,
            [sa, sb],
        ));
    }
    // The sides opposite the shared vertex: the triangles meet beyond it exactly when one
    // of these meets the other triangle.
    Some(
        segment_meets_triangle(a1, a2, b, Some((t1, t2)))
            || segment_meets_triangle(b1, b2, a, Some((s1, s2))),
    )
}

/// Whether the angles at `o` of the coplanar triangles `o, a` and `o, b` (both of non-zero
/// area in the projection along `k`, where they turn as `turns` says) have a common point
/// other than `o`: whether a side of one lies in the closed angle of the other.
fn angles_overlap<K: Kernel>(
    o: K::P,
    a: [K::P; 2],
    b: [K::P; 2],
    k: usize,
    [sa, sb]: [i8; 2],
) -> bool {
    // x[i][j]: the side of b[j] against the line from o through a[i].
    let x = [0, 1].map(|i| [0, 1].map(|j| K::orient2d(o, a[i], b[j], k)));
    // A point q (not at o) is in the angle of o, a exactly when it is on a[1]'s side of the
    // line o a[0] (or on it) and on a[0]'s side of the line o a[1] (or on it).
    let weakly = |s: i8, want: i8| s == 0 || s == want;
    let b_in_a = |j: usize| weakly(x[0][j], sa) && weakly(x[1][j], -sa);
    // orient2d(o, b[j], a[i]) = -x[i][j].
    let a_in_b = |i: usize| weakly(-x[i][0], sb) && weakly(-x[i][1], -sb);
    b_in_a(0) || b_in_a(1) || a_in_b(0) || a_in_b(1)
}

/// Whether a vertex index repeats.
pub fn index_degenerate(t: &[VertexId; 3]) -> bool {
    t[0] == t[1] || t[1] == t[2] || t[0] == t[2]
}

/// Strict sides `+1`/`-1` of a set of signs: (some positive, some negative).
fn mixed(signs: &[i8]) -> bool {
    signs.iter().any(|&s| s > 0) && signs.iter().any(|&s| s < 0)
}

/// Whether two closed triangles have a common point.
pub fn triangles_meet<K: Kernel>(a: &Tri<K>, b: &Tri<K>) -> bool {
    // Quick rejection: one triangle strictly on one side of the other's plane. The sides
    // are kept for the segment tests below: `sides[0]` are `b`'s corners against `a`.
    let mut sides = [None, None];
    for (n, (s, t)) in [(a, b), (b, a)].into_iter().enumerate() {
        if let Some((k, _)) = s.axis {
            let o = t.p.map(|p| s.side(p));
            if o.iter().all(|&x| x > 0) || o.iter().all(|&x| x < 0) {
                return false;
            }
            if o == [0; 3] {
                return coplanar_triangles_meet(s, t, k);
            }
            sides[n] = Some(o);
        }
    }
    let pair = |o: Option<[i8; 3]>, i: usize| o.map(|o| (o[i], o[(i + 1) % 3]));
    (0..3).any(|i| segment_meets_triangle(a.p[i], a.p[(i + 1) % 3], b, pair(sides[1], i)))
        || (0..3).any(|i| segment_meets_triangle(b.p[i], b.p[(i + 1) % 3], a, pair(sides[0], i)))
}

/// Whether triangles `s` (of non-zero area in the projection along `k`) and `t`, in one
/// plane, meet.
fn coplanar_triangles_meet<K: Kernel>(s: &Tri<K>, t: &Tri<K>, k: usize) -> bool {
    if separated(s, t, k) {
        return false;
    }
    if t.axis.is_some() {
        // Both of non-zero area (then `t` too projects one-to-one along `k`): disjoint
        // exactly when a side of one separates.
        return !separated(t, s, k);
    }
    // `t` is a segment: sides that cross, or a corner of one inside the other.
    (0..3).any(|i| {
        (0..3).any(|j| segments_meet_2d::<K>(s.p[i], s.p[(i + 1) % 3], t.p[j], t.p[(j + 1) % 3], k))
    }) || inside_2d(s.p[0], t, k)
        || inside_2d(t.p[0], s, k)
}

/// Whether the line of a side of `s` (of non-zero area along `k`) has the three corners of
/// `t` strictly beyond it, in the projection along `k`.
fn separated<K: Kernel>(s: &Tri<K>, t: &Tri<K>, k: usize) -> bool {
    let inner = s.orient2d(k);
    (0..3).any(|i| {
        t.p.iter()
            .all(|&q| K::orient2d(s.p[i], s.p[(i + 1) % 3], q, k) == -inner)
    })
}

/// Whether `x`, in the plane of `t`, is in the closed triangle `t`; in the projection along
/// `k`. A triangle of zero area contains nothing here (its sides are tested as segments).
fn inside_2d<K: Kernel>(x: K::P, t: &Tri<K>, k: usize) -> bool {
    let [a, b, c] = t.p;
    let o = [
        K::orient2d(a, b, x, k),
        K::orient2d(b, c, x, k),
        K::orient2d(c, a, x, k),
    ];
    t.orient2d(k) != 0 && !mixed(&o)
}

/// Whether segment `p q`, in the plane of `t`, meets the closed triangle `t` (of non-zero
/// area in the projection along `k`).
fn segment_meets_triangle_2d<K: Kernel>(p: K::P, q: K::P, t: &Tri<K>, k: usize) -> bool {
    inside_2d(p, t, k)
        || inside_2d(q, t, k)
        || (0..3).any(|i| segments_meet_2d::<K>(p, q, t.p[i], t.p[(i + 1) % 3], k))
}

/// Whether the closed segment `p q` meets the closed triangle `t` (which may have zero
/// area, and the segment zero length); `sides`, when known, are `p`'s and `q`'s sides of
/// `t`'s plane.
pub fn segment_meets_triangle<K: Kernel>(
    p: K::P,
    q: K::P,
    t: &Tri<K>,
    sides: Option<(i8, i8)>,
) -> bool {
    let [a, b, c] = t.p;
    let Some((k, _)) = t.axis else {
        // A triangle of zero area is the union of its sides.
        return (0..3).any(|i| segments_meet::<K>(p, q, t.p[i], t.p[(i + 1) % 3]));
    };
    let (op, oq) = sides.unwrap_or_else(|| (t.side(p), t.side(q)));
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
        K::orient3d(p, q, a, b),
        K::orient3d(p, q, b, c),
        K::orient3d(p, q, c, a),
    ])
}

/// Whether the closed segments `p q` and `r s` (in space) meet.
fn segments_meet<K: Kernel>(p: K::P, q: K::P, r: K::P, s: K::P) -> bool {
    if K::orient3d(p, q, r, s) != 0 {
        return false;
    }
    // Coplanar: a coordinate plane onto which a non-collinear triple projects one-to-one.
    for t in [[p, q, r], [p, q, s], [p, r, s], [q, r, s]] {
        if let Some(k) = (0..3).find(|&k| K::orient2d(t[0], t[1], t[2], k) != 0) {
            return segments_meet_2d::<K>(p, q, r, s, k);
        }
    }
    // All four on one line: compare along it, in lexicographic order.
    collinear_overlap::<K>(p, q, r, s, None)
}

/// Whether segments `p q` and `r s`, in one plane, meet; decided in the projection along
/// axis `k`, which must be one-to-one on that plane (or on their common line).
fn segments_meet_2d<K: Kernel>(p: K::P, q: K::P, r: K::P, s: K::P, k: usize) -> bool {
    let (o1, o2) = (K::orient2d(p, q, r, k), K::orient2d(p, q, s, k));
    let (o3, o4) = (K::orient2d(r, s, p, k), K::orient2d(r, s, q, k));
    if o1 * o2 > 0 || o3 * o4 > 0 {
        return false;
    }
    if o1 == 0 && o2 == 0 && o3 == 0 && o4 == 0 {
        return collinear_overlap::<K>(p, q, r, s, Some(k));
    }
    true
}

/// Whether collinear segments `p q` and `r s` overlap, comparing the points' coordinates
/// (all, or those left when `drop` is dropped) in lexicographic order (which orders any
/// line consistently).
fn collinear_overlap<K: Kernel>(p: K::P, q: K::P, r: K::P, s: K::P, drop: Option<usize>) -> bool {
    let le = |a: K::P, b: K::P| K::lex(a, b, drop).is_le();
    let (lo1, hi1) = if le(p, q) { (p, q) } else { (q, p) };
    let (lo2, hi2) = if le(r, s) { (r, s) } else { (s, r) };
    let lo = if K::lex(lo1, lo2, drop).is_ge() {
        lo1
    } else {
        lo2
    };
    let hi = if le(hi1, hi2) { hi1 } else { hi2 };
    le(lo, hi)
}
