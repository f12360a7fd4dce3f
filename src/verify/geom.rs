//! A uniform grid of triangles and a conservative triangle-triangle intersection test: what
//! the push-off certification needs (the vector helpers are the crate's `geometry` module).

pub(super) use crate::geometry::{add, cross, dot, norm, scale, sub, unit, V3};
use crate::storage::{Array, Store};

/// Axis-aligned box `[lo, hi]` (plain data, so that a table of them can spill).
#[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub(super) struct Aabb {
    pub lo: V3,
    pub hi: V3,
}

impl Aabb {
    pub fn of(points: &[V3]) -> Aabb {
        let mut b = Aabb {
            lo: [f64::INFINITY; 3],
            hi: [f64::NEG_INFINITY; 3],
        };
        for p in points {
            for (k, &c) in p.iter().enumerate() {
                b.lo[k] = b.lo[k].min(c);
                b.hi[k] = b.hi[k].max(c);
            }
        }
        b
    }
    pub fn meets(&self, o: &Aabb) -> bool {
        (0..3).all(|k| self.lo[k] <= o.hi[k] && o.lo[k] <= self.hi[k])
    }
    /// The box grown by `d` on every side.
    pub fn grown(mut self, d: f64) -> Aabb {
        for k in 0..3 {
            self.lo[k] -= d;
            self.hi[k] += d;
        }
        self
    }
    pub fn diagonal(&self) -> f64 {
        norm(sub(self.hi, self.lo))
    }
    pub fn center(&self) -> V3 {
        scale(add(self.lo, self.hi), 0.5)
    }
}

/// A uniform grid over the triangles of a surface: each cell lists the triangles whose
/// bounding boxes meet it. Its tables are [`Array`]s of the checker's store: the boxes
/// alone take 48 bytes a triangle, the largest table of the check.
pub(super) struct TriangleGrid {
    /// Each triangle's box, to reject most candidates before the exact test.
    boxes: Array<Aabb>,
    lo: V3,
    inv_cell: f64,
    dims: [usize; 3],
    start: Array<u32>,
    items: Array<u32>,
}

impl TriangleGrid {
    /// Cells about the size of a typical triangle, and never more than about two per
    /// triangle, so that memory stays linear even for long, thin CAD triangles.
    pub fn new(store: &Store, positions: &[V3], triangles: &[[u32; 3]]) -> TriangleGrid {
        let boxes: Array<Aabb> = store.collect(
            triangles
                .iter()
                .map(|t| Aabb::of(&t.map(|v| positions[v as usize]))),
        );
        let all = Aabb::of(positions);
        let ext = sub(all.hi, all.lo);
        let mut sizes: Array<f64> = store.collect(
            boxes
                .iter()
                .map(|b| (0..3).map(|k| b.hi[k] - b.lo[k]).fold(0.0, f64::max)),
        );
        let typical = if sizes.is_empty() {
            1.0
        } else {
            let mid = sizes.len() / 2;
            *sizes.select_nth_unstable_by(mid, f64::total_cmp).1
        };
        let volume_cell = ((ext[0].max(1e-300) * ext[1].max(1e-300) * ext[2].max(1e-300))
            / (2.0 * triangles.len().max(1) as f64))
            .cbrt();
        let cell = typical
            .max(volume_cell)
            .max(all.diagonal() * 1e-9)
            .max(1e-300);
        let dims = [0, 1, 2].map(|k| ((ext[k] / cell) as usize + 1).min(1 << 20));
        drop(sizes);
        let mut grid = TriangleGrid {
            boxes: store.with_capacity(0),
            lo: all.lo,
            inv_cell: 1.0 / cell,
            dims,
            start: store.with_capacity(0),
            items: store.with_capacity(0),
        };
        let ncell = dims[0] * dims[1] * dims[2];
        let mut count: Array<u32> = store.zeroed(ncell + 1);
        for b in boxes.iter() {
            grid.for_cells(b, |c| count[c + 1] += 1);
        }
        for c in 0..ncell {
            count[c + 1] += count[c];
        }
        let mut fill: Array<u32> = store.collect(count[..ncell].iter().copied());
        let mut items: Array<u32> = store.zeroed(count[ncell] as usize);
        for (t, b) in boxes.iter().enumerate() {
            grid.for_cells(b, |c| {
                items[fill[c] as usize] = t as u32;
                fill[c] += 1;
            });
        }
        grid.start = count;
        grid.items = items;
        grid.boxes = boxes;
        grid
    }

