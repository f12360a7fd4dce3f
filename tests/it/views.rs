//! The viewer views of `hantun loops`: `--vtk` (legacy VTK lines with `family` and `loop`
//! cell data) and `--obj` (one object per loop), read back here by small parsers of their
//! own and checked edge by edge against the loops JSON. The Python tests read the same
//! views with meshio and trimesh.

use std::path::Path;

use super::util::{hantun, shared_meshes};

/// The loop edges the JSON describes, in the views' order: handles first, each walk from
/// its first vertex round to it again; `(family, loop, a, b)`.
fn expected_edges(json: &serde_json::Value) -> Vec<(i32, i32, i32, i32)> {
    let mut out = Vec::new();
    for (family, key) in ["handles", "tunnels"].into_iter().enumerate() {
        for (i, l) in json[key].as_array().unwrap().iter().enumerate() {
            let walks: Vec<Vec<i32>> = match l.get("vertices") {
                Some(v) => vec![serde_json::from_value(v.clone()).unwrap()],
                None => serde_json::from_value(l["cycles"].clone()).unwrap(),
            };
            for w in walks {
                for k in 0..w.len() {
                    out.push((family as i32, i as i32, w[k], w[(k + 1) % w.len()]));
                }
            }
        }
    }
    out
}

/// Runs `hantun loops` on `mesh` with `--vtk`, `--obj` and `--ply` into `dir`; returns the
/// JSON and the paths of the views.
fn loops_with_views(mesh: &Path, dir: &Path) -> serde_json::Value {
    let arg = |name: &str| dir.join(name).to_str().unwrap().to_string();
    let out = hantun(
        &[
            "loops",
            mesh.to_str().unwrap(),
            "-o",
            &arg("l.json"),
            "--vtk",
            &arg("l.vtk"),
            "--obj",
            &arg("l.obj"),
            "--ply",
            &arg("l.ply"),
            "-q",
        ],
        None,
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&std::fs::read(dir.join("l.json")).unwrap()).unwrap()
}

/// A legacy VTK file as this test reads it: header lines, then big-endian binary blocks.
struct Vtk {
    lines: Vec<String>,
    points: Vec<[f64; 3]>,
    cells: Vec<[i32; 3]>,
    types: Vec<i32>,
    family: Vec<i32>,
    loop_index: Vec<i32>,
}

