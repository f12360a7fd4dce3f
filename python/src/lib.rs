//! `hantun._hantun`: the native half of the Python package. The public API is the Python
//! module `hantun` (python/hantun/__init__.py), which checks and converts its arguments,
//! calls these functions and builds result objects from the JSON they return. Results go
//! through the `hantun-loops/1` JSON so that `to_json()` is exactly what the command line
//! writes, and the Python objects are made from the same document.

use std::path::{Path, PathBuf};

use hantun::input::{self, Format};
use hantun::pipeline::LoopOptions;
use hantun::progress::Silent;
use hantun::run::{self, SelfIntersections};
use hantun::schema::{LoopsFile, ParsedLoops};
use hantun::storage::Store;
use hantun::tighten::{TightenMode, TightenOptions};
use hantun::topology::{self, holes::HolePolicy};
use hantun::{Error, Mesh};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyBytes;

/// Raises the Python exception of `hantun.errors` that stands for this kind of library
/// error, with the message the command line prints.
fn raise(py: Python<'_>, e: Error) -> PyErr {
    let class = match &e {
        Error::Input(_) => "InputError",
        Error::Open { .. } => "OpenError",
        Error::Options(_) => "OptionsError",
        Error::Write { .. } => "WriteError",
        Error::Loops { .. } => "LoopsError",
        Error::Unverifiable(_) => "UnverifiableError",
        Error::Internal(_) => "InternalError",
        Error::Forms(_) => "InternalError",
        Error::SelfIntersecting { .. } => "SelfIntersectingError",
        Error::WorkDir { .. } => "WorkDirError",
        // A kind newer than this mapping: bad input stays a ValueError, as the command
        // line's exit 2 says it is.
        e if e.is_bad_input() => "InputError",
        _ => "HantunError",
    };
    let message = e.to_string();
    match py
        .import("hantun.errors")
        .and_then(|m| m.getattr(class))
        .and_then(|c| c.call1((message.clone(),)))
    {
        Ok(instance) => PyErr::from_value(instance),
        // The package's own module is missing (a broken install): still the message.
        Err(_) => PyValueError::new_err(message),
    }
}

/// A mesh given as the raw bytes of a float64 (n, 3) and an int64 (m, 3) array (native byte
/// order, C order), checked as a reader checks a file: `name` stands for the file in
/// messages.
fn mesh_from_arrays(
    vertices: &[u8],
    faces: &[u8],
    name: &Path,
    store: &Store,
) -> Result<Mesh, Error> {
    let bad = |element: &str, i: usize, reason: String| {
        Error::input(
            name,
            hantun::error::Element::at(element, i as u64),
            hantun::error::Position::Unknown,
            reason,
        )
    };
    if vertices.len() % 24 != 0 || faces.len() % 24 != 0 {
        return Err(Error::Internal("array bytes are not whole rows".into()));
    }
    let n = vertices.len() / 24;
    let m = faces.len() / 24;
    if n > u32::MAX as usize {
        return Err(Error::input(
            name,
            hantun::error::Element::named("vertex"),
            hantun::error::Position::Unknown,
            format!(
                "{n} vertices are more than {} (vertex ids are 32-bit)",
                u32::MAX
            ),
        ));
    }
    let mut positions = store.with_capacity::<[f64; 3]>(n);
    for (i, row) in vertices.chunks_exact(24).enumerate() {
        let p: [f64; 3] = std::array::from_fn(|c| {
            f64::from_ne_bytes(row[8 * c..8 * c + 8].try_into().expect("8 bytes"))
        });
        if !p.iter().all(|c| c.is_finite()) {
            return Err(bad(
                "vertex",
                i,
                format!("coordinate is not a finite number: {p:?}"),
            ));
        }
        positions.push(p);
    }
    let mut triangles = store.with_capacity::<[u32; 3]>(m);
    for (i, row) in faces.chunks_exact(24).enumerate() {
        let mut t = [0u32; 3];
        for (c, slot) in t.iter_mut().enumerate() {
            let v = i64::from_ne_bytes(row[8 * c..8 * c + 8].try_into().expect("8 bytes"));
            if v < 0 || v as u64 >= n as u64 {
                return Err(bad(
                    "face",
                    i,
                    format!("corner index {v} is out of range (the mesh has {n} vertices)"),
                ));
            }
            *slot = v as u32;
        }
        triangles.push(t);
    }
    Ok(Mesh {
        positions,
        triangles,
        polygons: m as u64,
    })
}

