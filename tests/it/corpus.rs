//! The corpus of bad inputs (tests/corpus, made by tests/corpus/make.py) and the formats
//! beyond PLY: every bad file gives exit 2, one message naming the file and the reason, and
//! no output file; OBJ, STL, gzip and standard input give the loops the PLY gives.

use std::path::{Path, PathBuf};

use super::util::{hantun, quad_torus, write_ply, PlyLayout};

fn corpus() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus")
}

#[test]
fn every_corpus_file_is_refused_with_exit_2_and_its_reason() {
    let list = std::fs::read_to_string(corpus().join("EXPECTED.tsv")).unwrap();
    let cases: Vec<(&str, &str)> = list
        .lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty())
        .map(|l| l.split_once('\t').expect("file<TAB>phrase"))
        .collect();
    assert!(cases.len() >= 20, "the corpus has {} cases", cases.len());
    // Every file of the corpus (but the list and the script that makes them) is a case.
    let mut on_disk: Vec<String> = std::fs::read_dir(corpus())
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n != "EXPECTED.tsv" && n != "make.py")
        .collect();
    on_disk.sort();
    let mut listed: Vec<String> = cases.iter().map(|(f, _)| f.to_string()).collect();
    listed.sort();
    assert_eq!(on_disk, listed, "the corpus files and EXPECTED.tsv's rows");
    let out = tempfile::tempdir().unwrap();
    let json = out.path().join("loops.json");
    let obj = out.path().join("loops.obj");
    for (file, phrase) in cases {
        // An earlier result at the target must survive a failed run untouched.
        std::fs::write(&json, b"earlier result").unwrap();
        let input = corpus().join(file);
        let r = hantun(
            &[
                "loops",
                input.to_str().unwrap(),
                "-o",
                json.to_str().unwrap(),
                "--obj",
                obj.to_str().unwrap(),
                "--holes",
                "seal",
            ],
            None,
        );
        let err = String::from_utf8_lossy(&r.stderr);
        assert_eq!(r.status.code(), Some(2), "{file}: {err}");
        assert!(
            err.contains(file),
            "{file}: the message names the file: {err}"
        );
        // The phrase must be in what the message says beyond the file's path, so that it
        // cannot be met by the path alone.
        let said = err.replace(input.to_str().unwrap(), "");
        assert!(
            said.contains(phrase),
            "{file}: `{phrase}` missing in: {err}"
        );
        let errors = err
            .lines()
            .filter(|l| !l.starts_with("hantun: warning:"))
            .count();
        assert_eq!(errors, 1, "{file}: one error message: {err}");
        assert!(!err.contains("panicked"), "{file}: {err}");
        assert_eq!(std::fs::read(&json).unwrap(), b"earlier result", "{file}");
        assert!(!obj.exists(), "{file}: no OBJ on error");
        // Nothing half-written beside the target either.
        let left: Vec<_> = std::fs::read_dir(out.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(left.len(), 1, "{file}: files left: {left:?}");
    }
}

/// A plain PLY layout: `uchar` counts, `int` indices, `vertex_indices`, no extra properties.
fn layout(encoding: ply_rs::ply::Encoding, coord: ply_rs::ply::ScalarType) -> PlyLayout {
    PlyLayout {
        encoding,
        coord,
        count: ply_rs::ply::ScalarType::UChar,
        index: ply_rs::ply::ScalarType::Int,
        list_name: "vertex_indices",
        extras: false,
    }
}

/// The total lengths of the handles and of the tunnels in a loops file.
fn totals(json: &[u8]) -> (usize, f64, usize, f64) {
    let v: serde_json::Value = serde_json::from_slice(json).unwrap();
    let fam = |k: &str| {
        let l = v[k].as_array().unwrap();
        (
            l.len(),
            l.iter().map(|x| x["length"].as_f64().unwrap()).sum::<f64>(),
        )
    };
    let (nh, lh) = fam("handles");
    let (nt, lt) = fam("tunnels");
    (nh, lh, nt, lt)
}

