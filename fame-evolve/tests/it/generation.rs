//! One generation of Algorithm 1.

use std::collections::BTreeSet;
use std::path::Path;

use fame_evolve::{
    BoxDiversity, CrossoverCounts, EvolveConfig, Generation, LfdDiversity, Offspring, Operation,
    Ranking, RestingLabels, ValidityParams, check_validity, check_validity_among,
    check_validity_from, evolve_generation, severed_parts,
};
use fame_geom::{Label, Shape, testutil};
use fame_graph::GroupParams;

use crate::Margin;

fn sampled(mut shapes: Vec<Shape>) -> Vec<Shape> {
    for (i, shape) in shapes.iter_mut().enumerate() {
        fame_geom::sample_surface(shape, 400, i as u64);
    }
    shapes
}

fn fixtures() -> Vec<Shape> {
    sampled(vec![
        testutil::box_chair(),
        testutil::box_table(),
        testutil::box_cart(),
    ])
}

fn check_counts(counts: &CrossoverCounts) {
    assert_eq!(
        counts.generated,
        counts.removed() + counts.kept,
        "{counts:?}"
    );
}

fn run(parents: &[Shape], config: &EvolveConfig) -> Generation {
    evolve_generation(
        parents,
        config,
        &Margin,
        &BoxDiversity { fraction: 0.5 },
        11,
    )
    .unwrap()
}

#[test]
fn unconstrained_generation_exchanges_every_group_pair() {
    let parents = fixtures();
    let config = EvolveConfig::default();
    let generation = run(&parents, &config);
    let groups: Vec<usize> = parents
        .iter()
        .map(|p| {
            fame_graph::enumerate_groups(p, &config.groups)
                .unwrap()
                .groups
                .iter()
                .filter(|g| !g.is_null())
                .count()
        })
        .collect();
    let expected: usize = (0..3)
        .flat_map(|a| (0..3).filter(move |&b| b != a).map(move |b| (a, b)))
        .map(|(a, b)| groups[a] * groups[b])
        .sum();
    assert_eq!(generation.counts.candidates, expected);
    check_counts(&generation.counts);
    assert!(generation.counts.kept > 0);
    assert_eq!(
        generation.kept_after_diversity,
        generation.counts.kept.div_ceil(2)
    );
    let resting = RestingLabels::of_shapes(
        &parents,
        &ValidityParams::default(),
        &GroupParams::default(),
    );
    for ranked in &generation.offspring {
        assert_eq!(ranked.offspring.lineage.operation, Operation::Exchange);
        assert_eq!(
            check_validity_among(&ranked.offspring, &ValidityParams::default(), &resting),
            None
        );
        assert!(
            ranked.offspring.shape.categories.len() >= 2,
            "categories of both parents"
        );
    }
    let scores: Vec<f32> = generation
        .offspring
        .iter()
        .map(|r| r.scores.plausibility)
        .collect();
    assert!(scores.windows(2).all(|w| w[0] >= w[1]), "{scores:?}");
}

#[test]
fn constrained_generation_inserts_missing_labels_and_keeps_them() {
    let parents = fixtures();
    let config = EvolveConfig {
        user_labels: BTreeSet::from([Label::ROLLING, Label::SITTING]),
        ..Default::default()
    };
    let generation = run(&parents, &config);
    check_counts(&generation.counts);
    assert!(generation.counts.candidates > 0);
    for ranked in &generation.offspring {
        let labels = ranked.offspring.shape.labels();
        assert!(
            labels.contains(&Label::ROLLING) && labels.contains(&Label::SITTING),
            "{labels:?}"
        );
        assert_ne!(
            ranked.offspring.lineage.operation,
            Operation::Exchange,
            "every parent misses a label"
        );
    }
}

#[test]
fn groups_with_user_labels_are_not_exchanged_away() {
    let parents = fixtures()[..2].to_vec();
    let config = EvolveConfig {
        user_labels: BTreeSet::from([Label::SUPPORT]),
        ..Default::default()
    };
    let generation = run(&parents, &config);
    for ranked in &generation.offspring {
        let lineage = &ranked.offspring.lineage;
        let target = parents.iter().find(|p| p.name == lineage.target).unwrap();
        for name in &lineage.removed {
            assert!(
                !target
                    .part_by_name(name)
                    .unwrap()
                    .has_label(&Label::SUPPORT),
                "{lineage:?}"
            );
        }
    }
}

