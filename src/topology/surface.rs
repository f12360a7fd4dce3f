//! One closed component as the loop computation needs it: oriented outward, with its
//! rotation system, its vertices numbered in sweep order.
//!
//! The Reeb sweep walks around each vertex in the cyclic order of its neighbours, and the
//! push-offs of Step 4 must know which side of the surface is the exterior. A [`Surface`] is
//! a closed, connected, orientable 2-manifold component with local vertex ids, triangles
//! oriented counter-clockwise seen from outside, and for every vertex its neighbours in that
//! counter-clockwise order.
//!
//! Local ids follow the height along the sweep direction ([`Surface::extract_ordered`]; ties
//! by input id), so that the sweep, the union-finds and the shortest-path trees walk the
//! arrays nearly front to back: on a 20M-triangle mesh, coherent access is what keeps the
//! sweep at memory speed instead of cache-miss speed. [`Surface::extract`] keeps the input
//! order instead (ties of any later height then break by input id all the same).
//!
//! The rotation system is built in linear time straight from the input orientation (each
//! face `(a, b, c)` says that around `a`, `b` is followed by `c`), which also checks that the
//! component is closed, manifold and consistently oriented. Only when that check fails does
//! the extraction fall back to the general path: a sort of all edges, which names the first
//! boundary or non-manifold edge, and a parity union-find that re-orients faces.
//!
//! [`Surface::extract_all`] builds every component at once and in sweep positions from the
//! start (the faces bucketed by the height of their lowest vertex, the components found from
//! the rings in sweep order): on a 20M-triangle mesh, where the file's order and the sweep's
//! are unrelated, that keeps the writes within a moving window instead of one cache miss per
//! half-edge.

use crate::error::{Element, Error, Position, Result};
use crate::mesh::{CompactMesh, Mesh, Points, Positions, VertexId};
use crate::storage::{sort, Array, Store};
use crate::topology::edges::EdgeTable;
use crate::topology::unionfind::ParityUnionFind;
use crate::topology::Components;

/// A closed, connected, orientable, outward-oriented triangle surface with its rotation
/// system.
///
/// Half-edge `h` in `link_start[v]..link_start[v + 1]` runs from `v` to `link[h]`; the
/// neighbours of `v` are listed counter-clockwise seen from outside, so that triangle
/// `(v, link[h], link[h + 1])` (cyclically) is a face.
#[derive(Debug, Clone)]
pub struct Surface {
    /// The input vertex id of each local vertex.
    pub global: Array<VertexId>,
    /// Positions of the local vertices (single precision when the input's are exactly).
    pub positions: Positions,
    /// Triangles in local ids, counter-clockwise seen from outside. Empty for the surfaces
    /// of [`Surface::extract_all`] (the pipeline's), which keep only the rings: later steps
    /// walk the rings, and [`Surface::faces`] lists the same faces.
    pub triangles: Array<[u32; 3]>,
    /// CSR offsets of each vertex's neighbours in `link`.
    pub link_start: Array<u32>,
    /// Neighbours of every vertex, counter-clockwise.
    pub link: Array<u32>,
    /// Faces whose orientation disagreed with the majority and were flipped.
    pub reoriented_faces: u64,
    /// The seal vertices when holes of the input were sealed ([`crate::topology::holes`]),
    /// in the ids of `global`.
    pub seals: Option<crate::topology::holes::Seals>,
    /// An upper bound on [`Surface::edge_span`] when the extraction measured one on the way
    /// (for the rings as extracted: their neighbour sets, which reorientation keeps).
    pub(crate) span: Option<u32>,
}

/// Orderable bits of a height: the order of [`f64::total_cmp`] as an integer order.
fn height_key(h: f64) -> u64 {
    let b = h.to_bits();
    if b >> 63 == 1 {
        !b
    } else {
        b | 1 << 63
    }
}

/// The height whose [`height_key`] is `k`.
#[cfg(test)]
fn key_height(k: u64) -> f64 {
    f64::from_bits(if k >> 63 == 1 { k & !(1 << 63) } else { !k })
}

impl Surface {
    /// The largest difference between the local ids of an edge's two ends (or an upper
    /// bound on it, measured during the extraction): how far below a vertex its lower
    /// neighbours can be, which sizes the sweep's ring buffer of vertex slots.
    pub fn edge_span(&self) -> u32 {
        self.span.unwrap_or_else(|| {
            let (link, start) = (&self.link, &self.link_start);
            (0..start.len().saturating_sub(1))
                .map(|v| {
                    let ring = &link[start[v] as usize..start[v + 1] as usize];
                    ring.iter().fold(v as u32, |a, &w| a.max(w)) - v as u32
                })
                .max()
                .unwrap_or(0)
        })
    }

    /// The number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// The store the surface's arrays come from (where later stages put theirs).
    pub fn store(&self) -> &Store {
        self.positions.store()
    }

    /// The neighbours of `v`, counter-clockwise.
    pub fn neighbours(&self, v: u32) -> &[u32] {
        &self.link[self.link_start[v as usize] as usize..self.link_start[v as usize + 1] as usize]
    }

    /// The half-edges leaving `v`.
    pub fn half_edges(&self, v: u32) -> std::ops::Range<u32> {
        self.link_start[v as usize]..self.link_start[v as usize + 1]
    }

    /// The number of faces: a third of the half-edges (known without `triangles`).
    pub fn face_count(&self) -> usize {
        self.link.len() / 3
    }

