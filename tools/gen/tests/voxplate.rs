//! The voxel plate: the shape contract for genus 1 to 64, the optimal loops
//! found by vertex coordinates, and an exhaustive check that no closed walk
//! on the mesh graph is a shorter handle or tunnel.

mod common;

use common::{variants, verify};
use hantun_gen::check::linking_number;
use hantun_gen::{voxplate, Shape, VoxPlateParams};
use std::cmp::{Ordering, Reverse};
use std::collections::{BinaryHeap, HashMap, HashSet};

fn params(k: u32, hole: u32, bar: u32, thickness: u32) -> VoxPlateParams {
    VoxPlateParams {
        k,
        hole,
        bar,
        thickness,
    }
}

/// Sizes tested for each k: (k, hole, bar, thickness).
const CASES: &[(u32, u32, u32, u32)] = &[
    (1, 2, 1, 1),
    (1, 3, 2, 5),
    (1, 4, 1, 3),
    (2, 4, 2, 2),
    (2, 2, 1, 3),
    (2, 3, 3, 1),
    (3, 4, 2, 2),
    (3, 5, 1, 4),
    (5, 4, 2, 2),
    (5, 3, 2, 3),
    (8, 4, 2, 2),
    (8, 2, 1, 2),
];

#[test]
fn voxplate_shapes() {
    for &(k, h, w, t) in CASES {
        let p = params(k, h, w, t);
        let s = voxplate(&p);
        assert_eq!(s.name, "voxplate");
        assert_eq!(s.genus, k * k, "{p:?}");
        assert_eq!(s.faces.len() as u64, p.triangle_count(), "{p:?}");
        assert_eq!(s.positions.len() as u64, p.vertex_count(), "{p:?}");
        let o = s.optimal.expect("voxplate knows its optima");
        assert_eq!(o.handle, (2 * (w + t)) as f64);
        assert_eq!(o.tunnel, (4 * h) as f64);
        assert_eq!(o.handle_total, (k * k * 2 * (w + t)) as f64);
        assert_eq!(o.tunnel_total, (k * k * 4 * h) as f64);
        // Every vertex on the voxel lattice of the W x W x T box.
        let width = p.width() as f64;
        for q in &s.positions {
            assert!(q.iter().all(|c| c.fract() == 0.0), "{q:?}");
            assert!((0.0..=width).contains(&q[0]) && (0.0..=width).contains(&q[1]));
            assert!((0.0..=t as f64).contains(&q[2]));
        }
        if k < 8 {
            verify(&s, true);
        } else {
            // Ray casts are linear in the triangles: a sample of the cores.
            verify(&s, false);
        }
    }
}

#[test]
fn voxplate_variants() {
    for p in [params(1, 3, 2, 5), params(2, 2, 1, 3), params(3, 4, 2, 2)] {
        for v in variants(voxplate(&p)) {
            verify(&v, true);
        }
        // The documented small jitter.
        let mut s = voxplate(&p);
        s.rotate(9);
        s.add_noise(0.02, 1);
        verify(&s, true);
    }
}

#[test]
fn default_sizes() {
    let count = |k| params(k, 4, 2, 2).triangle_count();
    assert_eq!((count(3), count(5), count(8)), (1920, 4608, 10800));
    assert_eq!(voxplate(&VoxPlateParams::default()).faces.len(), 1920);
    // Mean edge length of every voxel surface: (4 + 2 sqrt 2) / 6.
    let s = voxplate(&params(2, 3, 1, 4));
    let mean = (4.0 + 2.0 * 2f64.sqrt()) / 6.0;
    assert!((s.mean_edge_length() - mean).abs() < 1e-12);
}

#[test]
fn plate_is_the_thin_case() {
    // T = w and scaling by the spacing give the plate exactly.
    let p = params(2, 3, 2, 2);
    let v = voxplate(&p);
    let g = hantun_gen::GridParams {
        spacing: 5,
        thickness: 2,
        ..hantun_gen::GridParams::plate(2, 2)
    };
    let plate = hantun_gen::plate(&g);
    assert_eq!(v.faces, plate.faces);
    let close = |a: &[[f64; 3]], b: &[[f64; 3]]| {
        a.len() == b.len()
            && a.iter()
                .zip(b)
                .all(|(p, q)| (0..3).all(|k| (p[k] / 5.0 - q[k]).abs() < 1e-12))
    };
    assert!(close(&v.positions, &plate.positions));
    assert_eq!(v.interior.len(), plate.interior.len());
    assert_eq!(v.exterior.len(), plate.exterior.len());
    for (a, b) in v.interior.iter().zip(&plate.interior) {
        assert!(close(a, b));
    }
    for (a, b) in v.exterior.iter().zip(&plate.exterior) {
        assert!(close(a, b));
    }
}

