//! Sharded generations: the map and the reduce of one generation, for more than one process
//! or machine.
//!
//! A generation's crossovers, their filters, their diversity keys and their scores are
//! independent of each other; only removing duplicates, the diversity selection and the
//! ranking need the whole generation. [`plan_shards`] splits the crossovers (after the cap)
//! into contiguous ranges, [`run_shard`] performs one range anywhere and returns a
//! serialisable [`Fragment`], and [`merge_fragments`] reduces the fragments of every shard
//! into the [`CompactGeneration`] that [`crate::evolve_compact`] makes in one process, for
//! any number of shards (tested), so that the run written from it is byte-identical.
//!
//! A shard scores every valid offspring of its range, since it cannot know which ones the
//! diversity selection keeps: about twice the scoring of one process (LFD selection keeps
//! half), which the shards share.
//!
//! ```
//! use fame_evolve::{
//!     BoxDiversity, EvolveConfig, Fitness, FitnessError, Offspring, Scores, evolve_compact,
//!     merge_fragments, plan_shards, run_shard,
//! };
//!
//! struct Parts;
//! impl Fitness for Parts {
//!     fn score(&self, o: &Offspring) -> Result<Scores, FitnessError> {
//!         Ok(Scores::of_plausibility(1.0 / o.shape.parts.len() as f32))
//!     }
//! }
//!
//! let mut parents = vec![fame_geom::testutil::box_chair(), fame_geom::testutil::box_table()];
//! for (i, p) in parents.iter_mut().enumerate() {
//!     fame_geom::sample_surface(p, 300, i as u64);
//! }
//! let config = EvolveConfig::default();
//! let diversity = BoxDiversity { fraction: 0.5 };
//! let shards = plan_shards(&parents, &config, 7, 3)?;
//! // Each shard could run on another machine; its fragment travels as JSON.
//! let fragments = shards
//!     .iter()
//!     .map(|s| run_shard(&parents, &config, &Parts, &diversity, 7, s))
//!     .map(|f| serde_json::to_string(&f?).map_err(Into::into))
//!     .collect::<Result<Vec<String>, Box<dyn std::error::Error>>>()?;
//! let fragments = fragments
//!     .iter()
//!     .map(|json| serde_json::from_str(json))
//!     .collect::<Result<Vec<_>, _>>()?;
//! let merged = merge_fragments(&parents, &config, &diversity, 7, fragments)?;
//! let single = evolve_compact(&parents, &config, &Parts, &diversity, 7)?;
//! assert_eq!(merged.ranked(), single.ranked());
//! assert_eq!(merged.counts(), single.counts());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use std::fmt::Write as _;

use fame_geom::Shape;

use crate::crossover::{Candidate, Lineage, Plan, Rejection, Tally, make_checked, plan};
use crate::error::{EvolveError, Result};
use crate::generation::{
    CompactGeneration, EvolveConfig, map_in_order, rank, record_rejected, settings,
};
use crate::traits::{Diversity, DiversityKey, Fitness, Scores};

/// The format name every [`Fragment`] carries.
pub const FRAGMENT_FORMAT: &str = "fame-fragment/1";

/// One shard of a generation: the crossovers `start..end` of its enumeration (after the
/// cap), shard `index` of `shards`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    /// Which shard, from 0.
    pub index: usize,
    /// How many shards the generation is split into.
    pub shards: usize,
    /// The first crossover of the shard.
    pub start: usize,
    /// One past its last crossover (`start == end`: an empty shard, when there are more
    /// shards than crossovers).
    pub end: usize,
}

impl Shard {
    /// The number of crossovers in the shard.
    pub fn len(&self) -> usize {
        self.end - self.start
    }

    /// Whether the shard has no crossover.
    pub fn is_empty(&self) -> bool {
        self.start == self.end
    }
}

/// What one shard produced: per crossover of its range, in order, why the offspring was
/// rejected, or its lineage, diversity key and scores. Serialisable (JSON in `fame evolve
/// --shards`), and checked against the generation when merged.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Fragment {
    /// [`FRAGMENT_FORMAT`].
    pub format: String,
    /// The shard.
    pub shard: Shard,
    /// The generation's number of crossovers (after the cap).
    pub crossovers: usize,
    /// A digest of the generation (parents, settings, seed, its crossovers), so that a
    /// fragment of another generation is refused. A guard against mix-ups, not a security
    /// measure.
    pub fingerprint: String,
    /// One outcome per crossover of the shard, in enumeration order.
    pub outcomes: Vec<Outcome>,
}

/// What one crossover gave.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Outcome {
    /// A filter rejected the offspring (duplicates are found only when merging).
    Rejected(Rejection),
    /// A test of [`fame_func::check`] rejected it, for the reason given.
    Refused(Rejection, String),
    /// A valid offspring.
    Valid(Box<ValidOffspring>),
}