    /// The faces from the rings, each once from its smallest vertex, counter-clockwise seen
    /// from outside: `(v, link[h], link[h + 1])` with `v` below both (the faces of
    /// `triangles`, in the order [`Surface::extract_all_ordered`] lists them when the input
    /// faced outward).
    pub fn faces(&self) -> impl Iterator<Item = [u32; 3]> + '_ {
        ring_faces(&self.link_start, &self.link)
    }

    /// The genus, from the Euler characteristic of a closed orientable surface.
    pub fn genus(&self) -> u32 {
        let chi =
            self.vertex_count() as i64 - self.link.len() as i64 / 2 + self.face_count() as i64;
        ((2 - chi) / 2) as u32
    }

    /// Extracts component `component` of `mesh` (numbered by [`crate::topology::components`]),
    /// local ids in the order of the input ids.
    ///
    /// # Errors
    /// An input error naming the first offending element when the component is not a closed
    /// orientable 2-manifold (boundary edge, edge with more than two faces, vertex whose
    /// faces form several fans, odd cycle of orientations).
    ///
    /// # Complexity
    /// Linear time and about 30 bytes per triangle when the component is consistently
    /// oriented; otherwise O(F log F) time (a sort of half-edges) and about 60 bytes per
    /// triangle more.
    pub fn extract(
        mesh: &Mesh,
        labels: &Components,
        component: u32,
        path: &std::path::Path,
    ) -> Result<Surface> {
        Surface::build(mesh, labels, component, path, None)
    }

    /// [`Surface::extract`] with local ids in the order of height along the unit vector
    /// `direction` (ties by input id): local id = sweep position.
    ///
    /// # Errors
    /// As [`Surface::extract`].
    ///
    /// # Complexity
    /// As [`Surface::extract`], plus a sort of 16-byte keys (sorted runs and a merge when
    /// they exceed the store's budget).
    pub fn extract_ordered(
        mesh: &Mesh,
        labels: &Components,
        component: u32,
        path: &std::path::Path,
        direction: [f64; 3],
    ) -> Result<Surface> {
        Surface::build(mesh, labels, component, path, Some(direction))
    }

    /// Every component of `mesh` at once, each as [`Surface::extract_ordered`] gives it (in
    /// component order, as `labels` numbers them).
    ///
    /// When the mesh is closed, manifold and consistently oriented everywhere, the surfaces
    /// are built in sweep order directly, for all components in one pass over each array
    /// (`labels` is then not read); otherwise [`Surface::extract_ordered`] extracts each
    /// component (and names the offending element or re-orients).
    ///
    /// # Errors
    /// As [`Surface::extract`], for the first offending component.
    pub fn extract_all_ordered(
        mesh: &Mesh,
        labels: &Components,
        path: &std::path::Path,
        direction: [f64; 3],
    ) -> Result<Vec<Surface>> {
        match extract_all_consistent(mesh, direction, true) {
            Some(surfaces) => Ok(surfaces),
            None => (0..labels.count)
                .map(|c| Surface::extract_ordered(mesh, labels, c, path, direction))
                .collect(),
        }
    }

    /// [`Surface::extract_all_ordered`] with the components of [`crate::topology::components`],
    /// which are only labelled when the general path needs them: on a closed, manifold,
    /// consistently oriented mesh the components come out of the rings in sweep order, at a
    /// fraction of the cost of a union-find over the faces in input order. The surfaces'
    /// `triangles` are left empty: the rings are the surface ([`Surface::faces`]), and not
    /// writing the list saves 12 bytes a face and 0.15 s on 21.87M triangles.
    ///
    /// # Errors
    /// As [`Surface::extract`], for the first offending component.
    pub fn extract_all(
        mesh: &Mesh,
        path: &std::path::Path,
        direction: [f64; 3],
    ) -> Result<Vec<Surface>> {
        match extract_all_consistent(mesh, direction, false) {
            Some(surfaces) => Ok(surfaces),
            None => Surface::extract_all_general(mesh, path, direction),
        }
    }

    /// The fast path of [`Surface::extract_all`] alone, on positions of either precision
    /// (for a caller that narrowed its mesh's positions, [`Positions::narrow`]): `None` when
    /// some component is not closed, manifold and consistently oriented, and the general
    /// path (with its errors naming the element) must run on the mesh.
    pub fn extract_all_closed(
        positions: Points,
        triangles: &[[u32; 3]],
        store: &Store,
        direction: [f64; 3],
    ) -> Option<Vec<Surface>> {
        extract_consistent_in(
            positions,
            Faces::Borrowed(triangles),
            None,
            store,
            direction,
            false,
        )
        .ok()
    }

    /// [`Surface::extract_all_closed`] on a mesh it owns, as
    /// [`crate::pipeline::find_loops_owned`] runs it: the positions read in the precision
    /// they carry ([`CompactMesh`]), the triangles mapped to sweep positions in place and
    /// freed once bucketed, which takes 8 bytes a face off the extraction's peak and one of
    /// the two passes that map the faces. `Err` gives the mesh back for the general path, its
    /// triangles in their input order and ids, its positions the same values in double
    /// precision.
    pub fn extract_all_closed_owned(
        mesh: CompactMesh,
        direction: [f64; 3],
    ) -> std::result::Result<Vec<Surface>, Box<Mesh>> {
        let CompactMesh {
            positions,
            triangles,
            polygons,
        } = mesh;
        let store = positions.store().clone();
        let degree = degrees(&store, positions.len(), &triangles);
        let heights = match positions.points() {
            Points::Single(p) => measure(p, &degree, direction),
            Points::Double(p) => measure(p, &degree, direction),
        };
        let (faces, measured) = (Faces::Owned(triangles), Some((degree, heights)));
        let points = positions.points();
        extract_consistent_in(points, faces, measured, &store, direction, false).map_err(|t| {
            Box::new(Mesh {
                positions: positions.into_double(),
                triangles: t.expect("owned triangles come back"),
                polygons,
            })
        })
    }

    /// The general path of [`Surface::extract_all`], without trying the fast one first (for
    /// a caller whose [`Surface::extract_all_closed`] returned `None`).
    ///
    /// # Errors
    /// As [`Surface::extract_all`].
    pub fn extract_all_general(
        mesh: &Mesh,
        path: &std::path::Path,
        direction: [f64; 3],
    ) -> Result<Vec<Surface>> {
        let labels = crate::topology::components(mesh);
        (0..labels.count)
            .map(|c| {
                let mut s = Surface::extract_ordered(mesh, &labels, c, path, direction)?;
                s.triangles = s.store().with_capacity(0);
                Ok(s)
            })
            .collect()
    }

    fn build(
        mesh: &Mesh,
        labels: &Components,
        component: u32,
        path: &std::path::Path,
        direction: Option<[f64; 3]>,
    ) -> Result<Surface> {
        let store = mesh.positions.store().clone();
        let in_component = |v: usize| labels.of_vertex[v] == component;
        let global: Array<VertexId> = match direction {
            None => store
                .collect((0..mesh.positions.len() as u32).filter(|&v| in_component(v as usize))),
            Some(d) => {
                let height = |p: &[f64; 3]| p[0] * d[0] + p[1] * d[1] + p[2] * d[2];
                let keys: Array<[u64; 2]> = store.collect(
                    (0..mesh.positions.len())
                        .filter(|&v| in_component(v))
                        .map(|v| [height_key(height(&mesh.positions[v])), v as u64]),
                );
                let keys = sort::sort_records(keys, store.run_bytes());
                store.from_fn(keys.len(), |i| keys[i][1] as u32)
            }
        };
        let mut local: Array<u32> = store.filled(mesh.positions.len(), u32::MAX);
        for (i, &g) in global.iter().enumerate() {
            local[g as usize] = i as u32;
        }
        let mut triangles: Array<[u32; 3]> = store.collect(
            mesh.triangles
                .iter()
                .filter(|t| labels.of_triangle(t) == Some(component))
                .map(|t| t.map(|v| local[v as usize])),
        );
        drop(local);
        let positions =
            Positions::gather(&store, global.len(), |i| mesh.positions[global[i] as usize]);
        let bad = |element: String, reason: String| {
            Error::input(path, Element::named(&element), Position::Unknown, reason)
        };
        let name = |v: u32| global[v as usize];

        let n = positions.len();
        let mut reoriented = 0u64;
        let (link_start, mut link) = match rotation_system(&store, n, &triangles) {
            Ok(r) => r,
            Err(_) => {
                reoriented = orient(&mut triangles, component, &bad, &name)?;
                match rotation_system(&store, n, &triangles) {
                    Ok(r) => r,
                    Err(v) => {
                        return Err(bad(
                            format!("vertex {}", name(v)),
                            format!("non-manifold vertex in component {component}: its faces form more than one fan"),
                        ))
                    }
                }
            }
        };

        orient_outward(positions.points(), &mut triangles, &link_start, &mut link);
        Ok(Surface {
            global,
            positions,
            triangles,
            link_start,
            link,
            reoriented_faces: reoriented,
            seals: None,
            span: None,
        })
    }
}

/// [`Surface::extract_all_ordered`] when every component is closed, manifold and consistently
/// oriented, with the components found on the way; `None` when one is not (the caller then
/// takes the general path, which names the offending element or re-orients).
///
/// Everything is built in sweep positions straight away, so that the large arrays are written
/// front to back or within a window that moves up with the sweep: one sweep order for all
/// vertices (a bucket sort of (height, id) records by height, then a sort of each bucket in
/// cache), whose restriction to a component is that component's order; the faces bucketed by
/// the block of their lowest vertex; the rotation-system pairs of each bucket, whose vertices
/// all lie within a level set's width of the block; the rings, chained vertex by vertex; the
/// components, by a union-find over the rings in sweep order as they are chained. Scattering into sweep order from the input order instead costs a
/// cache miss per half-edge on a 20M-triangle mesh, and a union-find in input order one per
/// face.
fn extract_all_consistent(
    mesh: &Mesh,
    direction: [f64; 3],
    with_triangles: bool,
) -> Option<Vec<Surface>> {
    extract_consistent_in(
        (&mesh.positions).into(),
        Faces::Borrowed(&mesh.triangles),
        None,
        mesh.positions.store(),
        direction,
        with_triangles,
    )
    .ok()
}

/// The input triangles as the fast path gets them.
enum Faces<'a> {
    /// The caller's, left as they are: bucketed into an array of their own.
    Borrowed(&'a [[u32; 3]]),
    /// The caller's to spend: mapped to sweep positions in place, then bucketed with their
    /// input positions and freed; rebuilt in their input order and ids when the fast path
    /// fails.
    Owned(Array<[u32; 3]>),
}

/// [`extract_all_consistent`] on positions of either precision, arrays from `store`. On
/// failure, the owned triangles come back as they came in.
fn extract_consistent_in(
    points: Points,
    triangles: Faces,
    measured: Option<(Array<u32>, Heights)>,
    store: &Store,
    direction: [f64; 3],
    with_triangles: bool,
) -> std::result::Result<Vec<Surface>, Option<Array<[u32; 3]>>> {
    match points {
        Points::Single(p) => {
            extract_consistent_with(p, triangles, measured, store, direction, with_triangles)
        }
        Points::Double(p) => {
            extract_consistent_with(p, triangles, measured, store, direction, with_triangles)
        }
    }
}

/// Positions as the extraction reads them: one instance of it per precision, so that its
/// passes over all the vertices carry no test of the precision (measured: 0.15 s of 3.1 on
/// 21.87M triangles, through [`Points`]).
trait Coords: Copy {
    fn len(&self) -> usize;
    fn at(&self, i: usize) -> [f64; 3];
    fn each(&self) -> impl Iterator<Item = [f64; 3]> + '_;
    /// The positions of `order`, in that order.
    fn gather(&self, store: &Store, order: &[u32]) -> Positions;
}

impl Coords for &[[f64; 3]] {
    fn len(&self) -> usize {
        <[_]>::len(self)
    }
    #[inline]
    fn at(&self, i: usize) -> [f64; 3] {
        self[i]
    }
    fn each(&self) -> impl Iterator<Item = [f64; 3]> + '_ {
        self.iter().copied()
    }
    fn gather(&self, store: &Store, order: &[u32]) -> Positions {
        // Gathered rather than scattered: random reads overlap, random writes to fresh
        // memory do not.
        Positions::gather(store, order.len(), |i| self[order[i] as usize])
    }
}

