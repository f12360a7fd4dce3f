//! The projected and snapped points of one family of curves, made once per call and held
//! end to end in one store array.
//!
//! The grid reads every point about six times (the segments' mean extent, the layout in
//! chunks, the histogram of the strips, then twice per strip a chunk reaches). Making each
//! point again at every read (a pushed point: the faces at its edge looked up, two normals,
//! eight square roots) was most of the linking step's time; held, a point costs 24 bytes.
//! The array is a store array, so a bounded run keeps it in a spill file: the memory budget
//! still bounds the heap, and the strips still bound the grid records.

use rayon::prelude::*;

use super::{Curves, Pt};
use crate::error::Result;
use crate::geometry::V3;
use crate::storage::{Array, Store};

/// A bounding box `(lo, hi)`.
pub(super) type Bounds = ([f64; 3], [f64; 3]);

/// The points of every curve of a family, end to end: curve `c`'s are
/// `pts[starts[c]..starts[c + 1]]`. Between [`Snapped::project`] and [`Snapped::snap`] a
/// point holds its projected coordinates `(x, y)` as the bits of `f64` values.
pub(super) struct Snapped {
    pts: Array<Pt>,
    starts: Vec<usize>,
}

impl Snapped {
    /// Reads every point of `curves` once, projected by `project` (the depth, the third
    /// coordinate, is final), and returns the bounding box `(lo, hi)` of the projected points
    /// (`lo > hi` when there are none).
    pub(super) fn project(
        curves: &dyn Curves,
        project: &(dyn Fn(V3) -> [f64; 3] + Sync),
        store: &Store,
    ) -> Result<(Snapped, Bounds)> {
        let mut starts = Vec::with_capacity(curves.count() + 1);
        starts.push(0);
        for c in 0..curves.count() {
            starts.push(starts[c] + curves.len(c));
        }
        let mut pts: Array<Pt> = store.zeroed(starts[curves.count()]);
        let bounds: Vec<Bounds> = per_curve(&mut pts, &starts)
            .into_par_iter()
            .map(|(c, out)| {
                let mut lo = [f64::INFINITY; 3];
                let mut hi = [f64::NEG_INFINITY; 3];
                for (i, o) in out.iter_mut().enumerate() {
                    let p = project(curves.point(c, i)?);
                    for k in 0..3 {
                        lo[k] = lo[k].min(p[k]);
                        hi[k] = hi[k].max(p[k]);
                    }
                    *o = Pt {
                        x: p[0].to_bits() as i64,
                        y: p[1].to_bits() as i64,
                        z: p[2],
                    };
                }
                Ok((lo, hi))
            })
            .collect::<Result<_>>()?;
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for (l, h) in bounds {
            for k in 0..3 {
                lo[k] = lo[k].min(l[k]);
                hi[k] = hi[k].max(h[k]);
            }
        }
        Ok((Snapped { pts, starts }, (lo, hi)))
    }

    /// Snaps every projected point in place: `snap(x, y)` gives its integer plane
    /// coordinates.
    pub(super) fn snap(&mut self, snap: &(dyn Fn(f64, f64) -> (i64, i64) + Sync)) {
        self.pts.par_chunks_mut(1 << 14).for_each(|ps| {
            for p in ps {
                (p.x, p.y) = snap(f64::from_bits(p.x as u64), f64::from_bits(p.y as u64));
            }
        });
    }

    /// The number of curves.
    pub(super) fn count(&self) -> usize {
        self.starts.len() - 1
    }

    /// The number of points of curve `c`.
    pub(super) fn len(&self, c: usize) -> usize {
        self.starts[c + 1] - self.starts[c]
    }

    /// The points of curve `c`.
    pub(super) fn curve(&self, c: usize) -> &[Pt] {
        &self.pts[self.starts[c]..self.starts[c + 1]]
    }

    /// Point `j` of curve `c`, `j` up to the closing point (`len(c)`, the first again).
    #[inline]
    pub(super) fn input(&self, c: usize, j: usize) -> Pt {
        let n = self.len(c);
        self.pts[self.starts[c] + if j == n { 0 } else { j }]
    }

    /// The segments of curve `c` closed by repeating its first point, in order; none for a
    /// curve of fewer than two points.
    pub(super) fn segments(&self, c: usize) -> impl Iterator<Item = (Pt, Pt)> + '_ {
        let pts = self.curve(c);
        let closing = if pts.len() < 2 { None } else { pts.first() };
        let pts = if closing.is_some() { pts } else { &[] };
        pts.iter()
            .zip(pts.iter().skip(1).chain(closing))
            .map(|(a, b)| (*a, *b))
    }
}

/// `pts` cut at the curves' bounds `starts`, each part with its curve.
fn per_curve<'p>(pts: &'p mut [Pt], starts: &[usize]) -> Vec<(usize, &'p mut [Pt])> {
    let mut parts = Vec::with_capacity(starts.len().saturating_sub(1));
    let mut rest = pts;
    for c in 0..starts.len().saturating_sub(1) {
        let (head, tail) = rest.split_at_mut(starts[c + 1] - starts[c]);
        parts.push((c, head));
        rest = tail;
    }
    parts
}
