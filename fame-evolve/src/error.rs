//! The error type of fame-evolve.

/// What can go wrong in the evolution driver.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EvolveError {
    /// A geometric operation failed on a parent (a bug in the input, not a bad offspring).
    #[error(transparent)]
    Geom(#[from] fame_geom::GeomError),
    /// A parent's relation graph could not be built.
    #[error(transparent)]
    Graph(#[from] fame_graph::GraphError),
    /// Diversity selection failed.
    #[error(transparent)]
    Lfd(#[from] fame_lfd::LfdError),
    /// The fitness could not score an offspring: the fitness's own error (for
    /// [`crate::FunctionalFitness`], a [`fame_func::FuncError`], for example a plug-in model's
    /// [`fame_func::FuncError::Model`]).
    #[error("scoring offspring {offspring:?} failed: {source}")]
    Fitness {
        /// The offspring's name.
        offspring: String,
        /// The fitness's error.
        #[source]
        source: crate::traits::FitnessError,
    },
    /// The generation was stopped by [`crate::Control::cancel`]; nothing of it was kept.
    #[error("the generation was cancelled")]
    Cancelled,
    /// The configuration or the population is unusable.
    #[error("{message}")]
    Invalid {
        /// What is wrong.
        message: String,
    },
}

/// The result type of fame-evolve.
pub type Result<T, E = EvolveError> = std::result::Result<T, E>;
