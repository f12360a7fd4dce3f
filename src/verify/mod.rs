//! `hantun verify`: an independent check of handle and tunnel loops.
//!
//! Given a mesh and a loops file, it decides for each loop whether it is a handle loop, a
//! tunnel loop, neither, or null-homologous, and whether each family of each component is a
//! basis of the right kind. It trusts nothing of the pipeline: it does not call the Reeb
//! sweep or the pipeline's linking code, and computes its own basis of H1(M), its own
//! orientation, push-offs and linking numbers, so that a bug in the pipeline cannot hide
//! itself by being repeated here.
//!
//! # What it shares, and what it must not
//! It may use what states facts about the input rather than computing the answer: the mesh
//! ([`crate::mesh`], as [`crate::input`] reads it), the loops file's schema
//! ([`crate::schema`]), the mesh analysis of `hantun info` ([`crate::topology::analyze`],
//! [`crate::topology::components`], union-find), the edge annotation
//! ([`crate::annotation`], a tree-cotree computation of its own, which the pipeline uses
//! only for tightening), plain 3-vector arithmetic (the crate's `geometry` module) and the
//! storage layer ([`crate::storage`], where its tables live). It must not use the steps
//! that produce the loops or decide their classes: the Reeb sweep ([`crate::reeb`]), the
//! lifted loops ([`crate::loops`]), the
//! linking engine ([`crate::linking`]: push-offs, crossing counts, linking numbers, Z2
//! algebra), tightening ([`crate::tighten`]) or the pipeline. Its own versions of these are
//! in its submodules (`surface`, `pushoff`, `link`, `geom`).
//!
//! # What is checked
//! Per closed component M of genus g (holes sealed with a vertex at each boundary's
//! centroid, as the pipeline does; I and O are the inside and outside of M alone):
//! 1. Faces are oriented consistently by a breadth-first search over faces and turned
//!    outward by the sign of the enclosed volume.
//! 2. The annotation ([`crate::annotation`]) gives each loop's class in H1(M; Z2) and a basis
//!    `b_1 .. b_2g` of fundamental cycles.
//! 3. Each `b_k` is pushed off into O (`b_k+`) and into I (`b_k-`), and each loop `l` to both
//!    sides, with a certificate that the push-off did not pass through the surface
//!    (`pushoff`).
//! 4. `Lk(l, b_k+)` is computed as `Lk(l-, b_k+)` (pushing `l` inward does not cross `b_k+`),
//!    and `Lk(l, b_k-)` as `Lk(l+, b_k-)`, by exact crossing counts in a projection (`link`).
//! 5. Every pair is checked against the identity `Lk(l, b+) + Lk(l, b-) = l . b` (mod 2),
//!    whose right side, the intersection number on M, is computed combinatorially from
//!    the walk beside `b` on the surface; the intersection form of the basis itself must be
//!    symmetric, zero on the diagonal and invertible.
//! 6. By Alexander duality, `l` is a handle (or null) iff `Lk(l, b_k+) = 0` for all `k`,
//!    and a tunnel (or null) iff `Lk(l, b_k-) = 0` for all `k`.
//!
//! A component passes when it has exactly g handles and g tunnels, every one of its class,
//! and each family's classes have rank g. Components whose genus is undefined (not an
//! orientable manifold) are reported and skipped.
//!
//! # Complexity
//! O(F log F) for the topology, then per component of genus g with basis cycles of total
//! length B and loops of total length L: push-offs in O((B + L) k) where k is the number of
//! faces near each ribbon triangle (a uniform grid), and linking in O(L c) where c is the
//! number of basis push-off segments near a loop segment in projection (a 2D grid). Memory:
//! the annotation (O(g F) bits) and the push-offs (O(B + L) points).
//!
//! The tables of the mesh's size (the analysis of [`crate::topology::analyze`], which takes
//! the mesh's store, each surface's positions, triangles, normals and inradii, its
//! annotation, the triangle grid and the intersection table of the basis) and those of the
//! basis's and the loops' size (the fundamental cycles, their push-offs and the projections
//! of these for linking, the loops' push-offs, each family end to end in one array: the
//! `flat` submodule) are [`Array`]s of the store given to [`verify_in`], as the arrays of
//! `hantun loops` are: on the heap within its budget, in its spill files beyond. What is
//! left on the heap is of the size of the genus (classes, bit matrices, the start of each
//! cycle) and of a chunk of walks of 64K vertices in all at a time (a walk's push-off while it is made, the edges
//! the walk beside a basis cycle crosses), besides the loops file itself.

