//! Linking numbers of loops on the surface with pushed-off copies of each other, over Z2.
//!
//! Step 5 of the method (the paper's Section 3) decides which combinations of candidate
//! loops are handles and which are tunnels from linking numbers: a loop `a` on the surface
//! `M` is a handle (or null) iff `Lk(a, b+) = 0` for every loop `b` of a basis of `H1(M)`,
//! where `b+` is `b` pushed slightly into the exterior `O`, and a tunnel (or null) iff
//! `Lk(a, b-) = 0` with `b-` pushed into the interior `I`. This module computes, for `m`
//! closed walks `c_0..c_{m-1}` on a closed oriented surface, the three `m x m` forms of
//! [`LinkingForms`]: `Lk(c_i, c_j+)`, `Lk(c_i, c_j-)` and the intersection numbers
//! `c_i . c_j`, all mod 2. The handle combinations are then the left kernel of `plus`
//! ([`z2::left_kernel`]), the tunnel combinations that of `minus`.
//!
//! # Method
//! 1. **Push-offs.** Each walk, with its backtracks cancelled, gets a left push-off on the
//!    surface: a closed polyline through the midpoints of the edges that the walk's left side
//!    crosses while turning around each of its vertices (the fan of faces between the
//!    incoming and the outgoing edge). Consecutive midpoints share a face, so each segment
//!    lies in one face. Moving every midpoint by `+eps` along the outer bisector of its
//!    edge's two faces gives `c+`, a curve inside the thin prisms above the faces, in `O`;
//!    `-eps` gives `c-` in `I`. Then `Lk(c_i, c_j+) = Lk(c_i-, c_j+)` (see
//!    `../shared/notes/algorithm.md`: linking numbers depend only on homology classes), and
//!    `c_i-` and `c_j+` are disjoint, on opposite sides of `M`, even for `i = j`.
//!    `eps` is `1e-4` of the smaller least altitude of the edge's two faces (see below).
//! 2. **Crossings.** `Lk(c_i-, c_j+)` is the signed count of crossings in a projection along
//!    a fixed generic direction where `c_i-` passes over `c_j+`, and also where `c_j+`
//!    passes over `c_i-`: both are computed and must agree. The plane predicates are exact
//!    (integer coordinates, simulation of simplicity); only the depth comparison at a
//!    crossing is floating point. All segments of all curves share one grid, so all `m^2`
//!    pairs cost one pass.
//! 3. **Intersections.** `c_i . c_j` is combinatorial: the left push-off of `c_j` meets the
//!    mesh's edges only at the midpoints of the edges it crosses, so it is the signed number
//!    of times `c_i` runs along those edges.
//! 4. **Checks.** For every pair, `Lk(c_i, c_j+) - Lk(c_i, c_j-) = c_j . c_i` (integers, the
//!    identity `Lk(a, b+) + Lk(a, b-) = a . b` of the notes before reduction mod 2), and the
//!    two crossing counts agree. A pair that fails is computed again along the other fixed
//!    directions, then with `eps` 64 times smaller; a pair that still fails is an
//!    [`Error::Forms`] naming it (a bug on an embedded surface; expected where the surface
//!    intersects itself, since a push-off may cross it). The forms are checked again mod 2 (`plus + minus =
//!    intersection`, `plus = minus^T`, `intersection` symmetric with zero diagonal) before
//!    they are returned: a wrong answer is never returned.
//!
//! # Choice of eps
//! The push must stay on its side of the surface: inside the prisms over the faces, far from
//! every other part of the surface. Relative to the faces at hand (`1e-4` of their least
//! altitude, so slivers get proportionally smaller pushes) it is scale-free and far below any
//! feature of a reasonable mesh. It must also stay far above the rounding of the
//! coordinates: crossings whose two depths differ by less than `1e-12` of the extent of the
//! pushed curves are too close to call, so triangles with altitudes below about `1e-7` of
//! that extent (pushes below `1e-11`) can make pairs fail in every pass (an error, not a
//! wrong answer). A part of the solid thinner than `eps` (or two sheets closer than that)
//! can be crossed by a push; the identity check catches it, and the passes with a smaller
//! `eps` usually repair it, as they repair the rare crossing whose depths were misjudged
//! (segments almost along the direction of view).
//!
//! # Requirements on the input
//! - One closed, connected, orientable 2-manifold, consistently oriented with outward
//!   normals (counterclockwise seen from outside), without triangles of zero area at the
//!   walks. Only the triangles around the walks' vertices are examined; a violation met there
//!   is an error, one elsewhere goes unnoticed. With several components, `I` and `O` would be
//!   those of the union, not of one component.
//! - Each walk is a closed sequence of vertices, consecutive ones (and the last and the
//!   first) joined by mesh edges. Walks may repeat vertices and edges, contain backtracks
//!   `x -> y -> x` (cancelled first) and repeat a vertex consecutively (ignored); a walk that
//!   cancels to nothing is the zero class. The orientation of a walk matters only for the
//!   integer values of [`LinkingNumbers`].

