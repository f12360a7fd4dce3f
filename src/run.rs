//! `hantun loops` as library calls: every policy the command line offers, in one [`Options`],
//! and the steps it takes between reading the mesh and writing the loops file.
//!
//! [`crate::pipeline`] computes the loops of a mesh; around it, `hantun loops` reads the file
//! within a memory budget, optionally welds the mesh, checks it for self-intersections
//! (warning, refusing or skipping, [`SelfIntersections`]: [`find_self_intersections`]),
//! blames a failure of the linking forms on them ([`blame_self_intersections`]), and gathers the warnings of each step into the loops file. Those steps
//! live here, so that the command line, the Python binding and any other caller of the
//! library take the same ones in the same order and write the same document, warnings
//! included. The callers only parse their options into an [`Options`] and present the
//! result.
//!
//! In order: [`Options::store`] and [`Options::in_pool`] set up the run; [`read`] (a file)
//! or [`prepare`] (a mesh already in memory) read, weld and check the mesh into a
//! [`Prepared`], whose warning a caller can show at once; [`Prepared::find_loops`] runs the
//! pipeline. [`loops_of_file`] does all of it.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::input::{self, Format};
use crate::mesh::{CompactMesh, Mesh};
use crate::pipeline::{self, LoopOptions};
use crate::progress::{Observer, Phase};
use crate::schema::LoopsFile;
use crate::storage::{budget, Store};
use crate::topology;

/// Every policy of `hantun loops`: what to read, how to compute, within what resources.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Options {
    /// The mesh's format; `None` tells it from the file (its first bytes, then its name).
    pub format: Option<Format>,
    /// The height direction, tightening (Step 6) and what to do with holes.
    pub loops: LoopOptions,
    /// Merge vertices at identical positions before anything else (reported as a warning).
    pub weld: bool,
    /// What to do when triangles of the mesh intersect each other.
    pub self_intersections: SelfIntersections,
    /// The memory budget in bytes; `None` for [`budget::default_budget`] (half the
    /// available memory, within the data limit), which is no bound where that is unknown.
    pub memory_budget: Option<u64>,
    /// The directory of spill files; `None` for the system's temporary directory.
    pub work_dir: Option<PathBuf>,
    /// Worker threads; `None` for rayon's global pool. The result is the same for any count.
    pub threads: Option<usize>,
}

impl Options {
    /// The budget the run keeps to: [`Options::memory_budget`], or the default.
    pub fn budget(&self) -> Option<u64> {
        self.memory_budget.or_else(budget::default_budget)
    }

    /// The store of the run's arrays: bounded by [`Options::budget`], spilling into the work
    /// directory, or on the heap when there is no budget.
    ///
    /// # Errors
    /// [`Error::WorkDir`] when the work directory cannot hold spill files.
    pub fn store(&self) -> Result<Store> {
        match self.budget() {
            Some(b) => Store::bounded(b, self.work_dir.as_deref()),
            None => Ok(Store::in_memory()),
        }
    }

    /// Runs `f` on a pool of [`Options::threads`] workers, or on rayon's global pool.
    ///
    /// # Errors
    /// [`Error::Options`] for zero threads, [`Error::Internal`] when the pool cannot be
    /// made; otherwise `f`'s result.
    pub fn in_pool<T: Send>(&self, f: impl FnOnce() -> Result<T> + Send) -> Result<T> {
        match self.threads {
            Some(0) => Err(Error::Options("threads must be at least 1".into())),
            Some(n) => rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map_err(|e| Error::Internal(format!("thread pool: {e}")))?
                .install(f),
            None => f(),
        }
    }
}

/// What to do when the mesh's triangles intersect each other ([`find_self_intersections`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SelfIntersections {
    /// Go on, with a warning for the loops file.
    #[default]
    Warn,
    /// Refuse the mesh with an input error.
    Error,
    /// Do not look.
    Ignore,
}

/// What [`find_self_intersections`] found: enough to warn, and to blame the input when the
/// linking forms fail later ([`blame_self_intersections`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SelfIntersectionFound {
    /// The number of intersecting pairs of triangles.
    pub pairs: u64,
    /// The first pair (`first[0] < first[1]`).
    pub first: [u64; 2],
    /// What the pair's indices count: `face` (a pure triangle mesh) or `triangle`.
    pub what: &'static str,
    /// The warning for the loops file, naming `path`, the first pair and the count.
    pub warning: String,
}

