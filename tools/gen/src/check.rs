//! Independent geometric and topological predicates, used as test oracles.
//!
//! Nothing here shares code with `hantun`: these functions decide what the
//! library under test must reproduce (linking of loops with core curves,
//! which side of the surface a point is on, whether a mesh is a closed
//! oriented 2-manifold and of which genus). They favour simplicity over
//! speed: ray casts and segment tests are linear in the number of triangles,
//! linking numbers quadratic in the number of segments.

use crate::vec3::{cross, dot, normalize, sub, V3};

/// Fixed generic directions (not normalized; components built from
/// irrational constants) for projections and ray casts: no axis, diagonal or
/// simple rational direction, so grid-aligned or symmetric inputs do not
/// produce degenerate configurations.
const DIRECTIONS: [V3; 3] = [
    [0.271_828_182_8, 0.577_215_664_9, 0.770_293_145_1],
    [-0.618_033_988_7, 0.141_421_356_2, 0.732_050_807_5],
    [0.414_213_562_3, -0.866_025_403_8, 0.302_775_637_7],
];

/// Linking number of two disjoint closed polylines (first point not repeated).
///
/// Both curves are projected along a fixed generic direction `d` onto a plane
/// with basis `(e1, e2)`, `e1 x e2 = d` (as seen by a viewer at `+d`), and the
/// signs of the crossings where `a` passes over `b` (nearer the viewer) are
/// summed: a crossing is positive when the 2D cross product
/// `over x under` is positive. The count where `b` passes over `a` must give
/// the same number; if it does not (a degenerate projection: a crossing
/// through a vertex, or segments overlapping in projection), the next fixed
/// direction is tried.
///
/// Assumptions: the curves are disjoint (otherwise the result is
/// meaningless) and at least one of the three directions is generic for
/// them, which holds unless the input is built to defeat it. With this
/// convention a curve crossing the disk of a counterclockwise circle along
/// the circle's right-hand normal links it +1, matching Gauss's integral.
pub fn linking_number(a: &[[f64; 3]], b: &[[f64; 3]]) -> i64 {
    let mut over = 0;
    for d in DIRECTIONS {
        let (o, u) = crossing_sums(a, b, normalize(d));
        if o == u {
            return o;
        }
        over = o;
    }
    over
}