#[test]
fn generations_are_identical_for_any_thread_count() {
    let parents = fixtures();
    let config = EvolveConfig {
        ranking: Ranking::MultiFunctionality,
        ..Default::default()
    };
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| run(&parents, &config));
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap()
        .install(|| run(&parents, &config));
    assert_eq!(one, two);
}

#[test]
fn the_offspring_cap_is_reported() {
    let parents = fixtures();
    let config = EvolveConfig {
        max_offspring: 40,
        ..Default::default()
    };
    let generation = run(&parents, &config);
    assert!(generation.counts.capped);
    assert_eq!(generation.counts.generated, 40);
    // The cap spreads over the parent pairs instead of keeping the first pair's crossovers.
    let targets: BTreeSet<&str> = generation
        .offspring
        .iter()
        .map(|r| r.offspring.lineage.target.as_str())
        .collect();
    assert!(targets.len() >= 2, "{targets:?}");
}

#[test]
fn one_parent_is_an_error() {
    let parents = fixtures()[..1].to_vec();
    assert!(
        evolve_generation(
            &parents,
            &EvolveConfig::default(),
            &Margin,
            &BoxDiversity { fraction: 0.5 },
            1
        )
        .is_err()
    );
}

/// The shipped mixed population, with the paper's LFD diversity selection.
#[test]
fn mixed_population_of_the_library_evolves_with_lfd_diversity() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data");
    let population: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root.join("populations/mixed4.json")).unwrap(),
    )
    .unwrap();
    let mut parents = Vec::new();
    for name in population["shapes"].as_array().unwrap() {
        let name = name.as_str().unwrap();
        let category = name.split('_').next().unwrap();
        let dir = std::fs::read_dir(root.join("library"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .find(|d| d.join(format!("{name}.glb")).is_file())
            .unwrap_or_else(|| panic!("{name} ({category}) in the library"));
        parents.push(fame_geom::io::read_glb(&dir.join(format!("{name}.glb"))).unwrap());
    }
    let config = EvolveConfig {
        max_offspring: usize::MAX,
        ..Default::default()
    };
    let generation =
        evolve_generation(&parents, &config, &Margin, &LfdDiversity::default(), 3).unwrap();
    eprintln!(
        "mixed4: {:?}, kept after diversity {}",
        generation.counts, generation.kept_after_diversity
    );
    check_counts(&generation.counts);
    assert!(generation.counts.kept >= 8, "{:?}", generation.counts);
    assert_eq!(
        generation.kept_after_diversity,
        generation.counts.kept.div_ceil(2)
    );
}

/// The shipped four-shape population.
pub(crate) fn mixed4() -> Vec<Shape> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data");
    let population: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root.join("populations/mixed4.json")).unwrap(),
    )
    .unwrap();
    population["shapes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|name| {
            let name = name.as_str().unwrap();
            let dir = std::fs::read_dir(root.join("library"))
                .unwrap()
                .map(|e| e.unwrap().path())
                .find(|d| d.join(format!("{name}.glb")).is_file())
                .unwrap_or_else(|| panic!("{name} in the library"));
            fame_geom::io::read_glb(&dir.join(format!("{name}.glb"))).unwrap()
        })
        .collect()
}

