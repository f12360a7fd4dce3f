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

/// A lattice that `hantun loops --memory-budget 4M` takes many seconds over (216K
/// triangles, genus 28), so that a signal sent a moment after its spill files appear meets
/// it mid-run.
fn slow_lattice(dir: &Path) -> std::path::PathBuf {
    let s = hantun_gen::lattice(&hantun_gen::GridParams {
        spacing: 40,
        thickness: 20,
        ..hantun_gen::GridParams::lattice(2, 2, 2)
    });
    let p = dir.join("lattice.ply");
    s.write_ply(std::fs::File::create(&p).unwrap(), false)
        .unwrap();
    p
}

fn entries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect()
}

/// The child's open files in `dir`, as `/proc/PID/fd` names them.
#[cfg(target_os = "linux")]
fn open_files_in(pid: u32, dir: &Path) -> Vec<String> {
    let Ok(fds) = std::fs::read_dir(format!("/proc/{pid}/fd")) else {
        return Vec::new();
    };
    fds.filter_map(|e| std::fs::read_link(e.ok()?.path()).ok())
        .map(|t| t.to_string_lossy().into_owned())
        .filter(|t| t.starts_with(dir.to_str().unwrap()))
        .collect()
}

/// Runs `hantun loops` on `mesh` with spill files in `work` (or, when `work` is `None`, in
/// the default work directory under `tmp`), waits until it has spill files open, checks that
/// they have no name, and sends it `signal`.
#[cfg(target_os = "linux")]
fn signal_mid_run(
    mesh: &Path,
    out: &Path,
    work: Option<&Path>,
    tmp: &Path,
    signal: &str,
) -> std::process::ExitStatus {
    use std::process::{Command, Stdio};
    use std::time::{Duration, Instant};
    let json = out.join("loops.json");
    let obj = out.join("loops.obj");
    let mut args = vec![
        "loops".to_string(),
        mesh.to_str().unwrap().into(),
        "-o".into(),
        json.to_str().unwrap().into(),
        "--obj".into(),
        obj.to_str().unwrap().into(),
        "--memory-budget".into(),
        "4M".into(),
        "-q".into(),
    ];
    if let Some(w) = work {
        args.extend(["--work-dir".into(), w.to_str().unwrap().into()]);
    }
    let mut child = Command::new(env!("CARGO_BIN_EXE_hantun"))
        .args(&args)
        .env("TMPDIR", tmp)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let spill_dir = work.unwrap_or(tmp);
    let start = Instant::now();
    let open = loop {
        let open = open_files_in(child.id(), spill_dir);
        if open.len() >= 2 {
            break open;
        }
        assert!(
            child.try_wait().unwrap().is_none(),
            "hantun ended before it had spill files open"
        );
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "no spill files after 60 s"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    // Unlinked as soon as made: nothing in the directory, the files only as descriptors.
    assert!(
        open.iter().all(|f| f.ends_with("(deleted)")),
        "spill files with a name: {open:?}"
    );
    assert_eq!(entries(spill_dir), Vec::<String>::new());
    std::thread::sleep(Duration::from_millis(300));
    assert!(
        child.try_wait().unwrap().is_none(),
        "hantun ended before the signal: the mesh is too small for this test"
    );
    let kill = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(kill.success());
    let status = child.wait().unwrap();
    let mut err = String::new();
    use std::io::Read;
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    if signal == "-TERM" {
        assert!(err.contains("interrupted"), "{err}");
    }
    status
}

#[cfg(target_os = "linux")]
#[test]
fn sigterm_and_sigkill_mid_run_leave_no_output_and_no_spill_file() {
    use std::os::unix::process::ExitStatusExt;
    let dir = tempfile::tempdir().unwrap();
    let mesh = slow_lattice(dir.path());
    for (signal, work) in [
        ("-TERM", true),
        ("-TERM", false),
        ("-KILL", true),
        ("-KILL", false),
    ] {
        let case = format!("{signal}, work dir given: {work}");
        let out = tempfile::tempdir_in(dir.path()).unwrap();
        let work_dir = tempfile::tempdir_in(dir.path()).unwrap();
        let tmp = tempfile::tempdir_in(dir.path()).unwrap();
        let status = signal_mid_run(
            &mesh,
            out.path(),
            work.then_some(work_dir.path()),
            tmp.path(),
            signal,
        );
        if signal == "-TERM" {
            // As for Ctrl-C: SIGTERM is handled, and the exit code is 130.
            assert_eq!(status.code(), Some(130), "{case}: {status:?}");
        } else {
            assert_eq!(status.signal(), Some(9), "{case}: {status:?}");
        }
        assert_eq!(
            entries(out.path()),
            Vec::<String>::new(),
            "{case}: output left"
        );
        assert_eq!(entries(work_dir.path()), Vec::<String>::new(), "{case}");
        assert_eq!(
            entries(tmp.path()),
            Vec::<String>::new(),
            "{case}: temporary files left"
        );
    }
}

/// A tmpfs of `size` mounted on a fresh directory, unmounted when dropped; `None` when this
/// process may not mount (not root, or in a container without the right).
struct Tmpfs(tempfile::TempDir);

impl Tmpfs {
    fn mount(size: &str) -> Option<Tmpfs> {
        let dir = tempfile::tempdir().ok()?;
        let ok = std::process::Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir.path())
            .stderr(std::process::Stdio::null())
            .status()
            .is_ok_and(|s| s.success());
        ok.then_some(Tmpfs(dir))
    }
    fn path(&self) -> &Path {
        self.0.path()
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = std::process::Command::new("umount")
            .arg(self.0.path())
            .status();
    }
}