impl Coords for &[[f32; 3]] {
    fn len(&self) -> usize {
        <[_]>::len(self)
    }
    #[inline]
    fn at(&self, i: usize) -> [f64; 3] {
        self[i].map(f64::from)
    }
    fn each(&self) -> impl Iterator<Item = [f64; 3]> + '_ {
        self.iter().map(|p| p.map(f64::from))
    }
    fn gather(&self, store: &Store, order: &[u32]) -> Positions {
        Positions::Single(store.from_fn(order.len(), |i| self[order[i] as usize]))
    }
}

/// Whether a face has three distinct vertices (the others are left out).
#[inline]
fn proper(t: &[u32; 3]) -> bool {
    t[0] != t[1] && t[1] != t[2] && t[0] != t[2]
}

/// The number of proper faces at each vertex, in input ids (where a face's vertices are near
/// each other in memory); a vertex of none is left out of the surfaces.
fn degrees(store: &Store, nv: usize, triangles: &[[u32; 3]]) -> Array<u32> {
    let mut degree: Array<u32> = store.zeroed(nv);
    {
        let degree: &mut [u32] = &mut degree;
        for t in triangles.iter().filter(|t| proper(t)) {
            for &v in t {
                degree[v as usize] += 1;
            }
        }
    }
    degree
}

/// Whether the rings of a surface point inward, read off its lowest vertex when that is
/// certain; `None` leaves it to the enclosed volume ([`orient_outward_rings`]). `points`
/// and the rings are in sweep positions; `mag` bounds `|p0 d0| + |p1 d1| + |p2 d2|` over all
/// vertices.
///
/// Why it holds: let `v` be vertex 0, the lowest along `d`. When its rounded height is below
/// the next vertex's by more than the roundings of any two heights (each within `3.01 u mag`,
/// `u` the unit roundoff), it is lower than every other vertex for certain, so no part of
/// the surface is below it and the side of the surface just below `v` is outside the solid.
/// Its link then lies in the open half-space above `v`; seen from `v`, on an embedded
/// surface, it is a simple closed curve around the inside, and so is its central projection
/// onto the plane at height 1 above `v`: the polygon of the points `(w - v) / t_w`, `t_w`
/// the height of the neighbour `w` above `v`. Faces that point outward go around that
/// polygon clockwise seen from above (as around the apex of a cone), so its signed area,
/// `sum c_k / (t_k t_(k+1))` with `c_k = d . ((w_k - v) x (w_(k+1) - v))` over the ring, is
/// negative. Each term is computed to a relative error below `1e-8` of its magnitudes
/// (differences and products of doubles, the heights `t` at least `1e-6` of theirs), so a
/// sum beyond `1e-6` of the magnitudes has the sign of the exact one.
///
/// This replaces a pass over all the faces that summed their volume roughly (0.15-0.3 s of
/// the Reeb stage on 21.87M triangles) with work on one ring. On an embedded surface the
/// answer is the volume's; on one that intersects itself the two can differ, and the
/// volume has no better claim there.
fn lowest_inward(
    points: Points,
    link_start: &[u32],
    link: &[u32],
    d: [f64; 3],
    mag: f64,
) -> Option<bool> {
    if points.len() < 2 || link_start.len() < 2 {
        return None;
    }
    let v = points.get(0);
    let (h0, h1) = (height_along(v, d), height_along(points.get(1), d));
    // 16 EPSILON is 32 u, well above the 6.02 u mag of two heights' roundings.
    let gap = h1 - h0;
    if gap.is_nan() || gap <= 16.0 * f64::EPSILON * mag {
        return None;
    }
    let ring = &link[link_start[0] as usize..link_start[1] as usize];
    let k = ring.len();
    if !(3..=1 << 20).contains(&k) {
        return None;
    }
    let ad = d.map(f64::abs);
    let offset = |w: u32| {
        let p = points.get(w as usize);
        [p[0] - v[0], p[1] - v[1], p[2] - v[2]]
    };
    // The height above v and its magnitudes; `None` unless well away from zero (and from
    // the subnormal range, where roundings are absolute).
    let lift = |a: [f64; 3]| {
        let t = height_along(a, d);
        let m = ad[0] * a[0].abs() + ad[1] * a[1].abs() + ad[2] * a[2].abs();
        (m > 1e-100 && t > 1e-6 * m).then_some(t)
    };
    let (mut sum, mut size) = (0.0f64, 0.0f64);
    let mut a = offset(ring[k - 1]);
    let mut ta = lift(a)?;
    for &w in ring {
        let b = offset(w);
        let tb = lift(b)?;
        let c = triple(d, a, b);
        let (aa, ab) = (a.map(f64::abs), b.map(f64::abs));
        let magnitude = ad[0] * (aa[1] * ab[2] + aa[2] * ab[1])
            + ad[1] * (aa[0] * ab[2] + aa[2] * ab[0])
            + ad[2] * (aa[0] * ab[1] + aa[1] * ab[0]);
        if magnitude.is_nan() || magnitude <= 1e-280 {
            return None;
        }
        let s = ta * tb;
        sum += c / s;
        size += (magnitude + c.abs()) / s;
        (a, ta) = (b, tb);
    }
    (size.is_finite() && sum.abs() > 1e-6 * size).then_some(sum > 0.0)
}

/// The height of `p` along `d`.
#[inline(always)]
fn height_along(p: [f64; 3], d: [f64; 3]) -> f64 {
    p[0] * d[0] + p[1] * d[1] + p[2] * d[2]
}

/// The number of vertices with faces and the range of their heights.
#[derive(Debug, Clone, Copy)]
struct Heights {
    n: usize,
    lo: f64,
    hi: f64,
    finite: bool,
    /// The largest `|p0 d0| + |p1 d1| + |p2 d2|`, which bounds the heights' roundings.
    mag: f64,
}

impl Heights {
    fn new() -> Heights {
        Heights {
            n: 0,
            lo: f64::INFINITY,
            hi: f64::NEG_INFINITY,
            finite: true,
            mag: 0.0,
        }
    }

    #[inline(always)]
    fn add(&mut self, p: [f64; 3], d: [f64; 3]) {
        let h = height_along(p, d);
        self.n += 1;
        (self.lo, self.hi) = (self.lo.min(h), self.hi.max(h));
        self.finite &= h.is_finite();
        let m = (p[0] * d[0]).abs() + (p[1] * d[1]).abs() + (p[2] * d[2]).abs();
        self.mag = self.mag.max(m);
    }
}

/// The [`Heights`] of the vertices with faces (a pass over the positions, which are
/// single precision when the input allows: 12 bytes a vertex to read).
fn measure(points: impl Coords, degree: &[u32], direction: [f64; 3]) -> Heights {
    let mut heights = Heights::new();
    for (p, &g) in points.each().zip(degree) {
        if g > 0 {
            heights.add(p, direction);
        }
    }
    heights
}

