//! The crossovers of one generation, exactly as the paper's Algorithm 1 enumerates them
//! over every ordered pair of parents, the offspring cap, and the tally that removes
//! duplicates in enumeration order.

use std::collections::{BTreeSet, HashSet};

use fame_geom::{ExchangeParams, InsertParams, Label, Shape};
use fame_graph::{Enumeration, GroupParams, PartGroup};

use super::{CrossoverCounts, Lineage, Rejection, RestingLabels, ValidityParams};
use crate::error::{EvolveError, Result};

/// One crossover to perform.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Candidate {
    /// Position in the full enumeration (seeds the random picks of further insertions).
    pub(crate) index: usize,
    pub(crate) target: usize,
    pub(crate) donor: usize,
    /// Index of the target's group to replace; `None` for an insertion.
    pub(crate) removed: Option<usize>,
    pub(crate) incoming: usize,
}

/// The settings crossover needs (a view of [`crate::EvolveConfig`]).
pub(crate) struct CrossoverSettings<'a> {
    pub(crate) user_labels: &'a BTreeSet<Label>,
    pub(crate) groups: &'a GroupParams,
    pub(crate) exchange: &'a ExchangeParams,
    pub(crate) insert: &'a InsertParams,
    pub(crate) validity: &'a ValidityParams,
    pub(crate) max_offspring: usize,
    pub(crate) seed: u64,
}

fn has_user_label(group: &PartGroup, user: &BTreeSet<Label>) -> bool {
    group.labels.iter().any(|l| user.contains(l))
}

/// Enumerates the crossovers of Algorithm 1 over every ordered pair of distinct parents.
fn candidates(parents: &[Shape], groups: &[Enumeration], user: &BTreeSet<Label>) -> Vec<Candidate> {
    let mut out = Vec::new();
    for (a, target) in parents.iter().enumerate() {
        let labels = target.labels();
        let missing: BTreeSet<&Label> = user.iter().filter(|l| !labels.contains(*l)).collect();
        for (b, _) in parents.iter().enumerate() {
            if a == b {
                continue;
            }
            if missing.is_empty() {
                // Exchange every group of S_A that carries no user label for every group of
                // S_B (null groups take no part in exchange).
                for (ga, group_a) in groups[a].groups.iter().enumerate() {
                    if group_a.is_null() || has_user_label(group_a, user) {
                        continue;
                    }
                    for (gb, group_b) in groups[b].groups.iter().enumerate() {
                        if !group_b.is_null() {
                            out.push(Candidate {
                                index: out.len(),
                                target: a,
                                donor: b,
                                removed: Some(ga),
                                incoming: gb,
                            });
                        }
                    }
                }
            } else {
                // Insert each group of S_B that carries a missing label.
                for (gb, group_b) in groups[b].groups.iter().enumerate() {
                    if group_b.labels.iter().any(|l| missing.contains(l)) {
                        out.push(Candidate {
                            index: out.len(),
                            target: a,
                            donor: b,
                            removed: None,
                            incoming: gb,
                        });
                    }
                }
            }
        }
    }
    out
}

/// One step of a duplicate key: the donor, the sorted names removed and brought in.
pub(crate) type StepKey = (String, Vec<String>, Vec<String>);

/// The key by which duplicates are recognised: the parents and the sorted names of the
/// parts that came in and went out (the authors reject duplicates by part-name set).
pub(crate) fn duplicate_key(lineage: &Lineage) -> (String, Vec<StepKey>) {
    let sorted = |names: &[String]| {
        let mut names = names.to_vec();
        names.sort();
        names
    };
    let mut steps = vec![(
        lineage.donor.clone(),
        sorted(&lineage.removed),
        sorted(&lineage.incoming),
    )];
    steps.extend(
        lineage
            .further
            .iter()
            .map(|s| (s.donor.clone(), sorted(&s.removed), sorted(&s.incoming))),
    );
    (lineage.target.clone(), steps)
}

/// The crossovers of one generation, enumerated and capped, with the parents' part groups
/// they draw on.
pub(crate) struct Plan {
    /// Every parent's part groups, in parent order.
    pub(crate) groups: Vec<Enumeration>,
    /// The crossovers to perform, in enumeration order.
    pub(crate) candidates: Vec<Candidate>,
    /// The counts so far: candidates, cap and generated.
    pub(crate) counts: CrossoverCounts,
    /// What the parents' own tippy parts rest on (the loose-group filter allows these).
    pub(crate) resting: RestingLabels,
}

/// Enumerates the crossovers of one generation and applies the cap.
pub(crate) fn plan(parents: &[Shape], settings: &CrossoverSettings<'_>) -> Result<Plan> {
    if parents.len() < 2 {
        return Err(EvolveError::Invalid {
            message: format!(
                "a generation needs at least two parents, got {}",
                parents.len()
            ),
        });
    }
    let groups: Vec<Enumeration> = parents
        .iter()
        .map(|p| fame_graph::enumerate_groups(p, settings.groups))
        .collect::<std::result::Result<_, _>>()?;
    let mut all = candidates(parents, &groups, settings.user_labels);
    let mut counts = CrossoverCounts {
        candidates: all.len(),
        ..Default::default()
    };
    if all.len() > settings.max_offspring {
        // Keep an evenly spread subset, so that every parent pair keeps its share.
        counts.capped = true;
        tracing::warn!(
            candidates = all.len(),
            cap = settings.max_offspring,
            "offspring capped"
        );
        let n = all.len();
        let cap = settings.max_offspring;
        all = (0..cap).map(|i| all[i * n / cap]).collect();
    }
    counts.generated = all.len();
    let resting = RestingLabels::of_shapes(parents, settings.validity, settings.groups);
    Ok(Plan {
        groups,
        candidates: all,
        counts,
        resting,
    })
}

/// The filter counts of a generation, fed the crossovers' outcomes in enumeration order: it
/// removes duplicates (the same parts from the same parents as an earlier offspring).
pub(crate) struct Tally {
    seen: HashSet<(String, Vec<StepKey>)>,
    /// The counts.
    pub(crate) counts: CrossoverCounts,
}

impl Tally {
    /// A tally that continues `counts`.
    pub(crate) fn new(counts: CrossoverCounts) -> Self {
        Tally {
            seen: HashSet::new(),
            counts,
        }
    }

    /// Counts the next outcome; whether the offspring is kept (valid and no duplicate).
    pub(crate) fn admit(&mut self, outcome: std::result::Result<&Lineage, Rejection>) -> bool {
        match outcome {
            Ok(lineage) => {
                if self.seen.insert(duplicate_key(lineage)) {
                    self.counts.symmetry_breaking += usize::from(lineage.breaks_symmetry);
                    self.counts.multi_insertion += usize::from(!lineage.further.is_empty());
                    self.counts.kept += 1;
                    true
                } else {
                    self.counts.count(Rejection::Duplicate);
                    false
                }
            }
            Err(rejection) => {
                self.counts.count(rejection);
                false
            }
        }
    }
}
