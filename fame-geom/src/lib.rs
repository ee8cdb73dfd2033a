//! Shapes, parts, contacts, file I/O, surface sampling, part placement and static stability:
//! the geometric foundation of FAME-rs.
//!
//! A [`Shape`] is a segmented 3D object in the canonical frame (+Z up, resting on z = 0): a
//! set of [`Part`]s (a triangle [`Mesh`], an optional functionality [`Label`] and the part's
//! own surface [`Sample`]s), the [`Contact`] points where parts touch, [`SymmetryGroup`]s and
//! the shape's [`Category`]s. Everything the evolution needs from geometry lives here. A part
//! may instead be a point set ([`Part::is_point_set`], read from a `.pts` file with
//! [`io::read_pts`], normals by [`estimate_normals`]): scored and exported as points, never
//! evolved.
//!
//! # Overview
//!
//! ```
//! use fame_geom::{testutil, Label};
//!
//! let chair = testutil::box_chair();
//! chair.validate().unwrap();
//! assert!(chair.labels().contains(&Label::SITTING));
//! assert!((chair.diagonal() - (0.5f32 * 0.5 + 0.5 * 0.5 + 0.9 * 0.9).sqrt()).abs() < 1e-5);
//! ```
//!
//! # Crate features
//!
//! - `serde` (default): serde derives on the persisted types.
//! - `parallel` (default): rayon where work fans out over parts; results are bit-identical
//!   without it.
//! - `testutil`: fixture shapes for tests (the `testutil` module: box chair, table, cart, cube).

mod aabb;
mod contact;
mod decimate;
mod detect;
mod error;
mod hull;
pub mod io;
mod label;
pub mod math;
mod mesh;
mod normals;
mod overlap;
mod part;
mod placement;
mod sampling;
pub mod seed;
mod shape;
mod soundness;
mod stability;
mod transform;
mod upright;

#[cfg(any(test, feature = "testutil"))]
pub mod testutil;

pub use crate::aabb::Aabb;
pub use crate::contact::{Contact, SymmetryGroup};
pub use crate::decimate::{DECIMATE_KEEP_SMALL, DecimateReport, decimate_mesh, decimate_shape};
pub use crate::detect::*;
pub use crate::error::{GeomError, Result};
pub use crate::hull::*;
pub use crate::label::{Category, Label, Semantic};
pub use crate::mesh::Mesh;
pub use crate::normals::{NORMAL_NEIGHBOURS, estimate_normals};
pub use crate::overlap::PartMeshes;
pub use crate::part::{Part, PartId, Sample};
pub use crate::placement::*;
pub use crate::sampling::*;
pub use crate::shape::Shape;
pub use crate::soundness::{
    Crossing, HORIZONTAL_NORMAL_Z, Perch, Piece, Soundness, SoundnessParams, Touch,
};
pub use crate::stability::*;
pub use crate::transform::PartTransform;
pub use crate::upright::{HORIZONTAL_COSINE, UpCandidate, UpGuess, guess_up};
