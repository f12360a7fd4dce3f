//! The command line: exit codes, JSON, standard input, messages.

use super::util::{hantun, torus_ply_le as torus_ply};

#[test]
fn info_json_from_stdin_has_every_field() {
    let out = hantun(&["info", "-", "--json"], Some(&torus_ply()));
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "vertices",
        "edges",
        "faces",
        "components",
        "boundary_loops",
        "non_manifold_edges",
        "non_manifold_vertices",
        "orientable",
        "consistently_oriented",
        "degenerate_faces",
        "duplicate_faces",
        "genus",
        "per_component",
    ] {
        assert!(v.get(key).is_some(), "missing key {key}");
    }
    // 24 vertices, 48 triangles, 72 edges: a torus.
    assert_eq!(v["vertices"], 24);
    assert_eq!(v["faces"], 48);
    assert_eq!(v["edges"], 72);
    assert_eq!(v["genus"], 1);
    assert_eq!(v["per_component"][0]["genus"], 1);
}

#[test]
fn bad_input_exits_2_and_names_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("nope.ply");
    let out = hantun(&["info", missing.to_str().unwrap()], None);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("nope.ply"));

    let bad = dir.path().join("bad.ply");
    let mut bytes = torus_ply();
    bytes.truncate(bytes.len() - 7);
    std::fs::write(&bad, &bytes).unwrap();
    let out = hantun(&["info", bad.to_str().unwrap()], None);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.ply") && err.contains("face") && err.contains("byte"),
        "{err}"
    );
    assert!(out.stdout.is_empty());
}

#[test]
fn usage_errors_exit_2_and_help_exits_0() {
    assert_eq!(hantun(&[], None).status.code(), Some(2));
    assert_eq!(hantun(&["info"], None).status.code(), Some(2));
    assert_eq!(hantun(&["frobnicate"], None).status.code(), Some(2));
    let help = hantun(&["--help"], None);
    assert_eq!(help.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&help.stdout).contains("info"));
}

#[cfg(unix)]
#[test]
fn outputs_get_the_mode_of_any_new_file() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    let mesh = dir.path().join("torus.ply");
    let s = hantun_gen::torus(&hantun_gen::TorusParams::default());
    s.write_ply(std::fs::File::create(&mesh).unwrap(), false)
        .unwrap();
    let out = dir.path().join("loops.json");
    let r = hantun(
        &[
            "loops",
            mesh.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "-q",
        ],
        None,
    );
    assert!(r.status.success());
    // A file made the ordinary way (mode 0666 less the umask) is the reference.
    let plain = dir.path().join("plain");
    std::fs::write(&plain, b"x").unwrap();
    let mode = |p: &std::path::Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode(&out), mode(&plain), "the loops file is not private");
}
