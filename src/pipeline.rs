//! The whole computation, Steps 1 to 5, over every component of a mesh.
//!
//! Data flows one way: the mesh is split into components ([`crate::topology`]); each closed
//! component is swept ([`crate::reeb`]), its Reeb graph's cycle basis lifted to loops
//! ([`crate::loops`]), and those loops classified by linking numbers
//! ([`crate::loops::classify`]). The result is the loops file ([`crate::schema`]).

use std::path::Path;

use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::loops::{self, classify, walk};
use crate::mesh::{CompactMesh, Mesh};
use crate::progress::{Observer, Phase, Silent};
use crate::reeb::{self, sweep};
use crate::schema::{ComponentReport, HoleReport, InputSummary, Loop, LoopsFile, FORMAT};
use crate::storage::Array;
use crate::tighten::{self, TightenOptions};
use crate::topology::holes::{self, Hole, HolePolicy, Seals};
use crate::topology::{self, surface::Surface};

/// Options of the loop computation.
#[derive(Debug, Clone, PartialEq)]
pub struct LoopOptions {
    /// The height direction; `None` for [`reeb::DEFAULT_DIRECTION`].
    pub direction: Option<[f64; 3]>,
    /// Tighten the loops (Step 6); `None` writes Step 5's loops.
    pub tighten: Option<TightenOptions>,
    /// What to do with a surface that has boundary (holes).
    pub holes: HolePolicy,
}

impl Default for LoopOptions {
    fn default() -> Self {
        LoopOptions {
            direction: None,
            tighten: Some(TightenOptions::default()),
            holes: HolePolicy::Seal,
        }
    }
}

/// The unit height direction for `options`.
///
/// # Errors
/// [`Error::Options`] for a zero or non-finite direction.
pub fn direction(options: &LoopOptions) -> Result<[f64; 3]> {
    let d = options.direction.unwrap_or(reeb::DEFAULT_DIRECTION);
    let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    if !n.is_finite() || n == 0.0 {
        return Err(Error::Options(format!("the direction {d:?} has no length")));
    }
    Ok(d.map(|c| c / n))
}

/// The loops of one component, in local ids, with its report.
struct ComponentLoops {
    report: ComponentReport,
    handles: Vec<Vec<Vec<u32>>>,
    tunnels: Vec<Vec<Vec<u32>>>,
    surface: Surface,
}

/// Finds g handle and g tunnel loops of every closed component of `mesh`.
///
/// `path` names the input in messages and in the result. Components are processed in
/// parallel; the result does not depend on the number of threads.
///
/// # Errors
/// An input error naming the first offending element when a component is not a closed
/// orientable 2-manifold; [`Error::Internal`] when an invariant of the method fails (the
/// Reeb graph's cycle count, the basis); [`Error::Forms`] when the linking forms fail their
/// checks (a bug on an embedded surface, expected on one that intersects itself).
///
/// # Example
/// ```
/// use hantun::pipeline::{find_loops, LoopOptions};
/// let shape = hantun_gen::torus(&hantun_gen::TorusParams::default());
/// let mesh = hantun::Mesh { positions: shape.positions.into(), triangles: shape.faces.into(), polygons: 0 };
/// let loops = find_loops(&mesh, "torus.ply".as_ref(), &LoopOptions::default())?;
/// assert_eq!((loops.handles.len(), loops.tunnels.len()), (1, 1));
/// # Ok::<(), hantun::Error>(())
/// ```
pub fn find_loops(mesh: &Mesh, path: &Path, options: &LoopOptions) -> Result<LoopsFile> {
    find_loops_observed(mesh, path, options, &Silent)
}

/// [`find_loops`], reporting its phases to `observer` (progress bars, `--stats`).
///
/// The arrays of every stage come from the store of `mesh`'s arrays (see
/// [`crate::storage::Store`]): read the mesh with [`crate::input::read_mesh_in`] and a
/// bounded store, and the whole computation stays within that store's budget.
///
/// # Errors
/// As [`find_loops`].
pub fn find_loops_observed(
    mesh: &Mesh,
    path: &Path,
    options: &LoopOptions,
    observer: &dyn Observer,
) -> Result<LoopsFile> {
    let extracted = extract(mesh, path, options, observer)?;
    finish(extracted, path, options, observer)
}