/// A valid offspring of a shard: what merging needs of it, not its shape.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ValidOffspring {
    /// Where it came from.
    pub lineage: Lineage,
    /// Its diversity key, or why it could not be described (the error surfaces when the merge
    /// uses the key, as in one process).
    pub key: std::result::Result<DiversityKey, String>,
    /// Its scores, or why it could not be scored (an error only if diversity selection keeps
    /// it).
    pub scores: std::result::Result<Scores, String>,
}

/// The shards of the generation that `parents`, `config` and `seed` make: `shards`
/// contiguous ranges of its crossovers, as even as integers allow (the first `n % shards`
/// one crossover longer). Deterministic; errors for zero shards or fewer than two parents.
pub fn plan_shards(
    parents: &[Shape],
    config: &EvolveConfig,
    seed: u64,
    shards: usize,
) -> Result<Vec<Shard>> {
    if shards == 0 {
        return Err(EvolveError::Invalid {
            message: "shards: at least one".to_owned(),
        });
    }
    let total = plan(parents, &settings(config, seed))?.candidates.len();
    Ok(split(total, shards))
}

fn split(total: usize, shards: usize) -> Vec<Shard> {
    (0..shards)
        .map(|index| shard_of(total, shards, index))
        .collect()
}

/// Shard `index` of `shards` of `total` crossovers.
fn shard_of(total: usize, shards: usize, index: usize) -> Shard {
    Shard {
        index,
        shards,
        start: index * total / shards,
        end: (index + 1) * total / shards,
    }
}

/// Performs the crossovers of `shard` (one of [`plan_shards`]'s for the same parents,
/// settings and seed): each offspring through the filters, then, if valid, described for
/// `diversity` and scored by `fitness`. The result is the same for any number of threads.
pub fn run_shard(
    parents: &[Shape],
    config: &EvolveConfig,
    fitness: &dyn Fitness,
    diversity: &dyn Diversity,
    seed: u64,
    shard: &Shard,
) -> Result<Fragment> {
    let settings = settings(config, seed);
    let plan = plan(parents, &settings)?;
    let parent_meshes: Vec<fame_geom::PartMeshes<'_>> =
        parents.iter().map(fame_geom::PartMeshes::new).collect();
    check_shard(shard, &plan)?;
    let outcomes =
        map_in_order(
            &plan.candidates[shard.start..shard.end],
            |candidate| match make_checked(
                candidate,
                parents,
                &parent_meshes,
                &plan.groups,
                &settings,
                &plan.resting,
                fitness,
            ) {
                Err((rejection, None)) => Outcome::Rejected(rejection),
                Err((rejection, Some(reason))) => Outcome::Refused(rejection, reason),
                Ok(offspring) => match fitness.is_obstructed(&offspring) {
                    Ok(true) => Outcome::Rejected(Rejection::Obstructed),
                    obstructed => {
                        let key = match obstructed {
                            Ok(_) => diversity
                                .describe(&offspring.shape)
                                .map_err(|e| e.to_string()),
                            Err(e) => Err(format!("offspring {}: {e}", offspring.shape.name)),
                        };
                        let scores = fitness
                            .score(&offspring)
                            .map_err(|e| format!("offspring {}: {e}", offspring.shape.name));
                        Outcome::Valid(Box::new(ValidOffspring {
                            lineage: offspring.lineage,
                            key,
                            scores,
                        }))
                    }
                },
            },
        );
    Ok(Fragment {
        format: FRAGMENT_FORMAT.to_owned(),
        shard: *shard,
        crossovers: plan.candidates.len(),
        fingerprint: fingerprint(parents, config, seed, &plan),
        outcomes,
    })
}