/// Signed crossing sums `(a over b, b over a)` for projection direction `d`.
fn crossing_sums(a: &[V3], b: &[V3], d: V3) -> (i64, i64) {
    let helper = if d[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let e1 = normalize(cross(helper, d));
    let e2 = cross(d, e1);
    // (x, y, height) in the frame (e1, e2, d).
    let project = |c: &[V3]| -> Vec<V3> {
        c.iter()
            .map(|&p| [dot(p, e1), dot(p, e2), dot(p, d)])
            .collect()
    };
    let (pa, pb) = (project(a), project(b));
    let (mut over, mut under) = (0i64, 0i64);
    for i in 0..pa.len() {
        let (p0, p1) = (pa[i], pa[(i + 1) % pa.len()]);
        let r = [p1[0] - p0[0], p1[1] - p0[1]];
        for j in 0..pb.len() {
            let (q0, q1) = (pb[j], pb[(j + 1) % pb.len()]);
            let sv = [q1[0] - q0[0], q1[1] - q0[1]];
            let denom = r[0] * sv[1] - r[1] * sv[0];
            if denom == 0.0 {
                continue;
            }
            let w = [q0[0] - p0[0], q0[1] - p0[1]];
            let lam = (w[0] * sv[1] - w[1] * sv[0]) / denom;
            let mu = (w[0] * r[1] - w[1] * r[0]) / denom;
            // Half-open parameter ranges count a crossing through a shared
            // polyline vertex once.
            if !((0.0..1.0).contains(&lam) && (0.0..1.0).contains(&mu)) {
                continue;
            }
            let ha = p0[2] + lam * (p1[2] - p0[2]);
            let hb = q0[2] + mu * (q1[2] - q0[2]);
            // denom = r x sv; the crossing's sign is over x under.
            let s = if denom > 0.0 { 1 } else { -1 };
            if ha > hb {
                over += s;
            } else if hb > ha {
                under -= s;
            }
        }
    }
    (over, under)
}

/// Möller–Trumbore: parameter `t` with `o + t dir` on triangle `(v0, v1, v2)`,
/// if the line meets its closed interior and is not parallel to it.
#[inline]
fn ray_triangle(o: V3, dir: V3, v0: V3, v1: V3, v2: V3) -> Option<f64> {
    let e1 = sub(v1, v0);
    let e2 = sub(v2, v0);
    let pv = cross(dir, e2);
    let det = dot(e1, pv);
    if det == 0.0 {
        return None;
    }
    let inv = 1.0 / det;
    let tv = sub(o, v0);
    let u = dot(tv, pv) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let qv = cross(tv, e1);
    let v = dot(dir, qv) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    Some(dot(e2, qv) * inv)
}

fn corners(positions: &[V3], f: &[u32; 3]) -> (V3, V3, V3) {
    (
        positions[f[0] as usize],
        positions[f[1] as usize],
        positions[f[2] as usize],
    )
}

/// Whether `p` lies inside the solid bounded by the closed surface
/// `(positions, faces)`.
///
/// Counts the triangles hit by a ray from `p` along each of three fixed
/// generic directions; each parity is a vote and the majority wins. A ray
/// grazing an edge or vertex can miscount (hence the vote), and points on or
/// extremely near the surface get an arbitrary answer. The orientation of the
/// faces is not used.
pub fn point_inside(positions: &[[f64; 3]], faces: &[[u32; 3]], p: [f64; 3]) -> bool {
    let mut votes = 0;
    for d in DIRECTIONS {
        let hits = faces
            .iter()
            .filter(|f| {
                let (v0, v1, v2) = corners(positions, f);
                ray_triangle(p, d, v0, v1, v2).is_some_and(|t| t > 0.0)
            })
            .count();
        votes += hits % 2;
    }
    votes >= 2
}

/// Whether the closed segment `p q` touches any triangle (closed, so
/// grazing contacts count: the answer errs towards "hits").
pub fn segment_hits_surface(
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    p: [f64; 3],
    q: [f64; 3],
) -> bool {
    let dir = sub(q, p);
    let lo = [p[0].min(q[0]), p[1].min(q[1]), p[2].min(q[2])];
    let hi = [p[0].max(q[0]), p[1].max(q[1]), p[2].max(q[2])];
    faces.iter().any(|f| {
        let (v0, v1, v2) = corners(positions, f);
        // Bounding box rejection first: most triangles are far away.
        for k in 0..3 {
            if v0[k].max(v1[k]).max(v2[k]) < lo[k] || v0[k].min(v1[k]).min(v2[k]) > hi[k] {
                return false;
            }
        }
        ray_triangle(p, dir, v0, v1, v2).is_some_and(|t| (0.0..=1.0).contains(&t))
    })
}

/// Whether any segment of the closed polyline `poly` (last point joined to the
/// first) touches the surface.
pub fn polyline_hits_surface(
    positions: &[[f64; 3]],
    faces: &[[u32; 3]],
    poly: &[[f64; 3]],
) -> bool {
    (0..poly.len())
        .any(|i| segment_hits_surface(positions, faces, poly[i], poly[(i + 1) % poly.len()]))
}

/// Signed volume enclosed by a closed triangle surface: positive when the
/// faces are oriented with outward normals.
pub fn signed_volume(positions: &[[f64; 3]], faces: &[[u32; 3]]) -> f64 {
    faces
        .iter()
        .map(|f| {
            let (a, b, c) = corners(positions, f);
            dot(a, cross(b, c))
        })
        .sum::<f64>()
        / 6.0
}

/// Combinatorial summary of a closed oriented 2-manifold triangle mesh.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Topology {
    /// Number of vertices.
    pub vertices: usize,
    /// Number of undirected edges.
    pub edges: usize,
    /// Number of triangles.
    pub faces: usize,
    /// Number of connected components.
    pub components: usize,
    /// Euler characteristic `V - E + F`.
    pub euler: i64,
    /// Total genus, `(2 * components - euler) / 2`.
    pub genus: u64,
}

