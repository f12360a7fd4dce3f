//! Push-offs: a closed walk on the surface moved slightly off it, into the outside or the
//! inside, with a certificate that it went where it should.
//!
//! The walk is first slid beside itself on the surface ([`Surface::beside`]), so that every
//! point of it lies inside a face or inside an edge, never on a vertex. Each stop `p` is then
//! lifted to `p + h d`: `d` is the face's normal for a stop inside a face, and for a stop on
//! an edge the bisector of the edge's outer wedge (the direction halfway between the two
//! faces, through the outside), which points off both faces for any dihedral angle. For the
//! inside, the directions are reversed.
//!
//! # The certificate
//! The lifted curve is the top of a ribbon: for each segment `A B` of the walk beside (which
//! lies in one face `f`), the triangles `A B B'` and `A B' A'` (primes: lifted). When the
//! ribbon meets the surface only along the walk beside, the lifted curve lies on the chosen
//! side and is a push-off of the walk in the sense of linking numbers (the ribbon is the
//! isotopy). The check, per segment:
//! - the face `f`: the lifted points are strictly off `f`'s plane on the chosen side, so
//!   the ribbon meets that plane only along `A B`;
//! - the other face `g` of an edge that `A` lies on: the plane through that edge and `A`'s
//!   direction separates `f` from `g`; the check is that `B` and `B'` lie strictly on `f`'s
//!   side, so the ribbon meets that plane only along `A A'`, which meets `g` only at `A`;
//! - every other face: a conservative triangle-triangle test (near misses count as hits)
//!   through a uniform grid.
//!
//! A segment that fails has the heights `h` of both its ends halved, and is checked again;
//! heights start at half the inradius of the faces involved. A curve that cannot be
//! certified with heights above `1e-9` of the surface's size (some 500 times the resolution
//! of the linking computation) is reported as unverifiable (degenerate or self-intersecting
//! faces).

use crate::error::{Error, Result};

use super::geom::{add, cross, dot, scale, sub, triangles_meet, unit, Aabb, TriangleGrid, V3};
use super::surface::{Stop, Surface};

/// The side of the surface to push to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Side {
    /// Into the unbounded outside.
    Out,
    /// Into the enclosed solid.
    In,
}

impl Side {
    fn sign(self) -> f64 {
        match self {
            Side::Out => 1.0,
            Side::In => -1.0,
        }
    }
}

struct Lift {
    base: V3,
    dir: V3,
    h: f64,
    halvings: u32,
    /// For a stop on an edge: the edge and its ends.
    edge: Option<(u32, [u32; 2])>,
}

/// The push-off of the closed walk `walk` (local ids, at least two vertices) to `side`, as
/// a closed polyline (first point not repeated).
///
/// # Errors
/// [`Error::Unverifiable`] when the geometry is degenerate or self-intersecting near the walk
/// so that no push-off can be certified.
pub(super) fn push_off(
    surf: &Surface,
    grid: &TriangleGrid,
    walk: &[u32],
    side: Side,
) -> Result<Vec<V3>> {
    let stops = surf.beside(walk);
    let n = stops.len();
    let sign = side.sign();
    let size = surf.bbox.diagonal();
    let tol = 1e-12 * size;
    let min_h = 1e-9 * size;
    let degenerate = |what: String| Error::Unverifiable(what);

    let mut lifts: Vec<Lift> = Vec::with_capacity(n);
    for &(stop, _) in &stops {
        let base = surf.stop_point(stop);
        let lift = match stop {
            Stop::Corner { face, .. } => {
                let nrm = surf.normals[face as usize];
                if nrm == [0.0; 3] {
                    return Err(degenerate(format!("face {face} has zero area")));
                }
                Lift {
                    base,
                    dir: scale(nrm, sign),
                    h: 0.5 * surf.inradius[face as usize],
                    halvings: 0,
                    edge: None,
                }
            }
            Stop::Crossing { edge, .. } => {
                let ends = surf.ann.edge(edge as usize);
                let [f, g] = surf.ann.edge_faces(edge as usize);
                let w = outer_bisector(surf, ends, f, g).ok_or_else(|| {
                    degenerate(format!(
                        "faces {f} and {g} are degenerate or fold onto each other at edge {ends:?}"
                    ))
                })?;
                Lift {
                    base,
                    dir: scale(w, sign),
                    h: 0.5 * surf.inradius[f as usize].min(surf.inradius[g as usize]),
                    halvings: 0,
                    edge: Some((edge, ends)),
                }
            }
        };
        lifts.push(lift);
    }

    // Segments to check in this round; `stamp` keeps each list free of repeats.
    let mut pending: Vec<usize> = (0..n).collect();
    let mut stamp = vec![0u32; n];
    let mut round = 0u32;
    let mut touched = Vec::new();
    while !pending.is_empty() {
        round += 1;
        touched.clear();
        for &j in &pending {
            let (a, b) = (j, (j + 1) % n);
            let face = stops[j].1;
            match segment_ok(surf, grid, &lifts[a], &lifts[b], face, sign, tol) {
                Check::Ok => {}
                Check::Retry => {
                    for s in [a, b] {
                        if stamp[s] != round {
                            stamp[s] = round;
                            touched.push(s);
                        }
                    }
                }
                Check::Degenerate(why) => return Err(degenerate(why)),
            }
        }
        for &s in &touched {
            let l = &mut lifts[s];
            l.h *= 0.5;
            l.halvings += 1;
            if l.h < min_h {
                let face = stops[s].1;
                return Err(degenerate(format!(
                    "no push-off near face {face} clears the surface (faces too close or intersecting there)"
                )));
            }
        }
        // Segments next to a lowered stop are checked again.
        pending.clear();
        for &s in &touched {
            pending.extend([(s + n - 1) % n, s]);
        }
        pending.sort_unstable();
        pending.dedup();
    }
    Ok(lifts
        .iter()
        .map(|l| add(l.base, scale(l.dir, l.h)))
        .collect())
}

