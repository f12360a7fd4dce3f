//! Topology and validation: what kind of surface the mesh is, and what is wrong with it.
//!
//! This is the second stage of the pipeline. The method needs each component to be a
//! closed, orientable 2-manifold; this module measures how far a mesh is from that, in the
//! counts a user of MeshLab or trimesh expects (`hantun info`), and names the first offending
//! element of each kind so that an error can point at it.
//!
//! Conventions, as a user means them:
//! - A component is a set of faces connected through shared vertices.
//! - A non-manifold edge has more than two faces; a boundary edge has one.
//! - A non-manifold vertex is one whose faces form more than one fan (faces around it that
//!   are connected through edges incident to it).
//! - Genus of an orientable manifold component with `b` boundary loops is
//!   `(2 - chi - b) / 2`, where `chi = V - E + F`.
//! - A degenerate face repeats a vertex; it is counted and left out of every other count.
//! - A duplicate face has the same three vertices as an earlier face (in any order).

pub mod edges;
pub mod holes;
pub mod intersect;
pub mod surface;
pub mod unionfind;

use rayon::prelude::*;
use serde::Serialize;

use crate::mesh::{Mesh, VertexId};
use crate::storage::{Array, Store};
use edges::EdgeTable;
use unionfind::{ParityUnionFind, UnionFind};

/// The validation report of a mesh, as `hantun info --json` prints it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeshInfo {
    /// Vertices in the file.
    pub vertices: u64,
    /// Vertices that no (non-degenerate) face uses.
    pub isolated_vertices: u64,
    /// Undirected edges of the non-degenerate faces.
    pub edges: u64,
    /// Triangles (after fan triangulation of polygons).
    pub faces: u64,
    /// Faces as the file lists them (polygons before triangulation).
    pub polygons: u64,
    /// Connected components (faces connected through shared vertices).
    pub components: u64,
    /// Edges with exactly one face.
    pub boundary_edges: u64,
    /// Closed loops of boundary edges (connected pieces of the boundary).
    pub boundary_loops: u64,
    /// Edges with more than two faces.
    pub non_manifold_edges: u64,
    /// Vertices whose faces form more than one fan.
    pub non_manifold_vertices: u64,
    /// No non-manifold edge and no non-manifold vertex.
    pub manifold: bool,
    /// No boundary edge (every edge has at least two faces; see `manifold` for more than two).
    pub closed: bool,
    /// Whether the faces can be oriented consistently; `null` when the mesh has non-manifold
    /// edges, where orientability is not defined.
    pub orientable: Option<bool>,
    /// Every edge with two faces is traversed in opposite directions by them.
    pub consistently_oriented: bool,
    /// Edges with two faces that traverse them in the same direction.
    pub inconsistent_edges: u64,
    /// Faces that repeat a vertex.
    pub degenerate_faces: u64,
    /// Faces with the same vertices as an earlier face.
    pub duplicate_faces: u64,
    /// `V - E + F` over the non-isolated vertices.
    pub euler_characteristic: i64,
    /// Sum of the components' genera; `null` when any component's genus is undefined.
    pub genus: Option<u64>,
    /// Axis-aligned bounding box of the vertices, `[min, max]`.
    pub bounding_box: Option<[[f64; 3]; 2]>,
    /// Each component, ordered by its first face in the file.
    pub per_component: Vec<ComponentInfo>,
    /// Intersecting pairs of triangles ([`intersect::self_intersections`]); `null` when
    /// not checked: [`analyze`] leaves it to the caller, because it costs as much again.
    pub self_intersections: Option<intersect::SelfIntersections>,
    /// The first offending element of each kind, for error messages.
    #[serde(skip)]
    pub first: Offenders,
}

