//! A functionality model of a program's own as the evolution's fitness: one generation
//! scored through fame-func's `FunctionalityModel` trait, and a failing model's error
//! carried out of the generation.

use fame_evolve::{BoxDiversity, EvolveConfig, EvolveError, FunctionalFitness, evolve_generation};
use fame_func::{
    Category, FieldSource, FuncError, FunctionalityModel, ModelSet, PartSet, Query, Result,
    SubsetMode, SubsetScores,
};
use fame_geom::{Shape, testutil};

/// "Lower is steadier": one minus the subset's mean sample height over its diagonal (z up),
/// for every category it is made for.
struct LowCentre {
    category: Category,
    fail: bool,
}

struct Subsets<'q> {
    shape: &'q Shape,
    fail: bool,
}

impl SubsetScores for Subsets<'_> {
    fn source(&self) -> FieldSource {
        FieldSource::Labels
    }

    fn raw(&mut self, parts: PartSet) -> Result<f64> {
        if self.fail {
            return Err(FuncError::model(
                "table",
                std::fmt::Error, // any error type of the model's own
            ));
        }
        let (mut sum, mut n) = (0.0f64, 0usize);
        for p in parts.iter() {
            for s in &self.shape.parts[p].samples {
                sum += f64::from(s.position.z);
                n += 1;
            }
        }
        let diagonal = f64::from(self.shape.diagonal()).max(1e-9);
        Ok(1.0 - sum / n.max(1) as f64 / diagonal)
    }
}

impl FunctionalityModel for LowCentre {
    fn category(&self) -> &Category {
        &self.category
    }

    fn subsets<'q>(
        &'q self,
        query: &'q Query<'q>,
        _mode: SubsetMode,
    ) -> Result<Box<dyn SubsetScores + 'q>> {
        Ok(Box::new(Subsets {
            shape: query.shape(),
            fail: self.fail,
        }))
    }

    fn normalise(&self, raw: f64, _source: FieldSource) -> f64 {
        raw.clamp(0.0, 1.0)
    }
}

fn parents() -> Vec<Shape> {
    let mut parents = vec![testutil::box_chair(), testutil::box_table()];
    for (i, p) in parents.iter_mut().enumerate() {
        fame_func::prepare(p, i as u64).expect("prepared");
    }
    parents
}

#[test]
fn one_generation_scored_by_a_model_of_ones_own() {
    let parents = parents();
    let chair = LowCentre {
        category: Category::CHAIR,
        fail: false,
    };
    let table = LowCentre {
        category: Category::TABLE,
        fail: false,
    };
    let models = ModelSet::from_models([
        &chair as &dyn FunctionalityModel,
        &table as &dyn FunctionalityModel,
    ]);
    let fitness = FunctionalFitness::for_population(models.clone(), &parents);
    let generation = evolve_generation(
        &parents,
        &EvolveConfig::default(),
        &fitness,
        &BoxDiversity { fraction: 1.0 },
        3,
    )
    .expect("a generation");
    assert!(!generation.offspring.is_empty(), "{:?}", generation.counts);
    for ranked in &generation.offspring {
        // Every offspring's scores are its partial match under the plugged-in models.
        let m = models
            .partial_match(&ranked.offspring.shape, &fitness.params)
            .expect("matched");
        assert_eq!(ranked.scores.plausibility, m.plausibility as f32);
        let mut categories: Vec<&Category> =
            ranked.scores.per_category.iter().map(|(c, _)| c).collect();
        categories.sort();
        assert_eq!(categories, [&Category::CHAIR, &Category::TABLE]);
        assert!(m.plausibility > 0.0 && m.plausibility <= 1.0, "{m:?}");
    }
    // Ranked best first.
    assert!(
        generation
            .offspring
            .windows(2)
            .all(|w| w[0].scores.plausibility >= w[1].scores.plausibility)
    );
}

#[test]
fn a_failing_model_fails_the_generation_with_its_error() {
    let parents = parents();
    let table = LowCentre {
        category: Category::TABLE,
        fail: true,
    };
    let fitness =
        FunctionalFitness::new(ModelSet::from_models([&table as &dyn FunctionalityModel]))
            .with_all_categories();
    let err = evolve_generation(
        &parents,
        &EvolveConfig::default(),
        &fitness,
        &BoxDiversity { fraction: 1.0 },
        3,
    )
    .expect_err("the model fails");
    let EvolveError::Fitness { offspring, source } = &err else {
        panic!("not a fitness error: {err:?}");
    };
    assert!(!offspring.is_empty());
    let func = source
        .downcast_ref::<FuncError>()
        .expect("FunctionalFitness reports fame-func's error");
    let FuncError::Model { category, source } = func else {
        panic!("not the model's error: {func:?}");
    };
    assert_eq!(category, "table");
    assert!(source.downcast_ref::<std::fmt::Error>().is_some());
    assert!(
        err.to_string()
            .contains("the model of category \"table\" failed"),
        "{err}"
    );
}

#[test]
fn simplified_matching_scores_the_whole_offspring_and_each_parents_connected_parts() {
    let parents = parents();
    let chair = LowCentre {
        category: Category::CHAIR,
        fail: false,
    };
    let table = LowCentre {
        category: Category::TABLE,
        fail: false,
    };
    let models = ModelSet::from_models([
        &chair as &dyn FunctionalityModel,
        &table as &dyn FunctionalityModel,
    ]);
    let mut fitness = FunctionalFitness::for_population(models.clone(), &parents);
    fitness.matcher = fame_evolve::Matcher::Simplified;
    let generation = evolve_generation(
        &parents,
        &EvolveConfig::default(),
        &fitness,
        &BoxDiversity { fraction: 1.0 },
        3,
    )
    .expect("a generation");
    assert!(!generation.offspring.is_empty(), "{:?}", generation.counts);
    for ranked in &generation.offspring {
        let shape = &ranked.offspring.shape;
        let incoming = &ranked.offspring.lineage.incoming_ids;
        let m = models
            .simplified_match_parents(shape, incoming, &fitness.params)
            .expect("matched");
        assert_eq!(ranked.scores.plausibility, m.plausibility as f32);
        // At most the whole shape plus the connected pieces of the two parents' parts.
        let graph = fame_graph::RelationGraph::from_shape(shape).unwrap();
        let donor = PartSet::from_indices(
            (0..shape.parts.len()).filter(|&i| incoming.contains(&shape.parts[i].id)),
        );
        let kept = graph.parts() - donor;
        let pieces = 1 + graph.components(&kept).count() + graph.components(&donor).count();
        assert!(
            m.subsets_scored <= pieces,
            "{} > {pieces}",
            m.subsets_scored
        );
        for c in &m.categories {
            let best = PartSet::from_indices(c.best.parts.iter().copied());
            assert!(
                graph.is_connected(&best) || best == graph.parts(),
                "{:?}",
                c.best
            );
            assert!(
                best == graph.parts() || best.is_subset(&donor) || best.is_subset(&kept),
                "{:?} mixes the parents",
                c.best.parts
            );
        }
    }
}