fn read_vtk(bytes: &[u8]) -> Vtk {
    let mut at = 0;
    let line = |at: &mut usize| -> String {
        let end = *at + bytes[*at..].iter().position(|&b| b == b'\n').unwrap();
        let s = String::from_utf8(bytes[*at..end].to_vec()).unwrap();
        *at = end + 1;
        s
    };
    let ints = |at: &mut usize, n: usize| -> Vec<i32> {
        let v = (0..n)
            .map(|k| i32::from_be_bytes(bytes[*at + 4 * k..*at + 4 * k + 4].try_into().unwrap()))
            .collect();
        *at += 4 * n;
        assert_eq!(bytes[*at], b'\n', "a binary block ends with a newline");
        *at += 1;
        v
    };
    let mut lines = Vec::new();
    for _ in 0..5 {
        lines.push(line(&mut at));
    }
    let n: usize = lines[4].split(' ').nth(1).unwrap().parse().unwrap();
    assert_eq!(lines[4], format!("POINTS {n} double"));
    let points = (0..n)
        .map(|i| {
            std::array::from_fn(|c| {
                let o = at + 8 * (3 * i + c);
                f64::from_be_bytes(bytes[o..o + 8].try_into().unwrap())
            })
        })
        .collect();
    at += 24 * n;
    assert_eq!(bytes[at], b'\n');
    at += 1;
    let head = line(&mut at);
    let m: usize = head.split(' ').nth(1).unwrap().parse().unwrap();
    assert_eq!(head, format!("CELLS {m} {}", 3 * m));
    let cells = ints(&mut at, 3 * m)
        .chunks(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    assert_eq!(line(&mut at), format!("CELL_TYPES {m}"));
    let types = ints(&mut at, m);
    assert_eq!(line(&mut at), format!("CELL_DATA {m}"));
    assert_eq!(line(&mut at), "SCALARS family int 1");
    assert_eq!(line(&mut at), "LOOKUP_TABLE default");
    let family = ints(&mut at, m);
    assert_eq!(line(&mut at), "SCALARS loop int 1");
    assert_eq!(line(&mut at), "LOOKUP_TABLE default");
    let loop_index = ints(&mut at, m);
    assert_eq!(at, bytes.len(), "nothing after the last block");
    Vtk {
        lines,
        points,
        cells,
        types,
        family,
        loop_index,
    }
}

#[test]
fn vtk_view_has_the_input_points_and_one_line_cell_per_loop_edge() {
    let dir = tempfile::tempdir().unwrap();
    let mesh = shared_meshes().join("eight.ply");
    let json = loops_with_views(&mesh, dir.path());
    let vtk = read_vtk(&std::fs::read(dir.path().join("l.vtk")).unwrap());
    assert_eq!(vtk.lines[0], "# vtk DataFile Version 4.2");
    assert_eq!(vtk.lines[2], "BINARY");
    assert_eq!(vtk.lines[3], "DATASET UNSTRUCTURED_GRID");
    let input = hantun::input::read_mesh(&mesh).unwrap();
    assert_eq!(vtk.points.len(), input.positions.len());
    assert!(vtk
        .points
        .iter()
        .zip(input.positions.iter())
        .all(|(a, b)| a == b));
    let expected = expected_edges(&json);
    assert_eq!(json["handles"].as_array().unwrap().len(), 2);
    assert!(expected.len() >= 4 * 3);
    assert_eq!(vtk.cells.len(), expected.len());
    assert!(vtk.types.iter().all(|&t| t == 3), "VTK_LINE cells only");
    for (k, &(family, i, a, b)) in expected.iter().enumerate() {
        assert_eq!(vtk.cells[k], [2, a, b], "cell {k}");
        assert_eq!((vtk.family[k], vtk.loop_index[k]), (family, i), "cell {k}");
    }
    assert!(vtk.family.contains(&0) && vtk.family.contains(&1));
}

#[test]
fn obj_view_has_one_object_per_loop_with_its_edges() {
    let dir = tempfile::tempdir().unwrap();
    let json = loops_with_views(&shared_meshes().join("eight.ply"), dir.path());
    let obj = std::fs::read_to_string(dir.path().join("l.obj")).unwrap();
    let mut objects: Vec<(String, Vec<(i32, i32)>)> = Vec::new();
    let mut vertices = 0;
    for line in obj.lines() {
        let w: Vec<&str> = line.split_whitespace().collect();
        match w.first().copied() {
            Some("v") => {
                assert!(objects.is_empty(), "every vertex before the first object");
                vertices += 1;
            }
            Some("o") => objects.push((w[1].to_string(), Vec::new())),
            Some("g") => assert_eq!(w[1], objects.last().unwrap().0, "group named as its object"),
            Some("l") => {
                assert_eq!(w.len(), 3, "one segment per line: {line}");
                let one = |s: &str| s.parse::<i32>().unwrap() - 1;
                objects.last_mut().unwrap().1.push((one(w[1]), one(w[2])));
            }
            Some("#") | None => {}
            Some(other) => panic!("unexpected OBJ keyword {other}"),
        }
    }
    assert_eq!(vertices, 766);
    let expected = expected_edges(&json);
    let names: Vec<String> = ["handle", "tunnel"]
        .iter()
        .flat_map(|f| (0..2).map(move |i| format!("{f}_{i}")))
        .collect();
    assert_eq!(
        objects.iter().map(|o| o.0.clone()).collect::<Vec<_>>(),
        names
    );
    for (name, edges) in &objects {
        let (family, i) = match name.split_once('_').unwrap() {
            ("handle", i) => (0, i.parse::<i32>().unwrap()),
            (_, i) => (1, i.parse::<i32>().unwrap()),
        };
        let mine: Vec<(i32, i32)> = expected
            .iter()
            .filter(|e| (e.0, e.1) == (family, i))
            .map(|e| (e.2, e.3))
            .collect();
        assert!(mine.len() >= 3);
        assert_eq!(edges, &mine, "{name}");
    }
}

#[test]
fn a_view_that_cannot_be_written_leaves_every_output_untouched() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("l.json");
    std::fs::write(&json, "old").unwrap();
    let out = hantun(
        &[
            "loops",
            shared_meshes().join("eight.ply").to_str().unwrap(),
            "-o",
            json.to_str().unwrap(),
            "--vtk",
            dir.path().join("no/such/dir/l.vtk").to_str().unwrap(),
            "-q",
        ],
        None,
    );
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("l.vtk"));
    assert_eq!(std::fs::read_to_string(&json).unwrap(), "old");
}
