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
    },
    /// Draw the loops on the mesh, shaded on the CPU, in several views around it, as a PNG:
    /// handles orange, tunnels blue, hidden parts faint; a legend gives the counts and the
    /// genus.
    Render(cli::render::RenderArgs),
}

/// Serves every allocation of 256 KiB or more with its own memory map, returned to the kernel
/// when it is freed. glibc's default raises that threshold as large blocks are freed, up to
/// 32 MiB, after which the big buffers of one phase (the linking step's grid, the trees'
/// balls) are carved from arenas that keep their pages: measured on a 1M-triangle lattice,
/// the tightening phase then peaked at 121 MiB resident instead of 93 MiB.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
fn return_freed_memory() {
    // SAFETY: mallopt only sets one of glibc's allocator parameters; it is called first thing
    // in main, before any other thread exists or allocates.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 256 << 10);
    }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
fn return_freed_memory() {}

/// Returns the free pages that glibc's arenas still hold to the kernel; called as each phase
/// of `hantun loops` begins. The blocks below the map threshold that one phase frees (the
/// worker threads' buffers of the linking step's strips and of the trees) stay resident in
/// their arenas, and the next phase allocates in others: measured on the 1M-triangle
/// lattice, the annotation phase then peaked at 53 MiB resident instead of 42 MiB, and
/// tightening at 53 MiB instead of 47 MiB. A trim took 0.01 to 1.5 ms there.
#[cfg(all(target_os = "linux", target_env = "gnu"))]
pub(crate) fn trim_freed_memory() {
    // SAFETY: malloc_trim only releases free memory of glibc's arenas (taking each arena's
    // lock), which is safe to call from any thread at any time.
    unsafe {
        libc::malloc_trim(0);
    }
}

#[cfg(not(all(target_os = "linux", target_env = "gnu")))]
pub(crate) fn trim_freed_memory() {}

fn main() -> ExitCode {
    return_freed_memory();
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
        } => cli::verify::run(&mesh, &loops, json, format, weld).and_then(|passed| {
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
