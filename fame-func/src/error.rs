//! The error type of fame-func.

use std::path::PathBuf;

/// Everything that can go wrong in fame-func.
///
/// File errors name the file and, where there is one, the field or line at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FuncError {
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
        /// The field, line or column at fault.
        field: String,
        /// What is wrong with it.
        message: String,
    },
    /// An argument is out of its documented domain.
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// A model cannot be trained from the data given.
    #[error("cannot train: {0}")]
    Training(String),
    /// A shape has no surface samples, so there is nothing to score: it is refused rather
    /// than scored as if it were empty.
    #[error(
        "shape {shape:?} has no surface samples on any of its {parts} parts; sample it before scoring (fame_geom::sample_surface)"
    )]
    Unsampled {
        /// The shape's name.
        shape: String,
        /// Its number of parts.
        parts: usize,
    },
    /// A geometric operation of fame-geom failed.
    #[error(transparent)]
    Geom(#[from] fame_geom::GeomError),
    /// A relation-graph operation of fame-graph failed.
    #[error(transparent)]
    Graph(#[from] fame_graph::GraphError),
    /// A functionality model failed (a [`crate::FunctionalityModel`] of a user, for example
    /// a learned network that could not run): the model's own error, unchanged.
    #[error("the model of category {category:?} failed: {source}")]
    Model {
        /// The model's category.
        category: String,
        /// The model's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

impl FuncError {
    /// A [`FuncError::Model`]: the error `source` of the model of `category`.
    pub fn model(
        category: impl std::fmt::Display,
        source: impl Into<Box<dyn std::error::Error + Send + Sync>>,
    ) -> Self {
        FuncError::Model {
            category: category.to_string(),
            source: source.into(),
        }
    }
}

/// The result type of fame-func.
pub type Result<T, E = FuncError> = std::result::Result<T, E>;
