//! `hantun verify MESH LOOPS [--json] [--memory-budget SIZE] [--work-dir DIR]`: prints the
//! library's [`Report`] for people or as JSON.
//!
//! The mesh and the checker's tables live in one [`Store`], set up as `hantun loops` sets up
//! its own ([`run::Options::store`]): the same budget, default and work directory, and the
//! same refusal of a budget below the mesh's minimum, so that a check fits wherever the
//! run it checks did.

use std::fmt::Write as _;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use hantun::schema::ParsedLoops;
use hantun::storage::{budget, Store};
use hantun::verify::{self, Report};
use hantun::{input, run, Error};

use super::{stdout_failure, Failure};

/// The options of `hantun verify` besides its two files.
pub struct VerifyOptions {
    /// Print the report as JSON.
    pub json: bool,
    /// The mesh's format, when neither its first bytes nor its name tell.
    pub format: Option<super::InputFormat>,
    /// Merge vertices at identical positions first.
    pub weld: bool,
    /// The memory budget in bytes; `None` for the default of `hantun loops`.
    pub memory_budget: Option<u64>,
    /// The directory of spill files; `None` for the system's temporary directory.
    pub work_dir: Option<PathBuf>,
    /// Print time and memory figures on stderr.
    pub stats: bool,
}

/// Reads both files, checks, prints; returns whether every component passed.
pub fn run(mesh: &Path, loops: &Path, o: &VerifyOptions) -> Result<bool, Failure> {
    if mesh.as_os_str() == "-" && loops.as_os_str() == "-" {
        return Err(Failure::Lib(Error::Loops {
            path: loops.into(),
            what: "the mesh and the loops cannot both come from standard input".into(),
        }));
    }
    let start = Instant::now();
    // Samples the anonymous memory (what the budget bounds) for `--stats`.
    let monitor = super::monitor::Monitor::new(false, o.stats);
    let options = run::Options {
        format: o.format.map(input::Format::from),
        weld: o.weld,
        memory_budget: o.memory_budget,
        work_dir: o.work_dir.clone(),
        ..Default::default()
    };
    let store = options.store()?;
    super::exit_on_interrupt();
    let file = ParsedLoops::read(loops)?;
    run::require_budget_by_header(mesh, &options)?;
    let (mut m, _) = input::read(mesh, options.format, &store)?;
    store.check()?;
    input::require_faces(mesh, m.vertex_count(), m.triangles.len(), m.polygons)?;
    // A budget given below the mesh's minimum would cost without bound, as for `loops`.
    if let Some(b) = options.memory_budget {
        budget::require_minimum(b, m.vertex_count() as u64, m.triangles.len() as u64)?;
    }
    if options.weld {
        hantun::topology::weld(&mut m);
    }
    let report = verify::verify_in(&m, &file, &store)?;
    // A spill file that the work directory could not hold ends the check before any report.
    store.check()?;
    let (_, peak_anonymous) = monitor.finish();
    if o.stats {
        print_stats(&store, start, peak_anonymous);
    }
    let text = if o.json {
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

/// The `--stats` line on stderr: time, peak memory, budget and what went to spill files.
fn print_stats(store: &Store, start: Instant, peak_anonymous: u64) {
    let st = store.stats();
    let mib = |b: u64| b as f64 / (1 << 20) as f64;
    let _ = writeln!(
        io::stderr(),
        "hantun: stats: verify {:.3} s, {} threads, peak resident {:.0} MiB, peak anonymous {:.0} MiB, budget {}, heap arrays at most {}, spilled {} (at most {} at once)",
        start.elapsed().as_secs_f64(),
        rayon::current_num_threads(),
        mib(super::monitor::status_bytes("VmHWM:")),
        mib(peak_anonymous),
        store.budget().map_or("none".into(), budget::show_size),
        budget::show_size(st.heap_peak),
        budget::show_size(st.spilled),
        budget::show_size(st.spilled_peak),
    );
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
