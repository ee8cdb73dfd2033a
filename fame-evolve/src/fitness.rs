//! fame-func's knowledge base as the evolution's [`Fitness`].

use std::collections::BTreeSet;

use fame_func::obstruction::FunctionalSpaces;
use fame_func::{Categories, ModelSet, PartialMatch, PartialParams};
use fame_geom::{Category, Shape};

use crate::crossover::Offspring;
use crate::traits::{Fitness, FitnessError, Scores};

/// Which functionality partial matching scores an offspring (paper, "Trade-off between
/// user and machine time").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Matcher {
    /// The reverse beam search over part subsets (the default).
    #[default]
    BeamSearch,
    /// The simplified matching: the whole shape and the parts from each of the two parents
    /// (connected pieces only; [`fame_func::ModelSet::simplified_match_parents`]).
    Simplified,
}

/// Scores offspring with partial matching against a set of functionality models: a
/// knowledge base's (`FunctionalFitness::new(&kb)`), a program's own
/// [`fame_func::FunctionalityModel`]s, or both ([`fame_func::ModelSet`]). As the paper: an
/// offspring is scored by the models of the categories it inherited from its parents, and its
/// plausibility is the best judged normalised score among them; multi-functionality is the
/// number of the run's categories (those of the initial population, see
/// [`Self::for_population`]) above θ = 0.9. Each offspring leaves its ancestors (the library
/// shapes its parts came from) out of every model, so it is scored on the scale of a
/// leave-one-out training shape.
#[derive(Clone, Debug)]
pub struct FunctionalFitness<'a> {
    /// The functionality models.
    pub models: ModelSet<'a>,
    /// The matcher.
    pub matcher: Matcher,
    /// Its parameters (beam width 2, stability test).
    pub params: PartialParams,
    /// Remove an offspring before scoring when, on its whole shape, a functional space of
    /// one of its own categories' models is obstructed ([`Fitness::is_obstructed`],
    /// [`fame_func::obstruction`]): a board across a seat, a box in a drawer. Off by default:
    /// partial matching already refuses obstructed subsets, and scores what is left.
    pub space_filter: bool,
    /// The tests in place whose results the whole-shape judgement weighs
    /// ([`fame_func::whole::judge`]; every test by default). The judgement is calibrated by
    /// the models' calibration ([`ModelSet::calibration`], a knowledge base's); without one,
    /// plausibility is the paper's.
    pub checks: fame_func::check::CheckParams,
}

impl<'a> FunctionalFitness<'a> {
    /// The paper's setting: beam search, width 2, each offspring scored by the models of
    /// its own categories.
    pub fn new(models: impl Into<ModelSet<'a>>) -> Self {
        FunctionalFitness {
            models: models.into(),
            matcher: Matcher::BeamSearch,
            params: PartialParams::default(),
            space_filter: false,
            checks: fame_func::check::CheckParams::default(),
        }
    }

    /// [`Self::new`] for a run from `population`: every offspring is also scored by the
    /// models of the population's categories, which multi-functionality counts over
    /// (plausibility stays the best of the offspring's own categories).
    pub fn for_population(models: impl Into<ModelSet<'a>>, population: &[Shape]) -> Self {
        Self::for_categories(models, population_categories(population))
    }

    /// [`Self::new`], every offspring also scored by the models of `categories` (the run's
    /// categories).
    pub fn for_categories(models: impl Into<ModelSet<'a>>, categories: Vec<Category>) -> Self {
        let mut fitness = Self::new(models);
        if !categories.is_empty() {
            fitness.params.score.categories = Categories::Only(categories);
        }
        fitness
    }

    /// The fitness a run's generations are scored with: its categories (or every model,
    /// [`RunConfig::all_categories`](crate::run::RunConfig::all_categories)), its matcher and
    /// its functional-space filter, as recorded in `run.json`. Every process that steps,
    /// shards or merges the run uses it, so they score alike.
    pub fn for_run(models: impl Into<ModelSet<'a>>, config: &crate::run::RunConfig) -> Self {
        let mut fitness = Self::for_categories(models, config.categories.clone());
        if config.all_categories {
            fitness = fitness.with_all_categories();
        }
        if config.simplified {
            fitness.matcher = Matcher::Simplified;
        }
        fitness.space_filter = config.space_filter;
        fitness
    }

