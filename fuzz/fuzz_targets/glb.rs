//! The canonical GLB (and glTF JSON) reader.
#![no_main]

use std::path::Path;

use fame_geom::io;
use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    // A directory that does not exist: a `.gltf`'s relative buffer URIs resolve to nothing.
    let path = Path::new("/nonexistent-fame-fuzz/fuzz.glb");
    match io::read_glb_slice(data, path) {
        Ok(shape) => common::check_loaded(&shape),
        Err(e) => assert!(e.to_string().contains("fuzz.glb"), "{e}"),
    }
});
