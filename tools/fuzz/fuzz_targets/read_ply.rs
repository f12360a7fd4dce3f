//! The ply reader on arbitrary bytes: an error is fine, a panic, a hang or an allocation
//! sized by an unchecked count is not. A mesh that reads is also validated and, when
//! small, sent through the loop computation (Steps 1 to 5).
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    hantun_fuzz_common::check(data, Some(hantun::input::Format::Ply), "fuzz.ply");
});
