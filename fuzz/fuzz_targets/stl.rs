//! STL alone (binary and ASCII).
#![no_main]

use std::path::Path;

use fame_geom::io::{self, Limits};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let path = Path::new("fuzz.stl");
    match io::parse_stl(data, path, &Limits::default()) {
        Ok(mesh) => {
            let n = mesh.vertices().len() as u32;
            assert!(mesh.triangles().iter().flatten().all(|&i| i < n));
            assert!(mesh.vertices().iter().all(|v| v.is_finite()));
        }
        Err(e) => assert!(e.to_string().contains("fuzz.stl"), "{e}"),
    }
});
