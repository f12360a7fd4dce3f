//! The intersection pairing of two families, and the radius it gives each root.
//!
//! The mod-2 intersection number `a . b` of two closed walks is the number of edges of `b`
//! that a copy of `a` pushed off to its left crosses: at each vertex `x` of `a`, between the
//! edge to the next vertex and the edge to the previous one counter-clockwise, every other
//! edge at `x` is crossed once. This is the cochain dual to `a`, so `a . b` is its sum over
//! `b`'s edges (overlaps and repeated vertices need no special case over Z2).
//!
//! With `P[k][i] = h_k . t_i` for the current handles and tunnels and `M = P^-1`, a tunnel
//! `t'` has coefficient `c_i = sum_k M[i][k] (h_k . t')` on `t_i`. A new tunnel can enter the
//! family only if it is shorter than some `t_i` with `c_i = 1`, and then it crosses some
//! `h_k` with `M[i][k] = 1`. So the roots on `h_k` need to grow only to half the longest
//! `t_i` with `M[i][k] = 1`, not to half the longest tunnel; likewise for the tunnels' roots
//! with `P` transposed.

use std::collections::HashSet;

use crate::linking::z2;
use crate::topology::surface::Surface;

use super::Walks;

fn key(x: u32, y: u32) -> u64 {
    let (a, b) = if x < y { (x, y) } else { (y, x) };
    (a as u64) << 32 | b as u64
}

/// The edges crossed by the left push-off of `a` (an odd number of times).
fn pushoff(s: &Surface, a: &Walks) -> HashSet<u64> {
    let mut crossed = HashSet::new();
    for w in a {
        let n = w.len();
        if n < 3 {
            continue;
        }
        for i in 0..n {
            let (p, x, q) = (w[(i + n - 1) % n], w[i], w[(i + 1) % n]);
            let ring = s.neighbours(x);
            let (Some(iq), Some(ip)) = (
                ring.iter().position(|&y| y == q),
                ring.iter().position(|&y| y == p),
            ) else {
                continue;
            };
            let d = ring.len();
            let mut j = (iq + 1) % d;
            while j != ip {
                let k = key(x, ring[j]);
                if !crossed.remove(&k) {
                    crossed.insert(k);
                }
                j = (j + 1) % d;
            }
        }
    }
    crossed
}

/// `P[k][i] = a_k . b_i` over Z2.
pub(super) fn pairing(s: &Surface, a: &[Walks], b: &[Walks]) -> z2::BitMatrix {
    let mut p = z2::BitMatrix::new(a.len(), b.len());
    for (k, ak) in a.iter().enumerate() {
        let crossed = pushoff(s, ak);
        for (i, bi) in b.iter().enumerate() {
            let mut odd = false;
            for w in bi {
                for j in 0..w.len() {
                    if crossed.contains(&key(w[j], w[(j + 1) % w.len()])) {
                        odd = !odd;
                    }
                }
            }
            p.set(k, i, odd);
        }
    }
    p
}

/// `M = P^-1` for `P[k][i] = a_k . b_i`: rows by loops of `b`, columns by loops of `a`
/// (`M[i][k] = 1` when `a_k` is a term of the dual of `b_i`); `None` when the pairing is
/// singular (it never is for handles and tunnels).
pub(super) fn duals(s: &Surface, a: &[Walks], b: &[Walks]) -> Option<z2::BitMatrix> {
    z2::inverse(&pairing(s, a, b))
}
