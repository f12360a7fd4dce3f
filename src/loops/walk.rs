//! Closed walks on a mesh: the loops' representation.
//!
//! A closed walk is a vertex sequence in which consecutive vertices, and the last and the
//! first, are joined by edges; the first vertex is not repeated at the end. As a Z2 chain an
//! immediate backtrack `x, y, x` is null, so [`reduce`] cancels backtracks and repeats: the
//! walk then has the same class and is never longer.

use crate::mesh::Points;
/// Cancels consecutive repeats and immediate backtracks, cyclically.
///
/// # Complexity
/// O(length) with a stack.
pub fn reduce(walk: Vec<u32>) -> Vec<u32> {
    let mut stack: Vec<u32> = Vec::with_capacity(walk.len());
    for v in walk {
        if stack.last() == Some(&v) {
            continue;
        }
        if stack.len() >= 2 && stack[stack.len() - 2] == v {
            stack.pop();
            continue;
        }
        stack.push(v);
    }
    // Cyclic wrap: the end may repeat or backtrack into the start.
    loop {
        let n = stack.len();
        if n >= 2 && stack[0] == stack[n - 1] {
            stack.pop();
        } else if n >= 3 && stack[1] == stack[n - 1] {
            // ... y, [x, y, ...]: the walk ends with y -> x -> y: drop x and the final y.
            stack.remove(0);
            stack.pop();
        } else if n >= 3 && stack[0] == stack[n - 2] {
            // [..., x, y] then back to x: y is a spur.
            stack.pop();
        } else {
            break;
        }
    }
    if stack.len() < 3 {
        stack.clear();
    }
    stack
}

/// The Euclidean length of a closed walk.
pub fn length<'p>(positions: impl Into<Points<'p>>, walk: &[u32]) -> f64 {
    let positions = positions.into();
    let n = walk.len();
    (0..n)
        .map(|i| {
            let (a, b) = (
                positions.get(walk[i] as usize),
                positions.get(walk[(i + 1) % n] as usize),
            );
            ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
        })
        .sum()
}

/// Whether the walk visits each vertex at most once.
pub fn is_simple(walk: &[u32]) -> bool {
    let mut sorted = walk.to_vec();
    sorted.sort_unstable();
    sorted.windows(2).all(|w| w[0] != w[1])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reduce_cancels_spurs_and_repeats() {
        assert_eq!(reduce(vec![1, 2, 3, 4]), vec![1, 2, 3, 4]);
        assert_eq!(reduce(vec![1, 2, 2, 3, 9, 3, 4, 1]), vec![1, 2, 3, 4]);
        // Wraps around the end.
        assert_eq!(reduce(vec![5, 1, 2, 3, 1]), vec![1, 2, 3]);
        assert_eq!(reduce(vec![1, 2, 3, 4, 5, 4]), vec![1, 2, 3, 4]);
        // A walk that goes out and back is null.
        assert_eq!(reduce(vec![1, 2, 3, 2]), Vec::<u32>::new());
        assert_eq!(reduce(vec![1, 2]), Vec::<u32>::new());
    }
}
