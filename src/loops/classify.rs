//! Steps 4 and 5: from a basis of H1(M) to g handles and g tunnels, by linking numbers.
//!
//! The paper pushes each basis loop to the side its configuration dictates and inverts the
//! 2g x 2g linking matrix. Linking with a pushed-off loop depends only on homology classes
//! (`../shared/notes/algorithm.md`), so this module computes both forms on the basis, once
//! for all pairs: `P[i][j] = Lk(c_i, c_j+)` (pushed into the exterior) and
//! `N[i][j] = Lk(c_i, c_j-)`, checked against the intersection form (`P + N = c_i . c_j`).
//! By Alexander duality a class is a handle exactly when it links nothing pushed outward
//! (`x^T P = 0`) and a tunnel when it links nothing pushed inward (`x^T N = 0`): each is a
//! g-dimensional left kernel, and the paper's `L^-1` rows are one basis of each. Among all
//! bases this module prefers loops of few pieces and short length: single basis loops that
//! already are handles (or tunnels), then pairs, then the kernel's own basis vectors,
//! chosen greedily while independent.

use crate::error::{Error, Result};
use crate::linking::{self, z2};
use crate::loops::walk;
use crate::mesh::Points;

/// One class chosen as a handle or tunnel: its coefficients on the basis and its walks.
#[derive(Debug, Clone, PartialEq)]
pub struct Chosen {
    /// The basis loops summed (indices into the basis).
    pub terms: Vec<usize>,
    /// The sum as closed walks (Z2: edges used an even number of times cancel).
    pub walks: Vec<Vec<u32>>,
}

/// The handles and tunnels of one surface.
#[derive(Debug, Clone, PartialEq)]
pub struct Classified {
    /// g handle loops, independent in H1(M).
    pub handles: Vec<Chosen>,
    /// g tunnel loops, independent in H1(M).
    pub tunnels: Vec<Chosen>,
}

/// Classifies: `basis` must be 2g closed walks forming a basis of H1 of the surface.
///
/// # Errors
/// [`Error::Forms`] when the loops are not a basis (the intersection form is singular) or
/// a kernel does not have dimension g: either is a bug on an embedded surface, and expected on
/// one that intersects itself (its push-offs cross it).
pub fn classify(
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
    basis: &[Vec<u32>],
    genus: usize,
) -> Result<Classified> {
    classify_bounded(
        positions.into(),
        linking::Faces::Triangles(triangles),
        basis,
        genus,
        usize::MAX,
        &crate::storage::Store::in_memory(),
    )
}

/// [`classify`] with the linking numbers computed in blocks of at most `max_edges` walk
/// edges ([`linking::linking_numbers_blocked`]): the same result in bounded memory.
///
/// # Errors
/// As [`classify`].
pub fn classify_bounded(
    positions: Points,
    faces: linking::Faces,
    basis: &[Vec<u32>],
    genus: usize,
    max_edges: usize,
    store: &crate::storage::Store,
) -> Result<Classified> {
    let m = basis.len();
    if m != 2 * genus {
        return Err(Error::Internal(format!(
            "{m} basis loops for genus {genus}"
        )));
    }
    let forms =
        linking::linking_numbers_blocked(positions, faces, basis, max_edges, store)?.forms()?;
    if z2::rank(&forms.intersection) != m {
        return Err(Error::Forms(
            "the lifted and dual loops are not a basis of H1 (singular intersection form)".into(),
        ));
    }
    let lengths: Vec<f64> = basis.iter().map(|w| walk::length(positions, w)).collect();
    let handles = choose(&forms.plus, &lengths, genus, "handle")?;
    let tunnels = choose(&forms.minus, &lengths, genus, "tunnel")?;
    // One sum per combination, in parallel (each sorts its terms' edges).
    let to_walks = |c: Vec<Vec<usize>>| -> Vec<Chosen> {
        use rayon::prelude::*;
        c.into_par_iter()
            .map(|terms| Chosen {
                walks: sum_walks(terms.iter().map(|&i| basis[i].as_slice())),
                terms,
            })
            .collect()
    };
    Ok(Classified {
        handles: to_walks(handles),
        tunnels: to_walks(tunnels),
    })
}