mod crossings;
mod surface;
pub mod z2;

use rayon::prelude::*;

use crate::error::{Error, Result};
use crate::geometry::V3;
use crate::mesh::Points;
use crate::storage::{Array, Store};
pub use crossings::GridStats;
use surface::{Corners, Crossing, Rotation};
pub use z2::{BitMatrix, BitVec};

/// The three linking forms of `m` cycles `c_0..c_{m-1}`, as `m x m` matrices over Z2.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LinkingForms {
    /// `plus[i][j] = Lk(c_i, c_j pushed into the exterior O) mod 2`
    pub plus: BitMatrix,
    /// `minus[i][j] = Lk(c_i, c_j pushed into the interior I) mod 2`
    pub minus: BitMatrix,
    /// `intersection[i][j]` = algebraic intersection number `c_i . c_j` on M mod 2
    /// (combinatorial)
    pub intersection: BitMatrix,
}

/// The integer linking and intersection numbers behind [`LinkingForms`], with the
/// orientations of the walks as given.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LinkingNumbers {
    /// The number of cycles `m`.
    pub count: usize,
    /// Row-major `m x m`: `lk[i * m + j] = Lk(c_i, c_j+) = Lk(c_i-, c_j+)`, with the sign
    /// convention of Gauss's linking integral.
    pub lk: Vec<i64>,
    /// Row-major `m x m`: the algebraic intersection number `c_i . c_j` on the surface, each
    /// crossing counted `+1` when (tangent of `c_i`, tangent of `c_j`, outward normal) is a
    /// right-handed frame. Antisymmetric, and `lk(i, j) - lk(j, i) = intersection(j, i)`.
    pub intersection: Vec<i64>,
    /// Work counts.
    pub stats: LinkingStats,
    /// `Lk(c_i-, c_j+)` counted at the crossings where `c_j+` is the upper curve (the
    /// second count behind `minus`).
    under: Vec<i64>,
}

/// Work counts of a [`linking_numbers`] call.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LinkingStats {
    /// The number of cycles.
    pub cycles: u64,
    /// Edges of the walks after cancelling backtracks.
    pub walk_edges: u64,
    /// Points of each family of pushed curves (edges crossed by the left push-offs).
    pub pushed_points: u64,
    /// Projection passes run: 1, plus one per retry.
    pub passes: u64,
    /// Pairs of cycles computed again after a failed check (summed over the retries).
    pub retried_pairs: u64,
    /// The grid work of the first pass.
    pub grid: GridStats,
}

impl LinkingNumbers {
    /// `Lk(c_i, c_j+)`.
    pub fn lk(&self, i: usize, j: usize) -> i64 {
        self.lk[i * self.count + j]
    }

    /// The intersection number `c_i . c_j`.
    pub fn intersection(&self, i: usize, j: usize) -> i64 {
        self.intersection[i * self.count + j]
    }

