//! Holes: the boundary loops of a surface, and sealing them.
//!
//! Handle and tunnel loops are defined for closed surfaces. A scan's holes are closed the way
//! the paper does it: each boundary loop (its *rim*) gets a new vertex at the centroid of
//! the rim's vertices, joined to every rim edge by a triangle, so the hole becomes a disk (a
//! cone) and the genus of the surface is unchanged. The edges of the cone are not edges of
//! the input: tightening weighs them so that no loop is shorter through a seal than around
//! it ([`Seals::penalty`]), and a loop that still crosses a seal is rerouted along the rim
//! ([`reroute`]), which keeps its homology class because the cone is a disk.
//!
//! Seal vertices are appended after the input's vertices, so every input id keeps its
//! meaning and a vertex is a seal exactly when its id is at least [`Seals::first`].

use std::collections::HashMap;
use std::path::Path;

use crate::error::{Element, Error, Position, Result};
use crate::mesh::{Mesh, VertexId};
use crate::topology::edges::EdgeTable;

/// How the loop computation treats a surface with boundary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HolePolicy {
    /// Seal every boundary loop with a cone over its centroid (the paper's way).
    #[default]
    Seal,
    /// Refuse a surface with boundary, naming a boundary edge.
    Error,
}

/// One boundary loop of the input.
#[derive(Debug, Clone, PartialEq)]
pub struct Hole {
    /// The rim's vertices in order (input ids), the first not repeated; consecutive ones,
    /// and the last with the first, are boundary edges.
    pub rim: Vec<VertexId>,
}

/// Where the seals of a sealed mesh are, for the stages that must tell them apart.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Seals {
    /// The first seal vertex: ids below it are the input's.
    pub first: VertexId,
    /// Added to the length of every edge at a seal vertex in tightening: the total length of
    /// the input's edges, so that a walk through a seal is longer than any walk around it.
    pub penalty: f64,
}

impl Seals {
    /// True when `v` (an id of the sealed mesh) is a seal vertex.
    pub fn is_seal(&self, v: VertexId) -> bool {
        v >= self.first
    }
}

/// The boundary loops of `mesh` (degenerate triangles ignored), in the order of their
/// smallest boundary edge; each rim runs against the orientation of the face on that edge,
/// so that a seal triangle `(rim[i], rim[i + 1], centroid)` agrees with its neighbour.
///
/// # Errors
/// An input error naming the vertex where two boundary loops touch (more than two boundary
/// edges meet): such a rim is not a simple loop, and a cone over it would not be a surface.
///
/// # Complexity
/// O(F log F) time (an edge table); 16 bytes per half-edge, freed on return.
pub fn boundary_loops(mesh: &Mesh, path: &Path) -> Result<Vec<Hole>> {
    let faces = &mesh.triangles[..];
    let degenerate = |t: &[u32; 3]| t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
    let table = EdgeTable::build(faces, |i| !degenerate(&faces[i]));
    // Each boundary edge directed as the rim runs (against its face).
    let mut boundary: Vec<(VertexId, VertexId)> = Vec::new();
    for sides in table.iter() {
        if let [h] = sides {
            let t = faces[h.face as usize];
            let (a, b) = (t[h.slot as usize], t[(h.slot as usize + 1) % 3]);
            boundary.push((b, a));
        }
    }
    if boundary.is_empty() {
        return Ok(Vec::new());
    }
    drop(table);
    let mut next: HashMap<VertexId, [VertexId; 2]> = HashMap::with_capacity(boundary.len());
    let mut degree: HashMap<VertexId, u32> = HashMap::with_capacity(boundary.len());
    for &(a, b) in &boundary {
        for (v, w) in [(a, b), (b, a)] {
            let d = degree.entry(v).or_insert(0);
            if *d < 2 {
                next.entry(v).or_insert([u32::MAX; 2])[*d as usize] = w;
            }
            *d += 1;
        }
    }
    if let Some(v) = boundary
        .iter()
        .flat_map(|&(a, b)| [a, b])
        .filter(|v| degree[v] != 2)
        .min()
    {
        return Err(Error::input(
            path,
            Element::at("vertex", v as u64),
            Position::Unknown,
            format!(
                "{} boundary edges meet at this vertex: two holes touch here, and a hole must be a simple loop to be sealed",
                degree[&v]
            ),
        ));
    }
    let mut on_rim: HashMap<VertexId, bool> = HashMap::with_capacity(degree.len());
    let mut holes = Vec::new();
    for &(a, b) in &boundary {
        if on_rim.contains_key(&a) {
            continue;
        }
        let mut rim = vec![a];
        on_rim.insert(a, true);
        let (mut prev, mut cur) = (a, b);
        while cur != a {
            rim.push(cur);
            on_rim.insert(cur, true);
            let [x, y] = next[&cur];
            let step = if x != prev { x } else { y };
            prev = cur;
            cur = step;
        }
        holes.push(Hole { rim });
    }
    Ok(holes)
}