/// One connected component of the mesh.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComponentInfo {
    /// 0-based, ordered by the component's first face in the file.
    pub component: u64,
    /// Vertices used by the component's faces.
    pub vertices: u64,
    /// Edges of the component.
    pub edges: u64,
    /// Triangles of the component.
    pub faces: u64,
    /// Boundary loops of the component.
    pub boundary_loops: u64,
    /// `V - E + F` of the component.
    pub euler_characteristic: i64,
    /// No non-manifold edge or vertex in the component.
    pub manifold: bool,
    /// Whether the component can be oriented; `null` when it has non-manifold edges.
    pub orientable: Option<bool>,
    /// `(2 - chi - b) / 2` for an orientable manifold component, else `null`.
    pub genus: Option<u64>,
}

/// The first element of each kind of defect, by vertex or face index, so that errors can
/// name it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Offenders {
    /// A non-manifold edge `(u, v)` and its number of faces.
    pub non_manifold_edge: Option<(VertexId, VertexId, usize)>,
    /// A non-manifold vertex.
    pub non_manifold_vertex: Option<VertexId>,
    /// A boundary edge.
    pub boundary_edge: Option<(VertexId, VertexId)>,
    /// An edge whose two faces traverse it in the same direction, with those faces.
    pub inconsistent_edge: Option<(VertexId, VertexId, u32, u32)>,
    /// An edge that closes an odd cycle of flips (the surface is not orientable), with its
    /// two faces.
    pub non_orientable_edge: Option<(VertexId, VertexId, u32, u32)>,
    /// A degenerate face.
    pub degenerate_face: Option<u32>,
}

/// The connected components of a mesh: faces connected through shared vertices.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Components {
    /// The number of components.
    pub count: u32,
    /// Each vertex's component, or `u32::MAX` for a vertex that no non-degenerate face uses.
    pub of_vertex: Array<u32>,
}

impl Components {
    /// The component of triangle `t` (`None` for a degenerate triangle).
    pub fn of_triangle(&self, t: &[VertexId; 3]) -> Option<u32> {
        let c = self.of_vertex[t[0] as usize];
        (!is_degenerate(t) && c != u32::MAX).then_some(c)
    }
}

/// Labels the components, numbered in the order of each component's first non-degenerate
/// face in the file. Every report and result of hantun numbers components this way.
///
/// # Complexity
/// O(F α(V)) time, 8 bytes per vertex.
pub fn components(mesh: &Mesh) -> Components {
    let store = mesh.positions.store();
    let nv = mesh.positions.len();
    let mut sets = UnionFind::new_in(store, nv);
    let kept = || mesh.triangles.iter().filter(|t| !is_degenerate(t));
    for t in kept() {
        sets.union(t[0], t[1]);
        sets.union(t[0], t[2]);
    }
    // The component of each root, numbered by first face; u32::MAX - 1 marks "used by a
    // face" before numbering, u32::MAX "used by none".
    const USED: u32 = u32::MAX - 1;
    let mut of_vertex: Array<u32> = store.filled(nv, u32::MAX);
    for t in kept() {
        for &v in t {
            of_vertex[v as usize] = USED;
        }
    }
    let mut of_root: Array<u32> = store.filled(nv, u32::MAX);
    let mut count = 0u32;
    for t in kept() {
        let r = sets.find(t[0]) as usize;
        if of_root[r] == u32::MAX {
            of_root[r] = count;
            count += 1;
        }
    }
    for v in 0..nv {
        if of_vertex[v] == USED {
            of_vertex[v] = of_root[sets.find(v as u32) as usize];
        }
    }
    Components { count, of_vertex }
}

fn is_degenerate(t: &[VertexId; 3]) -> bool {
    t[0] == t[1] || t[1] == t[2] || t[0] == t[2]
}

