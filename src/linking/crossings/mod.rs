//! Linking numbers of many pairs of closed polylines at once, by counting crossings in one
//! projection.
//!
//! Every curve of the `minus` family is paired with every curve of the `plus` family. All
//! curves are projected along one direction `d`; `Lk(a, b)` is the sum of the signs of the
//! crossings where `a` passes over `b` (nearer a viewer at `+d`), and equally the sum over
//! the crossings where `b` passes over `a`. Both sums are returned, for every pair.
//!
//! # Exactness
//! Projected coordinates are snapped to integers on a grid of `2^50` steps across the
//! bounding box (no coarser than the rounding of the `f64` inputs themselves), and every
//! planar predicate is an exact `i128` determinant. Degenerate contacts (a vertex of one
//! projection on a segment of another, collinear overlaps) are resolved by simulation of
//! simplicity: the whole `plus` family is translated by the infinitesimal vector
//! `(delta, delta^2)`. The crossings counted are then exactly those of two generic closed
//! plane curves, so the two sums of a pair can only differ through a bug. Only the depth
//! comparison at a crossing is floating point; a crossing whose two depths are too close to
//! separate, or whose segments overlap in projection, marks its pair *ambiguous* so that the
//! caller can try another direction.
//!
//! # Finding the crossings
//! All segments of both families go into one uniform grid (sorted `(cell, segment)` records;
//! only occupied cells exist), with a cell side of the mean segment extent; segments longer
//! than four cells are first split into pieces of at most four cells, so that no piece is
//! listed in more than 25 cells whatever the spread of lengths. A pair of segments is tested in each cell
//! where both are listed, but counted only in the cell at the lower corner of the overlap
//! of their cell ranges, so a crossing is counted exactly once. Cells are processed in
//! parallel in a few chunks per thread, each summing into its own integer matrix: the sums
//! do not depend on the number of threads.

mod records;
mod snapped;

use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::geometry::{cross, dot, norm, scale, V3};
use crate::storage::Store;
use snapped::Snapped;

/// Snapped coordinates span `[0, 2^SNAP_BITS]`: differences fit in 51 bits and products of
/// two differences in 102, well inside `i128`.
const SNAP_BITS: i32 = 50;

/// Cells are at least this many snapped units wide, so that cell coordinates fit in `u32`.
const MIN_CELL: i64 = 1 << (SNAP_BITS - 31);

/// Segments longer than this many cells are split into pieces no longer than that.
const SPLIT: i64 = 4;

/// Depth differences below this fraction of the coordinate span are too close to call.
const DEPTH_TOLERANCE: f64 = 1e-12;

/// Budget for the per-chunk count matrices, in bytes.
const ACCUMULATOR_BUDGET: usize = 256 << 20;

/// The grid records held at once without a memory budget: a strip of columns is cut at
/// about this many (with their segments, about 4 MiB on the 1M-triangle genus-176 lattice:
/// 12 bytes a record, 56 a segment, about 3.5 records a segment). Measured there against
/// `1 << 18`: 3 MiB less at the linking step's peak for 1-10% more of its time (each strip
/// makes its chunks' points again); `1 << 17` cost 15-20%.
const STRIP_RECORDS: u64 = 3 << 16;

/// The fewest grid records a strip is cut at, whatever the budget: below it the strips'
/// fixed costs (a pass over every chunk's x range, the chunks that reach several strips made
/// again in each) outgrow the records' memory (about 128 KiB here).
const MIN_STRIP_RECORDS: u64 = 1 << 12;

/// The memory a strip holds per grid record: the record (12 bytes), its share of the
/// segments (56 bytes each, about 3.5 records a segment) and of the cell list (12 bytes a
/// cell of both families), rounded up.
pub(super) const STRIP_BYTES_PER_RECORD: u64 = 32;

/// The grid records of one strip for a stage's working memory `working` (`None`: no bound):
/// a strip takes at most a quarter of it, the rest being for the sums and the curves' chunk
/// lists, and never more than [`STRIP_RECORDS`], so that a budget only ever narrows the
/// strips. The strips add up to the same sums however they are cut: the cost of a budget is
/// the number of strips, which grows as the budget shrinks, not with the number of curves.
pub(super) fn strip_records(working: Option<u64>) -> u64 {
    working.map_or(STRIP_RECORDS, |w| {
        (w / 4 / STRIP_BYTES_PER_RECORD).clamp(MIN_STRIP_RECORDS, STRIP_RECORDS)
    })
}