/// The self-intersection check of `hantun loops`, before anything is computed (the pipeline
/// does not look: a mesh that intersects itself is still a surface to it):
/// `Ok(Some(found))` when the mesh intersects itself and the policy is `Warn`.
///
/// # Errors
/// Under [`SelfIntersections::Error`], an input error naming the first pair.
pub fn find_self_intersections(
    path: &Path,
    mesh: &CompactMesh,
    policy: SelfIntersections,
) -> Result<Option<SelfIntersectionFound>> {
    if policy == SelfIntersections::Ignore {
        return Ok(None);
    }
    let x = topology::intersect::self_intersections_of(
        mesh.positions.points(),
        &mesh.triangles,
        mesh.positions.store(),
    );
    let (Some([a, b]), Some(shared)) = (x.first_pair, x.first_pair_shared_vertices) else {
        return Ok(None);
    };
    let what = if mesh.polygons != mesh.triangles.len() as u64 {
        "triangle"
    } else {
        "face"
    };
    let reason = format!(
        "intersects {what} {b} ({}): the surface is not embedded, so its handle and tunnel loops are not defined ({} intersecting pairs of triangles in all)",
        topology::intersect::describe_shared(shared),
        x.pairs
    );
    if policy == SelfIntersections::Error {
        return Err(Error::input(
            path,
            crate::error::Element::at(what, a as u64),
            crate::error::Position::Unknown,
            format!("{reason}; --self-intersections warn goes on anyway"),
        ));
    }
    Ok(Some(SelfIntersectionFound {
        pairs: x.pairs,
        first: [a as u64, b as u64],
        what,
        warning: format!("{}: {what} {a} {reason}", path.display()),
    }))
}

/// The input's fault, not ours, when the linking forms fail ([`Error::Forms`]) on a mesh that
/// intersects itself: [`Error::SelfIntersecting`] (bad input). Unchecked (`Ignore`), the
/// message says how to check; every other error is returned as it is.
pub fn blame_self_intersections(
    e: Error,
    path: &Path,
    found: Option<&SelfIntersectionFound>,
    policy: SelfIntersections,
) -> Error {
    match (e, found) {
        (Error::Forms(detail), Some(x)) => Error::SelfIntersecting {
            path: path.to_path_buf(),
            pairs: x.pairs,
            first: x.first,
            what: x.what,
            detail,
        },
        (Error::Forms(detail), None) if policy == SelfIntersections::Ignore => {
            Error::Forms(format!(
                "{detail} (the mesh was not checked for self-intersections, which cause this: `hantun info {}` checks it)",
                path.display()
            ))
        }
        (e, _) => e,
    }
}

/// A mesh read, welded and checked for self-intersections, ready for the pipeline.
#[derive(Debug)]
pub struct Prepared {
    path: PathBuf,
    mesh: CompactMesh,
    notes: Vec<String>,
    welded: u64,
    intersecting: Option<SelfIntersectionFound>,
    policy: SelfIntersections,
}

/// What [`Prepared::find_loops`] found.
#[derive(Debug)]
pub struct Found {
    /// The loops file, every warning of the run in it: the self-intersections first, then
    /// the reader's notes, the weld, and the pipeline's own.
    pub loops: LoopsFile,
    /// The input mesh, when it was asked to be kept (to draw views over it).
    pub mesh: Option<Mesh>,
}

/// Reads the mesh at `path` into `store` (phase [`Phase::Read`]) and [`prepare`]s it. Float
/// coordinates are read in single precision (exactly), which the Reeb stage reads faster and
/// holds in half the memory; what needs double precision widens them.
///
/// # Errors
/// The reader's errors; an input error for a mesh without triangles
/// ([`input::require_faces`]); [`Error::Options`] for an explicit budget below the
/// mesh's minimum ([`budget::require_minimum`]); [`Error::WorkDir`] when a spill file could not be had;
/// [`prepare`]'s errors.
pub fn read(
    path: &Path,
    options: &Options,
    store: &Store,
    observer: &dyn Observer,
) -> Result<Prepared> {
    observer.begin(Phase::Read, 0);
    require_budget_by_header(path, options)?;
    let (mesh, report) = input::read_compact(path, options.format, store)?;
    store.check()?;
    input::require_faces(
        path,
        mesh.vertex_count(),
        mesh.triangles.len(),
        mesh.polygons,
    )?;
    // A budget given below the mesh's minimum would cost without bound.
    if let Some(b) = options.memory_budget {
        let (v, f) = (mesh.vertex_count() as u64, mesh.triangles.len() as u64);
        budget::require_minimum(b, v, f)?;
    }
    prepare(mesh, report.notes, path, options)
}

/// Refuses [`Options::memory_budget`] when it is below the minimum that the counts in the
/// header of the mesh in `path` call for ([`input::header_counts`]), before the file is read:
/// a read of a huge mesh takes a while. The exact counts are checked again after the read.
///
/// # Errors
/// [`Error::Options`] naming the budget and the minimum.
pub fn require_budget_by_header(path: &Path, options: &Options) -> Result<()> {
    if let (Some(b), Some((v, f))) = (
        options.memory_budget,
        input::header_counts(path, options.format),
    ) {
        budget::require_minimum(b, v, f)?;
    }
    Ok(())
}

/// Welds `mesh` (under [`Options::weld`]) and checks it for self-intersections, before
/// anything is computed. `notes` are the reader's, for the loops file; `path` names the
/// input in messages.
///
/// # Errors
/// Under [`SelfIntersections::Error`], an input error naming the first intersecting pair.
pub fn prepare(
    mut mesh: CompactMesh,
    notes: Vec<String>,
    path: &Path,
    options: &Options,
) -> Result<Prepared> {
    let welded = if options.weld {
        let mut wide = mesh.into_mesh();
        let welded = topology::weld(&mut wide);
        mesh = wide.into();
        welded
    } else {
        0
    };
    let policy = options.self_intersections;
    let intersecting = find_self_intersections(path, &mesh, policy)?;
    Ok(Prepared {
        path: path.to_path_buf(),
        mesh,
        notes,
        welded,
        intersecting,
        policy,
    })
}

