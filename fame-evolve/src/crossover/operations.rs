//! Performing a crossover: the placement calls (fame-geom's exchange and insertion), the
//! further insertions for labels still missing, the lineage they record, and replaying a
//! recorded lineage.

use fame_geom::{ExchangeParams, InsertParams, Label, PartId, PlacementMode, Shape};
use fame_graph::Enumeration;

use super::{
    Candidate, CrossoverSettings, Lineage, Offspring, Operation, Rejection, RestingLabels, Step,
};
use crate::error::{EvolveError, Result};
use crate::generation::EvolveConfig;

fn names(shape: &Shape, ids: &[PartId]) -> Vec<String> {
    ids.iter()
        .filter_map(|id| shape.part(*id))
        .map(|p| p.name.clone())
        .collect()
}

/// Whether `ids` take some but not all parts of one of `shape`'s symmetry groups.
fn splits_symmetry(shape: &Shape, ids: &[PartId]) -> bool {
    shape.symmetry.iter().any(|group| {
        let taken = group.parts.iter().filter(|p| ids.contains(p)).count();
        taken > 0 && taken < group.parts.len()
    })
}

/// An operation applied to resolved parts.
struct Applied {
    shape: Shape,
    incoming_ids: Vec<PartId>,
    placement: Option<PlacementMode>,
}

/// Applies `operation`: an exchange of `removed` (of `target`) for `incoming` (of `donor`),
/// or an insertion of `incoming`.
fn apply(
    target: &Shape,
    donor: &Shape,
    operation: Operation,
    removed: &[PartId],
    incoming: &[PartId],
    exchange: &ExchangeParams,
    insert: &InsertParams,
) -> fame_geom::Result<Applied> {
    match operation {
        Operation::Exchange | Operation::InsertionAsExchange => {
            let made = fame_geom::exchange(target, removed, donor, incoming, exchange)?;
            Ok(Applied {
                shape: made.shape,
                incoming_ids: made.new_ids.iter().map(|(_, new)| *new).collect(),
                placement: Some(made.placement.mode),
            })
        }
        Operation::Insertion => {
            let made = fame_geom::insert(target, donor, incoming, insert)?;
            Ok(Applied {
                shape: made.shape,
                incoming_ids: made.new_ids.iter().map(|(_, new)| *new).collect(),
                placement: None,
            })
        }
    }
}

/// How a group with a missing label goes into `target`: inserted, or exchanged for the
/// target parts its site occupies when none of them carries a user label (paper, "Part
/// group insertion"). `None` when no site is found.
fn insertion_operation(
    target: &Shape,
    donor: &Shape,
    incoming: &[PartId],
    settings: &CrossoverSettings<'_>,
) -> Option<(Operation, Vec<PartId>)> {
    let site = fame_geom::insertion_site(target, donor, incoming, settings.insert).ok()?;
    let occupied_free = !site.occupied.is_empty()
        && site.occupied.iter().all(|id| {
            target.part(*id).is_none_or(|p| {
                p.label
                    .as_ref()
                    .is_none_or(|l| !settings.user_labels.contains(l))
            })
        });
    Some(if occupied_free {
        (Operation::InsertionAsExchange, site.occupied)
    } else {
        (Operation::Insertion, Vec::new())
    })
}

/// A stable 64-bit mix of the generation seed, a candidate and a label (SplitMix64 over
/// FNV-1a of the label), for the random picks of further insertions.
fn pick_seed(seed: u64, index: usize, label: &Label) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in label.as_str().bytes() {
        h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
    }
    fame_geom::seed::derive(seed ^ h, index as u64)
}

