//! `hantun verify`: known handle and tunnel families pass, wrong ones fail with exit 3,
//! malformed loops exit 2 naming the loop, and the classification of arbitrary closed
//! walks agrees with the generator's independent oracle (linking with core curves).

use std::collections::VecDeque;
use std::path::{Path, PathBuf};

use hantun::annotation::Annotation;
use hantun_gen::{check, GridParams, KnotParams, Shape, TorusParams};
use serde_json::{json, Value};

use super::util::{hantun, shared_meshes};

/// A loop of the file: one closed walk, or several.
#[derive(Clone)]
enum L {
    W(Vec<u32>),
    C(Vec<Vec<u32>>),
}

fn entry(component: u32, l: &L) -> Value {
    match l {
        L::W(w) => json!({"component": component, "vertices": w}),
        L::C(c) => json!({"component": component, "cycles": c}),
    }
}

fn loops_json(handles: &[L], tunnels: &[L]) -> String {
    json!({
        "format": "hantun-loops/1",
        "handles": handles.iter().map(|l| entry(0, l)).collect::<Vec<_>>(),
        "tunnels": tunnels.iter().map(|l| entry(0, l)).collect::<Vec<_>>(),
    })
    .to_string()
}

struct Run {
    code: Option<i32>,
    report: Value,
    stdout: String,
    stderr: String,
}

/// Writes `shape` and `loops` to a fresh directory and runs `hantun verify --json`.
fn verify(shape: &Shape, loops: &str) -> Run {
    let dir = tempfile::tempdir().unwrap();
    let mesh = write_shape(dir.path(), shape);
    verify_files(&mesh, loops, dir.path())
}

fn write_shape(dir: &Path, shape: &Shape) -> PathBuf {
    let mesh = dir.join("mesh.ply");
    shape
        .write_ply(std::fs::File::create(&mesh).unwrap(), false)
        .unwrap();
    mesh
}