/// A 30K-triangle lattice of genus 540: its arrays fill a 1 MiB file system many times over.
/// The least budget `hantun loops` takes for [`spilling_lattice`], in bytes: still small
/// enough that its arrays spill.
fn spilling_budget() -> String {
    let s = hantun_gen::lattice(&hantun_gen::GridParams::lattice(6, 6, 6));
    let (v, f) = (s.positions.len() as u64, s.faces.len() as u64);
    hantun::storage::budget::minimum_budget(v, f).to_string()
}

fn spilling_lattice(dir: &Path) -> std::path::PathBuf {
    let s = hantun_gen::lattice(&hantun_gen::GridParams::lattice(6, 6, 6));
    let p = dir.join("lattice6.ply");
    s.write_ply(std::fs::File::create(&p).unwrap(), false)
        .unwrap();
    p
}

#[test]
fn a_full_work_dir_or_output_file_system_is_an_error_that_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = spilling_lattice(dir.path());
    let m = mesh.to_str().unwrap();
    let out = dir.path().join("loops.json");
    let o = out.to_str().unwrap();
    let budget = spilling_budget();
    let Some(small) = Tmpfs::mount("1m") else {
        println!(
            "SKIPPED: cannot mount a tmpfs here (root needed): the full-disk cases are not run"
        );
        // What can be checked without one: the same run in an ordinary work directory
        // succeeds and leaves it empty.
        let work = tempfile::tempdir().unwrap();
        let r = hantun(
            &[
                "loops",
                m,
                "-o",
                o,
                "--no-tighten",
                "--memory-budget",
                &budget,
                "--work-dir",
                work.path().to_str().unwrap(),
                "-q",
            ],
            None,
        );
        assert!(r.status.success(), "{}", stderr(&r));
        assert!(entries(work.path()).is_empty());
        return;
    };
    let w = small.path().to_str().unwrap();
    let r = hantun(
        &[
            "loops",
            m,
            "-o",
            o,
            "--no-tighten",
            "--memory-budget",
            &budget,
            "--work-dir",
            w,
        ],
        None,
    );
    let err = stderr(&r);
    assert_eq!(r.status.code(), Some(1), "{err}");
    assert!(
        err.contains(&format!(
            "the work directory {w} cannot hold a spill file of"
        )) && err.contains("free there")
            && err.contains("No space left"),
        "{err}"
    );
    assert!(!out.exists(), "an output was written");
    assert!(
        entries(small.path()).is_empty(),
        "{:?}",
        entries(small.path())
    );
    drop(small);

    // The output's file system full: the old output stays, and nothing is left beside it.
    let Some(full) = Tmpfs::mount("1m") else {
        panic!("a second tmpfs could not be mounted");
    };
    let old = full.path().join("loops.json");
    std::fs::write(&old, b"the old output").unwrap();
    {
        use std::io::Write;
        let mut filler = std::fs::File::create(full.path().join("filler")).unwrap();
        let block = vec![7u8; 4096];
        while filler.write_all(&block).is_ok() {}
    }
    let torus = dir.path().join("torus.ply");
    std::fs::write(&torus, super::util::torus_ply_le()).unwrap();
    let r = hantun(
        &[
            "loops",
            torus.to_str().unwrap(),
            "-o",
            old.to_str().unwrap(),
        ],
        None,
    );
    let err = stderr(&r);
    assert_eq!(r.status.code(), Some(1), "{err}");
    assert!(
        err.contains("loops.json") && err.contains("cannot write"),
        "{err}"
    );
    assert_eq!(std::fs::read(&old).unwrap(), b"the old output");
    let mut left = entries(full.path());
    left.sort();
    assert_eq!(left, ["filler", "loops.json"]);
}
