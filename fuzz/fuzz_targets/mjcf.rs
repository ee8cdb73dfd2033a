//! MJCF + STL: the XML, optionally a NUL and the STL bytes served for every mesh file.
#![no_main]

use std::path::Path;

use fame_geom::GeomError;
use fame_geom::io::{self, Limits};
use libfuzzer_sys::fuzz_target;

#[path = "common.rs"]
mod common;

fuzz_target!(|data: &[u8]| {
    let (xml, stl) = common::split(data);
    let path = Path::new("/nonexistent-fame-fuzz/fuzz.xml");
    let limits = Limits::default();
    let mut mesh = |file: &Path| match stl {
        Some(bytes) => Ok(bytes.to_vec()),
        None => Err(GeomError::io(
            file,
            std::io::Error::from(std::io::ErrorKind::NotFound),
        )),
    };
    match io::read_mjcf_slice(xml, path, &limits, &mut mesh) {
        Ok(import) => common::check_loaded(&import.shape),
        Err(e) => assert!(e.to_string().contains("fuzz.xml"), "{e}"),
    }
});
