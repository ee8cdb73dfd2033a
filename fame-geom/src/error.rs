//! The error type of fame-geom.

use std::path::PathBuf;

use crate::part::PartId;

/// Everything that can go wrong in fame-geom.
///
/// File errors carry the path and, where there is one, the field or element at fault, so
/// that a user can go straight to the problem.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GeomError {
    /// The operating system refused to read or write a file.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A file was read but its content is malformed.
    #[error("{path}: {field}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// The field, element or line at fault (for example `parts[3].label`, `line 12`).
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// A file is larger than a documented loader limit.
    #[error("{path}: {field}: {actual} exceeds the limit of {limit}")]
    Limit {
        /// The file.
        path: PathBuf,
        /// What was counted (for example `triangles`, `buffer length`).
        field: String,
        /// The limit.
        limit: u64,
        /// The value found.
        actual: u64,
    },
    /// A mesh is invalid (bad index, non-finite coordinate).
    #[error("mesh of part {part:?}: {message}")]
    InvalidMesh {
        /// The part's name, when known.
        part: Option<String>,
        /// What is wrong.
        message: String,
    },
    /// A shape refers to a part it does not have.
    #[error("shape {shape:?}: {what} names part {part} which does not exist")]
    MissingPart {
        /// The shape's name.
        shape: String,
        /// Which record names the part (for example `contact 3`, `symmetry group 1`).
        what: String,
        /// The missing id.
        part: PartId,
    },
    /// A shape is structurally invalid (duplicate ids or names, empty).
    #[error("shape {shape:?}: {message}")]
    InvalidShape {
        /// The shape's name.
        shape: String,
        /// What is wrong.
        message: String,
    },
    /// An operation was given arguments it cannot work with.
    #[error("{operation}: {message}")]
    InvalidArgument {
        /// The operation.
        operation: &'static str,
        /// What is wrong.
        message: String,
    },
}

impl GeomError {
    /// A parse error for `path` at `field`.
    pub fn parse(
        path: impl Into<PathBuf>,
        field: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        GeomError::Parse {
            path: path.into(),
            field: field.into(),
            message: message.into(),
        }
    }

    /// An I/O error for `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        GeomError::Io {
            path: path.into(),
            source,
        }
    }
}

/// The result type of fame-geom.
pub type Result<T, E = GeomError> = std::result::Result<T, E>;