/// Measures the topology of `mesh`.
///
/// Its tables (the edge table, the union-finds over vertices, corners and faces, the sort of
/// duplicate faces) are [`Array`]s of the store of the mesh's arrays (`mesh.positions`'s),
/// as every stage after the reader takes its store: a mesh read into a bounded store
/// ([`crate::input::read`] with [`Store::bounded`]) is analyzed within its budget, its
/// tables in spill files beyond the store's heap share. The result is the same for any
/// store.
///
/// # Complexity
/// O(F log F) time, dominated by two parallel sorts (the edge table, duplicate faces);
/// about 83 bytes per triangle of auxiliary memory at the peak (48 of half-edges, 24 of the
/// corners' union-find, 6 of edge starts, 5 of the faces' parity union-find) and some 20 per
/// vertex, all from the store. The result does not depend on the number of threads.
///
/// # Example
/// ```
/// // A lattice of 2 x 2 x 1 cells: a grid graph with 18 nodes and 33 beams, genus 33 - 18 + 1.
/// let shape = hantun_gen::lattice(&hantun_gen::GridParams::lattice(2, 2, 1));
/// let mesh = hantun::Mesh { positions: shape.positions.into(), triangles: shape.faces.into(), polygons: 0 };
/// let info = hantun::topology::analyze(&mesh);
/// assert!(info.closed && info.manifold && info.consistently_oriented);
/// assert_eq!((info.components, info.genus), (1, Some(16)));
/// assert_eq!(info.euler_characteristic, 2 - 2 * 16);
/// ```
pub fn analyze(mesh: &Mesh) -> MeshInfo {
    let store = mesh.positions.store();
    let faces = &mesh.triangles[..];
    let nv = mesh.positions.len();
    let mut first = Offenders {
        degenerate_face: faces.iter().position(is_degenerate).map(|i| i as u32),
        ..Offenders::default()
    };
    let degenerate_faces = faces.par_iter().filter(|t| is_degenerate(t)).count() as u64;
    let table = EdgeTable::build_in(store, faces, |i| !is_degenerate(&faces[i]));

    let labels = components(mesh);
    let ncomp = labels.count;
    let mut comps = count_elements(faces, &labels);
    let mut scan = EdgeScan::run(store, faces, &table, &labels, &mut comps, &mut first);
    // The half-edges are done with: their room is the next steps' (a spill file's pages
    // are the page cache's to drop, but heap arrays are returned only when freed).
    let edges = table.len() as u64;
    drop(table);
    let non_manifold_vertices = mark_pinched_vertices(
        store,
        faces,
        &mut scan.corners,
        &labels,
        &mut comps,
        &mut first,
    );
    drop(scan.corners);
    let boundary_loops = count_boundary_loops(
        store,
        &scan.on_boundary,
        &mut scan.boundary_sets,
        &labels,
        &mut comps,
    );
    let (genus_total, chi_total) = settle_components(
        &mut comps,
        &scan.comp_non_manifold_edge,
        &scan.comp_non_orientable,
    );

    let duplicate_faces = count_duplicates(store, faces);
    let bounding_box = bounding_box(&mesh.positions);
    let orientable =
        (scan.non_manifold_edges == 0).then(|| scan.comp_non_orientable.iter().all(|b| !b));
    let manifold = scan.non_manifold_edges == 0 && non_manifold_vertices == 0;
    MeshInfo {
        vertices: nv as u64,
        isolated_vertices: labels.of_vertex.iter().filter(|&&c| c == u32::MAX).count() as u64,
        edges,
        faces: faces.len() as u64,
        polygons: mesh.polygons,
        components: ncomp as u64,
        boundary_edges: scan.boundary_edges,
        boundary_loops,
        non_manifold_edges: scan.non_manifold_edges,
        non_manifold_vertices,
        manifold,
        closed: scan.boundary_edges == 0,
        orientable,
        consistently_oriented: scan.inconsistent_edges == 0,
        inconsistent_edges: scan.inconsistent_edges,
        degenerate_faces,
        duplicate_faces,
        euler_characteristic: chi_total,
        genus: genus_total,
        bounding_box,
        per_component: comps,
        self_intersections: None,
        first,
    }
}

