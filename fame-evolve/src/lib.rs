//! The FAME evolution driver: one generation of the paper's Algorithm 1 — crossover
//! (part-group exchange), insertion for missing user labels, validity filters, diversity
//! selection, scoring and ranking — behind the traits that let the user and the
//! functionality models into the loop.
//!
//! Runs ([`run::Run`]) persist every generation as it completes and resume after an
//! interruption. A [`Control`] watches a running generation's progress and can cancel it. [`FunctionalFitness`] scores offspring with fame-func's knowledge base.
//! [`replay`] re-applies an offspring's recorded lineage to its parents. The paper's
//! scenarios are runnable examples of the `fame-examples` package (`examples/`).
//!
//! # Overview
//!
//! ```
//! use fame_evolve::{BoxDiversity, EvolveConfig, Fitness, Offspring, Scores, evolve_generation};
//! use fame_geom::testutil;
//!
//! /// A geometric stand-in for a functionality model: how far inside its support the
//! /// centre of mass is.
//! struct Margin;
//! impl Fitness for Margin {
//!     fn score(&self, o: &Offspring) -> Result<Scores, fame_evolve::FitnessError> {
//!         let v = fame_geom::stability(&o.shape, &Default::default());
//!         Ok(Scores::of_plausibility(v.margin.max(0.0)))
//!     }
//! }
//!
//! let mut parents = vec![testutil::box_chair(), testutil::box_table()];
//! for p in &mut parents {
//!     fame_geom::sample_surface(p, 500, 1);
//! }
//! let generation = evolve_generation(&parents, &EvolveConfig::default(), &Margin, &BoxDiversity { fraction: 0.5 }, 7)?;
//! assert!(generation.counts.generated > 0);
//! assert!(generation.offspring.windows(2).all(|w| w[0].scores.plausibility >= w[1].scores.plausibility));
//! # Ok::<(), fame_evolve::EvolveError>(())
//! ```
//!
//! # Crate features
//!
//! - `parallel` (default): offspring fan out over rayon; results are identical without it
//!   and for any thread count.

mod control;
mod crossover;
mod error;
mod fitness;
mod generation;
pub mod run;
mod shard;
mod traits;

pub use crate::control::{Control, Progress, Stage};
pub use crate::crossover::{
    CrossoverCounts, Lineage, Offspring, Operation, RejectedCrossover, Rejection, RestingLabels,
    SeveredPart, Step, ValidityParams, check_validity, check_validity_among, check_validity_from,
    replay, severed_parts, tipping_ratio,
};
pub use crate::error::{EvolveError, Result};
pub use crate::fitness::{FunctionalFitness, Matcher, population_categories};
pub use crate::generation::{
    CompactGeneration, EvolveConfig, Generation, Ranked, Ranking, Recipe, evolve_compact,
    evolve_compact_with, evolve_generation,
};
pub use crate::shard::{
    FRAGMENT_FORMAT, Fragment, Outcome, Shard, ValidOffspring, merge_fragments, plan_shards,
    run_shard,
};
pub use crate::traits::{
    BoxDiversity, Diversity, DiversityKey, Explanation, Explicit, Fitness, FitnessError,
    LfdDiversity, ParentSelector, Scores, TopK,
};
