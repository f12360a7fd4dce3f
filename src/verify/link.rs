//! Linking numbers of closed polylines, by counting crossings in a projection.
//!
//! Both curves are projected along a fixed generic direction `d` onto the plane spanned by
//! `(e1, e2)`, `e1 x e2 = d`. The linking number is the sum of the signs of the crossings
//! where the first curve passes over the second (nearer a viewer at `+d`); the sum over the
//! crossings where the second passes over the first must be the same number, which checks
//! the count. Projected coordinates are snapped to integers (about 2^-40 of the surface's
//! size, far below any push-off distance), so that whether two segments cross is decided
//! exactly, with 128-bit orientation tests: a crossing is never counted twice or lost at a
//! shared polyline vertex. A projection in which a vertex falls on a segment, or two
//! crossing segments are at the same height, is degenerate and the next direction is tried.
//!
//! The many target curves (the push-offs of the basis cycles on one side) are put in a
//! uniform 2D grid once per direction; each segment of a loop then meets only the target
//! segments near it, so the cost follows the loop's length and the local density of
//! targets, not the product of curve lengths.
//!
//! The targets and every table of their projection (points, distinct segments, the grid's
//! cells and entries) grow with the basis, some 50 bytes a target point per direction: they
//! are arrays of the checker's store, so that they spill beyond its budget.

use std::ops::Deref;
use std::sync::OnceLock;

use bytemuck::{Pod, Zeroable};

use crate::storage::{Array, Store};

use super::flat::Flat;
use super::geom::{cross, dot, sub, unit, V3};

/// Fixed generic projection directions (not normalized): no axis, diagonal or simple
/// rational direction, so that grid-aligned or symmetric shapes do not project
/// degenerately.
const DIRECTIONS: [V3; 4] = [
    [0.402_113_728_9, 0.681_294_338_7, 0.598_076_211_4],
    [-0.733_216_505_1, 0.211_324_865_4, 0.646_446_609_4],
    [0.327_195_014_6, -0.840_896_415_3, 0.437_016_024_4],
    [0.839_286_755_2, 0.455_089_860_6, -0.297_537_658_3],
];

/// A point in projection: snapped plane coordinates and the height along `d` (a record of
/// 24 bytes without padding, for the store).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct Pt {
    x: i64,
    y: i64,
    z: f64,
}

#[derive(Debug, Clone, Copy)]
struct Frame {
    e1: V3,
    e2: V3,
    d: V3,
    center: V3,
    scale: f64,
}

impl Frame {
    fn new(direction: V3, center: V3, radius: f64) -> Frame {
        let d = unit(direction).expect("a nonzero direction");
        let helper = if d[0].abs() < 0.9 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        let e1 = unit(cross(helper, d)).expect("helper is not parallel to d");
        let e2 = cross(d, e1);
        Frame {
            e1,
            e2,
            d,
            center,
            scale: (1u64 << 39) as f64 / radius.max(1e-300),
        }
    }

    fn project(&self, p: V3) -> Pt {
        let q = sub(p, self.center);
        let snap = |v: f64| {
            let s = (v * self.scale).round();
            // Coordinates stay below 2^40 so that orientation products fit in i128.
            assert!(
                s.abs() < (1u64 << 40) as f64,
                "a point far outside the surface"
            );
            s as i64
        };
        Pt {
            x: snap(dot(q, self.e1)),
            y: snap(dot(q, self.e2)),
            z: dot(q, self.d),
        }
    }
}

#[inline]
fn orient(a: Pt, b: Pt, c: Pt) -> i128 {
    (b.x - a.x) as i128 * (c.y - a.y) as i128 - (b.y - a.y) as i128 * (c.x - a.x) as i128
}

enum Crossing {
    None,
    /// The sign of the crossing (`+1` when the second segment's direction is
    /// counterclockwise from the first's) and whether the first segment is on top.
    Proper {
        sign: i64,
        first_over: bool,
    },
    Degenerate,
}