fn extract_consistent_with(
    points: impl Coords,
    input: Faces,
    measured: Option<(Array<u32>, Heights)>,
    store: &Store,
    direction: [f64; 3],
    with_triangles: bool,
) -> std::result::Result<Vec<Surface>, Option<Array<[u32; 3]>>> {
    let store = store.clone();
    let borrowed = match input {
        Faces::Borrowed(t) => Some(t),
        Faces::Owned(_) => None,
    };
    let triangles: &[[u32; 3]] = match &input {
        Faces::Borrowed(t) => t,
        Faces::Owned(t) => t,
    };
    let nv = points.len();
    let (
        degree,
        Heights {
            n,
            lo,
            hi,
            finite,
            mag,
        },
    ) = measured.unwrap_or_else(|| {
        let degree = degrees(&store, nv, triangles);
        let heights = measure(points, &degree, direction);
        (degree, heights)
    });
    let height = |p: [f64; 3]| height_along(p, direction);
    let mut order: Array<u32> = store.zeroed(n);
    // Every vertex has a sweep position when every vertex has a face: then every entry is
    // written, and the fill is spared.
    let mut rank: Array<u32> = if n == nv {
        store.zeroed(nv)
    } else {
        store.filled(nv, u32::MAX)
    };
    let mut link_start: Array<u32> = store.zeroed(n + 1);
    {
        let (order, rank, start): (&mut [u32], &mut [u32], &mut [u32]) =
            (&mut order, &mut rank, &mut link_start);
        // The degree rides along in the low half of each record (ids are unique, so it never
        // decides the order), which spares a random read of `degree` per vertex in sweep
        // order.
        let record = |v: usize, h: f64| [height_key(h), (v as u64) << 32 | degree[v] as u64];
        let mut i = 0;
        let mut emit = |sorted: &[[u64; 2]]| {
            for k in sorted {
                order[i] = (k[1] >> 32) as u32;
                rank[(k[1] >> 32) as usize] = i as u32;
                start[i + 1] = start[i] + k[1] as u32;
                i += 1;
            }
        };
        if n as u64 * 16 <= store.run_bytes() && finite && hi > lo && (hi - lo).is_finite() {
            // Bucketed linearly in the height (the float bits crowd most heights into a few
            // exponents), a few thousand records a bucket, straight from the positions; each
            // bucket is then sorted, and read out, while it is in cache.
            let buckets = (n >> 11).next_power_of_two().clamp(1, 1 << 12);
            let scale = buckets as f64 / (hi - lo);
            let bucket = |h: f64| (((h - lo) * scale) as usize).min(buckets - 1);
            let mut bounds = vec![0usize; buckets + 1];
            for (p, &g) in points.each().zip(degree.iter()) {
                if g > 0 {
                    bounds[bucket(height(p)) + 1] += 1;
                }
            }
            for b in 0..buckets {
                bounds[b + 1] += bounds[b];
            }
            let mut next = bounds.clone();
            let mut keys: Array<[u64; 2]> = store.zeroed(n);
            for (v, (p, &g)) in points.each().zip(degree.iter()).enumerate() {
                if g > 0 {
                    let h = height(p);
                    let at = &mut next[bucket(h)];
                    keys[*at] = record(v, h);
                    *at += 1;
                }
            }
            let largest = bounds.windows(2).map(|w| w[1] - w[0]).max().unwrap_or(0);
            // Skewed heights leave a large bucket, whose scratch space is an array.
            let mut scratch: Array<[u64; 2]> = if largest <= 1 << 16 {
                store.from_vec(vec![[0u64; 2]; largest])
            } else {
                store.zeroed(largest)
            };
            for w in bounds.windows(2) {
                let run = &mut keys[w[0]..w[1]];
                sort::sort_pairs_in(run, &mut scratch[..w[1] - w[0]]);
                emit(run);
            }
        } else {
            // Sized first: grown by doubling, the array would be copied and faulted in twice
            // over.
            let mut keys: Array<[u64; 2]> = store.zeroed(n);
            for (k, v) in keys.iter_mut().zip((0..nv).filter(|&v| degree[v] > 0)) {
                *k = record(v, height(points.at(v)));
            }
            // Sorted as pairs, so that ties of height break by id.
            let keys = if n as u64 * 16 <= store.run_bytes() {
                sort::sort_pairs(keys)
            } else {
                sort::sort_records(keys, store.run_bytes())
            };
            emit(&keys);
        }
    }

    // Faces in sweep positions, bucketed by the block of their lowest vertex. Owned
    // triangles are mapped in place by the pass that counts the buckets (so that the scatter
    // reads no `rank` again), which also notes each face's bucket in input order (2 bytes);
    // they are then scattered, stably, and spent (their memory takes the rings): from there
    // on the extraction holds 14 bytes a face of them instead of 24 (the input triangles and
    // the bucketed faces). Replaying the buckets in input order finds each input face among
    // the bucketed ones: the input comes back from the two on failure, and each component's
    // first face. Degenerate faces (left in input ids) go to a last bucket of their own.
    // Blocks of 2^14 vertices, larger past 2^29 vertices so that a bucket fits 2 bytes.
    let shift = 14u32.max((u32::BITS - (n as u32).leading_zeros()).saturating_sub(15));
    let nblocks = (n >> shift) + 1;
    debug_assert!(nblocks < u16::MAX as usize);
    let block = |s: &[u32; 3]| (s[0].min(s[1]).min(s[2]) >> shift) as usize;
    let mut bounds = vec![0usize; nblocks + 2];
    // The highest vertex of a face in each bucket: how far up its pairs reach.
    let mut reach = vec![0u32; nblocks];
    let mut span = 0u32;
    let (mut faces, owned, rank) = {
        let r: &[u32] = &rank;
        let swept = |t: &[u32; 3]| t.map(|v| r[v as usize]);
        // Every two corners of a face are an edge, so the largest spread of a face's
        // positions is the largest of an edge's: the sweep's [`Surface::edge_span`], here
        // for two operations a face instead of the sweep's pass over the rings (0.12 s on
        // 21.87M triangles).
        let count = |bounds: &mut [usize], reach: &mut [u32], span: &mut u32, s: &[u32; 3]| {
            let b = block(s);
            bounds[b + 1] += 1;
            let top = s[0].max(s[1]).max(s[2]);
            reach[b] = reach[b].max(top);
            *span = (*span).max(top - s[0].min(s[1]).min(s[2]));
        };
        match input {
            Faces::Borrowed(t) => {
                for t in t.iter().filter(|t| proper(t)) {
                    count(&mut bounds, &mut reach, &mut span, &swept(t));
                }
                for b in 0..=nblocks {
                    bounds[b + 1] += bounds[b];
                }
                let mut next = bounds.clone();
                let mut faces: Array<[u32; 3]> = store.zeroed(bounds[nblocks]);
                let out: &mut [[u32; 3]] = &mut faces;
                for s in t.iter().filter(|t| proper(t)).map(swept) {
                    let at = &mut next[block(&s)];
                    out[*at] = s;
                    *at += 1;
                }
                (faces, None, Some(rank))
            }
            Faces::Owned(mut t) => {
                let mut tags: Array<u16> = store.zeroed(t.len());
                for (x, tag) in t.iter_mut().zip(tags.iter_mut()) {
                    if proper(x) {
                        *x = swept(x);
                        count(&mut bounds, &mut reach, &mut span, x);
                        *tag = block(x) as u16;
                    } else {
                        bounds[nblocks + 1] += 1;
                        *tag = nblocks as u16;
                    }
                }
                // Only the borrowed input's components need it further on.
                drop(rank);
                for b in 0..=nblocks {
                    bounds[b + 1] += bounds[b];
                }
                let mut next = bounds.clone();
                let mut faces: Array<[u32; 3]> = store.zeroed(t.len());
                let out: &mut [[u32; 3]] = &mut faces;
                for (s, &tag) in t.iter().zip(tags.iter()) {
                    let at = &mut next[tag as usize];
                    out[*at] = *s;
                    *at += 1;
                }
                (faces, Some((tags, t)), None)
            }
        }
    };
    let mapped = bounds[nblocks];
    // The spent input triangles' memory takes the rings (as large: 3 ids a face), which
    // spares faulting in a fresh array.
    let (tags, spent) = match owned {
        Some((tags, t)) => (Some(tags), Some(t)),
        None => (None, None),
    };

    // (from, to) successor pairs per vertex, from << 32 | to: face (a, b, c) says that
    // around a, b is followed by c. Then chained into rings, block by block: once the faces
    // of buckets 0..=b are in, every vertex of block b has all its pairs (its faces' lowest
    // vertices are not above it). So the pairs only need to be held from the lowest vertex
    // not yet chained up to the highest vertex reached so far: a window of the half-edges,
    // kept in a ring buffer that stays in cache, instead of 8 bytes per half-edge written to
    // fresh memory and read back.
    let start: &[u32] = &link_start;
    let half_edges = start[n] as usize;
    let mut window = 0usize;
    let mut top = 0u32;
    for (b, &r) in reach.iter().enumerate() {
        top = top.max(r);
        let first = (b << shift).min(n);
        window = window.max((start[(top as usize + 1).min(n)] - start[first]) as usize);
    }
    let cap = window.next_power_of_two();
    // Where the window is no smaller than the array (a mesh with faces that span most of the
    // sweep), the pairs are indexed directly.
    let (cap, mask) = if cap < half_edges {
        (cap, cap - 1)
    } else {
        (half_edges, usize::MAX)
    };
    let mut pairs: Array<u64> = store.zeroed(cap);
    // Every ring is written before it is read (a failed one is not read at all).
    let mut link: Array<u32> = match spent {
        Some(t) => t.recast(half_edges),
        None => store.zeroed(half_edges),
    };
    // The degrees are spent: their array holds the fill positions.
    let mut fill = degree;
    fill.truncate(n);
    fill.copy_from_slice(&start[..n]);
    let chained = 'rings: {
        let pairs: &mut [u64] = &mut pairs;
        let fill: &mut [u32] = &mut fill;
        let (ring_out, order): (&mut [u32], &[u32]) = (&mut link, &order);
        let mut wrapped: Vec<u64> = Vec::new();
        for b in 0..nblocks {
            for s in &faces[bounds[b]..bounds[b + 1]] {
                for k in 0..3 {
                    let v = s[k] as usize;
                    pairs[fill[v] as usize & mask] =
                        (s[(k + 1) % 3] as u64) << 32 | s[(k + 2) % 3] as u64;
                    fill[v] += 1;
                }
            }
            for v in (b << shift).min(n)..((b + 1) << shift).min(n) {
                let range = start[v] as usize..start[v + 1] as usize;
                let lo = range.start & mask;
                let group = if lo + range.len() <= cap {
                    &mut pairs[lo..lo + range.len()]
                } else {
                    wrapped.clear();
                    wrapped.extend_from_slice(&pairs[lo..]);
                    wrapped.extend_from_slice(&pairs[..range.len() - (cap - lo)]);
                    &mut wrapped[..]
                };
                if chain(group, order, &mut ring_out[range.clone()]).is_none() {
                    break 'rings false;
                }
                // Its pairs are all in, so v's fill position is spent: the slot holds its
                // parent in the union-find of the components from now on.
                join_lower(fill, v, &ring_out[range]);
            }
        }
        true
    };
    drop(pairs);
    if !chained {
        drop(link);
        return Err(tags.map(|tags| restore_input(&store, &faces, &tags, &bounds, &order, mapped)));
    }
    let first_faces = match (borrowed, &rank, &tags) {
        (Some(triangles), Some(rank), _) => FirstFaces::Input(triangles, rank),
        (_, _, Some(tags)) => FirstFaces::Bucketed(&faces, tags, &bounds, nblocks),
        _ => unreachable!("borrowed triangles keep `rank`, owned ones have their buckets"),
    };
    let (count, comp) = components_in_sweep_order(&store, first_faces, fill);
    drop((rank, tags));
    // Without a triangle list to take their place, the bucketed faces are spent (12 bytes a
    // face less at the extraction's peak, which is the run's on large meshes).
    faces.truncate(mapped);
    let mut faces = Some(faces).filter(|_| with_triangles);
    let positions = points.gather(&store, &order);

    // One component: the bucketed faces' array takes its triangles (as many: one per three
    // half-edges), which spares faulting in a fresh one.
    let (parts, mut spare): (Vec<Parts>, _) = if count == 1 {
        drop(comp);
        (vec![(order, positions, link_start, link)], faces.take())
    } else {
        drop(faces.take());
        let parts = split_components(&store, count, &comp, &order, &positions, &link_start, &link);
        drop(positions);
        (parts, None)
    };
    let mut out = Vec::with_capacity(parts.len());
    for (global, positions, link_start, mut link) in parts {
        if !with_triangles {
            // One surface: its lowest vertex decides, unless that is too close to call.
            let lowest = (count == 1)
                .then(|| lowest_inward(positions.points(), &link_start, &link, direction, mag))
                .flatten();
            match lowest {
                Some(inward) => {
                    debug_assert_eq!(
                        inward,
                        volume(positions.points(), ring_faces(&link_start, &link)) < 0.0,
                        "the lowest vertex and the volume disagree"
                    );
                    if inward {
                        reverse_rings(&link_start, &mut link);
                    }
                }
                None => orient_outward_rings(positions.points(), &link_start, &mut link),
            }
            out.push(Surface {
                global,
                positions,
                triangles: store.with_capacity(0),
                link_start,
                link,
                reoriented_faces: 0,
                seals: None,
                span: Some(span),
            });
            continue;
        }
        // Each face once, counter-clockwise as the ring says.
        let mut triangles: Array<[u32; 3]> = match spare.take() {
            Some(faces) if faces.len() == link.len() / 3 => faces,
            _ => store.zeroed(link.len() / 3),
        };
        {
            let mut next = triangles.iter_mut();
            for f in ring_faces(&link_start, &link) {
                *next.next().expect("a face per three half-edges") = f;
            }
            debug_assert!(next.next().is_none());
        }
        orient_outward(positions.points(), &mut triangles, &link_start, &mut link);
        out.push(Surface {
            global,
            positions,
            triangles,
            link_start,
            link,
            reoriented_faces: 0,
            seals: None,
            span: Some(span),
        });
    }
    Ok(out)
}