/// `mesh` with every hole sealed: a vertex at the centroid of each rim (appended after the
/// input's vertices, in the order of `holes`) and a fan of triangles from it to the rim
/// (appended after the input's triangles). The arrays come from the mesh's store.
pub fn seal(mesh: &Mesh, holes: &[Hole]) -> (Mesh, Seals) {
    let store = mesh.positions.store();
    let extra_faces: usize = holes.iter().map(|h| h.rim.len()).sum();
    let mut positions = store.with_capacity(mesh.positions.len() + holes.len());
    positions.extend_from_slice(&mesh.positions);
    let mut triangles = store.with_capacity(mesh.triangles.len() + extra_faces);
    triangles.extend_from_slice(&mesh.triangles);
    let first = mesh.positions.len() as VertexId;
    let mut penalty = 0.0;
    let faces = &mesh.triangles[..];
    for t in faces {
        for k in 0..3 {
            penalty += distance(&mesh.positions, t[k], t[(k + 1) % 3]);
        }
    }
    for (i, hole) in holes.iter().enumerate() {
        let mut c = [0.0; 3];
        for &v in &hole.rim {
            let p = mesh.positions[v as usize];
            for k in 0..3 {
                c[k] += p[k];
            }
        }
        positions.push(c.map(|x| x / hole.rim.len() as f64));
        let apex = first + i as VertexId;
        for k in 0..hole.rim.len() {
            triangles.push([hole.rim[k], hole.rim[(k + 1) % hole.rim.len()], apex]);
        }
    }
    let sealed = Mesh {
        positions,
        triangles,
        polygons: mesh.polygons,
    };
    // Each interior edge was counted twice: `penalty` is at least the total edge length.
    (sealed, Seals { first, penalty })
}

fn distance(positions: &[[f64; 3]], a: VertexId, b: VertexId) -> f64 {
    let (p, q) = (positions[a as usize], positions[b as usize]);
    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
}

