//! The subcommands: each turns parsed options into library calls and prints the result.

pub mod verify;

use std::io::{self, Write};
use std::path::Path;

use hantun::topology::{self, MeshInfo};
use hantun::{input, Error};

/// Why a subcommand stopped.
pub enum Failure {
    /// A library error, with its own exit code.
    Lib(Error),
    /// Stdout was closed by the reader (`| head`): not a failure.
    BrokenPipe,
    /// `hantun verify` read and checked the loops, and they did not pass (exit 3).
    VerificationFailed,
}

impl From<Error> for Failure {
    fn from(e: Error) -> Self {
        Failure::Lib(e)
    }
}

pub(crate) fn stdout_failure(e: io::Error) -> Failure {
    if e.kind() == io::ErrorKind::BrokenPipe {
        Failure::BrokenPipe
    } else {
        Failure::Lib(Error::Write {
            path: "<stdout>".into(),
            source: e,
        })
    }
}

/// `hantun info FILE [--json]`.
pub fn info(file: &Path, json: bool) -> Result<(), Failure> {
    let mesh = input::read_mesh(file)?;
    let info = topology::analyze(&mesh);
    let mut out = io::stdout().lock();
    let text = if json {
        let mut s = serde_json::to_string_pretty(&info)
            .map_err(|e| Failure::Lib(Error::Internal(format!("JSON encoding: {e}"))))?;
        s.push('\n');
        s
    } else {
        human(file, &info)
    };
    out.write_all(text.as_bytes()).map_err(stdout_failure)?;
    out.flush().map_err(stdout_failure)
}

fn yes_no(b: bool) -> &'static str {
    if b {
        "yes"
    } else {
        "no"
    }
}

fn human(file: &Path, i: &MeshInfo) -> String {
    let mut s = String::new();
    let mut line = |k: &str, v: String| s.push_str(&format!("{k:<24}{v}\n"));
    line("file", file.display().to_string());
    line("vertices", i.vertices.to_string());
    line("edges", i.edges.to_string());
    line("faces", i.faces.to_string());
    if i.polygons != i.faces {
        line("polygons in file", i.polygons.to_string());
    }
    line("components", i.components.to_string());
    line("closed", yes_no(i.closed).into());
    line("boundary loops", i.boundary_loops.to_string());
    line(
        "manifold",
        format!(
            "{} ({} non-manifold edges, {} non-manifold vertices)",
            yes_no(i.manifold),
            i.non_manifold_edges,
            i.non_manifold_vertices
        ),
    );
    line(
        "orientable",
        i.orientable
            .map_or("undefined (non-manifold edges)".into(), |o| {
                yes_no(o).into()
            }),
    );
    line(
        "consistently oriented",
        format!(
            "{} ({} inconsistent edges)",
            yes_no(i.consistently_oriented),
            i.inconsistent_edges
        ),
    );
    line("degenerate faces", i.degenerate_faces.to_string());
    line("duplicate faces", i.duplicate_faces.to_string());
    if i.isolated_vertices > 0 {
        line("isolated vertices", i.isolated_vertices.to_string());
    }
    line("euler characteristic", i.euler_characteristic.to_string());
    line(
        "genus",
        i.genus.map_or("undefined".into(), |g| g.to_string()),
    );
    if i.per_component.len() > 1 {
        for c in i.per_component.iter().take(20) {
            line(
                &format!("  component {}", c.component),
                format!(
                    "{} vertices, {} faces, {} boundary loops, genus {}",
                    c.vertices,
                    c.faces,
                    c.boundary_loops,
                    c.genus.map_or("undefined".into(), |g| g.to_string())
                ),
            );
        }
        if i.per_component.len() > 20 {
            line(
                "  ...",
                format!(
                    "{} more components (see --json)",
                    i.per_component.len() - 20
                ),
            );
        }
    }
    s
}
