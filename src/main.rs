//! The `hantun` command line: a thin layer over the library.
//!
//! Exit codes: 0 success, 2 bad input or bad options, 1 internal failure, 3 verification
//! failed (`hantun verify` only). Results go to stdout (or to files), messages to stderr; it
//! never prompts.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cli;

/// Find the handle and tunnel loops of closed triangle surfaces.
#[derive(Parser)]
#[command(name = "hantun", version, about, long_about = None)]
struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Validate a mesh and report its topology: components, boundary, manifoldness,
    /// orientation, self-intersections, genus.
    Info {
        /// The mesh (PLY, OFF, OBJ or STL, optionally gzip-compressed); `-` reads standard
        /// input.
        file: PathBuf,
        /// Print the report as JSON on stdout.
        #[arg(long)]
        json: bool,
        /// The mesh's format, when neither its first bytes nor its name tell.
        #[arg(long, value_enum, value_name = "FORMAT")]
        format: Option<cli::InputFormat>,
        /// Skip the search for intersecting triangles (about as costly as the rest of the
        /// report); `self_intersections` is then `null`.
        #[arg(long)]
        no_intersections: bool,
    },
    /// Compute g handle and g tunnel loops of every closed component (the paper's Steps 1
    /// to 6: Reeb graph, lifted and dual loops, linking numbers, tightening) and write them
    /// as a hantun-loops/1 JSON file.
    Loops(cli::LoopsArgs),
    /// Check a loops file against its mesh, independently of the pipeline that wrote it.
    ///
    /// For each component of genus g, the handles must be g loops that are handle loops
    /// (null in the solid, not in the outside) and independent in H1(M; Z2), and likewise
    /// the tunnels. Classes come from the checker's own annotations, push-offs and linking
    /// numbers (Alexander duality), with every linking number checked against the
    /// intersection number on the surface.
    ///
    /// Exit codes: 0 every component passed; 3 verification failed (the loops were read
    /// and checked, and some loop or family is wrong); 2 bad input (unreadable files, a
    /// loop that is not a closed walk on the mesh's edges, an index out of range); 1
    /// internal failure, or geometry the checker cannot decide (degenerate or
    /// self-intersecting faces).
    #[command(
        after_help = "Exit codes: 0 passed, 3 verification failed, 2 bad input, 1 internal failure."
    )]
    Verify {
        /// The mesh (PLY, OFF, OBJ or STL, optionally gzip-compressed); `-` reads standard
        /// input.
        mesh: PathBuf,
        /// The loops file (JSON, `hantun-loops/1`); `-` reads standard input.
        loops: PathBuf,
        /// Print the report as JSON on stdout.
        #[arg(long)]
        json: bool,
        /// The mesh's format, when neither its first bytes nor its name tell.
        #[arg(long, value_enum, value_name = "FORMAT")]
        format: Option<cli::InputFormat>,
        /// Merge vertices at identical positions first, as `hantun loops --weld` did for
        /// these loops.
        #[arg(long)]
        weld: bool,
        /// Bound on the process's anonymous memory, e.g. `128M`, `1G`, as for `hantun
        /// loops`: the checker's tables of the mesh's size beyond 1/4 of it go to
        /// memory-mapped spill files in the work directory (default: half the available
        /// memory, at most 3/4 of the data limit `prlimit --data` sets).
        #[arg(long, value_name = "SIZE", value_parser = hantun::storage::budget::parse_size)]
        memory_budget: Option<u64>,
        /// Directory for spill files (default: the system's temporary directory, `TMPDIR`
        /// or `/tmp`). Spill files have no name: nothing is left in it, even after `kill -9`.
        #[arg(long, value_name = "DIR")]
        work_dir: Option<PathBuf>,
        /// Print time, peak memory and the bytes spilled on stderr (the report is
        /// unchanged).
        #[arg(long)]
        stats: bool,
    },
    /// Draw the loops on the mesh, shaded on the CPU, in several views around it, as a PNG:
    /// handles orange, tunnels blue, hidden parts faint; a legend gives the counts and the
    /// genus.
    Render(cli::render::RenderArgs),
}

fn main() -> ExitCode {
    cli::alloc::return_freed_memory();
    let args = match Args::try_parse() {
        Ok(a) => a,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    let result = match args.command {
        Command::Info {
            file,
            json,
            format,
            no_intersections,
        } => cli::info(&file, json, format, !no_intersections),
        Command::Loops(args) => cli::loops(args),
        Command::Render(args) => cli::render::run(args),
        Command::Verify {
            mesh,
            loops,
            json,
            format,
            weld,
            memory_budget,
            work_dir,
            stats,
        } => cli::verify::run(
            &mesh,
            &loops,
            &cli::verify::VerifyOptions {
                json,
                format,
                weld,
                memory_budget,
                work_dir,
                stats,
            },
        )
        .and_then(|passed| {
            if passed {
                Ok(())
            } else {
                Err(cli::Failure::VerificationFailed)
            }
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(cli::Failure::BrokenPipe) => ExitCode::SUCCESS,
        Err(cli::Failure::VerificationFailed) => ExitCode::from(3),
        Err(cli::Failure::Lib(e)) => {
            let _ = writeln!(std::io::stderr(), "hantun: {e}");
            ExitCode::from(if e.is_bad_input() { 2 } else { 1 })
        }
    }
}
