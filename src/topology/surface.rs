//! One closed component as the loop computation needs it: oriented outward, with its
//! rotation system.
//!
//! The Reeb sweep walks around each vertex in the cyclic order of its neighbours, and the
//! push-offs of Step 4 must know which side of the surface is the exterior. A [`Surface`] is
//! a closed, connected, orientable 2-manifold component with local vertex ids (in the order
//! of the input ids, so that ties of height broken by local id are broken by input id),
//! triangles oriented counter-clockwise seen from outside, and for every vertex its
//! neighbours in that counter-clockwise order.

use crate::error::{Element, Error, Position, Result};
use crate::mesh::{Mesh, VertexId};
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
    /// The input vertex id of each local vertex (increasing).
    pub global: Vec<VertexId>,
    /// Positions of the local vertices.
    pub positions: Vec<[f64; 3]>,
    /// Triangles in local ids, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    /// CSR offsets of each vertex's neighbours in `link`.
    pub link_start: Vec<u32>,
    /// Neighbours of every vertex, counter-clockwise.
    pub link: Vec<u32>,
    /// The reverse of each half-edge.
    pub twin: Vec<u32>,
    /// Faces whose orientation disagreed with the majority and were flipped.
    pub reoriented_faces: u64,
}

impl Surface {
    /// The number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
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

    /// Extracts component `component` of `mesh` (numbered by [`crate::topology::components`]).
    ///
    /// # Errors
    /// An input error naming the first offending element when the component is not a closed
    /// orientable 2-manifold (boundary edge, edge with more than two faces, vertex whose
    /// faces form several fans, odd cycle of orientations).
    ///
    /// # Complexity
    /// O(F log F) time (a sort of half-edges), about 60 bytes per triangle.
    pub fn extract(
        mesh: &Mesh,
        labels: &Components,
        component: u32,
        path: &std::path::Path,
    ) -> Result<Surface> {
        let mut global: Vec<VertexId> = (0..mesh.positions.len() as u32)
            .filter(|&v| labels.of_vertex[v as usize] == component)
            .collect();
        global.sort_unstable();
        let mut local = vec![u32::MAX; mesh.positions.len()];
        for (i, &g) in global.iter().enumerate() {
            local[g as usize] = i as u32;
        }
        let mut triangles: Vec<[u32; 3]> = mesh
            .triangles
            .iter()
            .filter(|t| labels.of_triangle(t) == Some(component))
            .map(|t| t.map(|v| local[v as usize]))
            .collect();
        let positions: Vec<[f64; 3]> = global.iter().map(|&g| mesh.positions[g as usize]).collect();
        let bad = |element: String, reason: String| {
            Error::input(path, Element::named(&element), Position::Unknown, reason)
        };
        let name = |v: u32| global[v as usize];

        // Edges: closed and edge-manifold; orientation by parity union-find.
        let table = EdgeTable::build(&triangles, |_| true);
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
        let mut reoriented = 0u64;
        let parity: Vec<u8> = (0..triangles.len() as u32)
            .map(|f| flips.find(f).1)
            .collect();
        let ones = parity.iter().filter(|&&p| p == 1).count();
        // Flip the minority, so that the report counts the faces that disagreed.
        let flip_value = if ones * 2 > parity.len() { 0 } else { 1 };
        for (t, &p) in triangles.iter_mut().zip(&parity) {
            if p == flip_value {
                t.swap(1, 2);
                reoriented += 1;
            }
        }
        // Outward: a positive enclosed volume.
        let volume: f64 = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| positions[v as usize]);
                a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                    + a[2] * (b[0] * c[1] - b[1] * c[0])
            })
            .sum();
        if volume < 0.0 {
            for t in &mut triangles {
                t.swap(1, 2);
            }
        }

        // Rotation system: each face (a, b, c) says that, around a, b is followed by c.
        let n = positions.len();
        let mut degree = vec![0u32; n + 1];
        for t in &triangles {
            for &v in t {
                degree[v as usize + 1] += 1;
            }
        }
        let mut link_start = degree;
        for i in 0..n {
            link_start[i + 1] += link_start[i];
        }
        // (from, to) successor pairs per vertex, then chained into a cycle.
        let mut pairs = vec![(0u32, 0u32); link_start[n] as usize];
        let mut fill = link_start.clone();
        for t in &triangles {
            for k in 0..3 {
                let v = t[k] as usize;
                pairs[fill[v] as usize] = (t[(k + 1) % 3], t[(k + 2) % 3]);
                fill[v] += 1;
            }
        }
        let mut link = vec![0u32; pairs.len()];
        for v in 0..n {
            let range = link_start[v] as usize..link_start[v + 1] as usize;
            let group = &mut pairs[range.clone()];
            group.sort_unstable();
            let d = group.len();
            let mut x = group[0].0;
            for k in 0..d {
                link[range.start + k] = x;
                let next = group.binary_search_by_key(&x, |p| p.0).map(|i| group[i].1);
                match next {
                    Ok(y) => x = y,
                    Err(_) => unreachable!(
                        "a closed edge-manifold surface has a successor for every neighbour"
                    ),
                }
                if k + 1 < d && x == group[0].0 {
                    return Err(bad(
                        format!("vertex {}", name(v as u32)),
                        format!("non-manifold vertex in component {component}: its faces form more than one fan"),
                    ));
                }
            }
        }

        // Twins: sort half-edges by undirected key; the two of each edge pair up.
        let mut keyed: Vec<(u64, u32)> = (0..n as u32)
            .flat_map(|v| {
                let link = &link;
                (link_start[v as usize]..link_start[v as usize + 1]).map(move |h| {
                    let w = link[h as usize];
                    let key = ((v.min(w) as u64) << 32) | v.max(w) as u64;
                    (key, h)
                })
            })
            .collect();
        keyed.sort_unstable();
        let mut twin = vec![0u32; keyed.len()];
        for pair in keyed.chunks_exact(2) {
            debug_assert_eq!(pair[0].0, pair[1].0);
            twin[pair[0].1 as usize] = pair[1].1;
            twin[pair[1].1 as usize] = pair[0].1;
        }
        Ok(Surface {
            global,
            positions,
            triangles,
            link_start,
            link,
            twin,
            reoriented_faces: reoriented,
        })
    }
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
            ],
            // Inward-facing and one face flipped: both must be repaired.
            triangles: vec![[0, 1, 2], [0, 3, 1], [1, 3, 2], [0, 3, 2]],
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
                let t = s.twin[h as usize];
                assert_eq!(s.link[t as usize], v);
                assert!(s.half_edges(w).contains(&t));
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