/// One report per component with its vertices and (non-degenerate) faces counted, everything
/// else at its value for a clean surface; the later steps count edges and take away what
/// they find wrong.
fn count_elements(faces: &[[VertexId; 3]], labels: &Components) -> Vec<ComponentInfo> {
    let comp_of_vertex = |v: VertexId| labels.of_vertex[v as usize] as usize;
    let mut comps: Vec<ComponentInfo> = (0..labels.count as u64)
        .map(|c| ComponentInfo {
            component: c,
            vertices: 0,
            edges: 0,
            faces: 0,
            boundary_loops: 0,
            euler_characteristic: 0,
            manifold: true,
            orientable: Some(true),
            genus: None,
        })
        .collect();
    for &c in labels.of_vertex.iter().filter(|&&c| c != u32::MAX) {
        comps[c as usize].vertices += 1;
    }
    for t in faces.iter().filter(|t| !is_degenerate(t)) {
        let c = comp_of_vertex(t[0]);
        comps[c].faces += 1;
    }
    comps
}

/// What one pass over the edge table finds: boundary, manifold and orientation defects by
/// edge, and the sets that the vertex and boundary steps after it need (corners joined into
/// fans, boundary vertices joined into loops).
struct EdgeScan {
    boundary_sets: UnionFind,
    /// 1 for the vertices on a boundary edge.
    on_boundary: Array<u8>,
    corners: UnionFind,
    boundary_edges: u64,
    non_manifold_edges: u64,
    inconsistent_edges: u64,
    comp_non_orientable: Vec<bool>,
    comp_non_manifold_edge: Vec<bool>,
}

impl EdgeScan {
    /// Counts each component's edges into `comps` and the first offender of each kind into
    /// `first`.
    fn run(
        store: &Store,
        faces: &[[VertexId; 3]],
        table: &EdgeTable,
        labels: &Components,
        comps: &mut [ComponentInfo],
        first: &mut Offenders,
    ) -> EdgeScan {
        let nv = labels.of_vertex.len();
        let ncomp = labels.count;
        let comp_of_vertex = |v: VertexId| labels.of_vertex[v as usize] as usize;
        let mut boundary_sets = UnionFind::new_in(store, nv);
        let mut on_boundary: Array<u8> = store.zeroed(nv);
        let mut corners = UnionFind::new_in(store, faces.len() * 3);
        let mut flips = ParityUnionFind::new_in(store, faces.len());
        let (mut boundary_edges, mut non_manifold_edges, mut inconsistent_edges) =
            (0u64, 0u64, 0u64);
        let mut comp_non_orientable = vec![false; ncomp as usize];
        let mut comp_non_manifold_edge = vec![false; ncomp as usize];
        for sides in table.iter() {
            let h = sides[0];
            let (lo, hi) = (h.lo(), h.hi());
            let c = comp_of_vertex(lo);
            comps[c].edges += 1;
            // The corner of `lo` and of `hi` in each side's face, to join the fans.
            let corner = |s: &edges::HalfEdge, v: VertexId| -> u32 {
                let t = faces[s.face as usize];
                let k = (0..3)
                    .find(|&k| t[k] == v)
                    .expect("the edge's vertex is in its face");
                s.face * 3 + k as u32
            };
            for s in &sides[1..] {
                corners.union(corner(&sides[0], lo), corner(s, lo));
                corners.union(corner(&sides[0], hi), corner(s, hi));
            }
            match sides.len() {
                1 => {
                    boundary_edges += 1;
                    boundary_sets.union(lo, hi);
                    on_boundary[lo as usize] = 1;
                    on_boundary[hi as usize] = 1;
                    first.boundary_edge.get_or_insert((lo, hi));
                }
                2 => {
                    let (a, b) = (sides[0], sides[1]);
                    // Consistent faces traverse a shared edge in opposite directions; faces
                    // that do not must be flipped relative to each other.
                    let same = a.forward() == b.forward();
                    if same {
                        inconsistent_edges += 1;
                        first
                            .inconsistent_edge
                            .get_or_insert((lo, hi, a.face, b.face));
                    }
                    if !flips.union(a.face, b.face, same as u8) {
                        comp_non_orientable[c] = true;
                        first
                            .non_orientable_edge
                            .get_or_insert((lo, hi, a.face, b.face));
                    }
                }
                k => {
                    non_manifold_edges += 1;
                    comp_non_manifold_edge[c] = true;
                    first.non_manifold_edge.get_or_insert((lo, hi, k));
                }
            }
        }
        EdgeScan {
            boundary_sets,
            on_boundary,
            corners,
            boundary_edges,
            non_manifold_edges,
            inconsistent_edges,
            comp_non_orientable,
            comp_non_manifold_edge,
        }
    }
}