/// [`find_loops_observed`] on a mesh it owns: the mesh is dropped as soon as the surfaces
/// are extracted (they hold their own positions), which saves its positions and
/// triangles, about 48 bytes per vertex, for the rest of the run. Positions that are single
/// precision floats exactly (a PLY of floats) are kept in single precision, which takes 12
/// bytes per vertex off the extraction's peak; the result is the same (see
/// [`crate::mesh::Positions`]). A [`Mesh`] is narrowed first (a pass); a [`CompactMesh`]
/// from [`crate::input::read_compact`] already is.
///
/// # Errors
/// As [`find_loops`].
pub fn find_loops_owned(
    mesh: impl Into<CompactMesh>,
    path: &Path,
    options: &LoopOptions,
    observer: &dyn Observer,
) -> Result<LoopsFile> {
    let mesh: CompactMesh = mesh.into();
    let dir = direction(options)?;
    let (vertices, faces) = (mesh.positions.len() as u64, mesh.triangles.len() as u64);
    observer.begin(Phase::Surface, faces);
    let warnings = degenerate_faces(&mesh.triangles);
    let extracted = match Surface::extract_all_closed_owned(mesh, dir) {
        Ok(surfaces) => {
            observer.advance(faces);
            Extracted {
                dir,
                surfaces,
                warnings,
                vertices,
                faces,
                sealed: None,
            }
        }
        Err(mesh) => extract_general(&mesh, path, options, observer, dir, warnings, true)?,
    };
    finish(extracted, path, options, observer)
}

/// The surfaces of a mesh and what the result needs of the mesh itself.
struct Extracted {
    dir: [f64; 3],
    surfaces: Vec<Surface>,
    warnings: Vec<String>,
    vertices: u64,
    faces: u64,
    sealed: Option<Sealing>,
}

/// What the result needs of the holes' seals: where they are, their rims, the positions of
/// the sealed mesh (to reroute a loop along a rim and measure it) and the holes' reports.
struct Sealing {
    seals: Seals,
    rims: Vec<Hole>,
    positions: Array<[f64; 3]>,
    reports: Vec<HoleReport>,
}

fn extract(
    mesh: &Mesh,
    path: &Path,
    options: &LoopOptions,
    observer: &dyn Observer,
) -> Result<Extracted> {
    let dir = direction(options)?;
    observer.begin(Phase::Surface, mesh.triangles.len() as u64);
    let warnings = degenerate_faces(&mesh.triangles);
    extract_general(mesh, path, options, observer, dir, warnings, false)
}

