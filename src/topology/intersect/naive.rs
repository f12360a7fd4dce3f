//! The first version's pair test, kept as the naive twin of the fast paths: plain segment
//! tests over Shewchuk's predicates, with no shortcut and nothing made ahead. The tests
//! compare every answer of the search's kernels with it.

use robust::{Coord, Coord3D};

use crate::mesh::VertexId;

fn index_degenerate(t: &[VertexId; 3]) -> bool {
    t[0] == t[1] || t[1] == t[2] || t[0] == t[2]
}

/// Whether two triangles (vertex indices and positions) intersect in more than they share:
/// `Some(number of shared vertices)` if they do. Triangles that repeat an index, or share
/// all three vertices, are never reported.
pub fn intersecting(
    va: &[VertexId; 3],
    pa: &[[f64; 3]; 3],
    vb: &[VertexId; 3],
    pb: &[[f64; 3]; 3],
) -> Option<u8> {
    if index_degenerate(va) || index_degenerate(vb) {
        return None;
    }
    // Positions of the shared vertices: (corner in a, corner in b).
    let mut shared = [(0usize, 0usize); 3];
    let mut n = 0;
    for (i, a) in va.iter().enumerate() {
        for (j, b) in vb.iter().enumerate() {
            if a == b {
                shared[n] = (i, j);
                n += 1;
            }
        }
    }
    let hit = match n {
        0 => triangles_meet(pa, pb),
        1 => {
            // When the other two corners of one triangle are strictly on one side of the
            // other's plane, all of it but the shared vertex is.
            let (i, j) = shared[0];
            let (a1, a2) = (pa[(i + 1) % 3], pa[(i + 2) % 3]);
            let (b1, b2) = (pb[(j + 1) % 3], pb[(j + 2) % 3]);
            let s1 = orient3d(pa[0], pa[1], pa[2], b1);
            let s2 = orient3d(pa[0], pa[1], pa[2], b2);
            if s1 * s2 > 0 {
                return None;
            }
            let coplanar = s1 == 0 && s2 == 0;
            if !coplanar {
                let t1 = orient3d(pb[0], pb[1], pb[2], a1);
                let t2 = orient3d(pb[0], pb[1], pb[2], a2);
                if t1 * t2 > 0 {
                    return None;
                }
            }
            let (Some(ka), Some(_)) = (plane_axis(pa), plane_axis(pb)) else {
                return None;
            };
            // The sides opposite the shared vertex: the triangles meet beyond it exactly
            // when one of these meets the other triangle.
            if coplanar {
                segment_meets_triangle_2d(a1, a2, pb, ka)
                    || segment_meets_triangle_2d(b1, b2, pa, ka)
            } else {
                segment_meets_triangle(a1, a2, pb) || segment_meets_triangle(b1, b2, pa)
            }
        }
        2 => {
            let (i0, _) = shared[0];
            let (i1, _) = shared[1];
            let oa = pa[3 - i0 - i1];
            let ob_corner = (0..3).find(|&j| j != shared[0].1 && j != shared[1].1);
            let ob = pb[ob_corner.expect("a triangle has a third corner")];
            let (u, v) = (pa[i0], pa[i1]);
            // Transversal or flat neighbours meet in the edge only; folded ones overlap.
            if orient3d(u, v, oa, ob) != 0 {
                false
            } else if zero_area(pa) || zero_area(pb) {
                return None;
            } else {
                let k = plane_axis(pa).expect("a triangle of non-zero area has a plane axis");
                orient2d(u, v, oa, k) == orient2d(u, v, ob, k)
            }
        }
        _ => return None,
    };
    hit.then_some(n as u8)
}

/// The sign of the exact orientation of `d` against the plane `a, b, c`.
fn orient3d(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> i8 {
    let c3 = |p: [f64; 3]| Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    };
    sign(robust::orient3d(c3(a), c3(b), c3(c), c3(d)))
}

/// The sign of the exact orientation of `a, b, c` projected along axis `k` (dropping
/// coordinate `k`, keeping the other two in cyclic order).
fn orient2d(a: [f64; 3], b: [f64; 3], c: [f64; 3], k: usize) -> i8 {
    let c2 = |p: [f64; 3]| Coord {
        x: p[(k + 1) % 3],
        y: p[(k + 2) % 3],
    };
    sign(robust::orient2d(c2(a), c2(b), c2(c)))
}

fn sign(x: f64) -> i8 {
    if x > 0.0 {
        1
    } else if x < 0.0 {
        -1
    } else {
        0
    }
}

/// An axis along which the triangle projects to a triangle of non-zero area (so that the
/// projection is one-to-one on its plane), or `None` when its corners are collinear.
fn plane_axis(t: &[[f64; 3]; 3]) -> Option<usize> {
    (0..3).find(|&k| orient2d(t[0], t[1], t[2], k) != 0)
}

/// Whether the corners are collinear (or coincide): the triangle has zero area.
fn zero_area(t: &[[f64; 3]; 3]) -> bool {
    plane_axis(t).is_none()
}

/// Strict sides `+1`/`-1` of a set of signs: (some positive, some negative).
fn mixed(signs: &[i8]) -> bool {
    signs.iter().any(|&s| s > 0) && signs.iter().any(|&s| s < 0)
}

