//! Speed of one generation (the fame-evolve issue's speed checks): the mixed set of four,
//! unconstrained, with beam-search partial matching and LFD diversity, and its crossovers
//! and filters alone; the 17-shape set with two required labels, crossovers and filters
//! (its full generation is timed by `cargo run --release -p fame-examples --example
//! large17`, which prints each generation's wall time).
//!
//! The `fitness` group times functionality scoring alone, per offspring (the budget is
//! 20 ms of CPU per offspring).
//!
//! `cargo bench -p fame-evolve --bench generation`. Needs the shipped data (skips without).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use fame_evolve::{
    BoxDiversity, Diversity, EvolveConfig, Fitness, FunctionalFitness, LfdDiversity, Offspring,
    Scores, evolve_generation,
};
use fame_func::KnowledgeBase;
use fame_geom::{Label, Shape};

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../data")
}

fn population(name: &str) -> Option<Vec<Shape>> {
    let text = std::fs::read_to_string(data().join(format!("populations/{name}.json"))).ok()?;
    let value: serde_json::Value = serde_json::from_str(&text).ok()?;
    let files = fame_geom::io::find_glb_files(&data().join("library")).ok()?;
    value["shapes"]
        .as_array()?
        .iter()
        .map(|n| {
            let n = n.as_str()?;
            let file = files
                .iter()
                .find(|f| f.file_stem().and_then(|s| s.to_str()) == Some(n))?;
            fame_geom::io::read_glb(file).ok()
        })
        .collect()
}

/// Scores nothing: isolates the crossovers and filters.
struct Zero;

impl Fitness for Zero {
    fn score(&self, _: &Offspring) -> Result<Scores, fame_evolve::FitnessError> {
        Ok(Scores {
            plausibility: 0.0,
            multi_functionality: 0,
            per_category: Vec::new(),
            paper_plausibility: None,
            explanation: None,
        })
    }
}

fn report(
    name: &str,
    parents: &[Shape],
    config: &EvolveConfig,
    fitness: &dyn Fitness,
    diversity: &dyn Diversity,
) {
    let t = std::time::Instant::now();
    let g = evolve_generation(parents, config, fitness, diversity, 1).expect("generation");
    eprintln!(
        "{name}: {:.2?}; {} crossovers, {} generated, {} valid, {} after diversity",
        t.elapsed(),
        g.counts.candidates,
        g.counts.generated,
        g.counts.kept,
        g.kept_after_diversity
    );
}

fn bench(c: &mut Criterion) {
    let (Some(mixed4), Some(large17)) = (population("mixed4"), population("large17")) else {
        eprintln!("skipping: the shipped populations are missing");
        return;
    };
    let kb = KnowledgeBase::default_model().expect("the built-in knowledge base parses");
    let fitness = FunctionalFitness::for_population(&kb, &mixed4);
    let lfd = LfdDiversity::default();
    // The shipped mixed set enumerates about 3000 crossovers (the paper's pool of 17 groups
    // gave 31): the bench caps a generation at 40 crossovers, an evenly spread subset.
    let mixed = EvolveConfig {
        max_offspring: 40,
        ..EvolveConfig::default()
    };
    let two_labels = EvolveConfig {
        user_labels: BTreeSet::from([Label::SITTING, Label::LEANING]),
        max_offspring: 100,
        ..EvolveConfig::default()
    };
    let all = BoxDiversity { fraction: 1.0 };
    report(
        "mixed4 (cap 40) crossovers+filters",
        &mixed4,
        &mixed,
        &Zero,
        &all,
    );
    report(
        "mixed4 (cap 40) beam search + LFD",
        &mixed4,
        &mixed,
        &fitness,
        &lfd,
    );
    report(
        "large17 sitting+leaning (cap 100) crossovers+filters",
        &large17,
        &two_labels,
        &Zero,
        &all,
    );

    let mut g = c.benchmark_group("generation");
    g.sample_size(10);
    g.bench_function("mixed4_cap40_crossovers_and_filters", |b| {
        b.iter(|| evolve_generation(&mixed4, &mixed, &Zero, &all, 1))
    });
    g.bench_function("mixed4_cap40_beam_search_lfd", |b| {
        b.iter(|| evolve_generation(&mixed4, &mixed, &fitness, &lfd, 1))
    });
    g.bench_function("large17_two_labels_cap100_crossovers_and_filters", |b| {
        b.iter(|| evolve_generation(&large17, &two_labels, &Zero, &all, 1))
    });
    g.finish();

    // Functionality scoring alone, per offspring: the valid offspring of a capped mixed4
    // generation, each scored as the run scores it (beam-search partial matching against the
    // models of its own categories and of the population's, ancestors left out). The time is
    // per offspring (criterion's throughput, elements).
    let offspring: Vec<Offspring> = evolve_generation(&mixed4, &mixed, &Zero, &all, 1)
        .expect("generation")
        .offspring
        .into_iter()
        .map(|r| r.offspring)
        .collect();
    eprintln!("fitness: {} valid mixed4 offspring", offspring.len());
    let mut g = c.benchmark_group("fitness");
    g.sample_size(10);
    g.throughput(Throughput::Elements(offspring.len() as u64));
    g.bench_function("mixed4_offspring_functional_fitness", |b| {
        b.iter(|| {
            offspring
                .iter()
                .map(|o| fitness.score(o).expect("scored").plausibility)
                .sum::<f32>()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