/// How the segments `p0 p1` and `q0 q1` cross in projection, decided exactly.
fn crossing(p0: Pt, p1: Pt, q0: Pt, q1: Pt, ztol: f64) -> Crossing {
    let (o1, o2) = (orient(q0, q1, p0), orient(q0, q1, p1));
    if (o1 > 0 && o2 > 0) || (o1 < 0 && o2 < 0) {
        return Crossing::None;
    }
    let (o3, o4) = (orient(p0, p1, q0), orient(p0, p1, q1));
    if (o3 > 0 && o4 > 0) || (o3 < 0 && o4 < 0) {
        return Crossing::None;
    }
    if o1 == 0 || o2 == 0 || o3 == 0 || o4 == 0 {
        // A vertex on the other segment, or collinear overlap (the caller has checked
        // that the boxes meet): not a transversal crossing.
        return Crossing::Degenerate;
    }
    let lambda = o1 as f64 / (o1 - o2) as f64;
    let mu = o3 as f64 / (o3 - o4) as f64;
    let hp = p0.z + lambda * (p1.z - p0.z);
    let hq = q0.z + mu * (q1.z - q0.z);
    if (hp - hq).abs() <= ztol {
        return Crossing::Degenerate;
    }
    let det = (p1.x - p0.x) as i128 * (q1.y - q0.y) as i128
        - (p1.y - p0.y) as i128 * (q1.x - q0.x) as i128;
    Crossing::Proper {
        sign: if det > 0 { 1 } else { -1 },
        first_over: hp > hq,
    }
}

/// Target curves projected along one direction, with a grid of their segments.
///
/// Fundamental cycles share the tree paths they are made of, and so do their push-offs,
/// point for point: segments that are bit-identical (same points, same direction) are
/// stored once with the list of curves that run along them, so that a loop beside a
/// shared path tests each segment once, not once per cycle.
struct Projected {
    frame: Frame,
    pts: Array<Pt>,
    /// The end point of the segment starting at each point.
    next: Array<u32>,
    /// Distinct segments, by their first point.
    seg: Array<u32>,
    /// `members[member_start[u]..member_start[u + 1]]`: the curves along segment `u`.
    member_start: Array<u32>,
    members: Array<u32>,
    lo: [i64; 2],
    inv_cell: [f64; 2],
    dims: [usize; 2],
    start: Array<u32>,
    items: Array<u32>,
    ztol: f64,
}

impl Projected {
    fn new(store: &Store, curves: &Flat<V3>, frame: Frame, ztol: f64) -> Projected {
        let total = curves.total();
        let mut pts: Array<Pt> = store.with_capacity(total);
        let mut next: Array<u32> = store.with_capacity(total);
        let mut curve: Array<u32> = store.with_capacity(total);
        for (k, c) in curves.iter().enumerate() {
            let base = pts.len() as u32;
            for (i, &p) in c.iter().enumerate() {
                pts.push(frame.project(p));
                next.push(base + ((i + 1) % c.len()) as u32);
                curve.push(k as u32);
            }
        }
        let key = |i: usize| {
            let (a, b) = (pts[i], pts[next[i] as usize]);
            (a.x, a.y, a.z.to_bits(), b.x, b.y, b.z.to_bits(), curve[i])
        };
        let mut order: Array<u32> = store.from_fn(total, |i| i as u32);
        order.sort_unstable_by_key(|&i| key(i as usize));
        let mut seg: Array<u32> = store.with_capacity(0);
        let mut member_start: Array<u32> = store.with_capacity(0);
        let mut members: Array<u32> = store.with_capacity(total);
        for (j, &i) in order.iter().enumerate() {
            let same = j > 0 && {
                let (a, b) = (key(i as usize), key(order[j - 1] as usize));
                (a.0, a.1, a.2, a.3, a.4, a.5) == (b.0, b.1, b.2, b.3, b.4, b.5)
            };
            if !same {
                seg.push(i);
                member_start.push(members.len() as u32);
            }
            members.push(curve[i as usize]);
        }
        member_start.push(members.len() as u32);
        drop(order);
        drop(curve);

        let (mut lo, mut hi) = ([i64::MAX; 2], [i64::MIN; 2]);
        for p in &pts {
            lo = [lo[0].min(p.x), lo[1].min(p.y)];
            hi = [hi[0].max(p.x), hi[1].max(p.y)];
        }
        let side = ((seg.len() as f64).sqrt() as usize).clamp(1, 2048);
        let dims = [side, side];
        let inv_cell = [0, 1].map(|k| {
            let span = (hi[k] as f64 - lo[k] as f64).max(1.0);
            side as f64 / span * (1.0 - 1e-12)
        });
        let mut g = Projected {
            frame,
            pts,
            next,
            seg,
            member_start,
            members,
            lo,
            inv_cell,
            dims,
            start: store.with_capacity(0),
            items: store.with_capacity(0),
            ztol,
        };
        let ncell = dims[0] * dims[1];
        let mut count: Array<u32> = store.zeroed(ncell + 1);
        for &i in &g.seg {
            let (a, b) = (g.pts[i as usize], g.pts[g.next[i as usize] as usize]);
            g.for_cells(a, b, |c| count[c + 1] += 1);
        }
        for c in 0..ncell {
            count[c + 1] += count[c];
        }
        let mut fill: Array<u32> = store.with_capacity(ncell);
        fill.extend_from_slice(&count[..ncell]);
        let mut items: Array<u32> = store.zeroed(count[ncell] as usize);
        for (u, &i) in g.seg.iter().enumerate() {
            let (a, b) = (g.pts[i as usize], g.pts[g.next[i as usize] as usize]);
            g.for_cells(a, b, |c| {
                items[fill[c] as usize] = u as u32;
                fill[c] += 1;
            });
        }
        drop(fill);
        g.start = count;
        g.items = items;
        g
    }

