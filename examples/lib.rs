//! Shared code of the paper's scenario examples: loading the shipped populations and the
//! default knowledge base, a small command line, the generation loop with top-k parent
//! selection, and the per-generation report (offspring generated, removed by each filter,
//! kept after diversity, structure breaking, the top five with their scores, wall time and
//! the process's peak memory).
//!
//! Each example (`cargo run --release -p fame-examples --example NAME -- --help`) keeps its
//! default run short; flags make it bigger.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{Context, bail};
use fame_evolve::{
    EvolveConfig, Fitness, FitnessError, FunctionalFitness, Generation, LfdDiversity, Matcher,
    Offspring, Scores, evolve_generation,
};
use fame_func::KnowledgeBase;
use fame_geom::{Label, Shape};

/// A geometric fitness, the stability margin over the diagonal: enough to count what the
/// validity filters do, with no knowledge base (the `loose` and `severed` examples).
pub struct Margin;

impl Fitness for Margin {
    fn score(&self, o: &Offspring) -> Result<Scores, FitnessError> {
        let v = fame_geom::stability(&o.shape, &Default::default());
        Ok(Scores {
            plausibility: (v.margin / o.shape.diagonal()).max(0.0),
            multi_functionality: 0,
            per_category: Vec::new(),
            paper_plausibility: None,
            explanation: None,
        })
    }
}

/// The shipped data folder (`data/` at the workspace root).
pub fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../data")
}

/// The shapes of population `name` (`data/populations/<name>.json`), read from the shipped
/// library, in the population's order.
pub fn load_population(name: &str) -> anyhow::Result<Vec<Shape>> {
    let data = data_dir();
    let path = data.join("populations").join(format!("{name}.json"));
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("{}: cannot read", path.display()))?;
    let value: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{}: not valid JSON", path.display()))?;
    let names: Vec<&str> = value["shapes"]
        .as_array()
        .with_context(|| format!("{}: shapes: missing or not a list", path.display()))?
        .iter()
        .map(|s| s.as_str())
        .collect::<Option<_>>()
        .with_context(|| format!("{}: shapes: not a list of names", path.display()))?;
    let files = fame_geom::io::find_glb_files(&data.join("library"))?;
    names
        .iter()
        .map(|name| -> anyhow::Result<Shape> {
            let file = files
                .iter()
                .find(|f| f.file_stem().and_then(|s| s.to_str()) == Some(*name))
                .with_context(|| {
                    format!("{}: shapes: {name} is not in the library", path.display())
                })?;
            Ok(fame_geom::io::read_glb(file)?)
        })
        .collect()
}

/// The default knowledge base (built into fame-func, [`KnowledgeBase::default_model`]).
pub fn load_kb() -> anyhow::Result<KnowledgeBase> {
    Ok(KnowledgeBase::default_model()?)
}

/// The process's peak resident memory in KiB (`VmHWM` of `/proc/self/status`), where the
/// system reports it.
pub fn peak_memory_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// Parses label names (`sitting`, `placement`, ...).
pub fn labels(names: &[&str]) -> anyhow::Result<BTreeSet<Label>> {
    names
        .iter()
        .map(|n| Label::try_new(n).map_err(|e| anyhow::anyhow!("{e}")))
        .collect()
}

/// The options every scenario example takes.
#[derive(Clone, Debug)]
pub struct Options {
    /// Generations to evolve (where the scenario has a choice).
    pub generations: usize,
    /// At most this many crossovers per generation (`0`: no cap).
    pub max_offspring: usize,
    /// Offspring that become the next generation's parents.
    pub keep: usize,
    /// The seed.
    pub seed: u64,
    /// Score with the simplified partial matching instead of the beam search.
    pub simplified: bool,
    /// Where an example writes files.
    pub out: Option<PathBuf>,
    /// The population (a name of `data/populations/`).
    pub population: String,
}

impl Options {
    /// Defaults: `population`, `generations`, at most `max_offspring` crossovers, four
    /// parents kept, seed 0, beam search, no output folder.
    pub fn new(population: &str, generations: usize, max_offspring: usize) -> Options {
        Options {
            generations,
            max_offspring,
            keep: 4,
            seed: 0,
            simplified: false,
            out: None,
            population: population.to_owned(),
        }
    }