/// Checks that `faces` over `num_vertices` vertices form a closed,
/// consistently oriented 2-manifold and returns its counts and genus.
///
/// Checked: indices in range, no face repeating a vertex, every vertex used,
/// every directed edge in exactly one face and its reverse in another (so
/// every undirected edge has exactly two faces, with opposite orientations),
/// and the link of every vertex (the opposite edges of its faces) is a single
/// cycle (no pinched vertices). The error names the first violation found.
pub fn topology(num_vertices: usize, faces: &[[u32; 3]]) -> Result<Topology, String> {
    let key = |a: u32, b: u32| ((a as u64) << 32) | b as u64;
    let mut directed = Vec::with_capacity(3 * faces.len());
    let mut used = vec![false; num_vertices];
    for (fi, f) in faces.iter().enumerate() {
        if f.iter().any(|&v| v as usize >= num_vertices) {
            return Err(format!("face {fi} {f:?} has an index out of range"));
        }
        if f[0] == f[1] || f[1] == f[2] || f[0] == f[2] {
            return Err(format!("face {fi} {f:?} is degenerate"));
        }
        for k in 0..3 {
            used[f[k] as usize] = true;
            directed.push(key(f[k], f[(k + 1) % 3]));
        }
    }
    if let Some(v) = used.iter().position(|&u| !u) {
        return Err(format!("vertex {v} is not used by any face"));
    }
    directed.sort_unstable();
    for w in directed.windows(2) {
        if w[0] == w[1] {
            return Err(format!(
                "directed edge {}->{} appears twice (inconsistent orientation or non-manifold edge)",
                w[0] >> 32,
                w[0] & 0xffff_ffff
            ));
        }
    }
    for &e in &directed {
        let (a, b) = ((e >> 32) as u32, e as u32);
        if directed.binary_search(&key(b, a)).is_err() {
            return Err(format!(
                "edge {a}->{b} has no opposite edge (boundary or flipped face)"
            ));
        }
    }
    let edges = directed.len() / 2;
    drop(directed);

    // Link of each vertex: face (a, b, c) contributes b -> c to a's link.
    let mut link: Vec<(u32, u32, u32)> = Vec::with_capacity(3 * faces.len());
    for f in faces {
        for k in 0..3 {
            link.push((f[k], f[(k + 1) % 3], f[(k + 2) % 3]));
        }
    }
    link.sort_unstable();
    let mut start = 0;
    while start < link.len() {
        let v = link[start].0;
        let mut end = start;
        while end < link.len() && link[end].0 == v {
            end += 1;
        }
        let group = &link[start..end];
        // Directed-edge uniqueness makes each `from` unique within the group.
        let next = |from: u32| -> Option<u32> {
            group
                .binary_search_by_key(&from, |e| e.1)
                .ok()
                .map(|i| group[i].2)
        };
        let first = group[0].1;
        let mut cur = first;
        let mut steps = 0;
        loop {
            cur = next(cur).ok_or_else(|| format!("link of vertex {v} is not closed"))?;
            steps += 1;
            if cur == first || steps > group.len() {
                break;
            }
        }
        if steps != group.len() {
            return Err(format!(
                "vertex {v} is pinched: its link has a cycle through {steps} of its {} faces",
                group.len()
            ));
        }
        start = end;
    }
    drop(link);

    // Components by union-find over face corners.
    let mut parent: Vec<u32> = (0..num_vertices as u32).collect();
    fn find(parent: &mut [u32], mut x: u32) -> u32 {
        while parent[x as usize] != x {
            let p = parent[x as usize];
            parent[x as usize] = parent[p as usize];
            x = p;
        }
        x
    }
    for f in faces {
        for k in 1..3 {
            let (ra, rb) = (find(&mut parent, f[0]), find(&mut parent, f[k]));
            if ra != rb {
                parent[ra as usize] = rb;
            }
        }
    }
    let components = (0..num_vertices as u32)
        .filter(|&v| find(&mut parent, v) == v)
        .count();
    let euler = num_vertices as i64 - edges as i64 + faces.len() as i64;
    let twice_genus = 2 * components as i64 - euler;
    if twice_genus < 0 || twice_genus % 2 != 0 {
        return Err(format!(
            "impossible Euler characteristic {euler} for {components} components"
        ));
    }
    Ok(Topology {
        vertices: num_vertices,
        edges,
        faces: faces.len(),
        components,
        euler,
        genus: (twice_genus / 2) as u64,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    fn circle(c: V3, e1: V3, e2: V3, r: f64, n: usize) -> Vec<V3> {
        (0..n)
            .map(|k| {
                let a = TAU * k as f64 / n as f64;
                [
                    c[0] + r * (a.cos() * e1[0] + a.sin() * e2[0]),
                    c[1] + r * (a.cos() * e1[1] + a.sin() * e2[1]),
                    c[2] + r * (a.cos() * e1[2] + a.sin() * e2[2]),
                ]
            })
            .collect()
    }

    /// Gauss's linking integral by the midpoint rule on subdivided segments,
    /// an independent check of the sign convention.
    fn gauss(a: &[V3], b: &[V3]) -> f64 {
        let refine = |c: &[V3]| -> Vec<(V3, V3)> {
            let mut out = vec![];
            for i in 0..c.len() {
                let (p, q) = (c[i], c[(i + 1) % c.len()]);
                let k = 8;
                for s in 0..k {
                    let t = (s as f64 + 0.5) / k as f64;
                    let m = [
                        p[0] + t * (q[0] - p[0]),
                        p[1] + t * (q[1] - p[1]),
                        p[2] + t * (q[2] - p[2]),
                    ];
                    let d = sub(q, p);
                    out.push((m, [d[0] / k as f64, d[1] / k as f64, d[2] / k as f64]));
                }
            }
            out
        };
        let (ra, rb) = (refine(a), refine(b));
        let mut sum = 0.0;
        for &(p, dp) in &ra {
            for &(q, dq) in &rb {
                let r = sub(p, q);
                let n = dot(r, r).sqrt();
                sum += dot(r, cross(dp, dq)) / (n * n * n);
            }
        }
        sum / (2.0 * TAU)
    }

    #[test]
    fn hopf_link() {
        // a: counterclockwise unit circle about +z; b passes down through
        // a's disk at the origin, so Lk = -1.
        let a = circle([0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 1.0, 64);
        let b = circle([1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], 1.0, 64);
        assert_eq!(linking_number(&a, &b), -1);
        assert_eq!(linking_number(&b, &a), -1);
        assert!((gauss(&a, &b) + 1.0).abs() < 0.05, "{}", gauss(&a, &b));
        let rev: Vec<V3> = b.iter().rev().copied().collect();
        assert_eq!(linking_number(&a, &rev), 1);
        // A square threaded the other way round.
        let sq = vec![
            [0.0, 0.0, -1.0],
            [0.0, 0.0, 1.0],
            [2.0, 0.0, 1.0],
            [2.0, 0.0, -1.0],
        ];
        assert_eq!(linking_number(&a, &sq), 1);
        assert!((gauss(&a, &sq) - 1.0).abs() < 0.05);
    }

    #[test]
    fn unlinked_curves() {
        let a = circle([0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 1.0, 40);
        // Far apart.
        let b = circle([5.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], 1.0, 40);
        assert_eq!(linking_number(&a, &b), 0);
        // Interleaved in projection but unlinked: a loop that goes down
        // through a's disk and comes back up through it too.
        let c = vec![
            [-0.5, 0.0, 1.0],
            [-0.5, 0.0, -1.0],
            [0.5, 0.0, -1.0],
            [0.5, 0.0, 1.0],
            [0.5, 0.3, 1.0],
            [0.0, 0.3, 2.0],
        ];
        assert_eq!(linking_number(&a, &c), 0);
        assert!(gauss(&a, &c).abs() < 0.05);
        // Concentric coplanar circles.
        let d = circle([0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 2.0, 40);
        assert_eq!(linking_number(&a, &d), 0);
    }

    #[test]
    fn torus_link_2_4() {
        // Two (1, 2) curves on a torus (R = 2, r = 1): the (2, 4) torus link.
        let curve = |phase: f64| -> Vec<V3> {
            (0..200)
                .map(|k| {
                    let u = TAU * k as f64 / 200.0;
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
        let lk = linking_number(&a, &b);
        assert_eq!(lk.abs(), 2);
        assert!((gauss(&a, &b) - lk as f64).abs() < 0.05);
        // Each component winds twice around the tube, so it links the
        // tube's core circle twice.
        let core = circle([0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], 2.0, 100);
        assert_eq!(linking_number(&core, &a).abs(), 2);
        assert!((gauss(&core, &a) - linking_number(&core, &a) as f64).abs() < 0.05);
    }

    fn cube() -> (Vec<V3>, Vec<[u32; 3]>) {
        let p = (0..8)
            .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
            .collect();
        // Outward quads, each split in two.
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let f = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        (p, f)
    }

    #[test]
    fn cube_checks() {
        let (p, f) = cube();
        let t = topology(p.len(), &f).unwrap();
        assert_eq!(
            (t.vertices, t.edges, t.faces, t.euler, t.genus),
            (8, 18, 12, 2, 0)
        );
        assert!((signed_volume(&p, &f) - 1.0).abs() < 1e-12);
        assert!(point_inside(&p, &f, [0.5, 0.5, 0.5]));
        assert!(point_inside(&p, &f, [0.1, 0.9, 0.2]));
        assert!(!point_inside(&p, &f, [1.5, 0.5, 0.5]));
        assert!(!point_inside(&p, &f, [-0.5, -0.5, -0.5]));
        assert!(segment_hits_surface(
            &p,
            &f,
            [0.5, 0.5, 0.5],
            [2.0, 0.5, 0.5]
        ));
        assert!(!segment_hits_surface(
            &p,
            &f,
            [0.2, 0.5, 0.5],
            [0.8, 0.3, 0.5]
        ));
        assert!(!segment_hits_surface(
            &p,
            &f,
            [1.2, 0.5, 0.5],
            [3.0, 3.0, 0.5]
        ));
        // Flipping one face breaks orientation; dropping one opens the
        // surface; two cubes sharing a vertex are pinched.
        let mut flipped = f.clone();
        flipped[3].swap(0, 1);
        assert!(topology(p.len(), &flipped).is_err());
        assert!(topology(p.len(), &f[1..]).is_err());
        let mut p2 = p.clone();
        p2.extend(p[1..].iter().map(|q| [q[0] + 1.0, q[1] + 1.0, q[2] + 1.0]));
        let mut f2 = f.clone();
        // The second cube's vertex 0 is the first cube's vertex 7.
        f2.extend(f.iter().map(|t| t.map(|v| if v == 0 { 7 } else { v + 7 })));
        let err = topology(p2.len(), &f2).unwrap_err();
        assert!(err.contains("pinched"), "{err}");
    }
}