/// The input triangles back from the bucketed faces: the first `mapped` (the proper ones)
/// back in input ids (`order`), in input order: the buckets (`tags`, starting at `bounds`)
/// replayed as the stable scatter filled them.
fn restore_input(
    store: &Store,
    faces: &[[u32; 3]],
    tags: &[u16],
    bounds: &[usize],
    order: &[u32],
    mapped: usize,
) -> Array<[u32; 3]> {
    let mut next = bounds.to_vec();
    store.from_fn(tags.len(), |i| {
        let b = tags[i] as usize;
        let k = next[b];
        next[b] += 1;
        if k < mapped {
            faces[k].map(|s| order[s as usize])
        } else {
            faces[k]
        }
    })
}

/// Chains the successor pairs `from << 32 | to` of one vertex into its ring, starting at the
/// neighbour of smallest input id (`order` gives it), as the rotation system of the input ids
/// has it: the faces and the sweep's first items then come out as they always have. `None`
/// when the pairs are not one cycle in which each neighbour comes once (a boundary, a
/// non-manifold edge or vertex, or faces oriented against each other).
#[inline(always)]
fn chain(group: &mut [u64], order: &[u32], ring: &mut [u32]) -> Option<()> {
    let d = group.len();
    if d <= 8 {
        return chain_small::<8>(group, order, ring);
    }
    if d <= 16 {
        return chain_small::<16>(group, order, ring);
    }
    let from = |p: u64| (p >> 32) as u32;
    let start = group
        .iter()
        .map(|&p| from(p))
        .min_by_key(|&w| order[w as usize])?;
    // The successor of x: a scan without branches for small rings, a search otherwise. Which
    // of two equal `from`s a scan finds does not matter: a repeated `from` makes the chain
    // come back to an earlier neighbour before `d` steps, or never, and fail either way.
    const SMALL: usize = 16;
    let mut small = [u64::MAX; SMALL];
    if d <= SMALL {
        small[..d].copy_from_slice(group);
    } else {
        group.sort_unstable();
    }
    let successor = |x: u32| -> Option<u32> {
        if d <= SMALL {
            let mut found = u64::MAX;
            for &p in &small[..d] {
                if from(p) == x {
                    found = p;
                }
            }
            (found != u64::MAX).then_some(found as u32)
        } else {
            let i = group.partition_point(|&p| from(p) < x);
            group.get(i).filter(|&&p| from(p) == x).map(|&p| p as u32)
        }
    };
    let mut x = start;
    for (k, slot) in ring.iter_mut().enumerate() {
        *slot = x;
        x = successor(x)?;
        // Back at the start before all d faces were passed: several cycles (or a repeated
        // neighbour); not back after d: no cycle through the start.
        if (x == start) != (k + 1 == d) {
            return None;
        }
    }
    Some(())
}

/// [`chain`] for rings of at most `W` neighbours: every pair's successor found at once, by
/// comparisons of fixed length that compile to a few vector instructions, and then a walk
/// over the pairs' indices. The result is the same, `None` included: a walk that passes every
/// pair once before it is back at the start can only exist when the `from`s are distinct
/// (two equal ones would have the same predecessor index, the lowest match), and then each
/// pair's successor is the one the scan finds.
#[inline(always)]
fn chain_small<const W: usize>(group: &[u64], order: &[u32], ring: &mut [u32]) -> Option<()> {
    let d = group.len();
    // Sweep positions are below u32::MAX, so the padding matches nothing.
    let mut from = [u32::MAX; W];
    let mut to = [u32::MAX; W];
    for (k, &p) in group.iter().enumerate() {
        from[k] = (p >> 32) as u32;
        to[k] = p as u32;
    }
    let mut next = [0u8; W];
    for (n, &t) in next.iter_mut().zip(&to) {
        let mut m = 0u32;
        for (j, &f) in from.iter().enumerate() {
            m |= ((f == t) as u32) << j;
        }
        // 32 when nothing matches: not a pair's index.
        *n = m.trailing_zeros() as u8;
    }
    // The first pair of smallest input id, as `min_by_key` picks it.
    let mut start = 0;
    let mut best = order[*from.first()? as usize];
    for (k, &f) in from.iter().enumerate().take(d).skip(1) {
        let o = order[f as usize];
        if o < best {
            (best, start) = (o, k);
        }
    }
    let mut x = start;
    for (k, slot) in ring.iter_mut().enumerate() {
        *slot = from[x];
        x = next[x] as usize;
        if x >= d || (x == start) != (k + 1 == d) {
            return None;
        }
    }
    Some(())
}