/// Performs one crossover, then one further insertion per user label still missing.
pub(crate) fn perform(
    candidate: &Candidate,
    parents: &[Shape],
    groups: &[Enumeration],
    settings: &CrossoverSettings<'_>,
) -> std::result::Result<Offspring, Rejection> {
    let target = &parents[candidate.target];
    let donor = &parents[candidate.donor];
    let incoming = &groups[candidate.donor].groups[candidate.incoming].part_ids;
    let (operation, removed) = match candidate.removed {
        Some(ga) => (
            Operation::Exchange,
            groups[candidate.target].groups[ga].part_ids.clone(),
        ),
        None => insertion_operation(target, donor, incoming, settings).ok_or(Rejection::Failed)?,
    };
    let applied = apply(
        target,
        donor,
        operation,
        &removed,
        incoming,
        settings.exchange,
        settings.insert,
    )
    .map_err(|_| Rejection::Failed)?;
    let mut lineage = Lineage {
        target: target.name.clone(),
        donor: donor.name.clone(),
        operation,
        removed: names(target, &removed),
        incoming: names(donor, incoming),
        incoming_ids: applied.incoming_ids,
        placement: applied.placement,
        further: Vec::new(),
        breaks_symmetry: splits_symmetry(target, &removed) || splits_symmetry(donor, incoming),
    };
    let mut shape = applied.shape;
    if operation != Operation::Exchange {
        for label in settings.user_labels {
            if shape.parts.iter().any(|p| p.has_label(label)) {
                continue;
            }
            let pool: Vec<(usize, usize)> = groups
                .iter()
                .enumerate()
                .filter(|(p, _)| *p != candidate.target)
                .flat_map(|(p, e)| {
                    e.groups
                        .iter()
                        .enumerate()
                        .filter(|(_, g)| g.labels.contains(label))
                        .map(move |(g, _)| (p, g))
                })
                .collect();
            if pool.is_empty() {
                return Err(Rejection::MissingLabel);
            }
            let pick = pick_seed(settings.seed, candidate.index, label) % pool.len() as u64;
            let (p, g) = pool[pick as usize];
            let donor = &parents[p];
            let incoming = &groups[p].groups[g].part_ids;
            let (operation, removed) =
                insertion_operation(&shape, donor, incoming, settings).ok_or(Rejection::Failed)?;
            let applied = apply(
                &shape,
                donor,
                operation,
                &removed,
                incoming,
                settings.exchange,
                settings.insert,
            )
            .map_err(|_| Rejection::Failed)?;
            lineage.breaks_symmetry |=
                splits_symmetry(&shape, &removed) || splits_symmetry(donor, incoming);
            lineage.further.push(Step {
                donor: donor.name.clone(),
                operation,
                removed: names(&shape, &removed),
                incoming: names(donor, incoming),
                placement: applied.placement,
            });
            lineage.incoming_ids.extend(applied.incoming_ids);
            shape = applied.shape;
        }
    }
    lineage.incoming_ids.retain(|id| shape.part(*id).is_some());
    Ok(Offspring { shape, lineage })
}

/// Resolves part names of `shape` to ids; an unknown name is an error naming it.
fn resolve(shape: &Shape, names: &[String], what: &str) -> Result<Vec<PartId>> {
    names
        .iter()
        .map(|name| {
            shape
                .part_by_name(name)
                .map(|p| p.id)
                .ok_or_else(|| EvolveError::Invalid {
                    message: format!("{what}: {:?} has no part named {name:?}", shape.name),
                })
        })
        .collect()
}

