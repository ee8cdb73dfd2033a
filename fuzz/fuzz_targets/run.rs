//! `run.json`: open a run folder holding it and list its next parents, as a resume does.
#![no_main]

#[path = "checks.rs"]
#[allow(dead_code)] // each target runs one of the checks
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::run(data));