mod basis;
mod flat;
mod geom;
mod link;
mod pushoff;
mod surface;

use rayon::prelude::*;
use serde::Serialize;

use crate::annotation::{kernel, rank, xor_into};
use crate::error::{Error, Result};
use crate::mesh::Mesh;
use crate::storage::{Array, Store};
use crate::topology;

use crate::schema::{Family, LoopSpec, ParsedLoops};

use basis::{bit, classify, Basis};
use geom::{norm, sub};
use surface::Surface;

/// What a loop is, as the check finds it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LoopClass {
    /// Non-null, and links no cycle pushed into the outside: trivial in H1(I) (it bounds
    /// in the solid), non-trivial in H1(O).
    Handle,
    /// Non-null, and links no cycle pushed into the inside: trivial in H1(O).
    Tunnel,
    /// Non-null, and neither of the above.
    Neither,
    /// Null-homologous on the surface.
    Null,
}

impl std::fmt::Display for LoopClass {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            LoopClass::Handle => "handle",
            LoopClass::Tunnel => "tunnel",
            LoopClass::Neither => "neither",
            LoopClass::Null => "null",
        })
    }
}

/// One loop of the file, checked.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LoopReport {
    /// The list it came in.
    pub family: Family,
    /// Its position in that list.
    pub index: usize,
    /// Its component.
    pub component: u64,
    /// What it is.
    pub class: LoopClass,
    /// Its number of closed walks.
    pub cycles: usize,
    /// Its number of walk vertices (over all its walks).
    pub vertices: usize,
    /// Its Euclidean length in input units.
    pub length: f64,
    /// One closed walk of at least three vertices that visits no vertex twice.
    pub simple: bool,
}

/// One family (handles or tunnels) of one component.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct FamilyReport {
    /// Loops of the family on the component.
    pub loops: usize,
    /// How many of them are of the family's class.
    pub of_class: usize,
    /// Rank of their classes in H1(M; Z2).
    pub rank: usize,
    /// `loops == of_class == rank == genus`.
    pub passed: bool,
}

/// One component of the mesh.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ComponentCheck {
    /// Its number (see [`crate::topology::components`]).
    pub component: u64,
    /// Its genus (of the surface with holes sealed); `null` when undefined.
    pub genus: Option<u64>,
    /// False when it was skipped (undefined genus).
    pub checked: bool,
    /// Holes sealed before the check.
    pub sealed_holes: usize,
    /// Its handles.
    pub handles: FamilyReport,
    /// Its tunnels.
    pub tunnels: FamilyReport,
    /// Both families passed (true for a skipped component).
    pub passed: bool,
}

/// The result of [`verify`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Report {
    /// Every component passed.
    pub passed: bool,
    /// Every component, in order.
    pub components: Vec<ComponentCheck>,
    /// Every loop: the handles, then the tunnels, in file order.
    pub loops: Vec<LoopReport>,
    /// Why it did not pass, one sentence each (empty when it passed).
    pub problems: Vec<String>,
}

/// A loop mapped onto its component's surface.
struct Walked {
    class: Vec<u64>,
    /// Its walks in local ids.
    local: Vec<Vec<u32>>,
}

