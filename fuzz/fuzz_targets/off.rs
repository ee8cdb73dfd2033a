//! OFF + seg: the OFF text, optionally a NUL and the seg file.
#![no_main]

use std::path::Path;

use fame_geom::io::{self, Limits};
use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    let (off, seg) = common::split(data);
    let off_path = Path::new("fuzz.off");
    let seg_path = Path::new("fuzz.seg");
    match io::read_off_slice(
        off,
        off_path,
        seg.map(|s| (s, seg_path)),
        &Limits::default(),
    ) {
        Ok(shape) => common::check_loaded(&shape),
        Err(e) => {
            let message = e.to_string();
            assert!(
                message.contains("fuzz.off") || message.contains("fuzz.seg"),
                "{message}"
            );
        }
    }
});
