//! The checker's basis of H1(M) on one surface, its push-offs to both sides, and the
//! classification of loops by their linking numbers with them (Alexander duality).

use rayon::prelude::*;

use super::flat::Flat;
use super::geom::{TriangleGrid, V3};
use super::pushoff::{push_off, Side};
use super::surface::{Stop, Surface};
use super::{link, LoopClass, Walked};
use crate::annotation::{is_zero, rank, xor_into};
use crate::error::{Error, Result};
use crate::storage::Array;

/// The checker's basis of H1(M) on one surface of positive genus: the fundamental cycles,
/// their intersection cochain, and their push-offs to both sides.
pub(super) struct Basis<'s> {
    surf: &'s Surface,
    /// The fundamental cycles `b_k`, end to end in one store array.
    pub(super) cycles: Flat<u32>,
    words: usize,
    /// Row of `table` for each edge crossed by the walk beside some basis cycle: bit `k`
    /// counts (mod 2) the crossings of that edge by the walk beside `b_k`, so `l . b_k` is
    /// the XOR of the rows over `l`'s edges.
    slot: Array<u32>,
    table: Array<u64>,
    grid: TriangleGrid,
}

/// Targets for linking: the basis pushed out (`b_k+`) and in (`b_k-`).
pub(super) struct Linker {
    pub(super) out: link::Targets,
    pub(super) inn: link::Targets,
}