/// Checks the loops of `file` on `mesh`.
///
/// # Errors
/// [`Error::Loops`] when a loop or component of the file does not fit the mesh (naming the
/// loop and why: component out of range or without a genus, vertex out of range or on
/// another component, consecutive vertices not joined by an edge of an input face);
/// [`Error::Unverifiable`] when the geometry defeats the check (degenerate or
/// self-intersecting faces, no enclosed volume, a contradiction between linking and
/// intersection numbers); [`Error::Internal`] for a broken invariant.
///
/// # Example
/// ```
/// use hantun::{pipeline, schema, verify};
/// let shape = hantun_gen::torus(&hantun_gen::TorusParams::default());
/// let mesh = hantun::Mesh { positions: shape.positions.into(), triangles: shape.faces.into(), polygons: 0 };
/// let loops = pipeline::find_loops(&mesh, "torus.ply".as_ref(), &Default::default())?;
/// let file = schema::ParsedLoops::parse(loops.to_json()?.as_bytes(), "torus.json".as_ref())?;
/// let report = verify::verify(&mesh, &file)?;
/// assert!(report.passed, "{:?}", report.problems);
///
/// // Handles and tunnels swapped: each list is now of the wrong family.
/// let swapped = format!(
///     r#"{{"handles": [{{"component": 0, "vertices": {:?}}}], "tunnels": [{{"component": 0, "vertices": {:?}}}]}}"#,
///     loops.tunnels[0].cycles[0], loops.handles[0].cycles[0]
/// );
/// let file = schema::ParsedLoops::parse(swapped.as_bytes(), "swapped.json".as_ref())?;
/// assert!(!verify::verify(&mesh, &file)?.passed);
/// # Ok::<(), hantun::Error>(())
/// ```
pub fn verify(mesh: &Mesh, file: &ParsedLoops) -> Result<Report> {
    verify_in(mesh, file, &Store::in_memory())
}

/// [`verify`] with the checker's tables of the mesh's size (each surface, its annotation,
/// normals and triangle grid) allocated from `store`, so that they spill to its work
/// directory beyond its budget, as the arrays of `hantun loops` do. The report is the same
/// for any store.
///
/// # Errors
/// As [`verify`]. A spill file that could not be had is not among them: the caller asks
/// [`Store::check`] afterwards, as `hantun loops` does.
pub fn verify_in(mesh: &Mesh, file: &ParsedLoops, store: &Store) -> Result<Report> {
    let info = topology::analyze(mesh);
    let labels = topology::components(mesh);
    let nc = labels.count as usize;

    let referenced = check_references(mesh, file, &info, &labels)?;
    let needed: Vec<bool> = (0..nc)
        .map(|c| info.per_component[c].genus.is_some_and(|g| g > 0) || referenced[c])
        .collect();
    let (surfaces, local) = surfaces(mesh, &info, &labels, &needed, store)?;
    let (walked, mut reports) = walk_loops(mesh, file, &surfaces, &local)?;
    classify_components(file, &surfaces, &walked, &mut reports)?;

    let mut problems = Vec::new();
    let claimed: std::collections::BTreeMap<u64, u64> =
        file.components.iter().flatten().copied().collect();
    let components = info
        .per_component
        .iter()
        .enumerate()
        .map(|(c, ci)| {
            let handles = check_family(c, ci, Family::Handle, &reports, &walked, &mut problems);
            let tunnels = check_family(c, ci, Family::Tunnel, &reports, &walked, &mut problems);
            let genus_ok = match (claimed.get(&(c as u64)), ci.genus) {
                (Some(&said), Some(g)) if said != g => {
                    problems.push(format!(
                        "component {c}: the loops file says genus {said}, the mesh's genus is {g}"
                    ));
                    false
                }
                _ => true,
            };
            ComponentCheck {
                component: c as u64,
                genus: ci.genus,
                checked: ci.genus.is_some(),
                sealed_holes: surfaces[c].as_ref().map_or(0, |s| s.sealed),
                passed: handles.passed && tunnels.passed && genus_ok,
                handles,
                tunnels,
            }
        })
        .collect();
    Ok(Report {
        passed: problems.is_empty(),
        components,
        loops: reports,
        problems,
    })
}

