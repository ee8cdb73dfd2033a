//! One generation of the paper's Algorithm 1: crossovers, validity filters, diversity
//! selection, scoring and ranking.

use std::collections::BTreeSet;

use fame_geom::{ExchangeParams, InsertParams, Label, Shape};
use fame_graph::{Enumeration, GroupParams};

use crate::control::{Control, Stage};
use crate::crossover::{
    Candidate, CrossoverCounts, CrossoverSettings, Lineage, Offspring, RejectedCrossover,
    Rejection, Tally, ValidityParams, make_checked, plan, rebuild,
};
use crate::error::{EvolveError, Result};
use crate::traits::{Diversity, DiversityKey, Fitness, Scores};

/// How offspring are ranked (paper, "Ranking scores").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Ranking {
    /// By functional plausibility (the default).
    #[default]
    Plausibility,
    /// By multi-functionality, ties broken by plausibility.
    MultiFunctionality,
    /// By the paper's plausibility ([`crate::Scores::paper`]): the best part subset's
    /// normalised score, maximised over categories.
    Paper,
}

/// The settings of the evolution.
#[derive(Clone, Debug, PartialEq)]
pub struct EvolveConfig {
    /// The labels every offspring must carry (the paper's L_user).
    pub user_labels: BTreeSet<Label>,
    /// Part-group enumeration bounds.
    pub groups: GroupParams,
    /// Exchange placement parameters.
    pub exchange: ExchangeParams,
    /// Insertion parameters.
    pub insert: InsertParams,
    /// Validity filters.
    pub validity: ValidityParams,
    /// At most this many crossovers per generation: past it, an evenly spaced subset of the
    /// enumeration (in its fixed order) is performed, and the counts say so.
    pub max_offspring: usize,
    /// Ranking.
    pub ranking: Ranking,
}

impl EvolveConfig {
    /// The default [`EvolveConfig::max_offspring`]: a safety limit, well above a paper-sized
    /// generation (the mixed set of four has 232 crossovers, its second generation 372 with
    /// seed 0).
    pub const DEFAULT_MAX_OFFSPRING: usize = 4096;
}

impl Default for EvolveConfig {
    fn default() -> Self {
        EvolveConfig {
            user_labels: BTreeSet::new(),
            groups: GroupParams::default(),
            exchange: ExchangeParams::default(),
            insert: InsertParams::default(),
            validity: ValidityParams::default(),
            max_offspring: EvolveConfig::DEFAULT_MAX_OFFSPRING,
            ranking: Ranking::Plausibility,
        }
    }
}

/// A scored offspring.
#[derive(Clone, Debug, PartialEq)]
pub struct Ranked {
    /// The offspring.
    pub offspring: Offspring,
    /// Its scores.
    pub scores: Scores,
}

/// One generation: the ranked offspring that survived the filters and diversity selection.
#[derive(Clone, Debug, PartialEq)]
pub struct Generation {
    /// Offspring, best first.
    pub offspring: Vec<Ranked>,
    /// What the crossovers produced and what each filter removed.
    pub counts: CrossoverCounts,
    /// How many valid offspring diversity selection kept.
    pub kept_after_diversity: usize,
}

/// A ranked offspring held as the crossover that makes it: its lineage and scores, not its
/// shape ([`CompactGeneration::offspring`] makes the shape again).
#[derive(Clone, Debug, PartialEq)]
pub struct Recipe {
    /// The offspring's position in the generation's full enumeration of crossovers (before
    /// the cap).
    pub crossover: usize,
    /// Where it came from.
    pub lineage: Lineage,
    /// Its scores.
    pub scores: Scores,
    candidate: Candidate,
}

/// One generation with its offspring held compactly ([`evolve_compact`]): the ranked
/// recipes, best first, and what the generation needs to make any offspring again, so that
/// the shapes are built one at a time (a run writes each and drops it) instead of all at once.
#[derive(Debug)]
pub struct CompactGeneration<'a> {
    parents: &'a [Shape],
    config: &'a EvolveConfig,
    seed: u64,
    groups: Vec<Enumeration>,
    ranked: Vec<Recipe>,
    counts: CrossoverCounts,
    rejected: Vec<RejectedCrossover>,
}

