//! Integration tests of fame-evolve.

mod generation;
mod lineage;
mod plugin;
mod run;
mod shard;

use fame_evolve::{Fitness, Offspring, Scores};

/// A geometric stand-in for a functionality model (tests only): the stability margin
/// relative to the diagonal, and the number of distinct labels as "multi-functionality".
pub(crate) struct Margin;

impl Fitness for Margin {
    fn score(&self, o: &Offspring) -> Result<Scores, fame_evolve::FitnessError> {
        let verdict = fame_geom::stability(&o.shape, &Default::default());
        Ok(Scores {
            plausibility: (verdict.margin / o.shape.diagonal()).max(0.0),
            multi_functionality: o.shape.labels().len() as u32,
            per_category: Vec::new(),
            paper_plausibility: None,
            explanation: None,
        })
    }
}