/// The error for a loops file that does not fit the mesh: such a file is refused, not
/// reported on, since no check means anything on it.
fn bad(file: &ParsedLoops, what: String) -> Error {
    Error::Loops {
        path: file.path.clone(),
        what,
    }
}

/// `n` and the noun, in the plural unless `n` is 1, for messages that count.
fn plural(n: usize, one: &str) -> String {
    if n == 1 {
        format!("{n} {one}")
    } else {
        format!("{n} {one}s")
    }
}

/// Refuses a file whose components or vertices are not the mesh's (out of range, on no face,
/// on another component, on a component with no loops to have) before anything is built on
/// it; returns which components the loops refer to, since those need a surface whatever their
/// genus.
fn check_references(
    mesh: &Mesh,
    file: &ParsedLoops,
    info: &topology::MeshInfo,
    labels: &topology::Components,
) -> Result<Vec<bool>> {
    let nc = labels.count as usize;
    let nv = mesh.positions.len();
    if let Some(claims) = &file.components {
        for &(c, _) in claims {
            if c >= nc as u64 {
                return Err(bad(
                    file,
                    format!(
                        "components: component {c} is out of range (the mesh has {})",
                        plural(nc, "component")
                    ),
                ));
            }
        }
    }
    let mut referenced = vec![false; nc];
    for l in &file.loops {
        let name = l.name();
        if l.component >= nc as u64 {
            return Err(bad(
                file,
                format!(
                    "{name}: component {} is out of range (the mesh has {})",
                    l.component,
                    plural(nc, "component")
                ),
            ));
        }
        let c = l.component as usize;
        if info.per_component[c].genus.is_none() {
            return Err(bad(file, format!(
                "{name}: component {c} is not an orientable manifold surface, so it has no handle or tunnel loops"
            )));
        }
        referenced[c] = true;
        for (i, cycle) in l.cycles.iter().enumerate() {
            let at = l.cycle_name(i);
            for &v in cycle {
                if v as usize >= nv {
                    return Err(bad(
                        file,
                        format!("{at}: vertex {v} is out of range (the mesh has {nv} vertices)"),
                    ));
                }
                match labels.of_vertex[v as usize] {
                    u32::MAX => return Err(bad(file, format!("{at}: vertex {v} is on no face"))),
                    vc if vc as usize != c => {
                        return Err(bad(
                            file,
                            format!("{at}: vertex {v} is on component {vc}, not {c}"),
                        ))
                    }
                    _ => {}
                }
            }
            if cycle.len() < 2 {
                return Err(bad(
                    file,
                    format!("{at}: a closed walk needs at least two vertices"),
                ));
            }
        }
    }
    Ok(referenced)
}

/// Checks that every loop is a closed walk on its component's input edges, and takes its
/// homology class from the annotation: the linking check and the rank of each family are
/// built on these. Returns each loop's class and local walks, and its report with the class
/// still `Null` (the linking check sets it).
fn walk_loops(
    mesh: &Mesh,
    file: &ParsedLoops,
    surfaces: &[Option<Surface>],
    local: &[u32],
) -> Result<(Vec<Walked>, Vec<LoopReport>)> {
    let mut walked = Vec::with_capacity(file.loops.len());
    let mut reports = Vec::with_capacity(file.loops.len());
    for l in &file.loops {
        let surf = surfaces[l.component as usize]
            .as_ref()
            .expect("a referenced component has a surface");
        let mut class = vec![0u64; surf.ann.words()];
        let mut local_cycles = Vec::with_capacity(l.cycles.len());
        for (i, cycle) in l.cycles.iter().enumerate() {
            let w: Vec<u32> = cycle.iter().map(|&v| local[v as usize]).collect();
            match surf.ann.walk_class(&w) {
                Ok(x) => xor_into(&mut class, &x),
                Err(e) => {
                    let next = (e.position + 1) % cycle.len();
                    return Err(bad(file, format!(
                        "{}: vertices {} and {} (positions {} and {next}) are not joined by an edge of the mesh, so it is not a closed walk",
                        l.cycle_name(i),
                        cycle[e.position],
                        cycle[next],
                        e.position
                    )));
                }
            }
            local_cycles.push(w);
        }
        reports.push(LoopReport {
            family: l.family,
            index: l.index,
            component: l.component,
            class: LoopClass::Null,
            cycles: l.cycles.len(),
            vertices: l.cycles.iter().map(Vec::len).sum(),
            length: length(&mesh.positions, &l.cycles),
            simple: is_simple(&l.cycles),
        });
        walked.push(Walked {
            class,
            local: local_cycles,
        });
    }
    Ok((walked, reports))
}