/// Merges the fragments of every shard of one generation (in any order) into the
/// generation one process makes ([`crate::evolve_compact`] with the same parents, settings,
/// seed and a fitness that scores as the shards' did): duplicates removed in enumeration
/// order, `diversity` selection over the keys, ranking. Errors, naming the shard, when a
/// fragment is of another format or generation, when shards overlap or one is missing, or
/// when an offspring the selection keeps could not be described or scored.
pub fn merge_fragments<'a>(
    parents: &'a [Shape],
    config: &'a EvolveConfig,
    diversity: &dyn Diversity,
    seed: u64,
    mut fragments: Vec<Fragment>,
) -> Result<CompactGeneration<'a>> {
    let settings = settings(config, seed);
    let plan = plan(parents, &settings)?;
    let expected = fingerprint(parents, config, seed, &plan);
    fragments.sort_by_key(|f| (f.shard.start, f.shard.end));
    let mut next = 0;
    for f in &fragments {
        let name = format!("shard {} of {}", f.shard.index, f.shard.shards);
        let invalid = |what: String| EvolveError::Invalid {
            message: format!("{name}: {what}"),
        };
        if f.format != FRAGMENT_FORMAT {
            return Err(invalid(format!(
                "format: {:?}, expected {FRAGMENT_FORMAT:?}",
                f.format
            )));
        }
        if f.fingerprint != expected || f.crossovers != plan.candidates.len() {
            return Err(invalid(
                "fingerprint: the fragment is of another generation (other parents, settings or seed)"
                    .to_owned(),
            ));
        }
        check_shard(&f.shard, &plan).map_err(|e| invalid(e.to_string()))?;
        if f.outcomes.len() != f.shard.len() {
            return Err(invalid(format!(
                "outcomes: {} for {} crossovers",
                f.outcomes.len(),
                f.shard.len()
            )));
        }
        if f.shard.start != next {
            return Err(invalid(if f.shard.start < next {
                format!("overlaps the crossovers before {next}")
            } else {
                format!("crossovers {next}..{} are in no fragment", f.shard.start)
            }));
        }
        next = f.shard.end;
    }
    if next != plan.candidates.len() {
        return Err(EvolveError::Invalid {
            message: format!(
                "fragments: crossovers {next}..{} are in no fragment",
                plan.candidates.len()
            ),
        });
    }
    let Plan {
        groups,
        candidates,
        counts,
        ..
    } = plan;
    let mut tally = Tally::new(counts);
    let mut keys = Vec::new();
    let mut kept: Vec<(Candidate, Lineage, std::result::Result<Scores, String>)> = Vec::new();
    let mut rejected = Vec::new();
    let outcomes = fragments.into_iter().flat_map(|f| f.outcomes);
    for (candidate, outcome) in candidates.iter().zip(outcomes) {
        let valid = match outcome {
            Outcome::Rejected(rejection) => {
                tally.admit(Err(rejection));
                record_rejected(&mut rejected, candidate.index, rejection, None);
                continue;
            }
            Outcome::Refused(rejection, reason) => {
                tally.admit(Err(rejection));
                record_rejected(&mut rejected, candidate.index, rejection, Some(reason));
                continue;
            }
            Outcome::Valid(valid) => *valid,
        };
        if tally.admit(Ok(&valid.lineage)) {
            keys.push(
                valid
                    .key
                    .map_err(|message| EvolveError::Invalid { message })?,
            );
            kept.push((*candidate, valid.lineage, valid.scores));
        }
    }
    let mut picked = diversity.select_described(keys, seed)?;
    picked.sort_unstable();
    picked.dedup();
    let mut picked = picked.into_iter().peekable();
    let mut chosen = Vec::new();
    for (i, (candidate, lineage, scores)) in kept.into_iter().enumerate() {
        if picked.next_if_eq(&i).is_some() {
            let scores = scores.map_err(|message| EvolveError::Invalid { message })?;
            chosen.push((candidate, lineage, scores));
        }
    }
    Ok(CompactGeneration::from_parts(
        parents,
        config,
        seed,
        groups,
        rank(chosen, config),
        tally.counts,
        rejected,
    ))
}

fn check_shard(shard: &Shard, plan: &Plan) -> Result<()> {
    let total = plan.candidates.len();
    if shard.shards == 0 || shard.index >= shard.shards {
        return Err(EvolveError::Invalid {
            message: format!("shard {} of {}: no such shard", shard.index, shard.shards),
        });
    }
    let expected = shard_of(total, shard.shards, shard.index);
    if expected != *shard {
        return Err(EvolveError::Invalid {
            message: format!(
                "shard {} of {}: crossovers {}..{}, but the generation's {total} crossovers split so give {}..{}",
                shard.index, shard.shards, shard.start, shard.end, expected.start, expected.end
            ),
        });
    }
    Ok(())
}

/// A 64-bit FNV-1a digest, in hex, of what determines the generation: the parents (names,
/// parts, contacts), the settings, the seed and the planned crossovers, hashed as they are
/// formatted (no text is held).
fn fingerprint(parents: &[Shape], config: &EvolveConfig, seed: u64, plan: &Plan) -> String {
    struct Fnv(u64);
    impl std::fmt::Write for Fnv {
        fn write_str(&mut self, text: &str) -> std::fmt::Result {
            for byte in text.bytes() {
                self.0 = (self.0 ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3);
            }
            Ok(())
        }
    }
    let mut hash = Fnv(0xcbf2_9ce4_8422_2325);
    for p in parents {
        let _ = write!(hash, "{}:{}:{};", p.name, p.parts.len(), p.contacts.len());
        for part in &p.parts {
            let b = part.aabb();
            let _ = write!(hash, "{}{:?}{:?};", part.name, b.min, b.max);
        }
    }
    let _ = write!(hash, "{config:?};{seed};{:?}", plan.candidates);
    format!("{:016x}", hash.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_cover_the_crossovers_once_and_evenly() {
        for total in [0, 1, 5, 232] {
            for shards in 1..9 {
                let s = split(total, shards);
                assert_eq!(s.len(), shards);
                assert_eq!(s[0].start, 0);
                assert_eq!(s[shards - 1].end, total);
                for w in s.windows(2) {
                    assert_eq!(w[0].end, w[1].start);
                }
                let (min, max) = s.iter().fold((usize::MAX, 0), |(a, b), x| {
                    (a.min(x.len()), b.max(x.len()))
                });
                assert!(max - min <= 1, "{s:?}");
            }
        }
    }
}
