//! The `hantun-gen` binary: outputs, exit statuses, atomic writes.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A scratch directory removed when dropped.
struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Self {
        let dir =
            std::env::temp_dir().join(format!("hantun-gen-cli-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Scratch(dir)
    }
    fn path(&self, file: &str) -> PathBuf {
        self.0.join(file)
    }
    fn entries(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(&self.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn gen(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hantun-gen"))
        .args(args)
        .output()
        .expect("run hantun-gen")
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn writes_ply_and_cores() {
    let dir = Scratch::new("writes");
    let (ply, json) = (dir.path("t.ply"), dir.path("t.json"));
    let o = gen(&[
        "torus",
        "--nu",
        "24",
        "--nv",
        "12",
        "--cores",
        p(&json),
        "-o",
        p(&ply),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("288 vertices, 576 faces, genus 1"), "{err}");
    assert_eq!(err.lines().count(), 1);
    let bytes = std::fs::read(&ply).unwrap();
    assert!(bytes.starts_with(b"ply\nformat binary_little_endian 1.0\n"));
    let cores: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(cores["genus"], 1);
    assert_eq!(cores["shape"], "torus");
    // Nothing but the two outputs: the temporary files were renamed.
    assert_eq!(dir.entries(), ["t.json", "t.ply"]);
}

#[test]
fn every_shape_and_option() {
    let dir = Scratch::new("shapes");
    let out = dir.path("s.ply");
    let cases: &[&[&str]] = &[
        &[
            "knot",
            "--radius",
            "0.2",
            "--segments",
            "80",
            "--sides",
            "6",
        ],
        &[
            "plate",
            "--dims",
            "2,2",
            "--spacing",
            "5",
            "--thickness",
            "1",
        ],
        &["plate"],
        &[
            "lattice", "--dims", "1,2,1", "--rotate", "3", "--noise", "0.1", "--seed", "4",
        ],
        &["lattice", "--dims", "2,1"],
        &[
            "torus", "--major", "2", "--minor", "1", "--noise", "--ascii",
        ],
    ];
    for args in cases {
        let mut a = args.to_vec();
        a.extend(["-o", p(&out)]);
        let o = gen(&a);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        let bytes = std::fs::read(&out).unwrap();
        assert!(bytes.starts_with(b"ply\n"), "{args:?}");
    }
    let o = gen(&["plate", "--dims", "3,2", "--ascii", "-o", p(&out)]);
    assert!(stderr(&o).contains("genus 6"));
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.starts_with("ply\nformat ascii 1.0\n"));
}

#[test]
fn stdout_output() {
    let o = gen(&["lattice", "--dims", "1,1,1", "-o", "-"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(o.stdout.starts_with(b"ply\n"));
    let o = gen(&["lattice", "--dims", "1,1,1", "--cores", "-", "-o", "-"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn noise_and_rotation_are_deterministic() {
    let dir = Scratch::new("determinism");
    let run = |name: &str, extra: &[&str]| {
        let path = dir.path(name);
        let mut a = vec!["plate", "--dims", "2,1"];
        a.extend(extra);
        a.extend(["-o", p(&path)]);
        assert!(gen(&a).status.success());
        std::fs::read(path).unwrap()
    };
    let a = run("a.ply", &["--noise", "0.1", "--seed", "5", "--rotate", "1"]);
    let b = run("b.ply", &["--noise", "0.1", "--seed", "5", "--rotate", "1"]);
    let c = run("c.ply", &["--noise", "0.1", "--seed", "6", "--rotate", "1"]);
    let d = run("d.ply", &["--noise", "0.1", "--seed", "5", "--rotate", "2"]);
    let plain = run("e.ply", &[]);
    assert_eq!(a, b);
    assert_ne!(a, c);
    assert_ne!(a, d);
    assert_ne!(a, plain);
}

#[test]
fn bad_options_exit_2() {
    let dir = Scratch::new("bad");
    let out = dir.path("x.ply");
    let cases: &[&[&str]] = &[
        &["torus", "--major", "1", "--minor", "0.9"],
        &["torus", "--nu", "2"],
        &["knot", "--radius", "1"],
        &["plate", "--dims", "3,1,2"],
        &["plate", "--dims", "3"],
        &["lattice", "--dims", "2,x,2"],
        &["lattice", "--spacing", "3", "--thickness", "2"],
        &["lattice", "--seed", "3"],
        &["lattice", "--noise", "-0.5"],
        &["lattice", "--frobnicate"],
        &["voxplate", "--k", "0"],
        &["voxplate", "--hole", "1"],
        &["voxplate", "--bar", "0"],
        &["voxplate", "--thickness", "0"],
        &["voxplate", "--k", "3000"],
        &["voxplate", "--dims", "2,2"],
        &["voxplate", "--jitter", "-1"],
        &["sphere"],
    ];
    for args in cases {
        let mut a = args.to_vec();
        a.extend(["-o", p(&out)]);
        let o = gen(&a);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(!stderr(&o).is_empty());
        assert!(!stderr(&o).contains("panicked"), "{args:?}: {}", stderr(&o));
    }
    // Missing -o.
    assert_eq!(gen(&["torus"]).status.code(), Some(2));
    assert!(dir.entries().is_empty());
}

#[test]
fn io_failure_exits_1() {
    let dir = Scratch::new("io");
    let missing = dir.path("no/such/dir/x.ply");
    let o = gen(&["torus", "-o", p(&missing)]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    // A directory in the way of the target: the rename fails and the
    // temporary file is cleaned up.
    std::fs::create_dir(dir.path("taken.ply")).unwrap();
    std::fs::write(dir.path("taken.ply/keep"), b"").unwrap();
    let o = gen(&["torus", "-o", p(&dir.path("taken.ply"))]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert_eq!(dir.entries(), ["taken.ply"]);
}

#[test]
fn voxplate_reports_optima() {
    let dir = Scratch::new("voxplate");
    let (ply, json) = (dir.path("v.ply"), dir.path("v.json"));
    let o = gen(&["voxplate", "--cores", p(&json), "-o", p(&ply)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1);
    assert!(
        err.contains("voxplate: 944 vertices, 1920 faces, genus 9, optimal handle 8 (total 72), optimal tunnel 16 (total 144) (generated"),
        "{err}"
    );
    let cores: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(cores["shape"], "voxplate");
    assert_eq!(cores["optimal_handle"], 8.0);
    assert_eq!(cores["optimal_tunnel"], 16.0);
    assert_eq!(cores["optimal_handle_total"], 72.0);
    assert_eq!(cores["optimal_tunnel_total"], 144.0);
    let plain = std::fs::read(&ply).unwrap();

    let o = gen(&[
        "voxplate",
        "--k",
        "5",
        "--hole",
        "3",
        "--bar",
        "1",
        "--thickness",
        "4",
        "--jitter",
        "0.02",
        "--rotate",
        "2",
        "-o",
        p(&ply),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("genus 25"), "{err}");
    assert!(
        err.contains("optimal handle 10 (total 250), optimal tunnel 12 (total 300) before jitter"),
        "{err}"
    );
    // --jitter is --noise.
    let run = |flag: &str| {
        let o = gen(&["voxplate", flag, "0.02", "--seed", "3", "-o", p(&ply)]);
        assert!(o.status.success(), "{}", stderr(&o));
        std::fs::read(&ply).unwrap()
    };
    let jittered = run("--jitter");
    assert_eq!(jittered, run("--noise"));
    assert_ne!(jittered, plain);
    // Other shapes' cores JSON is unchanged.
    let o = gen(&["plate", "--cores", p(&json), "-o", p(&ply)]);
    assert!(o.status.success());
    assert!(!stderr(&o).contains("optimal"));
    let cores = std::fs::read_to_string(&json).unwrap();
    assert!(!cores.contains("optimal"), "{cores}");
}
