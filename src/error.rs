//! The library's error type.
//!
//! Every error that comes from the input says where: the file, the element (`vertex 17`,
//! `face 3`), and the byte offset (binary bodies) or the line (text formats), so that a user
//! can open the file at the right place. Errors that are the caller's fault (bad input, bad
//! options) are kept apart from failures of this library or of the machine, because the
//! command line maps them to different exit codes.

use std::fmt;
use std::io;
use std::path::PathBuf;

/// The result type of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Where in an input file something went wrong.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Position {
    /// A byte offset from the start of the file (binary data).
    Byte(u64),
    /// A 1-based line number (text data and headers).
    Line(u64),
    /// The position is not known (for example, the data ended early).
    Unknown,
}

impl fmt::Display for Position {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Position::Byte(b) => write!(f, "byte {b}"),
            Position::Line(l) => write!(f, "line {l}"),
            Position::Unknown => f.write_str("end of data"),
        }
    }
}

/// An element of the input that an error refers to: `vertex 12`, `face 7`, `header`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Element {
    /// The element's name as the file calls it (`vertex`, `face`, `header`, ...).
    pub name: String,
    /// The 0-based index of the element, when the error is about one record.
    pub index: Option<u64>,
}

impl Element {
    /// An element with an index, e.g. `face 7`.
    pub fn at(name: &str, index: u64) -> Self {
        Element {
            name: name.to_string(),
            index: Some(index),
        }
    }
    /// An element without an index, e.g. `header`.
    pub fn named(name: &str) -> Self {
        Element {
            name: name.to_string(),
            index: None,
        }
    }
}

impl fmt::Display for Element {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.index {
            Some(i) => write!(f, "{} {}", self.name, i),
            None => f.write_str(&self.name),
        }
    }
}

/// A malformed or unsupported input: what, where, and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InputError {
    /// The file as the user named it (`-` for standard input).
    pub path: PathBuf,
    /// The element the problem is in.
    pub element: Element,
    /// Where in the file.
    pub position: Position,
    /// What is wrong, in words.
    pub reason: String,
}

impl fmt::Display for InputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.position {
            Position::Unknown => write!(
                f,
                "{}: {}: {}",
                self.path.display(),
                self.element,
                self.reason
            ),
            p => write!(
                f,
                "{}: {} ({}): {}",
                self.path.display(),
                self.element,
                p,
                self.reason
            ),
        }
    }
}

/// Everything that can go wrong in this library.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The input file is malformed, lies about its sizes, or uses a feature that is not supported.
    #[error("{0}")]
    Input(Box<InputError>),
    /// The input cannot be read: it does not exist, is not readable, or is a directory.
    #[error("{path}: cannot read: {source}")]
    Open {
        /// The file as the user named it.
        path: PathBuf,
        /// The operating system's reason.
        source: io::Error,
    },
    /// An option is out of range (a zero direction, a bad count).
    #[error("invalid option: {0}")]
    Options(String),
    /// An output or work file could not be written.
    #[error("{path}: cannot write: {source}")]
    Write {
        /// The file that could not be written.
        path: PathBuf,
        /// The operating system's reason.
        source: io::Error,
    },
    /// A loops file that cannot be checked: not JSON in the loops format, or a loop that
    /// is not a closed walk on the mesh's edges (`what` names the loop and the reason).
    #[error("{path}: {what}")]
    Loops {
        /// The loops file as the user named it.
        path: PathBuf,
        /// What is wrong, naming the loop (`handles[3]: ...`).
        what: String,
    },
    /// A check that cannot be carried out on this geometry (degenerate or
    /// self-intersecting faces, no enclosed volume): neither a bad input for certain nor a
    /// bug.
    #[error("cannot verify: {0}")]
    Unverifiable(String),
    /// A spill file could not be made or given its space in the work directory: as a rule
    /// its file system is full. An environment failure, not bad input.
    #[error(
        "the work directory {} cannot hold a spill file of {}: {reason} ({} free there); free space there, give another --work-dir, or a larger --memory-budget",
        path.display(), human_bytes(*needed), free.map_or("unknown bytes".to_string(), human_bytes)
    )]
    WorkDir {
        /// The work directory.
        path: PathBuf,
        /// The bytes the file needed.
        needed: u64,
        /// The bytes free on the directory's file system then, when known.
        free: Option<u64>,
        /// The operating system's reason.
        reason: String,
    },
    /// A broken internal invariant: a bug in this library, never the user's fault.
    #[error("internal error (please report): {0}")]
    Internal(String),
    /// The linking and intersection forms of Steps 4 and 5 failed one of their checks (an
    /// identity between the forms, a singular intersection form, a kernel of the wrong
    /// dimension). On an embedded surface that is a bug like [`Error::Internal`]; on a surface
    /// that intersects itself it is expected, since the push-offs cross the surface, and the
    /// command line then reports [`Error::SelfIntersecting`] instead.
    #[error("internal error (please report): {0}")]
    Forms(String),
    /// The input intersects itself and the linking forms failed their checks on it
    /// ([`Error::Forms`]): handle and tunnel loops are defined only for an embedded surface.
    #[error(
        "{}: the surface intersects itself ({pairs} intersecting pairs of triangles; the first: {what}s {} and {}), so the linking forms that tell handles from tunnels fail their checks ({detail}); handle and tunnel loops are defined only for an embedded surface, and `hantun info {}` lists the intersections",
        path.display(), first[0], first[1], path.display()
    )]
    SelfIntersecting {
        /// The mesh as the user named it.
        path: PathBuf,
        /// The number of intersecting pairs of triangles.
        pairs: u64,
        /// The first intersecting pair (`first[0] < first[1]`).
        first: [u64; 2],
        /// What the pair's indices count: `face` (a pure triangle mesh) or `triangle`.
        what: &'static str,
        /// The check that failed.
        detail: String,
    },
}

/// `12345678 bytes (11.8 MiB)`.
fn human_bytes(b: u64) -> String {
    format!("{b} bytes ({:.1} MiB)", b as f64 / (1u64 << 20) as f64)
}

impl Error {
    /// Builds an input error.
    pub fn input(
        path: impl Into<PathBuf>,
        element: Element,
        position: Position,
        reason: impl Into<String>,
    ) -> Self {
        Error::Input(Box::new(InputError {
            path: path.into(),
            element,
            position,
            reason: reason.into(),
        }))
    }

    /// True when the error is the input's or the caller's fault rather than this library's or
    /// the machine's: the command line exits with 2 for these and 1 for the rest.
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            Error::Input(_)
                | Error::Open { .. }
                | Error::Loops { .. }
                | Error::Options(_)
                | Error::SelfIntersecting { .. }
        )
    }
}
