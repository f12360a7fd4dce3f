//! The streamed plate and lattice ([`GridStream`], and `hantun-gen plate` /
//! `lattice`, which use it) must write byte for byte what the in-memory
//! shape writes after the same rotation and noise, in every format, with the
//! same core curves.

use hantun_gen::{lattice, plate, GridParams, GridStream, Shape};
use std::io::{self, Write};
use std::path::PathBuf;
use std::process::Command;

/// How a case is built: the shape family and its parameters.
#[derive(Clone, Copy, Debug)]
enum Kind {
    Plate,
    Lattice,
}

/// A case: shape, `--rotate`, `--noise A` with `--seed`.
#[derive(Clone, Copy, Debug)]
struct Case {
    kind: Kind,
    p: GridParams,
    rotate: Option<u64>,
    noise: Option<(f64, u64)>,
}

fn grid(a: u32, b: u32, c: u32, spacing: u32, thickness: u32) -> GridParams {
    GridParams {
        a,
        b,
        c,
        spacing,
        thickness,
    }
}

fn cases() -> Vec<Case> {
    use Kind::{Lattice, Plate};
    let case = |kind, p, rotate, noise| Case {
        kind,
        p,
        rotate,
        noise,
    };
    vec![
        case(Lattice, GridParams::lattice(1, 1, 1), None, None),
        case(Lattice, grid(2, 1, 2, 5, 2), Some(3), None),
        case(Lattice, GridParams::lattice(2, 2, 1), None, Some((0.1, 4))),
        case(Lattice, grid(3, 2, 1, 7, 3), Some(5), Some((0.2, 9))),
        // Zero noise draws nothing: the plain mesh.
        case(Lattice, grid(1, 2, 0, 4, 1), None, Some((0.0, 1))),
        case(Plate, GridParams::plate(3, 2), None, None),
        case(Plate, grid(2, 2, 0, 5, 1), Some(1), Some((0.1, 8))),
        // The plate ignores c.
        case(Plate, grid(2, 1, 3, 6, 2), Some(2), None),
    ]
}

impl Case {
    /// The reference: built in memory, rotated, then noisy.
    fn held(&self) -> Shape {
        let mut s = match self.kind {
            Kind::Plate => plate(&self.p),
            Kind::Lattice => lattice(&self.p),
        };
        if let Some(seed) = self.rotate {
            s.rotate(seed);
        }
        if let Some((a, seed)) = self.noise {
            s.add_noise(a, seed);
        }
        s
    }

    fn streamed(&self) -> GridStream {
        let mut g = match self.kind {
            Kind::Plate => GridStream::plate(&self.p),
            Kind::Lattice => GridStream::lattice(&self.p),
        };
        if let Some(seed) = self.rotate {
            g = g.rotate(seed);
        }
        if let Some((a, seed)) = self.noise {
            g = g.noise(a, seed);
        }
        g
    }

