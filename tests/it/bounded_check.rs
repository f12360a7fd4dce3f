//! The topology analysis and the checker within a memory budget: their tables spill to files
//! and the reports are those of the in-memory runs, on every shared mesh (the analysis) and
//! on shared meshes with and without holes (the checker).

use hantun::input::{read_mesh, read_mesh_in};
use hantun::pipeline::{find_loops, LoopOptions};
use hantun::schema::ParsedLoops;
use hantun::storage::Store;
use hantun::{topology, verify};

use super::util::shared_meshes;

/// A budget so small that every table of the mesh's size spills.
const TINY: u64 = 64 << 10;

#[test]
fn the_analysis_in_a_tiny_store_is_the_in_memory_analysis_on_every_shared_mesh() {
    let dir = shared_meshes();
    let mut names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "ply"))
        .collect();
    names.sort();
    assert!(names.len() >= 10, "{}", dir.display());
    for path in names {
        let free = topology::analyze(&read_mesh(&path).unwrap());
        let store = Store::bounded(TINY, None).unwrap();
        let bounded = topology::analyze(&read_mesh_in(&path, &store).unwrap());
        assert!(store.stats().spilled > 0, "{}", path.display());
        assert_eq!(store.stats().fallbacks, 0, "{}", path.display());
        assert_eq!(free, bounded, "{}", path.display());
    }
}

#[test]
fn the_check_in_a_tiny_store_gives_the_in_memory_report() {
    let dir = shared_meshes();
    for name in ["eight", "3holes", "bunny_scan_holes", "cup"] {
        let path = dir.join(format!("{name}.ply"));
        let mesh = read_mesh(&path).unwrap();
        let loops = find_loops(&mesh, &path, &LoopOptions::default()).unwrap();
        let file =
            ParsedLoops::parse(loops.to_json().unwrap().as_bytes(), "l.json".as_ref()).unwrap();
        let free = verify::verify(&mesh, &file).unwrap();
        assert!(free.passed, "{name}: {:?}", free.problems);
        let store = Store::bounded(TINY, None).unwrap();
        let bounded = verify::verify_in(&read_mesh_in(&path, &store).unwrap(), &file, &store);
        assert!(store.stats().spilled > 0, "{name}");
        assert_eq!(store.stats().fallbacks, 0, "{name}");
        assert_eq!(free, bounded.unwrap(), "{name}");
    }
}