/// Picks `genus` independent vectors of the left kernel of `form`, short ones first.
fn choose(
    form: &z2::BitMatrix,
    lengths: &[f64],
    genus: usize,
    what: &str,
) -> Result<Vec<Vec<usize>>> {
    let m = lengths.len();
    let kernel = z2::left_kernel(form);
    if kernel.len() != genus {
        return Err(Error::Forms(format!(
            "the {what} space has dimension {} instead of the genus {genus}",
            kernel.len()
        )));
    }
    let row = |i: usize| -> Vec<bool> { (0..m).map(|j| form.get(i, j)).collect() };
    let rows: Vec<Vec<bool>> = (0..m).map(row).collect();
    let zero = vec![false; m];
    let mut candidates: Vec<Vec<usize>> = Vec::new();
    // Single loops with a zero row, then pairs with equal rows (their sum has a zero row).
    candidates.extend((0..m).filter(|&i| rows[i] == zero).map(|i| vec![i]));
    let mut by_row: Vec<(Vec<bool>, usize)> = (0..m)
        .filter(|&i| rows[i] != zero)
        .map(|i| (rows[i].clone(), i))
        .collect();
    by_row.sort();
    for group in by_row.chunk_by(|a, b| a.0 == b.0) {
        for (x, a) in group.iter().enumerate() {
            for b in &group[x + 1..] {
                candidates.push(vec![a.1, b.1]);
            }
        }
    }
    let weight = |c: &Vec<usize>| c.iter().map(|&i| lengths[i]).sum::<f64>();
    candidates.sort_by(|a, b| {
        a.len()
            .cmp(&b.len())
            .then(weight(a).total_cmp(&weight(b)))
            .then(a.cmp(b))
    });
    for v in &kernel {
        candidates.push(v.iter_ones().collect());
    }
    // Greedy: keep a candidate when it is independent of those kept (as coefficient vectors;
    // the basis loops are independent in H1, so this is independence in H1).
    let mut chosen: Vec<Vec<usize>> = Vec::new();
    let mut echelon: Vec<Vec<bool>> = Vec::new(); // reduced rows, each with a distinct pivot
    for c in candidates {
        if chosen.len() == genus {
            break;
        }
        let mut x = vec![false; m];
        for &i in &c {
            x[i] ^= true;
        }
        for r in &echelon {
            let p = r.iter().position(|&b| b).unwrap();
            if x[p] {
                for (a, b) in x.iter_mut().zip(r) {
                    *a ^= *b;
                }
            }
        }
        if x.iter().any(|&b| b) {
            echelon.push(x);
            chosen.push(c);
        }
    }
    if chosen.len() != genus {
        return Err(Error::Forms(format!(
            "found {} independent {what}s, not {genus}",
            chosen.len()
        )));
    }
    Ok(chosen)
}

/// The Z2 sum of closed walks as closed walks: edges used an odd number of times, split into
/// closed walks (Hierholzer, smallest vertex first, so the result is deterministic).
pub fn sum_walks<'a>(walks: impl Iterator<Item = &'a [u32]>) -> Vec<Vec<u32>> {
    let mut edges: Vec<(u32, u32)> = Vec::new();
    let mut count = 0usize;
    let mut single: Option<&'a [u32]> = None;
    for w in walks {
        count += 1;
        single = Some(w);
        for i in 0..w.len() {
            let (a, b) = (w[i], w[(i + 1) % w.len()]);
            edges.push((a.min(b), a.max(b)));
        }
    }
    if count == 1 {
        // One walk: keep its own order (it is already reduced).
        let w = walk::reduce(single.unwrap().to_vec());
        return if w.is_empty() { Vec::new() } else { vec![w] };
    }
    edges.sort_unstable();
    let mut odd: Vec<(u32, u32)> = Vec::new();
    for group in edges.chunk_by(|a, b| a == b) {
        if group.len() % 2 == 1 {
            odd.push(group[0]);
        }
    }
    // Adjacency with a used flag per edge.
    let mut adj: Vec<(u32, u32, usize)> = Vec::with_capacity(odd.len() * 2);
    for (e, &(a, b)) in odd.iter().enumerate() {
        adj.push((a, b, e));
        adj.push((b, a, e));
    }
    adj.sort_unstable();
    let mut used = vec![false; odd.len()];
    // Each vertex's next unused edge: a cursor per vertex of `adj`, found by binary search
    // among the vertices in order.
    let mut vertices: Vec<u32> = adj.iter().map(|x| x.0).collect();
    vertices.dedup();
    let mut cursor: Vec<usize> = Vec::with_capacity(vertices.len());
    for (i, x) in adj.iter().enumerate() {
        if i == 0 || adj[i - 1].0 != x.0 {
            cursor.push(i);
        }
    }
    let mut out = Vec::new();
    for e0 in 0..odd.len() {
        if used[e0] {
            continue;
        }
        // Hierholzer from the edge's smaller end.
        let start = odd[e0].0;
        let mut stack = vec![start];
        let mut circuit: Vec<u32> = Vec::new();
        while let Some(&v) = stack.last() {
            let pos = &mut cursor[vertices.partition_point(|&x| x < v)];
            while *pos < adj.len() && adj[*pos].0 == v && used[adj[*pos].2] {
                *pos += 1;
            }
            if *pos < adj.len() && adj[*pos].0 == v {
                let (_, w, e) = adj[*pos];
                used[e] = true;
                stack.push(w);
            } else {
                circuit.push(v);
                stack.pop();
            }
        }
        circuit.pop(); // the start, repeated at the end
        let w = walk::reduce(circuit);
        if !w.is_empty() {
            out.push(w);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sums_cancel_shared_edges() {
        // Two squares sharing the edge 1-2 sum to the outer hexagon.
        let a = [0u32, 1, 2, 3];
        let b = [1u32, 4, 5, 2];
        let s = sum_walks([&a[..], &b[..]].into_iter());
        assert_eq!(s.len(), 1);
        let mut v = s[0].clone();
        v.sort_unstable();
        assert_eq!(v, vec![0, 1, 2, 3, 4, 5]);
        // A walk plus itself is nothing.
        assert!(sum_walks([&a[..], &a[..]].into_iter()).is_empty());
    }
}
