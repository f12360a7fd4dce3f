//! The `hantun` command line: a thin layer over the library.
//!
//! Exit codes: 0 success, 2 bad input or bad options, 1 internal failure. Results go to
//! stdout (or to files), messages to stderr; it never prompts.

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
    /// orientation, genus.
    Info {
        /// The mesh (PLY or OFF); `-` reads standard input.
        file: PathBuf,
        /// Print the report as JSON on stdout.
        #[arg(long)]
        json: bool,
    },
}

fn main() -> ExitCode {
    let args = match Args::try_parse() {
        Ok(a) => a,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    let result = match args.command {
        Command::Info { file, json } => cli::info(&file, json),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(cli::Failure::BrokenPipe) => ExitCode::SUCCESS,
        Err(cli::Failure::Lib(e)) => {
            let _ = writeln!(std::io::stderr(), "hantun: {e}");
            ExitCode::from(if e.is_bad_input() { 2 } else { 1 })
        }
    }
}