/// The warning about degenerate faces, if there are any.
fn degenerate_faces(triangles: &[[u32; 3]]) -> Vec<String> {
    let degenerate = triangles
        .iter()
        .filter(|t| t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
        .count();
    if degenerate > 0 {
        vec![format!(
            "{degenerate} degenerate faces (a repeated vertex) were left out"
        )]
    } else {
        Vec::new()
    }
}

/// [`extract`] once the phase has begun: the fast path (unless `fast_failed`: the caller
/// tried it), then (for a mesh that is not closed, manifold and consistently oriented) the
/// general one with its errors and the holes.
fn extract_general(
    mesh: &Mesh,
    path: &Path,
    options: &LoopOptions,
    observer: &dyn Observer,
    dir: [f64; 3],
    mut warnings: Vec<String>,
    fast_failed: bool,
) -> Result<Extracted> {
    // Validate and extract every component first, so that the first bad one is reported
    // before any work is done. A closed mesh passes at once; only a failure pays for the
    // search for holes.
    let mut sealed: Option<Sealing> = None;
    let first = if fast_failed {
        Surface::extract_all_general(mesh, path, dir)
    } else {
        Surface::extract_all(mesh, path, dir)
    };
    let surfaces: Vec<Surface> = match first {
        Ok(s) => s,
        Err(e) if options.holes == HolePolicy::Error => return Err(with_counts(e, mesh)),
        Err(e) => {
            let found = holes::boundary_loops(mesh, path)?;
            if found.is_empty() {
                return Err(with_counts(e, mesh));
            }
            let (m, seals) = holes::seal(mesh, &found);
            let mut s = Surface::extract_all(&m, path, dir).map_err(|e| with_counts(e, mesh))?;
            for x in &mut s {
                x.seals = Some(seals);
            }
            if let Some(w) = unwelded_rims(mesh, &found) {
                warnings.push(w);
            }
            // Components of the input are those of the sealed mesh: a seal joins one rim.
            let labels = topology::components(mesh);
            let reports = found
                .iter()
                .map(|h| HoleReport {
                    component: labels.of_vertex[h.rim[0] as usize],
                    boundary_edges: h.rim.len() as u64,
                    length: walk::length(&mesh.positions, &h.rim),
                    sealed: true,
                })
                .collect();
            sealed = Some(Sealing {
                seals,
                rims: found,
                positions: m.positions,
                reports,
            });
            s
        }
    };
    observer.advance(mesh.triangles.len() as u64);
    Ok(Extracted {
        dir,
        surfaces,
        warnings,
        vertices: mesh.positions.len() as u64,
        faces: mesh.triangles.len() as u64,
        sealed,
    })
}

fn finish(
    extracted: Extracted,
    path: &Path,
    options: &LoopOptions,
    observer: &dyn Observer,
) -> Result<LoopsFile> {
    let Extracted {
        dir,
        surfaces,
        warnings,
        vertices,
        faces,
        sealed,
    } = extracted;
    // One component reports its own phases; several, run in parallel, report as a whole.
    let results: Vec<ComponentLoops> = if surfaces.len() == 1 {
        let s = surfaces.into_iter().next().expect("one surface");
        vec![component_loops(
            0,
            s,
            dir,
            options.tighten.as_ref(),
            observer,
        )?]
    } else {
        observer.begin(Phase::Reeb, faces);
        surfaces
            .into_par_iter()
            .enumerate()
            .map(|(c, s)| {
                let faces = s.face_count() as u64;
                let r = component_loops(c as u32, s, dir, options.tighten.as_ref(), &Silent);
                observer.advance(faces);
                r
            })
            .collect::<Result<_>>()?
    };
    let mut file = LoopsFile {
        format: FORMAT,
        input: InputSummary {
            path: path.display().to_string(),
            vertices,
            faces,
        },
        direction: dir,
        components: Vec::new(),
        handles: Vec::new(),
        tunnels: Vec::new(),
        warnings,
        holes: Vec::new(),
        stats: None,
    };
    if let Some(sealing) = &sealed {
        file.holes = sealing.reports.clone();
    }
    for r in results {
        if r.report.reoriented_faces > 0 {
            file.warnings.push(format!(
                "component {}: {} faces were oriented against their neighbours and were re-oriented",
                r.report.component, r.report.reoriented_faces
            ));
        }
        let mut rerouted = 0usize;
        let mut to_loop = |walks: &Vec<Vec<u32>>| -> Loop {
            let mut length = walks
                .iter()
                .map(|w| walk::length(&r.surface.positions, w))
                .sum();
            let mut cycles: Vec<Vec<u32>> = walks
                .iter()
                .map(|w| w.iter().map(|&v| r.surface.global[v as usize]).collect())
                .collect();
            if let Some(x) = &sealed {
                let mut changed = false;
                for c in &mut cycles {
                    changed |= holes::reroute(c, &x.seals, &x.rims, &x.positions);
                }
                if changed {
                    rerouted += 1;
                    length = cycles.iter().map(|c| walk::length(&x.positions, c)).sum();
                }
            }
            Loop {
                component: r.report.component,
                simple: cycles.len() == 1 && walk::is_simple(&cycles[0]),
                cycles,
                length,
            }
        };
        file.handles.extend(r.handles.iter().map(&mut to_loop));
        file.tunnels.extend(r.tunnels.iter().map(&mut to_loop));
        if rerouted > 0 {
            file.warnings.push(format!(
                "component {}: {rerouted} loops crossed a sealed hole and were rerouted along its rim",
                r.report.component
            ));
        }
        file.components.push(r.report);
    }
    Ok(file)
}

fn component_loops(
    component: u32,
    surface: Surface,
    dir: [f64; 3],
    tighten_options: Option<&TightenOptions>,
    observer: &dyn Observer,
) -> Result<ComponentLoops> {
    let genus = surface.genus();
    let faces = surface.face_count() as u64;
    observer.begin(Phase::Reeb, faces);
    let mut report = ComponentReport {
        component,
        genus,
        vertices: surface.vertex_count() as u64,
        faces,
        reoriented_faces: surface.reoriented_faces,
        reeb_nodes: 0,
        reeb_arcs: 0,
        max_level_set: 0,
        tighten_rounds: 0,
    };
    // Local ids are sweep positions (Surface::extract_all): the sweep walks them in order.
    debug_assert!(reeb::in_sweep_order(&surface, dir));
    let (graph, stats) = sweep::run(&surface);
    observer.advance(faces);
    report.reeb_nodes = graph.nodes.len() as u64;
    report.reeb_arcs = graph.arcs.len() as u64;
    report.max_level_set = stats.max_level_set as u64;
    if graph.cycle_rank() != genus as i64 {
        return Err(Error::Internal(format!(
            "component {component}: the Reeb graph has {} independent cycles, the genus is {genus}",
            graph.cycle_rank()
        )));
    }
    if genus == 0 {
        return Ok(ComponentLoops {
            report,
            handles: Vec::new(),
            tunnels: Vec::new(),
            surface,
        });
    }
    surface.store().check()?;
    observer.begin(Phase::Lift, faces);
    let cycles = loops::cycle_basis(&graph);
    let initial = loops::lift(&surface, &graph, &cycles);
    // Nothing of the mesh's size is kept beyond the surface.
    drop((cycles, graph));
    observer.advance(faces);
    surface.store().check()?;
    observer.begin(Phase::Link, 2 * genus as u64);
    let saddles = initial.saddles;
    let basis: Vec<Vec<u32>> = initial.lifted.into_iter().chain(initial.dual).collect();
    // One linking pass whatever the budget: its grid is cut in strips that follow the
    // store's working memory (`crossings::strip_records`), so a budget costs strips, not
    // pairs of blocks of the basis (whose cost grew with their number, issue 20).
    let max_edges = usize::MAX;
    let classified = classify::classify_bounded(
        surface.positions.points(),
        crate::linking::Faces::Rings {
            starts: &surface.link_start,
            link: &surface.link,
        },
        &basis,
        genus as usize,
        max_edges,
        surface.store(),
    )?;
    drop(basis);
    let mut handles: Vec<Vec<Vec<u32>>> = classified.handles.into_iter().map(|c| c.walks).collect();
    let mut tunnels: Vec<Vec<Vec<u32>>> = classified.tunnels.into_iter().map(|c| c.walks).collect();
    if let Some(options) = tighten_options {
        // Step 6. Round 1 grows trees at the saddles p_i and at each loop's lowest point.
        observer.advance(2 * genus as u64);
        surface.store().check()?;
        observer.begin(Phase::Annotate, faces);
        let ann = tighten::Classes::new(&surface);
        observer.advance(faces);
        surface.store().check()?;
        observer.begin(Phase::Tighten, 0);
        // The lowest point: the smallest sweep position, the local id itself.
        let lowest = |l: &Vec<Vec<u32>>| l.iter().flatten().copied().min();
        let mut seeds = saddles.clone();
        seeds.extend(handles.iter().chain(&tunnels).filter_map(lowest));
        let families = [std::mem::take(&mut handles), std::mem::take(&mut tunnels)];
        let mut t = tighten::tighten_families(&surface, &ann, &families, &seeds, options, observer);
        report.tighten_rounds = t.iter().map(|t| t.rounds).max().unwrap_or(0);
        tunnels = t.pop().expect("two families").loops;
        handles = t.pop().expect("two families").loops;
    }
    Ok(ComponentLoops {
        report,
        handles,
        tunnels,
        surface,
    })
}

/// Adds the mesh's defect counts to a validation error, so that a user sees at once how
/// far the mesh is from a closed surface, not only the first offending element.
fn with_counts(e: Error, mesh: &Mesh) -> Error {
    let Error::Input(mut inner) = e else {
        return e;
    };
    let info = topology::analyze(mesh);
    let mut counts = Vec::new();
    let mut count = |n: u64, one: &str, many: &str| {
        if n > 0 {
            counts.push(format!("{n} {}", if n == 1 { one } else { many }));
        }
    };
    let edge = ("non-manifold edge", "non-manifold edges");
    count(info.non_manifold_edges, edge.0, edge.1);
    let vertex = ("non-manifold vertex", "non-manifold vertices");
    count(info.non_manifold_vertices, vertex.0, vertex.1);
    count(info.boundary_loops, "boundary loop", "boundary loops");
    let inconsistent = (
        "inconsistently oriented edge",
        "inconsistently oriented edges",
    );
    count(info.inconsistent_edges, inconsistent.0, inconsistent.1);
    count(info.duplicate_faces, "duplicate face", "duplicate faces");
    count(info.degenerate_faces, "degenerate face", "degenerate faces");
    if info.components > 1 {
        count(info.components, "component", "components");
    }
    if !counts.is_empty() {
        inner.reason = format!("{}; the mesh has {}", inner.reason, counts.join(", "));
    }
    if let Some((a, b)) = topology::duplicate_position(mesh) {
        inner.reason = format!(
            "{}; vertices {a} and {b} have the same position (--weld merges vertices at identical positions)",
            inner.reason
        );
    }
    Error::Input(inner)
}

/// A warning when a hole's rim has a vertex at the same position as another vertex: the
/// "holes" may be seams of a mesh whose vertices were not merged.
fn unwelded_rims(mesh: &Mesh, found: &[Hole]) -> Option<String> {
    let on_rim: std::collections::HashSet<u32> =
        found.iter().flat_map(|h| h.rim.iter().copied()).collect();
    let (b, a) = topology::duplicate_positions(mesh)
        .into_iter()
        .find(|(d, o)| on_rim.contains(d) || on_rim.contains(o))?;
    Some(format!(
            "the holes' rims have vertices at identical positions (e.g. vertices {a} and {b}): the holes may be seams of an unwelded mesh; --weld merges them"
    ))
}