impl<'s> Basis<'s> {
    pub(super) fn new(surf: &'s Surface) -> Result<Basis<'s>> {
        let store = surf.positions.store();
        let mut cycles = Flat::new(store);
        for b in surf.ann.basis_cycles() {
            cycles.push(&b);
        }
        let n = cycles.len();
        let words = surf.ann.words();
        let mut slot: Array<u32> = store.filled(surf.ann.edge_count(), u32::MAX);
        let mut table: Array<u64> = store.with_capacity(0);
        // The edges crossed by the walks beside the cycles, a chunk of cycles at a time (in
        // parallel within it): all at once they would be a heap table of the basis's size.
        for chunk in chunks(cycles.iter().map(<[u32]>::len)) {
            let crossed: Vec<Vec<u32>> = chunk
                .clone()
                .into_par_iter()
                .map(|k| {
                    surf.beside(cycles.get(k))
                        .iter()
                        .filter_map(|&(s, _)| match s {
                            Stop::Crossing { edge, .. } => Some(edge),
                            Stop::Corner { .. } => None,
                        })
                        .collect()
                })
                .collect();
            for (k, edges) in chunk.zip(&crossed) {
                for &e in edges {
                    if slot[e as usize] == u32::MAX {
                        slot[e as usize] = (table.len() / words) as u32;
                        for _ in 0..words {
                            table.push(0);
                        }
                    }
                    table[slot[e as usize] as usize * words + k / 64] ^= 1 << (k % 64);
                }
            }
        }
        let basis = Basis {
            surf,
            cycles,
            words,
            slot,
            table,
            grid: TriangleGrid::new(store, &surf.positions, &surf.triangles),
        };
        // The intersection form of a basis of an orientable closed surface is alternating
        // (symmetric with zero diagonal over Z2) and invertible.
        let omega: Vec<Vec<u64>> = basis
            .cycles
            .iter()
            .map(|b| basis.intersections(&[b]))
            .collect();
        for j in 0..n {
            if bit(&omega[j], j) || (0..n).any(|k| bit(&omega[j], k) != bit(&omega[k], j)) {
                return Err(Error::Internal(format!(
                    "the intersection form of the basis is not alternating at cycle {j}"
                )));
            }
        }
        if rank(&omega) != n {
            return Err(Error::Internal(
                "the intersection form of the basis is singular".into(),
            ));
        }
        Ok(basis)
    }

    /// `l . b_k` for every `k`, for the 1-cycle `walks` (local ids, checked walks).
    fn intersections<W: std::ops::Deref<Target = [u32]>>(&self, walks: &[W]) -> Vec<u64> {
        let mut x = vec![0u64; self.words];
        for w in walks {
            for i in 0..w.len() {
                let e = self
                    .surf
                    .ann
                    .edge_id(w[i], w[(i + 1) % w.len()])
                    .expect("a checked walk");
                if self.slot[e] != u32::MAX {
                    let r = self.slot[e] as usize * self.words;
                    xor_into(&mut x, &self.table[r..r + self.words]);
                }
            }
        }
        x
    }

    /// The push-offs of the closed walks `walks` to `side`.
    fn push(&self, walks: &[Vec<u32>], side: Side) -> Result<Vec<Vec<V3>>> {
        walks
            .par_iter()
            .map(|w| push_off(self.surf, &self.grid, w, side))
            .collect()
    }

    /// The push-offs of the basis cycles to `side`, into one store array: made a chunk of
    /// cycles at a time (in parallel within it), so that only a chunk's curves are on the
    /// heap at once.
    fn push_basis(&self, side: Side) -> Result<Flat<V3>> {
        let mut out = Flat::new(self.surf.positions.store());
        for chunk in chunks(self.cycles.iter().map(<[u32]>::len)) {
            let curves: Vec<Vec<V3>> = chunk
                .into_par_iter()
                .map(|k| push_off(self.surf, &self.grid, self.cycles.get(k), side))
                .collect::<Result<_>>()?;
            for c in &curves {
                out.push(c);
            }
        }
        Ok(out)
    }

    /// Pushes the basis to both sides.
    pub(super) fn linker(&self) -> Result<Linker> {
        let out = self.push_basis(Side::Out)?;
        let inn = self.push_basis(Side::In)?;
        // Every push-off lies within half an inradius of the surface, so within the
        // bounding box's diagonal of its centre.
        let (center, radius) = (self.surf.bbox.center(), self.surf.bbox.diagonal());
        Ok(Linker {
            out: link::Targets::new(out, center, radius),
            inn: link::Targets::new(inn, center, radius),
        })
    }

    /// The bit vectors `Lk(l, b_k+) mod 2` and `Lk(l, b_k-) mod 2` of the 1-cycle `walks`
    /// from its push-offs `l_out` and `l_in`, each pair checked against `l . b_k`.
    pub(super) fn links<C: std::ops::Deref<Target = [V3]>, W: std::ops::Deref<Target = [u32]>>(
        &self,
        linker: &Linker,
        name: &str,
        walks: &[W],
        l_out: &[C],
        l_in: &[C],
    ) -> Result<(Vec<u64>, Vec<u64>)> {
        let none = || {
            Error::Unverifiable(format!(
                "{name}: every projection direction is degenerate for its linking numbers"
            ))
        };
        // Lk(l, b+) = Lk(l-, b+) and Lk(l, b-) = Lk(l+, b-): each pair on opposite sides.
        let plus = linker.out.linking(l_in).ok_or_else(none)?;
        let minus = linker.inn.linking(l_out).ok_or_else(none)?;
        let inter = self.intersections(walks);
        let (mut p_bits, mut m_bits) = (vec![0u64; self.words], vec![0u64; self.words]);
        for k in 0..self.cycles.len() {
            let (p, m) = (plus[k].rem_euclid(2) == 1, minus[k].rem_euclid(2) == 1);
            if p ^ m != bit(&inter, k) {
                return Err(Error::Unverifiable(format!(
                    "{name}: linking numbers with basis cycle {k} (outside {}, inside {}) contradict their intersection number {} on the surface; the surface may intersect itself",
                    plus[k],
                    minus[k],
                    bit(&inter, k) as u8
                )));
            }
            p_bits[k / 64] |= (p as u64) << (k % 64);
            m_bits[k / 64] |= (m as u64) << (k % 64);
        }
        Ok((p_bits, m_bits))
    }
}

/// The walk vertices (of basis cycles, of loops) handled at once where each walk gives a
/// heap table of its length (its push-off, some 3 points of 24 bytes a vertex and side, or
/// the edges that the walk beside it crosses): a few megabytes on the heap, and enough walks
/// to keep every thread busy.
const CHUNK_VERTICES: usize = 1 << 16;

/// `0..lens.len()` cut into consecutive ranges of at most [`CHUNK_VERTICES`] vertices in
/// all (or of one walk, when it alone is longer).
fn chunks(lens: impl IntoIterator<Item = usize>) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let (mut start, mut sum, mut i) = (0, 0, 0);
    for len in lens {
        if i > start && sum + len > CHUNK_VERTICES {
            out.push(start..i);
            (start, sum) = (i, 0);
        }
        sum += len;
        i += 1;
    }
    if i > start {
        out.push(start..i);
    }
    out
}