    /// The forms mod 2, after checking their identities: `plus + minus = intersection`,
    /// `plus[i][j] = minus[j][i]` (from the two independent crossing counts), and
    /// `intersection` symmetric with zero diagonal.
    ///
    /// # Errors
    /// [`Error::Forms`] naming the first pair that breaks an identity.
    pub fn forms(&self) -> Result<LinkingForms> {
        let m = self.count;
        let odd = |x: i64| x & 1 == 1;
        let plus = BitMatrix::from_fn(m, m, |i, j| odd(self.lk[i * m + j]));
        // minus[i][j] = Lk(c_i, c_j-) = Lk(c_j-, c_i+), from the second count.
        let minus = BitMatrix::from_fn(m, m, |i, j| odd(self.under[j * m + i]));
        let intersection = BitMatrix::from_fn(m, m, |i, j| odd(self.intersection[i * m + j]));
        for i in 0..m {
            for j in 0..m {
                let fail = if plus.get(i, j) ^ minus.get(i, j) != intersection.get(i, j) {
                    "plus + minus != intersection"
                } else if plus.get(i, j) != minus.get(j, i) {
                    "plus[i][j] != minus[j][i]"
                } else if intersection.get(i, j) != intersection.get(j, i) {
                    "the intersection form is not symmetric"
                } else if i == j && intersection.get(i, i) {
                    "the intersection form has a one on its diagonal"
                } else {
                    continue;
                };
                return Err(Error::Forms(format!(
                    "linking: cycles {i} and {j}: {fail} (mod 2)"
                )));
            }
        }
        Ok(LinkingForms {
            plus,
            minus,
            intersection,
        })
    }
}

/// The pushed copies of one cycle, as closed polylines (first point not repeated).
#[derive(Debug, Clone, PartialEq)]
pub struct PushOff {
    /// The left push-off on the surface: the midpoints of the crossed edges.
    pub on_surface: Vec<[f64; 3]>,
    /// The push-off moved into the exterior, `c+`.
    pub plus: Vec<[f64; 3]>,
    /// The push-off moved into the interior, `c-`.
    pub minus: Vec<[f64; 3]>,
}

/// Relative size of the push: `eps = REL_EPS * least altitude` of the faces at each point.
pub const REL_EPS: f64 = 1e-4;

/// The factor by which `eps` shrinks for the last retries.
const EPS_SHRINK: f64 = 1.0 / 64.0;

/// Fixed generic projection directions (irrational components, far from the axes and the
/// diagonals, so that grid-aligned meshes give no degenerate projections).
const DIRECTIONS: [V3; 3] = [
    [0.383_022_221_6, 0.321_393_804_8, 0.866_025_403_8],
    [-0.594_822_786_7, 0.766_044_443_1, 0.243_210_346_1],
    [0.701_708_022_1, -0.197_771_129_9, 0.684_443_932_1],
];

