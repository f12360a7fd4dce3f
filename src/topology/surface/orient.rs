//! Orientation: turning a surface outward, by the sign of its enclosed volume or, where that
//! is certain, by the ring of its lowest vertex.

use crate::mesh::Points;

use super::coords::Coords;

/// Whether the rings of a surface point inward, read off its lowest vertex when that is
/// certain; `None` leaves it to the enclosed volume ([`orient_outward_rings`]). `points`
/// and the rings are in sweep positions; `mag` bounds `|p0 d0| + |p1 d1| + |p2 d2|` over all
/// vertices.
///
/// Why it holds: let `v` be vertex 0, the lowest along `d`. When its rounded height is below
/// the next vertex's by more than the roundings of any two heights (each within `3.01 u mag`,
/// `u` the unit roundoff), it is lower than every other vertex for certain, so no part of
/// the surface is below it and the side of the surface just below `v` is outside the solid.
/// Its link then lies in the open half-space above `v`; seen from `v`, on an embedded
/// surface, it is a simple closed curve around the inside, and so is its central projection
/// onto the plane at height 1 above `v`: the polygon of the points `(w - v) / t_w`, `t_w`
/// the height of the neighbour `w` above `v`. Faces that point outward go around that
/// polygon clockwise seen from above (as around the apex of a cone), so its signed area,
/// `sum c_k / (t_k t_(k+1))` with `c_k = d . ((w_k - v) x (w_(k+1) - v))` over the ring, is
/// negative. Each term is computed to a relative error below `1e-8` of its magnitudes
/// (differences and products of doubles, the heights `t` at least `1e-6` of theirs), so a
/// sum beyond `1e-6` of the magnitudes has the sign of the exact one.
///
/// This replaces a pass over all the faces that summed their volume roughly (0.15-0.3 s of
/// the Reeb stage on 21.87M triangles) with work on one ring. On an embedded surface the
/// answer is the volume's; on one that intersects itself the two can differ, and the
/// volume has no better claim there.
pub(super) fn lowest_inward(
    points: Points,
    link_start: &[u32],
    link: &[u32],
    d: [f64; 3],
    mag: f64,
) -> Option<bool> {
    if points.len() < 2 || link_start.len() < 2 {
        return None;
    }
    let v = points.get(0);
    let (h0, h1) = (height_along(v, d), height_along(points.get(1), d));
    // 16 EPSILON is 32 u, well above the 6.02 u mag of two heights' roundings.
    let gap = h1 - h0;
    if gap.is_nan() || gap <= 16.0 * f64::EPSILON * mag {
        return None;
    }
    let ring = &link[link_start[0] as usize..link_start[1] as usize];
    let k = ring.len();
    if !(3..=1 << 20).contains(&k) {
        return None;
    }
    let ad = d.map(f64::abs);
    let offset = |w: u32| {
        let p = points.get(w as usize);
        [p[0] - v[0], p[1] - v[1], p[2] - v[2]]
    };
    // The height above v and its magnitudes; `None` unless well away from zero (and from
    // the subnormal range, where roundings are absolute).
    let lift = |a: [f64; 3]| {
        let t = height_along(a, d);
        let m = ad[0] * a[0].abs() + ad[1] * a[1].abs() + ad[2] * a[2].abs();
        (m > 1e-100 && t > 1e-6 * m).then_some(t)
    };
    let (mut sum, mut size) = (0.0f64, 0.0f64);
    let mut a = offset(ring[k - 1]);
    let mut ta = lift(a)?;
    for &w in ring {
        let b = offset(w);
        let tb = lift(b)?;
        let c = triple(d, a, b);
        let (aa, ab) = (a.map(f64::abs), b.map(f64::abs));
        let magnitude = ad[0] * (aa[1] * ab[2] + aa[2] * ab[1])
            + ad[1] * (aa[0] * ab[2] + aa[2] * ab[0])
            + ad[2] * (aa[0] * ab[1] + aa[1] * ab[0]);
        if magnitude.is_nan() || magnitude <= 1e-280 {
            return None;
        }
        let s = ta * tb;
        sum += c / s;
        size += (magnitude + c.abs()) / s;
        (a, ta) = (b, tb);
    }
    (size.is_finite() && sum.abs() > 1e-6 * size).then_some(sum > 0.0)
}

/// The height of `p` along `d`.
#[inline(always)]
pub(super) fn height_along(p: [f64; 3], d: [f64; 3]) -> f64 {
    p[0] * d[0] + p[1] * d[1] + p[2] * d[2]
}

/// The signed volume enclosed by the faces, six times over.
pub(super) fn volume(positions: Points, faces: impl Iterator<Item = [u32; 3]>) -> f64 {
    match positions {
        Points::Single(p) => volume_of(p, faces),
        Points::Double(p) => volume_of(p, faces),
    }
}

/// [`volume`] for one precision (a pass over all the faces: no test of it per vertex).
fn volume_of(positions: impl Coords, faces: impl Iterator<Item = [u32; 3]>) -> f64 {
    faces
        .map(|t| {
            let [a, b, c] = t.map(|v| positions.at(v as usize));
            triple(a, b, c)
        })
        .sum()
}

/// Six times the signed volume of the tetrahedron of the origin and the face `(a, b, c)`.
#[inline(always)]
fn triple(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
        + a[2] * (b[0] * c[1] - b[1] * c[0])
}

/// Reverses every ring from the same first neighbour (the surface's faces all flip).
pub(super) fn reverse_rings(link_start: &[u32], link: &mut [u32]) {
    for v in 0..link_start.len() - 1 {
        link[link_start[v] as usize..link_start[v + 1] as usize][1..].reverse();
    }
}

/// [`orient_outward`] for a surface known by its rings alone: the volume summed over the
/// faces of the rings as they are before any flip, the order in which `triangles` would list
/// them at that point, so the decision is the same to the last bit.
pub(super) fn orient_outward_rings(positions: Points, link_start: &[u32], link: &mut [u32]) {
    if volume(positions, ring_faces(link_start, link)) < 0.0 {
        reverse_rings(link_start, link);
    }
}

/// Each face of the rings once, from its smallest vertex `v`, as `(v, link[h], link[h + 1])`
/// (cyclically): each face has one smallest vertex, so there are a third as many as
/// half-edges.
pub(super) fn ring_faces<'a>(
    link_start: &'a [u32],
    link: &'a [u32],
) -> impl Iterator<Item = [u32; 3]> + 'a {
    (0..link_start.len().saturating_sub(1)).flat_map(move |v| {
        let ring = &link[link_start[v] as usize..link_start[v + 1] as usize];
        let v = v as u32;
        (0..ring.len()).filter_map(move |k| {
            let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
            (v < a && v < b).then_some([v, a, b])
        })
    })
}

/// Flips the surface when its faces point inward (a negative enclosed volume): every face,
/// and every ring reversed from the same first neighbour.
pub(super) fn orient_outward(
    positions: Points,
    triangles: &mut [[u32; 3]],
    link_start: &[u32],
    link: &mut [u32],
) {
    if volume(positions, triangles.iter().copied()) < 0.0 {
        for t in triangles.iter_mut() {
            t.swap(1, 2);
        }
        reverse_rings(link_start, link);
    }
}