impl<'a> CompactGeneration<'a> {
    pub(crate) fn from_parts(
        parents: &'a [Shape],
        config: &'a EvolveConfig,
        seed: u64,
        groups: Vec<Enumeration>,
        ranked: Vec<Recipe>,
        counts: CrossoverCounts,
        rejected: Vec<RejectedCrossover>,
    ) -> Self {
        CompactGeneration {
            parents,
            config,
            seed,
            groups,
            ranked,
            counts,
            rejected,
        }
    }

    /// The crossovers a filter removed, in enumeration order, with why (duplicates and
    /// crossovers that failed to place aside).
    pub fn rejected(&self) -> &[RejectedCrossover] {
        &self.rejected
    }

    /// The ranked offspring, best first.
    pub fn ranked(&self) -> &[Recipe] {
        &self.ranked
    }

    /// How many offspring survived diversity selection.
    pub fn len(&self) -> usize {
        self.ranked.len()
    }

    /// Whether no offspring survived.
    pub fn is_empty(&self) -> bool {
        self.ranked.is_empty()
    }

    /// What the crossovers produced and what each filter removed.
    pub fn counts(&self) -> &CrossoverCounts {
        &self.counts
    }

    /// How many valid offspring diversity selection kept (the number ranked).
    pub fn kept_after_diversity(&self) -> usize {
        self.ranked.len()
    }

    /// The parents the generation was evolved from.
    pub fn parents(&self) -> &'a [Shape] {
        self.parents
    }

    /// The offspring at `rank` (0 = best), made again from its crossover: the same shape and
    /// lineage as the generation judged. An out-of-range rank is an error.
    pub fn offspring(&self, rank: usize) -> Result<Offspring> {
        let recipe = self.ranked.get(rank).ok_or_else(|| EvolveError::Invalid {
            message: format!(
                "rank {rank}: the generation has {} offspring",
                self.ranked.len()
            ),
        })?;
        let settings = settings(self.config, self.seed);
        rebuild(
            &recipe.candidate,
            &recipe.lineage,
            self.parents,
            &self.groups,
            &settings,
        )
    }

    /// Every offspring made again, best first, with its scores: the [`Generation`] of the
    /// same parents, settings and seed (it holds every shape at once).
    pub fn into_generation(self) -> Result<Generation> {
        let ranks: Vec<usize> = (0..self.ranked.len()).collect();
        let offspring = map_in_order(&ranks, |&rank| self.offspring(rank))
            .into_iter()
            .collect::<Result<Vec<Offspring>>>()?;
        Ok(Generation {
            kept_after_diversity: self.ranked.len(),
            offspring: offspring
                .into_iter()
                .zip(self.ranked)
                .map(|(offspring, recipe)| Ranked {
                    offspring,
                    scores: recipe.scores,
                })
                .collect(),
            counts: self.counts,
        })
    }
}

pub(crate) fn map_in_order<T: Sync, U: Send>(
    items: &[T],
    f: impl Fn(&T) -> U + Sync + Send,
) -> Vec<U> {
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        items.par_iter().map(f).collect()
    }
    #[cfg(not(feature = "parallel"))]
    {
        items.iter().map(f).collect()
    }
}

pub(crate) fn settings(config: &EvolveConfig, seed: u64) -> CrossoverSettings<'_> {
    CrossoverSettings {
        user_labels: &config.user_labels,
        groups: &config.groups,
        exchange: &config.exchange,
        insert: &config.insert,
        validity: &config.validity,
        max_offspring: config.max_offspring,
        seed,
    }
}

/// A valid offspring as the generation streams on: its crossover, lineage and diversity key.
struct Streamed {
    candidate: Candidate,
    lineage: Lineage,
    key: Result<DiversityKey>,
}