pub(super) fn bit(x: &[u64], k: usize) -> bool {
    x[k / 64] >> (k % 64) & 1 == 1
}

/// Every loop's push-offs out and in, one closed polyline per walk, end to end in two store
/// arrays (together some six points per walk vertex, the check's largest table for long
/// loops); loop `i`'s walks are the polylines `first[i]..first[i + 1]` of each.
struct Pushes {
    out: Flat<V3>,
    inn: Flat<V3>,
    first: Vec<usize>,
}

impl Pushes {
    /// The push-offs of `loops`, a chunk of loops at a time (in parallel within it), so that
    /// only a chunk's curves are on the heap at once.
    fn new(basis: &Basis, loops: &[(&Walked, String)]) -> Result<Pushes> {
        let store = basis.surf.positions.store();
        let mut p = Pushes {
            out: Flat::new(store),
            inn: Flat::new(store),
            first: vec![0],
        };
        let lens = loops
            .iter()
            .map(|(l, _)| l.local.iter().map(Vec::len).sum());
        for chunk in chunks(lens) {
            // Each loop's push-offs out and in, one polyline per walk.
            type Made = (Vec<Vec<V3>>, Vec<Vec<V3>>);
            let made: Vec<Made> = loops[chunk]
                .par_iter()
                .map(|(l, name)| {
                    let named = |e: Error| match e {
                        Error::Unverifiable(why) => Error::Unverifiable(format!("{name}: {why}")),
                        other => other,
                    };
                    Ok((
                        basis.push(&l.local, Side::Out).map_err(named)?,
                        basis.push(&l.local, Side::In).map_err(named)?,
                    ))
                })
                .collect::<Result<_>>()?;
            for (out, inn) in &made {
                for c in out {
                    p.out.push(c);
                }
                for c in inn {
                    p.inn.push(c);
                }
                p.first.push(p.out.len());
            }
        }
        Ok(p)
    }

    /// Loop `i`'s push-offs out and in.
    fn of(&self, i: usize) -> (Vec<&[V3]>, Vec<&[V3]>) {
        let walks = self.first[i]..self.first[i + 1];
        (self.out.slices(walks.clone()), self.inn.slices(walks))
    }
}

/// Classifies the loops of one surface of positive genus.
pub(super) fn classify(surf: &Surface, loops: &[(&Walked, String)]) -> Result<Vec<LoopClass>> {
    let basis = Basis::new(surf)?;
    let pushes = Pushes::new(&basis, loops)?;
    let linker = basis.linker()?;
    loops
        .par_iter()
        .enumerate()
        .map(|(i, (l, name))| {
            let (l_out, l_in) = pushes.of(i);
            let (plus, minus) = basis.links(&linker, name, &l.local, &l_out, &l_in)?;
            // Alexander duality: a handle links nothing pushed out, a tunnel nothing
            // pushed in.
            Ok(match (is_zero(&l.class), is_zero(&plus), is_zero(&minus)) {
                (true, true, true) => LoopClass::Null,
                (true, _, _) => {
                    return Err(Error::Unverifiable(format!(
                        "{name}: null-homologous, yet it links a pushed-off basis cycle; the surface may intersect itself"
                    )))
                }
                (false, true, true) => {
                    return Err(Error::Internal(format!(
                        "{name}: a non-null loop links nothing on either side"
                    )))
                }
                (false, true, false) => LoopClass::Handle,
                (false, false, true) => LoopClass::Tunnel,
                (false, false, false) => LoopClass::Neither,
            })
        })
        .collect()
}