fn run_loops(input: &Path, extra: &[&str], stdin: Option<&[u8]>) -> Vec<u8> {
    let out = tempfile::tempdir().unwrap();
    let json = out.path().join("loops.json");
    let mut args = vec![
        "loops",
        input.to_str().unwrap(),
        "-o",
        json.to_str().unwrap(),
        "-q",
    ];
    args.extend_from_slice(extra);
    let r = hantun(&args, stdin);
    assert!(
        r.status.success(),
        "{}: {}",
        input.display(),
        String::from_utf8_lossy(&r.stderr)
    );
    std::fs::read(&json).unwrap()
}

/// Asserts that the independent checker passes the loops file `json` on the mesh `input`.
fn assert_verified(input: &Path, json: &[u8]) {
    let out = tempfile::tempdir().unwrap();
    let loops = out.path().join("loops.json");
    std::fs::write(&loops, json).unwrap();
    let r = hantun(
        &["verify", input.to_str().unwrap(), loops.to_str().unwrap()],
        None,
    );
    assert_eq!(
        r.status.code(),
        Some(0),
        "{}: verify says\n{}{}",
        input.display(),
        String::from_utf8_lossy(&r.stdout),
        String::from_utf8_lossy(&r.stderr)
    );
}

#[test]
fn obj_stl_gzip_and_stdin_give_the_loops_of_the_ply() {
    let (positions, quads) = quad_torus();
    let dir = tempfile::tempdir().unwrap();
    let ply = write_ply(
        &positions,
        &quads,
        &layout(
            ply_rs::ply::Encoding::BinaryLittleEndian,
            ply_rs::ply::ScalarType::Float,
        ),
    );
    let ply_path = dir.path().join("torus.ply");
    std::fs::write(&ply_path, &ply).unwrap();
    let reference = totals(&run_loops(&ply_path, &[], None));
    assert_eq!((reference.0, reference.2), (1, 1));

    // OBJ with comments, normals, texture coordinates, groups and negative indices.
    let mut obj = String::from("# a torus\nmtllib none.mtl\no torus\n");
    for p in &positions {
        obj.push_str(&format!("v {} {} {}\nvn 0 0 1\n", p[0], p[1], p[2]));
    }
    obj.push_str("vt 0 0\ng all\nusemtl x\ns 1\n");
    let n = positions.len() as i64;
    for (i, q) in quads.iter().enumerate() {
        let corner = |v: u32| {
            if i % 2 == 0 {
                format!("{}/1/{}", v + 1, v + 1)
            } else {
                format!("{}//{}", v as i64 - n, v + 1)
            }
        };
        let c: Vec<String> = q.iter().map(|&v| corner(v)).collect();
        obj.push_str(&format!("f {}\n", c.join(" ")));
    }
    let obj_path = dir.path().join("torus.obj");
    std::fs::write(&obj_path, &obj).unwrap();
    let obj_json = run_loops(&obj_path, &[], None);
    assert_eq!(totals(&obj_json), reference, "OBJ");
    assert_verified(&obj_path, &obj_json);

    // STL, binary and ASCII: a soup of triangles (each quad split along one diagonal).
    let tris: Vec<[u32; 3]> = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    let mut stl = vec![0u8; 80];
    stl.extend_from_slice(&(tris.len() as u32).to_le_bytes());
    let mut ascii = String::from("solid torus\n");
    for t in &tris {
        stl.extend_from_slice(&[0u8; 12]);
        ascii.push_str("  facet normal 0 0 0\n    outer loop\n");
        for &v in t {
            for c in positions[v as usize] {
                stl.extend_from_slice(&(c as f32).to_le_bytes());
            }
            let p = positions[v as usize];
            ascii.push_str(&format!("      vertex {} {} {}\n", p[0], p[1], p[2]));
        }
        stl.extend_from_slice(&[0u8; 2]);
        ascii.push_str("    endloop\n  endfacet\n");
    }
    ascii.push_str("endsolid torus\n");
    // A file name without an extension: recognised by its size.
    let stl_path = dir.path().join("torus-binary");
    std::fs::write(&stl_path, &stl).unwrap();
    let ascii_path = dir.path().join("torus_ascii.stl");
    std::fs::write(&ascii_path, &ascii).unwrap();
    let ply_tris = {
        let tri_quads: Vec<Vec<u32>> = tris.iter().map(|t| t.to_vec()).collect();
        let p = dir.path().join("torus_tris.ply");
        std::fs::write(
            &p,
            write_ply(
                &positions,
                &tri_quads,
                &layout(
                    ply_rs::ply::Encoding::Ascii,
                    ply_rs::ply::ScalarType::Double,
                ),
            ),
        )
        .unwrap();
        totals(&run_loops(&p, &[], None))
    };
    for path in [&stl_path, &ascii_path] {
        let json = run_loops(path, &[], None);
        assert_eq!(totals(&json), ply_tris, "{}", path.display());
        assert_verified(path, &json);
        let v: serde_json::Value = serde_json::from_slice(&json).unwrap();
        let warned = v["warnings"].as_array().unwrap().iter().any(|w| {
            w.as_str().unwrap().contains(&format!(
                "{} triangle corners were welded into {} vertices",
                3 * tris.len(),
                positions.len()
            ))
        });
        assert!(warned, "{}: {:?}", path.display(), v["warnings"]);
    }

    // gzip, by suffix, and standard input with --format (the OBJ has no signature).
    let gz_path = dir.path().join("torus.ply.gz");
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::fast());
    std::io::Write::write_all(&mut enc, &ply).unwrap();
    std::fs::write(&gz_path, enc.finish().unwrap()).unwrap();
    let gz_json = run_loops(&gz_path, &[], None);
    assert_eq!(totals(&gz_json), reference, "gzip");
    assert_verified(&gz_path, &gz_json);
    let stdin = run_loops(Path::new("-"), &["--format", "obj"], Some(obj.as_bytes()));
    assert_eq!(totals(&stdin), reference, "OBJ on stdin");
    assert_verified(&obj_path, &stdin);
    let no_format = hantun(&["loops", "-", "-o", "-"], Some(b"\n\nnot a mesh\n"));
    assert_eq!(no_format.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&no_format.stderr).contains("--format"));
}