/// The linking check, component by component: sets each loop's class (handle, tunnel,
/// neither, null) in `reports`; components of genus 0 keep `Null`, as every loop on them is.
fn classify_components(
    file: &ParsedLoops,
    surfaces: &[Option<Surface>],
    walked: &[Walked],
    reports: &mut [LoopReport],
) -> Result<()> {
    for (c, surf) in surfaces.iter().enumerate() {
        let Some(surf) = surf else { continue };
        if surf.ann.genus() == 0 {
            continue;
        }
        let here: Vec<usize> = (0..file.loops.len())
            .filter(|&i| file.loops[i].component == c as u64)
            .collect();
        let items: Vec<(&Walked, String)> = here
            .iter()
            .map(|&i| (&walked[i], file.loops[i].name()))
            .collect();
        let classes = classify(surf, &items)?;
        for (&i, class) in here.iter().zip(classes) {
            reports[i].class = class;
        }
    }
    Ok(())
}

/// The verdict on one family of one component: as many loops as the genus, each of the
/// family's class, independent. Pushes a problem for each way it falls short; a component
/// with no genus (not checked) passes with its counts only.
fn check_family(
    c: usize,
    ci: &topology::ComponentInfo,
    f: Family,
    reports: &[LoopReport],
    walked: &[Walked],
    problems: &mut Vec<String>,
) -> FamilyReport {
    let members: Vec<usize> = (0..reports.len())
        .filter(|&i| reports[i].component == c as u64 && reports[i].family == f)
        .collect();
    let want = match f {
        Family::Handle => LoopClass::Handle,
        Family::Tunnel => LoopClass::Tunnel,
    };
    let of_class = members
        .iter()
        .filter(|&&i| reports[i].class == want)
        .count();
    let classes: Vec<Vec<u64>> = members.iter().map(|&i| walked[i].class.clone()).collect();
    let r = rank(&classes);
    let Some(g) = ci.genus else {
        return FamilyReport {
            loops: members.len(),
            of_class,
            rank: r,
            passed: true,
        };
    };
    let g = g as usize;
    if members.len() != g {
        problems.push(format!(
            "component {c}: {} for genus {g}",
            plural(members.len(), &f.to_string())
        ));
    }
    for &i in &members {
        let class = reports[i].class;
        if class != want {
            let what = match class {
                LoopClass::Null => "null-homologous".to_string(),
                LoopClass::Neither => "neither a handle nor a tunnel".to_string(),
                other => format!("a {other}"),
            };
            problems.push(format!(
                "{}[{}] (component {c}) is {what}, not a {f}",
                f.key(),
                reports[i].index
            ));
        }
    }
    if members.len() == g && r < g {
        problems.push(format!(
            "component {c}: the {} are not independent (rank {r}, genus {g})",
            f.key()
        ));
    }
    FamilyReport {
        loops: members.len(),
        of_class,
        rank: r,
        passed: members.len() == g && of_class == g && r == g,
    }
}

/// The Euclidean length of closed walks (global ids, already checked to be in range).
fn length(positions: &[[f64; 3]], cycles: &[Vec<u32>]) -> f64 {
    cycles
        .iter()
        .map(|w| {
            (0..w.len())
                .map(|i| {
                    norm(sub(
                        positions[w[i] as usize],
                        positions[w[(i + 1) % w.len()] as usize],
                    ))
                })
                .sum::<f64>()
        })
        .sum()
}