/// One step of the union-find over the rings in sweep positions: joins `v` (ring `ring`) to
/// its lower neighbours, which were met recently and whose sets' roots are at hand. Called
/// for every vertex in increasing order; `parent` is read and written only below `v` and at
/// `v`, which lets its array hold other data above `v` until then.
///
/// One lower neighbour per run of them is enough: consecutive neighbours share an edge, so
/// the lower ones of a run are joined already (by induction, the sets are the components of
/// the vertices below `v`).
#[inline(always)]
fn join_lower(parent: &mut [u32], v: usize, ring: &[u32]) {
    // Roots are the lowest vertices of their sets, so parents only point down.
    let find = |parent: &mut [u32], mut x: u32| {
        while parent[x as usize] != x {
            let grand = parent[parent[x as usize] as usize];
            parent[x as usize] = grand;
            x = grand;
        }
        x
    };
    // Higher vertices have not been joined yet: v is alone until here.
    parent[v] = v as u32;
    let mut root = v as u32;
    let mut join = |parent: &mut [u32], w: u32| {
        let r = find(parent, w);
        if r != root {
            let (lo, hi) = (r.min(root), r.max(root));
            parent[hi as usize] = lo;
            root = lo;
        }
    };
    let d = ring.len();
    if d > 64 || d == 0 {
        for &w in ring {
            if (w as usize) < v {
                join(parent, w);
            }
        }
        return;
    }
    let mut low = 0u64;
    for (k, &w) in ring.iter().enumerate() {
        low |= (((w as usize) < v) as u64) << k;
    }
    let full = u64::MAX >> (64 - d);
    // The first neighbour of each run (one run that goes all around: any).
    let mut firsts = if low == full {
        1
    } else {
        low & !(low << 1 | low >> (d - 1)) & full
    };
    while firsts != 0 {
        let k = firsts.trailing_zeros() as usize;
        firsts &= firsts - 1;
        join(parent, ring[k]);
    }
}

/// Where the components' first faces in the input order are found.
enum FirstFaces<'a> {
    /// The input triangles in input ids, and the sweep position of each input vertex.
    Input(&'a [[u32; 3]], &'a [u32]),
    /// The faces bucketed in sweep positions, the bucket of each input face in input order,
    /// where each bucket starts, and the number of the degenerate faces' bucket.
    Bucketed(&'a [[u32; 3]], &'a [u16], &'a [usize], usize),
}

/// The components of the rings in sweep positions, from the union-find of [`join_lower`] run
/// over every vertex: their number, and each vertex's, numbered in the order of each
/// component's first face in the input (as [`crate::topology::components`] numbers them).
fn components_in_sweep_order(
    store: &Store,
    faces: FirstFaces,
    mut sets: Array<u32>,
) -> (u32, Array<u32>) {
    let n = sets.len();
    let parent: &mut [u32] = &mut sets;
    // Every parent is below its vertex, so one pass up gives every vertex its root.
    let mut count = 0u32;
    for i in 0..n {
        parent[i] = parent[parent[i] as usize];
        count += (parent[i] == i as u32) as u32;
    }
    if count > 1 {
        let mut label: Array<u32> = store.filled(n, u32::MAX);
        match faces {
            FirstFaces::Input(triangles, rank) => {
                let mut next = 0;
                for t in triangles {
                    if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                        let r = parent[rank[t[0] as usize] as usize] as usize;
                        if label[r] == u32::MAX {
                            label[r] = next;
                            next += 1;
                            if next == count {
                                break;
                            }
                        }
                    }
                }
            }
            FirstFaces::Bucketed(faces, tags, bounds, degenerate) => {
                // The input faces in input order, found by replaying the stable scatter.
                let mut next = bounds.to_vec();
                let mut seen = 0;
                for &tag in tags {
                    let b = tag as usize;
                    let t = faces[next[b]];
                    next[b] += 1;
                    if b == degenerate {
                        continue;
                    }
                    let r = parent[t[0] as usize] as usize;
                    if label[r] == u32::MAX {
                        label[r] = seen;
                        seen += 1;
                        if seen == count {
                            break;
                        }
                    }
                }
            }
        }
        for p in parent.iter_mut() {
            *p = label[*p as usize];
        }
    }
    (count, sets)
}

/// One component's input ids, positions, ring offsets and rings.
type Parts = (Array<VertexId>, Positions, Array<u32>, Array<u32>);

/// Splits arrays in the sweep positions of all vertices into each component's, in local ids
/// (the position among the component's vertices): every array is read front to back and each
/// component's is written front to back.
fn split_components(
    store: &Store,
    count: u32,
    comp: &[u32],
    order: &[u32],
    positions: &Positions,
    link_start: &[u32],
    link: &[u32],
) -> Vec<Parts> {
    let ncomp = count as usize;
    let mut local: Array<u32> = store.zeroed(order.len());
    let (mut sizes, mut half_edges) = (vec![0usize; ncomp], vec![0usize; ncomp]);
    for i in 0..order.len() {
        let c = comp[i] as usize;
        local[i] = sizes[c] as u32;
        sizes[c] += 1;
        half_edges[c] += (link_start[i + 1] - link_start[i]) as usize;
    }
    let mut parts: Vec<(Array<VertexId>, Array<u32>, Array<u32>)> = (0..ncomp)
        .map(|c| {
            let mut start: Array<u32> = store.with_capacity(sizes[c] + 1);
            start.push(0);
            (
                store.with_capacity(sizes[c]),
                start,
                store.with_capacity(half_edges[c]),
            )
        })
        .collect();
    let local: &[u32] = &local;
    for i in 0..order.len() {
        let (global, start, ring) = &mut parts[comp[i] as usize];
        global.push(order[i]);
        for &w in &link[link_start[i] as usize..link_start[i + 1] as usize] {
            ring.push(local[w as usize]);
        }
        start.push(ring.len() as u32);
    }
    // Each component's positions in the precision of the whole.
    fn split<T: bytemuck::Pod>(
        store: &Store,
        sizes: &[usize],
        comp: &[u32],
        rows: &[T],
    ) -> Vec<Array<T>> {
        let mut out: Vec<Array<T>> = sizes.iter().map(|&n| store.with_capacity(n)).collect();
        for (&c, &r) in comp.iter().zip(rows) {
            out[c as usize].push(r);
        }
        out
    }
    let positions: Vec<Positions> = match positions {
        Positions::Single(p) => split(store, &sizes, comp, p)
            .into_iter()
            .map(Positions::Single)
            .collect(),
        Positions::Double(p) => split(store, &sizes, comp, p)
            .into_iter()
            .map(Positions::Double)
            .collect(),
    };
    parts
        .into_iter()
        .zip(positions)
        .map(|((global, start, ring), pos)| (global, pos, start, ring))
        .collect()
}

/// The signed volume enclosed by the faces, six times over.
fn volume(positions: Points, faces: impl Iterator<Item = [u32; 3]>) -> f64 {
    match positions {
        Points::Single(p) => volume_of(p, faces),
        Points::Double(p) => volume_of(p, faces),
    }
}

/// [`volume`] for one precision (a pass over all the faces: no test of it per vertex).
fn volume_of(positions: impl Coords, faces: impl Iterator<Item = [u32; 3]>) -> f64 {
    faces
        .map(|t| {
            let [a, b, c] = t.map(|v| positions.at(v as usize));
            triple(a, b, c)
        })
        .sum()
}

/// Six times the signed volume of the tetrahedron of the origin and the face `(a, b, c)`.
#[inline(always)]
fn triple(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
        + a[2] * (b[0] * c[1] - b[1] * c[0])
}

/// Reverses every ring from the same first neighbour (the surface's faces all flip).
fn reverse_rings(link_start: &[u32], link: &mut [u32]) {
    for v in 0..link_start.len() - 1 {
        link[link_start[v] as usize..link_start[v + 1] as usize][1..].reverse();
    }
}

/// [`orient_outward`] for a surface known by its rings alone: the volume summed over the
/// faces of the rings as they are before any flip, the order in which `triangles` would list
/// them at that point, so the decision is the same to the last bit.
fn orient_outward_rings(positions: Points, link_start: &[u32], link: &mut [u32]) {
    if volume(positions, ring_faces(link_start, link)) < 0.0 {
        reverse_rings(link_start, link);
    }
}

/// Each face of the rings once, from its smallest vertex `v`, as `(v, link[h], link[h + 1])`
/// (cyclically): each face has one smallest vertex, so there are a third as many as
/// half-edges.
fn ring_faces<'a>(link_start: &'a [u32], link: &'a [u32]) -> impl Iterator<Item = [u32; 3]> + 'a {
    (0..link_start.len().saturating_sub(1)).flat_map(move |v| {
        let ring = &link[link_start[v] as usize..link_start[v + 1] as usize];
        let v = v as u32;
        (0..ring.len()).filter_map(move |k| {
            let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
            (v < a && v < b).then_some([v, a, b])
        })
    })
}

