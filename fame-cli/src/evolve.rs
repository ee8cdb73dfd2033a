//! `fame train` and `fame evolve`: the knowledge base and the evolution runs.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use clap::Args;
use fame_evolve::run::{RankingName, Run, RunConfig};
use fame_evolve::{Explicit, FunctionalFitness, LfdDiversity, Matcher, ParentSelector, TopK};
use fame_func::{KnowledgeBase, TrainParams};
use fame_geom::{Label, Shape, io};

use crate::data::DataDir;
use crate::{CliError, CliResult};

/// Arguments of `fame train`.
#[derive(Args, Debug)]
pub(crate) struct TrainArgs {
    /// The shape library: a folder searched recursively for `.glb` files (default: the data
    /// folder's `library/`).
    #[arg(value_name = "LIBRARY")]
    library: Option<PathBuf>,
    /// Where to write the knowledge base (JSON).
    #[arg(short, long, value_name = "MODEL")]
    out: PathBuf,
}

/// Arguments of `fame evolve`.
#[derive(Args, Debug)]
pub(crate) struct EvolveArgs {
    /// The initial population: a population name of the data folder (`mixed4`), a
    /// population file (`.json`), or two or more shape files.
    #[arg(value_name = "POPULATION", required_unless_present = "resume")]
    population: Vec<String>,
    /// The run directory to create.
    #[arg(short, long, value_name = "RUN", required_unless_present = "resume")]
    out: Option<PathBuf>,
    /// Resume (or extend) the run in this directory.
    #[arg(long, value_name = "RUN", conflicts_with_all = ["population", "out"])]
    resume: Option<PathBuf>,
    /// Labels every offspring must carry, comma-separated (`sitting,rolling`).
    #[arg(long, value_delimiter = ',', value_name = "LABELS")]
    labels: Vec<String>,
    /// Generations to evolve.
    #[arg(long, default_value_t = 3)]
    generations: usize,
    /// Parents of each next generation: `auto` (the best-ranked ones, see `--keep`) or a
    /// selection file written by the gallery.
    #[arg(long, default_value = "auto", value_name = "auto|FILE")]
    parents: String,
    /// With `--parents auto`, how many offspring become the next parents.
    #[arg(long, default_value_t = 4)]
    keep: usize,
    /// The run's seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Score with the simplified partial matching (whole shape and each parent's parts)
    /// instead of the reverse beam search.
    #[arg(long)]
    simplified: bool,
    /// Rank by multi-functionality instead of plausibility.
    #[arg(long)]
    multi_functionality: bool,
    /// At most this many crossovers per generation.
    #[arg(long, default_value_t = 400)]
    max_offspring: usize,
    /// The knowledge base (default: the data folder's `models/default-kb.json`).
    #[arg(long, value_name = "MODEL")]
    model: Option<PathBuf>,
    /// Do not write the gallery.
    #[arg(long)]
    no_gallery: bool,
}

impl EvolveArgs {
    /// The settings `fame demo` uses.
    pub(crate) fn for_demo(
        population: String,
        out: PathBuf,
        generations: usize,
        max_offspring: usize,
        seed: u64,
    ) -> Self {
        EvolveArgs {
            population: vec![population],
            out: Some(out),
            resume: None,
            labels: Vec::new(),
            generations,
            parents: "auto".to_owned(),
            keep: 4,
            seed,
            simplified: false,
            multi_functionality: false,
            max_offspring,
            model: None,
            no_gallery: false,
        }
    }
}

/// Runs `fame train`.
pub(crate) fn train(args: &TrainArgs, data: &DataDir, json: bool) -> CliResult {
    let library = args
        .library
        .clone()
        .unwrap_or_else(|| data.root().join("library"));
    let files = io::find_glb_files(&library)?;
    if files.is_empty() {
        return Err(anyhow::anyhow!("{}: no .glb shapes to train on", library.display()).into());
    }
    let shapes: Vec<Shape> = files
        .iter()
        .map(|f| io::read_glb(f))
        .collect::<Result<_, _>>()?;
    let started = Instant::now();
    let (kb, report) = KnowledgeBase::train(&shapes, &TrainParams::default())?;
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("{}: cannot create", dir.display()))?;
    }
    kb.save(&args.out)?;
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).map_err(|e| CliError::Internal(e.into()))?
        );
    } else {
        println!(
            "{:<16} {:>5} {:>5} {:>12} {:>12}",
            "category", "in", "out", "AUC learned", "AUC uniform"
        );
        for r in &report {
            println!(
                "{:<16} {:>5} {:>5} {:>12.3} {:>12.3}",
                r.category, r.n_in, r.n_out, r.auc_learned, r.auc_uniform
            );
        }
        println!(
            "trained {} category models on {} shapes in {:.1} s; written to {}",
            kb.models.len(),
            shapes.len(),
            started.elapsed().as_secs_f64(),
            args.out.display()
        );
    }
    Ok(())
}

/// The default knowledge base of the data folder.
pub(crate) fn default_model(data: &DataDir) -> PathBuf {
    data.root().join("models/default-kb.json")
}