    fn cell_range(&self, b: &Aabb) -> Option<[[usize; 2]; 3]> {
        let mut r = [[0; 2]; 3];
        for (k, rk) in r.iter_mut().enumerate() {
            let a = ((b.lo[k] - self.lo[k]) * self.inv_cell).floor();
            let z = ((b.hi[k] - self.lo[k]) * self.inv_cell).floor();
            if z < 0.0 || a >= self.dims[k] as f64 || a.is_nan() || z.is_nan() {
                return None;
            }
            *rk = [a.max(0.0) as usize, (z as usize).min(self.dims[k] - 1)];
        }
        Some(r)
    }

    fn for_cells(&self, b: &Aabb, mut f: impl FnMut(usize)) {
        if let Some(r) = self.cell_range(b) {
            for z in r[2][0]..=r[2][1] {
                for y in r[1][0]..=r[1][1] {
                    for x in r[0][0]..=r[0][1] {
                        f((z * self.dims[1] + y) * self.dims[0] + x);
                    }
                }
            }
        }
    }

    /// Calls `f` with every triangle whose box meets `b` (a triangle may come more than
    /// once); stops early and returns true when `f` does.
    pub fn any_near(&self, b: &Aabb, mut f: impl FnMut(u32) -> bool) -> bool {
        let Some(r) = self.cell_range(b) else {
            return false;
        };
        for z in r[2][0]..=r[2][1] {
            for y in r[1][0]..=r[1][1] {
                for x in r[0][0]..=r[0][1] {
                    let c = (z * self.dims[1] + y) * self.dims[0] + x;
                    for &t in &self.items[self.start[c] as usize..self.start[c + 1] as usize] {
                        if self.boxes[t as usize].meets(b) && f(t) {
                            return true;
                        }
                    }
                }
            }
        }
        false
    }
}

/// Whether the closed triangles `a` and `b` come within `tol` of meeting, erring towards
/// "yes": two triangles that are not coplanar meet iff an edge of one meets the other, and
/// every such test is inflated by `tol`; nearly coplanar triangles count as meeting when
/// they overlap in their common plane, and a degenerate triangle counts as meeting
/// whatever its box meets.
pub(super) fn triangles_meet(a: &[V3; 3], b: &[V3; 3], tol: f64) -> bool {
    if !Aabb::of(a).grown(tol).meets(&Aabb::of(b)) {
        return false;
    }
    let normal = |t: &[V3; 3]| unit(cross(sub(t[1], t[0]), sub(t[2], t[0])));
    let (Some(na), Some(nb)) = (normal(a), normal(b)) else {
        return true;
    };
    // Signed distances of each triangle's corners from the other's plane; a plane with
    // all of the other triangle strictly on one side separates them.
    let da = b.map(|p| dot(na, sub(p, a[0])));
    let db = a.map(|p| dot(nb, sub(p, b[0])));
    let apart = |d: &[f64; 3]| d.iter().all(|&x| x > tol) || d.iter().all(|&x| x < -tol);
    if apart(&da) || apart(&db) {
        return false;
    }
    (0..3).any(|k| {
        let j = (k + 1) % 3;
        segment_meets_triangle(a[k], a[j], db[k], db[j], b, nb, tol)
            || segment_meets_triangle(b[k], b[j], da[k], da[j], a, na, tol)
    })
}

/// Whether segment `p q`, at signed distances `dp`, `dq` from the plane of `t` (unit
/// normal `n`), comes within about `tol` of the closed triangle `t` (conservative: a
/// segment lying in the plane counts when it is near the triangle).
fn segment_meets_triangle(p: V3, q: V3, dp: f64, dq: f64, t: &[V3; 3], n: V3, tol: f64) -> bool {
    if (dp > tol && dq > tol) || (dp < -tol && dq < -tol) {
        return false;
    }
    // Points of the segment within the plane's slab: the crossing, and the ends that are
    // within `tol` of the plane.
    let crossing = (dp * dq < 0.0).then(|| add(p, scale(sub(q, p), dp / (dp - dq))));
    let ends = [(dp, p), (dq, q)].map(|(d, x)| (d.abs() <= tol).then_some(x));
    for x in [crossing, ends[0], ends[1]].into_iter().flatten() {
        if point_near_triangle(x, t, n, tol) {
            return true;
        }
    }
    // A segment that runs inside the slab: also check it against the triangle's edges.
    if dp.abs() <= tol && dq.abs() <= tol {
        for k in 0..3 {
            if segments_near_2d(p, q, t[k], t[(k + 1) % 3], n, tol) {
                return true;
            }
        }
    }
    false
}

/// `x` (near the plane of `t`, normal `n`) projects into `t` inflated by `tol`.
fn point_near_triangle(x: V3, t: &[V3; 3], n: V3, tol: f64) -> bool {
    for k in 0..3 {
        let (a, b) = (t[k], t[(k + 1) % 3]);
        let e = sub(b, a);
        let len = norm(e);
        // Signed distance of x from the edge line, positive inside.
        let d = dot(cross(e, sub(x, a)), n) / len.max(1e-300);
        if d < -tol {
            return false;
        }
    }
    true
}