/// Vertex ids by integer coordinates, and the undirected edges.
struct Graph {
    id: HashMap<[i64; 3], u32>,
    edges: HashSet<(u32, u32)>,
}

impl Graph {
    fn new(s: &Shape) -> Self {
        let id = s
            .positions
            .iter()
            .enumerate()
            .map(|(i, q)| (q.map(|c| c as i64), i as u32))
            .collect();
        let mut edges = HashSet::new();
        for f in &s.faces {
            for e in 0..3 {
                let (a, b) = (f[e], f[(e + 1) % 3]);
                edges.insert((a.min(b), a.max(b)));
            }
        }
        Graph { id, edges }
    }

    /// Checks that consecutive points of the closed polyline `ring` are mesh
    /// vertices joined by mesh edges, and returns its length.
    fn ring_length(&self, s: &Shape, ring: &[[i64; 3]]) -> f64 {
        let ids: Vec<u32> = ring
            .iter()
            .map(|q| {
                *self
                    .id
                    .get(q)
                    .unwrap_or_else(|| panic!("no vertex at {q:?}"))
            })
            .collect();
        let mut len = 0.0;
        for i in 0..ids.len() {
            let (a, b) = (ids[i], ids[(i + 1) % ids.len()]);
            assert!(
                self.edges.contains(&(a.min(b), a.max(b))),
                "no edge {:?} - {:?}",
                ring[i],
                ring[(i + 1) % ring.len()]
            );
            let (pa, pb) = (s.positions[a as usize], s.positions[b as usize]);
            len += (0..3).map(|k| (pa[k] - pb[k]).powi(2)).sum::<f64>().sqrt();
        }
        len
    }
}

/// The lattice points, in order, along the boundary of the axis-aligned
/// rectangle `[a0, a1] x [b0, b1]` in coordinates `(ax, bx)`, the third
/// coordinate fixed.
fn rect_ring(
    ax: usize,
    bx: usize,
    fixed: (usize, i64),
    (a0, a1): (i64, i64),
    (b0, b1): (i64, i64),
) -> Vec<[i64; 3]> {
    let mut pts = Vec::new();
    let mut push = |a: i64, b: i64| {
        let mut q = [0; 3];
        q[ax] = a;
        q[bx] = b;
        q[fixed.0] = fixed.1;
        pts.push(q);
    };
    for a in a0..a1 {
        push(a, b0);
    }
    for b in b0..b1 {
        push(a1, b);
    }
    for a in (a0 + 1..=a1).rev() {
        push(a, b1);
    }
    for b in (b0 + 1..=b1).rev() {
        push(a0, b);
    }
    pts
}

fn as_curve(ring: &[[i64; 3]]) -> Vec<[f64; 3]> {
    ring.iter().map(|q| q.map(|c| c as f64)).collect()
}

fn links(curve: &[[f64; 3]], cores: &[Vec<[f64; 3]>]) -> Vec<i64> {
    cores.iter().map(|c| linking_number(curve, c)).collect()
}

