//! Self-intersections (`hantun::topology::intersect`): hand-made contacts whose answer is
//! known by construction (including exact touches one ulp away from a miss), generated
//! shapes, the shared meshes, and `hantun info` / `hantun loops --self-intersections`.
//!
//! The shared meshes are cross-checked by an independent brute force: every pair of
//! triangles, and a crossing counted only when floating-point determinants certify it with
//! a wide margin (an edge strictly through the interior of the other triangle). Certified
//! crossings are a subset of the true intersections, so the library must report at least
//! those, and its first pair must be certified or come before the first certified one.

use hantun::topology::intersect::{intersecting, self_intersections};
use hantun::Mesh;
use hantun_gen::{GridParams, TorusParams};

use super::util::{hantun, shared_meshes};

type P = [f64; 3];

fn mesh(positions: Vec<P>, triangles: Vec<[u32; 3]>) -> Mesh {
    Mesh {
        polygons: triangles.len() as u64,
        positions: positions.into(),
        triangles: triangles.into(),
    }
}

/// Two triangles with distinct vertex indices (0, 1, 2 and 3, 4, 5).
fn apart(a: [P; 3], b: [P; 3]) -> Option<u8> {
    intersecting(&[0, 1, 2], &a, &[3, 4, 5], &b)
}

fn up(x: f64) -> f64 {
    // The next double above a positive x.
    f64::from_bits(x.to_bits() + 1)
}