fn verify_files(mesh: &Path, loops: &str, dir: &Path) -> Run {
    let file = dir.join("loops.json");
    std::fs::write(&file, loops).unwrap();
    let out = hantun(
        &[
            "verify",
            mesh.to_str().unwrap(),
            file.to_str().unwrap(),
            "--json",
        ],
        None,
    );
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    Run {
        code: out.status.code(),
        report: serde_json::from_str(&stdout).unwrap_or(Value::Null),
        stdout,
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

fn classes(r: &Run) -> Vec<String> {
    r.report["loops"]
        .as_array()
        .unwrap_or_else(|| panic!("no report: {} {}", r.stdout, r.stderr))
        .iter()
        .map(|l| l["class"].as_str().unwrap().to_string())
        .collect()
}

fn small_torus() -> (Shape, TorusParams) {
    let p = TorusParams {
        nu: 24,
        nv: 12,
        ..TorusParams::default()
    };
    (hantun_gen::torus(&p), p)
}

/// Torus vertex `(i, j)` is `i * nv + j` (see tools/gen/src/tube.rs): ring `i` goes round
/// the tube (a meridian, the handle), `j` fixed goes round the axis (a longitude, the
/// tunnel).
fn meridian(p: &TorusParams, i: u32) -> Vec<u32> {
    (0..p.nv).map(|j| i * p.nv + j).collect()
}
fn longitude(p: &TorusParams, j: u32) -> Vec<u32> {
    (0..p.nu).map(|i| i * p.nv + j).collect()
}

#[test]
fn torus_rings_pass_and_swapped_families_fail() {
    let (s, p) = small_torus();
    let r = verify(
        &s,
        &loops_json(&[L::W(meridian(&p, 3))], &[L::W(longitude(&p, 5))]),
    );
    assert_eq!(r.code, Some(0), "{}{}", r.stdout, r.stderr);
    assert_eq!(classes(&r), ["handle", "tunnel"]);
    assert_eq!(r.report["passed"], true);
    let c = &r.report["components"][0];
    assert_eq!(
        (c["genus"].as_u64(), c["handles"]["rank"].as_u64()),
        (Some(1), Some(1))
    );
    let l = &r.report["loops"][0];
    assert_eq!(l["simple"], true);
    assert_eq!(l["vertices"], 12);
    assert!(l["length"].as_f64().unwrap() > 2.0);

    let r = verify(
        &s,
        &loops_json(&[L::W(longitude(&p, 0))], &[L::W(meridian(&p, 0))]),
    );
    assert_eq!(r.code, Some(3), "{}{}", r.stdout, r.stderr);
    assert_eq!(classes(&r), ["tunnel", "handle"]);
    assert_eq!(r.report["passed"], false);
    let problems = r.report["problems"].to_string();
    assert!(
        problems.contains("handles[0]") && problems.contains("tunnels[0]"),
        "{problems}"
    );

    // The human report says the same, and exit 3 is documented in the help.
    let dir = tempfile::tempdir().unwrap();
    let mesh = write_shape(dir.path(), &s);
    let file = dir.path().join("l.json");
    std::fs::write(&file, loops_json(&[L::W(longitude(&p, 0))], &[])).unwrap();
    let out = hantun(
        &["verify", mesh.to_str().unwrap(), file.to_str().unwrap()],
        None,
    );
    assert_eq!(out.status.code(), Some(3));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("FAILED") && text.contains("tunnel"), "{text}");
    let help = hantun(&["verify", "--help"], None);
    let help = String::from_utf8_lossy(&help.stdout);
    assert!(help.contains("3 verification failed"), "{help}");
}

/// `doc` as JSON without its last two characters.
fn cut_short(doc: &serde_json::Value) -> String {
    let text = doc.to_string();
    text[..text.len() - 2].to_string()
}

#[test]
fn malformed_loops_exit_2_and_name_the_loop() {
    let (s, p) = small_torus();
    let dir = tempfile::tempdir().unwrap();
    let mesh = write_shape(dir.path(), &s);
    let good = L::W(meridian(&p, 0));
    let cases: Vec<(String, Vec<&str>)> = vec![
        // 0 -> 2 skips vertex 1: not an edge.
        (
            loops_json(std::slice::from_ref(&good), &[L::W(vec![0, 2, 14, 13])]),
            vec!["tunnels[0]", "0 and 2", "not joined"],
        ),
        (
            loops_json(&[L::C(vec![meridian(&p, 1), vec![0, 1, 99999]])], &[]),
            vec!["handles[0] cycle 1", "99999", "out of range"],
        ),
        (
            loops_json(&[good.clone(), L::W(vec![5])], &[]),
            vec!["handles[1]", "two vertices"],
        ),
        (
            json!({"handles": [{"component": 4, "vertices": [0, 1, 13]}], "tunnels": []})
                .to_string(),
            vec!["handles[0]", "component 4", "out of range"],
        ),
        // A file cut short, in its first line.
        (
            cut_short(&json!({"handles": []})),
            vec!["loops.json", "line 1"],
        ),
        (
            json!({"handles": [], "tunnels": [{"component": 0}]}).to_string(),
            vec!["tunnels[0]", "neither `vertices` nor `cycles`"],
        ),
    ];
    for (text, needles) in cases {
        let r = verify_files(&mesh, &text, dir.path());
        assert_eq!(r.code, Some(2), "{text}: {}{}", r.stdout, r.stderr);
        assert!(r.stdout.is_empty());
        for n in needles {
            assert!(r.stderr.contains(n), "{text}: {} lacks {n:?}", r.stderr);
        }
    }
    // A missing loops file is bad input too.
    let out = hantun(
        &["verify", mesh.to_str().unwrap(), "/nonexistent/loops.json"],
        None,
    );
    assert_eq!(out.status.code(), Some(2));
}

/// Vertices of `s` that satisfy `on`, ordered into the cycle that the mesh's edges
/// between them form (each must have exactly two such neighbours).
fn ring(s: &Shape, on: impl Fn([f64; 3]) -> bool) -> Vec<u32> {
    let n = s.positions.len();
    let inside: Vec<bool> = s.positions.iter().map(|&p| on(p)).collect();
    let mut nbr: Vec<Vec<u32>> = vec![Vec::new(); n];
    for t in &s.faces {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if inside[a as usize] && inside[b as usize] && !nbr[a as usize].contains(&b) {
                nbr[a as usize].push(b);
                nbr[b as usize].push(a);
            }
        }
    }
    let start = (0..n).find(|&v| inside[v]).expect("a vertex on the ring") as u32;
    let mut cycle = vec![start];
    let mut prev = u32::MAX;
    let mut cur = start;
    loop {
        let ns = &nbr[cur as usize];
        assert_eq!(ns.len(), 2, "vertex {cur} has {} ring neighbours", ns.len());
        let next = if ns[0] != prev { ns[0] } else { ns[1] };
        if next == start {
            break;
        }
        cycle.push(next);
        prev = cur;
        cur = next;
    }
    assert_eq!(cycle.len(), inside.iter().filter(|&&b| b).count());
    cycle
}