/// The linking forms of `cycles` on the surface `(positions, triangles)`.
///
/// # Arguments
/// - `positions`, `triangles`: one closed, connected, orientable 2-manifold with outward
///   (counterclockwise) orientation, vertices numbered `0..positions.len()`.
/// - `cycles`: closed walks as vertex sequences (see the module docs for what is allowed).
///
/// # Returns
/// The `m x m` forms, `m = cycles.len()`.
///
/// # Errors
/// [`Error::Internal`] when a walk is not a closed walk along mesh edges, when the mesh is
/// not a closed consistently oriented manifold (or has a zero-area triangle) around a walk,
/// or when a pair of cycles fails the consistency checks in every retry. Within hantun these
/// inputs come from earlier stages, so each of these is a bug there or here.
///
/// # Complexity
/// See [`linking_numbers`].
///
/// # Example
/// ```
/// // The torus of the (u, v) grid, 8 x 4: vertex (i, j) is i * 4 + j.
/// use std::f64::consts::TAU;
/// let (nu, nv) = (8u32, 4u32);
/// let mut positions = Vec::new();
/// for i in 0..nu {
///     for j in 0..nv {
///         let (u, v) = (TAU * i as f64 / nu as f64, TAU * j as f64 / nv as f64);
///         let r = 2.0 + v.cos();
///         positions.push([r * u.cos(), r * u.sin(), -v.sin()]);
///     }
/// }
/// let id = |i: u32, j: u32| (i % nu) * nv + j % nv;
/// let mut triangles = Vec::new();
/// for i in 0..nu {
///     for j in 0..nv {
///         let (a, b, c, d) = (id(i, j), id(i, j + 1), id(i + 1, j + 1), id(i + 1, j));
///         triangles.push([a, b, c]);
///         triangles.push([a, c, d]);
///     }
/// }
/// let meridian: Vec<u32> = (0..nv).map(|j| id(0, j)).collect();
/// let longitude: Vec<u32> = (0..nu).map(|i| id(i, 0)).collect();
/// let forms = hantun::linking::linking_forms(&positions, &triangles, &[meridian, longitude])?;
/// // The meridian bounds a disk inside: it links nothing pushed out (a handle).
/// assert!(!forms.plus.get(0, 0) && !forms.plus.get(0, 1));
/// // The longitude bounds a disk outside: it links nothing pushed in (a tunnel).
/// assert!(!forms.minus.get(1, 0) && !forms.minus.get(1, 1));
/// assert!(forms.intersection.get(0, 1));
/// # Ok::<(), hantun::Error>(())
/// ```
pub fn linking_forms(
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
    cycles: &[Vec<u32>],
) -> Result<LinkingForms> {
    linking_numbers(positions, triangles, cycles)?.forms()
}

/// The faces the walks run on: a triangle list, or a surface's rotation system (as
/// [`crate::topology::surface::Surface`] holds it), which saves collecting the corners at the
/// walks' vertices (12 bytes each, a third of the linking step's memory on a long basis).
#[derive(Debug, Clone, Copy)]
pub enum Faces<'a> {
    /// Triangles, counterclockwise seen from outside.
    Triangles(&'a [[u32; 3]]),
    /// The neighbours of vertex `v`, counterclockwise seen from outside, are
    /// `link[starts[v]..starts[v + 1]]`, and `(v, link[h], link[h + 1])` (cyclically) is a
    /// face: the rings must describe a closed, oriented 2-manifold.
    Rings {
        /// CSR offsets, one per vertex and one more.
        starts: &'a [u32],
        /// The rings, end to end.
        link: &'a [u32],
    },
}

/// The walks with backtracks cancelled, their left push-offs and the center of their
/// vertices.
struct Prepared<'a> {
    walks: Vec<std::borrow::Cow<'a, [u32]>>,
    crossings: Crossings,
    center: V3,
    rotation: Rotation<'a>,
}

/// The crossings of every cycle's left push-off, end to end in one store array (about two a
/// walk edge, 8 bytes each: the largest table of the linking step, so a bounded run keeps it
/// in a spill file).
struct Crossings {
    all: Array<Crossing>,
    /// Cycle `c`'s crossings are `all[starts[c]..starts[c + 1]]`.
    starts: Vec<usize>,
}

impl Crossings {
    fn of(&self, c: usize) -> &[Crossing] {
        &self.all[self.starts[c]..self.starts[c + 1]]
    }
}

impl std::ops::Index<usize> for Crossings {
    type Output = [Crossing];
    fn index(&self, c: usize) -> &[Crossing] {
        self.of(c)
    }
}

/// Cycles whose crossings are made at once (in parallel) before they go to the store.
const CROSSING_BATCH: usize = 64;