/// Flips the surface when its faces point inward (a negative enclosed volume): every face,
/// and every ring reversed from the same first neighbour.
fn orient_outward(
    positions: Points,
    triangles: &mut [[u32; 3]],
    link_start: &[u32],
    link: &mut [u32],
) {
    if volume(positions, triangles.iter().copied()) < 0.0 {
        for t in triangles.iter_mut() {
            t.swap(1, 2);
        }
        reverse_rings(link_start, link);
    }
}

/// The rotation system of `triangles` as they are oriented: per vertex, its neighbours in
/// the cyclic order the faces give. `Err(v)` names a vertex where that order is not a single
/// cycle in which each neighbour comes once (a boundary, a non-manifold edge or vertex, or
/// faces oriented against each other).
fn rotation_system(
    store: &Store,
    n: usize,
    triangles: &[[u32; 3]],
) -> std::result::Result<(Array<u32>, Array<u32>), u32> {
    let mut link_start: Array<u32> = store.zeroed(n + 1);
    for t in triangles {
        for &v in t {
            link_start[v as usize + 1] += 1;
        }
    }
    for i in 0..n {
        link_start[i + 1] += link_start[i];
    }
    // (from, to) successor pairs per vertex, then chained into a cycle.
    let mut pairs: Array<[u32; 2]> = store.zeroed(link_start[n] as usize);
    {
        let mut fill: Array<u32> = store.from_fn(n, |i| link_start[i]);
        for t in triangles {
            for k in 0..3 {
                let v = t[k] as usize;
                pairs[fill[v] as usize] = [t[(k + 1) % 3], t[(k + 2) % 3]];
                fill[v] += 1;
            }
        }
    }
    let mut link: Array<u32> = store.zeroed(pairs.len());
    for v in 0..n {
        let range = link_start[v] as usize..link_start[v + 1] as usize;
        let group = &mut pairs[range.clone()];
        group.sort_unstable();
        let d = group.len();
        if d == 0 {
            return Err(v as u32);
        }
        let start = group[0][0];
        let mut x = start;
        for k in 0..d {
            link[range.start + k] = x;
            x = match group.binary_search_by_key(&x, |p| p[0]) {
                Ok(i) => group[i][1],
                Err(_) => return Err(v as u32),
            };
            // Back at the start before all d faces were passed: several cycles (or a
            // repeated neighbour); not back after d: no cycle through the start.
            if (x == start) != (k + 1 == d) {
                return Err(v as u32);
            }
        }
    }
    Ok((link_start, link))
}