/// Finds the pinched vertices, those whose corners fall into more than one fan of `corners`
/// (an edge scan cannot see them: every edge of a bowtie is fine); marks their components
/// non-manifold and returns how many there are.
fn mark_pinched_vertices(
    store: &Store,
    faces: &[[VertexId; 3]],
    corners: &mut UnionFind,
    labels: &Components,
    comps: &mut [ComponentInfo],
    first: &mut Offenders,
) -> u64 {
    let nv = labels.of_vertex.len();
    let mut fan_of: Array<u32> = store.filled(nv, u32::MAX);
    let mut pinched: Array<u8> = store.zeroed(nv);
    for (f, t) in faces.iter().enumerate() {
        if is_degenerate(t) {
            continue;
        }
        for (k, &v) in t.iter().enumerate() {
            let r = corners.find((f * 3 + k) as u32);
            let slot = &mut fan_of[v as usize];
            if *slot == u32::MAX {
                *slot = r;
            } else if *slot != r {
                pinched[v as usize] = 1;
            }
        }
    }
    let mut non_manifold_vertices = 0u64;
    for (v, _) in pinched.iter().enumerate().filter(|(_, p)| **p != 0) {
        non_manifold_vertices += 1;
        first.non_manifold_vertex.get_or_insert(v as VertexId);
        let c = labels.of_vertex[v] as usize;
        comps[c].manifold = false;
    }
    non_manifold_vertices
}

/// Counts the boundary loops, the connected pieces of the boundary graph, in all and per
/// component: the genus of a surface with boundary needs them.
fn count_boundary_loops(
    store: &Store,
    on_boundary: &[u8],
    boundary_sets: &mut UnionFind,
    labels: &Components,
    comps: &mut [ComponentInfo],
) -> u64 {
    let mut seen_root: Array<u8> = store.zeroed(on_boundary.len());
    let mut boundary_loops = 0u64;
    for (v, _) in on_boundary.iter().enumerate().filter(|(_, b)| **b != 0) {
        let r = boundary_sets.find(v as VertexId) as usize;
        if seen_root[r] == 0 {
            seen_root[r] = 1;
            boundary_loops += 1;
            let c = labels.of_vertex[v] as usize;
            comps[c].boundary_loops += 1;
        }
    }
    boundary_loops
}

/// Settles each component's manifoldness, orientability, Euler characteristic and genus from
/// what the scans found, and returns the totals (the genus only when every component has one).
fn settle_components(
    comps: &mut [ComponentInfo],
    comp_non_manifold_edge: &[bool],
    comp_non_orientable: &[bool],
) -> (Option<u64>, i64) {
    let mut genus_total = Some(0u64);
    let mut chi_total = 0i64;
    for (c, info) in comps.iter_mut().enumerate() {
        if comp_non_manifold_edge[c] {
            info.manifold = false;
            info.orientable = None;
        } else if comp_non_orientable[c] {
            info.orientable = Some(false);
        }
        info.euler_characteristic = info.vertices as i64 - info.edges as i64 + info.faces as i64;
        chi_total += info.euler_characteristic;
        let twice = 2 - info.euler_characteristic - info.boundary_loops as i64;
        info.genus =
            (info.manifold && info.orientable == Some(true) && twice >= 0 && twice % 2 == 0)
                .then_some(twice as u64 / 2);
        genus_total = match (genus_total, info.genus) {
            (Some(a), Some(b)) => Some(a + b),
            _ => None,
        };
    }
    (genus_total, chi_total)
}

