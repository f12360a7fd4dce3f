//! Where the trees of tightening are rooted after the lock step: along the current loops,
//! in windows that follow the loops they found, and in bands around loops whose dual was
//! rooted before (the rules are in the module docs of [`super`]).

use std::collections::HashMap;

use rayon::prelude::*;

use super::coords::{self, Echelon};
use super::tree::{self, Tree};
use super::{pairing, Refining, Run, Walks, BAND, LOCAL_BAND, LOCAL_WIDTH, NEAR, WINDOW};
use crate::topology::surface::Surface;

/// A band made for a local search: its index in `Run::bands` and its vertices in id order.
type Band = (u32, Vec<u32>);

impl Run<'_> {
    /// The roots of a refining round.
    ///
    /// - Along each loop, every `spacing * R` (at least eight a loop) for the radius `R`
    ///   that the loops it crosses call for ([`pairing`]), except where a root already grown
    ///   that far lies within half a spacing (a loop that moved a little keeps the roots of
    ///   its old course).
    /// - Around each vertex of a loop that found a loop of the current families, the
    ///   vertices of its loop within a quarter spacing; a vertex of that window that wins in
    ///   turn lays its own window, so the best crossing is followed along the loop (coarse
    ///   to fine, by local steps). These trees refine the loop their vertex found: they are
    ///   grown to its length (a shorter loop of its family through them lies within half of
    ///   it; twice that lets them find a neighbour of the loop too) and confined to a band
    ///   3/16 of its length wide around it ([`BAND`]).
    /// - Where the other family's loop that a loop's roots would look for is covered
    ///   already (`Run::along_radii`), only the roots of that loop within a band around the
    ///   covered loop, confined to it and grown to half its length: a local search for a
    ///   loop near it, skipped when the band holds over a tenth of the surface.
    pub(super) fn refining_roots(&mut self, spacing: f64) -> Refining {
        let nf = self.families.len();
        let limits = self.limits();
        let mut roots = Vec::new();
        let mut confined = Vec::new();
        // A window keeps the radius of the round that laid it; limits only shrink since,
        // and no root needs more than half the longest limit.
        let cap = (1.0 + 1e-9) * limits.iter().cloned().fold(0.0, f64::max) / 2.0;
        for fam in &self.families {
            for ((&p, &length), l) in fam.roots.iter().zip(&fam.lengths).zip(&fam.loops) {
                if let Some(w) = self.windows.get(&p) {
                    let r = cap.min((1.0 + 1e-9) * length);
                    let b = self.bands.len() as u32;
                    self.bands.push((l.clone(), BAND * length));
                    confined.extend(w.iter().map(|&(v, rv)| (v, rv.min(r), b)));
                }
            }
        }
        let mut rooted = Vec::new();
        let mut local = Vec::new();
        for f in 0..nf {
            let (radii, near) = self.along_radii(f);
            let fam = &self.families[f];
            local.extend(near.into_iter().map(|(k, i)| (f, k, i)));
            for (k, ((l, &r), &length)) in
                fam.loops.iter().zip(&radii).zip(&fam.lengths).enumerate()
            {
                if r == 0.0 {
                    continue;
                }
                let r = r * (1.0 + 1e-9);
                rooted.push((f, fam.classes[k].clone(), r));
                // At least eight roots a loop: a short loop crossed by long ones would
                // otherwise get two or three.
                let gap = (spacing * r).min(length / 8.0);
                for (p, picked, window) in windows(self.s, l, gap, WINDOW * gap) {
                    let grown = &self.grown;
                    let covered = || {
                        tree::any_within(self.s, &self.lengths, p, NEAR * gap, |v| {
                            grown.get(&v).is_some_and(|&g| g >= r)
                        })
                    };
                    if picked && (grown.get(&p).is_some_and(|&g| g >= r) || !covered()) {
                        roots.push((p, r));
                    }
                    self.windows
                        .entry(p)
                        .or_insert_with(|| window.into_iter().map(|v| (v, r)).collect());
                }
            }
        }
        for (f, class, r) in rooted {
            self.rooted[f].push((class, r));
        }
        self.local_roots(&local, spacing, &mut confined);
        Refining { roots, confined }
    }

    /// The local search of `Run::refining_roots`: for each `(f, k, i)`, the roots of loop
    /// `k` of family `f` within the band around loop `i` of the other family (whose dual
    /// was rooted before), confined to that band and grown to half its length.
    fn local_roots(
        &mut self,
        local: &[(usize, usize, usize)],
        spacing: f64,
        confined: &mut Vec<(u32, f64, u32)>,
    ) {
        let nf = self.families.len();
        // The bands of the other family's loops, in order of first use, made in parallel;
        // one over a tenth of the surface is no local search (its trees would cost what
        // the roots skipped would have), and its making stops there.
        let mut seen = std::collections::HashSet::new();
        let pairs: Vec<(usize, usize)> = local
            .iter()
            .map(|&(f, _, i)| ((f + 1) % nf, i))
            .filter(|&p| seen.insert(p))
            .collect();
        let max = (LOCAL_BAND * self.s.vertex_count() as f64) as usize;
        let (s, families) = (self.s, &self.families);
        let lengths: &[f64] = &self.lengths;
        let made: Vec<Option<Vec<u32>>> = pairs
            .par_iter()
            .map_init(
                || Tree::new(s, lengths),
                |t, &(o, i)| {
                    let (ol, olen) = (&families[o].loops[i], families[o].lengths[i]);
                    t.band_within(s, ol, LOCAL_WIDTH * olen, max)
                },
            )
            .collect();
        let mut band_of: HashMap<(usize, usize), Option<Band>> = HashMap::new();
        for (&(o, i), members) in pairs.iter().zip(made) {
            let band = members.map(|m| {
                let (ol, olen) = (&self.families[o].loops[i], self.families[o].lengths[i]);
                self.bands.push((ol.clone(), LOCAL_WIDTH * olen));
                ((self.bands.len() - 1) as u32, m)
            });
            band_of.insert((o, i), band);
        }
        for &(f, k, i) in local {
            let o = (f + 1) % nf;
            let olen = self.families[o].lengths[i];
            let entry = &band_of[&(o, i)];
            let Some((b, members)) = entry else {
                continue;
            };
            let r = (1.0 + 1e-9) * olen / 2.0;
            let (l, length) = (&self.families[f].loops[k], self.families[f].lengths[k]);
            let gap = (spacing * r).min(length / 8.0);
            for (p, picked, window) in windows(self.s, l, gap, WINDOW * gap) {
                if members.binary_search(&p).is_err() {
                    continue;
                }
                if picked {
                    confined.push((p, r, *b));
                }
                self.windows
                    .entry(p)
                    .or_insert_with(|| window.into_iter().map(|v| (v, r)).collect());
            }
        }
    }

    /// Per loop of family `f`: the radius its roots must reach, 0 when it needs none.
    ///
    /// A loop `b'` of the other family can replace `b_i` only if it is shorter and crosses
    /// `b_i`'s dual `b_i* = sum of a_k with M[i][k] = 1` ([`pairing::duals`]) an odd
    /// number of times; intersection numbers depend on classes alone, so `b'` then crosses,
    /// an odd number of times, some loop of any set whose classes sum to `b_i*`. If loops
    /// whose classes span `b_i*` were rooted before to at least `|b_i| / 2`, those roots
    /// have already looked for `b'` (within the spacing of their roots, as the current
    /// loops' roots would): `b_i` then needs no roots on the current loops. Otherwise the
    /// loops `a_k` of `b_i*` need half its length.
    fn along_radii(&self, f: usize) -> (Vec<f64>, Vec<(usize, usize)>) {
        let nf = self.families.len();
        let limits = self.limits();
        let fam = &self.families[f];
        if nf == 1 {
            return (vec![limits[0] / 2.0; fam.loops.len()], Vec::new());
        }
        let o = &self.families[(f + 1) % nf];
        let Some(m) = pairing::duals(self.s, &fam.loops, &o.loops).filter(|_| nf == 2) else {
            let r = (0..nf).filter(|&o| o != f).map(|o| limits[o]);
            return (
                vec![r.fold(0.0, f64::max) / 2.0; fam.loops.len()],
                Vec::new(),
            );
        };
        let words = self.coords.words;
        // The other family's loops by need, largest first, against the loops rooted before
        // by radius, largest first: one echelon grows as the need falls.
        let mut need: Vec<(f64, usize)> = o.lengths.iter().map(|&l| l / 2.0).zip(0..).collect();
        need.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        let mut before: Vec<&(Vec<u64>, f64)> = self.rooted[f].iter().collect();
        before.sort_by(|a, b| b.1.total_cmp(&a.1));
        let mut span = Echelon::default();
        let mut next = 0;
        let mut radii = vec![0.0; fam.loops.len()];
        let mut near = Vec::new();
        for (r, i) in need {
            while next < before.len() && before[next].1 >= r {
                span.insert(&before[next].0);
                next += 1;
            }
            let terms: Vec<usize> = (0..fam.loops.len()).filter(|&k| m.get(i, k)).collect();
            let mut dual = vec![0u64; words];
            for &k in &terms {
                coords::xor(&mut dual, &fam.classes[k]);
            }
            if span.contains(&dual) {
                near.extend(terms.into_iter().map(|k| (k, i)));
                continue;
            }
            for k in terms {
                radii[k] = f64::max(radii[k], r);
            }
        }
        (radii, near)
    }

    /// Roots every `spacing` along each loop of family `f` (every vertex for 0).
    pub(super) fn along(&self, f: usize, spacing: f64) -> Vec<u32> {
        let s = self.s;
        self.families[f]
            .loops
            .iter()
            .flat_map(|l| along(s, l, spacing))
            .collect()
    }
}