fn is_simple(cycles: &[Vec<u32>]) -> bool {
    if cycles.len() != 1 || cycles[0].len() < 3 {
        return false;
    }
    let mut v = cycles[0].clone();
    v.sort_unstable();
    v.windows(2).all(|w| w[0] != w[1])
}

/// The surfaces of the components marked `needed`, and every vertex's local id (its rank
/// among its component's vertices).
fn surfaces(
    mesh: &Mesh,
    info: &topology::MeshInfo,
    labels: &topology::Components,
    needed: &[bool],
    store: &Store,
) -> Result<(Vec<Option<Surface>>, Array<u32>)> {
    let nc = labels.count as usize;
    let nv = mesh.positions.len();
    let mut local: Array<u32> = store.filled(nv, u32::MAX);
    let mut counts = vec![0u32; nc];
    let mut verts: Vec<Array<u32>> = (0..nc).map(|_| store.with_capacity(0)).collect();
    for (v, &c) in labels.of_vertex.iter().enumerate() {
        if c != u32::MAX {
            local[v] = counts[c as usize];
            counts[c as usize] += 1;
            if needed[c as usize] {
                verts[c as usize].push(v as u32);
            }
        }
    }
    let mut faces: Vec<Array<[u32; 3]>> = (0..nc).map(|_| store.with_capacity(0)).collect();
    for t in &mesh.triangles {
        if let Some(c) = labels.of_triangle(t) {
            if needed[c as usize] {
                faces[c as usize].push(*t);
            }
        }
    }
    let surfaces = verts
        .into_par_iter()
        .zip(faces)
        .enumerate()
        .map(|(c, (verts, faces))| {
            if !needed[c] {
                return Ok(None);
            }
            let open = info.per_component[c].boundary_loops > 0;
            Surface::new(
                store,
                &mesh.positions,
                verts,
                faces.iter().copied(),
                &local,
                c,
                open,
            )
            .map(Some)
        })
        .collect::<Result<_>>()?;
    Ok((surfaces, local))
}

