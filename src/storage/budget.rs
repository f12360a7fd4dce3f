//! The memory budget: parsing `--memory-budget` and the default share of the machine.
//!
//! The budget bounds the process's anonymous memory. A quarter goes to the large arrays of
//! a [`Store`](super::Store) on the heap ([`heap_share`]; beyond it they spill to mapped
//! files, which are page cache, not anonymous memory); half is the working memory of the
//! stages (the linking step sizes its grid strips by it); the last quarter is headroom for the
//! level-set front, loops, the balls of the shortest-path trees, allocator slack.
//!
//! A budget has a floor, [`minimum_budget`], below which its cost grows steeply: the linking
//! step cuts its grid in strips that follow the working memory, and each strip costs a pass
//! over the curves' chunks, so too small a budget for the mesh means hundreds or thousands
//! of strips. `hantun loops` refuses such a budget as soon as the mesh is read rather than
//! run for many times as long.

use std::fs;

/// Parses a size such as `768M`, `4G`, `1.5G`, `512k` or `1000000` (bytes). Suffixes are
/// binary (`K` = 1024) and case-insensitive; a trailing `B` or `iB` is allowed.
///
/// # Errors
/// A message naming the text when it is not a positive size.
pub fn parse_size(text: &str) -> Result<u64, String> {
    let t = text.trim();
    let lower = t.to_ascii_lowercase();
    let body = lower
        .strip_suffix("ib")
        .or_else(|| lower.strip_suffix('b'))
        .unwrap_or(&lower);
    let (number, shift) = match body.chars().last() {
        Some('k') => (&body[..body.len() - 1], 10),
        Some('m') => (&body[..body.len() - 1], 20),
        Some('g') => (&body[..body.len() - 1], 30),
        Some('t') => (&body[..body.len() - 1], 40),
        _ => (body, 0),
    };
    let bad = || format!("{text:?} is not a size (examples: 768M, 4G, 1.5G, 1000000)");
    let x: f64 = number.trim().parse().map_err(|_| bad())?;
    let bytes = x * (1u64 << shift) as f64;
    if !bytes.is_finite() || bytes < 1.0 || bytes >= u64::MAX as f64 {
        return Err(bad());
    }
    Ok(bytes as u64)
}

/// The part of a budget that the arrays of a store may take on the heap.
pub fn heap_share(budget: u64) -> u64 {
    budget / 4
}

/// The fixed part of [`minimum_budget`]: a few pages for each of the store's arrays and the
/// smallest strip of the linking grid.
const MINIMUM_FIXED: u64 = 64 << 10;

/// The part of [`minimum_budget`] per element (vertex or face) of the mesh. The linking
/// grid holds about 3.4 records per face of the mesh on the 1M-triangle genus-176 lattice
/// (a basis of 524K walk edges), and a strip takes an eighth of the budget at 32 bytes a
/// record; at 10 bytes an element (15 per face on a closed surface, where there are about
/// half as many vertices as faces) the grid is cut in at most about 64 strips, which
/// measured there cost at most 1.5 times the link phase of one strip.
const MINIMUM_PER_ELEMENT: u64 = 10;

/// The smallest memory budget worth running a mesh of `vertices` and `faces` under: above
/// it the run costs at most about twice the unbounded run; below it, the linking step's
/// strips multiply. About 15 bytes a face (about 14M for a million faces); no less than 64 KiB.
pub fn minimum_budget(vertices: u64, faces: u64) -> u64 {
    MINIMUM_FIXED.saturating_add(MINIMUM_PER_ELEMENT.saturating_mul(vertices.saturating_add(faces)))
}