    /// Parses the command line (`--population NAME`, `--generations N`, `--max-offspring N`,
    /// `--keep K`, `--seed S`, `--simplified`, `--out DIR`, `--help`), starting from
    /// `defaults`. Prints
    /// the usage and exits on `--help`.
    pub fn from_args(about: &str, defaults: Options) -> anyhow::Result<Options> {
        let mut options = defaults;
        let mut args = std::env::args().skip(1);
        while let Some(arg) = args.next() {
            let mut value = |flag: &str| {
                args.next()
                    .with_context(|| format!("{flag}: a value is required"))
            };
            let number = |flag: &str, text: String| -> anyhow::Result<u64> {
                text.parse()
                    .with_context(|| format!("{flag}: {text:?} is not a whole number"))
            };
            match arg.as_str() {
                "--generations" => {
                    options.generations = number(&arg, value(&arg)?)? as usize;
                }
                "--max-offspring" => {
                    options.max_offspring = number(&arg, value(&arg)?)? as usize;
                }
                "--keep" => options.keep = number(&arg, value(&arg)?)? as usize,
                "--seed" => options.seed = number(&arg, value(&arg)?)?,
                "--simplified" => options.simplified = true,
                "--out" => options.out = Some(PathBuf::from(value(&arg)?)),
                "--population" => options.population = value(&arg)?,
                "-h" | "--help" => {
                    println!(
                        "{about}\n\noptions (defaults in brackets):\n  --population NAME   a population of data/populations [{}]\n  --generations N     generations to evolve [{}]\n  --max-offspring N   cap on crossovers per generation, 0 for none [{}]\n  --keep K            offspring kept as the next parents [{}]\n  --seed S            seed [{}]\n  --simplified        simplified partial matching instead of the beam search\n  --out DIR           where to write files{}",
                        options.population,
                        options.generations,
                        options.max_offspring,
                        options.keep,
                        options.seed,
                        options
                            .out
                            .as_ref()
                            .map(|o| format!(" [{}]", o.display()))
                            .unwrap_or_default()
                    );
                    std::process::exit(0);
                }
                other => bail!("unknown option {other:?} (see --help)"),
            }
        }
        if options.keep < 2 {
            bail!(
                "--keep: at least two parents are needed, got {}",
                options.keep
            );
        }
        Ok(options)
    }

    /// The generation settings for `user_labels`.
    pub fn config(&self, user_labels: &BTreeSet<Label>) -> EvolveConfig {
        EvolveConfig {
            user_labels: user_labels.clone(),
            max_offspring: if self.max_offspring == 0 {
                usize::MAX
            } else {
                self.max_offspring
            },
            ..EvolveConfig::default()
        }
    }
}

/// One evolved generation and how long it took.
#[derive(Debug)]
pub struct Evolved {
    /// The generation (offspring renamed `g<i>_<rank>`).
    pub generation: Generation,
    /// Its wall time.
    pub elapsed: Duration,
}

/// Evolves one generation of `parents` with the paper's setting (LFD diversity, the
/// knowledge base's partial matching), names the offspring `g<index>_<rank>` and prints its
/// report.
pub fn evolve_one(
    index: usize,
    parents: &[Shape],
    user_labels: &BTreeSet<Label>,
    kb: &KnowledgeBase,
    options: &Options,
) -> anyhow::Result<Evolved> {
    let mut fitness = FunctionalFitness::for_population(kb, parents);
    if options.simplified {
        fitness.matcher = Matcher::Simplified;
    }
    let started = Instant::now();
    let mut generation = evolve_generation(
        parents,
        &options.config(user_labels),
        &fitness,
        &LfdDiversity::default(),
        options.seed.wrapping_add(index as u64),
    )?;
    let elapsed = started.elapsed();
    for (rank, ranked) in generation.offspring.iter_mut().enumerate() {
        ranked.offspring.shape.name = format!("g{index}_{rank:03}");
    }
    print_generation(index, parents.len(), user_labels, &generation, elapsed);
    Ok(Evolved {
        generation,
        elapsed,
    })
}

/// The `keep` best-ranked offspring of a generation, as the next parents.
pub fn top_parents(generation: &Generation, keep: usize) -> Vec<Shape> {
    generation
        .offspring
        .iter()
        .take(keep)
        .map(|r| r.offspring.shape.clone())
        .collect()
}