    fn cell_range(&self, a: Pt, b: Pt) -> Option<[[usize; 2]; 2]> {
        let mut r = [[0; 2]; 2];
        for (k, (u, v)) in [(a.x, b.x), (a.y, b.y)].into_iter().enumerate() {
            let (mn, mx) = (u.min(v), u.max(v));
            let c0 = ((mn - self.lo[k]) as f64 * self.inv_cell[k]).floor();
            let c1 = ((mx - self.lo[k]) as f64 * self.inv_cell[k]).floor();
            if c1 < 0.0 || c0 >= self.dims[k] as f64 {
                return None;
            }
            r[k] = [c0.max(0.0) as usize, (c1 as usize).min(self.dims[k] - 1)];
        }
        Some(r)
    }

    fn for_cells(&self, a: Pt, b: Pt, mut f: impl FnMut(usize)) {
        if let Some(r) = self.cell_range(a, b) {
            for y in r[1][0]..=r[1][1] {
                for x in r[0][0]..=r[0][1] {
                    f(y * self.dims[0] + x);
                }
            }
        }
    }

    /// Signed linking numbers of the closed polylines `loop_curves` (as one 1-cycle) with
    /// every target curve, or `None` when this projection is degenerate for them.
    fn linking<C: Deref<Target = [V3]>>(
        &self,
        loop_curves: &[C],
        targets: usize,
    ) -> Option<Vec<i64>> {
        let mut over = vec![0i64; targets];
        let mut under = vec![0i64; targets];
        let mut candidates: Vec<u32> = Vec::new();
        for c in loop_curves {
            let proj: Vec<Pt> = c.iter().map(|&p| self.frame.project(p)).collect();
            for i in 0..proj.len() {
                let (p0, p1) = (proj[i], proj[(i + 1) % proj.len()]);
                let Some(r) = self.cell_range(p0, p1) else {
                    continue;
                };
                candidates.clear();
                for y in r[1][0]..=r[1][1] {
                    for x in r[0][0]..=r[0][1] {
                        let cell = y * self.dims[0] + x;
                        candidates.extend_from_slice(
                            &self.items[self.start[cell] as usize..self.start[cell + 1] as usize],
                        );
                    }
                }
                if r[0][0] != r[0][1] || r[1][0] != r[1][1] {
                    // A target segment listed in several of these cells counts once.
                    candidates.sort_unstable();
                    candidates.dedup();
                }
                let (bx0, bx1) = (p0.x.min(p1.x), p0.x.max(p1.x));
                let (by0, by1) = (p0.y.min(p1.y), p0.y.max(p1.y));
                for &u in &candidates {
                    let s = self.seg[u as usize] as usize;
                    let (q0, q1) = (self.pts[s], self.pts[self.next[s] as usize]);
                    if q0.x.max(q1.x) < bx0
                        || q0.x.min(q1.x) > bx1
                        || q0.y.max(q1.y) < by0
                        || q0.y.min(q1.y) > by1
                    {
                        continue;
                    }
                    match crossing(p0, p1, q0, q1, self.ztol) {
                        Crossing::None => {}
                        Crossing::Degenerate => return None,
                        Crossing::Proper { sign, first_over } => {
                            let m = &self.members[self.member_start[u as usize] as usize
                                ..self.member_start[u as usize + 1] as usize];
                            for &k in m {
                                if first_over {
                                    over[k as usize] += sign;
                                } else {
                                    under[k as usize] -= sign;
                                }
                            }
                        }
                    }
                }
            }
        }
        (over == under).then_some(over)
    }
}

