//! Bounded memory (issue 5): a run whose arrays spill to files and whose linking grid is
//! cut in narrow strips gives byte-for-byte the result of the in-memory run, and its loops pass the
//! independent checks of generated shapes.

use hantun::input::{read_mesh, read_mesh_in};
use hantun::pipeline::{find_loops, LoopOptions};
use hantun::storage::Store;
use hantun_gen::GridParams;

use super::loops::check_against_cores;
use super::util::{hantun, shared_meshes};

/// A budget so small that every array of the mesh's size spills and the linking grid's
/// strips are the smallest allowed (the library takes any budget; the command line refuses
/// one below the mesh's minimum).
const TINY: u64 = 64 << 10;

#[test]
fn bounded_results_are_byte_identical_on_every_shared_closed_mesh() {
    let dir = shared_meshes();
    for name in [
        "kitten",
        "rocker_arm",
        "eight",
        "cup",
        "3holes",
        "fertility",
        "botijo",
        "rolling_stage",
        "casting",
        "boot",
        "heptoroid",
        "tray_bottom_cad",
    ] {
        let path = dir.join(format!("{name}.ply"));
        let options = LoopOptions::default();
        let free = find_loops(&read_mesh(&path).unwrap(), &path, &options)
            .unwrap()
            .to_json()
            .unwrap();
        let store = Store::bounded(TINY, None).unwrap();
        let mesh = read_mesh_in(&path, &store).unwrap();
        let bounded = find_loops(&mesh, &path, &options)
            .unwrap()
            .to_json()
            .unwrap();
        assert!(store.stats().spilled > 0, "{name}");
        assert_eq!(store.stats().fallbacks, 0, "{name}");
        assert!(
            free == bounded,
            "{name}: bounded and in-memory results differ"
        );
    }
}

#[test]
fn a_bounded_lattice_passes_the_core_curve_checks() {
    // Genus 28: 56 basis loops, whose linking grid is cut in strips of the smallest size.
    let s = hantun_gen::lattice(&GridParams::lattice(2, 2, 2));
    let store = Store::bounded(TINY, None).unwrap();
    let mesh = hantun::Mesh {
        positions: store.from_vec(s.positions.clone()),
        triangles: store.from_vec(s.faces.clone()),
        polygons: s.faces.len() as u64,
    };
    let r = find_loops(&mesh, "lattice.ply".as_ref(), &LoopOptions::default()).unwrap();
    assert!(store.stats().spilled > 0, "{:?}", store.stats());
    assert_eq!(store.stats().fallbacks, 0);
    check_against_cores("bounded lattice 2x2x2", &s, &r);
}