/// Rewrites a closed walk of the sealed mesh so that it uses input edges only: each visit
/// `a, s, b` of a seal vertex `s` becomes the shorter way from `a` to `b` around the rim of
/// `s`'s hole, which is homotopic to it (the cone is a disk). Returns whether it changed.
///
/// `rims[s - seals.first]` is the rim of seal `s`. Consecutive repeats that the rewrite
/// creates are merged, so the result is a closed walk again.
pub fn reroute(
    walk: &mut Vec<VertexId>,
    seals: &Seals,
    rims: &[Hole],
    positions: &[[f64; 3]],
) -> bool {
    let Some(start) = walk.iter().position(|&v| !seals.is_seal(v)) else {
        return false;
    };
    if !walk.iter().any(|&v| seals.is_seal(v)) {
        return false;
    }
    // Start at an input vertex, so that every seal visit has both neighbours in the walk.
    walk.rotate_left(start);
    let n = walk.len();
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let v = walk[i];
        if !seals.is_seal(v) {
            out.push(v);
            continue;
        }
        let (a, b) = (walk[i - 1], walk[(i + 1) % n]);
        let rim = &rims[(v - seals.first) as usize].rim;
        let at = |x: VertexId| rim.iter().position(|&r| r == x);
        let (Some(ia), Some(ib)) = (at(a), at(b)) else {
            // Every neighbour of a seal vertex is on its rim; keep the walk if not.
            out.push(v);
            continue;
        };
        let m = rim.len();
        let forward: Vec<VertexId> = (1..(ib + m - ia) % m).map(|k| rim[(ia + k) % m]).collect();
        let backward: Vec<VertexId> = (1..(ia + m - ib) % m)
            .map(|k| rim[(ia + m - k) % m])
            .collect();
        let len = |inner: &[VertexId]| -> f64 {
            let mut path = vec![a];
            path.extend_from_slice(inner);
            path.push(b);
            path.windows(2)
                .map(|w| distance(positions, w[0], w[1]))
                .sum()
        };
        if ia == ib {
            continue;
        }
        if len(&forward) <= len(&backward) {
            out.extend(forward);
        } else {
            out.extend(backward);
        }
    }
    out.dedup();
    while out.len() > 1 && out.first() == out.last() {
        out.pop();
    }
    *walk = out;
    true
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeSet;

    use super::*;
    use crate::topology::analyze;

    /// A grid torus with its first grid square (two triangles, corners 0, n, n + 1, 1)
    /// taken out: one hole of four rim vertices.
    fn holed(m: usize, n: usize) -> Mesh {
        let torus = crate::reeb::testing::torus(m, n);
        Mesh {
            positions: torus.positions.clone(),
            triangles: torus.triangles[2..].to_vec().into(),
            polygons: torus.polygons - 2,
        }
    }

    #[test]
    fn a_sealed_hole_closes_the_surface_and_keeps_its_genus() {
        let (m, n) = (6, 4);
        let mesh = holed(m, n);
        let holes = boundary_loops(&mesh, "t".as_ref()).unwrap();
        assert_eq!(holes.len(), 1);
        let rim: BTreeSet<VertexId> = holes[0].rim.iter().copied().collect();
        let square = [0, 1, n as VertexId, n as VertexId + 1];
        assert_eq!(rim, square.into_iter().collect());
        let before = analyze(&mesh);
        assert_eq!((before.boundary_edges, before.closed), (4, false));
        let (sealed, seals) = seal(&mesh, &holes);
        assert_eq!(seals.first as usize, m * n);
        let after = analyze(&sealed);
        assert!(after.closed && after.manifold && after.consistently_oriented);
        assert_eq!(after.genus, Some(1));
        assert_eq!(after.vertices as usize, m * n + 1);
        assert_eq!(after.faces as usize, 2 * m * n - 2 + 4);
    }

    #[test]
    fn a_walk_through_a_seal_is_rerouted_along_input_edges() {
        let (m, n) = (6, 4);
        let mesh = holed(m, n);
        let holes = boundary_loops(&mesh, "t".as_ref()).unwrap();
        let (sealed, seals) = seal(&mesh, &holes);
        let s = seals.first;
        let mut edges = BTreeSet::new();
        for t in mesh.triangles.iter() {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                edges.insert((a.min(b), a.max(b)));
            }
        }
        // Opposite corners 0 and n + 1 of the square through the seal, then along the ring
        // i = 1 (n + 1, ..., 2n - 1, n) and back to 0.
        let n32 = n as VertexId;
        let mut walk: Vec<VertexId> = vec![0, s];
        walk.extend((1..n32).map(|j| n32 + j));
        walk.push(n32);
        let positions = sealed.positions.to_vec();
        assert!(reroute(&mut walk, &seals, &holes, &positions));
        assert!(walk.iter().all(|&v| !seals.is_seal(v)), "{walk:?}");
        for k in 0..walk.len() {
            let (a, b) = (walk[k], walk[(k + 1) % walk.len()]);
            assert!(edges.contains(&(a.min(b), a.max(b))), "{walk:?}: {a}-{b}");
        }
        // A walk without a seal is left alone.
        let mut plain = vec![0, n32, n32 + 1, 1];
        assert!(!reroute(&mut plain, &seals, &holes, &positions));
        assert_eq!(plain, vec![0, n32, n32 + 1, 1]);
    }
}
