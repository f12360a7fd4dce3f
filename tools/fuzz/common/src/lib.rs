//! What every fuzz target checks once the bytes are read.

use std::path::Path;

use hantun::input::{self, Format};
use hantun::pipeline::{find_loops, LoopOptions};

/// Reads `data`; when it reads, analyses it, and when it is small, runs Steps 1 to 5 on it.
/// Errors are expected; only panics (and libFuzzer's hang and memory limits) are failures.
pub fn check(data: &[u8], format: Option<Format>, name: &str) {
    let Ok(mesh) = input::read_bytes(data, Path::new(name), format) else {
        return;
    };
    let _ = hantun::topology::analyze(&mesh);
    if mesh.triangles.len() <= 2000 {
        let options = LoopOptions {
            tighten: None,
            ..LoopOptions::default()
        };
        let _ = find_loops(&mesh, Path::new(name), &options);
    }
}