fn near(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-9
}

/// The plate with two holes (genus 2; tools/gen/src/grid.rs, spacing 4, thickness 2, so
/// nodes are unit apart and beams 0.5 thick): handles ring the two x-beams at y = 1 (cut at
/// their middle, x = 0.75 and 1.75), tunnels run round each hole's rim on the top face
/// (z = 0.5).
fn plate_loops() -> (Shape, Vec<Vec<u32>>, Vec<Vec<u32>>) {
    let s = hantun_gen::plate(&GridParams::plate(2, 1));
    let on_square = |u: f64, v: f64, u0: f64, v0: f64| {
        let inside = |x: f64, lo: f64| x > lo - 1e-9 && x < lo + 0.5 + 1e-9;
        inside(u, u0)
            && inside(v, v0)
            && (near(u, u0) || near(u, u0 + 0.5) || near(v, v0) || near(v, v0 + 0.5))
    };
    let handles = [0.75, 1.75]
        .map(|x| ring(&s, |p| near(p[0], x) && on_square(p[1], p[2], 1.0, 0.0)))
        .to_vec();
    let tunnels = [0.5, 1.5]
        .map(|x0| ring(&s, |p| near(p[2], 0.5) && on_square(p[0], p[1], x0, 0.5)))
        .to_vec();
    (s, handles, tunnels)
}

#[test]
fn plate_with_two_holes_and_families_of_low_rank() {
    let (s, h, t) = plate_loops();
    assert_eq!(s.genus, 2);
    let w = |v: &Vec<u32>| L::W(v.clone());
    let r = verify(
        &s,
        &loops_json(&[w(&h[0]), w(&h[1])], &[w(&t[0]), w(&t[1])]),
    );
    assert_eq!(r.code, Some(0), "{}{}", r.stdout, r.stderr);
    assert_eq!(classes(&r), ["handle", "handle", "tunnel", "tunnel"]);

    // The same handle twice, or the same tunnel twice: the right classes, rank 1 < 2.
    let r = verify(
        &s,
        &loops_json(&[w(&h[0]), w(&h[1])], &[w(&t[1]), w(&t[1])]),
    );
    assert_eq!(r.code, Some(3), "{}{}", r.stdout, r.stderr);
    assert_eq!(classes(&r), ["handle", "handle", "tunnel", "tunnel"]);
    assert_eq!(r.report["components"][0]["tunnels"]["rank"], 1);
    assert!(r.report["problems"].to_string().contains("not independent"));
    let r = verify(
        &s,
        &loops_json(&[w(&h[0]), w(&h[0])], &[w(&t[0]), w(&t[1])]),
    );
    assert_eq!(r.code, Some(3));
    assert_eq!(r.report["components"][0]["handles"]["rank"], 1);

    // Too few loops fail; a sum of both handles as one loop of two cycles is a handle.
    let r = verify(&s, &loops_json(&[w(&h[0])], &[w(&t[0]), w(&t[1])]));
    assert_eq!(r.code, Some(3));
    let both = L::C(vec![h[0].clone(), h[1].clone()]);
    let r = verify(&s, &loops_json(&[both, w(&h[1])], &[w(&t[0]), w(&t[1])]));
    assert_eq!(r.code, Some(0), "{}{}", r.stdout, r.stderr);
    assert_eq!(r.report["loops"][0]["simple"], false);
    // A handle plus a tunnel is neither.
    let mixed = L::C(vec![h[0].clone(), t[0].clone()]);
    let r = verify(&s, &loops_json(&[mixed, w(&h[1])], &[w(&t[0]), w(&t[1])]));
    assert_eq!(r.code, Some(3));
    assert_eq!(classes(&r)[0], "neither");
}