/// With the space filter on, an offspring whose whole shape obstructs a functional space of
/// its categories is removed before scoring and counted; the rest of the generation's
/// filters count as before, and every kept offspring is free.
#[test]
fn the_space_filter_removes_offspring_with_a_filled_space() {
    let parents = mixed4();
    let kb = fame_func::KnowledgeBase::default_model().unwrap();
    let config = EvolveConfig {
        max_offspring: 80,
        ..Default::default()
    };
    let plain = fame_evolve::FunctionalFitness::for_population(&kb, &parents);
    let mut filtering = plain.clone();
    filtering.space_filter = true;
    let diversity = BoxDiversity { fraction: 0.5 };
    let off = evolve_generation(&parents, &config, &Margin, &diversity, 5).unwrap();
    let counted = |fitness: &fame_evolve::FunctionalFitness<'_>| {
        // Margin scores; the functional fitness only filters.
        struct Filter<'a, 'b>(&'a fame_evolve::FunctionalFitness<'b>);
        impl fame_evolve::Fitness for Filter<'_, '_> {
            fn score(
                &self,
                o: &Offspring,
            ) -> Result<fame_evolve::Scores, fame_evolve::FitnessError> {
                Margin.score(o)
            }
            fn is_obstructed(&self, o: &Offspring) -> Result<bool, fame_evolve::FitnessError> {
                self.0.is_obstructed(o)
            }
        }
        evolve_generation(&parents, &config, &Filter(fitness), &diversity, 5).unwrap()
    };
    use fame_evolve::Fitness;
    let unfiltered = counted(&plain);
    assert_eq!(
        unfiltered.counts, off.counts,
        "the filter is off by default"
    );
    let on = counted(&filtering);
    check_counts(&on.counts);
    eprintln!("with the filter: {:?}", on.counts);
    assert!(on.counts.obstructed > 0, "{:?}", on.counts);
    assert_eq!(
        on.counts.kept + on.counts.obstructed + on.counts.duplicate,
        off.counts.kept + off.counts.duplicate,
        "{:?} / {:?}",
        on.counts,
        off.counts
    );
    for r in &on.offspring {
        assert!(!filtering.is_obstructed(&r.offspring).unwrap());
    }
    // What it removed is obstructed.
    let removed = off
        .offspring
        .iter()
        .filter(|r| filtering.is_obstructed(&r.offspring).unwrap())
        .count();
    assert!(removed > 0);
}

#[test]
fn a_part_sunk_into_another_is_rejected_as_intersecting() {
    let mut shape = testutil::box_chair();
    // A second seat, shifted by a tenth of its size: it overlaps the first almost entirely.
    let mut extra = testutil::box_part(
        9,
        "seat_copy",
        [0.05, 0.0, 0.38],
        [0.55, 0.5, 0.47],
        Some(Label::SITTING),
    );
    extra.origin = Some("donor".into());
    shape.parts.push(extra);
    shape.contacts.push(fame_geom::Contact::new(
        fame_geom::math::Vector::new(0.3, 0.25, 0.45),
        fame_geom::PartId(9),
        fame_geom::PartId(0),
    ));
    fame_geom::sample_surface(&mut shape, 800, 5);
    let offspring = |shape: Shape| Offspring {
        lineage: fame_evolve::Lineage {
            target: "box_chair".into(),
            donor: "donor".into(),
            operation: Operation::Insertion,
            removed: vec![],
            incoming: vec!["seat_copy".into()],
            incoming_ids: vec![fame_geom::PartId(9)],
            placement: None,
            further: vec![],
            breaks_symmetry: false,
        },
        shape,
    };
    let params = ValidityParams::default();
    assert_eq!(
        check_validity(&offspring(shape.clone()), &params),
        Some(fame_evolve::Rejection::Intersecting)
    );
    // Moved on top of the seat, touching it, it is fine.
    let lift =
        fame_geom::PartTransform::from_translation(fame_geom::math::Vector::new(0.0, 0.0, 0.07));
    shape.parts.last_mut().unwrap().transform(&lift);
    assert_eq!(check_validity(&offspring(shape), &params), None);
}

#[test]
fn a_part_left_floating_is_rejected_as_detached() {
    let mut shape = testutil::box_chair();
    // The back moved away from the seat, its contacts with the seat kept: the contacts no
    // longer join anything.
    let away =
        fame_geom::PartTransform::from_translation(fame_geom::math::Vector::new(0.0, 0.6, 0.3));
    shape.parts[1].transform(&away);
    fame_geom::sample_surface(&mut shape, 400, 2);
    let offspring = Offspring {
        lineage: fame_evolve::Lineage {
            target: "box_chair".into(),
            donor: "donor".into(),
            operation: Operation::Exchange,
            removed: vec!["back".into()],
            incoming: vec!["back".into()],
            incoming_ids: vec![fame_geom::PartId(1)],
            placement: None,
            further: vec![],
            breaks_symmetry: false,
        },
        shape,
    };
    assert_eq!(
        check_validity(&offspring, &ValidityParams::default()),
        Some(fame_evolve::Rejection::Disconnected)
    );
}

