//! Errors of this crate.

/// What can go wrong when building descriptors or selecting shapes.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LfdError {
    /// The mesh or shape has no triangles, so there is nothing to render.
    #[error("the geometry has no triangles")]
    EmptyGeometry,
    /// All referenced vertices coincide (or the extent overflowed): v1.8's scale is undefined.
    #[error("the geometry has no extent to normalise (largest bounding-box side {extent})")]
    DegenerateGeometry {
        /// The largest bounding-box extent found.
        extent: f64,
    },
    /// More vertices than 32-bit indices can address after merging the parts of a shape, or
    /// 2^32 - 1 triangles or more.
    #[error("the merged shape has more than 2^32 vertices or 2^32 - 1 triangles")]
    TooLarge,
    /// A byte array of a v1.8 descriptor has the wrong length.
    #[error("descriptor field {field}: expected {expected} bytes, found {found}")]
    InvalidLength {
        /// Which array (`art`, `fd`, `cir` or `ecc`).
        field: &'static str,
        /// Its required length.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// A descriptor file could not be read.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// What went wrong.
        message: String,
    },
    /// A selection fraction outside (0, 1].
    #[error("selection fraction must be in (0, 1], got {0}")]
    InvalidFraction(f64),
    /// A k-means selection with no clusters or no members per cluster.
    #[error("k-means selection needs at least one cluster and one member per cluster")]
    InvalidClusterCount,
    /// A distance matrix whose entry count is not the square of its size.
    #[error("distance matrix of size {size} has {entries} entries")]
    MatrixShape {
        /// The declared number of shapes.
        size: usize,
        /// The number of entries given.
        entries: usize,
    },
}