/// Vertices every `spacing` along loop `l` (every vertex for 0).
pub(super) fn along(s: &Surface, l: &Walks, spacing: f64) -> Vec<u32> {
    let mut out = Vec::new();
    for w in l {
        let mut since = f64::INFINITY;
        for i in 0..w.len() {
            if since >= spacing {
                out.push(w[i]);
                since = 0.0;
            }
            since += tree::edge_weight(s, w[i], w[(i + 1) % w.len()]);
        }
    }
    out
}

/// Every vertex of loop `l`, whether it is a root (every `spacing` along it, every vertex for
/// 0), and its window: the vertices of the loop within `window` of it, both ways.
fn windows(s: &Surface, l: &Walks, spacing: f64, window: f64) -> Vec<(u32, bool, Vec<u32>)> {
    let mut out = Vec::new();
    for w in l {
        let n = w.len();
        let picked = along(s, &vec![w.clone()], spacing);
        let mut k = 0;
        for (i, &v) in w.iter().enumerate() {
            let is = k < picked.len() && picked[k] == v;
            if is {
                k += 1;
            }
            // Both ways along the walk, up to a window.
            let mut near = Vec::new();
            for dir in [1, n - 1] {
                let (mut j, mut run) = (i, 0.0);
                while run < window {
                    let next = (j + dir) % n;
                    run += tree::edge_weight(s, w[j], w[next]);
                    j = next;
                    if j == i {
                        break;
                    }
                    near.push(w[j]);
                }
            }
            out.push((v, is, near));
        }
    }
    out
}
