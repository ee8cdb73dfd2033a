//! MJCF + STL: the XML, optionally a NUL and the STL bytes served for every mesh file.
#![no_main]

#[path = "checks.rs"]
#[allow(dead_code)] // each target runs one of the checks
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::mjcf(data));
