//! `hantun verify MESH LOOPS [--json]`: prints the library's [`Report`] for people or as
//! JSON.

use std::fmt::Write as _;
use std::io::{self, Write};
use std::path::Path;

use hantun::schema::ParsedLoops;
use hantun::verify::{self, Report};
use hantun::{input, Error};

use super::{stdout_failure, Failure};

/// Reads both files, checks, prints; returns whether every component passed.
pub fn run(
    mesh: &Path,
    loops: &Path,
    json: bool,
    format: Option<super::InputFormat>,
    weld: bool,
) -> Result<bool, Failure> {
    if mesh.as_os_str() == "-" && loops.as_os_str() == "-" {
        return Err(Failure::Lib(Error::Loops {
            path: loops.into(),
            what: "the mesh and the loops cannot both come from standard input".into(),
        }));
    }
    let file = ParsedLoops::read(loops)?;
    let store = hantun::storage::Store::in_memory();
    let (mut m, _) = input::read(mesh, format.map(input::Format::from), &store)?;
    input::require_faces(mesh, m.vertex_count(), m.triangles.len(), m.polygons)?;
    if weld {
        hantun::topology::weld(&mut m);
    }
    let report = verify::verify(&m, &file)?;
    let text = if json {
        let mut s = serde_json::to_string_pretty(&report)
            .map_err(|e| Failure::Lib(Error::Internal(format!("JSON encoding: {e}"))))?;
        s.push('\n');
        s
    } else {
        human(mesh, loops, &report)
    };
    let mut out = io::stdout().lock();
    out.write_all(text.as_bytes()).map_err(stdout_failure)?;
    out.flush().map_err(stdout_failure)?;
    Ok(report.passed)
}

fn human(mesh: &Path, loops: &Path, r: &Report) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{:<12}{}", "mesh", mesh.display());
    let _ = writeln!(s, "{:<12}{}", "loops", loops.display());
    // Components worth a line: those with genus, loops, or no genus at all.
    let shown: Vec<_> = r
        .components
        .iter()
        .filter(|c| c.genus != Some(0) || c.handles.loops + c.tunnels.loops > 0)
        .collect();
    let quiet = r.components.len() - shown.len();
    for c in shown.iter().take(50) {
        let head = format!("component {}", c.component);
        let Some(g) = c.genus else {
            let _ = writeln!(
                s,
                "{head:<16}skipped: not an orientable manifold, genus undefined"
            );
            continue;
        };
        let fam = |name: &str, f: &verify::FamilyReport| {
            format!(
                "{name} {}/{g} of class, rank {}{}",
                f.of_class,
                f.rank,
                if f.loops != f.of_class {
                    format!(" ({} given)", f.loops)
                } else {
                    String::new()
                }
            )
        };
        let sealed = if c.sealed_holes > 0 {
            format!(
                ", {} sealed",
                if c.sealed_holes == 1 {
                    "1 hole".to_string()
                } else {
                    format!("{} holes", c.sealed_holes)
                }
            )
        } else {
            String::new()
        };
        let _ = writeln!(
            s,
            "{head:<16}genus {g}{sealed}: {}; {}: {}",
            fam("handles", &c.handles),
            fam("tunnels", &c.tunnels),
            if c.passed { "ok" } else { "FAILED" }
        );
    }
    if shown.len() > 50 {
        let _ = writeln!(s, "{:<16}{} more (see --json)", "...", shown.len() - 50);
    }
    if quiet > 0 {
        let _ = writeln!(s, "{:<16}{quiet} of genus 0 without loops", "components");
    }
    if !r.loops.is_empty() {
        let _ = writeln!(
            s,
            "\n{:<10}{:>6}{:>11}  {:<9}{:>9}{:>14}  simple",
            "family", "index", "component", "class", "vertices", "length"
        );
        for l in &r.loops {
            let _ = writeln!(
                s,
                "{:<10}{:>6}{:>11}  {:<9}{:>9}{:>14.6}  {}{}",
                l.family.to_string(),
                l.index,
                l.component,
                l.class.to_string(),
                l.vertices,
                l.length,
                if l.simple { "yes" } else { "no" },
                if l.cycles > 1 {
                    format!(" ({} cycles)", l.cycles)
                } else {
                    String::new()
                }
            );
        }
    }
    let _ = writeln!(s);
    for p in &r.problems {
        let _ = writeln!(s, "problem: {p}");
    }
    let _ = writeln!(
        s,
        "result: {}",
        if r.passed {
            "passed".to_string()
        } else {
            format!("FAILED ({} problems)", r.problems.len())
        }
    );
    s
}
