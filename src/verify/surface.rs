//! One component as the checker sees it: local vertex ids, holes sealed, faces oriented
//! outward by the checker itself, the annotation, and the walk "beside" a cycle that both
//! the push-offs and the intersection numbers are built from.

use crate::annotation::Annotation;
use crate::error::{Error, Result};
use crate::storage::{Array, Store};
use crate::topology::unionfind::UnionFind;

use super::geom::{self, cross, dot, norm, scale, sub, unit, Aabb, V3};

const NONE: u32 = u32::MAX;

/// A closed, oriented surface with local vertex ids: the input vertices of one component
/// (in increasing order of their global id), then one vertex per sealed hole.
///
/// Its tables of the component's size are [`Array`]s of the checker's store, which keeps
/// them on the heap within its budget and spills them to its work directory beyond.
pub(super) struct Surface {
    pub positions: Array<V3>,
    /// Triangles, oriented so that normals point out of the enclosed solid (as given for a
    /// surface of genus 0, which needs no orientation).
    pub triangles: Array<[u32; 3]>,
    /// The input (global) id of each local vertex that is not a sealing vertex.
    pub global: Array<u32>,
    /// Holes sealed with a vertex at the centroid of their boundary.
    pub sealed: usize,
    /// Unit outward normal of each triangle (zero for a triangle of zero area).
    pub normals: Array<V3>,
    /// Inradius of each triangle, the scale of its push-offs.
    pub inradius: Array<f64>,
    pub ann: Annotation,
    pub bbox: Aabb,
}

/// A point of the walk beside a cycle ([`Surface::beside`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Stop {
    /// Inside `face`, in the corner at vertex `at`.
    Corner { face: u32, at: u32 },
    /// On `edge`, a third of the way from vertex `at` to the other end.
    Crossing { edge: u32, at: u32 },
}

