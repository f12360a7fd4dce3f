//! Phases of a run, as they happen: for progress bars and per-phase statistics.
//!
//! The library reports; it never prints. [`crate::pipeline::find_loops_observed`] calls an
//! [`Observer`] when a phase starts (with the amount of work it will do, when known) and as
//! work is done; the command-line tool turns that into progress bars on a terminal and into
//! the `--stats` figures. Calls are cheap and come from any thread, in batches, never per
//! vertex.

/// The phases of the loop computation, in the order they run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Phase {
    /// Decoding the input file (reported by the caller that reads it).
    Read,
    /// Components, validation, height order and rotation system.
    Surface,
    /// Step 1: the Reeb graph sweep.
    Reeb,
    /// Steps 2 and 3: the cycle basis and the second sweep that lifts it.
    Lift,
    /// Steps 4 and 5: linking numbers and the choice of handles and tunnels.
    Link,
    /// The annotations of tightening (tree-cotree).
    Annotate,
    /// Step 6: tightening, both families.
    Tighten,
    /// Writing the results (reported by the caller that writes them).
    Write,
}

impl Phase {
    /// A short lower-case name, as `--stats` prints it.
    pub fn name(self) -> &'static str {
        match self {
            Phase::Read => "read",
            Phase::Surface => "surface",
            Phase::Reeb => "reeb",
            Phase::Lift => "lift",
            Phase::Link => "link",
            Phase::Annotate => "annotate",
            Phase::Tighten => "tighten",
            Phase::Write => "write",
        }
    }

    /// The unit of the phase's work, for a progress bar.
    pub fn unit(self) -> &'static str {
        match self {
            Phase::Read | Phase::Surface | Phase::Reeb | Phase::Lift => "triangles",
            Phase::Link => "loops",
            Phase::Annotate => "faces",
            Phase::Tighten => "trees",
            Phase::Write => "bytes",
        }
    }
}

/// Receives the phases of a run. Every method has an empty default.
pub trait Observer: Sync {
    /// `phase` starts, with `work` units to do (0 when unknown); ends the previous phase.
    fn begin(&self, phase: Phase, work: u64) {
        let _ = (phase, work);
    }
    /// `units` more units of the current phase are done.
    fn advance(&self, units: u64) {
        let _ = units;
    }
    /// More work turned up in the current phase (tightening learns its rounds as it goes).
    fn add_work(&self, units: u64) {
        let _ = units;
    }
}

/// An observer that ignores everything.
#[derive(Debug, Clone, Copy, Default)]
pub struct Silent;

impl Observer for Silent {}
