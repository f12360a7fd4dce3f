//! The exact predicates of the search, in two representations of the points.
//!
//! [`Float`] takes the coordinates as they are and asks Shewchuk's adaptive predicates (the
//! `robust` crate): a floating-point filter answers the clear cases, expansion arithmetic
//! the rest. That last part is slow, and it is the common case on voxel-like and CAD
//! surfaces, whose neighbouring faces are exactly coplanar (every determinant of a flat
//! neighbourhood is exactly zero, which no filter can certify).
//!
//! [`Grid`] is for meshes whose coordinates are all integer multiples of one power of two
//! `2^s` and at most `2^GRID_BITS` such steps from zero (every mesh of `f32` coordinates
//! spanning fewer than about 16 binades qualifies: a coordinate is then a 24-bit integer
//! times its own power of two). It takes the integers `x / 2^s` (exactly: a power-of-two
//! scaling) and evaluates the same determinants in `i128` arithmetic, exactly: with
//! coordinates below `2^40` in magnitude, differences are below `2^41`, 2x2 minors below
//! `2^83` and the 3x3 determinant below `3 * 2^124 < 2^127`, so nothing overflows (a debug
//! build would panic if it did). Scaling every coordinate by the same positive factor does
//! not change the sign of any determinant nor the order of any coordinates, so both
//! representations give the same answers, bit for bit; the tests compare them.
//!
//! Each representation also says where a triangle's plane is ([`Kernel::plane`]): the grid
//! keeps the normal and offset of the plane, so that a point's side of it is three products
//! instead of a determinant; the float one keeps nothing and asks `orient3d`.

use std::cmp::Ordering;

use robust::{Coord, Coord3D};

/// The largest magnitude of a grid coordinate, as a power of two: see the module docs.
pub const GRID_BITS: i32 = 40;

/// Exact orientation predicates over one representation of points.
pub trait Kernel: Copy + Send + Sync {
    /// A point.
    type P: Copy + Default;
    /// What the kernel keeps of a triangle's plane.
    type Plane: Copy + Default;
    /// The point at `p` (exact).
    fn point(&self, p: [f64; 3]) -> Self::P;
    /// The sign of the orientation of `d` against the plane `a, b, c`, as `robust::orient3d`
    /// gives it (positive when `d` is below, seen from where `a, b, c` turn counterclockwise).
    fn orient3d(a: Self::P, b: Self::P, c: Self::P, d: Self::P) -> i8;
    /// The sign of the orientation of `a, b, c` projected along axis `k` (dropping
    /// coordinate `k`, keeping the other two in cyclic order), as `robust::orient2d`.
    fn orient2d(a: Self::P, b: Self::P, c: Self::P, k: usize) -> i8;
    /// The lexicographic order of the coordinates of `a` and `b`: all three, or (`Some(k)`)
    /// the two that remain when coordinate `k` is dropped, in cyclic order.
    fn lex(a: Self::P, b: Self::P, drop: Option<usize>) -> Ordering;
    /// The plane of the triangle `t`.
    fn plane(t: &[Self::P; 3]) -> Self::Plane;
    /// `orient3d(t[0], t[1], t[2], q)`, with `plane` the plane of `t`.
    fn side(plane: &Self::Plane, t: &[Self::P; 3], q: Self::P) -> i8;
    /// The first axis along which `t` projects to a triangle of non-zero area, with the sign
    /// of that projection (`orient2d(t[0], t[1], t[2], k)`); `None` when `t` has zero area.
    fn axis(plane: &Self::Plane, t: &[Self::P; 3]) -> Option<(usize, i8)> {
        let _ = plane;
        (0..3)
            .map(|k| (k, Self::orient2d(t[0], t[1], t[2], k)))
            .find(|&(_, s)| s != 0)
    }
}

fn sign(x: f64) -> i8 {
    if x > 0.0 {
        1
    } else if x < 0.0 {
        -1
    } else {
        0
    }
}

/// Points as they are, decided by Shewchuk's adaptive predicates.
#[derive(Clone, Copy, Debug)]
pub struct Float;

impl Kernel for Float {
    type P = [f64; 3];
    type Plane = ();

    fn point(&self, p: [f64; 3]) -> [f64; 3] {
        p
    }