/// Breadth-first shortest path (fewest edges) from `a` to `b` in the mesh graph.
fn path(adj: &[Vec<u32>], a: u32, b: u32) -> Vec<u32> {
    let mut prev = vec![u32::MAX; adj.len()];
    prev[a as usize] = a;
    let mut q = VecDeque::from([a]);
    while let Some(v) = q.pop_front() {
        if v == b {
            break;
        }
        for &w in &adj[v as usize] {
            if prev[w as usize] == u32::MAX {
                prev[w as usize] = v;
                q.push_back(w);
            }
        }
    }
    let mut p = vec![b];
    while *p.last().unwrap() != a {
        p.push(prev[*p.last().unwrap() as usize]);
    }
    p.reverse();
    p
}

fn adjacency(s: &Shape) -> Vec<Vec<u32>> {
    let mut adj: Vec<Vec<u32>> = vec![Vec::new(); s.positions.len()];
    for t in &s.faces {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if !adj[a as usize].contains(&b) {
                adj[a as usize].push(b);
                adj[b as usize].push(a);
            }
        }
    }
    adj
}

/// Closed walks of every kind of class on `s`: a random sum of the annotation's basis
/// cycles (and, for the tubes, of the rings), strung together by shortest paths into one
/// walk that goes out and back along them, with random out-and-back detours.
fn random_walks(s: &Shape, extra: &[Vec<u32>], count: usize, seed: u64) -> Vec<Vec<u32>> {
    let a = Annotation::new(s.positions.len(), &s.faces);
    let mut pool = a.basis_cycles();
    pool.extend_from_slice(extra);
    let adj = adjacency(s);
    let mut rng = fastrand_like(seed);
    (0..count)
        .map(|i| {
            let chosen: Vec<&Vec<u32>> = if i < pool.len() {
                vec![&pool[i]]
            } else {
                let c: Vec<&Vec<u32>> = pool.iter().filter(|_| rng() % 2 == 0).collect();
                if c.is_empty() {
                    vec![&pool[0]]
                } else {
                    c
                }
            };
            let start = chosen[0][0];
            let mut walk = vec![start];
            for c in &chosen {
                // Start each cycle at a random vertex of it.
                let k = (rng() % c.len() as u64) as usize;
                let cyc: Vec<u32> = c[k..].iter().chain(&c[..k]).copied().collect();
                let there = path(&adj, *walk.last().unwrap(), cyc[0]);
                walk.extend(&there[1..]);
                walk.extend(&cyc[1..]);
                walk.push(cyc[0]);
            }
            let back = path(&adj, *walk.last().unwrap(), start);
            walk.extend(&back[1..]);
            walk.pop(); // the walk is closed implicitly
                        // Out-and-back detours to a neighbour.
            for _ in 0..3 {
                let at = (rng() % walk.len() as u64) as usize;
                let v = walk[at];
                let nb = adj[v as usize][(rng() % adj[v as usize].len() as u64) as usize];
                walk.splice(at + 1..at + 1, [nb, v]);
            }
            walk.dedup();
            while walk.len() > 1 && walk.first() == walk.last() {
                walk.pop();
            }
            walk
        })
        .collect()
}

/// A small deterministic generator (xorshift), to avoid a dependency.
fn fastrand_like(seed: u64) -> impl FnMut() -> u64 {
    let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x
    }
}

/// The oracle: a walk is handle-or-null iff it links every exterior core evenly, and
/// tunnel-or-null iff it links every interior core evenly.
fn oracle(s: &Shape, walk: &[u32]) -> (bool, bool) {
    let poly: Vec<[f64; 3]> = walk.iter().map(|&v| s.positions[v as usize]).collect();
    let even = |cores: &[Vec<[f64; 3]>]| {
        cores
            .iter()
            .all(|c| check::linking_number(&poly, c).rem_euclid(2) == 0)
    };
    (even(&s.exterior), even(&s.interior))
}

fn agree_with_oracle(name: &str, s: &Shape, walks: &[Vec<u32>]) -> [usize; 4] {
    let handles: Vec<L> = walks.iter().map(|w| L::W(w.clone())).collect();
    let r = verify(s, &loops_json(&handles, &[]));
    assert!(
        r.code == Some(0) || r.code == Some(3),
        "{name}: {}{}",
        r.stdout,
        r.stderr
    );
    let mut seen = [0usize; 4];
    for (w, class) in walks.iter().zip(classes(&r)) {
        let (h, t) = oracle(s, w);
        let want = match (h, t) {
            (true, true) => "null",
            (true, false) => "handle",
            (false, true) => "tunnel",
            (false, false) => "neither",
        };
        // The annotation decides null-homology; the oracle cannot tell a null loop from
        // one that is both (there is none): both even means null.
        assert_eq!(class, want, "{name}: walk {w:?}");
        seen[["null", "handle", "tunnel", "neither"]
            .iter()
            .position(|c| *c == class)
            .unwrap()] += 1;
    }
    seen
}