/// Faces whose vertex set repeats an earlier face's: each face's sorted corners (12 bytes
/// a face, from `store`), sorted, and equal neighbours counted.
fn count_duplicates(store: &Store, faces: &[[VertexId; 3]]) -> u64 {
    let mut sorted: Array<[VertexId; 3]> = store.zeroed(faces.len());
    sorted
        .par_iter_mut()
        .zip(faces.par_iter())
        .for_each(|(s, t)| {
            *s = *t;
            s.sort_unstable();
        });
    sorted.par_sort_unstable();
    // Degenerate faces are left out: they repeat a corner, so in sorted order they are the
    // records with two equal neighbouring entries.
    let kept = |s: &[VertexId; 3]| s[0] != s[1] && s[1] != s[2];
    let mut duplicates = 0u64;
    let mut last: Option<[VertexId; 3]> = None;
    for s in sorted.iter().filter(|s| kept(s)) {
        if last == Some(*s) {
            duplicates += 1;
        }
        last = Some(*s);
    }
    duplicates
}

fn bounding_box(positions: &[[f64; 3]]) -> Option<[[f64; 3]; 2]> {
    let first = *positions.first()?;
    Some(
        positions
            .iter()
            .fold([first, first], |[mut lo, mut hi], p| {
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
                [lo, hi]
            }),
    )
}

/// A position as an exactly comparable key: equal keys are equal coordinates (`-0.0` and
/// `0.0` are one position).
fn position_key(p: &[f64; 3]) -> [u64; 3] {
    p.map(|c| if c == 0.0 { 0 } else { c.to_bits() })
}

/// Every vertex at the same position as an earlier vertex, with the earliest vertex at that
/// position: pairs `(duplicate, original)` in increasing order of the duplicate.
///
/// # Complexity
/// O(V log V) time (a parallel sort of vertex ids), 4 bytes per vertex.
pub fn duplicate_positions(mesh: &Mesh) -> Vec<(VertexId, VertexId)> {
    let p = &mesh.positions[..];
    let mut ids: Vec<VertexId> = (0..p.len() as VertexId).collect();
    ids.par_sort_unstable_by_key(|&v| (position_key(&p[v as usize]), v));
    let mut pairs = Vec::new();
    let mut first = 0;
    for i in 1..ids.len() {
        if position_key(&p[ids[i] as usize]) == position_key(&p[ids[first] as usize]) {
            pairs.push((ids[i], ids[first]));
        } else {
            first = i;
        }
    }
    pairs.sort_unstable();
    pairs
}

/// The first vertex (by id) at the same position as an earlier one, with that one:
/// `(earlier, later)`.
pub fn duplicate_position(mesh: &Mesh) -> Option<(VertexId, VertexId)> {
    duplicate_positions(mesh).first().map(|&(d, o)| (o, d))
}

/// Merges vertices at identical positions (`--weld`): every face corner names the earliest
/// vertex at its position. The vertex list is kept, so input ids keep their meaning; the
/// merged duplicates are left unused. Returns the number of vertices merged away.
///
/// Faces that become degenerate (two corners welded together) are then left out as every
/// degenerate face is.
pub fn weld(mesh: &mut Mesh) -> u64 {
    let pairs = duplicate_positions(mesh);
    if pairs.is_empty() {
        return 0;
    }
    let mut to: Vec<VertexId> = (0..mesh.positions.len() as VertexId).collect();
    for &(d, o) in &pairs {
        to[d as usize] = o;
    }
    for t in mesh.triangles.iter_mut() {
        *t = t.map(|v| to[v as usize]);
    }
    pairs.len() as u64
}

#[cfg(test)]
mod tests {
    use std::collections::{BTreeMap, BTreeSet};

    use proptest::prelude::*;