#[test]
fn triangles_crossing_through_each_other_intersect() {
    let t1 = [[0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [0.0, 4.0, 0.0]];
    let t2 = [[1.0, 1.0, -1.0], [1.0, 1.0, 1.0], [5.0, 5.0, 0.5]];
    assert_eq!(apart(t1, t2), Some(0));
    assert_eq!(apart(t2, t1), Some(0));
    // Moved past the hypotenuse x + y = 4: apart.
    let t3 = t2.map(|p| [p[0] + 2.5, p[1] + 2.5, p[2]]);
    assert_eq!(apart(t1, t3), None);
    // Parallel planes.
    assert_eq!(apart(t1, t1.map(|p| [p[0], p[1], 0.5])), None);
}

#[test]
fn an_exact_touch_counts_and_one_ulp_away_does_not() {
    // The plane x + y + z = 1 holds (0.25, 0.25, 0.5) exactly.
    let t1 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let touch = [[0.25, 0.25, 0.5], [2.0, 2.0, 2.0], [2.0, 3.0, 2.0]];
    assert_eq!(apart(t1, touch), Some(0));
    let mut off = touch;
    off[0][2] = up(0.5);
    assert_eq!(apart(t1, off), None, "one ulp above the plane");
    // Touching an edge of t1 at its midpoint (0.5, 0.5, 0), from outside its plane.
    let edge = [[0.5, 0.5, 0.0], [2.0, 2.0, -1.0], [2.0, 3.0, -1.0]];
    assert_eq!(apart(t1, edge), Some(0));
    let mut off = edge;
    off[0][0] = up(0.5);
    assert_eq!(apart(t1, off), None);
}

#[test]
fn triangles_touching_at_a_shared_vertex_only_do_not_intersect() {
    let v = [0.0, 0.0, 0.0];
    let t1 = [v, [4.0, 0.0, 0.0], [0.0, 4.0, 0.0]];
    let t2 = [v, [-1.0, -3.0, 1.0], [-3.0, -1.0, 2.0]];
    assert_eq!(intersecting(&[0, 1, 2], &t1, &[0, 3, 4], &t2), None);
    // The same positions with a repeated, unshared vertex: the surface touches itself.
    assert_eq!(intersecting(&[0, 1, 2], &t1, &[5, 3, 4], &t2), Some(0));
    // Sharing the vertex and crossing elsewhere: the edge (1,1,-1)-(1,1,1) of t3 pierces t1.
    let t3 = [v, [1.0, 1.0, -1.0], [1.0, 1.0, 1.0]];
    assert_eq!(intersecting(&[0, 1, 2], &t1, &[0, 3, 4], &t3), Some(1));
    // Coplanar, sharing the vertex, wedges overlapping.
    let t4 = [v, [4.0, 1.0, 0.0], [1.0, 4.0, 0.0]];
    assert_eq!(intersecting(&[0, 1, 2], &t1, &[0, 3, 4], &t4), Some(1));
    // Coplanar, sharing the vertex, wedges apart.
    let t5 = [v, [-4.0, -1.0, 0.0], [-1.0, -4.0, 0.0]];
    assert_eq!(intersecting(&[0, 1, 2], &t1, &[0, 3, 4], &t5), None);
    // Coplanar, sharing the vertex, one side of t6 along a side of t1: they overlap on it.
    let t6 = [v, [2.0, 0.0, 0.0], [1.0, -3.0, 0.0]];
    assert_eq!(intersecting(&[0, 1, 2], &t1, &[0, 3, 4], &t6), Some(1));
}

#[test]
fn coplanar_triangles_overlapping_touching_and_apart() {
    let t1 = [[0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [0.0, 4.0, 0.0]];
    let overlap = [[1.0, 1.0, 0.0], [5.0, 1.0, 0.0], [1.0, 5.0, 0.0]];
    assert_eq!(apart(t1, overlap), Some(0));
    // Inside, no sides crossing.
    let inner = [[0.5, 0.5, 0.0], [1.0, 0.5, 0.0], [0.5, 1.0, 0.0]];
    assert_eq!(apart(t1, inner), Some(0));
    assert_eq!(apart(inner, t1), Some(0));
    // A corner on the hypotenuse x + y = 4.
    let touch = [[2.0, 2.0, 0.0], [5.0, 2.0, 0.0], [2.0, 5.0, 0.0]];
    assert_eq!(apart(t1, touch), Some(0));
    let away = [[2.5, 2.0, 0.0], [5.0, 2.0, 0.0], [2.5, 5.0, 0.0]];
    assert_eq!(apart(t1, away), None);
    // In a tilted plane, where no coordinate plane is the triangles' own.
    let tilt = |p: P| [p[0], p[1], p[0] * 0.5 + p[1] * 0.25];
    assert_eq!(apart(t1.map(tilt), overlap.map(tilt)), Some(0));
    assert_eq!(apart(t1.map(tilt), away.map(tilt)), None);
}

#[test]
fn folded_edge_neighbours_intersect_and_flat_or_bent_ones_do_not() {
    let (u, v) = ([0.0, 0.0, 0.0], [4.0, 0.0, 0.0]);
    let t1 = [u, v, [1.0, 2.0, 0.0]];
    let folded = [v, u, [3.0, 1.0, 0.0]];
    assert_eq!(intersecting(&[0, 1, 2], &t1, &[1, 0, 3], &folded), Some(2));
    let flat = [v, u, [3.0, -1.0, 0.0]];
    assert_eq!(intersecting(&[0, 1, 2], &t1, &[1, 0, 3], &flat), None);
    let bent = [v, u, [3.0, 1.0, 1.0]];
    assert_eq!(intersecting(&[0, 1, 2], &t1, &[1, 0, 3], &bent), None);
}

/// A unit cube with its top face split into four triangles around a centre vertex 8 at
/// height `top_centre`, outward oriented.
fn cube(top_centre: f64) -> Mesh {
    let mut p: Vec<P> = (0..8)
        .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
        .collect();
    p.push([0.5, 0.5, top_centre]);
    let t = vec![
        // bottom (z = 0): faces 0, 1
        [0, 2, 1],
        [1, 2, 3],
        // sides
        [0, 1, 5],
        [0, 5, 4],
        [1, 3, 7],
        [1, 7, 5],
        [3, 2, 6],
        [3, 6, 7],
        [2, 0, 4],
        [2, 4, 6],
        // top fan around 8: faces 10 to 13
        [4, 5, 8],
        [5, 7, 8],
        [7, 6, 8],
        [6, 4, 8],
    ];
    mesh(p, t)
}

#[test]
fn a_cube_with_its_top_pushed_through_the_bottom_intersects_itself() {
    let flat = self_intersections(&cube(1.0));
    assert_eq!(flat.pairs, 0, "the plain cube: {flat:?}");
    let pushed = self_intersections(&cube(-0.5));
    assert!(pushed.pairs > 0, "{pushed:?}");
    // The pushed fan (faces 10..13) passes through the bottom (faces 0, 1) and nothing
    // else: the smallest pair is bottom face 0 with a fan face.
    let [a, b] = pushed.first_pair.expect("a first pair");
    assert_eq!(a, 0);
    assert!((10..14).contains(&b), "{pushed:?}");
    assert_eq!(pushed.first_pair_shared_vertices, Some(0));
    // Each fan face meets the bottom face that lies under it: 4 fan faces, each over one
    // or both bottom triangles, and at most 8 pairs.
    assert!((4..=8).contains(&pushed.pairs), "{pushed:?}");
}

#[test]
fn generated_shapes_do_not_intersect_themselves() {
    let mut shapes = vec![
        ("torus", hantun_gen::torus(&TorusParams::default())),
        (
            "lattice 2x2x2",
            hantun_gen::lattice(&GridParams::lattice(2, 2, 2)),
        ),
        (
            "lattice 3x2x1",
            hantun_gen::lattice(&GridParams::lattice(3, 2, 1)),
        ),
    ];
    let mut more = Vec::new();
    for (name, s) in &shapes {
        let mut r = s.clone();
        r.rotate(5);
        more.push((*name, r.clone()));
        r.add_noise(0.1, 3);
        more.push((*name, r));
    }
    shapes.extend(more);
    for (name, s) in shapes {
        let m = mesh(s.positions.clone(), s.faces.clone());
        let x = self_intersections(&m);
        assert_eq!(x.pairs, 0, "{name}: {x:?}");
        assert_eq!(x.zero_area_faces, 0, "{name}");
    }
}

// ---- The independent brute force on the shared meshes ----

fn sub(a: P, b: P) -> P {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn norm(a: P) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// The sign of det(b - a, c - a, d - a) when floating point certifies it (its size is far
/// above any rounding error), else 0.
fn certified_sign(a: P, b: P, c: P, d: P) -> i32 {
    let (u, v, w) = (sub(b, a), sub(c, a), sub(d, a));
    let det = u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0])
        + u[2] * (v[0] * w[1] - v[1] * w[0]);
    let margin = 1e-9 * norm(u) * norm(v) * norm(w);
    if det > margin {
        1
    } else if det < -margin {
        -1
    } else {
        0
    }
}

/// Whether the open segment `p q` certainly passes through the interior of triangle `t`.
fn certified_crossing(p: P, q: P, t: &[P; 3]) -> bool {
    let (dp, dq) = (
        certified_sign(t[0], t[1], t[2], p),
        certified_sign(t[0], t[1], t[2], q),
    );
    if dp == 0 || dp != -dq {
        return false;
    }
    let s = [
        certified_sign(p, q, t[0], t[1]),
        certified_sign(p, q, t[1], t[2]),
        certified_sign(p, q, t[2], t[0]),
    ];
    s[0] != 0 && s[0] == s[1] && s[1] == s[2]
}

/// Pairs `(i, j)`, `i < j`, certified to intersect: an edge of one that avoids the shared
/// vertices passes through the other's interior. Pairs sharing an edge are not looked at.
fn brute_force(m: &Mesh) -> Vec<(u32, u32)> {
    let p = |v: u32| m.positions[v as usize];
    let tris: Vec<[u32; 3]> = m.triangles.to_vec();
    let boxes: Vec<(P, P)> = tris
        .iter()
        .map(|t| {
            let c = t.map(p);
            (
                [0, 1, 2].map(|k| c[0][k].min(c[1][k]).min(c[2][k])),
                [0, 1, 2].map(|k| c[0][k].max(c[1][k]).max(c[2][k])),
            )
        })
        .collect();
    let mut found = Vec::new();
    for i in 0..tris.len() {
        for j in i + 1..tris.len() {
            let (a, b) = (&boxes[i], &boxes[j]);
            if !(0..3).all(|k| a.0[k] <= b.1[k] && b.0[k] <= a.1[k]) {
                continue;
            }
            let (ti, tj) = (tris[i], tris[j]);
            let shared = |t: &[u32; 3], v: u32| t.contains(&v);
            if ti.iter().filter(|&&v| shared(&tj, v)).count() >= 2 {
                continue;
            }
            let (ci, cj) = (ti.map(p), tj.map(p));
            let mut hit = false;
            for (s, t, cs, ct) in [(&ti, &tj, &ci, &cj), (&tj, &ti, &cj, &ci)] {
                for e in 0..3 {
                    let (x, y) = (s[e], s[(e + 1) % 3]);
                    if shared(t, x) || shared(t, y) {
                        continue;
                    }
                    hit |= certified_crossing(cs[e], cs[(e + 1) % 3], ct);
                }
            }
            if hit {
                found.push((i as u32, j as u32));
            }
        }
    }
    found
}

fn read(dir: &std::path::Path, name: &str) -> Mesh {
    hantun::input::read_mesh(&dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn cup_intersects_itself_and_the_first_pair_is_a_real_crossing() {
    let dir = shared_meshes();
    let m = read(&dir, "cup.ply");
    let x = self_intersections(&m);
    assert!(
        x.pairs > 0,
        "the manifest says cup.ply intersects itself: {x:?}"
    );
    let certified = brute_force(&m);
    assert!(
        !certified.is_empty(),
        "the brute force finds a crossing in cup.ply"
    );
    assert!(
        x.pairs >= certified.len() as u64,
        "{} certified crossings, {} reported",
        certified.len(),
        x.pairs
    );
    let [a, b] = x.first_pair.expect("a first pair");
    assert!(
        (a, b) <= certified[0],
        "first {a},{b} after {:?}",
        certified[0]
    );
    // The reported first pair is itself a real intersection, by the independent test.
    assert!(
        certified.contains(&(a, b)),
        "the first pair ({a}, {b}) is not certified by the brute force: {certified:?}"
    );
}

#[test]
fn the_other_small_shared_meshes_are_embedded() {
    let dir = shared_meshes();
    // Small enough for the quadratic brute force; the larger ones are checked (without it)
    // by the next test.
    for name in [
        "eight.ply",
        "3holes.ply",
        "tray_bottom_cad.ply",
        "casting.ply",
    ] {
        let m = read(&dir, name);
        let x = self_intersections(&m);
        assert_eq!(x.pairs, 0, "{name}: {x:?}");
        assert_eq!(
            brute_force(&m),
            vec![],
            "{name}: the brute force finds a crossing"
        );
    }
}

#[test]
fn the_larger_closed_shared_meshes_report_no_intersections() {
    let dir = shared_meshes();
    for name in [
        "kitten.ply",
        "rocker_arm.ply",
        "fertility.ply",
        "botijo.ply",
        "rolling_stage.ply",
        "boot.ply",
        "heptoroid.ply",
    ] {
        let x = self_intersections(&read(&dir, name));
        assert_eq!(x.pairs, 0, "{name}: {x:?}");
    }
}

#[test]
fn the_result_is_the_same_at_any_thread_count() {
    let dir = shared_meshes();
    let m = read(&dir, "dragon_vrip_res2_noisy.ply");
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| self_intersections(&m));
    let three = rayon::ThreadPoolBuilder::new()
        .num_threads(3)
        .build()
        .unwrap()
        .install(|| self_intersections(&m));
    assert_eq!(one, three);
    assert!(one.pairs > 0, "the noisy dragon touches itself: {one:?}");
}

#[test]
fn info_reports_self_intersections_and_can_skip_them() {
    let dir = shared_meshes();
    let cup = dir.join("cup.ply");
    let cup = cup.to_str().unwrap();
    let out = hantun(&["info", cup, "--json"], None);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let x = &v["self_intersections"];
    assert!(x["pairs"].as_u64().unwrap() > 0, "{x}");
    let first = x["first_pair"].as_array().unwrap();
    assert_eq!(first.len(), 2);
    let text = hantun(&["info", cup], None);
    let text = String::from_utf8(text.stdout).unwrap();
    let line = text
        .lines()
        .find(|l| l.starts_with("self-intersecting"))
        .expect("a self-intersecting line");
    assert!(
        line.contains("yes") && line.contains(&format!("faces {}", first[0])),
        "{line}"
    );
    let skipped = hantun(&["info", cup, "--json", "--no-intersections"], None);
    let v: serde_json::Value = serde_json::from_slice(&skipped.stdout).unwrap();
    assert!(v["self_intersections"].is_null());
}

#[test]
fn loops_warns_fails_or_ignores_on_a_self_intersecting_mesh() {
    let dir = shared_meshes();
    let cup = dir.join("cup.ply");
    let cup = cup.to_str().unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let out_path = tmp.path().join("loops.json");
    let out = out_path.to_str().unwrap();

    let err = hantun(
        &["loops", cup, "-o", out, "--self-intersections", "error"],
        None,
    );
    assert_eq!(err.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&err.stderr);
    assert!(
        msg.contains("cup.ply") && msg.contains("face ") && msg.contains("intersects face"),
        "{msg}"
    );
    assert!(!out_path.exists(), "no loops file after the error");

    let warn = hantun(&["loops", cup, "-o", out], None);
    assert!(warn.status.success());
    let msg = String::from_utf8_lossy(&warn.stderr);
    assert!(
        msg.contains("warning") && msg.contains("intersects face"),
        "{msg}"
    );
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&out_path).unwrap()).unwrap();
    assert!(v["warnings"].to_string().contains("intersects face"));

    // Ignored, the loops file is written anew, and it is the warned one without the warning.
    std::fs::remove_file(&out_path).unwrap();
    let ignore = hantun(
        &["loops", cup, "-o", out, "--self-intersections", "ignore"],
        None,
    );
    assert!(ignore.status.success());
    assert!(!String::from_utf8_lossy(&ignore.stderr).contains("intersects"));
    let ignored: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&out_path).unwrap()).unwrap();
    let mut warned = v;
    let warnings = warned["warnings"].as_array_mut().unwrap();
    let before = warnings.len();
    warnings.retain(|w| !w.as_str().unwrap().contains("intersects face"));
    assert_eq!(warnings.len(), before - 1, "one self-intersection warning");
    assert_eq!(
        ignored, warned,
        "ignored: the warned file without its warning"
    );
}

#[test]
fn loops_does_not_warn_on_an_embedded_mesh() {
    let tmp = tempfile::tempdir().unwrap();
    let mesh_path = tmp.path().join("torus.ply");
    std::fs::write(&mesh_path, super::util::torus_ply_le()).unwrap();
    let out_path = tmp.path().join("loops.json");
    let run = hantun(
        &[
            "loops",
            mesh_path.to_str().unwrap(),
            "-o",
            out_path.to_str().unwrap(),
            "--self-intersections",
            "error",
        ],
        None,
    );
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(!String::from_utf8_lossy(&run.stderr).contains("intersects"));
}