fn variants(s: Shape, seed: u64) -> Vec<(String, Shape)> {
    let mut rotated = s.clone();
    rotated.rotate(seed);
    let mut noisy = rotated.clone();
    noisy.add_noise(0.1, seed + 1);
    vec![
        ("plain".into(), s),
        ("rotated".into(), rotated),
        ("rotated+noise".into(), noisy),
    ]
}

#[test]
fn classes_of_arbitrary_walks_agree_with_the_core_curve_oracle() {
    let (torus, p) = small_torus();
    let knot = hantun_gen::knot(&KnotParams {
        segments: 96,
        sides: 8,
        ..KnotParams::default()
    });
    let knot_rings = vec![
        (0..8).collect::<Vec<u32>>(),
        (0..96).map(|i| i * 8).collect(),
    ];
    let cases: Vec<(&str, Shape, Vec<Vec<u32>>)> = vec![
        ("torus", torus, vec![meridian(&p, 0), longitude(&p, 0)]),
        ("knot", knot, knot_rings),
        (
            "plate 2x1",
            hantun_gen::plate(&GridParams::plate(2, 1)),
            vec![],
        ),
        (
            "lattice 1x1x1",
            hantun_gen::lattice(&GridParams::lattice(1, 1, 1)),
            vec![],
        ),
    ];
    let mut total = [0usize; 4];
    for (i, (name, shape, extra)) in cases.into_iter().enumerate() {
        let walks = random_walks(&shape, &extra, 14, i as u64 + 1);
        for (v, s) in variants(shape, 7 + i as u64) {
            let seen = agree_with_oracle(&format!("{name} {v}"), &s, &walks);
            for k in 0..4 {
                total[k] += seen[k];
            }
        }
    }
    // Every kind of class came up.
    assert!(
        total.iter().all(|&n| n > 0),
        "null/handle/tunnel/neither: {total:?}"
    );
}

#[test]
fn trefoil_tube_tunnel_is_the_zero_framed_longitude() {
    let (segments, sides) = (96u32, 8u32);
    let s = hantun_gen::knot(&KnotParams {
        segments,
        sides,
        ..KnotParams::default()
    });
    let core = &s.interior[0];
    let at = |v: &[u32]| -> Vec<[f64; 3]> { v.iter().map(|&i| s.positions[i as usize]).collect() };
    let merid: Vec<u32> = (0..sides).collect();
    let long: Vec<u32> = (0..segments).map(|i| i * sides).collect();
    assert_eq!(check::linking_number(&at(&merid), core).abs(), 1);
    let lk = check::linking_number(&at(&long), core);
    // Correct the framing with |lk| turns round ring 0, in the direction that cancels it.
    let turn: Vec<u32> = if check::linking_number(&at(&merid), core) * lk > 0 {
        (1..sides).rev().collect()
    } else {
        (1..sides).collect()
    };
    let mut zero = vec![0u32];
    for _ in 0..lk.abs() {
        zero.extend(&turn);
        zero.push(0);
    }
    zero.extend(&long[1..]);
    assert_eq!(
        check::linking_number(&at(&zero), core),
        0,
        "lk of the ring longitude {lk}"
    );
    for (v, shape) in variants(s.clone(), 3) {
        let r = verify(
            &shape,
            &loops_json(&[L::W(merid.clone())], &[L::W(zero.clone())]),
        );
        assert_eq!(r.code, Some(0), "{v}: {}{}", r.stdout, r.stderr);
        assert_eq!(r.report["loops"][1]["simple"], false);
        // The ring longitude is a tunnel only when its linking with the core is even.
        let r = verify(
            &shape,
            &loops_json(&[L::W(merid.clone())], &[L::W(long.clone())]),
        );
        let want = if lk % 2 == 0 { "tunnel" } else { "neither" };
        assert_eq!(classes(&r)[1], want, "{v}: lk {lk}");
    }
}

