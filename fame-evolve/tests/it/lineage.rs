//! User labels on every kept offspring, lineage replay, structure breaking.

use std::collections::BTreeSet;

use fame_evolve::run::{RankingName, Run, RunConfig};
use fame_evolve::{
    BoxDiversity, EvolveConfig, Generation, Offspring, Operation, TopK, evolve_generation, replay,
};
use fame_geom::{Label, Shape, testutil};
use fame_graph::GroupParams;

use crate::Margin;

fn fixtures() -> Vec<Shape> {
    let mut shapes = vec![
        testutil::box_chair(),
        testutil::box_table(),
        testutil::box_cart(),
    ];
    for (i, shape) in shapes.iter_mut().enumerate() {
        fame_geom::sample_surface(shape, 400, i as u64);
    }
    shapes
}

fn labels(names: &[Label]) -> BTreeSet<Label> {
    names.iter().cloned().collect()
}

/// One generation that keeps every valid offspring (diversity keeps all of them).
fn generation(parents: &[Shape], config: &EvolveConfig, seed: u64) -> Generation {
    evolve_generation(
        parents,
        config,
        &Margin,
        &BoxDiversity { fraction: 1.0 },
        seed,
    )
    .unwrap()
}

fn label_sets() -> Vec<BTreeSet<Label>> {
    vec![
        BTreeSet::new(),
        labels(&[Label::SITTING]),
        labels(&[Label::ROLLING, Label::SITTING]),
        labels(&[Label::PLACEMENT, Label::ROLLING, Label::SITTING]),
    ]
}

#[test]
fn every_kept_offspring_carries_every_user_label() {
    let parents = fixtures();
    for user_labels in label_sets() {
        // The box fixtures' insertions are crude hybrids: the paper's filters keep enough.
        let config = EvolveConfig {
            user_labels: user_labels.clone(),
            validity: fame_evolve::ValidityParams::paper(),
            ..Default::default()
        };
        let generation = generation(&parents, &config, 5);
        assert!(
            generation.counts.kept > 0,
            "{user_labels:?}: {:?}",
            generation.counts
        );
        assert_eq!(generation.offspring.len(), generation.counts.kept);
        for ranked in &generation.offspring {
            let have = ranked.offspring.shape.labels();
            for label in &user_labels {
                assert!(
                    have.contains(label),
                    "{} lacks {label:?}: {have:?}",
                    ranked.offspring.shape.name
                );
            }
        }
    }
}

#[test]
fn two_missing_labels_are_inserted_one_after_the_other() {
    // Every fixture misses two of these three labels: one insertion per missing label.
    let parents = fixtures();
    let config = EvolveConfig {
        user_labels: labels(&[Label::PLACEMENT, Label::ROLLING, Label::SITTING]),
        validity: fame_evolve::ValidityParams::paper(),
        ..Default::default()
    };
    let generation = generation(&parents, &config, 5);
    assert!(
        generation.counts.multi_insertion > 0,
        "{:?}",
        generation.counts
    );
    assert_eq!(
        generation.counts.multi_insertion,
        generation
            .offspring
            .iter()
            .filter(|r| !r.offspring.lineage.further.is_empty())
            .count()
    );
    for ranked in &generation.offspring {
        let lineage = &ranked.offspring.lineage;
        assert_ne!(lineage.operation, Operation::Exchange);
        assert!(lineage.further.len() <= 2, "{lineage:?}");
        assert!(
            lineage
                .further
                .iter()
                .all(|s| s.operation != Operation::Exchange && s.donor != lineage.target)
        );
    }
}

#[test]
fn replaying_each_offspring_lineage_gives_the_same_offspring() {
    let parents = fixtures();
    for user_labels in label_sets() {
        let config = EvolveConfig {
            user_labels,
            ..Default::default()
        };
        let generation = generation(&parents, &config, 9);
        for ranked in &generation.offspring {
            let again = replay(&ranked.offspring.lineage, &parents, &config).unwrap();
            assert_eq!(again, ranked.offspring, "{:?}", ranked.offspring.lineage);
        }
    }
}

