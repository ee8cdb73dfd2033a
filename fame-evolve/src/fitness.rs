//! fame-func's knowledge base as the evolution's [`Fitness`].

use std::collections::BTreeSet;

use fame_func::{Categories, KnowledgeBase, PartialMatch, PartialParams};
use fame_geom::{Category, Shape};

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

/// Scores offspring with a knowledge base's partial matching. As the paper: an offspring is
/// scored by the models of the categories it inherited from its parents, and its
/// plausibility is the best judged normalised score among them; multi-functionality is the
/// number of the run's categories (those of the initial population, see
/// [`Self::for_population`]) above θ = 0.9. Each offspring leaves its ancestors (the library
/// shapes its parts came from) out of every model, so it is scored on the scale of a
/// leave-one-out training shape.
#[derive(Clone, Debug)]
pub struct FunctionalFitness<'a> {
    /// The category models.
    pub kb: &'a KnowledgeBase,
    /// The matcher.
    pub matcher: Matcher,
    /// Its parameters (beam width 2, stability test).
    pub params: PartialParams,
}

impl<'a> FunctionalFitness<'a> {
    /// The paper's setting: beam search, width 2, each offspring scored by the models of
    /// its own categories.
    pub fn new(kb: &'a KnowledgeBase) -> Self {
        FunctionalFitness {
            kb,
            matcher: Matcher::BeamSearch,
            params: PartialParams::default(),
        }
    }

    /// [`Self::new`] for a run from `population`: every offspring is also scored by the
    /// models of the population's categories, which multi-functionality counts over
    /// (plausibility stays the best of the offspring's own categories).
    pub fn for_population(kb: &'a KnowledgeBase, population: &[Shape]) -> Self {
        Self::for_categories(kb, population_categories(population))
    }

    /// [`Self::new`], every offspring also scored by the models of `categories` (the run's
    /// categories).
    pub fn for_categories(kb: &'a KnowledgeBase, categories: Vec<String>) -> Self {
        let mut fitness = Self::new(kb);
        if !categories.is_empty() {
            fitness.params.score.categories = Categories::Only(categories);
        }
        fitness
    }

    /// Scores every offspring by every model of the knowledge base (to find surprising
    /// functionality; plausibility stays the best of the offspring's own categories).
    pub fn with_all_categories(mut self) -> Self {
        self.params.score.categories = Categories::All;
        self
    }

    /// The partial match behind the scores.
    pub fn partial_match(&self, offspring: &Offspring) -> fame_func::Result<PartialMatch> {
        match self.matcher {
            Matcher::BeamSearch => self.kb.partial_match(&offspring.shape, &self.params),
            Matcher::Simplified => self.kb.simplified_match(&offspring.shape, &self.params),
        }
    }
}

/// The categories of a population, sorted and without repeats.
pub fn population_categories(population: &[Shape]) -> Vec<String> {
    let categories: BTreeSet<String> = population
        .iter()
        .flat_map(|s| s.categories.iter().map(|c| c.as_str().to_string()))
        .collect();
    categories.into_iter().collect()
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
            .filter_map(|c| Some((Category::try_new(&c.category).ok()?, c.score as f32)))
            .collect();
        per_category.sort_by(|a, b| b.1.total_cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
        Scores {
            plausibility: matched.plausibility as f32,
            multi_functionality: matched.multi_functionality as u32,
            per_category,
        }
    }
}
