//! The general path: one component at a time, from a triangle list. The rotation system is
//! built from the faces as they are oriented; when that fails, a sort of all the edges names
//! the first boundary or non-manifold edge, and a parity union-find re-orients the faces.

use crate::error::{Element, Error, Position, Result};
use crate::mesh::{Mesh, Positions, VertexId};
use crate::storage::{sort, Array, Store};
use crate::topology::edges::EdgeTable;
use crate::topology::unionfind::ParityUnionFind;
use crate::topology::Components;

use super::orient::orient_outward;
use super::{height_key, Surface};

/// One component as [`Surface::extract`] (`direction` `None`: local ids in input order) or
/// [`Surface::extract_ordered`] (local ids in the order of height along `direction`, ties by
/// input id) gives it.
pub(super) fn build(
    mesh: &Mesh,
    labels: &Components,
    component: u32,
    path: &std::path::Path,
    direction: Option<[f64; 3]>,
) -> Result<Surface> {
    let store = mesh.positions.store().clone();
    let in_component = |v: usize| labels.of_vertex[v] == component;
    let global: Array<VertexId> = match direction {
        None => {
            store.collect((0..mesh.positions.len() as u32).filter(|&v| in_component(v as usize)))
        }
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
    let positions = Positions::gather(&store, global.len(), |i| mesh.positions[global[i] as usize]);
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
                let same = sides[0].forward() == sides[1].forward();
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