#[test]
fn replay_refuses_a_lineage_that_names_a_missing_part_or_parent() {
    let parents = fixtures();
    let config = EvolveConfig::default();
    let generation = generation(&parents, &config, 9);
    let lineage = &generation.offspring[0].offspring.lineage;
    let mut bad = lineage.clone();
    bad.incoming = vec!["no_such_part".into()];
    let err = replay(&bad, &parents, &config).unwrap_err().to_string();
    assert!(err.contains("no_such_part"), "{err}");
    let mut bad = lineage.clone();
    bad.donor = "nobody".into();
    let err = replay(&bad, &parents, &config).unwrap_err().to_string();
    assert!(err.contains("nobody"), "{err}");
}

#[test]
fn structure_breaking_happens_and_is_counted() {
    let parents = fixtures();
    // Single symmetric parts as groups (off by default).
    let config = EvolveConfig {
        groups: GroupParams {
            single_symmetric: true,
            ..GroupParams::default()
        },
        ..EvolveConfig::default()
    };
    let generation = generation(&parents, &config, 3);
    let breaking: Vec<&Offspring> = generation
        .offspring
        .iter()
        .map(|r| &r.offspring)
        .filter(|o| o.lineage.breaks_symmetry)
        .collect();
    assert!(!breaking.is_empty(), "no offspring breaks a symmetry group");
    assert!(breaking.len() < generation.offspring.len());
    assert_eq!(generation.counts.symmetry_breaking, breaking.len());
    // Checked independently: each breaking offspring removed or brought in part of a
    // parent's symmetry group but not all of it; the others did neither.
    let splits = |shape: &Shape, names: &[String]| {
        shape.symmetry.iter().any(|g| {
            let taken = g
                .parts
                .iter()
                .filter(|id| shape.part(**id).is_some_and(|p| names.contains(&p.name)))
                .count();
            taken > 0 && taken < g.parts.len()
        })
    };
    let parent = |name: &str| parents.iter().find(|p| p.name == name).unwrap();
    for ranked in &generation.offspring {
        let l = &ranked.offspring.lineage;
        let expected =
            splits(parent(&l.target), &l.removed) || splits(parent(&l.donor), &l.incoming);
        assert_eq!(l.breaks_symmetry, expected, "{l:?}");
    }
}

#[test]
fn a_run_records_structure_breaking_and_replays_from_run_json() {
    let dir = tempfile::tempdir().unwrap();
    let config = RunConfig {
        seed: 4,
        generations: 2,
        user_labels: labels(&[Label::ROLLING]),
        ranking: RankingName::Plausibility,
        max_offspring: 80,
        simplified: false,
        keep: 4,
        categories: Vec::new(),
        all_categories: false,
        space_filter: false,
        paper_filters: false,
    };
    let mut run = Run::create(dir.path(), &fixtures(), config).unwrap();
    let evolve = run.record().config.evolve_config();
    let mut parents = run.next_parents().unwrap();
    while let Some(generation) = run
        .step(&Margin, &BoxDiversity { fraction: 0.5 }, &mut TopK(3))
        .unwrap()
    {
        let generation = generation.clone();
        let breaking = generation
            .offspring
            .iter()
            .filter(|o| o.breaks_symmetry)
            .count();
        assert!(breaking <= generation.counts.crossovers.symmetry_breaking);
        for record in &generation.offspring {
            let replayed = replay(&record.lineage().unwrap(), &parents, &evolve).unwrap();
            let mut stored = fame_geom::io::read_glb(&dir.path().join(&record.file)).unwrap();
            stored.name = replayed.shape.name.clone();
            assert_eq!(stored, replayed.shape, "{}", record.name);
            assert_eq!(replayed.lineage.breaks_symmetry, record.breaks_symmetry);
        }
        parents = run.next_parents().unwrap();
    }
    let text = std::fs::read_to_string(dir.path().join("run.json")).unwrap();
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    for generation in json["generations"].as_array().unwrap() {
        assert!(
            generation["counts"]["symmetry_breaking"].is_u64(),
            "{generation}"
        );
    }
}

#[test]
fn constrained_generations_are_identical_for_any_thread_count() {
    let parents = fixtures();
    let config = EvolveConfig {
        user_labels: labels(&[Label::PLACEMENT, Label::ROLLING, Label::SITTING]),
        ..Default::default()
    };
    let on = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| generation(&parents, &config, 21))
    };
    assert_eq!(on(1), on(2));
}