fn prepare<'a>(
    positions: Points,
    faces: Faces<'a>,
    cycles: &'a [Vec<u32>],
    store: &Store,
) -> Result<Prepared<'a>> {
    let nv = positions.len();
    for (c, w) in cycles.iter().enumerate() {
        if let Some(&v) = w.iter().find(|&&v| v as usize >= nv) {
            return Err(Error::Internal(format!(
                "linking: cycle {c} names vertex {v}, but the mesh has {nv} vertices"
            )));
        }
    }
    let walks: Vec<std::borrow::Cow<[u32]>> =
        cycles.par_iter().map(|w| surface::reduced(w)).collect();
    let rotation = match faces {
        Faces::Triangles(t) => Rotation::Corners(Corners::build(nv, t, &walks)?),
        Faces::Rings { starts, link } => {
            if starts.len() != nv + 1 || starts.last().map(|&e| e as usize) != Some(link.len()) {
                return Err(Error::Internal(format!(
                    "linking: {} ring offsets for {nv} vertices and {} ring entries",
                    starts.len(),
                    link.len()
                )));
            }
            Rotation::Rings { starts, link }
        }
    };
    let mut crossings = Crossings {
        all: store.with_capacity(0),
        starts: vec![0],
    };
    for (b, batch) in walks.chunks(CROSSING_BATCH).enumerate() {
        let made = batch
            .par_iter()
            .enumerate()
            .map(|(k, w)| rotation.left_crossings(b * CROSSING_BATCH + k, w))
            .collect::<Result<Vec<_>>>()?;
        for cs in made {
            crossings.all.extend_from_slice(&cs);
            crossings.starts.push(crossings.all.len());
        }
    }
    // Coordinates relative to the middle of the walks keep the pushed points' rounding small.
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for &v in walks.iter().flat_map(|w| w.iter()) {
        let p = positions.get(v as usize);
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let center = if lo[0] <= hi[0] {
        [0, 1, 2].map(|k| 0.5 * (lo[k] + hi[k]))
    } else {
        [0.0; 3]
    };
    Ok(Prepared {
        walks,
        crossings,
        center,
        rotation,
    })
}

/// The pushed curves `(plus, minus)` of cycle `c`, relative to the center.
fn pushed_curves(
    positions: Points,
    prep: &Prepared,
    c: usize,
    rel: f64,
) -> Result<(Vec<V3>, Vec<V3>)> {
    let cs = &prep.crossings[c];
    let mut plus = Vec::with_capacity(cs.len());
    let mut minus = Vec::with_capacity(cs.len());
    for x in cs {
        let (p, m) = surface::pushed_point(positions, prep.center, &prep.rotation, x, rel)
            .ok_or_else(|| no_outward(c, x))?;
        plus.push(p);
        minus.push(m);
    }
    Ok((plus, minus))
}

fn no_outward(c: usize, x: &Crossing) -> Error {
    Error::Internal(format!(
        "linking: cycle {c}: no outward direction at edge ({}, {}): a triangle there \
         has zero area, or its two triangles fold onto each other",
        x.hub, x.rim
    ))
}

/// One side's pushed curves of the cycles `subset`, made point by point from the crossings
/// (as [`pushed_curves`] makes them, relative to the center); the grid reads each once.
struct Pushed<'a> {
    positions: Points<'a>,
    prep: &'a Prepared<'a>,
    subset: &'a [usize],
    rel: f64,
    /// The plus (exterior) side, else the minus side.
    plus: bool,
}

impl crossings::Curves for Pushed<'_> {
    fn count(&self) -> usize {
        self.subset.len()
    }
    fn len(&self, c: usize) -> usize {
        self.prep.crossings[self.subset[c]].len()
    }
    fn point(&self, c: usize, i: usize) -> Result<V3> {
        let x = &self.prep.crossings[self.subset[c]][i];
        let (p, m) = surface::pushed_point(
            self.positions,
            self.prep.center,
            &self.prep.rotation,
            x,
            self.rel,
        )
        .ok_or_else(|| no_outward(self.subset[c], x))?;
        Ok(if self.plus { p } else { m })
    }
}