/// The unit bisector of the outer wedge at the edge `ends` between faces `f` and `g`:
/// halfway between the two faces' normals, or, when they nearly cancel (a very sharp or
/// very deep fold), between the two faces' in-plane directions away from the edge, turned
/// to the outside.
fn outer_bisector(surf: &Surface, ends: [u32; 2], f: u32, g: u32) -> Option<V3> {
    let (nf, ng) = (surf.normals[f as usize], surf.normals[g as usize]);
    if nf == [0.0; 3] || ng == [0.0; 3] {
        return None;
    }
    let s = add(nf, ng);
    let p = |v: u32| surf.positions[v as usize];
    let (a, b) = (p(ends[0]), p(ends[1]));
    let e = unit(sub(b, a))?;
    // The direction in face t's plane, perpendicular to the edge, into the face.
    let into = |t: u32| -> Option<V3> {
        let third = *surf.triangles[t as usize]
            .iter()
            .find(|&&v| v != ends[0] && v != ends[1])?;
        let d = sub(p(third), a);
        unit(sub(d, scale(e, dot(d, e))))
    };
    let (tf, tg) = (into(f)?, into(g)?);
    let t = add(tf, tg);
    let w = if dot(s, s) >= dot(t, t) {
        s
    } else {
        // The faces fold: g lies off f's outer side (a slit) or its inner side (a knife).
        scale(t, if dot(nf, tg) > 0.0 { 1.0 } else { -1.0 })
    };
    let w = unit(w)?;
    // Off both faces on the outer side, or the fold is too flat to tell.
    (dot(w, nf) > 1e-9 && dot(w, ng) > 1e-9).then_some(w)
}

enum Check {
    Ok,
    Retry,
    Degenerate(String),
}

