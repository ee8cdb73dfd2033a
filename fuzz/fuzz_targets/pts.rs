//! `.pts` + seg: the point text, optionally a NUL and the seg file.
#![no_main]

#[path = "checks.rs"]
#[allow(dead_code)] // each target runs one of the checks
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::pts(data));
