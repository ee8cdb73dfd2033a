//! fame-func's knowledge base as the evolution's [`Fitness`].

use fame_func::{KnowledgeBase, PartialMatch, PartialParams};
use fame_geom::Category;

use crate::crossover::Offspring;
use crate::traits::{Fitness, Scores};

/// Which functionality partial matching scores an offspring (paper, "Trade-off between
/// user and machine time").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Matcher {
    /// The reverse beam search over part subsets (the default).
    #[default]
    BeamSearch,
    /// The simplified matching: the whole shape and the parts from each parent.
    Simplified,
}

/// Scores offspring with a knowledge base's partial matching: plausibility is the best
/// normalised category score of the judged subsets, multi-functionality the number of
/// categories above θ = 0.9.
#[derive(Clone, Copy, Debug)]
pub struct FunctionalFitness<'a> {
    /// The category models.
    pub kb: &'a KnowledgeBase,
    /// The matcher.
    pub matcher: Matcher,
    /// Its parameters (beam width 2, stability test).
    pub params: PartialParams,
}

impl<'a> FunctionalFitness<'a> {
    /// The paper's setting: beam search, width 2.
    pub fn new(kb: &'a KnowledgeBase) -> Self {
        FunctionalFitness {
            kb,
            matcher: Matcher::BeamSearch,
            params: PartialParams::default(),
        }
    }

    /// The partial match behind the scores.
    pub fn partial_match(&self, offspring: &Offspring) -> fame_func::Result<PartialMatch> {
        match self.matcher {
            Matcher::BeamSearch => self.kb.partial_match(&offspring.shape, &self.params),
            Matcher::Simplified => self.kb.simplified_match(&offspring.shape, &self.params),
        }
    }
}

impl Fitness for FunctionalFitness<'_> {
    /// An offspring that cannot be matched (more parts than a relation graph indexes) scores
    /// zero with no categories; it is logged.
    fn score(&self, offspring: &Offspring) -> Scores {
        let matched = match self.partial_match(offspring) {
            Ok(m) => m,
            Err(error) => {
                tracing::warn!(%error, shape = %offspring.shape.name, "partial matching failed");
                return Scores {
                    plausibility: 0.0,
                    multi_functionality: 0,
                    per_category: Vec::new(),
                };
            }
        };
        let mut per_category: Vec<(Category, f32)> = matched
            .categories
            .iter()
            .filter_map(|c| {
                Some((
                    Category::try_new(&c.category).ok()?,
                    c.judged().normalised as f32,
                ))
            })
            .collect();
        per_category.sort_by(|a, b| b.1.total_cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
        Scores {
            plausibility: matched.plausibility as f32,
            multi_functionality: matched.multi_functionality as u32,
            per_category,
        }
    }
}