/// Re-applies an offspring's recorded lineage to its parents and returns the offspring it
/// gives: the same operations on the same parts, by name (the part groups exchanged or
/// inserted, in order), with the placement recomputed. For an offspring of
/// [`crate::evolve_generation`] on `parents` with `config`, the result equals the offspring
/// (shape and lineage); a lineage whose recorded placement mode differs from the one
/// recomputed is an error, as is a parent or part name that is not found.
pub fn replay(lineage: &Lineage, parents: &[Shape], config: &EvolveConfig) -> Result<Offspring> {
    let parent = |name: &str| {
        parents
            .iter()
            .find(|p| p.name == name)
            .ok_or_else(|| EvolveError::Invalid {
                message: format!("lineage: no parent is named {name:?}"),
            })
    };
    let target = parent(&lineage.target)?;
    let first = Step {
        donor: lineage.donor.clone(),
        operation: lineage.operation,
        removed: lineage.removed.clone(),
        incoming: lineage.incoming.clone(),
        placement: lineage.placement,
    };
    let mut shape = target.clone();
    let mut incoming_ids = Vec::new();
    let mut breaks_symmetry = false;
    for (k, step) in std::iter::once(&first).chain(&lineage.further).enumerate() {
        let donor = parent(&step.donor)?;
        let removed = resolve(&shape, &step.removed, "lineage removed")?;
        let incoming = resolve(donor, &step.incoming, "lineage incoming")?;
        if k > 0 && step.operation == Operation::Exchange {
            return Err(EvolveError::Invalid {
                message: "lineage: a further step must be an insertion".to_owned(),
            });
        }
        let applied = apply(
            &shape,
            donor,
            step.operation,
            &removed,
            &incoming,
            &config.exchange,
            &config.insert,
        )?;
        if applied.placement != step.placement {
            return Err(EvolveError::Invalid {
                message: format!(
                    "lineage: step {k} recorded placement {:?}, replay gives {:?}",
                    step.placement, applied.placement
                ),
            });
        }
        breaks_symmetry |= splits_symmetry(&shape, &removed) || splits_symmetry(donor, &incoming);
        incoming_ids.extend(applied.incoming_ids);
        shape = applied.shape;
    }
    incoming_ids.retain(|id| shape.part(*id).is_some());
    Ok(Offspring {
        shape,
        lineage: Lineage {
            incoming_ids,
            breaks_symmetry,
            ..lineage.clone()
        },
    })
}

/// Why an offspring was not kept: the filter or test that removed it, and the failing
/// test's finding when a [`fame_func::check`] test did.
pub(crate) type Refusal = (Rejection, Option<String>);

/// Performs one crossover and applies the label and validity filters (not the duplicate
/// filter, which depends on the offspring before it; see [`Tally`]), then the tests of
/// [`fame_func::check`] that the settings ask for, with `fitness`'s models
/// ([`crate::Fitness::check`]).
/// `parent_meshes` are the parents' part meshes, in parent order, shared by every crossover
/// of the generation; the offspring's are built once for the filters and the tests.
pub(crate) fn make_checked(
    candidate: &Candidate,
    parents: &[Shape],
    parent_meshes: &[fame_geom::PartMeshes<'_>],
    groups: &[Enumeration],
    settings: &CrossoverSettings<'_>,
    resting: &RestingLabels,
    fitness: &dyn crate::Fitness,
) -> std::result::Result<Offspring, Refusal> {
    let offspring = perform(candidate, parents, groups, settings).map_err(|r| (r, None))?;
    if offspring.shape.parts.len() > fame_graph::PartSet::CAPACITY {
        return Err((Rejection::Failed, None));
    }
    let labels = offspring.shape.labels();
    if settings.user_labels.iter().any(|l| !labels.contains(l)) {
        return Err((Rejection::MissingLabel, None));
    }
    let meshes = fame_geom::PartMeshes::new(&offspring.shape);
    if let Some(rejection) = super::validity::check_validity_meshes(
        &offspring,
        &meshes,
        parent_meshes.get(candidate.target),
        settings.validity,
        resting,
    ) {
        return Err((rejection, None));
    }
    if !settings.validity.checks.tests.is_empty()
        && let Some(finding) = fitness.check(&meshes, &settings.validity.checks)
    {
        return Err((Rejection::of_test(finding.test), Some(finding.to_string())));
    }
    drop(meshes);
    Ok(offspring)
}

/// Makes again the offspring of a crossover that passed [`make_checked`] with `lineage`:
/// crossover is a pure function of the crossover, the parents and the settings, so this gives
/// the same shape. A different outcome is reported as an error, not hidden.
pub(crate) fn rebuild(
    candidate: &Candidate,
    lineage: &Lineage,
    parents: &[Shape],
    groups: &[Enumeration],
    settings: &CrossoverSettings<'_>,
) -> Result<Offspring> {
    match perform(candidate, parents, groups, settings) {
        Ok(offspring) if offspring.lineage == *lineage => Ok(offspring),
        Ok(_) => Err(EvolveError::Invalid {
            message: format!(
                "crossover {}: made again, it gives a different lineage",
                candidate.index
            ),
        }),
        Err(rejection) => Err(EvolveError::Invalid {
            message: format!(
                "crossover {}: made again, it is rejected ({rejection:?})",
                candidate.index
            ),
        }),
    }
}