/// Runs one generation of Algorithm 1 on `parents`: every ordered pair of distinct parents
/// is crossed (exchange when no user label is missing, insertion of groups with a missing
/// label otherwise), offspring that miss a user label or fail a validity filter are dropped,
/// `diversity` thins the rest, `fitness` scores them and they are ranked. An offspring that
/// still misses user labels after its insertion gets one further insertion per missing
/// label, of a group drawn (seeded by `seed`) from all parents' groups carrying it
/// ([`crate::Lineage::further`]). The result is the same for any number of threads.
///
/// This holds every kept offspring's shape; [`evolve_compact`] gives the same generation
/// holding none.
pub fn evolve_generation(
    parents: &[Shape],
    config: &EvolveConfig,
    fitness: &dyn Fitness,
    diversity: &dyn Diversity,
    seed: u64,
) -> Result<Generation> {
    evolve_compact(parents, config, fitness, diversity, seed)?.into_generation()
}

/// [`evolve_generation`], streamed: each crossover's offspring goes through the filters as it
/// is made and only its lineage and diversity key ([`Diversity::describe`]) are kept; the
/// offspring diversity selection keeps are made again, one at a time, to be scored. Memory
/// then grows with the number of valid offspring by a few kilobytes each (a Light Field
/// Descriptor), not by their shapes. [`CompactGeneration::into_generation`] gives exactly
/// [`evolve_generation`]'s result, for any number of threads.
pub fn evolve_compact<'a>(
    parents: &'a [Shape],
    config: &'a EvolveConfig,
    fitness: &dyn Fitness,
    diversity: &dyn Diversity,
    seed: u64,
) -> Result<CompactGeneration<'a>> {
    evolve_compact_with(parents, config, fitness, diversity, seed, &Control::new())
}