/// The pushed copies of every cycle, exactly as [`linking_numbers`] builds them in its first
/// pass: for inspection, drawing, and checks against an independent linking number.
///
/// # Errors
/// As [`linking_forms`], for walks and meshes.
pub fn push_offs(
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
    cycles: &[Vec<u32>],
) -> Result<Vec<PushOff>> {
    let positions = Points::from(positions);
    let prep = prepare(
        positions,
        Faces::Triangles(triangles),
        cycles,
        &Store::in_memory(),
    )?;
    let back = |v: &V3| crate::geometry::add(*v, prep.center);
    (0..cycles.len())
        .into_par_iter()
        .map(|c| {
            let (plus, minus) = pushed_curves(positions, &prep, c, REL_EPS)?;
            let on_surface = prep.crossings[c]
                .iter()
                .map(|x| {
                    let (h, r) = (positions.get(x.hub as usize), positions.get(x.rim as usize));
                    [0, 1, 2].map(|k| 0.5 * (h[k] + r[k]))
                })
                .collect();
            Ok(PushOff {
                on_surface,
                plus: plus.iter().map(back).collect(),
                minus: minus.iter().map(back).collect(),
            })
        })
        .collect()
}

/// Why a pair of cycles failed its checks in one pass.
fn pair_failure(s: &crossings::Sums, li: usize, lj: usize, expected: i64) -> Option<String> {
    let n = s.cols;
    let (ij, ji) = (li * n + lj, lj * n + li);
    if s.ambiguous[ij] || s.ambiguous[ji] {
        return Some("a crossing of the projections is degenerate (depths too close, or segments overlapping)".into());
    }
    for k in [ij, ji] {
        if s.over[k] != s.under[k] {
            return Some(format!(
                "the crossing counts disagree ({} with the minus curve on top, {} with the plus curve on top)",
                s.over[k], s.under[k]
            ));
        }
    }
    let diff = i64::from(s.over[ij]) - i64::from(s.over[ji]);
    (diff != expected).then(|| {
        format!(
            "Lk(a, b+) - Lk(a, b-) = {diff}, but the intersection number is {expected} (a push-off \
             crossed the surface?)"
        )
    })
}

/// The integer linking numbers `Lk(c_i, c_j+)` and intersection numbers `c_i . c_j` of
/// `cycles`, checked (see the module docs); [`LinkingNumbers::forms`] reduces them mod 2.
///
/// # Errors
/// As [`linking_forms`].
///
/// # Complexity
/// For walks of total length `L` whose left push-offs cross `C` edges in all (about `2 L`),
/// `m` cycles and `F` triangles:
/// - time: O(F) for one pass over the triangles (collecting the corners at walk vertices),
///   O(C log C + T) for the crossings, where `T` is the number of pairs of projected
///   segments sharing a grid cell (about `C` when the loops are spread out, more where many
///   loops run on top of each other), and O(m^2) for the checks; all parallel.
/// - memory: with [`Faces::Triangles`], `V / 8` bytes and 20 bytes per corner at a walk
///   vertex (while the push-offs are made); 8 bytes per crossed edge; 48 bytes per crossed
///   edge for the snapped points of both pushed curves (made once per pass, a store array:
///   a spill file under a memory budget); about 8 MiB for the grid (one strip at a time),
///   17 `m^2` bytes per chunk of grid cells (at most 256 MiB in all), and 32 `m^2` bytes of
///   results; measured on the 1M-triangle lattice's basis (524K walk edges, 1.04M crossed
///   edges, [`Faces::Rings`]): the step adds about 70 MiB to the resident set (20 MiB when
///   the snapped points were made again at every read, for 2.5 to 3 times the time).
/// - retries, rare, redo only the failing pairs' cycles.
///
/// Measured on 2 cores, genus-176 lattices: 540 rings of 16 edges in 0.1 s; 452 walks of
/// 73K edges in all in 0.3 s; 700 long random walks of 1.1M edges in all, crossing each
/// other 155M times in projection, in 10 to 20 s.
pub fn linking_numbers(
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
    cycles: &[Vec<u32>],
) -> Result<LinkingNumbers> {
    linking_numbers_on(Points::from(positions), Faces::Triangles(triangles), cycles)
}

/// [`linking_numbers`] on any [`Faces`].
///
/// # Errors
/// As [`linking_forms`].
pub fn linking_numbers_on(
    positions: Points,
    faces: Faces,
    cycles: &[Vec<u32>],
) -> Result<LinkingNumbers> {
    linking_numbers_in(positions, faces, cycles, &Store::in_memory())
}