/// Whether two closed triangles have a common point.
pub fn triangles_meet(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3]) -> bool {
    // Quick rejection: one triangle strictly on one side of the other's plane.
    for (s, t) in [(a, b), (b, a)] {
        if let Some(k) = plane_axis(s) {
            let o = t.map(|p| orient3d(s[0], s[1], s[2], p));
            if o.iter().all(|&x| x > 0) || o.iter().all(|&x| x < 0) {
                return false;
            }
            if o == [0; 3] {
                return coplanar_triangles_meet(a, b, k);
            }
        }
    }
    (0..3).any(|i| segment_meets_triangle(a[i], a[(i + 1) % 3], b))
        || (0..3).any(|i| segment_meets_triangle(b[i], b[(i + 1) % 3], a))
}

/// Whether two triangles in one plane meet, decided in the projection along `k` (one-to-one
/// on the plane): sides that cross, or a corner of one inside the other.
fn coplanar_triangles_meet(a: &[[f64; 3]; 3], b: &[[f64; 3]; 3], k: usize) -> bool {
    (0..3).any(|i| (0..3).any(|j| segments_meet_2d(a[i], a[(i + 1) % 3], b[j], b[(j + 1) % 3], k)))
        || inside_2d(a[0], b, k)
        || inside_2d(b[0], a, k)
}

/// Whether `x`, in the plane of `t`, is in the closed triangle `t`; in the projection along
/// `k`. A triangle of zero area contains nothing here (its sides are tested as segments).
fn inside_2d(x: [f64; 3], t: &[[f64; 3]; 3], k: usize) -> bool {
    let [a, b, c] = *t;
    let o = [
        orient2d(a, b, x, k),
        orient2d(b, c, x, k),
        orient2d(c, a, x, k),
    ];
    orient2d(a, b, c, k) != 0 && !mixed(&o)
}

/// Whether segment `p q`, in the plane of `t`, meets the closed triangle `t` (of non-zero
/// area in the projection along `k`).
fn segment_meets_triangle_2d(p: [f64; 3], q: [f64; 3], t: &[[f64; 3]; 3], k: usize) -> bool {
    inside_2d(p, t, k)
        || inside_2d(q, t, k)
        || (0..3).any(|i| segments_meet_2d(p, q, t[i], t[(i + 1) % 3], k))
}

/// Whether the closed segment `p q` meets the closed triangle `t` (which may have zero
/// area, and the segment zero length).
pub fn segment_meets_triangle(p: [f64; 3], q: [f64; 3], t: &[[f64; 3]; 3]) -> bool {
    let [a, b, c] = *t;
    let Some(k) = plane_axis(t) else {
        // A triangle of zero area is the union of its sides.
        return (0..3).any(|i| segments_meet(p, q, t[i], t[(i + 1) % 3]));
    };
    let (op, oq) = (orient3d(a, b, c, p), orient3d(a, b, c, q));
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
        orient3d(p, q, a, b),
        orient3d(p, q, b, c),
        orient3d(p, q, c, a),
    ])
}

/// Whether the closed segments `p q` and `r s` (in space) meet.
fn segments_meet(p: [f64; 3], q: [f64; 3], r: [f64; 3], s: [f64; 3]) -> bool {
    if orient3d(p, q, r, s) != 0 {
        return false;
    }
    // Coplanar: a coordinate plane onto which a non-collinear triple projects one-to-one.
    for t in [[p, q, r], [p, q, s], [p, r, s], [q, r, s]] {
        if let Some(k) = plane_axis(&t) {
            return segments_meet_2d(p, q, r, s, k);
        }
    }
    // All four on one line: compare along it, in lexicographic order.
    collinear_overlap(p, q, r, s, |x: [f64; 3]| x)
}

/// Whether segments `p q` and `r s`, in one plane, meet; decided in the projection along
/// axis `k`, which must be one-to-one on that plane (or on their common line).
fn segments_meet_2d(p: [f64; 3], q: [f64; 3], r: [f64; 3], s: [f64; 3], k: usize) -> bool {
    let (o1, o2) = (orient2d(p, q, r, k), orient2d(p, q, s, k));
    let (o3, o4) = (orient2d(r, s, p, k), orient2d(r, s, q, k));
    if o1 * o2 > 0 || o3 * o4 > 0 {
        return false;
    }
    if o1 == 0 && o2 == 0 && o3 == 0 && o4 == 0 {
        return collinear_overlap(p, q, r, s, |x: [f64; 3]| {
            [x[(k + 1) % 3], x[(k + 2) % 3], 0.0]
        });
    }
    true
}

/// Whether collinear segments `p q` and `r s` overlap, comparing `key` of the points in
/// lexicographic order (which orders any line consistently).
fn collinear_overlap(
    p: [f64; 3],
    q: [f64; 3],
    r: [f64; 3],
    s: [f64; 3],
    key: impl Fn([f64; 3]) -> [f64; 3],
) -> bool {
    let lex = |a: [f64; 3], b: [f64; 3]| {
        a.partial_cmp(&b)
            .expect("coordinates are finite, so they compare")
    };
    let (kp, kq, kr, ks) = (key(p), key(q), key(r), key(s));
    let (lo1, hi1) = if lex(kp, kq).is_le() {
        (kp, kq)
    } else {
        (kq, kp)
    };
    let (lo2, hi2) = if lex(kr, ks).is_le() {
        (kr, ks)
    } else {
        (ks, kr)
    };
    let lo = if lex(lo1, lo2).is_ge() { lo1 } else { lo2 };
    let hi = if lex(hi1, hi2).is_le() { hi1 } else { hi2 };
    lex(lo, hi).is_le()
}