#[test]
fn weld_merges_duplicate_vertices_and_errors_name_them() {
    // The quad torus with every face's corners as separate vertices: a soup.
    let (positions, quads) = quad_torus();
    let mut soup_pos = Vec::new();
    let mut soup_faces = Vec::new();
    for q in &quads {
        let base = soup_pos.len() as u32;
        soup_pos.extend(q.iter().map(|&v| positions[v as usize]));
        soup_faces.push((0..q.len() as u32).map(|k| base + k).collect::<Vec<_>>());
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("soup.ply");
    let layout = layout(
        ply_rs::ply::Encoding::Ascii,
        ply_rs::ply::ScalarType::Double,
    );
    std::fs::write(&path, write_ply(&soup_pos, &soup_faces, &layout)).unwrap();
    let out = tempfile::tempdir().unwrap();
    let json = out.path().join("welded.json");
    let r = hantun(
        &[
            "loops",
            path.to_str().unwrap(),
            "-o",
            json.to_str().unwrap(),
            "--weld",
            "-q",
        ],
        None,
    );
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let welded = totals(&std::fs::read(&json).unwrap());
    assert_eq!((welded.0, welded.2), (1, 1), "the welded soup is a torus");
    // The checker certifies them on the mesh welded the same way.
    let check = |extra: &[&str]| {
        let mut args = vec!["verify", path.to_str().unwrap(), json.to_str().unwrap()];
        args.extend_from_slice(extra);
        hantun(&args, None).status.code()
    };
    assert_eq!(check(&["--weld"]), Some(0));
    assert_ne!(
        check(&[]),
        Some(0),
        "unwelded, the loops are not walks on its edges"
    );
    // Without --weld, refusing holes: the error names a duplicate and the option.
    let r = hantun(
        &[
            "loops",
            path.to_str().unwrap(),
            "-o",
            "-",
            "--holes",
            "error",
        ],
        None,
    );
    assert_eq!(r.status.code(), Some(2));
    let err = String::from_utf8_lossy(&r.stderr);
    assert!(
        err.contains("same position") && err.contains("--weld"),
        "{err}"
    );
    // Sealing the soup's "holes" warns that they may be seams.
    let json = run_loops(&path, &[], None);
    let v: serde_json::Value = serde_json::from_slice(&json).unwrap();
    assert!(
        v["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("--weld")),
        "{:?}",
        v["warnings"]
    );
}