fn format_of(format: Option<&str>) -> Result<Option<Format>, Error> {
    Ok(match format {
        None => None,
        Some("ply") => Some(Format::Ply),
        Some("off") => Some(Format::Off),
        Some("obj") => Some(Format::Obj),
        Some("stl") => Some(Format::Stl),
        Some(f) => {
            return Err(Error::Options(format!(
                "format `{f}`: expected one of ply, off, obj, stl"
            )))
        }
    })
}

/// The options of `hantun loops` ([`run::Options`]), as the Python layer passes them.
#[allow(clippy::too_many_arguments)]
fn run_options(
    format: Option<Format>,
    direction: Option<[f64; 3]>,
    threads: Option<usize>,
    tighten: &str,
    max_rounds: u32,
    holes: &str,
    weld: bool,
    self_intersections: &str,
    memory_budget: Option<&str>,
    work_dir: Option<PathBuf>,
) -> Result<run::Options, Error> {
    let mode = match tighten {
        "fast" => Some(TightenMode::Fast),
        "exhaustive" => Some(TightenMode::Exhaustive),
        "none" => None,
        t => {
            return Err(Error::Options(format!(
                "tighten `{t}`: expected fast, exhaustive or none"
            )))
        }
    };
    let holes = match holes {
        "seal" => HolePolicy::Seal,
        "error" => HolePolicy::Error,
        h => {
            return Err(Error::Options(format!(
                "holes `{h}`: expected seal or error"
            )))
        }
    };
    let self_intersections = match self_intersections {
        "warn" => SelfIntersections::Warn,
        "error" => SelfIntersections::Error,
        "ignore" => SelfIntersections::Ignore,
        s => {
            return Err(Error::Options(format!(
                "self_intersections `{s}`: expected warn, error or ignore"
            )))
        }
    };
    if threads == Some(0) {
        return Err(Error::Options("threads must be at least 1".into()));
    }
    let memory_budget = match memory_budget {
        Some(s) => Some(
            hantun::storage::budget::parse_size(s)
                .map_err(|e| Error::Options(format!("memory_budget: {e}")))?,
        ),
        None => None,
    };
    Ok(run::Options {
        format,
        loops: LoopOptions {
            direction,
            tighten: mode.map(|mode| TightenOptions {
                max_rounds,
                mode,
                ..Default::default()
            }),
            holes,
        },
        weld,
        self_intersections,
        memory_budget,
        work_dir,
        threads,
    })
}

/// The library's run ([`run::Prepared::find_loops`]) and one warning the command line has no
/// need of: a work directory that could not take an array is an error there, but here it is
/// reported and the array kept in memory.
fn compute(
    prepared: run::Prepared,
    options: &run::Options,
    store: &Store,
) -> Result<LoopsFile, Error> {
    let mut result = prepared.find_loops(options, &Silent, false)?.loops;
    if store.stats().fallbacks > 0 {
        result.warnings.push(format!(
            "{} arrays could not be spilled to the work directory and stayed in memory",
            store.stats().fallbacks
        ));
    }
    Ok(result)
}

/// The loops of a mesh given as arrays; returns the `hantun-loops/1` JSON.
#[pyfunction]
#[pyo3(signature = (vertices, faces, name, direction, threads, tighten, max_rounds, holes, weld, self_intersections, memory_budget, work_dir))]
#[allow(clippy::too_many_arguments)]
fn loops_arrays(
    py: Python<'_>,
    vertices: &Bound<'_, PyBytes>,
    faces: &Bound<'_, PyBytes>,
    name: PathBuf,
    direction: Option<[f64; 3]>,
    threads: Option<usize>,
    tighten: &str,
    max_rounds: u32,
    holes: &str,
    weld: bool,
    self_intersections: &str,
    memory_budget: Option<&str>,
    work_dir: Option<PathBuf>,
) -> PyResult<String> {
    let (v, f) = (vertices.as_bytes(), faces.as_bytes());
    let work = || -> Result<String, Error> {
        let options = run_options(
            None,
            direction,
            threads,
            tighten,
            max_rounds,
            holes,
            weld,
            self_intersections,
            memory_budget,
            work_dir,
        )?;
        let store = options.store()?;
        options.in_pool(|| {
            let mesh = mesh_from_arrays(v, f, &name, &store)?;
            let prepared = run::prepare(mesh.into(), Vec::new(), &name, &options)?;
            compute(prepared, &options, &store)?.to_json()
        })
    };
    py.detach(work).map_err(|e| raise(py, e))
}