#[test]
fn components_holes_and_the_reference_loops() {
    // Two tori, the second moved away: loops name their component.
    let (a, p) = small_torus();
    let n = a.positions.len() as u32;
    let mut two = a.clone();
    two.positions
        .extend(a.positions.iter().map(|q| [q[0] + 5.0, q[1], q[2]]));
    two.faces.extend(a.faces.iter().map(|t| t.map(|v| v + n)));
    let shift = |w: Vec<u32>| w.into_iter().map(|v| v + n).collect::<Vec<u32>>();
    let file = |c1: u32| {
        json!({
            "components": [{"component": 0, "genus": 1}, {"component": 1, "genus": 1}],
            "handles": [entry(0, &L::W(meridian(&p, 0))), entry(c1, &L::W(shift(meridian(&p, 2))))],
            "tunnels": [entry(0, &L::W(longitude(&p, 0))), entry(1, &L::W(shift(longitude(&p, 1))))],
        })
        .to_string()
    };
    let r = verify(&two, &file(1));
    assert_eq!(r.code, Some(0), "{}{}", r.stdout, r.stderr);
    assert_eq!(r.report["components"].as_array().unwrap().len(), 2);
    let r = verify(&two, &file(0));
    assert_eq!(r.code, Some(2));
    assert!(r.stderr.contains("handles[1]") && r.stderr.contains("component 1, not 0"));
    // Loops for one torus only: the other component fails.
    let r = verify(
        &two,
        &loops_json(&[L::W(meridian(&p, 0))], &[L::W(longitude(&p, 0))]),
    );
    assert_eq!(r.code, Some(3));
    assert!(r.report["problems"].to_string().contains("component 1"));

    // A wrong genus claim fails.
    let claim = json!({
        "components": [{"component": 0, "genus": 2}],
        "handles": [entry(0, &L::W(meridian(&p, 0)))],
        "tunnels": [entry(0, &L::W(longitude(&p, 0)))],
    });
    let r = verify(&a, &claim.to_string());
    assert_eq!(r.code, Some(3));
    assert!(r.report["problems"].to_string().contains("says genus 2"));

    // A torus beside a fan of three triangles on one edge (non-manifold): that component
    // is skipped, and a loop on it is refused.
    let mut fan = a.clone();
    let m = fan.positions.len() as u32;
    fan.positions.extend([
        [5.0, 0.0, 0.0],
        [5.0, 1.0, 0.0],
        [6.0, 0.0, 0.0],
        [4.0, 0.0, 0.0],
        [5.0, 0.0, 1.0],
    ]);
    fan.faces
        .extend([[m, m + 1, m + 2], [m + 1, m, m + 3], [m, m + 1, m + 4]]);
    let ok = loops_json(&[L::W(meridian(&p, 0))], &[L::W(longitude(&p, 0))]);
    let r = verify(&fan, &ok);
    assert_eq!(r.code, Some(0), "{}{}", r.stdout, r.stderr);
    assert_eq!(r.report["components"][1]["checked"], false);
    let on_fan =
        json!({"handles": [{"component": 1, "vertices": [m, m + 1, m + 2]}], "tunnels": []});
    let r = verify(&fan, &on_fan.to_string());
    assert_eq!(r.code, Some(2));
    assert!(r.stderr.contains("handles[0]") && r.stderr.contains("not an orientable manifold"));

    // A torus with a hole (one face left out) is sealed, and its rings still pass;
    // so do the checker's own reference loops.
    let mut holed = a.clone();
    holed.faces.remove(100);
    let r = verify(
        &holed,
        &loops_json(&[L::W(meridian(&p, 20))], &[L::W(longitude(&p, 9))]),
    );
    assert_eq!(r.code, Some(0), "{}{}", r.stdout, r.stderr);
    assert_eq!(r.report["components"][0]["sealed_holes"], 1);
    for s in [holed, two, plate_loops().0] {
        let mesh = hantun::Mesh {
            positions: s
                .positions
                .iter()
                .map(|q| q.map(|c| c as f32 as f64))
                .collect(),
            triangles: s.faces.clone().into(),
            polygons: s.faces.len() as u64,
        };
        let reference = hantun::verify::reference_loops(&mesh, Path::new("r.json")).unwrap();
        let r = verify(&s, &reference.to_json());
        assert_eq!(r.code, Some(0), "{}{}", r.stdout, r.stderr);
    }
}