/// Checks that `triangles` form a closed edge-manifold orientable surface and flips the
/// minority of faces that disagree with their neighbours; returns how many were flipped.
fn orient(
    triangles: &mut [[u32; 3]],
    component: u32,
    bad: &impl Fn(String, String) -> Error,
    name: &impl Fn(u32) -> VertexId,
) -> Result<u64> {
    let table = EdgeTable::build(triangles, |_| true);
    let mut flips = ParityUnionFind::new(triangles.len());
    for sides in table.iter() {
        let (lo, hi) = (sides[0].lo(), sides[0].hi());
        match sides.len() {
            2 => {
                let same = sides[0].forward == sides[1].forward;
                if !flips.union(sides[0].face, sides[1].face, same as u8) {
                    return Err(bad(
                        format!("edge ({}, {})", name(lo), name(hi)),
                        format!(
                            "component {component} is not orientable (a Moebius band runs through this edge)"
                        ),
                    ));
                }
            }
            1 => {
                return Err(bad(
                    format!("edge ({}, {})", name(lo), name(hi)),
                    format!("component {component} has a boundary (this edge has one face); the loop computation needs closed surfaces"),
                ))
            }
            k => {
                return Err(bad(
                    format!("edge ({}, {})", name(lo), name(hi)),
                    format!("non-manifold edge with {k} faces in component {component}"),
                ))
            }
        }
    }
    let parity: Vec<u8> = (0..triangles.len() as u32)
        .map(|f| flips.find(f).1)
        .collect();
    let ones = parity.iter().filter(|&&p| p == 1).count();
    // Flip the minority, so that the report counts the faces that disagreed.
    let flip_value = if ones * 2 > parity.len() { 0 } else { 1 };
    let mut reoriented = 0;
    for (t, &p) in triangles.iter_mut().zip(&parity) {
        if p == flip_value {
            t.swap(1, 2);
            reoriented += 1;
        }
    }
    Ok(reoriented)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetra() -> Mesh {
        Mesh {
            positions: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
            ]
            .into(),
            // Inward-facing and one face flipped: both must be repaired.
            triangles: vec![[0, 1, 2], [0, 3, 1], [1, 3, 2], [0, 3, 2]].into(),
            polygons: 4,
        }
    }

    #[test]
    fn height_keys_order_as_total_cmp_and_invert() {
        let hs = [
            f64::NEG_INFINITY,
            -3.5,
            -0.0,
            0.0,
            1e-300,
            2.0,
            f64::INFINITY,
        ];
        for w in hs.windows(2) {
            assert!(height_key(w[0]) < height_key(w[1]));
        }
        for h in hs {
            assert_eq!(key_height(height_key(h)).to_bits(), h.to_bits());
        }
    }

    #[test]
    fn orients_outward_and_links_counter_clockwise() {
        let mesh = tetra();
        let labels = crate::topology::components(&mesh);
        let s = Surface::extract(&mesh, &labels, 0, "t".as_ref()).unwrap();
        assert_eq!(s.reoriented_faces, 1);
        assert_eq!(s.genus(), 0);
        // Face (0, 2, 1) is outward (normal -z); around 0 seen from outside, 2 then 1.
        for t in &s.triangles {
            let [a, b, c] = t.map(|v| s.positions.get(v as usize));
            let n = [
                (b[1] - a[1]) * (c[2] - a[2]) - (b[2] - a[2]) * (c[1] - a[1]),
                (b[2] - a[2]) * (c[0] - a[0]) - (b[0] - a[0]) * (c[2] - a[2]),
                (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]),
            ];
            let centroid = [0.25; 3];
            let out = (0..3).map(|k| n[k] * (a[k] - centroid[k])).sum::<f64>();
            assert!(out > 0.0, "face {t:?} points inward");
        }
        for v in 0..4u32 {
            let nb = s.neighbours(v);
            assert_eq!(nb.len(), 3);
            for k in 0..3 {
                let (x, y) = (nb[k], nb[(k + 1) % 3]);
                assert!(s.triangles.iter().any(|t| {
                    (0..3).any(|r| t[r] == v && t[(r + 1) % 3] == x && t[(r + 2) % 3] == y)
                }));
            }
            for h in s.half_edges(v) {
                let w = s.link[h as usize];
                assert!(s.neighbours(w).contains(&v));
            }
        }
    }

    /// Two outward tetrahedra and a vertex of no face; the second tetrahedron's first face
    /// comes first in the file, so it is component 0.
    fn two_tetrahedra() -> Mesh {
        let mut positions = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [9.0, 9.0, 9.0],
        ];
        positions.extend([
            [5.0, 0.0, 0.0],
            [6.0, 0.0, 0.0],
            [5.0, 1.0, 0.0],
            [5.0, 0.0, 1.0],
        ]);
        let t = |o: u32| {
            [
                [o, o + 2, o + 1],
                [o, o + 1, o + 3],
                [o + 1, o + 2, o + 3],
                [o, o + 3, o + 2],
            ]
        };
        let (a, b) = (t(0), t(5));
        Mesh {
            positions: positions.into(),
            triangles: vec![b[0], a[0], a[1], a[2], b[1], a[3], b[2], [4, 4, 1], b[3]].into(),
            polygons: 9,
        }
    }

    #[test]
    fn extract_all_keeps_the_rings_of_the_triangle_list() {
        // Outward and inward (every face flipped): the rings-only extraction orients as the
        // one with triangles, and its faces are that list, in order.
        let mut flipped = two_tetrahedra();
        for t in flipped.triangles.iter_mut() {
            t.swap(1, 2);
        }
        for mesh in [two_tetrahedra(), flipped] {
            let rings = Surface::extract_all(&mesh, "t".as_ref(), [0.3, 0.5, 0.8]).unwrap();
            let labels = crate::topology::components(&mesh);
            let full = Surface::extract_all_ordered(&mesh, &labels, "t".as_ref(), [0.3, 0.5, 0.8])
                .unwrap();
            assert_eq!(rings.len(), full.len());
            for (a, b) in rings.iter().zip(&full) {
                assert!(a.triangles.is_empty());
                assert_eq!(a.link, b.link);
                assert_eq!(a.face_count(), b.triangles.len());
                // The same faces (in another order where the input faced inward: the list is
                // flipped face by face, the rings are reversed).
                let mut faces: Vec<[u32; 3]> = a.faces().collect();
                let mut listed: Vec<[u32; 3]> = b
                    .triangles
                    .iter()
                    .map(|t| {
                        let k = (0..3).min_by_key(|&k| t[k]).unwrap();
                        [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
                    })
                    .collect();
                faces.sort_unstable();
                listed.sort_unstable();
                assert_eq!(faces, listed);
                // Outward: a positive enclosed volume.
                assert!(volume(a.positions.points(), a.faces()) > 0.0);
            }
        }
    }

    #[test]
    fn all_components_at_once_are_the_components_one_by_one() {
        let mesh = two_tetrahedra();
        let all = Surface::extract_all(&mesh, "t".as_ref(), [0.3, 0.5, 0.8]).unwrap();
        assert_eq!(all.len(), 2);
        // Component 0 holds the first face's vertices (5..9); the unused vertex 4 is nowhere.
        let mut g0: Vec<u32> = all[0].global.to_vec();
        g0.sort_unstable();
        assert_eq!(g0, [5, 6, 7, 8]);
        assert!(all.iter().all(|s| !s.global.contains(&4)));
        let labels = crate::topology::components(&mesh);
        for (c, s) in all.iter().enumerate() {
            // Local ids in height order: the heights do not decrease.
            let h: Vec<f64> = s
                .positions
                .points()
                .iter()
                .map(|p| 0.3 * p[0] + 0.5 * p[1] + 0.8 * p[2])
                .collect();
            assert!(h.windows(2).all(|w| w[0] <= w[1]), "{h:?}");
            let one =
                Surface::extract_ordered(&mesh, &labels, c as u32, "t".as_ref(), [0.3, 0.5, 0.8])
                    .unwrap();
            assert_eq!(s.global, one.global);
            assert_eq!(s.positions, one.positions);
            assert_eq!(s.link_start, one.link_start);
            assert_eq!(s.genus(), 0);
            // The same cyclic rings (the general path may start them elsewhere).
            for v in 0..4u32 {
                let (a, b) = (s.neighbours(v), one.neighbours(v));
                let k = b.iter().position(|&x| x == a[0]).unwrap();
                let turned: Vec<u32> = b[k..].iter().chain(&b[..k]).copied().collect();
                assert_eq!(a, &turned[..]);
            }
        }
    }

    #[test]
    fn the_measured_edge_span_is_the_largest_edge_of_one_component() {
        let mesh = hantun_gen::torus(&hantun_gen::TorusParams::default());
        let mesh = Mesh {
            positions: mesh.positions.into(),
            triangles: mesh.faces.into(),
            polygons: 0,
        };
        let dir = [0.3, 0.5, 0.8];
        let s = Surface::extract_all(&mesh, "t".as_ref(), dir).unwrap();
        let largest = (0..s[0].vertex_count() as u32)
            .flat_map(|v| s[0].neighbours(v).iter().map(move |&w| w.saturating_sub(v)))
            .max()
            .unwrap();
        assert!(largest > 1);
        assert_eq!(s[0].span, Some(largest));
        // The general path leaves it to a pass over the rings, with the same answer.
        let labels = crate::topology::components(&mesh);
        let g = Surface::extract_ordered(&mesh, &labels, 0, "t".as_ref(), dir).unwrap();
        assert_eq!((g.span, g.edge_span()), (None, largest));
    }

    #[test]
    fn owned_extraction_is_the_borrowed_one_and_gives_back_a_failing_mesh() {
        let mut mesh = two_tetrahedra();
        // A degenerate face between the others: left out, and put back on failure.
        mesh.triangles.push([6, 1, 6]);
        mesh.triangles.swap(3, 9);
        let dir = [0.3, 0.5, 0.8];
        let borrowed = Surface::extract_all(&mesh, "t".as_ref(), dir).unwrap();
        let owned = Surface::extract_all_closed_owned(mesh.clone().into(), dir).unwrap();
        assert_eq!(owned.len(), borrowed.len());
        for (a, b) in owned.iter().zip(&borrowed) {
            assert_eq!(a.global, b.global);
            assert_eq!(a.positions, b.positions);
            assert_eq!(a.link_start, b.link_start);
            assert_eq!(a.link, b.link);
            // The measured span bounds every edge's (two components: a bound, not the value).
            for v in 0..a.vertex_count() as u32 {
                for &w in a.neighbours(v) {
                    assert!(w <= v || w - v <= a.edge_span(), "{v} {w}");
                }
            }
        }
        // Open (a face gone), and with a face against its neighbours: the same mesh back.
        let mut open = mesh.clone();
        open.triangles = open
            .triangles
            .iter()
            .copied()
            .filter(|t| t[0] != 6)
            .collect();
        let mut flipped = mesh;
        flipped.triangles[5].swap(0, 1);
        for m in [open, flipped] {
            let back = Surface::extract_all_closed_owned(m.clone().into(), dir).unwrap_err();
            assert_eq!(*back, m);
        }
    }

    #[test]
    fn the_lowest_vertex_decides_the_orientation_only_when_it_is_certain() {
        // Inward (every face flipped), one component: the lowest vertex decides, and
        // outward it is after all (the volume, computed here, is positive).
        let mut mesh = tetra();
        mesh.triangles = vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]].into();
        let dir = [0.3, 0.5, 0.8];
        let mut inward = mesh.clone();
        for t in inward.triangles.iter_mut() {
            t.swap(1, 2);
        }
        let signed = |s: &Surface| {
            s.faces()
                .map(|f| {
                    let [a, b, c] = f.map(|v| s.positions.get(v as usize));
                    let (u, w) = (
                        [0, 1, 2].map(|k| b[k] - a[k]),
                        [0, 1, 2].map(|k| c[k] - a[k]),
                    );
                    let n = [
                        u[1] * w[2] - u[2] * w[1],
                        u[2] * w[0] - u[0] * w[2],
                        u[0] * w[1] - u[1] * w[0],
                    ];
                    (0..3).map(|k| n[k] * a[k]).sum::<f64>()
                })
                .sum::<f64>()
        };
        for m in [&mesh, &inward] {
            let s = &Surface::extract_all(m, "t".as_ref(), dir).unwrap()[0];
            assert!(signed(s) > 0.0);
            let mag = 1.6;
            let at =
                |link: &[u32]| lowest_inward(s.positions.points(), &s.link_start, link, dir, mag);
            assert_eq!(at(&s.link), Some(false));
            let mut flipped = s.link.clone();
            reverse_rings(&s.link_start, &mut flipped);
            assert_eq!(at(&flipped), Some(true));
        }
        // A torus, tilted: the same.
        let torus = hantun_gen::torus(&hantun_gen::TorusParams::default());
        let torus = Mesh {
            positions: torus.positions.into(),
            triangles: torus.faces.into(),
            polygons: 0,
        };
        let s = &Surface::extract_all(&torus, "t".as_ref(), dir).unwrap()[0];
        assert!(signed(s) > 0.0);
        let mag = s
            .positions
            .to_vec()
            .iter()
            .map(|p| (0..3).map(|k| (p[k] * dir[k]).abs()).sum::<f64>())
            .fold(0.0, f64::max);
        assert_eq!(
            lowest_inward(s.positions.points(), &s.link_start, &s.link, dir, mag),
            Some(false)
        );
        // The two lowest vertices at one height (a square's side along the sweep's normal
        // plane): no decision, the volume decides.
        let s = &Surface::extract_all(&mesh, "t".as_ref(), [0.0, 0.0, 1.0]).unwrap()[0];
        assert_eq!(
            lowest_inward(
                s.positions.points(),
                &s.link_start,
                &s.link,
                [0.0, 0.0, 1.0],
                1.0
            ),
            None
        );
        // Far from the origin, a tiny tetrahedron is lost in the roundings of the heights.
        let o = 1e9;
        let far: Vec<[f64; 3]> = mesh
            .positions
            .iter()
            .map(|p| p.map(|x| o + 1e-6 * x))
            .collect();
        let far = Mesh {
            positions: far.into(),
            ..mesh.clone()
        };
        let s = &Surface::extract_all(&far, "t".as_ref(), dir).unwrap()[0];
        assert_eq!(
            lowest_inward(s.positions.points(), &s.link_start, &s.link, dir, 1.6 * o),
            None
        );
    }

    #[test]
    fn all_at_once_refuses_an_open_surface_as_one_by_one_does() {
        let mut mesh = two_tetrahedra();
        mesh.triangles.pop();
        let e = Surface::extract_all(&mesh, "t".as_ref(), [0.3, 0.5, 0.8]).unwrap_err();
        assert!(e.to_string().contains("boundary"), "{e}");
    }

    #[test]
    fn open_surfaces_are_refused_with_the_edge() {
        let mut mesh = tetra();
        mesh.triangles.pop();
        let labels = crate::topology::components(&mesh);
        let e = Surface::extract(&mesh, &labels, 0, "t".as_ref()).unwrap_err();
        assert!(e.to_string().contains("boundary"), "{e}");
    }
}