impl Prepared {
    /// The self-intersections found under [`SelfIntersections::Warn`]: their warning is the
    /// loops file's first, and a caller may show it before the long part of the run.
    pub fn self_intersections(&self) -> Option<&SelfIntersectionFound> {
        self.intersecting.as_ref()
    }

    /// Finds the loops ([`pipeline::find_loops_owned`]), reporting the phases to
    /// `observer`, and gathers the warnings of every step into the loops file. With
    /// `keep_mesh`, the input mesh is kept to the end and returned (at the cost of its
    /// memory during the run); otherwise it is dropped once the surfaces are extracted.
    ///
    /// # Errors
    /// As [`pipeline::find_loops`]; a failure of the linking forms on a mesh that
    /// intersects itself is [`Error::SelfIntersecting`] (the input's fault).
    pub fn find_loops(
        self,
        options: &Options,
        observer: &dyn Observer,
        keep_mesh: bool,
    ) -> Result<Found> {
        let path = self.path.as_path();
        let blame = |e| blame_self_intersections(e, path, self.intersecting.as_ref(), self.policy);
        let (mut loops, mesh) = if keep_mesh {
            let mesh = self.mesh.into_mesh();
            let loops = pipeline::find_loops_observed(&mesh, path, &options.loops, observer)
                .map_err(blame)?;
            (loops, Some(mesh))
        } else {
            let loops = pipeline::find_loops_owned(self.mesh, path, &options.loops, observer)
                .map_err(blame)?;
            (loops, None)
        };
        if self.welded > 0 {
            loops.warnings.insert(
                0,
                format!(
                    "--weld merged {} vertices at the positions of earlier vertices",
                    self.welded
                ),
            );
        }
        for (i, note) in self.notes.into_iter().enumerate() {
            loops.warnings.insert(i, note);
        }
        if let Some(x) = self.intersecting {
            loops.warnings.insert(0, x.warning);
        }
        Ok(Found { loops, mesh })
    }
}

/// `hantun loops` without its views: the loops file of the mesh at `path`, within
/// [`Options::memory_budget`] and on [`Options::threads`] workers.
///
/// # Errors
/// As [`read`] and [`Prepared::find_loops`]; [`Error::WorkDir`] when the work directory
/// could not hold what was spilled.
pub fn loops_of_file(path: &Path, options: &Options, observer: &dyn Observer) -> Result<LoopsFile> {
    let store = options.store()?;
    options.in_pool(|| {
        let found = read(path, options, &store, observer)?.find_loops(options, observer, false)?;
        store.check()?;
        Ok(found.loops)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::Silent;

    fn torus() -> Mesh {
        let shape = hantun_gen::torus(&hantun_gen::TorusParams::default());
        Mesh {
            positions: shape.positions.into(),
            triangles: shape.faces.into(),
            polygons: 0,
        }
    }

    #[test]
    fn prepared_loops_are_the_pipelines_whether_the_mesh_is_kept_or_not() {
        let path = Path::new("torus.ply");
        let options = Options::default();
        let direct = pipeline::find_loops(&torus(), path, &options.loops).unwrap();
        for keep in [false, true] {
            let found = prepare(torus().into(), Vec::new(), path, &options)
                .unwrap()
                .find_loops(&options, &Silent, keep)
                .unwrap();
            assert_eq!(found.loops.to_json().unwrap(), direct.to_json().unwrap());
            assert_eq!(found.mesh.is_some(), keep);
        }
    }

    #[test]
    fn weld_and_notes_are_warned_in_order() {
        // A copy of vertex 0 that face 0 uses instead: welding merges it back.
        let mut mesh = torus();
        let p = mesh.positions[0];
        mesh.positions.push(p);
        let copy = (mesh.positions.len() - 1) as u32;
        let face = mesh.triangles.iter().position(|t| t.contains(&0)).unwrap();
        for v in mesh.triangles[face].iter_mut().filter(|v| **v == 0) {
            *v = copy;
        }
        let options = Options {
            weld: true,
            ..Options::default()
        };
        let found = prepare(
            mesh.into(),
            vec!["a note".into()],
            "t.ply".as_ref(),
            &options,
        )
        .unwrap()
        .find_loops(&options, &Silent, false)
        .unwrap();
        assert_eq!(found.loops.warnings[0], "a note");
        assert!(
            found.loops.warnings[1].starts_with("--weld merged 1 vertices"),
            "{:?}",
            found.loops.warnings
        );
        assert_eq!(found.loops.handles.len(), 1);
    }

    #[test]
    fn zero_threads_is_an_options_error() {
        let options = Options {
            threads: Some(0),
            ..Options::default()
        };
        assert!(matches!(options.in_pool(|| Ok(())), Err(Error::Options(_))));
    }
}