/// [`minimum_budget`] as a check: `budget` when it is at least the minimum for the mesh.
///
/// # Errors
/// [`Error::Options`](crate::error::Error::Options) naming the budget, the minimum and the mesh's
/// counts when it is below.
pub fn require_minimum(budget: u64, vertices: u64, faces: u64) -> crate::error::Result<u64> {
    let min = minimum_budget(vertices, faces);
    if budget >= min {
        return Ok(budget);
    }
    Err(crate::error::Error::Options(format!(
        "memory budget {} is below the minimum {} for this mesh ({vertices} vertices, {faces} \
         faces); give --memory-budget {} or more",
        show_size(budget),
        show_size(min),
        show_size(min),
    )))
}

/// A size as [`parse_size`] reads it, rounded up to a tenth of its unit (`15.6M`, `96K`,
/// `512`), so that the text given back is never below the size.
pub fn show_size(bytes: u64) -> String {
    for (shift, unit) in [(40, 'T'), (30, 'G'), (20, 'M'), (10, 'K')] {
        let one = 1u64 << shift;
        if bytes >= one {
            let tenths = (bytes as u128 * 10).div_ceil(one as u128);
            return if tenths % 10 == 0 {
                format!("{}{unit}", tenths / 10)
            } else {
                format!("{}.{}{unit}", tenths / 10, tenths % 10)
            };
        }
    }
    bytes.to_string()
}

/// The default budget: half of the memory available now, lowered to three quarters of the
/// process's data limit (`RLIMIT_DATA`, as `prlimit --data` sets it) when there is one.
/// `None` when neither can be read (not Linux): no bound.
pub fn default_budget() -> Option<u64> {
    let available = meminfo("MemAvailable:").map(|b| b / 2);
    let limit = data_limit().map(|b| b / 4 * 3);
    match (available, limit) {
        (Some(a), Some(l)) => Some(a.min(l)),
        (a, l) => a.or(l),
    }
}

fn meminfo(key: &str) -> Option<u64> {
    let text = fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with(key))?;
    let kib: u64 = line[key.len()..]
        .trim()
        .trim_end_matches("kB")
        .trim()
        .parse()
        .ok()?;
    Some(kib * 1024)
}

/// The soft `RLIMIT_DATA` of this process, from `/proc/self/limits`.
fn data_limit() -> Option<u64> {
    let text = fs::read_to_string("/proc/self/limits").ok()?;
    let line = text.lines().find(|l| l.starts_with("Max data size"))?;
    let soft = line["Max data size".len()..].split_whitespace().next()?;
    soft.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes() {
        assert_eq!(parse_size("768M"), Ok(768 << 20));
        assert_eq!(parse_size("4g"), Ok(4 << 30));
        assert_eq!(parse_size("1.5GiB"), Ok(3 << 29));
        assert_eq!(parse_size("512kB"), Ok(512 << 10));
        assert_eq!(parse_size("1000000"), Ok(1_000_000));
        for bad in ["", "M", "-1G", "0", "12X", "nanG", "1e40T"] {
            assert!(parse_size(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn minimum_budgets() {
        // The 1M-triangle genus-176 lattice.
        let min = minimum_budget(539_650, 1_080_000);
        assert_eq!(show_size(min), "15.6M");
        assert!(parse_size(&show_size(min)).unwrap() >= min);
        assert_eq!(minimum_budget(0, 0), 64 << 10);
        assert_eq!(require_minimum(min, 539_650, 1_080_000).unwrap(), min);
        let e = require_minimum(1024, 539_650, 1_080_000).unwrap_err();
        assert!(e.is_bad_input());
        assert_eq!(
            e.to_string(),
            "invalid option: memory budget 1K is below the minimum 15.6M for this mesh (539650 vertices, \
             1080000 faces); give --memory-budget 15.6M or more"
        );
        for (b, text) in [(512, "512"), (96 << 10, "96K"), ((3 << 29) + 1, "1.6G")] {
            assert_eq!(show_size(b), text);
        }
    }

    #[test]
    fn default_budget_is_positive_here() {
        if cfg!(target_os = "linux") {
            assert!(default_budget().unwrap() > 0);
        }
    }
}
