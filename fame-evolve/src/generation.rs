//! One generation of the paper's Algorithm 1: crossovers, validity filters, diversity
//! selection, scoring and ranking.

use std::collections::BTreeSet;

use fame_geom::{ExchangeParams, InsertParams, Label, Shape};
use fame_graph::GroupParams;

use crate::crossover::{CrossoverCounts, CrossoverSettings, Offspring, ValidityParams, crossovers};
use crate::error::Result;
use crate::traits::{Diversity, Fitness, Scores};

/// How offspring are ranked (paper, "Ranking scores").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Ranking {
    /// By functional plausibility (the default).
    #[default]
    Plausibility,
    /// By multi-functionality, ties broken by plausibility.
    MultiFunctionality,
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

impl Default for EvolveConfig {
    fn default() -> Self {
        EvolveConfig {
            user_labels: BTreeSet::new(),
            groups: GroupParams::default(),
            exchange: ExchangeParams::default(),
            insert: InsertParams::default(),
            validity: ValidityParams::default(),
            max_offspring: 4096,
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

/// Runs one generation of Algorithm 1 on `parents`: every ordered pair of distinct parents
/// is crossed (exchange when no user label is missing, insertion of groups with a missing
/// label otherwise), offspring that miss a user label or fail a validity filter are dropped,
/// `diversity` thins the rest, `fitness` scores them and they are ranked. An offspring that
/// still misses user labels after its insertion gets one further insertion per missing
/// label, of a group drawn (seeded by `seed`) from all parents' groups carrying it
/// ([`crate::Lineage::further`]). The result is the same for any number of threads.
pub fn evolve_generation(
    parents: &[Shape],
    config: &EvolveConfig,
    fitness: &dyn Fitness,
    diversity: &dyn Diversity,
    seed: u64,
) -> Result<Generation> {
    let settings = CrossoverSettings {
        user_labels: &config.user_labels,
        groups: &config.groups,
        exchange: &config.exchange,
        insert: &config.insert,
        validity: &config.validity,
        max_offspring: config.max_offspring,
        seed,
    };
    let (valid, counts) = crossovers(parents, &settings)?;
    let shapes: Vec<&Shape> = valid.iter().map(|o| &o.shape).collect();
    let mut picked = diversity.select(&shapes, seed)?;
    picked.sort_unstable();
    picked.dedup();
    let chosen: Vec<&Offspring> = picked.iter().filter_map(|&i| valid.get(i)).collect();
    let scores = map_in_order(&chosen, |o| fitness.score(o));
    let mut ranked: Vec<(usize, Ranked)> = chosen
        .into_iter()
        .zip(scores)
        .enumerate()
        .map(|(i, (offspring, scores))| {
            (
                i,
                Ranked {
                    offspring: offspring.clone(),
                    scores,
                },
            )
        })
        .collect();
    ranked.sort_by(|(ia, a), (ib, b)| {
        let key = |r: &Ranked| match config.ranking {
            Ranking::Plausibility => (0, r.scores.plausibility),
            Ranking::MultiFunctionality => (r.scores.multi_functionality, r.scores.plausibility),
        };
        let (ka, kb) = (key(a), key(b));
        kb.0.cmp(&ka.0).then(kb.1.total_cmp(&ka.1)).then(ia.cmp(ib))
    });
    Ok(Generation {
        kept_after_diversity: ranked.len(),
        offspring: ranked.into_iter().map(|(_, r)| r).collect(),
        counts,
    })
}