impl Surface {
    /// Builds the surface of one component from its input vertices (global ids, sorted)
    /// and triangles (global ids), sealing its holes when `open` (it has boundary edges),
    /// its tables allocated from `store`.
    ///
    /// `local[v]` is the local id of global vertex `v` (valid for this component's
    /// vertices).
    pub fn new(
        store: &Store,
        all_positions: &[V3],
        vertices: Array<u32>,
        triangles: impl Iterator<Item = [u32; 3]>,
        local: &[u32],
        component: usize,
        open: bool,
    ) -> Result<Surface> {
        let mut positions = store.collect(vertices.iter().map(|&v| all_positions[v as usize]));
        let mut tris = store.collect(triangles.map(|t| t.map(|v| local[v as usize])));
        let sealed = if open {
            seal(store, &mut positions, &mut tris)
        } else {
            0
        };
        let ann = Annotation::new_in(store, positions.len(), &tris);
        let bbox = Aabb::of(&positions);
        if ann.genus() == 0 {
            // Nothing to push off: classes alone (all null) are needed.
            return Ok(Surface {
                normals: store.with_capacity(0),
                inradius: store.with_capacity(0),
                positions,
                triangles: tris,
                global: vertices,
                sealed,
                ann,
                bbox,
            });
        }
        orient(store, &mut tris, &ann).map_err(|()| {
            Error::Internal(format!(
                "component {component}: faces cannot be oriented consistently"
            ))
        })?;
        let o = bbox.center();
        let volume: f64 = tris
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| sub(positions[v as usize], o));
                dot(a, cross(b, c))
            })
            .sum();
        let d = bbox.diagonal();
        if !volume.is_finite() || volume.abs() <= 1e-12 * d * d * d {
            return Err(Error::Unverifiable(format!(
                "component {component} encloses no volume (signed volume {:e}), so it has no inside and outside",
                volume / 6.0
            )));
        }
        if volume < 0.0 {
            for t in tris.iter_mut() {
                t.swap(1, 2);
            }
        }
        let mut normals: Array<V3> = store.zeroed(tris.len());
        let mut inradius: Array<f64> = store.zeroed(tris.len());
        for ((t, normal), r) in tris.iter().zip(normals.iter_mut()).zip(inradius.iter_mut()) {
            let [a, b, c] = t.map(|v| positions[v as usize]);
            let n = cross(sub(b, a), sub(c, a));
            let perimeter = norm(sub(b, a)) + norm(sub(c, b)) + norm(sub(a, c));
            *normal = unit(n).unwrap_or([0.0; 3]);
            *r = norm(n) / perimeter.max(1e-300);
        }
        Ok(Surface {
            positions,
            triangles: tris,
            global: vertices,
            sealed,
            normals,
            inradius,
            ann,
            bbox,
        })
    }

    /// The face on the left of the directed edge `u -> v` (the one that lists `u` then
    /// `v`), and its third vertex.
    pub fn left_of(&self, u: u32, v: u32) -> (u32, u32) {
        let e = self.ann.edge_id(u, v).expect("an edge of the surface");
        for f in self.ann.edge_faces(e) {
            let t = self.triangles[f as usize];
            for k in 0..3 {
                if t[k] == u && t[(k + 1) % 3] == v {
                    return (f, t[(k + 2) % 3]);
                }
            }
        }
        unreachable!("an oriented closed surface has a face on each side of each edge")
    }

    /// The walk beside the closed walk `walk`, on its left (faces are counterclockwise
    /// seen from outside), as a closed sequence of stops; each stop comes with the face
    /// that holds the segment from it to the next stop.
    ///
    /// At each vertex `v` of the walk, coming from `u` and going to `w`, it turns around
    /// `v` on the left from the face left of `u -> v` to the face left of `v -> w`, crossing
    /// each edge of `v` in between a third of the way out from `v`, then stops in the
    /// corner at `v` of the face left of `v -> w`, from where it runs beside the edge to
    /// `w`. It is a curve on the surface, off every vertex, that the walk can be slid onto
    /// without crossing anything: homotopic to the walk. A vertex where the walk turns
    /// back (`u == w`) is circled all the way round.
    ///
    /// The walk must be a closed walk of at least two vertices on this surface's edges.
    pub fn beside(&self, walk: &[u32]) -> Vec<(Stop, u32)> {
        let n = walk.len();
        let mut out = Vec::with_capacity(3 * n);
        let mut fan: Vec<(u32, u32)> = Vec::new(); // (crossed neighbour, face after it)
        for i in 0..n {
            let (u, v, w) = (walk[(i + n - 1) % n], walk[i], walk[(i + 1) % n]);
            // Counterclockwise from v -> w until the next edge is v -> u.
            fan.clear();
            let (f_out, mut a) = self.left_of(v, w);
            let mut face = f_out;
            let mut steps = 0;
            while a != u {
                fan.push((a, face));
                let (g, b) = self.left_of(v, a);
                face = g;
                a = b;
                steps += 1;
                assert!(steps <= self.positions.len(), "the fan of a vertex closes");
            }
            // Walk it in the opposite order, from the face left of u -> v (`face` now).
            for &(a, before) in fan.iter().rev() {
                let e = self.ann.edge_id(v, a).expect("a fan edge") as u32;
                out.push((Stop::Crossing { edge: e, at: v }, before));
            }
            out.push((Stop::Corner { face: f_out, at: v }, f_out));
        }
        out
    }

    /// The closed walk `walk` with every visit to a sealing vertex `c` (from `a` to `b`)
    /// replaced by the way from `a` to `b` around `c`, along the hole's boundary: a walk on
    /// input edges only, homologous to `walk` on the sealed surface (they differ by the
    /// boundary of some of the sealing faces). Two sealing vertices are never adjacent.
    pub fn avoid_seals(&self, walk: &[u32]) -> Vec<u32> {
        let sealing = |v: u32| v as usize >= self.global.len();
        let Some(start) = walk.iter().position(|&v| !sealing(v)) else {
            return walk.to_vec();
        };
        let n = walk.len();
        let mut out: Vec<u32> = Vec::with_capacity(n);
        for i in 0..n {
            let v = walk[(start + i) % n];
            if !sealing(v) {
                out.push(v);
                continue;
            }
            let a = *out.last().expect("the walk starts at an input vertex");
            let b = walk[(start + i + 1) % n];
            let mut x = a;
            while x != b {
                x = self.left_of(v, x).1;
                out.push(x);
            }
            // `b` is pushed again as the next vertex of the walk.
            out.pop();
        }
        // A walk that went in and out of the hole at the same vertex now stutters there.
        out.dedup();
        while out.len() > 1 && out.first() == out.last() {
            out.pop();
        }
        out
    }

    /// Where a stop lies on the surface.
    pub fn stop_point(&self, s: Stop) -> V3 {
        let p = |v: u32| self.positions[v as usize];
        match s {
            Stop::Corner { face, at } => {
                let t = self.triangles[face as usize];
                let mut q = scale(p(at), 0.5);
                for &v in &t {
                    if v != at {
                        q = geom::add(q, scale(p(v), 0.25));
                    }
                }
                q
            }
            Stop::Crossing { edge, at } => {
                let [a, b] = self.ann.edge(edge as usize);
                let other = if a == at { b } else { a };
                geom::add(p(at), scale(sub(p(other), p(at)), 1.0 / 3.0))
            }
        }
    }
}