/// Counts of the work done by one call, for reports and benchmarks.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct GridStats {
    /// Segments of both families (after dropping those of zero projected length).
    pub segments: u64,
    /// `(cell, segment)` records of the grid.
    pub entries: u64,
    /// Cells holding segments of both families.
    pub cells: u64,
    /// Segment pairs tested.
    pub pair_tests: u64,
    /// Crossings found (all pairs, both over and under).
    pub crossings: u64,
    /// Strips of grid columns processed one after the other.
    pub strips: u64,
}

/// The crossing sums of every pair `(minus curve i, plus curve j)`, row-major `rows x cols`.
pub(super) struct Sums {
    /// Number of plus curves.
    pub cols: usize,
    /// Signed crossings where minus curve `i` passes over plus curve `j` (`i32`: these
    /// tables are held while the grid is counted, 0.5 MB each at genus 176; a sum beyond
    /// `i32` is an error).
    pub over: Vec<i32>,
    /// Signed crossings where plus curve `j` passes over minus curve `i`, with the sign
    /// taken from the upper curve, so that `over == under` for any correct count.
    pub under: Vec<i32>,
    /// Pairs with a crossing that could not be decided reliably.
    pub ambiguous: Vec<bool>,
    /// Work counts.
    pub stats: GridStats,
}

/// A snapped projected point: exact plane coordinates and the depth along `d`.
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
struct Pt {
    x: i64,
    y: i64,
    z: f64,
}

/// The tag of the plus family's segments in grid records (segment ids stay below it).
const PLUS: u32 = 1 << 31;

/// Input points per chunk of a curve: strips read only the chunks that reach them.
const CHUNK: usize = 64;

/// A run of consecutive segments of one curve, with the x range of its points.
#[derive(Clone, Copy, Debug)]
struct Chunk {
    curve: u32,
    /// Input points `first..=last` of the closed curve (`last` may be the closing point).
    first: u32,
    last: u32,
    min_x: i64,
    max_x: i64,
}

/// One family of snapped closed polylines, without its points. Points that snap onto each
/// other stay: each carries the depth at one end of a segment, and only the segment of
/// length zero between them is skipped.
///
/// The snapped points are held once ([`Snapped`], a store array); beside them are kept the
/// curves cut in chunks of [`CHUNK`] input points with their x ranges, so that a strip of the
/// grid reads only the points of the chunks that reach it; the segments of a strip are held
/// while the strip is counted.
struct Family<'a> {
    pts: &'a Snapped,
    /// Pieces of at most this extent.
    max: i64,
    chunks: Vec<Chunk>,
    /// Segments of positive projected length.
    segments: u64,
}