/// [`linking_numbers_on`] with its tables of the basis's size (the crossings of the
/// push-offs, the edge table of the intersection numbers: about 32 bytes a walk edge) from
/// `store`, in spill files beyond its heap share. The same numbers.
///
/// # Errors
/// As [`linking_forms`].
pub fn linking_numbers_in(
    positions: Points,
    faces: Faces,
    cycles: &[Vec<u32>],
    store: &Store,
) -> Result<LinkingNumbers> {
    let attempts: Vec<(f64, V3)> = [1.0, EPS_SHRINK]
        .iter()
        .flat_map(|&f| DIRECTIONS.iter().map(move |&d| (REL_EPS * f, d)))
        .collect();
    linking_numbers_with(positions, faces, cycles, &attempts, store)
}

/// [`linking_numbers`] within a memory bound: the cycles are cut into blocks of at most
/// `max_edges / 2` walk edges (a cycle longer than that is a block of its own), and each
/// pair of blocks is computed by [`linking_numbers_in`] on the union of the two. The heap
/// memory of one call grows with the walk edges it holds, beyond what `store` takes, so the
/// peak follows `max_edges`, not the total. Linking and intersection numbers are exact
/// integers, so the result is the one of a single call; only the work counts differ. The
/// cost is about `blocks + 1` times one call's: `max_edges` should rather be large, with the
/// tables of the basis's size in `store`'s spill files.
///
/// # Errors
/// As [`linking_numbers`].
pub fn linking_numbers_blocked(
    positions: Points,
    faces: Faces,
    cycles: &[Vec<u32>],
    max_edges: usize,
    store: &Store,
) -> Result<LinkingNumbers> {
    let m = cycles.len();
    let total: usize = cycles.iter().map(Vec::len).sum();
    if total <= max_edges {
        return linking_numbers_in(positions, faces, cycles, store);
    }
    let half = (max_edges / 2).max(1);
    let mut blocks: Vec<Vec<usize>> = vec![Vec::new()];
    let mut size = 0;
    for (c, w) in cycles.iter().enumerate() {
        if size > 0 && size + w.len() > half {
            blocks.push(Vec::new());
            size = 0;
        }
        blocks.last_mut().expect("a block").push(c);
        size += w.len();
    }
    let mut out = LinkingNumbers {
        count: m,
        lk: vec![0; m * m],
        intersection: vec![0; m * m],
        stats: LinkingStats {
            cycles: m as u64,
            walk_edges: total as u64,
            ..LinkingStats::default()
        },
        under: vec![0; m * m],
    };
    for a in 0..blocks.len() {
        for b in a..blocks.len() {
            let ids: Vec<usize> = if a == b {
                blocks[a].clone()
            } else {
                blocks[a].iter().chain(&blocks[b]).copied().collect()
            };
            let sub: Vec<Vec<u32>> = ids.iter().map(|&c| cycles[c].clone()).collect();
            let r = linking_numbers_in(positions, faces, &sub, store)?;
            let k = ids.len();
            for (li, &i) in ids.iter().enumerate() {
                for (lj, &j) in ids.iter().enumerate() {
                    out.lk[i * m + j] = r.lk[li * k + lj];
                    out.under[i * m + j] = r.under[li * k + lj];
                    out.intersection[i * m + j] = r.intersection[li * k + lj];
                }
            }
            out.stats.passes += r.stats.passes;
            out.stats.retried_pairs += r.stats.retried_pairs;
            out.stats.pushed_points += r.stats.pushed_points;
        }
    }
    Ok(out)
}

