//! Surfaces with boundary: holes are sealed for the computation, loops stay on input edges,
//! and each hole is reported. Checked against the generated shapes' core curves (exact
//! linking numbers, `hantun_gen::check`), the checker (`hantun verify`), and the shared
//! meshes' manifest (an independent mesh checker's counts).

use std::collections::HashSet;

use hantun::pipeline::{find_loops, LoopOptions};
use hantun::topology::holes::HolePolicy;
use hantun::Mesh;
use hantun_gen::{GridParams, KnotParams, Shape, TorusParams};

use super::loops::check_against_cores;
use super::util::{hantun, shared_meshes};

/// Up to `k` vertices from `start` on, stepping by `step`, whose stars are at least two
/// edges apart, so that the holes they leave do not touch.
fn apart(s: &Shape, start: u32, step: u32, k: usize) -> Vec<u32> {
    let mut near: Vec<HashSet<u32>> = vec![HashSet::new(); s.positions.len()];
    for t in &s.faces {
        for &a in t {
            for &b in t {
                near[a as usize].insert(b);
            }
        }
    }
    let ball = |v: u32| -> HashSet<u32> {
        let mut b: HashSet<u32> = near[v as usize].clone();
        for &w in &near[v as usize] {
            b.extend(&near[w as usize]);
        }
        b
    };
    let mut taken: HashSet<u32> = HashSet::new();
    let mut out = Vec::new();
    let mut v = start;
    while out.len() < k && (v as usize) < s.positions.len() {
        let b = ball(v);
        if b.is_disjoint(&taken) {
            taken.extend(b);
            out.push(v);
        }
        v += step;
    }
    out
}

/// `s` without the faces around each vertex of `centers`: one hole per center.
fn punch(s: &Shape, centers: &[u32]) -> Shape {
    let mut out = s.clone();
    out.faces.retain(|t| !t.iter().any(|v| centers.contains(v)));
    out
}

fn mesh_of(s: &Shape) -> Mesh {
    Mesh {
        polygons: s.faces.len() as u64,
        positions: s.positions.clone().into(),
        triangles: s.faces.clone().into(),
    }
}

fn edges_of(faces: &[[u32; 3]]) -> HashSet<(u32, u32)> {
    let mut edges = HashSet::new();
    for t in faces {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            edges.insert((a.min(b), a.max(b)));
        }
    }
    edges
}

#[test]
fn punched_shapes_give_loops_of_the_closed_shape_on_input_edges() {
    let shapes = [
        ("torus", hantun_gen::torus(&TorusParams::default())),
        ("knot", hantun_gen::knot(&KnotParams::default())),
        ("plate 3x2", hantun_gen::plate(&GridParams::plate(3, 2))),
    ];
    for (name, s) in shapes {
        let n = s.positions.len() as u32;
        let centers = apart(&s, n / 5, n / 5, 3);
        assert_eq!(centers.len(), 3, "{name}: three holes");
        let holed = punch(&s, &centers);
        let removed = s.faces.len() - holed.faces.len();
        assert!(removed >= 9, "{name}: the holes removed {removed} faces");
        let r = find_loops(&mesh_of(&holed), name.as_ref(), &LoopOptions::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(r.holes.len(), centers.len(), "{name}: holes reported");
        assert!(r.holes.iter().all(|h| h.sealed && h.boundary_edges >= 3));
        // The core curves of the closed shape still separate handles from tunnels, and
        // the walks use only the punched mesh's edges (`check_against_cores` builds the
        // edge set from `holed`'s faces).
        check_against_cores(name, &holed, &r);
        let edges = edges_of(&holed.faces);
        for l in r.handles.iter().chain(&r.tunnels) {
            for c in &l.cycles {
                assert!(c.iter().all(|&v| v < n), "{name}: a seal vertex in a loop");
                for i in 0..c.len() {
                    let (a, b) = (c[i], c[(i + 1) % c.len()]);
                    assert!(edges.contains(&(a.min(b), a.max(b))), "{name}: ({a}, {b})");
                }
            }
        }
    }
}

#[test]
fn untightened_loops_through_a_seal_are_rerouted_onto_input_edges() {
    // Without tightening, Step 5's loops cross seals freely (here: as many holes as fit);
    // the rerouted walks must still be handles and tunnels of the right classes, on input
    // edges.
    let s = hantun_gen::torus(&TorusParams::default());
    let holed = punch(&s, &apart(&s, 0, 1, 1000));
    let options = LoopOptions {
        tighten: None,
        ..LoopOptions::default()
    };
    let r = find_loops(&mesh_of(&holed), "holed torus".as_ref(), &options).unwrap();
    assert!(
        r.warnings.iter().any(|w| w.contains("rerouted")),
        "the test must cross a seal: {:?}",
        r.warnings
    );
    assert!(r.holes.len() > 10);
    check_against_cores("holed torus, untightened", &holed, &r);
}

#[test]
fn the_error_policy_refuses_holes() {
    let s = punch(&hantun_gen::torus(&TorusParams::default()), &[0]);
    let options = LoopOptions {
        holes: HolePolicy::Error,
        ..LoopOptions::default()
    };
    let e = find_loops(&mesh_of(&s), "holed.ply".as_ref(), &options).unwrap_err();
    assert!(e.is_bad_input());
    let text = e.to_string();
    assert!(
        text.contains("boundary") && text.contains("1 boundary loop"),
        "{text}"
    );
}

#[test]
fn holes_that_touch_at_a_vertex_are_refused_by_name() {
    // Two triangles sharing only vertex 0 form two boundary loops through it.
    let mesh = Mesh {
        positions: vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, -1.0, 0.0],
        ]
        .into(),
        triangles: vec![[0, 1, 2], [0, 3, 4]].into(),
        polygons: 2,
    };
    let e = find_loops(&mesh, "bowtie.ply".as_ref(), &LoopOptions::default()).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("vertex 0") && text.contains("4 boundary edges"),
        "{text}"
    );
}

