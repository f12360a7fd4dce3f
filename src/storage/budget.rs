//! The memory budget: parsing `--memory-budget` and the default share of the machine.
//!
//! The budget bounds the process's anonymous memory. A quarter goes to the large arrays of
//! a [`Store`](super::Store) on the heap ([`heap_share`]; beyond it they spill to mapped
//! files, which are page cache, not anonymous memory); half is the working memory of the
//! stages (the linking step sizes its blocks by it); the last quarter is headroom for the
//! level-set front, loops, the balls of the shortest-path trees, allocator slack.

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
    fn default_budget_is_positive_here() {
        if cfg!(target_os = "linux") {
            assert!(default_budget().unwrap() > 0);
        }
    }
}