/// [`linking_numbers`] with the given sequence of `(relative eps, projection direction)`
/// passes: the first for all pairs, each further one for the pairs still failing.
fn linking_numbers_with(
    positions: Points,
    faces: Faces,
    cycles: &[Vec<u32>],
    attempts: &[(f64, V3)],
    store: &Store,
) -> Result<LinkingNumbers> {
    debug_assert!(!attempts.is_empty());
    let m = cycles.len();
    let prep = prepare(positions, faces, cycles, store)?;
    // expected[i][j] = c_j . c_i, the value of Lk(c_i, c_j+) - Lk(c_i, c_j-).
    let expected = surface::crossing_counts(&prep.walks, |c| prep.crossings.of(c), store);
    for i in 0..m {
        for j in 0..=i {
            if expected[i * m + j] != -expected[j * m + i] {
                return Err(Error::Internal(format!(
                    "linking: cycles {i} and {j}: the intersection numbers are not antisymmetric"
                )));
            }
        }
    }
    let mut stats = LinkingStats {
        cycles: m as u64,
        walk_edges: prep.walks.iter().map(|w| w.len() as u64).sum(),
        pushed_points: prep.crossings.all.len() as u64,
        ..LinkingStats::default()
    };
    // Made from the first pass's sums (its subset is every cycle, in order) once its grid is
    // gone, so that they are not held while the grid is counted (2 MB at genus 176).
    let (mut over, mut under): (Vec<i64>, Vec<i64>) = (Vec::new(), Vec::new());
    // Unordered pairs (i <= j) still to be settled, with the last reason they failed.
    let mut pending: Vec<(usize, usize, String)> = Vec::new();
    for (pass, &(rel, dir)) in attempts.iter().enumerate() {
        // The cycles of the pairs to compute, in increasing order.
        let subset: Vec<usize> = if pass == 0 {
            (0..m).collect()
        } else {
            let mut s: Vec<usize> = pending.iter().flat_map(|p| [p.0, p.1]).collect();
            s.sort_unstable();
            s.dedup();
            stats.retried_pairs += pending.len() as u64;
            s
        };
        let side = |plus: bool| Pushed {
            positions,
            prep: &prep,
            subset: &subset,
            rel,
            plus,
        };
        let sums = crossings::crossing_sums(
            &side(false),
            &side(true),
            dir,
            crossings::strip_records(store.working_memory()),
            store,
        )?;
        stats.passes += 1;
        let local = |c: usize| {
            subset
                .binary_search(&c)
                .expect("every pending cycle is in the subset")
        };
        if pass == 0 {
            debug_assert_eq!(sums.cols, m);
            stats.grid = sums.stats;
            // The failing pairs' entries are written again by the pass that settles them.
            pending = (0..m)
                .flat_map(|j| (0..=j).map(move |i| (i, j)))
                .filter_map(|(i, j)| {
                    pair_failure(&sums, i, j, expected[i * m + j]).map(|why| (i, j, why))
                })
                .collect();
            let wide = |x: Vec<i32>| x.into_iter().map(i64::from).collect();
            (over, under) = (wide(sums.over), wide(sums.under));
        } else {
            let mut settle = |i: usize, j: usize| -> Option<String> {
                let (li, lj) = (local(i), local(j));
                if let Some(why) = pair_failure(&sums, li, lj, expected[i * m + j]) {
                    return Some(why);
                }
                let n = sums.cols;
                for (a, b, la, lb) in [(i, j, li, lj), (j, i, lj, li)] {
                    over[a * m + b] = sums.over[la * n + lb].into();
                    under[a * m + b] = sums.under[la * n + lb].into();
                }
                None
            };
            pending = pending
                .into_iter()
                .filter_map(|(i, j, _)| settle(i, j).map(|why| (i, j, why)))
                .collect();
        }
        if pending.is_empty() {
            break;
        }
    }
    if let Some((i, j, why)) = pending.first() {
        return Err(Error::Forms(format!(
            "linking: cycles {i} and {j}: {why}, in all {} passes (projection directions and \
             push distances; {} pairs failed)",
            attempts.len(),
            pending.len()
        )));
    }
    let intersection = expected.iter().map(|&x| -x).collect();
    Ok(LinkingNumbers {
        count: m,
        lk: over,
        intersection,
        stats,
        under,
    })
}

#[cfg(test)]
mod tests;