impl<'a> Family<'a> {
    /// Lays the closed curves `curves`, projected and snapped by `snap` (each closed by
    /// repeating its first point; a curve of fewer than two points is left empty), end to
    /// end, splitting every segment longer than `max` into pieces no longer than `max`:
    /// with `max` four cells, a piece meets at most 5 x 5 grid cells however the segment
    /// lengths vary, and there are at most 1.25 times as many pieces as segments when a cell
    /// is their mean extent. The split points are rounded to the integer grid, which moves
    /// the curve by at most one unit (`2^-50` of the span). Only one curve is held snapped
    /// at a time, per thread.
    fn new(pts: &'a Snapped, max: i64) -> Result<Family<'a>> {
        let mut f = Family {
            pts,
            max,
            chunks: Vec::new(),
            segments: 0,
        };
        // Per curve: its piece points, segments of positive length, and chunks.
        let laid: Vec<(u64, u64, Vec<Chunk>)> = (0..pts.count())
            .into_par_iter()
            .map(|c| {
                // The closed curve has n + 1 points (none when n < 2).
                let n = pts.len(c);
                let (mut pieces, mut segments) = (0u64, 0u64);
                let mut chunks = Vec::new();
                for (j, (a, b)) in pts.segments(c).enumerate() {
                    if j % CHUNK == 0 {
                        chunks.push(Chunk {
                            curve: c as u32,
                            first: j as u32,
                            last: (j + CHUNK).min(n) as u32,
                            min_x: i64::MAX,
                            max_x: i64::MIN,
                        });
                    }
                    let ch = chunks.last_mut().expect("a chunk");
                    ch.min_x = ch.min_x.min(a.x).min(b.x);
                    ch.max_x = ch.max_x.max(a.x).max(b.x);
                    f.each_piece(a, b, |_, p, q| {
                        segments += ((p.x, p.y) != (q.x, q.y)) as u64;
                        pieces += 1;
                    });
                }
                (pieces + (n >= 2) as u64, segments, chunks)
            })
            .collect();
        let total: u64 = laid.iter().map(|l| l.0).sum();
        if total >= 1 << 31 {
            return Err(Error::Internal(
                "linking: more than 2^31 pushed points in one family".into(),
            ));
        }
        // Reserved exactly: grown by doubling, the list would hold up to twice its chunks.
        f.chunks.reserve_exact(laid.iter().map(|l| l.2.len()).sum());
        for (_, segments, chunks) in laid {
            f.segments += segments;
            f.chunks.extend(chunks);
        }
        Ok(f)
    }

    /// Input point `j` of curve `c` snapped, `j` up to the closing point.
    #[inline]
    fn input(&self, c: usize, j: usize) -> Pt {
        self.pts.input(c, j)
    }

    /// The number of pieces of the segment `a b` (at least one).
    fn pieces(&self, a: Pt, b: Pt) -> i64 {
        ((extent(a, b) as i64 + self.max - 1) / self.max).max(1)
    }

    /// Point `i` of the `k` pieces of the segment `a b` (`a` for 0, `b` for `k`).
    fn split(a: Pt, b: Pt, i: i64, k: i64) -> Pt {
        if i == 0 {
            return a;
        }
        if i == k {
            return b;
        }
        let at = |p: i64, q: i64| p + ((q - p) as i128 * i as i128 / k as i128) as i64;
        Pt {
            x: at(a.x, b.x),
            y: at(a.y, b.y),
            z: a.z + (b.z - a.z) * (i as f64 / k as f64),
        }
    }

    /// Calls `each(i, start, end)` for the pieces of the segment `a b`.
    fn each_piece(&self, a: Pt, b: Pt, mut each: impl FnMut(i64, Pt, Pt)) {
        let n = self.pieces(a, b);
        let mut p = a;
        for i in 1..=n {
            let q = Self::split(a, b, i, n);
            each(i - 1, p, q);
            p = q;
        }
    }

    /// Calls `each(start, end)` for the segments of chunk `ch` of positive projected length.
    /// A segment of length zero (a piece of a curve along the direction of view) meets no
    /// segment of the other, perturbed family, so leaving it out changes no count.
    fn each_segment(&self, ch: &Chunk, mut each: impl FnMut(Pt, Pt)) {
        let c = ch.curve as usize;
        let mut a = self.input(c, ch.first as usize);
        for j in ch.first as usize + 1..=ch.last as usize {
            let b = self.input(c, j);
            self.each_piece(a, b, |_, p, q| {
                if (p.x, p.y) != (q.x, q.y) {
                    each(p, q);
                }
            });
            a = b;
        }
    }

    /// The largest snapped x of any point.
    fn max_x(&self) -> i64 {
        self.chunks.iter().map(|c| c.max_x).max().unwrap_or(0)
    }
}

/// Closed polylines, read point by point, once per call (pushed curves are made from the
/// crossings as they are read, and held only as the snapped points of [`Snapped`]).
pub(super) trait Curves: Sync {
    /// The number of curves.
    fn count(&self) -> usize;
    /// The number of points of curve `c`.
    fn len(&self, c: usize) -> usize;
    /// Point `i` of curve `c` (an error when it cannot be made).
    fn point(&self, c: usize, i: usize) -> Result<V3>;
}

impl Curves for Vec<Vec<V3>> {
    fn count(&self) -> usize {
        self.len()
    }
    fn len(&self, c: usize) -> usize {
        self[c].len()
    }
    fn point(&self, c: usize, i: usize) -> Result<V3> {
        Ok(self[c][i])
    }
}

/// The extent of the segment `a b`: the larger of its x and y extents.
fn extent(a: Pt, b: Pt) -> u64 {
    (a.x - b.x).unsigned_abs().max((a.y - b.y).unsigned_abs())
}

/// The orthonormal frame `(e1, e2, d)` with `e1 x e2 = d` of a projection along `dir`.
fn frame(dir: V3) -> (V3, V3, V3) {
    let d = scale(dir, 1.0 / norm(dir));
    let helper = if d[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let e1 = cross(helper, d);
    let e1 = scale(e1, 1.0 / norm(e1));
    let e2 = cross(d, e1);
    (e1, e2, d)
}

/// Orientation of `c` against the directed line `a -> b`, exact: positive when `c` is to the
/// left.
#[inline]
fn orient(a: Pt, b: Pt, c: Pt) -> i128 {
    (b.x - a.x) as i128 * (c.y - a.y) as i128 - (b.y - a.y) as i128 * (c.x - a.x) as i128
}

/// [`orient`] in floating point (each coordinate difference is exact, below `2^53`).
#[inline]
fn orient_f64(a: Pt, b: Pt, c: Pt) -> f64 {
    (b.x - a.x) as f64 * (c.y - a.y) as f64 - (b.y - a.y) as f64 * (c.x - a.x) as f64
}

/// The sign of `orient(a, b, c)` after moving `c` by `shift * (delta, delta^2)` for an
/// infinitesimal `delta > 0` (`shift = 1`: `c` is in the plus family, `a b` in the minus
/// family; `shift = -1`: the other way round). Never zero for `a != b`.
#[inline]
fn perturbed_sign(o: i128, a: Pt, b: Pt, shift: i64) -> i64 {
    if o != 0 {
        return o.signum() as i64;
    }
    // orient(a, b, c + t) = orient(a, b, c) + (bx - ax) t_y - (by - ay) t_x.
    let dy = b.y - a.y;
    if dy != 0 {
        return -shift * dy.signum();
    }
    shift * (b.x - a.x).signum()
}

/// The crossing sums of every pair (minus curve, plus curve) for projection direction `dir`.
///
/// # Complexity
/// With `N` segments in all (at most `1.25 N` pieces after splitting) and `T` segment pairs
/// sharing a grid cell: O(N log N + T) time (parallel); `T` is about `N` for curves spread
/// over the surface, and grows with the square of the number of curves running on top of
/// each other in projection. Memory, beyond the input (which is read point by point, once):
/// 24 bytes per input point for the snapped points (store arrays, in spill files under a
/// memory budget), 40 bytes per chunk of 64 input points, and for one strip of columns at a
/// time (at most about 2^18 grid records, fewer under a memory budget) 12 bytes per record
/// and 56 bytes per segment (about three records each): about 8 MiB at most; and
/// `17 rows cols` bytes per chunk of cells, the chunk count chosen to keep these matrices
/// within 256 MiB. The snapped points are read about six times; made again at each read
/// instead of held, they cost 2.5 to 3 times the linking step's time on the 1M-triangle
/// lattice's basis (1.04M crossings).
///
/// The strips are cut at about `strip_records` grid records ([`strip_records`] of the
/// working memory); the sums do not depend on it.
pub(super) fn crossing_sums(
    minus: &impl Curves,
    plus: &impl Curves,
    dir: V3,
    strip_records: u64,
    store: &Store,
) -> Result<Sums> {
    let (e1, e2, d) = frame(dir);
    // Points projected as they are read: (x, y, depth) in the frame (e1, e2, d).
    let project = |p: V3| [dot(p, e1), dot(p, e2), dot(p, d)];
    let (mut sm, (lo_m, hi_m)) = Snapped::project(minus, &project, store)?;
    let (mut sp, (lo_p, hi_p)) = Snapped::project(plus, &project, store)?;
    let lo = [0, 1, 2].map(|k| lo_m[k].min(lo_p[k]));
    let hi = [0, 1, 2].map(|k| hi_m[k].max(hi_p[k]));
    let (rows, cols) = (minus.count(), plus.count());
    let empty = || Sums {
        cols,
        over: vec![0; rows * cols],
        under: vec![0; rows * cols],
        ambiguous: vec![false; rows * cols],
        stats: GridStats::default(),
    };
    if lo[0] > hi[0] {
        return Ok(empty());
    }
    if !(lo.iter().chain(&hi).all(|c| c.is_finite())) {
        return Err(Error::Internal(
            "linking: a pushed curve has a non-finite coordinate".into(),
        ));
    }
    let span = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let snap = if span > 0.0 {
        (2f64).powi(SNAP_BITS) / span
    } else {
        1.0
    };
    let tolerance = DEPTH_TOLERANCE * span.max(hi[2] - lo[2]).max(f64::MIN_POSITIVE);
    // The cell side: the mean extent of the snapped segments (the larger of the x and y
    // extents). At a given density the pairs tested grow like (side + extent)^4 / side^2,
    // least at side = extent; larger cells cost more tests, smaller ones more records
    // (measured: twice or half this side is 30% slower on dense inputs).
    let snap_xy = |x: f64, y: f64| {
        (
            ((x - lo[0]) * snap).round() as i64,
            ((y - lo[1]) * snap).round() as i64,
        )
    };
    sm.snap(&snap_xy);
    sp.snap(&snap_xy);
    let (count, total_extent) = (0..rows)
        .into_par_iter()
        .map(|c| (&sm, c))
        .chain((0..cols).into_par_iter().map(|c| (&sp, c)))
        .map(|(f, c)| {
            f.segments(c)
                .map(|(a, b)| extent(a, b))
                .filter(|&e| e > 0)
                .fold((0u64, 0u128), |(n, l), e| (n + 1, l + e as u128))
        })
        .reduce(|| (0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
    if count == 0 {
        return Ok(empty());
    }
    let side = ((total_extent / count as u128) as i64).max(MIN_CELL);
    let fm = Family::new(&sm, SPLIT * side)?;
    let fp = Family::new(&sp, SPLIT * side)?;
    let (nm, np) = (fm.segments, fp.segments);
    let nseg = nm + np;
    if nm == 0 || np == 0 {
        let mut s = empty();
        s.stats.segments = nseg;
        return Ok(s);
    }
    // The cells of a segment whose column is in `cols`, column by column.
    let cells_in = |a: Pt, b: Pt, cols: (u32, u32)| {
        let (x0, x1) = ((a.x.min(b.x) / side) as u32, (a.x.max(b.x) / side) as u32);
        let (y0, y1) = ((a.y.min(b.y) / side) as u32, (a.y.max(b.y) / side) as u32);
        (x0.max(cols.0)..=x1.min(cols.1)).flat_map(move |cx| (y0..=y1).map(move |cy| (cx, cy)))
    };
    let chunks = Both {
        minus: &fm,
        plus: &fp,
    };
    // The grid is processed in strips of columns, each with at most about STRIP_RECORDS
    // records: a crossing is counted in one cell, so strips add up to the whole grid, and
    // the records (12 bytes each, about six per pushed point) are held one strip at a time.
    // Strips are unions of column buckets, at most 4096 of them, sized from a histogram.
    let last_col = (fm.max_x().max(fp.max_x()) / side) as u32;
    let strips = plan_strips(chunks, last_col, &cells_in, strip_records);
    let mut out = empty();
    out.stats.strips = strips.len() as u64;
    for &cols_range in &strips {
        strip_sums(
            chunks, side, cols_range, &cells_in, cols, tolerance, &mut out,
        )?;
    }
    out.stats.segments = nseg;
    Ok(out)
}

/// Strips of grid columns `(first, last)`, each with about `strip_records` records (at
/// least one column bucket): unions of column buckets, at most 4096 of them up to column
/// `last_col`, sized from a histogram of the records. The last strip ends at `u32::MAX`.
fn plan_strips<I: Iterator<Item = (u32, u32)>>(
    chunks: Both,
    last_col: u32,
    cells_in: &(impl Fn(Pt, Pt, (u32, u32)) -> I + Sync),
    strip_records: u64,
) -> Vec<(u32, u32)> {
    let shift = (32 - last_col.leading_zeros()).saturating_sub(12);
    let histogram: Vec<u64> = (0..chunks.len())
        .into_par_iter()
        .map(|i| chunks.get(i))
        .fold(
            || vec![0u64; (last_col >> shift) as usize + 1],
            |mut h, (f, ch, _)| {
                f.each_segment(ch, |a, b| {
                    for (cx, _) in cells_in(a, b, (0, u32::MAX)) {
                        h[(cx >> shift) as usize] += 1;
                    }
                });
                h
            },
        )
        .reduce(
            || vec![0u64; (last_col >> shift) as usize + 1],
            |mut a, b| {
                for (x, y) in a.iter_mut().zip(b) {
                    *x += y;
                }
                a
            },
        );
    let mut strips: Vec<(u32, u32)> = Vec::new();
    let mut acc = 0u64;
    for (i, &n) in histogram.iter().enumerate() {
        if acc > 0 && acc + n > strip_records {
            strips.push((
                strips.last().map_or(0, |s| s.1 + 1),
                ((i as u32) << shift) - 1,
            ));
            acc = 0;
        }
        acc += n;
    }
    strips.push((strips.last().map_or(0, |s| s.1 + 1), u32::MAX));
    strips
}

/// The chunks of both families as one sequence, the minus family's first, each with its
/// family and its tag ([`PLUS`] for the plus family), without a list of them (24 bytes a
/// chunk).
#[derive(Clone, Copy)]
struct Both<'f, 'a> {
    minus: &'f Family<'a>,
    plus: &'f Family<'a>,
}

impl<'f, 'a> Both<'f, 'a> {
    fn len(&self) -> usize {
        self.minus.chunks.len() + self.plus.chunks.len()
    }

    fn get(&self, i: usize) -> (&'f Family<'a>, &'f Chunk, u32) {
        let n = self.minus.chunks.len();
        if i < n {
            (self.minus, &self.minus.chunks[i], 0)
        } else {
            (self.plus, &self.plus.chunks[i - n], PLUS)
        }
    }
}

/// The records of the strip of columns `strip` (both ends included), and the crossings
/// its cells own, added to `out`.
#[allow(clippy::too_many_arguments)]
fn strip_sums<I: Iterator<Item = (u32, u32)>>(
    chunks: Both,
    side: i64,
    strip: (u32, u32),
    cells_in: &(impl Fn(Pt, Pt, (u32, u32)) -> I + Sync),
    cols: usize,
    tolerance: f64,
    out: &mut Sums,
) -> Result<()> {
    let rows = out.over.len() / cols.max(1);
    // Only the chunks whose x range reaches the strip make their points again.
    let reaches =
        |ch: &Chunk| (ch.min_x / side) as u32 <= strip.1 && (ch.max_x / side) as u32 >= strip.0;
    // The chunks in groups of consecutive ones, each group laid out by one task: per group,
    // not per chunk, are its counts and its slices of the buffers held (on a long basis there
    // are tens of thousands of chunks). Records and segments come out in chunk order for any
    // number of groups or threads.
    const GROUPS: usize = 256;
    let per_group = chunks.len().div_ceil(GROUPS).max(1);
    let groups = || {
        (0..chunks.len().div_ceil(per_group))
            .into_par_iter()
            .map(move |g| {
                (g * per_group..((g + 1) * per_group).min(chunks.len())).map(move |i| chunks.get(i))
            })
    };
    // Per group: its grid records and its segments in the strip.
    let counts: Vec<(usize, usize)> = groups()
        .map(|group| {
            let (mut n, mut m) = (0, 0);
            for (f, ch, _) in group.filter(|(_, ch, _)| reaches(ch)) {
                f.each_segment(ch, |a, b| {
                    let k = cells_in(a, b, strip).count();
                    n += k;
                    m += (k > 0) as usize;
                });
            }
            (n, m)
        })
        .collect();
    let (total, nseg) = counts.iter().fold((0, 0), |(n, m), &(a, b)| (n + a, m + b));
    if total >= u32::MAX as usize || nseg >= PLUS as usize {
        return Err(Error::Internal(
            "linking: more than 2^31 grid records or segments in one strip".into(),
        ));
    }
    // The strip's segments, made once, and their grid records `[column, row, segment]`,
    // written in place into buffers of the exact size (a parallel collect or an append would
    // need up to twice the memory).
    let mut entries = vec![[0u32; 3]; total];
    let mut segs = vec![
        Ends {
            a: Pt { x: 0, y: 0, z: 0.0 },
            b: Pt { x: 0, y: 0, z: 0.0 },
            curve: 0
        };
        nseg
    ];
    let mut slices = Vec::with_capacity(counts.len());
    let (mut rest, mut rest_segs) = (entries.as_mut_slice(), segs.as_mut_slice());
    let mut first_seg = 0u32;
    for &(n, m) in &counts {
        let (head, tail) = rest.split_at_mut(n);
        let (shead, stail) = rest_segs.split_at_mut(m);
        slices.push((head, shead, first_seg));
        rest = tail;
        rest_segs = stail;
        first_seg += m as u32;
    }
    groups()
        .zip(slices)
        .for_each(|(group, (out, out_segs, first))| {
            let mut out = out.iter_mut();
            let mut id = first;
            for (f, ch, tag) in group.filter(|(_, ch, _)| reaches(ch)) {
                f.each_segment(ch, |a, b| {
                    let mut any = false;
                    for (cx, cy) in cells_in(a, b, strip) {
                        *out.next().expect("counted") = [cx, cy, id | tag];
                        any = true;
                    }
                    if any {
                        out_segs[(id - first) as usize] = Ends {
                            a,
                            b,
                            curve: ch.curve,
                        };
                        id += 1;
                    }
                });
            }
        });
    let entries = records::sorted(entries);

    // Cells with segments of both families: (first record, first plus record, end).
    let cells = mixed_cells(&entries);

    // Chunks of consecutive cells with about equal numbers of pair tests.
    let cost = |c: &[u32; 3]| ((c[1] - c[0]) as u64) * ((c[2] - c[1]) as u64);
    let total: u64 = cells.iter().map(cost).sum();
    // One chunk per thread (the chunks are balanced by cost already): each holds a 9-byte
    // accumulator per pair of curves, 1.1 MB at genus 176. The counts are i32, so a chunk
    // must test fewer than 2^31 pairs (each adds at most one to a count).
    let per_chunk_bytes = 9 * rows * cols;
    let chunks = (ACCUMULATOR_BUDGET / per_chunk_bytes.max(1))
        .min(rayon::current_num_threads())
        .max(total.div_ceil(i32::MAX as u64) as usize)
        .max(1);
    let bounds = balanced_bounds(&cells, chunks, cost);

    let partial: Vec<Counts> = bounds
        .par_windows(2)
        .map(|w| {
            let mut counts = Counts::new(rows * cols);
            let (mut ms, mut ps, mut boxes) = (Vec::new(), Vec::new(), Vec::new());
            for cell in &cells[w[0]..w[1]] {
                let (a, b, c) = (cell[0] as usize, cell[1] as usize, cell[2] as usize);
                let corner = (entries[a][0] as i64 * side, entries[a][1] as i64 * side);
                ms.clear();
                ms.extend(entries[a..b].iter().map(|e| Seg::new(&segs[e[2] as usize])));
                ps.clear();
                ps.extend(
                    entries[b..c]
                        .iter()
                        .map(|e| Seg::new(&segs[(e[2] & !PLUS) as usize])),
                );
                boxes.clear();
                boxes.extend(ps.iter().map(|q| [q.lo[0], q.lo[1], q.hi[0], q.hi[1]]));
                count_cell(&ms, &ps, &boxes, corner, cols, tolerance, &mut counts);
            }
            counts
        })
        .collect();
    add_counts(out, partial)?;
    out.stats.entries += entries.len() as u64;
    out.stats.cells += cells.len() as u64;
    Ok(())
}

/// The cells of sorted grid records `entries` that hold segments of both families, as
/// (first record, first plus record, end).
fn mixed_cells(entries: &[[u32; 3]]) -> Vec<[u32; 3]> {
    let mut cells: Vec<[u32; 3]> = Vec::new();
    let mut start = 0usize;
    while start < entries.len() {
        let key = (entries[start][0], entries[start][1]);
        let mut end = start;
        while end < entries.len() && (entries[end][0], entries[end][1]) == key {
            end += 1;
        }
        let mid = start + entries[start..end].partition_point(|e| e[2] & PLUS == 0);
        if mid > start && mid < end {
            cells.push([start as u32, mid as u32, end as u32]);
        }
        start = end;
    }
    cells
}

/// Cuts `cells` into `chunks` runs of consecutive cells of about equal `cost`, total `total`
/// of it: the bounds, from 0 to `cells.len()`.
fn balanced_bounds(
    cells: &[[u32; 3]],
    chunks: usize,
    cost: impl Fn(&[u32; 3]) -> u64,
) -> Vec<usize> {
    let total: u64 = cells.iter().map(&cost).sum();
    let mut bounds = vec![0usize];
    let mut acc = 0u64;
    for (i, c) in cells.iter().enumerate() {
        acc += cost(c);
        if acc * chunks as u64 >= total * bounds.len() as u64 && bounds.len() < chunks {
            bounds.push(i + 1);
        }
    }
    bounds.push(cells.len());
    bounds.dedup();

    bounds
}

/// Adds the counts of the chunks of one strip to `out`.
fn add_counts(out: &mut Sums, partial: Vec<Counts>) -> Result<()> {
    for c in partial {
        if c.crossings > i32::MAX as u64 {
            // Never reached by the chunk sizes above; a guard against silently wrapped counts.
            return Err(Error::Internal(
                "linking: more than 2^31 crossings in one chunk of grid cells".into(),
            ));
        }
        for (k, &[o, u]) in c.sums.iter().enumerate() {
            match (out.over[k].checked_add(o), out.under[k].checked_add(u)) {
                (Some(o), Some(u)) => (out.over[k], out.under[k]) = (o, u),
                _ => {
                    return Err(Error::Internal(
                        "linking: more than 2^31 crossings of one pair of curves".into(),
                    ))
                }
            }
        }
        for (a, b) in out.ambiguous.iter_mut().zip(&c.ambiguous) {
            *a |= b;
        }
        out.stats.pair_tests += c.pair_tests;
        out.stats.crossings += c.crossings;
    }
    Ok(())
}

/// A segment copied out of its family for the tests of one cell: its ends, bounding box and
/// curve, contiguous in memory.
#[derive(Clone, Copy)]
struct Seg {
    a: Pt,
    b: Pt,
    lo: [i64; 2],
    hi: [i64; 2],
    curve: u32,
}

impl Seg {
    #[inline]
    fn new(e: &Ends) -> Self {
        let (a, b) = (e.a, e.b);
        Seg {
            a,
            b,
            lo: [a.x.min(b.x), a.y.min(b.y)],
            hi: [a.x.max(b.x), a.y.max(b.y)],
            curve: e.curve,
        }
    }
}

/// A segment of one strip, as its records name it.
#[derive(Clone, Copy)]
struct Ends {
    a: Pt,
    b: Pt,
    curve: u32,
}

/// The counts of one chunk of cells: `[over, under]` of each pair side by side, so that a
/// crossing touches one cache line.
struct Counts {
    sums: Vec<[i32; 2]>,
    ambiguous: Vec<bool>,
    pair_tests: u64,
    crossings: u64,
}

impl Counts {
    fn new(pairs: usize) -> Self {
        Counts {
            sums: vec![[0; 2]; pairs],
            ambiguous: vec![false; pairs],
            pair_tests: 0,
            crossings: 0,
        }
    }
}

/// Tests every (minus, plus) pair of segments listed in the cell whose lower corner is
/// `corner` and adds the crossings this cell owns to `out` (`cols` plus curves). `boxes`
/// holds the plus segments' bounding boxes `[lo x, lo y, hi x, hi y]` apart, for a compact
/// inner loop: most pairs end at the box test.
fn count_cell(
    ms: &[Seg],
    ps: &[Seg],
    boxes: &[[i64; 4]],
    corner: (i64, i64),
    cols: usize,
    tolerance: f64,
    out: &mut Counts,
) {
    for m in ms {
        let (p0, p1) = (m.a, m.b);
        let ([lx, ly], [hx, hy]) = (m.lo, m.hi);
        for (k, b) in boxes.iter().enumerate() {
            // Bounding boxes (a superset of the perturbed test), then ownership: this cell is
            // the lower corner of the overlap of the two cell ranges.
            if b[0] > hx || lx > b[2] || b[1] > hy || ly > b[3] {
                continue;
            }
            if lx.max(b[0]) < corner.0 || ly.max(b[1]) < corner.1 {
                continue;
            }
            out.pair_tests += 1;
            let q = &ps[k];
            let (q0, q1) = (q.a, q.b);
            let o1 = orient(p0, p1, q0);
            let o2 = orient(p0, p1, q1);
            if perturbed_sign(o1, p0, p1, 1) == perturbed_sign(o2, p0, p1, 1) {
                continue;
            }
            let o3 = orient(q0, q1, p0);
            let o4 = orient(q0, q1, p1);
            if perturbed_sign(o3, q0, q1, -1) == perturbed_sign(o4, q0, q1, -1) {
                continue;
            }
            out.crossings += 1;
            let pair = m.curve as usize * cols + q.curve as usize;
            let dm = [p1.x - p0.x, p1.y - p0.y];
            let dp = [q1.x - q0.x, q1.y - q0.y];
            let turn = dm[0] as i128 * dp[1] as i128 - dm[1] as i128 * dp[0] as i128;
            // Collinear overlaps (o1 = o2 = 0 or o3 = o4 = 0) have no single crossing point
            // to take depths at; parallel segments cannot cross at all.
            if o1 == o2 || o3 == o4 || turn == 0 {
                out.ambiguous[pair] = true;
                continue;
            }
            // Parameters of the crossing along each segment, for the depths only: floating
            // point suffices (the coordinate differences are exact in f64).
            let lam = orient_f64(q0, q1, p0) / (orient_f64(q0, q1, p0) - orient_f64(q0, q1, p1));
            let mu = orient_f64(p0, p1, q0) / (orient_f64(p0, p1, q0) - orient_f64(p0, p1, q1));
            let zm = p0.z + lam.clamp(0.0, 1.0) * (p1.z - p0.z);
            let zp = q0.z + mu.clamp(0.0, 1.0) * (q1.z - q0.z);
            if (zm - zp).abs() <= tolerance {
                out.ambiguous[pair] = true;
                continue;
            }
            // The sign of a crossing is that of (upper direction) x (lower direction).
            let sign = turn.signum() as i32;
            if zm > zp {
                out.sums[pair][0] = out.sums[pair][0].wrapping_add(sign);
            } else {
                out.sums[pair][1] = out.sums[pair][1].wrapping_sub(sign);
            }
        }
    }
}

#[cfg(test)]
mod tests;