/// Target curves (closed polylines) against which loops are linked, projected lazily
/// along as many directions as degenerate cases need.
pub(super) struct Targets {
    curves: Flat<V3>,
    center: V3,
    radius: f64,
    ztol: f64,
    projected: [OnceLock<Projected>; DIRECTIONS.len()],
}

impl Targets {
    /// Every point of the targets and of the loops that will be linked with them must lie
    /// within `radius` of `center`. The projections' tables come from the store of
    /// `curves`.
    pub fn new(curves: Flat<V3>, center: V3, radius: f64) -> Targets {
        Targets {
            curves,
            center,
            radius,
            ztol: 1e-12 * radius,
            projected: Default::default(),
        }
    }

    /// Target curve `k`.
    pub fn curve(&self, k: usize) -> &[V3] {
        self.curves.get(k)
    }

    /// The signed linking number of the 1-cycle `loop_curves` with each target, or `None`
    /// when every direction is degenerate for it. The curves may be vectors or store arrays.
    pub fn linking<C: Deref<Target = [V3]>>(&self, loop_curves: &[C]) -> Option<Vec<i64>> {
        for (i, dir) in DIRECTIONS.iter().enumerate() {
            let p = self.projected[i].get_or_init(|| {
                Projected::new(
                    self.curves.store(),
                    &self.curves,
                    Frame::new(*dir, self.center, self.radius),
                    self.ztol,
                )
            });
            if let Some(lk) = p.linking(loop_curves, self.curves.len()) {
                return Some(lk);
            }
        }
        None
    }
}

/// The curves `cs` as one [`Flat`] of an in-memory store (for tests).
#[cfg(test)]
fn flat(cs: &[Vec<V3>]) -> Flat<V3> {
    let mut f = Flat::new(&Store::in_memory());
    for c in cs {
        f.push(c);
    }
    f
}