    use super::*;

    /// Triangles over `nv` vertices, some degenerate, some repeated.
    fn soups() -> impl Strategy<Value = (usize, Vec<[VertexId; 3]>)> {
        (3usize..12).prop_flat_map(|nv| {
            let v = 0..nv as VertexId;
            (
                Just(nv),
                proptest::collection::vec(
                    (v.clone(), v.clone(), v).prop_map(|(a, b, c)| [a, b, c]),
                    0..30,
                ),
            )
        })
    }

    fn mesh_of(nv: usize, triangles: &[[VertexId; 3]]) -> Mesh {
        Mesh {
            positions: (0..nv)
                .map(|i| [i as f64, (i * i) as f64, 0.5])
                .collect::<Vec<_>>()
                .into(),
            triangles: triangles.to_vec().into(),
            polygons: triangles.len() as u64,
        }
    }

    proptest! {
        /// The counts of `analyze` against a naive twin: the edges in a set, the faces of
        /// each edge counted in a map, components by a depth-first search over the faces.
        #[test]
        fn analyze_counts_as_a_naive_pass_does((nv, triangles) in soups()) {
            let info = analyze(&mesh_of(nv, &triangles));
            let kept: Vec<[VertexId; 3]> =
                triangles.iter().copied().filter(|t| !is_degenerate(t)).collect();
            let mut faces_of: BTreeMap<(VertexId, VertexId), usize> = BTreeMap::new();
            let mut used = BTreeSet::new();
            for t in &kept {
                for s in 0..3 {
                    let (a, b) = (t[s], t[(s + 1) % 3]);
                    *faces_of.entry((a.min(b), a.max(b))).or_default() += 1;
                    used.insert(a);
                }
            }
            prop_assert_eq!(info.vertices, nv as u64);
            prop_assert_eq!(info.faces, triangles.len() as u64);
            prop_assert_eq!(info.degenerate_faces, (triangles.len() - kept.len()) as u64);
            prop_assert_eq!(info.isolated_vertices, (nv - used.len()) as u64);
            prop_assert_eq!(info.edges, faces_of.len() as u64);
            let count = |f: &dyn Fn(usize) -> bool| faces_of.values().filter(|&&k| f(k)).count() as u64;
            prop_assert_eq!(info.boundary_edges, count(&|k| k == 1));
            prop_assert_eq!(info.non_manifold_edges, count(&|k| k > 2));
            prop_assert_eq!(info.closed, count(&|k| k == 1) == 0);
            // Components: faces joined through shared vertices, by a depth-first search.
            let mut seen = vec![false; kept.len()];
            let mut components = 0;
            for start in 0..kept.len() {
                if seen[start] {
                    continue;
                }
                components += 1;
                seen[start] = true;
                let mut stack = vec![start];
                while let Some(f) = stack.pop() {
                    for g in 0..kept.len() {
                        if !seen[g] && kept[g].iter().any(|v| kept[f].contains(v)) {
                            seen[g] = true;
                            stack.push(g);
                        }
                    }
                }
            }
            prop_assert_eq!(info.components, components);
            prop_assert_eq!(info.per_component.len() as u64, components);
            let faces: u64 = info.per_component.iter().map(|c| c.faces).sum();
            prop_assert_eq!(faces, kept.len() as u64);
        }
    }

    /// A torus, built as a grid: closed, manifold, consistently oriented, genus 1.
    #[test]
    fn a_grid_torus_is_a_closed_surface_of_genus_one() {
        let mesh = crate::reeb::testing::torus(7, 4);
        let info = analyze(&mesh);
        assert_eq!((info.vertices, info.edges, info.faces), (28, 84, 56));
        assert!(info.closed && info.manifold && info.consistently_oriented);
        assert_eq!(info.orientable, Some(true));
        assert_eq!(info.euler_characteristic, 0);
        assert_eq!(info.genus, Some(1));
        assert_eq!(info.components, 1);
    }
}