/// Seals every hole with a fan from a new vertex at the centroid of its boundary, as the
/// pipeline does; returns the number of holes. The new faces' orientation is fixed later.
fn seal(store: &Store, positions: &mut Array<V3>, tris: &mut Array<[u32; 3]>) -> usize {
    // `[lo, hi]` pairs (an array, so Pod), sorted: the order of `(lo, hi)` tuples.
    let mut keys: Array<[u32; 2]> =
        store.collect(tris.iter().flat_map(|t| {
            (0..3).map(move |k| [t[k].min(t[(k + 1) % 3]), t[k].max(t[(k + 1) % 3])])
        }));
    keys.sort_unstable();
    let mut boundary: Array<[u32; 2]> = store.with_capacity(0);
    let mut i = 0;
    while i < keys.len() {
        let mut j = i + 1;
        while j < keys.len() && keys[j] == keys[i] {
            j += 1;
        }
        if j - i == 1 {
            boundary.push(keys[i]);
        }
        i = j;
    }
    if boundary.is_empty() {
        return 0;
    }
    drop(keys);
    let n = positions.len();
    let mut sets = UnionFind::new_in(store, n);
    for &[a, b] in boundary.iter() {
        sets.union(a, b);
    }
    // One new vertex per boundary loop, numbered in order of the loop's smallest vertex.
    let mut hole_of_root: Array<u32> = store.filled(n, NONE);
    let mut sums: Vec<(V3, f64)> = Vec::new();
    let mut on_boundary: Array<u8> = store.zeroed(n);
    for &[a, b] in boundary.iter() {
        on_boundary[a as usize] = 1;
        on_boundary[b as usize] = 1;
    }
    for v in 0..n {
        if on_boundary[v] == 0 {
            continue;
        }
        let r = sets.find(v as u32) as usize;
        if hole_of_root[r] == NONE {
            hole_of_root[r] = sums.len() as u32;
            sums.push(([0.0; 3], 0.0));
        }
        let s = &mut sums[hole_of_root[r] as usize];
        s.0 = geom::add(s.0, positions[v]);
        s.1 += 1.0;
    }
    for (sum, count) in &sums {
        positions.push(scale(*sum, 1.0 / count));
    }
    for &[a, b] in boundary.iter() {
        let hole = hole_of_root[sets.find(a) as usize];
        tris.push([a, b, n as u32 + hole]);
    }
    sums.len()
}

/// Flips faces so that every edge is traversed in opposite directions by its two faces
/// (a breadth-first search over faces, one search per component).
fn orient(store: &Store, tris: &mut [[u32; 3]], ann: &Annotation) -> Result<(), ()> {
    let nf = tris.len();
    let mut flip: Array<u8> = store.filled(nf, 2); // 2: not reached yet
    let forward = |t: &[u32; 3], a: u32, b: u32| (0..3).any(|k| t[k] == a && t[(k + 1) % 3] == b);
    let mut queue: Array<u32> = store.with_capacity(nf);
    // Faces around each face: through the edges of its sides.
    for root in 0..nf {
        if flip[root] != 2 {
            continue;
        }
        flip[root] = 0;
        queue.clear();
        queue.push(root as u32);
        let mut head = 0;
        while head < queue.len() {
            let f = queue[head] as usize;
            head += 1;
            let t = tris[f];
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                let e = ann.edge_id(a, b).expect("a side is an edge");
                let [f0, f1] = ann.edge_faces(e);
                let g = if f0 as usize == f { f1 } else { f0 } as usize;
                // Same direction in both faces as given: one of them must be flipped.
                let rel = forward(&tris[g], a, b) as u8;
                let want = flip[f] ^ rel;
                if flip[g] == 2 {
                    flip[g] = want;
                    queue.push(g as u32);
                } else if flip[g] != want {
                    return Err(());
                }
            }
        }
    }
    for (t, &f) in tris.iter_mut().zip(flip.iter()) {
        if f == 1 {
            t.swap(1, 2);
        }
    }
    Ok(())
}

