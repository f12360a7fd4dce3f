//! The grid records of one strip put in order: `[column, row, segment]`, sorted.
//!
//! Within a strip, the occupied cells are few enough that a counting sort by cell (a
//! histogram, its prefix sums and one stable scatter) beats a comparison sort of the
//! records, which was a fifth of the linking step's time. The records are written in the
//! order of their segments, and a segment lists each of its cells once, so within a cell
//! they come in increasing segment order (the minus family's segments before the plus
//! family's, whose ids carry the [`super::PLUS`] tag): the stable scatter yields exactly the
//! order of the sort. A strip whose cell range is much larger than its records (sparse
//! columns) is sorted as before.

use rayon::prelude::*;

/// At most this many cells of the strip's range per record for the counting sort (4 bytes
/// a cell).
const CELLS_PER_RECORD: usize = 2;

/// The records `entries` sorted (records are unique, so the order is a function of the
/// input).
pub(super) fn sorted(mut entries: Vec<[u32; 3]>) -> Vec<[u32; 3]> {
    let Some(first) = entries.first() else {
        return entries;
    };
    let (mut x0, mut x1, mut y0, mut y1) = (first[0], first[0], first[1], first[1]);
    for e in &entries {
        x0 = x0.min(e[0]);
        x1 = x1.max(e[0]);
        y0 = y0.min(e[1]);
        y1 = y1.max(e[1]);
    }
    let (w, h) = ((x1 - x0) as usize + 1, (y1 - y0) as usize + 1);
    let cells = w.checked_mul(h).filter(|&n| {
        n <= CELLS_PER_RECORD * entries.len() + 4096 && entries.len() < u32::MAX as usize
    });
    let Some(cells) = cells else {
        entries.par_sort_unstable();
        return entries;
    };
    let key = |e: &[u32; 3]| (e[0] - x0) as usize * h + (e[1] - y0) as usize;
    // starts[k] = the first slot of cell k, then the next free slot as the scatter fills it.
    let mut starts = vec![0u32; cells + 1];
    for e in &entries {
        starts[key(e) + 1] += 1;
    }
    for k in 0..cells {
        starts[k + 1] += starts[k];
    }
    let mut out = vec![[0u32; 3]; entries.len()];
    for e in &entries {
        let slot = &mut starts[key(e)];
        out[*slot as usize] = *e;
        *slot += 1;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counting_sort_is_the_sort() {
        // Dense and sparse cell ranges, records unique, in an order with runs per segment.
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 33) as u32
        };
        for spread in [4u32, 64, 100_000] {
            let mut e: Vec<[u32; 3]> = Vec::new();
            for id in 0..2000u32 {
                let (cx, cy) = (next() % spread + 7, next() % spread + 3);
                let tag = if id >= 1000 { super::super::PLUS } else { 0 };
                for dx in 0..2 {
                    e.push([cx + dx, cy, id | tag]);
                }
            }
            let mut want = e.clone();
            want.sort_unstable();
            assert_eq!(sorted(e), want, "spread {spread}");
        }
        assert!(sorted(Vec::new()).is_empty());
    }
}