/// The loops of a mesh file; returns the `hantun-loops/1` JSON.
#[pyfunction]
#[pyo3(signature = (path, format, direction, threads, tighten, max_rounds, holes, weld, self_intersections, memory_budget, work_dir))]
#[allow(clippy::too_many_arguments)]
fn loops_file(
    py: Python<'_>,
    path: PathBuf,
    format: Option<&str>,
    direction: Option<[f64; 3]>,
    threads: Option<usize>,
    tighten: &str,
    max_rounds: u32,
    holes: &str,
    weld: bool,
    self_intersections: &str,
    memory_budget: Option<&str>,
    work_dir: Option<PathBuf>,
) -> PyResult<String> {
    let work = || -> Result<String, Error> {
        let options = run_options(
            format_of(format)?,
            direction,
            threads,
            tighten,
            max_rounds,
            holes,
            weld,
            self_intersections,
            memory_budget,
            work_dir,
        )?;
        let store = options.store()?;
        options.in_pool(|| {
            let prepared = run::read(&path, &options, &store, &Silent)?;
            compute(prepared, &options, &store)?.to_json()
        })
    };
    py.detach(work).map_err(|e| raise(py, e))
}

/// Reads a mesh from a file or from arrays, in memory (what `info` and `verify` do).
fn load(
    path: Option<&Path>,
    arrays: Option<(&[u8], &[u8])>,
    name: &Path,
    format: Option<&str>,
    store: &Store,
) -> Result<Mesh, Error> {
    match (path, arrays) {
        (Some(p), _) => Ok(input::read(p, format_of(format)?, store)?.0),
        (None, Some((v, f))) => mesh_from_arrays(v, f, name, store),
        (None, None) => Err(Error::Options("give a mesh: a path or arrays".into())),
    }
}

/// `hantun info --json` of a file or of arrays.
#[pyfunction]
#[pyo3(signature = (path, vertices, faces, name, format, intersections))]
fn info(
    py: Python<'_>,
    path: Option<PathBuf>,
    vertices: Option<&Bound<'_, PyBytes>>,
    faces: Option<&Bound<'_, PyBytes>>,
    name: PathBuf,
    format: Option<&str>,
    intersections: bool,
) -> PyResult<String> {
    let arrays = vertices
        .zip(faces)
        .map(|(v, f)| (v.as_bytes(), f.as_bytes()));
    let work = || -> Result<String, Error> {
        let mesh = load(path.as_deref(), arrays, &name, format, &Store::in_memory())?;
        let mut report = topology::analyze(&mesh);
        if intersections {
            report.self_intersections = Some(topology::intersect::self_intersections(&mesh));
        }
        let mut s = serde_json::to_string_pretty(&report)
            .map_err(|e| Error::Internal(format!("JSON encoding: {e}")))?;
        s.push('\n');
        Ok(s)
    };
    py.detach(work).map_err(|e| raise(py, e))
}

/// `hantun verify --json` of a mesh (file or arrays) and a loops document: the JSON text
/// `loops_json` (`loops_name` names it in messages), or the file `loops_name`.
#[pyfunction]
#[pyo3(signature = (path, vertices, faces, name, format, loops_json, loops_name, weld))]
#[allow(clippy::too_many_arguments)]
fn verify(
    py: Python<'_>,
    path: Option<PathBuf>,
    vertices: Option<&Bound<'_, PyBytes>>,
    faces: Option<&Bound<'_, PyBytes>>,
    name: PathBuf,
    format: Option<&str>,
    loops_json: Option<&str>,
    loops_name: PathBuf,
    weld: bool,
) -> PyResult<String> {
    let arrays = vertices
        .zip(faces)
        .map(|(v, f)| (v.as_bytes(), f.as_bytes()));
    let work = || -> Result<String, Error> {
        let file = match loops_json {
            Some(text) => ParsedLoops::parse(text.as_bytes(), &loops_name)?,
            None => ParsedLoops::read(&loops_name)?,
        };
        let mut mesh = load(path.as_deref(), arrays, &name, format, &Store::in_memory())?;
        if weld {
            topology::weld(&mut mesh);
        }
        let report = hantun::verify::verify(&mesh, &file)?;
        let mut s = serde_json::to_string_pretty(&report)
            .map_err(|e| Error::Internal(format!("JSON encoding: {e}")))?;
        s.push('\n');
        Ok(s)
    };
    py.detach(work).map_err(|e| raise(py, e))
}

/// The native module.
#[pymodule]
fn _hantun(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(loops_arrays, m)?)?;
    m.add_function(wrap_pyfunction!(loops_file, m)?)?;
    m.add_function(wrap_pyfunction!(info, m)?)?;
    m.add_function(wrap_pyfunction!(verify, m)?)?;
    m.add("FORMAT", hantun::schema::FORMAT)?;
    m.add("VERSION", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