#[test]
fn optimal_rings_by_coordinates() {
    for &(k, h, w, t) in CASES.iter().filter(|c| c.0 <= 3) {
        let p = params(k, h, w, t);
        let s = voxplate(&p);
        let g = Graph::new(&s);
        let (h, w, t, sp) = (h as i64, w as i64, t as i64, (h + w) as i64);
        let k = k as i64;
        let o = s.optimal.unwrap();
        for i in 0..k {
            for j in 0..=k {
                // Around the x-bar of row j, one voxel into hole column i
                // (the cross-section is the rectangle y in [js, js+w],
                // z in [0, T]), and around the y-bar of column j likewise.
                let x0 = i * sp + w + 1;
                for (ax, fixed) in [(0, 1), (1, 0)] {
                    let ring = rect_ring(ax, 2, (fixed, x0), (j * sp, j * sp + w), (0, t));
                    assert_eq!(g.ring_length(&s, &ring), o.handle, "{p:?} {ring:?}");
                    let c = as_curve(&ring);
                    // A handle: it bounds in the solid, so it links no
                    // exterior core, but it links some interior core.
                    assert!(links(&c, &s.exterior).iter().all(|&l| l == 0));
                    let inner = links(&c, &s.interior);
                    assert!(inner.iter().any(|&l| l != 0), "{p:?} {ring:?}");
                    if ax == 1 && j >= 1 {
                        // An x-bar off row 0: a non-tree edge of the
                        // generator's spanning tree, used by its own
                        // fundamental cycle only.
                        let own = ((j - 1) * k + i) as usize;
                        for (m, &l) in inner.iter().enumerate() {
                            assert_eq!(l.abs(), (m == own) as i64, "{p:?} {ring:?}");
                        }
                    }
                }
            }
        }
        for i in 0..k {
            for j in 0..k {
                let (x0, y0) = (i * sp + w, j * sp + w);
                for z0 in [0, t / 2, t] {
                    let ring = rect_ring(0, 1, (2, z0), (x0, x0 + h), (y0, y0 + h));
                    assert_eq!(g.ring_length(&s, &ring), o.tunnel, "{p:?} {ring:?}");
                    let c = as_curve(&ring);
                    // A tunnel: it bounds outside, so it links no interior
                    // core, but it links some exterior core.
                    assert!(links(&c, &s.interior).iter().all(|&l| l == 0));
                    assert!(links(&c, &s.exterior).iter().any(|&l| l != 0));
                }
            }
        }
    }
}

/// A distance for the heap (non-negative and finite).
#[derive(Clone, Copy, PartialEq)]
struct Dist(f64);

impl Eq for Dist {}

