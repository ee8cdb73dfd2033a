//! OBJ + JSON sidecar: the OBJ text, optionally a NUL and the sidecar's JSON.
#![no_main]

use std::path::Path;

use fame_geom::io::{self, Limits, Sidecar};
use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    let (obj, sidecar) = common::split(data);
    let obj_path = Path::new("fuzz.obj");
    let sidecar_path = Path::new("fuzz.fame.json");
    let sidecar = match sidecar.map(std::str::from_utf8) {
        None => None,
        Some(Err(_)) => return,
        Some(Ok(text)) => match Sidecar::from_json_str(text, sidecar_path) {
            Ok(sidecar) => Some(sidecar),
            Err(e) => {
                assert!(e.to_string().contains("fuzz.fame.json"), "{e}");
                return;
            }
        },
    };
    let limits = Limits::default();
    match io::read_obj_slice(
        obj,
        obj_path,
        sidecar.as_ref().map(|s| (s, sidecar_path)),
        &limits,
    ) {
        Ok(import) => common::check_loaded(&import.shape),
        Err(e) => {
            let message = e.to_string();
            assert!(
                message.contains("fuzz.obj") || message.contains("fuzz.fame.json"),
                "{message}"
            );
        }
    }
});
