//! The one math vocabulary of the workspace.
//!
//! Geometry is `glam` (f32). Every crate imports its vector types from here so that only one
//! `glam` version can ever be in play; `glam` itself is re-exported for the rest.

pub use glam;

/// The scalar type of all geometry.
pub type Real = f32;
/// A 3D point or direction.
pub type Vector = glam::Vec3;
/// A 2D point or direction (ground-plane projections).
pub type Vector2 = glam::Vec2;
/// A rigid pose, as parry uses it (only needed when calling parry queries).
pub type Pose = parry3d::math::Pose;

/// The up axis of the canonical frame (+Z).
pub const UP: Vector = Vector::Z;