/// The surface of a generated closed shape (one component, all vertices used).
#[cfg(test)]
pub(super) fn of_shape(s: &hantun_gen::Shape) -> Surface {
    let ids: Vec<u32> = (0..s.positions.len() as u32).collect();
    Surface::new(
        &Store::in_memory(),
        &s.positions,
        ids.clone().into(),
        s.faces.iter().copied(),
        &ids,
        0,
        false,
    )
    .unwrap()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orientation_is_outward_even_when_given_inward_and_mixed() {
        let mut s = hantun_gen::torus(&hantun_gen::TorusParams {
            nu: 10,
            nv: 6,
            ..Default::default()
        });
        let good = of_shape(&s);
        assert_eq!(
            good.triangles, s.faces,
            "the generator's faces point outward"
        );
        for (i, t) in s.faces.iter_mut().enumerate() {
            if i % 3 != 1 {
                t.swap(0, 1);
            }
        }
        let fixed = of_shape(&s);
        for (a, b) in fixed.triangles.iter().zip(&good.triangles) {
            let mut r = *a;
            while r[0] != b[0] {
                r.rotate_left(1);
            }
            assert_eq!(r, *b);
        }
    }

    #[test]
    fn holes_are_sealed() {
        let s = hantun_gen::torus(&hantun_gen::TorusParams {
            nu: 10,
            nv: 6,
            ..Default::default()
        });
        // Cut two disjoint holes: drop two faces far apart.
        let faces: Vec<[u32; 3]> = s
            .faces
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != 3 && *i != 61)
            .map(|(_, t)| *t)
            .collect();
        let ids: Vec<u32> = (0..s.positions.len() as u32).collect();
        let surf = Surface::new(
            &Store::in_memory(),
            &s.positions,
            ids.clone().into(),
            faces.into_iter(),
            &ids,
            0,
            true,
        )
        .unwrap();
        assert_eq!(surf.sealed, 2);
        assert_eq!(surf.positions.len(), s.positions.len() + 2);
        assert_eq!(surf.ann.genus(), 1);
        // Walks through the sealing vertices are rerouted along the holes' boundaries,
        // in the same class.
        let n = s.positions.len() as u32;
        for c in [n, n + 1] {
            let star: Vec<u32> = (0..n)
                .filter(|&v| surf.ann.edge_id(c, v).is_some())
                .collect();
            assert_eq!(star.len(), 3);
            for w in [
                vec![star[0], c, star[1]],
                vec![c, star[0], star[1]],
                vec![star[0], c],
            ] {
                let r = surf.avoid_seals(&w);
                assert!(r.iter().all(|&v| v < n), "{w:?} -> {r:?}");
                assert_eq!(surf.ann.walk_class(&r).ok(), surf.ann.walk_class(&w).ok());
            }
        }
        for b in surf.ann.basis_cycles() {
            let r = surf.avoid_seals(&b);
            assert!(r.iter().all(|&v| v < n));
            assert_eq!(surf.ann.walk_class(&r), surf.ann.walk_class(&b));
        }
    }

    #[test]
    fn beside_walks_stay_in_their_faces() {
        let s = hantun_gen::torus(&hantun_gen::TorusParams {
            nu: 10,
            nv: 6,
            ..Default::default()
        });
        let surf = of_shape(&s);
        let face_has = |f: u32, v: u32| surf.triangles[f as usize].contains(&v);
        for walk in [
            (0..6).collect::<Vec<u32>>(),
            vec![0, 1],
            vec![0, 1, 2, 1],
            (0..10).map(|i| i * 6).collect(),
        ] {
            let stops = surf.beside(&walk);
            for (k, &(stop, face)) in stops.iter().enumerate() {
                let next = stops[(k + 1) % stops.len()].0;
                // Both ends of each segment lie on the segment's face.
                for st in [stop, next] {
                    match st {
                        Stop::Corner { face: g, .. } => assert_eq!(g, face),
                        Stop::Crossing { edge, .. } => {
                            let [a, b] = surf.ann.edge(edge as usize);
                            assert!(face_has(face, a) && face_has(face, b), "{walk:?}");
                        }
                    }
                }
            }
        }
    }
}