impl PartialOrd for Dist {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Dist {
    fn cmp(&self, other: &Self) -> Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// Shortest closed walks with nonzero voltage, for each of several integer
/// voltages on the directed edges (`volt[f][e]` on edge `e = (a, b)` from `a`
/// to `b`, negated from `b` to `a`).
///
/// A shortest such walk `C` is a simple cycle, and for any vertex `x` on it
/// and any shortest-path tree from `x`, the closed walks
/// `tree(x, c_i) + c_i c_{i+1} + tree(c_{i+1}, x)` over the edges of `C` have
/// voltages summing to that of `C` (the tree parts telescope) and lengths
/// `<= |C|`; so one of them is also a shortest one. Hence the minimum over
/// all sources `x` and edges of these fundamental walks is exact.
fn shortest_nonzero(num_vertices: usize, edges: &[(u32, u32, f64)], volt: &[Vec<i32>]) -> Vec<f64> {
    let mut adj = vec![Vec::new(); num_vertices];
    for (e, &(a, b, _)) in edges.iter().enumerate() {
        adj[a as usize].push(e);
        adj[b as usize].push(e);
    }
    let nf = volt.len();
    let mut best = vec![f64::INFINITY; nf];
    let mut dist = vec![f64::INFINITY; num_vertices];
    // Potentials along the tree, vertex-major: pot[v * nf + f].
    let mut pot = vec![0i32; num_vertices * nf];
    let mut done = vec![false; num_vertices];
    let mut heap = BinaryHeap::new();
    for x in 0..num_vertices {
        dist.fill(f64::INFINITY);
        done.fill(false);
        dist[x] = 0.0;
        pot[x * nf..(x + 1) * nf].fill(0);
        heap.push(Reverse((Dist(0.0), x, usize::MAX)));
        while let Some(Reverse((Dist(d), u, via))) = heap.pop() {
            if done[u] {
                continue;
            }
            done[u] = true;
            if via != usize::MAX {
                // Settled through edge `via` from its other end.
                let (a, b, _) = edges[via];
                let (from, sign) = if b as usize == u {
                    (a as usize, 1)
                } else {
                    (b as usize, -1)
                };
                for f in 0..nf {
                    pot[u * nf + f] = pot[from * nf + f] + sign * volt[f][via];
                }
            }
            for &e in &adj[u] {
                let (a, b, len) = edges[e];
                let v = if a as usize == u { b } else { a } as usize;
                let nd = d + len;
                if !done[v] && nd < dist[v] {
                    dist[v] = nd;
                    heap.push(Reverse((Dist(nd), v, e)));
                }
            }
        }
        for (e, &(a, b, len)) in edges.iter().enumerate() {
            let (a, b) = (a as usize, b as usize);
            let cycle = dist[a] + len + dist[b];
            for f in 0..nf {
                if cycle < best[f] && pot[a * nf + f] + volt[f][e] != pot[b * nf + f] {
                    best[f] = cycle;
                }
            }
        }
    }
    best
}

#[test]
fn no_shorter_handle_or_tunnel() {
    // Linking with the interior loop around hole (i, j) at height z* is the
    // signed count of crossings of z* on that hole's walls; linking with the
    // vertical line through the hole is the winding number of the xy
    // projection around it, counted on a ray. Every handle has a nonzero
    // first count for some hole and every tunnel a nonzero second one, so the
    // shortest walks with nonzero counts bound the shortest handle and
    // tunnel from below; the rings of the other test attain them.
    for &(k, h, w, t) in CASES.iter().filter(|c| c.0 <= 3) {
        let p = params(k, h, w, t);
        let s = voxplate(&p);
        let g = Graph::new(&s);
        let mut edges: Vec<(u32, u32, f64)> = g
            .edges
            .iter()
            .map(|&(a, b)| {
                let (pa, pb) = (s.positions[a as usize], s.positions[b as usize]);
                let len = (0..3).map(|k| (pa[k] - pb[k]).powi(2)).sum::<f64>().sqrt();
                (a, b, len)
            })
            .collect();
        edges.sort_by_key(|&(a, b, _)| (a, b));
        let (hf, wf, sp) = (h as f64, w as f64, (h + w) as f64);
        let z_star = (t / 2) as f64 + 0.5;
        let mut volt = Vec::new();
        for i in 0..k {
            for j in 0..k {
                let (x0, y0) = (i as f64 * sp + wf, j as f64 * sp + wf);
                let on_wall = |q: [f64; 3]| {
                    let inx = (x0..=x0 + hf).contains(&q[0]);
                    let iny = (y0..=y0 + hf).contains(&q[1]);
                    (inx && (q[1] == y0 || q[1] == y0 + hf))
                        || (iny && (q[0] == x0 || q[0] == x0 + hf))
                };
                let (cx, cy) = (x0 + 0.5, y0 + 0.5);
                let mut handle = Vec::with_capacity(edges.len());
                let mut tunnel = Vec::with_capacity(edges.len());
                for &(a, b, _) in &edges {
                    let (pa, pb) = (s.positions[a as usize], s.positions[b as usize]);
                    let up = |lo: f64, hi: f64, c: f64| -> i32 {
                        if lo < c && c < hi {
                            1
                        } else if hi < c && c < lo {
                            -1
                        } else {
                            0
                        }
                    };
                    handle.push(if on_wall(pa) && on_wall(pb) {
                        up(pa[2], pb[2], z_star)
                    } else {
                        0
                    });
                    let cross = up(pa[1], pb[1], cy);
                    let x = pa[0] + (pb[0] - pa[0]) * (cy - pa[1]) / (pb[1] - pa[1]);
                    tunnel.push(if cross != 0 && x > cx { cross } else { 0 });
                }
                volt.push(handle);
                volt.push(tunnel);
            }
        }
        let best = shortest_nonzero(s.positions.len(), &edges, &volt);
        let o = s.optimal.unwrap();
        for (f, &b) in best.iter().enumerate() {
            let (kind, want) = if f % 2 == 0 {
                ("handle", o.handle)
            } else {
                ("tunnel", o.tunnel)
            };
            assert!(
                (b - want).abs() < 1e-9,
                "{p:?} hole {}: shortest {kind} {b}, expected {want}",
                f / 2
            );
        }
    }
}

#[test]
#[should_panic(expected = "holes must be at least 2")]
fn invalid_voxplate_panics() {
    voxplate(&params(2, 1, 1, 1));
}

#[test]
fn cores_json_has_optima() {
    let s = voxplate(&VoxPlateParams::default());
    let v: serde_json::Value = serde_json::from_str(&s.cores_json()).unwrap();
    assert_eq!(v["shape"], "voxplate");
    assert_eq!(v["genus"], 9);
    assert_eq!(v["optimal_handle"], 8.0);
    assert_eq!(v["optimal_tunnel"], 16.0);
    assert_eq!(v["optimal_handle_total"], 72.0);
    assert_eq!(v["optimal_tunnel_total"], 144.0);
    assert_eq!(v["interior"].as_array().unwrap().len(), 9);
    // Other shapes keep their JSON.
    let plate = hantun_gen::plate(&hantun_gen::GridParams::plate(2, 1));
    let v: serde_json::Value = serde_json::from_str(&plate.cores_json()).unwrap();
    let keys: Vec<&String> = v.as_object().unwrap().keys().collect();
    assert_eq!(keys.len(), 4, "{keys:?}");
    assert!(v.get("optimal_handle").is_none());
}