    /// The same case as `hantun-gen` arguments (without the output).
    fn args(&self) -> Vec<String> {
        let p = &self.p;
        let dims = match self.kind {
            Kind::Plate => format!("{},{}", p.a, p.b),
            Kind::Lattice => format!("{},{},{}", p.a, p.b, p.c),
        };
        let mut a: Vec<String> = [
            match self.kind {
                Kind::Plate => "plate",
                Kind::Lattice => "lattice",
            },
            "--dims",
            &dims,
            "--spacing",
            &p.spacing.to_string(),
            "--thickness",
            &p.thickness.to_string(),
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        if let Some(seed) = self.rotate {
            a.extend(["--rotate".into(), seed.to_string()]);
        }
        if let Some((amp, seed)) = self.noise {
            a.extend([
                "--noise".into(),
                amp.to_string(),
                "--seed".into(),
                seed.to_string(),
            ]);
        }
        a
    }
}

fn held_bytes(s: &Shape, ascii: bool) -> Vec<u8> {
    let mut buf = Vec::new();
    s.write_ply(&mut buf, ascii).unwrap();
    buf
}

fn streamed_bytes(g: &GridStream, ascii: bool) -> Vec<u8> {
    let mut buf = Vec::new();
    g.write_ply(&mut buf, ascii).unwrap();
    buf
}

/// Index of the first differing byte, for a readable failure.
fn first_difference(a: &[u8], b: &[u8]) -> Option<usize> {
    (0..a.len().max(b.len())).find(|&i| a.get(i) != b.get(i))
}

#[test]
fn streamed_ply_is_byte_identical() {
    for case in cases() {
        let held = case.held();
        let g = case.streamed();
        assert_eq!(g.vertex_count(), held.positions.len() as u64, "{case:?}");
        assert_eq!(g.face_count(), held.faces.len() as u64, "{case:?}");
        assert_eq!(g.genus(), held.genus, "{case:?}");
        assert_eq!(g.name(), held.name, "{case:?}");
        for ascii in [false, true] {
            let (want, got) = (held_bytes(&held, ascii), streamed_bytes(&g, ascii));
            assert!(
                want == got,
                "{case:?} ascii {ascii}: {} bytes held, {} streamed, first difference at {:?}",
                want.len(),
                got.len(),
                first_difference(&want, &got)
            );
        }
        assert_eq!(g.cores_json(), held.cores_json(), "{case:?}");
    }
}

#[test]
fn options_change_the_stream() {
    // Guards the test above against cases that would pass whatever the
    // stream does with the rotation and the noise.
    let p = GridParams::lattice(2, 1, 1);
    let bytes = |g: GridStream| streamed_bytes(&g, false);
    let plain = bytes(GridStream::lattice(&p));
    let rotated = bytes(GridStream::lattice(&p).rotate(1));
    let noisy = bytes(GridStream::lattice(&p).noise(0.1, 1));
    let both = bytes(GridStream::lattice(&p).rotate(1).noise(0.1, 1));
    let other_seed = bytes(GridStream::lattice(&p).rotate(1).noise(0.1, 2));
    for (i, a) in [&plain, &rotated, &noisy, &both, &other_seed]
        .iter()
        .enumerate()
    {
        for b in [&plain, &rotated, &noisy, &both, &other_seed]
            .iter()
            .skip(i + 1)
        {
            assert_ne!(a, b);
        }
    }
    // The faces do not move, only the vertices.
    assert_eq!(plain.len(), both.len());
}

/// Fails once `left` bytes have been written.
struct FailAfter {
    left: usize,
}

impl Write for FailAfter {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if self.left == 0 {
            return Err(io::Error::other("disk full"));
        }
        let n = buf.len().min(self.left);
        self.left -= n;
        Ok(n)
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

#[test]
fn write_errors_are_returned() {
    let g = GridStream::lattice(&GridParams::lattice(3, 3, 3)).noise(0.1, 1);
    let size = streamed_bytes(&g, false).len();
    for left in [0, 100, size / 2, size - 1] {
        let e = g.write_ply(FailAfter { left }, false).unwrap_err();
        assert_eq!(e.to_string(), "disk full", "after {left} bytes");
    }
    g.write_ply(FailAfter { left: size }, false).unwrap();
}

/// A scratch directory removed when dropped.
struct Scratch(PathBuf);

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[test]
fn cli_writes_the_same_bytes_and_cores() {
    let dir = std::env::temp_dir().join(format!("hantun-gen-stream-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let dir = Scratch(dir);
    let (ply, json) = (dir.0.join("s.ply"), dir.0.join("s.json"));
    for case in cases() {
        let held = case.held();
        for ascii in [false, true] {
            let mut args = case.args();
            if ascii {
                args.push("--ascii".into());
            }
            let to_stdout = Command::new(env!("CARGO_BIN_EXE_hantun-gen"))
                .args(&args)
                .args(["-o", "-"])
                .output()
                .unwrap();
            args.extend([
                "--cores".into(),
                json.display().to_string(),
                "-o".into(),
                ply.display().to_string(),
            ]);
            let o = Command::new(env!("CARGO_BIN_EXE_hantun-gen"))
                .args(&args)
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(o.status.success(), "{args:?}: {err}");
            assert!(
                err.contains(&format!(
                    "{}: {} vertices, {} faces, genus {}",
                    held.name,
                    held.positions.len(),
                    held.faces.len(),
                    held.genus
                )),
                "{args:?}: {err}"
            );
            let want = held_bytes(&held, ascii);
            let got = std::fs::read(&ply).unwrap();
            assert!(
                want == got,
                "{args:?}: first difference at {:?}",
                first_difference(&want, &got)
            );
            assert!(to_stdout.status.success(), "{args:?}");
            assert!(want == to_stdout.stdout, "{args:?} to stdout");
            let cores = std::fs::read_to_string(&json).unwrap();
            assert_eq!(cores, format!("{}\n", held.cores_json()), "{args:?}");
        }
    }
    // Only the outputs: the temporary files were renamed.
    let mut names: Vec<String> = std::fs::read_dir(&dir.0)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["s.json", "s.ply"]);
}