/// The signed linking number of two closed polylines (a small convenience for tests).
#[cfg(test)]
fn linking_number(a: &[V3], b: &[V3]) -> Option<i64> {
    let r = a
        .iter()
        .chain(b)
        .map(|&p| super::geom::norm(p))
        .fold(0.0, f64::max);
    Targets::new(flat(&[b.to_vec()]), [0.0; 3], 1.01 * r)
        .linking(&[a.to_vec()])
        .map(|v| v[0])
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    fn circle(c: V3, e1: V3, e2: V3, r: f64, n: usize) -> Vec<V3> {
        (0..n)
            .map(|k| {
                let a = TAU * k as f64 / n as f64;
                [0, 1, 2].map(|i| c[i] + r * (a.cos() * e1[i] + a.sin() * e2[i]))
            })
            .collect()
    }

    #[test]
    fn crossings_are_decided_exactly() {
        let pt = |x: i64, y: i64, z: f64| Pt { x, y, z };
        let cross = |a, b, c, d| crossing(a, b, c, d, 1e-12);
        // A proper crossing, first segment on top, second turning counterclockwise.
        match cross(pt(0, 0, 1.0), pt(2, 2, 1.0), pt(0, 2, 0.0), pt(2, 0, 0.0)) {
            Crossing::Proper { sign, first_over } => assert_eq!((sign, first_over), (-1, true)),
            _ => panic!("a proper crossing"),
        }
        match cross(pt(0, 0, 0.0), pt(2, 2, 0.0), pt(2, 0, 1.0), pt(0, 2, 1.0)) {
            Crossing::Proper { sign, first_over } => assert_eq!((sign, first_over), (1, false)),
            _ => panic!("a proper crossing"),
        }
        // Apart, a vertex on the other segment, collinear overlap, equal heights.
        assert!(matches!(
            cross(pt(0, 0, 0.0), pt(1, 0, 0.0), pt(0, 1, 1.0), pt(1, 1, 1.0)),
            Crossing::None
        ));
        for (a, b, c, d) in [
            (pt(0, 0, 0.0), pt(2, 0, 0.0), pt(1, 0, 1.0), pt(1, 5, 1.0)),
            (pt(0, 0, 0.0), pt(4, 0, 0.0), pt(2, 0, 1.0), pt(6, 0, 1.0)),
            (pt(0, 0, 0.5), pt(2, 2, 0.5), pt(0, 2, 0.0), pt(2, 0, 1.0)),
        ] {
            assert!(matches!(cross(a, b, c, d), Crossing::Degenerate));
        }
    }

    #[test]
    fn hopf_link_and_unlinked_pairs() {
        let a = circle([0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 1.0, 64);
        let b = circle([1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], 1.0, 64);
        assert_eq!(linking_number(&a, &b), Some(-1));
        assert_eq!(linking_number(&b, &a), Some(-1));
        let rev: Vec<V3> = b.iter().rev().copied().collect();
        assert_eq!(linking_number(&a, &rev), Some(1));
        let far = circle([5.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], 1.0, 40);
        assert_eq!(linking_number(&a, &far), Some(0));
        let concentric = circle([0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 2.0, 40);
        assert_eq!(linking_number(&a, &concentric), Some(0));
        // Grid-aligned squares through each other: symmetric on purpose.
        let sq1 = vec![
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [2.0, 2.0, 0.0],
            [0.0, 2.0, 0.0],
        ];
        let sq2 = vec![
            [1.0, 1.0, -1.0],
            [1.0, 1.0, 1.0],
            [1.0, 3.0, 1.0],
            [1.0, 3.0, -1.0],
        ];
        assert_eq!(linking_number(&sq1, &sq2).map(i64::abs), Some(1));
    }

    #[test]
    fn torus_link_and_many_targets() {
        // (1, 2) curves on a torus: the (2, 4) torus link, Lk = +-2; the core links each twice.
        let curve = |phase: f64| -> Vec<V3> {
            (0..300)
                .map(|k| {
                    let u = TAU * k as f64 / 300.0;
                    let v = 2.0 * u + phase;
                    [
                        (2.0 + v.cos()) * u.cos(),
                        (2.0 + v.cos()) * u.sin(),
                        v.sin(),
                    ]
                })
                .collect()
        };
        let (a, b) = (curve(0.0), curve(std::f64::consts::PI));
        assert_eq!(linking_number(&a, &b).map(i64::abs), Some(2));
        let core = circle([0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 2.0, 100);
        let scale = |a: V3, s: f64| a.map(|x| x * s);
        // Many targets at once: meridian circles around the core, each linking it once.
        let targets: Vec<Vec<V3>> = (0..50)
            .map(|i| {
                let u = TAU * (i as f64 + 0.5) / 50.0;
                let radial = [u.cos(), u.sin(), 0.0];
                circle(scale(radial, 2.0), radial, [0.0, 0.0, 1.0], 0.5, 24)
            })
            .collect();
        let t = Targets::new(flat(&targets), [0.0; 3], 4.0);
        let lk = t.linking(std::slice::from_ref(&core)).unwrap();
        assert!(lk.iter().all(|&x| x.abs() == 1), "{lk:?}");
        // Two copies of the core as one 1-cycle: every number doubles.
        let lk2 = t.linking(&[core.clone(), core]).unwrap();
        assert_eq!(lk2, lk.iter().map(|x| 2 * x).collect::<Vec<_>>());
        // The (1, 2) curve stays outside the small circles' disks: linked with none.
        assert_eq!(t.linking(&[a]).unwrap(), vec![0; 50]);
    }
}