/// Reads the initial population named on the command line.
fn population(args: &EvolveArgs, data: &DataDir) -> anyhow::Result<Vec<Shape>> {
    match args.population.as_slice() {
        [one] if !one.ends_with(".glb") => {
            let path = Path::new(one);
            if one.ends_with(".json") {
                data.population_file(path)
            } else {
                data.population(one)
            }
        }
        files => {
            let shapes: Vec<Shape> = files
                .iter()
                .map(|f| io::read_glb(Path::new(f)))
                .collect::<Result<_, _>>()?;
            if shapes.len() < 2 {
                bail!(
                    "a population needs at least two shapes, got {}",
                    shapes.len()
                );
            }
            Ok(shapes)
        }
    }
}

/// Reads a gallery selection file (`fame-selection/1`): the ranks picked in a generation.
fn selection_file(path: &Path) -> anyhow::Result<Vec<usize>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read", path.display()))?;
    let value: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{}: not valid JSON", path.display()))?;
    if value.get("format").and_then(|f| f.as_str()) != Some("fame-selection/1") {
        bail!("{}: format: expected \"fame-selection/1\"", path.display());
    }
    let Some(selected) = value.get("selected").and_then(|s| s.as_array()) else {
        bail!(
            "{}: selected: missing, or not a list of ranks",
            path.display()
        );
    };
    selected
        .iter()
        .enumerate()
        .map(|(i, v)| {
            v.as_u64()
                .map(|r| r as usize)
                .with_context(|| format!("{}: selected[{i}]: not a rank", path.display()))
        })
        .collect()
}

/// Runs `fame evolve` (also the engine of `fame demo`). Returns the run directory.
pub(crate) fn evolve(args: &EvolveArgs, data: &DataDir, json: bool) -> CliResult<PathBuf> {
    let model = args.model.clone().unwrap_or_else(|| default_model(data));
    let kb = KnowledgeBase::load(&model)?;
    let started = Instant::now();
    let mut run = match &args.resume {
        Some(dir) => {
            let mut run = Run::open(dir)?;
            if args.generations > run.record().config.generations {
                run.extend_to(args.generations);
            }
            run
        }
        None => {
            let out = args.out.clone().context("--out is required")?;
            let parents = population(args, data)?;
            let user_labels: BTreeSet<Label> = args
                .labels
                .iter()
                .map(|l| Label::try_new(l).map_err(|e| anyhow::anyhow!("--labels: {e}")))
                .collect::<anyhow::Result<_>>()?;
            let present: BTreeSet<Label> = parents.iter().flat_map(|p| p.labels()).collect();
            if let Some(absent) = user_labels.iter().find(|l| !present.contains(*l)) {
                return Err(anyhow::anyhow!(
                    "--labels: no shape of the population has a part labelled {absent:?}; choose from {:?}",
                    present.iter().map(|l| l.as_str()).collect::<Vec<_>>()
                )
                .into());
            }
            let config = RunConfig {
                seed: args.seed,
                generations: args.generations,
                user_labels,
                ranking: if args.multi_functionality {
                    RankingName::MultiFunctionality
                } else {
                    RankingName::Plausibility
                },
                max_offspring: args.max_offspring,
            };
            Run::create(&out, &parents, config)?
        }
    };
    let mut fitness = FunctionalFitness::new(&kb);
    if args.simplified {
        fitness.matcher = Matcher::Simplified;
    }
    let diversity = LfdDiversity::default();
    let mut selector: Box<dyn ParentSelector> = if args.parents == "auto" {
        Box::new(TopK(args.keep))
    } else {
        Box::new(Explicit(selection_file(Path::new(&args.parents))?))
    };
    while let Some(generation) = run.step(&fitness, &diversity, selector.as_mut())? {
        let (c, kept_after_diversity) = (
            &generation.counts.crossovers,
            generation.counts.kept_after_diversity,
        );
        if !json {
            println!(
                "generation {}: {} crossovers{}, {} made; removed: {} intersecting, {} detached, {} unstable, {} missing a label, {} duplicates, {} failed; {} valid, {} kept after diversity",
                generation.index,
                c.candidates,
                if c.capped { " (capped)" } else { "" },
                c.generated,
                c.intersecting,
                c.disconnected,
                c.unstable,
                c.missing_label,
                c.duplicate,
                c.failed,
                c.kept,
                kept_after_diversity
            );
            for o in generation.offspring.iter().take(5) {
                let best: Vec<String> = o
                    .per_category
                    .iter()
                    .take(2)
                    .map(|(c, s)| format!("{c} {s:.2}"))
                    .collect();
                println!(
                    "  {} plausibility {:.3} multi-functionality {} ({}) {} of {} with {}",
                    o.name,
                    o.plausibility,
                    o.multi_functionality,
                    best.join(", "),
                    o.operation,
                    o.target,
                    o.donor
                );
            }
        }
        // An explicit selection applies to one generation; then the run goes on automatically.
        selector = Box::new(TopK(args.keep));
    }
    let dir = run.dir().to_path_buf();
    if !args.no_gallery {
        let summary = crate::gallery::write_gallery(&dir, &crate::render::View::default(), false)?;
        let _ = summary;
    }
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(run.record()).map_err(|e| CliError::Internal(e.into()))?
        );
    } else {
        println!(
            "{} generations in {:.1} s; run in {}{}",
            run.record().generations.len(),
            started.elapsed().as_secs_f64(),
            dir.display(),
            if args.no_gallery {
                String::new()
            } else {
                format!(", gallery: {}", dir.join("index.html").display())
            }
        );
    }
    Ok(dir)
}
