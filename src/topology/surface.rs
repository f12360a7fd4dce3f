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

use crate::error::{Element, Error, Position, Result};
use crate::mesh::{Mesh, VertexId};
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
    /// Positions of the local vertices.
    pub positions: Array<[f64; 3]>,
    /// Triangles in local ids, counter-clockwise seen from outside.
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

impl Surface {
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

    /// The genus, from the Euler characteristic of a closed orientable surface.
    pub fn genus(&self) -> u32 {
        let chi =
            self.vertex_count() as i64 - self.link.len() as i64 / 2 + self.triangles.len() as i64;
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
    /// component order).
    ///
    /// The rotation system is built once for the whole mesh in input ids, where the faces of
    /// a file mostly name nearby vertices, so its writes stay local; each component then
    /// gathers its rings in sweep order. Only when the mesh is not closed, manifold and
    /// consistently oriented everywhere does it fall back to [`Surface::extract_ordered`]
    /// per component (which names the offending element or re-orients).
    ///
    /// # Errors
    /// As [`Surface::extract`], for the first offending component.
    pub fn extract_all_ordered(
        mesh: &Mesh,
        labels: &Components,
        path: &std::path::Path,
        direction: [f64; 3],
    ) -> Result<Vec<Surface>> {
        let store = mesh.positions.store().clone();
        let nv = mesh.positions.len();
        let links = {
            let kept: Array<[u32; 3]> = store.collect(
                mesh.triangles
                    .iter()
                    .filter(|t| labels.of_triangle(t).is_some())
                    .copied(),
            );
            rotation_system(&store, nv, &kept, true)
        };
        let Ok((old_start, old_link)) = links else {
            return (0..labels.count)
                .map(|c| Surface::extract_ordered(mesh, labels, c, path, direction))
                .collect();
        };
        // Sweep order within each component: one sort of (component, height, id).
        let d = direction;
        let height = |p: &[f64; 3]| p[0] * d[0] + p[1] * d[1] + p[2] * d[2];
        let keys: Array<[u64; 3]> = store.collect((0..nv).filter_map(|v| {
            let c = labels.of_vertex[v];
            (c != u32::MAX).then(|| [c as u64, height_key(height(&mesh.positions[v])), v as u64])
        }));
        let keys = sort::sort_records(keys, store.run_bytes());
        let mut local: Array<u32> = store.filled(nv, u32::MAX);
        let mut ranges = vec![0usize; labels.count as usize + 1];
        for (i, k) in keys.iter().enumerate() {
            ranges[k[0] as usize + 1] = i + 1;
        }
        for c in 0..labels.count as usize {
            ranges[c + 1] = ranges[c + 1].max(ranges[c]);
        }
        for c in 0..labels.count as usize {
            for i in ranges[c]..ranges[c + 1] {
                local[keys[i][2] as usize] = (i - ranges[c]) as u32;
            }
        }
        // Rings and positions scattered in input order, for all components in one pass: the
        // reads (rings, positions, the new ids of neighbours) stay local because files list
        // nearby vertices together, and scattered writes do not stall as scattered reads do.
        let ncomp = labels.count as usize;
        let size = |c: usize| ranges[c + 1] - ranges[c];
        let mut positions: Vec<Array<[f64; 3]>> =
            (0..ncomp).map(|c| store.zeroed(size(c))).collect();
        let mut starts: Vec<Array<u32>> = (0..ncomp).map(|c| store.zeroed(size(c) + 1)).collect();
        for g in 0..nv {
            let c = labels.of_vertex[g];
            if c != u32::MAX {
                let (c, i) = (c as usize, local[g] as usize);
                positions[c][i] = mesh.positions[g];
                starts[c][i + 1] = old_start[g + 1] - old_start[g];
            }
        }
        for st in starts.iter_mut() {
            for i in 1..st.len() {
                st[i] += st[i - 1];
            }
        }
        let mut links: Vec<Array<u32>> = starts
            .iter()
            .map(|st| store.zeroed(st[st.len() - 1] as usize))
            .collect();
        for g in 0..nv {
            let c = labels.of_vertex[g];
            if c != u32::MAX {
                let c = c as usize;
                let at = starts[c][local[g] as usize] as usize;
                let (a, b) = (old_start[g] as usize, old_start[g + 1] as usize);
                for (k, &w) in old_link[a..b].iter().enumerate() {
                    links[c][at + k] = local[w as usize];
                }
            }
        }
        drop((old_start, old_link, local));
        let mut out = Vec::with_capacity(ncomp);
        let parts = positions.into_iter().zip(starts).zip(links);
        for (c, ((positions, link_start), mut link)) in parts.enumerate() {
            let global: Array<VertexId> = store.from_fn(size(c), |i| keys[ranges[c] + i][2] as u32);
            let n = global.len();
            // Each face once, from its smallest vertex, counter-clockwise as the ring says.
            let mut triangles: Array<[u32; 3]> = store.with_capacity(link.len() / 3);
            for v in 0..n as u32 {
                let ring =
                    &link[link_start[v as usize] as usize..link_start[v as usize + 1] as usize];
                for k in 0..ring.len() {
                    let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
                    if v < a && v < b {
                        triangles.push([v, a, b]);
                    }
                }
            }
            orient_outward(&positions, &mut triangles, &link_start, &mut link);
            out.push(Surface {
                global,
                positions,
                triangles,
                link_start,
                link,
                reoriented_faces: 0,
                seals: None,
            });
        }
        Ok(out)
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
        let positions: Array<[f64; 3]> =
            store.from_fn(global.len(), |i| mesh.positions[global[i] as usize]);
        let bad = |element: String, reason: String| {
            Error::input(path, Element::named(&element), Position::Unknown, reason)
        };
        let name = |v: u32| global[v as usize];

        let n = positions.len();
        let mut reoriented = 0u64;
        let (link_start, mut link) = match rotation_system(&store, n, &triangles, false) {
            Ok(r) => r,
            Err(_) => {
                reoriented = orient(&mut triangles, component, &bad, &name)?;
                match rotation_system(&store, n, &triangles, false) {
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

        orient_outward(&positions, &mut triangles, &link_start, &mut link);
        Ok(Surface {
            global,
            positions,
            triangles,
            link_start,
            link,
            reoriented_faces: reoriented,
            seals: None,
        })
    }
}

/// Flips the surface when its faces point inward (a negative enclosed volume): every face,
/// and every ring reversed from the same first neighbour.
fn orient_outward(
    positions: &[[f64; 3]],
    triangles: &mut [[u32; 3]],
    link_start: &[u32],
    link: &mut [u32],
) {
    let volume: f64 = triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|v| positions[v as usize]);
            a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                + a[2] * (b[0] * c[1] - b[1] * c[0])
        })
        .sum();
    if volume < 0.0 {
        for t in triangles.iter_mut() {
            t.swap(1, 2);
        }
        for v in 0..link_start.len() - 1 {
            link[link_start[v] as usize..link_start[v + 1] as usize][1..].reverse();
        }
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
    allow_unused: bool,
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
            if allow_unused {
                continue;
            }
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
    fn orients_outward_and_links_counter_clockwise() {
        let mesh = tetra();
        let labels = crate::topology::components(&mesh);
        let s = Surface::extract(&mesh, &labels, 0, "t".as_ref()).unwrap();
        assert_eq!(s.reoriented_faces, 1);
        assert_eq!(s.genus(), 0);
        // Face (0, 2, 1) is outward (normal -z); around 0 seen from outside, 2 then 1.
        for t in &s.triangles {
            let [a, b, c] = t.map(|v| s.positions[v as usize]);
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

    #[test]
    fn open_surfaces_are_refused_with_the_edge() {
        let mut mesh = tetra();
        mesh.triangles.pop();
        let labels = crate::topology::components(&mesh);
        let e = Surface::extract(&mesh, &labels, 0, "t".as_ref()).unwrap_err();
        assert!(e.to_string().contains("boundary"), "{e}");
    }
}