/// A table with a board (`support`) put on its top: standing on its edge, or lying flat.
fn table_with_board(standing: bool) -> Offspring {
    let mut shape = testutil::box_table();
    let (min, max) = if standing {
        ([0.3, 0.4, 0.7], [0.8, 0.42, 1.1])
    } else {
        ([0.3, 0.2, 0.7], [0.8, 0.6, 0.72])
    };
    shape.parts.push(testutil::box_part(
        9,
        "board",
        min,
        max,
        Some(Label::SUPPORT),
    ));
    shape.contacts.push(fame_geom::Contact::new(
        fame_geom::math::Vector::new(0.55, 0.41, 0.7),
        fame_geom::PartId(0),
        fame_geom::PartId(9),
    ));
    fame_geom::sample_surface(&mut shape, 1500, 4);
    Offspring {
        lineage: fame_evolve::Lineage {
            target: "box_table".into(),
            donor: "donor".into(),
            operation: Operation::Insertion,
            removed: vec![],
            incoming: vec!["board".into()],
            incoming_ids: vec![fame_geom::PartId(9)],
            placement: None,
            further: vec![],
            breaks_symmetry: false,
        },
        shape,
    }
}

#[test]
fn a_board_standing_on_its_edge_on_top_is_loose_unless_a_parent_stands_one_so() {
    let params = ValidityParams::default();
    let standing = table_with_board(true);
    // Tipping ratio: half its thickness over half its height, 0.01 / 0.2.
    let meshes = fame_geom::PartMeshes::new(&standing.shape);
    let tolerance = params.attach_fraction * standing.shape.diagonal();
    let ratio = fame_evolve::tipping_ratio(&meshes, &[5], tolerance, &params.stability).unwrap();
    assert!((ratio - 0.05).abs() < 0.02, "{ratio}");
    assert_eq!(
        check_validity(&standing, &params),
        Some(fame_evolve::Rejection::Loose)
    );
    // Lying flat, it is a board on a table.
    assert_eq!(check_validity(&table_with_board(false), &params), None);
    // Parents without such a board change nothing; a parent that stands a support board on a
    // placement top allows it.
    let plain = RestingLabels::of_shapes(&fixtures(), &params, &GroupParams::default());
    assert_eq!(
        check_validity_among(&standing, &params, &plain),
        Some(fame_evolve::Rejection::Loose)
    );
    let parent = RestingLabels::of_shapes(
        std::slice::from_ref(&standing.shape),
        &params,
        &GroupParams::default(),
    );
    assert_eq!(
        parent.pairs().collect::<Vec<_>>(),
        [&(Label::SUPPORT, Label::PLACEMENT)]
    );
    assert_eq!(check_validity_among(&standing, &params, &parent), None);
    // The filter off: valid.
    let off = ValidityParams {
        min_tipping_ratio: 0.0,
        ..params
    };
    assert_eq!(check_validity(&standing, &off), None);
}

/// The box table with its four legs exchanged for `legs` (ids from 11, contacts with the
/// top where they touch it).
fn table_on(legs: &[([f32; 3], [f32; 3])]) -> (Shape, Offspring) {
    let mut target = testutil::box_table();
    fame_geom::sample_surface(&mut target, 1500, 4);
    let mut shape = target.clone();
    let removed: Vec<String> = shape.parts[1..].iter().map(|p| p.name.clone()).collect();
    shape.parts.truncate(1);
    shape.contacts.clear();
    shape.symmetry.clear();
    let mut incoming_ids = Vec::new();
    for (k, (min, max)) in legs.iter().enumerate() {
        let id = 11 + k as u32;
        shape.parts.push(testutil::box_part(
            id,
            &format!("post_{k}"),
            *min,
            *max,
            Some(Label::SUPPORT),
        ));
        shape.contacts.push(fame_geom::Contact::new(
            fame_geom::math::Vector::new(0.5 * (min[0] + max[0]), 0.5 * (min[1] + max[1]), 0.66),
            fame_geom::PartId(0),
            fame_geom::PartId(id),
        ));
        incoming_ids.push(fame_geom::PartId(id));
    }
    fame_geom::sample_surface(&mut shape, 1500, 4);
    let offspring = Offspring {
        lineage: fame_evolve::Lineage {
            target: "box_table".into(),
            donor: "donor".into(),
            operation: Operation::Exchange,
            removed,
            incoming: (0..legs.len()).map(|k| format!("post_{k}")).collect(),
            incoming_ids,
            placement: None,
            further: vec![],
            breaks_symmetry: false,
        },
        shape,
    };
    (target, offspring)
}