#[test]
fn orientation_is_the_checkers_own() {
    // Faces turned inward, and a mix of both: the same answer.
    let (s, p) = small_torus();
    let mut inward = s.clone();
    for t in &mut inward.faces {
        t.swap(1, 2);
    }
    let mut mixed = s.clone();
    for t in mixed.faces.iter_mut().step_by(3) {
        t.swap(0, 2);
    }
    for shape in [inward, mixed] {
        let r = verify(
            &shape,
            &loops_json(&[L::W(meridian(&p, 1))], &[L::W(longitude(&p, 2))]),
        );
        assert_eq!(r.code, Some(0), "{}{}", r.stdout, r.stderr);
    }
}

/// The checker's reference loops pass the CLI on real meshes: a genus-22 and a genus-23
/// model, and a genus-3 scan with a hole whose faces are not consistently oriented.
#[test]
fn reference_loops_pass_on_shared_meshes() {
    let dir = shared_meshes();
    let tmp = tempfile::tempdir().unwrap();
    for (name, genus) in [
        ("eight", 2),
        ("heptoroid", 22),
        ("tray_bottom_cad", 23),
        ("lionstatue_open", 3),
    ] {
        let path = dir.join(format!("{name}.ply"));
        let mesh = hantun::input::read_mesh(&path).unwrap();
        let reference = hantun::verify::reference_loops(&mesh, Path::new("r.json")).unwrap();
        assert_eq!(reference.components, Some(vec![(0, genus)]), "{name}");
        let r = verify_files(&path, &reference.to_json(), tmp.path());
        assert_eq!(r.code, Some(0), "{name}: {}{}", r.stdout, r.stderr);
        let c = &r.report["components"][0];
        assert_eq!(c["handles"]["rank"], genus, "{name}");
        assert_eq!(c["tunnels"]["rank"], genus, "{name}");
    }
}

#[test]
fn a_tiny_budget_spills_and_gives_the_same_report() {
    let dir = tempfile::tempdir().unwrap();
    // Genus 28, 2160 faces: at its minimum budget (96K) the mesh and the checker's tables
    // of its size spill.
    let s = hantun_gen::lattice(&GridParams::lattice(2, 2, 2));
    let mesh = write_shape(dir.path(), &s);
    let loops = dir.path().join("loops.json");
    let r = hantun(
        &[
            "loops",
            mesh.to_str().unwrap(),
            "-o",
            loops.to_str().unwrap(),
            "-q",
        ],
        None,
    );
    assert_eq!(
        r.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
    let min =
        hantun::storage::budget::minimum_budget(s.positions.len() as u64, s.faces.len() as u64);
    let work = dir.path().join("work");
    std::fs::create_dir(&work).unwrap();
    let check = |extra: &[&str]| {
        let mut args = vec!["verify", mesh.to_str().unwrap(), loops.to_str().unwrap()];
        args.extend_from_slice(extra);
        let r = hantun(&args, None);
        assert_eq!(
            r.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&r.stderr)
        );
        r
    };
    let min_text = min.to_string();
    let budget = [
        "--memory-budget",
        &min_text,
        "--work-dir",
        work.to_str().unwrap(),
    ];
    for json in [&["--json"][..], &[]] {
        let free = check(json);
        let bounded = check(&[json, &budget[..], &["--stats"]].concat());
        assert_eq!(
            String::from_utf8_lossy(&free.stdout),
            String::from_utf8_lossy(&bounded.stdout)
        );
        let err = String::from_utf8_lossy(&bounded.stderr);
        let spilled = err
            .split("spilled ")
            .nth(1)
            .and_then(|t| t.split(' ').next())
            .unwrap_or_else(|| panic!("no spilled figure in {err}"));
        assert_ne!(spilled, "0", "{err}");
    }
    assert_eq!(
        std::fs::read_dir(&work).unwrap().count(),
        0,
        "spill files have no name"
    );
    // Below the mesh's minimum: refused at once, as `hantun loops` does.
    let below = (min - 1).to_string();
    let r = hantun(
        &[
            "verify",
            mesh.to_str().unwrap(),
            loops.to_str().unwrap(),
            "--memory-budget",
            &below,
        ],
        None,
    );
    assert_eq!(r.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&r.stderr).contains("below the minimum"),
        "{}",
        String::from_utf8_lossy(&r.stderr)
    );
}