    /// Scores every offspring by every model (to find surprising functionality;
    /// plausibility stays the best of the offspring's own categories).
    pub fn with_all_categories(mut self) -> Self {
        self.params.score.categories = Categories::All;
        self
    }

    /// The partial match behind the scores.
    pub fn partial_match(&self, offspring: &Offspring) -> fame_func::Result<PartialMatch> {
        match self.matcher {
            Matcher::BeamSearch => self.models.partial_match(&offspring.shape, &self.params),
            Matcher::Simplified => self.models.simplified_match_parents(
                &offspring.shape,
                &offspring.lineage.incoming_ids,
                &self.params,
            ),
        }
    }
}

/// What the gallery shows of a judgement ([`Scores::explanation`]).
fn explanation(judgement: &fame_func::whole::Judgement) -> crate::traits::Explanation {
    use fame_func::whole::Earned;
    let check = &judgement.check;
    crate::traits::Explanation {
        tests: check
            .tests
            .iter()
            .map(|&t| (t.name().to_string(), check.passed_test(t)))
            .collect(),
        findings: check.findings.iter().map(|f| f.to_string()).collect(),
        earned_share: judgement.earned_share as f32,
        parts: judgement
            .parts
            .iter()
            .map(|p| {
                let how = match &p.earned {
                    Earned::Function { category, label } => format!(
                        "serves {} in the {category} match",
                        label.as_ref().map_or("its structure", |l| l.as_str())
                    ),
                    Earned::HoldsUp { part } => format!("holds up {part}"),
                    Earned::Nothing => "earns no place".to_string(),
                };
                let cost = if p.earned == Earned::Nothing {
                    p.area_share as f32
                } else {
                    0.0
                };
                (p.name.clone(), how, cost)
            })
            .collect(),
    }
}

/// The categories of a population, sorted and without repeats.
pub fn population_categories(population: &[Shape]) -> Vec<Category> {
    let categories: BTreeSet<Category> = population
        .iter()
        .flat_map(|s| s.categories.iter().cloned())
        .collect();
    categories.into_iter().collect()
}

impl Fitness for FunctionalFitness<'_> {
    /// Errors when partial matching fails (a model's error, [`fame_func::FuncError`]).
    fn score(&self, offspring: &Offspring) -> Result<Scores, FitnessError> {
        let matched = self.partial_match(offspring)?;
        let mut per_category: Vec<(Category, f32)> = matched
            .categories
            .iter()
            .map(|c| (c.category.clone(), c.score as f32))
            .collect();
        per_category.sort_by(|a, b| b.1.total_cmp(&a.1).then_with(|| a.0.cmp(&b.0)));
        let judgement =
            fame_func::whole::judge(&offspring.shape, &self.models, matched, &self.checks);
        Ok(Scores {
            plausibility: judgement.plausibility as f32,
            multi_functionality: judgement.multi_functionality as u32,
            per_category,
            paper_plausibility: Some(judgement.paper as f32),
            explanation: Some(explanation(&judgement)),
        })
    }

    fn check(
        &self,
        meshes: &fame_geom::PartMeshes<'_>,
        params: &fame_func::check::CheckParams,
    ) -> Option<fame_func::check::Finding> {
        fame_func::check::first_failure(meshes, &self.models, params)
    }

    fn is_obstructed(&self, offspring: &Offspring) -> Result<bool, FitnessError> {
        if !self.space_filter {
            return Ok(false);
        }
        let shape = &offspring.shape;
        let all = fame_graph::PartSet::first_n(shape.parts.len());
        let mut spaces = None;
        for model in self.models.models() {
            if !shape.categories.contains(model.category()) {
                continue;
            }
            let spaces = spaces.get_or_insert_with(|| FunctionalSpaces::new(shape));
            if spaces
                .check(model.patch_labels(), model.functional_spaces())
                .is_obstructed(spaces, all)
            {
                return Ok(true);
            }
        }
        Ok(false)
    }
}
