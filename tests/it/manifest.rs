//! `hantun info --json` agrees with `../shared/meshes/MANIFEST.md` (computed by an
//! independent checker) on every shared mesh.

use super::util::{hantun, shared_meshes};

struct Row {
    name: String,
    file: String,
    vertices: u64,
    faces: u64,
    components: u64,
    closed: bool,
    manifold: bool,
    /// `None` for "n/a".
    orientable: Option<bool>,
    consistently_oriented: bool,
    /// `None` for "undefined".
    genus: Option<u64>,
    boundary_loops: u64,
    notes: String,
}

fn yes(cell: &str) -> bool {
    cell.starts_with("yes")
}

fn parse_manifest(text: &str) -> Vec<Row> {
    let mut rows = Vec::new();
    for line in text.lines() {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        // | name | file | V | F | components | closed | manifold | orientable | genus | boundary loops | MB | source | license | notes |
        if cells.len() < 15 || !cells[2].ends_with(".ply") {
            continue;
        }
        let num = |s: &str| {
            s.parse::<u64>()
                .unwrap_or_else(|_| panic!("number in {line}"))
        };
        let genus_cell = cells[9];
        rows.push(Row {
            name: cells[1].to_string(),
            file: cells[2].to_string(),
            vertices: num(cells[3]),
            faces: num(cells[4]),
            components: num(cells[5]),
            closed: yes(cells[6]),
            manifold: yes(cells[7]),
            orientable: (cells[8] != "n/a").then(|| yes(cells[8])),
            consistently_oriented: !cells[8].contains("not consistently"),
            genus: genus_cell.split_whitespace().next().unwrap().parse().ok(),
            boundary_loops: num(cells[10]),
            notes: cells[14].to_string(),
        });
    }
    rows
}

#[test]
fn info_agrees_with_the_manifest_on_every_shared_mesh() {
    let dir = shared_meshes();
    let rows = parse_manifest(&std::fs::read_to_string(dir.join("MANIFEST.md")).unwrap());
    assert!(rows.len() >= 15, "the manifest lists {} meshes", rows.len());
    for r in &rows {
        let path = dir.join(&r.file);
        let out = hantun(&["info", "--json", path.to_str().unwrap()], None);
        assert!(
            out.status.success(),
            "{}: {}",
            r.name,
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let n = |k: &str| v[k].as_u64().unwrap_or_else(|| panic!("{}: {k}", r.name));
        let ctx = &r.name;
        assert_eq!(n("vertices"), r.vertices, "{ctx}: vertices");
        assert_eq!(n("faces"), r.faces, "{ctx}: faces");
        assert_eq!(n("components"), r.components, "{ctx}: components");
        assert_eq!(
            n("boundary_loops"),
            r.boundary_loops,
            "{ctx}: boundary loops"
        );
        assert_eq!(v["closed"].as_bool(), Some(r.closed), "{ctx}: closed");
        assert_eq!(v["manifold"].as_bool(), Some(r.manifold), "{ctx}: manifold");
        assert_eq!(v["orientable"].as_bool(), r.orientable, "{ctx}: orientable");
        if r.orientable.is_some() {
            assert_eq!(
                v["consistently_oriented"].as_bool(),
                Some(r.consistently_oriented),
                "{ctx}: consistently oriented"
            );
        }
        assert_eq!(v["genus"].as_u64(), r.genus, "{ctx}: genus");
        let per: u64 = v["per_component"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["boundary_loops"].as_u64().unwrap())
            .sum();
        assert_eq!(per, r.boundary_loops, "{ctx}: per-component boundary loops");
        if r.components == 1 {
            assert_eq!(
                v["per_component"][0]["genus"].as_u64(),
                r.genus,
                "{ctx}: component genus"
            );
        }
        // Counts that the manifest's notes spell out, in its words.
        for (key, words) in [
            ("non_manifold_edges", "non-manifold edges"),
            ("non_manifold_vertices", "non-manifold vertices"),
            ("duplicate_faces", "duplicate faces"),
            (
                "inconsistent_edges",
                "edges have both faces in the same direction",
            ),
        ] {
            if r.notes.contains(words) {
                let said = format!("{} {words}", n(key));
                assert!(
                    r.notes.contains(&said),
                    "{ctx}: expected `{said}` in the notes: {}",
                    r.notes
                );
            }
        }
    }
}