    fn orient3d(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> i8 {
        let c3 = |p: [f64; 3]| Coord3D {
            x: p[0],
            y: p[1],
            z: p[2],
        };
        sign(robust::orient3d(c3(a), c3(b), c3(c), c3(d)))
    }

    fn orient2d(a: [f64; 3], b: [f64; 3], c: [f64; 3], k: usize) -> i8 {
        let c2 = |p: [f64; 3]| Coord {
            x: p[(k + 1) % 3],
            y: p[(k + 2) % 3],
        };
        sign(robust::orient2d(c2(a), c2(b), c2(c)))
    }

    fn lex(a: [f64; 3], b: [f64; 3], drop: Option<usize>) -> Ordering {
        let key = |x: [f64; 3]| match drop {
            None => x,
            Some(k) => [x[(k + 1) % 3], x[(k + 2) % 3], 0.0],
        };
        key(a)
            .partial_cmp(&key(b))
            .expect("coordinates are finite, so they compare")
    }

    fn plane(_: &[[f64; 3]; 3]) {}

    fn side(_: &(), t: &[[f64; 3]; 3], q: [f64; 3]) -> i8 {
        Self::orient3d(t[0], t[1], t[2], q)
    }
}

/// Points as integers on a grid of step `2^s`, decided in `i128` arithmetic.
#[derive(Clone, Copy, Debug)]
pub struct Grid {
    /// `2^-s`: a grid coordinate is the coordinate times this (exactly).
    scale: f64,
}

/// The plane of a grid triangle `a, b, c`: the normal `n = (b - a) x (c - a)` and `n . a`;
/// for a plane normal to axis `k` (most of a voxel or CAD surface), `k` with `a[k]` and
/// the sign of `n[k]`, which decide a point's side with one comparison.
#[derive(Clone, Copy, Debug, Default)]
pub struct GridPlane {
    n: [i128; 3],
    offset: i128,
    /// `Some((k, a[k], sign of n[k]))` when `n` is along axis `k`.
    along: Option<(usize, i64, i8)>,
}

fn sign_i(x: i128) -> i8 {
    x.signum() as i8
}

impl Grid {
    /// The grid of the coordinates `xs` when there is one: all of them integer multiples
    /// of one power of two, at most `2^GRID_BITS` steps from zero, and the step's cube
    /// far from `f64` underflow (so that the grid kernel's answers are the float ones).
    #[cfg(test)]
    pub fn of(xs: impl Iterator<Item = f64>) -> Option<Grid> {
        let (low, high) = grid_exponents(xs)?;
        Grid::from_exponents(low, high)
    }

    /// The grid from [`grid_exponents`]' result, when it qualifies.
    pub fn from_exponents(low: i32, high: i32) -> Option<Grid> {
        if low == i32::MAX {
            // No non-zero coordinate: every point is the origin.
            return Some(Grid { scale: 1.0 });
        }
        // |x| < 2^(high + 1) and x a multiple of 2^low: |x / 2^low| < 2^(high + 1 - low).
        if high + 1 - low > GRID_BITS || !(-1000..=1000).contains(&low) {
            return None;
        }
        Some(Grid {
            scale: f64::from_bits(((1023 - low) as u64) << 52),
        })
    }
}

/// The exponent of the lowest set bit and of the highest over the non-zero, finite `xs`
/// (`(i32::MAX, i32::MIN)` when there is none), or `None` when some value is not finite.
pub fn grid_exponents(xs: impl Iterator<Item = f64>) -> Option<(i32, i32)> {
    let mut acc = (i32::MAX, i32::MIN);
    for x in xs {
        acc = merge_exponents(acc, exponents(x)?);
    }
    Some(acc)
}

/// Merges two results of [`grid_exponents`].
pub fn merge_exponents(a: (i32, i32), b: (i32, i32)) -> (i32, i32) {
    (a.0.min(b.0), a.1.max(b.1))
}

/// The exponents of `x`'s lowest and highest set bits (`(i32::MAX, i32::MIN)` for zero),
/// `None` when it is not finite.
pub fn exponents(x: f64) -> Option<(i32, i32)> {
    if !x.is_finite() {
        return None;
    }
    if x == 0.0 {
        return Some((i32::MAX, i32::MIN));
    }
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let fraction = bits & ((1 << 52) - 1);
    let (mantissa, e) = if biased == 0 {
        (fraction, -1074)
    } else {
        (fraction | 1 << 52, biased - 1075)
    };
    // x = mantissa * 2^e.
    let low = e + mantissa.trailing_zeros() as i32;
    let high = e + 63 - mantissa.leading_zeros() as i32;
    Some((low, high))
}

impl Kernel for Grid {
    type P = [i64; 3];
    type Plane = GridPlane;

    fn point(&self, p: [f64; 3]) -> [i64; 3] {
        p.map(|x| {
            let g = x * self.scale;
            debug_assert!(g.fract() == 0.0 && g.abs() <= (1u64 << GRID_BITS) as f64);
            g as i64
        })
    }