/// Evolves `schedule.len()` generations from `parents`, generation `i` constrained by
/// `schedule[i]`, each next generation's parents the `options.keep` best offspring. Stops
/// early (with a message) when a generation leaves fewer than two parents.
pub fn evolve_schedule(
    mut parents: Vec<Shape>,
    schedule: &[BTreeSet<Label>],
    kb: &KnowledgeBase,
    options: &Options,
) -> anyhow::Result<Vec<Evolved>> {
    let mut done = Vec::new();
    for (i, labels) in schedule.iter().enumerate() {
        let evolved = evolve_one(i + 1, &parents, labels, kb, options)?;
        parents = top_parents(&evolved.generation, options.keep);
        done.push(evolved);
        if parents.len() < 2 && i + 1 < schedule.len() {
            println!(
                "stopping: generation {} left {} parent(s)",
                i + 1,
                parents.len()
            );
            break;
        }
    }
    Ok(done)
}

/// Prints one generation's report.
pub fn print_generation(
    index: usize,
    parents: usize,
    user_labels: &BTreeSet<Label>,
    generation: &Generation,
    elapsed: Duration,
) {
    let c = &generation.counts;
    let labels: Vec<&str> = user_labels.iter().map(|l| l.as_str()).collect();
    println!(
        "generation {index}: {parents} parents, labels [{}]",
        labels.join(", ")
    );
    println!(
        "  offspring generated {} (of {} crossovers{}); removed: {} placement failed, {} missing a label, {} duplicate, {} intersecting, {} detached, {} severed, {} loose, {} unstable",
        c.generated,
        c.candidates,
        if c.capped { ", capped" } else { "" },
        c.failed,
        c.missing_label,
        c.duplicate,
        c.intersecting,
        c.disconnected,
        c.severed,
        c.loose,
        c.unstable
    );
    let shown_breaking = generation
        .offspring
        .iter()
        .filter(|r| r.offspring.lineage.breaks_symmetry)
        .count();
    println!(
        "  valid {}, kept after diversity {}; structure breaking {} of the valid ({:.1} %), {} of the kept; {} made by two or more insertions",
        c.kept,
        generation.kept_after_diversity,
        c.symmetry_breaking,
        100.0 * c.symmetry_breaking as f64 / c.kept.max(1) as f64,
        shown_breaking,
        c.multi_insertion
    );
    for (rank, ranked) in generation.offspring.iter().take(5).enumerate() {
        let s = &ranked.scores;
        let l = &ranked.offspring.lineage;
        let best: Vec<String> = s
            .per_category
            .iter()
            .take(2)
            .map(|(c, v)| format!("{c} {v:.2}"))
            .collect();
        let further: String = l
            .further
            .iter()
            .map(|f| format!(", then {} from {}", f.operation.as_str(), f.donor))
            .collect();
        println!(
            "  #{} {}: plausibility {:.3}, multi-functionality {} ({}); {} of {} with {}{further}",
            rank + 1,
            ranked.offspring.shape.name,
            s.plausibility,
            s.multi_functionality,
            best.join(", "),
            l.operation.as_str(),
            l.target,
            l.donor
        );
    }
    println!(
        "  wall time {:.2} s, peak memory {}",
        elapsed.as_secs_f64(),
        peak_memory_kib()
            .map(|k| format!("{:.1} MiB", k as f64 / 1024.0))
            .unwrap_or_else(|| "unknown".to_owned())
    );
}

/// Prints a closing summary line for a scenario.
pub fn print_total(name: &str, evolved: &[Evolved]) {
    let total: usize = evolved.iter().map(|e| e.generation.offspring.len()).sum();
    let time: f64 = evolved.iter().map(|e| e.elapsed.as_secs_f64()).sum();
    println!(
        "{name}: {} generation(s), {total} offspring kept in all, {time:.1} s",
        evolved.len()
    );
}

/// Scores the judged shapes `judged` with `kb` ([`fame_func::KnowledgeBase::score`]) on every
/// thread, in order: what [`fame_func::judged::figures`] compares with the letters.
pub fn score_judged(
    kb: &fame_func::KnowledgeBase,
    judged: &[fame_func::judged::JudgedShape],
) -> anyhow::Result<Vec<fame_func::judged::Scored>> {
    use rayon::prelude::*;
    judged
        .par_iter()
        .map(|j| {
            let shape = fame_func::load(&j.path)?;
            let v = kb.score(&shape)?;
            Ok(fame_func::judged::Scored {
                plausibility: v.plausibility,
                paper: v.paper,
                multi_functionality: v.multi_functionality as f64,
                passes: v.check.passed(),
            })
        })
        .collect()
}