/// Segments `p q` and `a b`, projected along `n`, come within `tol` (conservative).
fn segments_near_2d(p: V3, q: V3, a: V3, b: V3, n: V3, tol: f64) -> bool {
    let orient = |u: V3, v: V3, w: V3| dot(cross(sub(v, u), sub(w, u)), n);
    let (d1, d2) = (orient(a, b, p), orient(a, b, q));
    let (d3, d4) = (orient(p, q, a), orient(p, q, b));
    let lab = norm(sub(b, a)).max(1e-300);
    let lpq = norm(sub(q, p)).max(1e-300);
    let straddle =
        |x: f64, y: f64, l: f64| x * y <= 0.0 || x.abs() / l <= tol || y.abs() / l <= tol;
    straddle(d1, d2, lab) && straddle(d3, d4, lpq)
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: [V3; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

    #[test]
    fn triangle_pairs() {
        // Piercing.
        let b = [[0.2, 0.2, -1.0], [0.3, 0.2, 1.0], [0.2, 0.3, 1.0]];
        assert!(triangles_meet(&T, &b, 1e-12));
        // Above, parallel.
        let up = T.map(|p| add(p, [0.0, 0.0, 0.1]));
        assert!(!triangles_meet(&T, &up, 1e-12));
        // Within tolerance counts.
        let near = T.map(|p| add(p, [0.0, 0.0, 1e-13]));
        assert!(triangles_meet(&T, &near, 1e-12));
        // Crossing the plane outside the triangle.
        let out = [[2.0, 2.0, -1.0], [2.5, 2.0, 1.0], [2.0, 2.5, 1.0]];
        assert!(!triangles_meet(&T, &out, 1e-12));
        // Coplanar overlap and coplanar apart.
        let over = [[0.1, 0.1, 0.0], [2.0, 0.1, 0.0], [0.1, 2.0, 0.0]];
        assert!(triangles_meet(&T, &over, 1e-12));
        let apart = [[2.0, 2.0, 0.0], [3.0, 2.0, 0.0], [2.0, 3.0, 0.0]];
        assert!(!triangles_meet(&T, &apart, 1e-12));
        // An edge through the interior, the triangles otherwise apart (a T configuration).
        let tee = [[0.2, 0.2, 0.0], [0.2, 0.2, 1.0], [0.3, 0.25, 1.0]];
        assert!(triangles_meet(&T, &tee, 1e-12));
        // Interlocked (each pierces the other's edge region), no vertex inside the other.
        let lock = [[0.5, -0.5, -0.5], [0.5, 0.5, 0.5], [0.5, -0.5, 0.5]];
        assert!(triangles_meet(&T, &lock, 1e-12));
    }

    #[test]
    fn grid_finds_neighbours() {
        let positions: Vec<V3> = (0..20)
            .flat_map(|i| (0..20).map(move |j| [i as f64, j as f64, 0.0]))
            .collect();
        let mut tris = Vec::new();
        for i in 0..19u32 {
            for j in 0..19u32 {
                let v = i * 20 + j;
                tris.push([v, v + 20, v + 21]);
                tris.push([v, v + 21, v + 1]);
            }
        }
        let g = TriangleGrid::new(&Store::in_memory(), &positions, &tris);
        let probe = Aabb {
            lo: [5.2, 7.2, -0.1],
            hi: [5.4, 7.4, 0.1],
        };
        let mut found = vec![];
        g.any_near(&probe, |t| {
            found.push(t);
            false
        });
        let expect = (5 * 19 + 7) * 2;
        assert!(found.contains(&(expect as u32)) && found.contains(&(expect as u32 + 1)));
        assert!(found.len() < 40, "{}", found.len());
        let far = Aabb {
            lo: [50.0; 3],
            hi: [51.0; 3],
        };
        assert!(!g.any_near(&far, |_| true));
    }
}
#[cfg(test)]
mod regression {
    use super::*;

    /// A ribbon triangle of `tray_bottom_cad` whose plane passes through a vertex of a thin
    /// face far away: the end of that face's edge that is off the plane must not be tested
    /// as if it were on it.
    #[test]
    fn end_near_the_plane_only_counts_if_it_is_in_the_triangle() {
        let t = [
            [57.20376459757487, 0.0, -291.9662272135417],
            [49.87294101715088, 0.0, -290.54966735839844],
            [49.87294101715088, -0.16300612880830131, -290.54966735839844],
        ];
        let m = [
            [56.036190032958984, 0.0, -293.7139892578125],
            [56.37240982055664, 0.0, -292.9930114746094],
            [27.880470275878906, 0.0, -286.29998779296875],
        ];
        assert!(!triangles_meet(&t, &m, 5e-10));
    }
}