    fn orient3d(a: [i64; 3], b: [i64; 3], c: [i64; 3], d: [i64; 3]) -> i8 {
        let [ad, bd, cd] = [a, b, c].map(|p| [0, 1, 2].map(|k| (p[k] - d[k]) as i128));
        let m = |u: [i128; 3], v: [i128; 3], i: usize, j: usize| u[i] * v[j] - u[j] * v[i];
        let det = ad[0] * m(bd, cd, 1, 2) + bd[0] * m(cd, ad, 1, 2) + cd[0] * m(ad, bd, 1, 2);
        sign_i(det)
    }

    fn orient2d(a: [i64; 3], b: [i64; 3], c: [i64; 3], k: usize) -> i8 {
        let (x, y) = ((k + 1) % 3, (k + 2) % 3);
        let d = |p: [i64; 3], i: usize| (p[i] - c[i]) as i128;
        sign_i(d(a, x) * d(b, y) - d(a, y) * d(b, x))
    }

    fn lex(a: [i64; 3], b: [i64; 3], drop: Option<usize>) -> Ordering {
        match drop {
            None => a.cmp(&b),
            Some(k) => {
                let (x, y) = ((k + 1) % 3, (k + 2) % 3);
                (a[x], a[y]).cmp(&(b[x], b[y]))
            }
        }
    }

    fn plane(t: &[[i64; 3]; 3]) -> GridPlane {
        let u = [0, 1, 2].map(|k| (t[1][k] - t[0][k]) as i128);
        let v = [0, 1, 2].map(|k| (t[2][k] - t[0][k]) as i128);
        let n = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        let offset = (0..3).map(|k| n[k] * t[0][k] as i128).sum();
        let zero = n.map(|x| x == 0);
        let along = match zero {
            [false, true, true] => Some(0),
            [true, false, true] => Some(1),
            [true, true, false] => Some(2),
            _ => None,
        }
        .map(|k| (k, t[0][k], sign_i(n[k])));
        GridPlane { n, offset, along }
    }

    fn side(plane: &GridPlane, _: &[[i64; 3]; 3], q: [i64; 3]) -> i8 {
        // orient3d(a, b, c, q) = det[a - q; b - q; c - q] = -n . (q - a) = n . a - n . q,
        // which is n[k] * (a[k] - q[k]) for a normal along axis k.
        if let Some((k, at, s)) = plane.along {
            return s * (at.cmp(&q[k]) as i8);
        }
        let nq: i128 = (0..3).map(|k| plane.n[k] * q[k] as i128).sum();
        sign_i(plane.offset - nq)
    }

    fn axis(plane: &GridPlane, _: &[[i64; 3]; 3]) -> Option<(usize, i8)> {
        // Projected along k, the doubled signed area is the normal's component k.
        (0..3)
            .find(|&k| plane.n[k] != 0)
            .map(|k| (k, sign_i(plane.n[k])))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponents_of_a_few_values() {
        assert_eq!(exponents(1.0), Some((0, 0)));
        assert_eq!(exponents(6.0), Some((1, 2)));
        assert_eq!(exponents(-0.375), Some((-3, -2)));
        assert_eq!(exponents(0.0), Some((i32::MAX, i32::MIN)));
        assert_eq!(exponents(f64::from_bits(1)), Some((-1074, -1074)));
        assert_eq!(exponents(f64::NAN), None);
    }

    #[test]
    fn a_grid_needs_few_binades() {
        let g = Grid::of([0.25, -3.0, 100.5].into_iter()).expect("a grid");
        assert_eq!(g.point([0.25, -3.0, 100.5]), [1, -12, 402]);
        assert!(Grid::of([1e-9, 1e9].into_iter()).is_none());
        assert!(Grid::of([0.1].into_iter()).is_none(), "53 significant bits");
        assert!(Grid::of([0.1f32 as f64, 1.0].into_iter()).is_some());
    }

    #[test]
    fn the_extreme_grid_determinant_fits() {
        // Corners at +-2^40 give the largest differences; the debug build checks overflow.
        let m = 1i64 << GRID_BITS;
        let (a, b, c, d) = ([m, -m, -m], [-m, m, -m], [-m, -m, m], [m, m, m]);
        let f = |p: [i64; 3]| p.map(|x| x as f64);
        assert_eq!(
            Grid::orient3d(a, b, c, d),
            Float::orient3d(f(a), f(b), f(c), f(d))
        );
        let t = [a, b, c];
        assert_eq!(
            Grid::side(&Grid::plane(&t), &t, d),
            Grid::orient3d(a, b, c, d)
        );
    }
}
