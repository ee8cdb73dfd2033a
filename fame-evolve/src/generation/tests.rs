//! The streamed generation against the generation as it was computed before streaming:
//! every valid offspring held, diversity selection on the shapes, scores on the held shapes.

use std::collections::{BTreeSet, HashSet};

use fame_geom::{Label, Shape, testutil};

use super::*;
use crate::crossover::duplicate_key;
use crate::traits::{BoxDiversity, LfdDiversity};

/// The generation as computed before it was streamed (the reference the streamed one must
/// equal): every valid offspring is held until diversity selection, which sees the shapes.
fn held(
    parents: &[Shape],
    config: &EvolveConfig,
    fitness: &dyn Fitness,
    diversity: &dyn Diversity,
    seed: u64,
) -> Result<Generation> {
    let settings = settings(config, seed);
    let plan = plan(parents, &settings)?;
    let parent_meshes: Vec<fame_geom::PartMeshes<'_>> =
        parents.iter().map(fame_geom::PartMeshes::new).collect();
    let made: Vec<std::result::Result<Offspring, Rejection>> =
        map_in_order(&plan.candidates, |candidate| {
            make_checked(
                candidate,
                parents,
                &parent_meshes,
                &plan.groups,
                &settings,
                &plan.resting,
                fitness,
            )
            .map_err(|(rejection, _)| rejection)
        });
    // The duplicate filter and the counts exactly as the held generation had them (not
    // through `Tally`, which the streamed generation uses).
    let mut counts = plan.counts;
    let mut seen = HashSet::new();
    let mut valid = Vec::new();
    for result in made {
        match result {
            Ok(offspring) => {
                if seen.insert(duplicate_key(&offspring.lineage)) {
                    counts.symmetry_breaking += usize::from(offspring.lineage.breaks_symmetry);
                    counts.multi_insertion += usize::from(!offspring.lineage.further.is_empty());
                    valid.push(offspring);
                } else {
                    counts.count(Rejection::Duplicate);
                }
            }
            Err(rejection) => counts.count(rejection),
        }
    }
    counts.kept = valid.len();
    let shapes: Vec<&Shape> = valid.iter().map(|o| &o.shape).collect();
    let mut picked = diversity.select(&shapes, seed)?;
    picked.sort_unstable();
    picked.dedup();
    let chosen: Vec<&Offspring> = picked.iter().filter_map(|&i| valid.get(i)).collect();
    let scores = map_in_order(&chosen, |o| fitness.score(o))
        .into_iter()
        .map(|s| s.expect("the test fitnesses do not fail"))
        .collect::<Vec<_>>();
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
            Ranking::Paper => (0, r.scores.paper()),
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

/// The stability margin over the diagonal, and the number of labels.
struct Margin;

impl Fitness for Margin {
    fn score(&self, o: &Offspring) -> Result<Scores, crate::FitnessError> {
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

/// A diversity that keeps every other shape by name order, with the provided
/// [`Diversity::describe`] (whole-shape keys).
struct EveryOther;

impl Diversity for EveryOther {
    fn select(&self, shapes: &[&Shape], _seed: u64) -> Result<Vec<usize>> {
        let mut order: Vec<usize> = (0..shapes.len()).collect();
        order.sort_by(|&a, &b| {
            shapes[a]
                .parts
                .len()
                .cmp(&shapes[b].parts.len())
                .then(a.cmp(&b))
        });
        Ok(order.into_iter().step_by(2).collect())
    }
}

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

/// The shipped mixed set of four (`data/populations/mixed4.json`).
fn mixed4() -> Vec<Shape> {
    let library = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/library");
    [
        ("chair", "chair_balser_0115"),
        ("shelf", "shelf_shelves"),
        ("handcart", "handcart_wheelbarrow"),
        ("table", "table_lack_0825"),
    ]
    .iter()
    .map(|(category, name)| {
        fame_geom::io::read_glb(&library.join(category).join(format!("{name}.glb")))
            .expect("the mixed set's shapes load from data/library")
    })
    .collect()
}

fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a thread pool")
        .install(|| {
            assert_eq!(rayon::current_num_threads(), threads);
            f()
        })
}

/// The streamed generation equals the held one, and the compact one lists the same
/// lineages and scores.
fn check(
    parents: &[Shape],
    config: &EvolveConfig,
    diversity: &dyn Diversity,
    seed: u64,
) -> Generation {
    let expected = held(parents, config, &Margin, diversity, seed).unwrap();
    let compact = evolve_compact(parents, config, &Margin, diversity, seed).unwrap();
    assert_eq!(compact.len(), expected.offspring.len());
    assert_eq!(compact.counts(), &expected.counts);
    for (recipe, ranked) in compact.ranked().iter().zip(&expected.offspring) {
        assert_eq!(recipe.lineage, ranked.offspring.lineage);
        assert_eq!(recipe.scores, ranked.scores);
    }
    let streamed = compact.into_generation().unwrap();
    assert_eq!(streamed, expected);
    let public = evolve_generation(parents, config, &Margin, diversity, seed).unwrap();
    assert_eq!(public, expected);
    streamed
}

#[test]
fn streamed_generations_equal_held_ones_on_the_fixtures() {
    let parents = fixtures();
    let label_sets = [
        BTreeSet::new(),
        BTreeSet::from([Label::SITTING]),
        BTreeSet::from([Label::ROLLING, Label::SITTING]),
        BTreeSet::from([Label::PLACEMENT, Label::ROLLING, Label::SITTING]),
    ];
    let mut kept = 0;
    for (k, user_labels) in label_sets.into_iter().enumerate() {
        for ranking in [Ranking::Plausibility, Ranking::MultiFunctionality] {
            let config = EvolveConfig {
                user_labels: user_labels.clone(),
                ranking,
                ..Default::default()
            };
            let seed = 3 + k as u64;
            kept += check(&parents, &config, &BoxDiversity { fraction: 0.5 }, seed)
                .offspring
                .len();
            check(&parents, &config, &EveryOther, seed);
        }
    }
    assert!(kept > 20, "{kept}");
    let capped = EvolveConfig {
        max_offspring: 25,
        ..Default::default()
    };
    let generation = check(&parents, &capped, &LfdDiversity::default(), 9);
    assert!(generation.counts.capped);
}

/// The shipped mixed set with the paper's LFD diversity, uncapped (all 232 crossovers).
#[test]
fn streamed_generation_equals_the_held_one_on_the_mixed_set() {
    let parents = mixed4();
    for (config, at_least) in [
        (EvolveConfig::default(), 5),
        (
            EvolveConfig {
                validity: ValidityParams::paper(),
                ..EvolveConfig::default()
            },
            10,
        ),
    ] {
        let generation = check(&parents, &config, &LfdDiversity::default(), 5);
        assert!(!generation.counts.capped, "{:?}", generation.counts);
        assert!(
            generation.offspring.len() >= at_least,
            "{:?}",
            generation.counts
        );
    }
}

/// One and two threads give the same compact generation (recipes, counts), the same shapes
/// made again, and both equal the held generation computed on one thread.
fn check_threads(
    parents: &[Shape],
    config: &EvolveConfig,
    diversity: &dyn Diversity,
    seed: u64,
    min_ranked: usize,
) {
    let run = |threads| {
        on_threads(threads, || {
            let compact = evolve_compact(parents, config, &Margin, diversity, seed).unwrap();
            let recipes = compact.ranked().to_vec();
            let counts = compact.counts().clone();
            (recipes, counts, compact.into_generation().unwrap())
        })
    };
    let (one, two) = (run(1), run(2));
    assert!(one.0.len() >= min_ranked, "{:?}", one.1);
    assert_eq!(one, two);
    let expected = on_threads(1, || held(parents, config, &Margin, diversity, seed)).unwrap();
    assert_eq!(one.2, expected);
    let public = on_threads(2, || {
        evolve_generation(parents, config, &Margin, diversity, seed)
    });
    assert_eq!(public.unwrap(), expected);
}

#[test]
fn compact_generations_are_identical_for_one_and_two_threads() {
    // The mixed set with the LFD diversity (whose farthest-point selection starts at a
    // seeded random offspring).
    // The paper's filters, so that enough of the 80 crossovers survive to compare.
    let config = EvolveConfig {
        max_offspring: 80,
        ranking: Ranking::MultiFunctionality,
        validity: ValidityParams::paper(),
        ..Default::default()
    };
    check_threads(&mixed4(), &config, &LfdDiversity::default(), 2, 5);
    // Two user labels: offspring that still miss one get a seeded further insertion. On
    // these box fixtures that needs a mirror pair of legs to be a group of its own (with the
    // default units all four legs move together, and trading them for the cart's wheels
    // gives both labels at once).
    let config = EvolveConfig {
        user_labels: BTreeSet::from([Label::ROLLING, Label::SITTING]),
        groups: fame_graph::GroupParams {
            symmetric_units: false,
            repeated_copies: false,
            ..Default::default()
        },
        // The box fixtures' hybrids are crude: the paper's filters keep enough of them.
        validity: ValidityParams::paper(),
        ..Default::default()
    };
    let parents = fixtures();
    let generation = held(
        &parents,
        &config,
        &Margin,
        &BoxDiversity { fraction: 0.5 },
        4,
    );
    assert!(generation.unwrap().counts.multi_insertion > 0);
    check_threads(&parents, &config, &BoxDiversity { fraction: 0.5 }, 4, 2);
}

#[test]
fn a_rank_past_the_end_is_an_error() {
    let parents = fixtures();
    let config = EvolveConfig::default();
    let compact = evolve_compact(
        &parents,
        &config,
        &Margin,
        &BoxDiversity { fraction: 0.5 },
        1,
    )
    .unwrap();
    assert!(compact.offspring(0).is_ok());
    assert!(compact.offspring(compact.len()).is_err());
}