#[test]
fn a_part_left_on_a_tip_of_what_came_in_is_severed() {
    let params = ValidityParams::default();
    let none = RestingLabels::default();
    // Four legs where the old ones stood: the top keeps its contact.
    let corners = [[0.05, 0.05], [1.09, 0.05], [0.05, 0.69], [1.09, 0.69]];
    let same: Vec<_> = corners
        .iter()
        .map(|[x, y]| ([*x, *y, 0.0], [x + 0.06, y + 0.06, 0.66]))
        .collect();
    let (target, kept) = table_on(&same);
    assert!(severed_parts(&kept, &target, &params).is_empty());
    assert_eq!(
        check_validity_from(&kept, Some(&target), &params, &none),
        None
    );
    // One thin post under the middle: connected, but the top, which rested on four legs,
    // now touches the group that came in with a ninth of that.
    let (target, post) = table_on(&[([0.59, 0.39, 0.0], [0.61, 0.41, 0.66])]);
    let severed = severed_parts(&post, &target, &params);
    assert_eq!(severed.len(), 1, "{severed:?}");
    assert_eq!(severed[0].part, fame_geom::PartId(0));
    assert!(
        severed[0].kept * 4 < severed[0].held && severed[0].held >= params.min_severed_samples,
        "{severed:?}"
    );
    assert_eq!(
        check_validity_from(&post, Some(&target), &params, &none),
        Some(fame_evolve::Rejection::Severed)
    );
    // Without the parent, or with the filter off, it is judged by the other filters only.
    assert_ne!(
        check_validity_among(&post, &params, &none),
        Some(fame_evolve::Rejection::Severed)
    );
    let off = ValidityParams {
        min_kept_contact: 0.0,
        ..params.clone()
    };
    assert_ne!(
        check_validity_from(&post, Some(&target), &off, &none),
        Some(fame_evolve::Rejection::Severed)
    );
    // An insertion removes nothing, so nothing is severed.
    let mut inserted = post.clone();
    inserted.lineage.operation = Operation::Insertion;
    assert!(severed_parts(&inserted, &target, &params).is_empty());
}

/// The demo's first generation (mixed4, every crossover, the shipped knowledge base, LFD
/// diversity, the demo's seed) with every filter: floors under what it keeps and what the
/// filters remove, the figures `docs/algorithms.md` reports.
#[test]
fn the_demo_generation_keeps_its_figures() {
    let parents = mixed4();
    let kb = fame_func::KnowledgeBase::default_model().unwrap();
    let fitness = fame_evolve::FunctionalFitness::for_population(&kb, &parents);
    let config = EvolveConfig::default();
    let seed = fame_evolve::run::generation_seed(0, 1);
    let generation =
        evolve_generation(&parents, &config, &fitness, &LfdDiversity::default(), seed).unwrap();
    let c = &generation.counts;
    eprintln!(
        "demo generation 1: {c:?}, kept after diversity {}",
        generation.kept_after_diversity
    );
    check_counts(c);
    assert_eq!(c.generated, 232);
    // Snapping the incoming group onto the parts the removed one touched: at 534b5be 114 of
    // the 232 were detached.
    assert!(c.disconnected <= 100, "{} detached", c.disconnected);
    assert!(c.kept >= 10, "{} valid", c.kept);
    assert!(generation.kept_after_diversity >= 5);
    // Every kept offspring passes every test in place, and its scores say so.
    for r in &generation.offspring {
        let e = r.scores.explanation.as_ref().expect("an explanation");
        assert!(
            e.tests.iter().all(|(_, ok)| *ok),
            "{}: {:?}",
            r.offspring.shape.name,
            e
        );
        assert!(r.scores.paper_plausibility.is_some());
    }
}