#[test]
fn the_cli_spills_into_the_work_dir_and_leaves_it_empty() {
    let dir = tempfile::tempdir().unwrap();
    // Genus 28, 2160 faces: at its minimum budget (96K) the triangles still spill.
    let s = hantun_gen::lattice(&GridParams::lattice(2, 2, 2));
    let mesh = dir.path().join("lattice.ply");
    s.write_ply(std::fs::File::create(&mesh).unwrap(), false)
        .unwrap();
    let min =
        hantun::storage::budget::minimum_budget(s.positions.len() as u64, s.faces.len() as u64);
    let min_text = min.to_string();
    let work = dir.path().join("work");
    std::fs::create_dir(&work).unwrap();
    let (a, b) = (dir.path().join("a.json"), dir.path().join("b.json"));
    let run = |out: &std::path::Path, extra: &[&str]| {
        let mut args = vec!["loops", mesh.to_str().unwrap(), "-o", out.to_str().unwrap()];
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
    run(&a, &[]);
    let r = run(
        &b,
        &[
            "--memory-budget",
            &min_text,
            "--work-dir",
            work.to_str().unwrap(),
            "--stats",
        ],
    );
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains("stats: tighten") && err.contains("peak anonymous"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_dir(&work).unwrap().count(),
        0,
        "spill files have no name"
    );
    let mut with: serde_json::Value = serde_json::from_slice(&std::fs::read(&b).unwrap()).unwrap();
    let stats = with.as_object_mut().unwrap().remove("stats").unwrap();
    assert_eq!(stats["memory_budget"], min);
    assert!(stats["spilled"].as_u64().unwrap() > 0, "{stats}");
    let phases: Vec<&str> = stats["phases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["phase"].as_str().unwrap())
        .collect();
    assert_eq!(
        phases,
        ["read", "surface", "reeb", "lift", "link", "annotate", "tighten", "write"]
    );
    let without: serde_json::Value = serde_json::from_slice(&std::fs::read(&a).unwrap()).unwrap();
    assert_eq!(with, without, "only the stats differ");

    // Below the minimum: refused, naming it, before anything is written.
    let before = std::fs::read(&b).unwrap();
    let below = (min - 1).to_string();
    let r = hantun(
        &[
            "loops",
            mesh.to_str().unwrap(),
            "-o",
            b.to_str().unwrap(),
            "--memory-budget",
            &below,
        ],
        None,
    );
    let err = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{err}");
    let shown = hantun::storage::budget::show_size(min);
    assert!(
        err.contains(&format!(
            "is below the minimum {shown} for this mesh ({} vertices, {} faces)",
            s.positions.len(),
            s.faces.len()
        )),
        "{err}"
    );
    assert_eq!(std::fs::read(&b).unwrap(), before, "the old output stays");
    for bad in [
        &["--memory-budget", "lots"][..],
        &["--work-dir", "/nonexistent/x"],
    ] {
        let mut args = vec!["loops", mesh.to_str().unwrap(), "-o", a.to_str().unwrap()];
        args.extend_from_slice(bad);
        let r = hantun(&args, None);
        assert_eq!(r.status.code(), Some(2), "{bad:?}");
    }
}

#[test]
fn a_budget_below_the_headers_minimum_is_refused_before_the_read() {
    // A binary PLY whose header declares 100K vertices and 200K triangles and whose body is
    // all 0xff bytes: every face index is out of range, so a read would fail on face 0. The
    // budget is refused first, naming the header's counts: nothing of the body was read.
    let dir = tempfile::tempdir().unwrap();
    let (nv, nf) = (100_000u64, 200_000u64);
    let mut bytes = format!(
        "ply\nformat binary_little_endian 1.0\nelement vertex {nv}\nproperty float x\n\
         property float y\nproperty float z\nelement face {nf}\n\
         property list uchar int vertex_indices\nend_header\n"
    )
    .into_bytes();
    bytes.resize(bytes.len() + (12 * nv + 13 * nf) as usize, 0xff);
    let mesh = dir.path().join("claims.ply");
    std::fs::write(&mesh, &bytes).unwrap();
    let out = dir.path().join("out.json");
    let min = hantun::storage::budget::minimum_budget(nv, nf);
    let shown = hantun::storage::budget::show_size(min);
    for command in ["loops", "verify"] {
        let below = (min - 1).to_string();
        let mut args = vec![command, mesh.to_str().unwrap()];
        if command == "loops" {
            args.extend(["-o", out.to_str().unwrap()]);
        } else {
            let empty = r#"{"format": "hantun-loops/1", "input": {"path": "claims.ply",
                "vertices": 100000, "faces": 200000}, "direction": [0.28, 0.48, 0.83],
                "components": [], "handles": [], "tunnels": [], "warnings": []}"#;
            std::fs::write(&out, empty).unwrap();
            args.push(out.to_str().unwrap());
        }
        args.extend(["--memory-budget", &below]);
        let r = hantun(&args, None);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{command}: {err}");
        assert!(
            err.contains(&format!(
                "is below the minimum {shown} for this mesh ({nv} vertices, {nf} faces)"
            )),
            "{command}: {err}"
        );
        // At the minimum the read goes on and finds the bad index.
        let at = min.to_string();
        let n = args.len();
        args[n - 1] = &at;
        let r = hantun(&args, None);
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{command}: {err}");
        assert!(!err.contains("below the minimum"), "{command}: {err}");
    }
}

#[test]
fn components_are_extracted_together_and_tagged() {
    // Two tori, the second shifted and listed first in the vertex order: each component's
    // loops must link its own core curves and carry its component number.
    let t = hantun_gen::torus(&hantun_gen::TorusParams::default());
    let n = t.positions.len() as u32;
    let shift = |p: &[f64; 3]| [p[0] + 10.0, p[1], p[2]];
    let positions: Vec<[f64; 3]> = t
        .positions
        .iter()
        .map(shift)
        .chain(t.positions.iter().copied())
        .collect();
    let faces: Vec<[u32; 3]> = t
        .faces
        .iter()
        .map(|f| f.map(|v| v + n))
        .chain(t.faces.iter().map(|f| f.map(|v| v)))
        .collect();
    let mesh = hantun::Mesh {
        positions: positions.into(),
        triangles: faces.into(),
        polygons: 2 * t.faces.len() as u64,
    };
    let r = find_loops(&mesh, "two.ply".as_ref(), &LoopOptions::default()).unwrap();
    assert_eq!(r.components.len(), 2);
    let alone = find_loops(
        &hantun::Mesh {
            positions: t.positions.clone().into(),
            triangles: t.faces.clone().into(),
            polygons: t.faces.len() as u64,
        },
        "one.ply".as_ref(),
        &LoopOptions::default(),
    )
    .unwrap();
    for (family, single) in [(&r.handles, &alone.handles), (&r.tunnels, &alone.tunnels)] {
        assert_eq!(family.len(), 2);
        for l in family.iter() {
            // Component 0 is the one of the first face: the shifted torus (ids n..2n).
            let in_first = l.cycles.iter().flatten().all(|&v| v >= n);
            let in_second = l.cycles.iter().flatten().all(|&v| v < n);
            assert!(
                (l.component == 0 && in_first) || (l.component == 1 && in_second),
                "loop of component {} on the wrong torus",
                l.component
            );
            assert!((l.length - single[0].length).abs() < 1e-9 * single[0].length);
        }
    }
}