/// [`evolve_compact`], watched and stoppable through `control`: it reports the crossovers
/// made and the offspring scored, and checks [`Control::is_cancelled`] before each crossover
/// and each score, stopping with [`EvolveError::Cancelled`] once it is set. A generation that
/// is not cancelled is exactly [`evolve_compact`]'s.
pub fn evolve_compact_with<'a>(
    parents: &'a [Shape],
    config: &'a EvolveConfig,
    fitness: &dyn Fitness,
    diversity: &dyn Diversity,
    seed: u64,
    control: &Control,
) -> Result<CompactGeneration<'a>> {
    let settings = settings(config, seed);
    control.enter(Stage::Planning, 0);
    let plan = plan(parents, &settings)?;
    let parent_meshes: Vec<fame_geom::PartMeshes<'_>> =
        parents.iter().map(fame_geom::PartMeshes::new).collect();
    control.enter(Stage::Crossovers, plan.candidates.len());
    let made: Vec<Option<std::result::Result<Streamed, crate::crossover::Refusal>>> =
        map_in_order(&plan.candidates, |candidate| {
            if control.is_cancelled() {
                return None;
            }
            let outcome = make_checked(
                candidate,
                parents,
                &parent_meshes,
                &plan.groups,
                &settings,
                &plan.resting,
                fitness,
            )
            .and_then(|offspring| match fitness.is_obstructed(&offspring) {
                Ok(true) => Err((Rejection::Obstructed, None)),
                Ok(false) => Ok(Streamed {
                    candidate: *candidate,
                    key: diversity.describe(&offspring.shape),
                    lineage: offspring.lineage,
                }),
                // The error surfaces where the key is used, in enumeration order.
                Err(source) => Ok(Streamed {
                    candidate: *candidate,
                    key: Err(EvolveError::Fitness {
                        offspring: offspring.shape.name.clone(),
                        source,
                    }),
                    lineage: offspring.lineage,
                }),
            });
            control.tick();
            Some(outcome)
        });
    let Some(made) = made.into_iter().collect::<Option<Vec<_>>>() else {
        control.enter(Stage::Done, 0);
        return Err(EvolveError::Cancelled);
    };
    // Duplicates depend on the offspring before them: they are removed in enumeration order.
    let mut tally = Tally::new(plan.counts);
    let mut keys = Vec::new();
    let mut kept = Vec::new();
    let mut rejected = Vec::new();
    for (candidate, outcome) in plan.candidates.iter().zip(made) {
        let streamed = match outcome {
            Ok(streamed) => streamed,
            Err((rejection, reason)) => {
                tally.admit(Err(rejection));
                record_rejected(&mut rejected, candidate.index, rejection, reason);
                continue;
            }
        };
        if tally.admit(Ok(&streamed.lineage)) {
            // The first failure in enumeration order, as describing the valid shapes in order
            // gives.
            keys.push(streamed.key?);
            kept.push((streamed.candidate, streamed.lineage));
        }
    }
    let mut picked = diversity.select_described(keys, seed)?;
    if control.is_cancelled() {
        control.enter(Stage::Done, 0);
        return Err(EvolveError::Cancelled);
    }
    picked.sort_unstable();
    picked.dedup();
    let chosen: Vec<&(Candidate, Lineage)> = picked.iter().filter_map(|&i| kept.get(i)).collect();
    control.enter(Stage::Scoring, chosen.len());
    let scores = map_in_order(&chosen, |(candidate, lineage)| {
        if control.is_cancelled() {
            return Err(EvolveError::Cancelled);
        }
        let offspring = rebuild(candidate, lineage, parents, &plan.groups, &settings)?;
        let scores = fitness
            .score(&offspring)
            .map_err(|source| EvolveError::Fitness {
                offspring: offspring.shape.name.clone(),
                source,
            });
        control.tick();
        scores
    })
    .into_iter()
    .collect::<Result<Vec<Scores>>>();
    let scores = match scores {
        // A cancellation wins over another error that happened meanwhile.
        Err(_) if control.is_cancelled() => Err(EvolveError::Cancelled),
        other => other,
    };
    control.enter(Stage::Done, 0);
    let scores = scores?;
    let chosen = chosen
        .into_iter()
        .zip(scores)
        .map(|((candidate, lineage), scores)| (*candidate, lineage.clone(), scores))
        .collect();
    Ok(CompactGeneration::from_parts(
        parents,
        config,
        seed,
        plan.groups,
        rank(chosen, config),
        tally.counts,
        rejected,
    ))
}

/// Records a rejected crossover, unless it failed to place (nothing to show).
pub(crate) fn record_rejected(
    rejected: &mut Vec<RejectedCrossover>,
    crossover: usize,
    rejection: Rejection,
    reason: Option<String>,
) {
    if rejection != Rejection::Failed {
        rejected.push(RejectedCrossover {
            crossover,
            rejection,
            reason,
        });
    }
}

/// The offspring diversity selection kept (in enumeration order, with their scores) as
/// recipes, best first by `config.ranking`; ties keep enumeration order.
pub(crate) fn rank(
    chosen: Vec<(Candidate, Lineage, Scores)>,
    config: &EvolveConfig,
) -> Vec<Recipe> {
    let mut ranked: Vec<(usize, Recipe)> = chosen
        .into_iter()
        .enumerate()
        .map(|(i, (candidate, lineage, scores))| {
            (
                i,
                Recipe {
                    crossover: candidate.index,
                    lineage,
                    scores,
                    candidate,
                },
            )
        })
        .collect();
    ranked.sort_by(|(ia, a), (ib, b)| {
        let key = |r: &Recipe| match config.ranking {
            Ranking::Plausibility => (0, r.scores.plausibility),
            Ranking::MultiFunctionality => (r.scores.multi_functionality, r.scores.plausibility),
            Ranking::Paper => (0, r.scores.paper()),
        };
        let (ka, kb) = (key(a), key(b));
        kb.0.cmp(&ka.0).then(kb.1.total_cmp(&ka.1)).then(ia.cmp(ib))
    });
    ranked.into_iter().map(|(_, r)| r).collect()
}

#[cfg(test)]
mod tests;
