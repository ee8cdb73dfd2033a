//! File I/O: the canonical GLB, importers (OBJ + JSON sidecar, IKEA MJCF + STL, OFF + seg)
//! and exporters (OBJ, labelled PLY point clouds).
//!
//! Every loader names the file and the field at fault in its errors, and refuses inputs past
//! the documented limits ([`Limits`]) instead of exhausting memory. Every writer writes to a
//! temporary name in the destination folder and renames it into place, so an interrupted
//! write never leaves a half-written file behind.

mod atomic;
mod glb;
mod mjcf;
mod obj;
mod off;
mod ply;
mod sidecar;
mod stl;

pub use self::atomic::*;
pub use self::glb::*;
pub use self::mjcf::*;
pub use self::obj::*;
pub use self::off::*;
pub use self::ply::*;
pub use self::sidecar::*;
pub use self::stl::*;