fn segment_ok(
    surf: &Surface,
    grid: &TriangleGrid,
    a: &Lift,
    b: &Lift,
    face: u32,
    sign: f64,
    tol: f64,
) -> Check {
    let up = |l: &Lift| add(l.base, scale(l.dir, l.h));
    let (a_up, b_up) = (up(a), up(b));
    let nrm = scale(surf.normals[face as usize], sign);
    // Off the segment's own face, on the chosen side.
    if dot(a.dir, nrm) <= 1e-9 || dot(b.dir, nrm) <= 1e-9 {
        return Check::Degenerate(format!(
            "the push-off direction runs along face {face} (a degenerate fold)"
        ));
    }
    let p = |v: u32| surf.positions[v as usize];
    let tri = surf.triangles[face as usize];
    let centroid = scale(add(add(p(tri[0]), p(tri[1])), p(tri[2])), 1.0 / 3.0);
    let mut excluded = [face, face, face];
    for (k, (x, y, y_up)) in [(a, b, b_up), (b, a, a_up)].into_iter().enumerate() {
        let Some((edge, ends)) = x.edge else {
            continue;
        };
        let Some(e) = unit(sub(p(ends[1]), p(ends[0]))) else {
            return Check::Degenerate(format!("edge {ends:?} has zero length"));
        };
        let Some(mut nu) = unit(cross(e, x.dir)) else {
            return Check::Degenerate(format!("edge {ends:?}: direction along the edge"));
        };
        if dot(nu, sub(centroid, x.base)) < 0.0 {
            nu = scale(nu, -1.0);
        }
        // The other face of the edge, and its third vertex strictly across the plane.
        let [f0, f1] = surf.ann.edge_faces(edge as usize);
        let g = if f0 == face { f1 } else { f0 };
        excluded[k + 1] = g;
        let third = surf.triangles[g as usize]
            .iter()
            .copied()
            .find(|&v| v != ends[0] && v != ends[1])
            .expect("a triangle has a third vertex");
        if dot(nu, sub(p(third), x.base)) >= -tol {
            return Check::Degenerate(format!(
                "faces {face} and {g} fold onto each other at edge {ends:?}"
            ));
        }
        if dot(nu, sub(y.base, x.base)) <= tol {
            return Check::Degenerate(format!(
                "face {face}: a push-off segment runs along edge {ends:?}"
            ));
        }
        if dot(nu, sub(y_up, x.base)) <= tol {
            return Check::Retry;
        }
    }
    let ribbon = [[a.base, b.base, b_up], [a.base, b_up, a_up]];
    for t in &ribbon {
        let bbox = Aabb::of(t).grown(tol);
        let hit = grid.any_near(&bbox, |m| {
            if excluded.contains(&m) {
                return false;
            }
            triangles_meet(t, &surf.triangles[m as usize].map(&p), tol)
        });
        if hit {
            return Check::Retry;
        }
    }
    Check::Ok
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::verify::surface::of_shape;
    use hantun_gen::{check, GridParams, Shape, TorusParams};

    /// Every push-off of every basis cycle, and of some walks that turn back on themselves,
    /// stays off the surface and on its side, by the generator's own predicates.
    fn check_shape(name: &str, s: &Shape) {
        let surf = of_shape(s);
        let grid = TriangleGrid::new(
            &crate::storage::Store::in_memory(),
            &surf.positions,
            &surf.triangles,
        );
        let mut walks = surf.ann.basis_cycles();
        let b = walks[0].clone();
        walks.push(vec![b[0], b[1]]);
        walks.push(
            b.iter()
                .chain(b[1..b.len() - 1].iter().rev())
                .copied()
                .collect(),
        );
        for (i, w) in walks.iter().enumerate() {
            for side in [Side::Out, Side::In] {
                let c = push_off(&surf, &grid, w, side).unwrap();
                assert!(
                    !check::polyline_hits_surface(&s.positions, &s.faces, &c),
                    "{name}: walk {i} {side:?} touches the surface"
                );
                for p in c.iter().step_by(7) {
                    assert_eq!(
                        check::point_inside(&s.positions, &s.faces, *p),
                        side == Side::In,
                        "{name}: walk {i} {side:?} is on the wrong side at {p:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn push_offs_clear_the_surface_on_their_side() {
        let torus = hantun_gen::torus(&TorusParams {
            nu: 20,
            nv: 10,
            ..TorusParams::default()
        });
        check_shape("torus", &torus);
        // A thin tube of long triangles with a triangular cross-section: the first
        // heights reach across the tube and must be lowered.
        let thin = hantun_gen::torus(&TorusParams {
            major: 1.0,
            minor: 0.02,
            nu: 8,
            nv: 3,
        });
        check_shape("thin torus", &thin);
        // Right-angled creases, convex and concave, and a rotated and noisy copy.
        let mut lattice = hantun_gen::lattice(&GridParams::lattice(1, 1, 1));
        check_shape("lattice", &lattice);
        lattice.rotate(4);
        lattice.add_noise(0.1, 5);
        check_shape("lattice rotated+noise", &lattice);
        // Beams one voxel thick between holes of two: walls thinner than the faces are wide.
        let plate = hantun_gen::plate(&GridParams {
            a: 2,
            b: 2,
            c: 0,
            spacing: 3,
            thickness: 1,
        });
        check_shape("thin plate", &plate);
    }
}
