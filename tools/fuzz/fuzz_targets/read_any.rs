//! Format detection and every reader behind it, gzip included, on arbitrary bytes.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    hantun_fuzz_common::check(data, None, "fuzz");
});
