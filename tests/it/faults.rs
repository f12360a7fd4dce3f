//! Faults and limits (issue 20): inputs that are not surfaces, self-intersections that break
//! the linking forms, signals, full disks, tiny budgets.

use std::path::Path;

use super::util::hantun;

fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The same point cloud in each text and binary format the readers take.
fn point_clouds(dir: &Path) -> Vec<std::path::PathBuf> {
    let pts = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];
    let mut ply = format!(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nend_header\n",
        pts.len()
    );
    let mut obj = String::new();
    let mut off = format!("OFF\n{} 0 0\n", pts.len());
    for p in pts {
        ply.push_str(&format!("{} {} {}\n", p[0], p[1], p[2]));
        obj.push_str(&format!("v {} {} {}\n", p[0], p[1], p[2]));
        off.push_str(&format!("{} {} {}\n", p[0], p[1], p[2]));
    }
    // A binary STL with no triangles: no vertices either.
    let mut stl = vec![0u8; 80];
    stl.extend_from_slice(&0u32.to_le_bytes());
    let files = [
        ("cloud.ply", ply.into_bytes()),
        ("cloud.obj", obj.into_bytes()),
        ("cloud.off", off.into_bytes()),
        ("cloud.stl", stl),
    ];
    files
        .into_iter()
        .map(|(name, bytes)| {
            let p = dir.join(name);
            std::fs::write(&p, bytes).unwrap();
            p
        })
        .collect()
}

#[test]
fn a_file_without_faces_is_refused_by_loops_verify_and_render() {
    let dir = tempfile::tempdir().unwrap();
    let loops_json = dir.path().join("torus-loops.json");
    // A real loops file, so that verify and render fail on the mesh, not on the loops.
    let torus = dir.path().join("torus.ply");
    std::fs::write(&torus, super::util::torus_ply_le()).unwrap();
    let t = hantun(
        &[
            "loops",
            torus.to_str().unwrap(),
            "-o",
            loops_json.to_str().unwrap(),
            "-q",
        ],
        None,
    );
    assert!(t.status.success(), "{}", stderr(&t));
    for cloud in point_clouds(dir.path()) {
        let c = cloud.to_str().unwrap();
        let name = cloud.file_name().unwrap().to_str().unwrap();
        let out = dir.path().join("out.json");
        let png = dir.path().join("out.png");
        for args in [
            vec!["loops", c, "-o", out.to_str().unwrap()],
            vec!["verify", c, loops_json.to_str().unwrap()],
            vec![
                "render",
                c,
                loops_json.to_str().unwrap(),
                "-o",
                png.to_str().unwrap(),
            ],
        ] {
            let r = hantun(&args, None);
            let err = stderr(&r);
            assert_eq!(r.status.code(), Some(2), "{args:?}: {err}");
            assert!(
                err.contains(name) && err.contains("no faces"),
                "{args:?}: {err}"
            );
            if !name.ends_with(".stl") {
                assert!(err.contains("point cloud"), "{args:?}: {err}");
            }
            assert!(!out.exists() && !png.exists(), "{args:?} wrote an output");
        }
        // `info` still reports it.
        let r = hantun(&["info", c, "--json"], None);
        assert!(r.status.success(), "{name}: {}", stderr(&r));
        let v: serde_json::Value = serde_json::from_slice(&r.stdout).unwrap();
        assert_eq!(v["faces"], 0, "{name}");
        let vertices = if name.ends_with(".stl") { 0 } else { 4 };
        assert_eq!(v["vertices"], vertices, "{name}");
    }
}

/// A genus-1 plate so noisy that it intersects itself and its linking forms fail their
/// checks (found by trying seeds; the test asserts that it still does).
fn crossing_plate(dir: &Path) -> std::path::PathBuf {
    let mut s = hantun_gen::plate(&hantun_gen::GridParams::plate(1, 1));
    s.rotate(1);
    s.add_noise(1.0, 0);
    let p = dir.join("crossing.ply");
    s.write_ply(std::fs::File::create(&p).unwrap(), false)
        .unwrap();
    p
}

#[test]
fn failed_linking_forms_on_a_self_intersecting_mesh_blame_the_input() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = crossing_plate(dir.path());
    let m = mesh.to_str().unwrap();
    let info = hantun(&["info", m, "--json"], None);
    let v: serde_json::Value = serde_json::from_slice(&info.stdout).unwrap();
    let pairs = v["self_intersections"]["pairs"].as_u64().unwrap();
    let first = &v["self_intersections"]["first_pair"];
    assert!(pairs > 0, "the test mesh no longer intersects itself");
    let out = dir.path().join("loops.json");
    let r = hantun(&["loops", m, "-o", out.to_str().unwrap()], None);
    let err = stderr(&r);
    assert_eq!(r.status.code(), Some(2), "{err}");
    assert!(!err.contains("internal error"), "{err}");
    for needle in [
        "crossing.ply".to_string(),
        "intersects itself".to_string(),
        format!("{pairs} intersecting pairs"),
        format!("faces {} and {}", first[0], first[1]),
        "hantun info".to_string(),
    ] {
        assert!(err.contains(&needle), "no {needle:?} in: {err}");
    }
    assert!(!out.exists());
    // Unchecked, the failure cannot be blamed on the input, but the message says how to
    // check it.
    let r = hantun(
        &[
            "loops",
            m,
            "-o",
            out.to_str().unwrap(),
            "--self-intersections",
            "ignore",
        ],
        None,
    );
    let err = stderr(&r);
    assert_eq!(r.status.code(), Some(1), "{err}");
    assert!(
        err.contains("not checked for self-intersections") && err.contains("hantun info"),
        "{err}"
    );
    assert!(!out.exists());
}