/// Handle and tunnel loops found by the checker's own means, as a loops file.
///
/// For every closed component of genus g (holes sealed), the linking numbers of the
/// fundamental cycles with their own push-offs give two 2g x 2g matrices over Z2; the
/// classes that link nothing pushed out are the handles, those that link nothing pushed in
/// the tunnels (each a g-dimensional space, by Alexander duality), and a basis of each is
/// written as loops of several cycles (the fundamental cycles that sum to it). The loops
/// are far from shortest and not what the pipeline computes: this is a reference for tests
/// and benchmarks of the check, and an answer key for small inputs. `path` names the file
/// in messages.
///
/// # Errors
/// As [`verify`], for geometry the checker cannot decide; components without a genus are
/// left out.
///
/// # Complexity
/// As [`verify`] of 2g loops per component, the fundamental cycles.
pub fn reference_loops(mesh: &Mesh, path: &std::path::Path) -> Result<ParsedLoops> {
    let info = topology::analyze(mesh);
    let labels = topology::components(mesh);
    let needed: Vec<bool> = info
        .per_component
        .iter()
        .map(|c| c.genus.is_some_and(|g| g > 0))
        .collect();
    let (surfaces, _) = surfaces(mesh, &info, &labels, &needed, &Store::in_memory())?;
    let mut loops = Vec::new();
    let mut counts = [0usize; 2];
    for (c, surf) in surfaces.iter().enumerate() {
        let Some(surf) = surf else { continue };
        let basis = Basis::new(surf)?;
        let linker = basis.linker()?;
        let n = basis.cycles.len();
        // Row j: Lk(b_j, b_k+) and Lk(b_j, b_k-) over k, from the targets themselves
        // (b_j- against b_k+, b_j+ against b_k-).
        let rows: Vec<(Vec<u64>, Vec<u64>)> = (0..n)
            .into_par_iter()
            .map(|j| {
                let name = format!("basis cycle {j} of component {c}");
                basis.links(
                    &linker,
                    &name,
                    &[basis.cycles.get(j)],
                    &[linker.out.curve(j)],
                    &[linker.inn.curve(j)],
                )
            })
            .collect::<Result<_>>()?;
        let (plus, minus): (Vec<Vec<u64>>, Vec<Vec<u64>>) = rows.into_iter().unzip();
        for (f, (family, m)) in [(Family::Handle, &plus), (Family::Tunnel, &minus)]
            .into_iter()
            .enumerate()
        {
            let sums = kernel(m);
            if sums.len() != n / 2 {
                return Err(Error::Unverifiable(format!(
                    "component {c}: {} independent {}s found for genus {}; the surface may intersect itself",
                    sums.len(),
                    family,
                    n / 2
                )));
            }
            for x in sums {
                let cycles = (0..n)
                    .filter(|&j| bit(&x, j))
                    .map(|j| {
                        surf.avoid_seals(basis.cycles.get(j))
                            .iter()
                            .map(|&v| surf.global[v as usize])
                            .collect()
                    })
                    .collect();
                loops.push(LoopSpec {
                    family,
                    index: counts[f],
                    component: c as u64,
                    cycles,
                });
                counts[f] += 1;
            }
        }
    }
    loops.sort_by_key(|l| l.family == Family::Tunnel);
    Ok(ParsedLoops {
        path: path.into(),
        components: Some(
            info.per_component
                .iter()
                .filter_map(|c| c.genus.map(|g| (c.component, g)))
                .collect(),
        ),
        loops,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use hantun_gen::{Shape, TorusParams};
    use std::path::PathBuf;

    fn mesh_of(s: &Shape) -> Mesh {
        Mesh {
            positions: s.positions.clone().into(),
            triangles: s.faces.clone().into(),
            polygons: s.faces.len() as u64,
        }
    }

    fn file(handles: &[Vec<u32>], tunnels: &[Vec<u32>]) -> ParsedLoops {
        let mut loops = Vec::new();
        for (family, list) in [(Family::Handle, handles), (Family::Tunnel, tunnels)] {
            for (index, w) in list.iter().enumerate() {
                loops.push(LoopSpec {
                    family,
                    index,
                    component: 0,
                    cycles: vec![w.clone()],
                });
            }
        }
        ParsedLoops {
            path: PathBuf::from("t.json"),
            components: None,
            loops,
        }
    }

    #[test]
    fn torus_meridian_is_a_handle_and_longitude_a_tunnel() {
        let p = TorusParams {
            nu: 16,
            nv: 8,
            ..TorusParams::default()
        };
        let mut s = hantun_gen::torus(&p);
        let meridian: Vec<u32> = (0..p.nv).collect();
        let longitude: Vec<u32> = (0..p.nu).map(|i| i * p.nv).collect();
        for pass in 0..3 {
            if pass == 1 {
                s.rotate(5);
            }
            if pass == 2 {
                s.add_noise(0.1, 3);
            }
            let mesh = mesh_of(&s);
            let r = verify(
                &mesh,
                &file(
                    std::slice::from_ref(&meridian),
                    std::slice::from_ref(&longitude),
                ),
            )
            .unwrap();
            assert!(r.passed, "pass {pass}: {:?}", r.problems);
            assert_eq!(r.loops[0].class, LoopClass::Handle);
            assert_eq!(r.loops[1].class, LoopClass::Tunnel);
            assert!(r.loops[0].simple);
            let r = verify(
                &mesh,
                &file(
                    std::slice::from_ref(&longitude),
                    std::slice::from_ref(&meridian),
                ),
            )
            .unwrap();
            assert!(!r.passed);
            assert_eq!(r.loops[0].class, LoopClass::Tunnel);
            assert_eq!(r.loops[1].class, LoopClass::Handle);
        }
    }
}
