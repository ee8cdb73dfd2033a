//! Shared by the fuzz targets (included with `#[path]`).

use fame_geom::Shape;
use fame_geom::io;

/// Splits a fuzz input at its first NUL byte: the main file, and the companion file (sidecar,
/// seg or STL) if there is a NUL.
#[allow(dead_code)] // the GLB target has no companion file
pub fn split(data: &[u8]) -> (&[u8], Option<&[u8]>) {
    match data.iter().position(|&b| b == 0) {
        Some(at) => (&data[..at], Some(&data[at + 1..])),
        None => (data, None),
    }
}

/// Whatever a loader accepts must be a valid shape that the canonical GLB writer can write
/// and the GLB reader read back.
pub fn check_loaded(shape: &Shape) {
    shape.validate().expect("a loaded shape is valid");
    let bytes = io::glb_to_vec(shape).expect("a loaded shape can be written as GLB");
    io::read_glb_slice(&bytes, std::path::Path::new("roundtrip.glb"))
        .expect("a written GLB reads back");
}