#[test]
fn shared_open_meshes_are_sealed_and_certified() {
    let dir = shared_meshes();
    let out = tempfile::tempdir().unwrap();
    // bunny_scan_holes: genus 0 with 5 holes (MANIFEST.md): no loops, exit 0.
    let target = out.path().join("bunny.json");
    let r = hantun(
        &[
            "loops",
            dir.join("bunny_scan_holes.ply").to_str().unwrap(),
            "-o",
            target.to_str().unwrap(),
        ],
        None,
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&target).unwrap()).unwrap();
    assert_eq!(v["handles"].as_array().unwrap().len(), 0);
    assert_eq!(v["tunnels"].as_array().unwrap().len(), 0);
    let holes = v["holes"].as_array().unwrap();
    assert_eq!(holes.len(), 5);
    assert!(holes.iter().all(|h| h["sealed"] == true));

    // lionstatue_open: genus 3, 1 hole, 4 inconsistently oriented edges: 3 + 3 loops on
    // input edges, certified by the checker.
    let mesh_path = dir.join("lionstatue_open.ply");
    let target = out.path().join("lion.json");
    let r = hantun(
        &[
            "loops",
            mesh_path.to_str().unwrap(),
            "-o",
            target.to_str().unwrap(),
        ],
        None,
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&target).unwrap()).unwrap();
    assert_eq!(v["holes"].as_array().unwrap().len(), 1);
    let mesh = hantun::input::read_mesh(&mesh_path).unwrap();
    let edges = edges_of(&mesh.triangles);
    for family in ["handles", "tunnels"] {
        let loops = v[family].as_array().unwrap();
        assert_eq!(loops.len(), 3, "lionstatue {family}");
        for l in loops {
            let w: Vec<u32> = l["vertices"]
                .as_array()
                .expect("one closed walk")
                .iter()
                .map(|x| x.as_u64().unwrap() as u32)
                .collect();
            for i in 0..w.len() {
                let (a, b) = (w[i], w[(i + 1) % w.len()]);
                assert!(
                    edges.contains(&(a.min(b), a.max(b))),
                    "lionstatue {family}: ({a}, {b}) is not an input edge"
                );
            }
        }
    }
    let check = hantun(
        &[
            "verify",
            mesh_path.to_str().unwrap(),
            target.to_str().unwrap(),
        ],
        None,
    );
    assert_eq!(
        check.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&check.stdout)
    );

    // dragon_vrip_res2_noisy: non-manifold; the message gives the manifest's counts.
    let target = out.path().join("dragon.json");
    let r = hantun(
        &[
            "loops",
            dir.join("dragon_vrip_res2_noisy.ply").to_str().unwrap(),
            "-o",
            target.to_str().unwrap(),
        ],
        None,
    );
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr);
    for part in [
        "non-manifold edge",
        "2534 non-manifold edges",
        "16 non-manifold vertices",
        "7 components",
    ] {
        assert!(err.contains(part), "dragon: `{part}` missing in: {err}");
    }
    assert!(!target.exists());
}
