//! `fame train` and `fame evolve`: the knowledge base and the evolution runs.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{Context, bail};
use clap::Args;
use fame_evolve::run::{RankingName, Run, RunConfig};
use fame_evolve::{Control, FunctionalFitness, LfdDiversity, Progress, Stage, TopK};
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
    /// Categories with fewer shapes get no model (the default knowledge base is trained
    /// with this default).
    #[arg(long, value_name = "N", default_value_t = DEFAULT_MIN_SHAPES)]
    min_shapes: usize,
    /// A judged set (`judged.tsv` and `shapes/`, as `data/judged` is): the whole-shape
    /// plausibility is calibrated on its `tune` shapes, the library's shapes and broken
    /// variants of them, so that it reads as the probability that a person keeps a shape
    /// (the default knowledge base is trained with the data folder's `judged`). Without it,
    /// the knowledge base has no calibration and scores by the paper's rule.
    #[arg(long, value_name = "DIR")]
    judged: Option<PathBuf>,
}

/// The fewest shapes a category needs for a model in the default knowledge base: fewer
/// shapes than this are listed as modelless rather than trained on.
pub(crate) const DEFAULT_MIN_SHAPES: usize = 6;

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
    /// Labels every offspring must carry, comma-separated (`sitting,rolling`). With
    /// `--resume`, they replace the run's labels from the next generation on (`--labels ""`
    /// drops them); run.json records each generation's.
    #[arg(long, value_delimiter = ',', value_name = "LABELS")]
    labels: Option<Vec<String>>,
    /// Generations the run should have in all (default: 3 for a new run; with `--resume`,
    /// one more than it has when it is complete).
    #[arg(long, value_name = "N")]
    generations: Option<usize>,
    /// Parents of the next generation: `auto` (the best-ranked ones, see `--keep`) or a
    /// selection file written by the gallery (picks from the newest generation; generation 0
    /// picks from a new run's population). Later generations use `auto`.
    #[arg(long, default_value = "auto", value_name = "auto|FILE")]
    parents: String,
    /// With `--parents auto`, how many offspring become the next parents (default 4; with
    /// `--resume`, it changes from the next generation on).
    #[arg(long, value_name = "N")]
    keep: Option<usize>,
    /// The run's seed (default 0). Fixed when the run is created: a resume refuses another.
    #[arg(long)]
    seed: Option<u64>,
    /// Score with the simplified partial matching (whole shape and each parent's parts)
    /// instead of the reverse beam search.
    #[arg(long)]
    simplified: bool,
    /// Remove offspring whose whole shape obstructs a functional space of one of their
    /// categories (a board across a seat, a box in a drawer) before they are scored; the
    /// counts report them as `obstructed`. Fixed when the run is created.
    #[arg(long)]
    space_filter: bool,
    /// Keep offspring that pass the paper's validity filters alone (intersecting, detached,
    /// severed, loose, unstable), without the tests `fame check` runs (a part that cannot do
    /// its job where it sits, parts through each other, perched groups, floating pieces, a
    /// lost functional core, doubled seats). Fixed when the run is created.
    #[arg(long)]
    paper_filters: bool,
    /// Rank by multi-functionality instead of plausibility (the same as `--ranking
    /// multi-functionality`).
    #[arg(long, conflicts_with = "ranking")]
    multi_functionality: bool,
    /// How offspring are ranked (default plausibility; with `--resume`, it changes from the
    /// next generation on).
    #[arg(long, value_enum, value_name = "RANKING")]
    ranking: Option<RankingArg>,
    /// Score every offspring with every category model of the knowledge base, not only
    /// the run's categories (those of the initial population), to find functionality
    /// nobody expected. Plausibility stays the best score of the offspring's own categories.
    #[arg(long)]
    all_categories: bool,
    /// At most this many crossovers per generation, an evenly spaced selection when a
    /// generation has more (default 4096, a safety limit; with `--resume`, it changes from
    /// the next generation on).
    #[arg(long, value_name = "N")]
    max_offspring: Option<usize>,
    /// The knowledge base (default: the one built into fame-func, trained on the shipped
    /// library).
    #[arg(long, value_name = "MODEL")]
    model: Option<PathBuf>,
    /// Do not write the gallery.
    #[arg(long)]
    no_gallery: bool,
    /// With `--resume` and `--shard K`: split the run's next generation into this many
    /// shards of its crossovers, run shard K only and write its fragment to
    /// `RUN/shards/gen-NNN/KKK-of-NNN.json`, leaving `run.json` as it is; `fame merge RUN`
    /// then makes the generation from all the fragments, byte-identical to one process. For
    /// another engine (Slurm, a shell loop): shards can run anywhere that sees the run.
    #[arg(long, value_name = "N")]
    shards: Option<usize>,
    /// The shard to run (0 to N-1), with `--shards N`.
    #[arg(long, value_name = "K")]
    shard: Option<usize>,
}

/// `--ranking`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum RankingArg {
    /// By functional plausibility: the whole shape judged, the probability that a person
    /// would keep it.
    Plausibility,
    /// By the number of categories an offspring serves (whose parts work in place).
    MultiFunctionality,
    /// By the paper's plausibility: the best part subset's normalised score, maximised over
    /// categories.
    Paper,
}

impl EvolveArgs {
    /// The ranking the flags ask for, if any.
    fn ranking(&self) -> Option<RankingName> {
        if self.multi_functionality {
            return Some(RankingName::MultiFunctionality);
        }
        self.ranking.map(|r| match r {
            RankingArg::Plausibility => RankingName::Plausibility,
            RankingArg::MultiFunctionality => RankingName::MultiFunctionality,
            RankingArg::Paper => RankingName::Paper,
        })
    }

    /// The labels of `--labels` (empty names, as in `--labels ""`, are dropped), if given.
    fn user_labels(&self) -> anyhow::Result<Option<BTreeSet<Label>>> {
        let Some(names) = &self.labels else {
            return Ok(None);
        };
        names
            .iter()
            .filter(|l| !l.trim().is_empty())
            .map(|l| Label::try_new(l.trim()).map_err(|e| anyhow::anyhow!("--labels: {e}")))
            .collect::<anyhow::Result<_>>()
            .map(Some)
    }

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
            labels: None,
            generations: Some(generations),
            parents: "auto".to_owned(),
            keep: Some(4),
            seed: Some(seed),
            simplified: false,
            space_filter: false,
            paper_filters: false,
            multi_functionality: false,
            ranking: None,
            all_categories: false,
            max_offspring: Some(max_offspring),
            model: None,
            no_gallery: false,
            shards: None,
            shard: None,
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
    let spinner = crate::progress::spinner(&format!("training on {} shapes", shapes.len()), json);
    let params = TrainParams {
        min_shapes: args.min_shapes,
        ..TrainParams::default()
    };
    let trained = KnowledgeBase::train(&shapes, &params);
    spinner.finish_and_clear();
    let (mut kb, report) = trained?;
    if let Some(dir) = &args.judged {
        let judged: Vec<(Shape, f64)> = fame_func::judged::read(dir)?
            .into_iter()
            .filter(|j| j.split == fame_func::judged::Split::Tune)
            .map(|j| fame_func::load(&j.path).map(|s| (s, j.human())))
            .collect::<Result<_, _>>()?;
        let spinner = crate::progress::spinner(
            &format!("calibrating on {} judged shapes", judged.len()),
            json,
        );
        let options = fame_func::whole::CalibrationOptions {
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
            ..Default::default()
        };
        let calibration = fame_func::whole::fit_calibration(&kb, &shapes, &judged, &options);
        spinner.finish_and_clear();
        kb.calibration = calibration?;
        if kb.calibration.is_none() {
            return Err(anyhow::anyhow!(
                "{}: the judged shapes give no plausible and implausible shapes to calibrate on",
                dir.display()
            )
            .into());
        }
    }
    if let Some(dir) = args.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("{}: cannot create", dir.display()))?;
    }
    kb.save(&args.out)?;
    if json {
        crate::print_json(&report)?;
    } else {
        println!(
            "{:<16} {:>5} {:>5} {:>12} {:>12} {:>14}",
            "category", "in", "out", "AUC learned", "AUC uniform", "AUC predicted"
        );
        for r in &report {
            println!(
                "{:<16} {:>5} {:>5} {:>12.3} {:>12.3} {:>14}",
                r.category,
                r.n_in,
                r.n_out,
                r.auc_learned,
                r.auc_uniform,
                r.auc_predicted
                    .map_or("-".to_string(), |a| format!("{a:.3}"))
            );
        }
        let mut counts: std::collections::BTreeMap<&str, usize> = std::collections::BTreeMap::new();
        for shape in &shapes {
            if let Some(category) = shape.categories.first() {
                *counts.entry(category.as_str()).or_default() += 1;
            }
        }
        let few: Vec<String> = counts
            .iter()
            .filter(|(_, n)| **n < args.min_shapes)
            .map(|(c, n)| format!("{c} ({n})"))
            .collect();
        if !few.is_empty() {
            println!(
                "no model for categories with fewer than {} shapes: {}",
                args.min_shapes,
                few.join(", ")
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

/// The knowledge base `--model` names, else the one built into fame-func
/// ([`KnowledgeBase::default_model`]), with how messages name it.
pub(crate) fn knowledge_base(model: Option<&Path>) -> anyhow::Result<(KnowledgeBase, String)> {
    Ok(match model {
        Some(path) => (KnowledgeBase::load(path)?, path.display().to_string()),
        None => (
            KnowledgeBase::default_model()?,
            "the built-in knowledge base".to_owned(),
        ),
    })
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

/// A gallery selection file (`fame-selection/1`): the ranks picked in one generation.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Selection {
    /// The run directory's name, when given (a check, not a path).
    pub(crate) run: Option<String>,
    /// The generation the picks come from (0 = the initial population).
    pub(crate) generation: usize,
    /// The picked ranks.
    pub(crate) selected: Vec<usize>,
    /// The labels every offspring of the next generation must carry, when the selection
    /// sets them (the gallery's constraint chips); `None` keeps the run's.
    pub(crate) labels: Option<BTreeSet<Label>>,
}

impl Selection {
    /// Parses a selection from JSON text; `source` names it in errors.
    pub(crate) fn parse(text: &str, source: &str) -> anyhow::Result<Selection> {
        let value: serde_json::Value =
            serde_json::from_str(text).with_context(|| format!("{source}: not valid JSON"))?;
        if value.get("format").and_then(|f| f.as_str()) != Some("fame-selection/1") {
            bail!("{source}: format: expected \"fame-selection/1\"");
        }
        let run = match value.get("run") {
            None | Some(serde_json::Value::Null) => None,
            Some(serde_json::Value::String(name)) => Some(name.clone()),
            Some(_) => bail!("{source}: run: not a string"),
        };
        let Some(generation) = value.get("generation").and_then(|g| g.as_u64()) else {
            bail!("{source}: generation: missing, or not a generation number");
        };
        let Some(selected) = value.get("selected").and_then(|s| s.as_array()) else {
            bail!("{source}: selected: missing, or not a list of ranks");
        };
        let selected = selected
            .iter()
            .enumerate()
            .map(|(i, v)| {
                v.as_u64()
                    .map(|r| r as usize)
                    .with_context(|| format!("{source}: selected[{i}]: not a rank"))
            })
            .collect::<anyhow::Result<Vec<usize>>>()?;
        let labels = match value.get("labels") {
            None | Some(serde_json::Value::Null) => None,
            Some(serde_json::Value::Array(names)) => Some(
                names
                    .iter()
                    .enumerate()
                    .map(|(i, v)| {
                        let name = v
                            .as_str()
                            .with_context(|| format!("{source}: labels[{i}]: not a string"))?;
                        Label::try_new(name)
                            .map_err(|e| anyhow::anyhow!("{source}: labels[{i}]: {e}"))
                    })
                    .collect::<anyhow::Result<BTreeSet<Label>>>()?,
            ),
            Some(_) => bail!("{source}: labels: not a list of labels"),
        };
        Ok(Selection {
            run,
            generation: generation as usize,
            selected,
            labels,
        })
    }

    /// Reads a selection file.
    pub(crate) fn read(path: &Path) -> anyhow::Result<Selection> {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("{}: cannot read", path.display()))?;
        Selection::parse(&text, &path.display().to_string())
    }

    /// Makes the picks the parents of the run's next generation: they must come from its
    /// newest generation.
    pub(crate) fn apply(&self, run: &mut Run, source: &str) -> anyhow::Result<()> {
        let newest = run.record().generations.len();
        if self.generation != newest {
            bail!(
                "{source}: generation: the picks come from generation {}, but the run's newest generation is {newest}; pick parents there",
                self.generation
            );
        }
        run.select_parents(&self.selected)
            .with_context(|| format!("{source}: selected"))?;
        Ok(())
    }
}

/// What `fame evolve --json` prints: one line per generation evolved by this command.
#[derive(serde::Serialize, Debug)]
struct EvolveSummary {
    run: PathBuf,
    gallery: Option<PathBuf>,
    seconds: f64,
    generations: Vec<GenerationSummary>,
}

/// One evolved generation in [`EvolveSummary`].
#[derive(serde::Serialize, Debug)]
pub(crate) struct GenerationSummary {
    pub(crate) index: usize,
    pub(crate) crossovers: usize,
    pub(crate) valid: usize,
    pub(crate) kept_after_diversity: usize,
    pub(crate) offspring: usize,
    pub(crate) best: Option<BestSummary>,
    pub(crate) selected: Vec<usize>,
}

/// The best offspring of a generation.
#[derive(serde::Serialize, Debug)]
pub(crate) struct BestSummary {
    name: String,
    file: String,
    plausibility: f32,
    multi_functionality: u32,
}

/// Runs `fame evolve` (also the engine of `fame demo`). Returns the run directory.
pub(crate) fn evolve(args: &EvolveArgs, data: &DataDir, json: bool) -> CliResult<PathBuf> {
    let selection = match args.parents.as_str() {
        "auto" => None,
        file => Some(Selection::read(Path::new(file))?),
    };
    let (kb, _) = knowledge_base(args.model.as_deref())?;
    match (args.shards, args.shard, &args.resume) {
        (Some(shards), Some(shard), Some(dir)) => {
            refuse_settings_with_shards(args)?;
            return crate::shards::run_one(dir, shards, shard, &kb, json).map(|()| dir.clone());
        }
        (None, None, _) => {}
        (Some(_), None, _) => {
            return Err(anyhow::anyhow!("--shards: give the shard to run with --shard K").into());
        }
        (None, Some(_), _) => {
            return Err(
                anyhow::anyhow!("--shard: give the number of shards with --shards N").into(),
            );
        }
        (Some(_), Some(_), None) => {
            return Err(anyhow::anyhow!(
                "--shards: shards run the next generation of an existing run (--resume RUN); create it first, for example with --generations 0"
            )
            .into());
        }
    }
    let started = Instant::now();
    let mut run = match &args.resume {
        Some(dir) => {
            let mut run = Run::open(dir)?;
            check_resume_flags(args, &run, dir)?;
            let have = run.record().generations.len();
            let target = args.generations.unwrap_or(if run.is_complete() {
                have + 1
            } else {
                run.record().config.generations
            });
            if let Some(selection) = &selection {
                selection.apply(&mut run, &args.parents)?;
                // Picks ask for a next generation.
                run.extend_to(target.max(have + 1));
            } else {
                run.extend_to(target);
            }
            apply_settings(args, selection.as_ref(), &mut run, dir)?;
            run
        }
        None => {
            let out = args.out.clone().context("--out is required")?;
            let mut parents = population(args, data)?;
            if let Some(selection) = &selection {
                if selection.generation != 0 {
                    return Err(anyhow::anyhow!(
                        "{}: generation: a new run picks from its population (generation 0), not generation {}; use --resume RUN",
                        args.parents,
                        selection.generation
                    )
                    .into());
                }
                let mut picked = Vec::new();
                for &rank in &selection.selected {
                    let Some(shape) = parents.get(rank) else {
                        return Err(anyhow::anyhow!(
                            "{}: selected: rank {rank} is not in the population ({} shapes)",
                            args.parents,
                            parents.len()
                        )
                        .into());
                    };
                    picked.push(shape.clone());
                }
                parents = picked;
            }
            let user_labels: BTreeSet<Label> = match args.user_labels()? {
                Some(labels) => labels,
                None => selection
                    .as_ref()
                    .and_then(|s| s.labels.clone())
                    .unwrap_or_default(),
            };
            let present: BTreeSet<Label> = parents.iter().flat_map(|p| p.labels()).collect();
            if let Some(absent) = user_labels.iter().find(|l| !present.contains(*l)) {
                return Err(anyhow::anyhow!(
                    "--labels: no shape of the population has a part labelled {absent:?}; choose from {:?}",
                    present.iter().map(|l| l.as_str()).collect::<Vec<_>>()
                )
                .into());
            }
            let config = RunConfig {
                seed: args.seed.unwrap_or(0),
                generations: args.generations.unwrap_or(3),
                user_labels,
                ranking: args.ranking().unwrap_or(RankingName::Plausibility),
                max_offspring: args.max_offspring.unwrap_or(DEFAULT_MAX_OFFSPRING),
                simplified: args.simplified,
                keep: args.keep.unwrap_or(4),
                categories: fame_evolve::population_categories(&parents),
                all_categories: args.all_categories,
                space_filter: args.space_filter,
                paper_filters: args.paper_filters,
            };
            Run::create(&out, &parents, config)?
        }
    };
    let options = StepOptions::of(&run);
    let mut summaries = Vec::new();
    while !run.is_complete() {
        let summary = step(&mut run, &kb, &options, json, &Control::new())?;
        summaries.push(summary);
    }
    let dir = run.dir().to_path_buf();
    let gallery = if args.no_gallery {
        None
    } else {
        Some(
            crate::gallery::write_gallery(&dir, &crate::render::View::default(), false, json, &kb)?
                .index,
        )
    };
    if json {
        let summary = EvolveSummary {
            run: dir.clone(),
            gallery,
            seconds: started.elapsed().as_secs_f64(),
            generations: summaries,
        };
        crate::print_json(&summary)?;
    } else {
        println!(
            "{} generations evolved in {:.1} s; the run has {}; run in {}{}",
            summaries.len(),
            started.elapsed().as_secs_f64(),
            run.record().generations.len(),
            dir.display(),
            gallery.map_or(String::new(), |g| format!(", gallery: {}", g.display()))
        );
    }
    Ok(dir)
}

/// How [`step`] picks a generation's parents and reports it (the fitness comes from the
/// run's configuration, [`FunctionalFitness::for_run`]).
#[derive(Clone, Debug)]
pub(crate) struct StepOptions {
    /// How many offspring become the next parents.
    pub(crate) keep: usize,
    /// Remove offspring with an obstructed functional space before scoring.
    pub(crate) space_filter: bool,
    /// Only the paper's validity filters (no `fame check` tests).
    pub(crate) paper_filters: bool,
}

impl StepOptions {
    /// The options recorded in the run's `run.json`, so every generation of a run, resumed or
    /// served, is made the same way.
    pub(crate) fn of(run: &Run) -> Self {
        let config = &run.record().config;
        StepOptions {
            keep: config.keep,
            space_filter: config.space_filter,
            paper_filters: config.paper_filters,
        }
    }
}

/// The crossover cap of a new run when `--max-offspring` is not given: a safety limit that a
/// normal run does not reach (mixed4's generations have 232 and 372 crossovers), the same as
/// `EvolveConfig::default()`.
pub(crate) const DEFAULT_MAX_OFFSPRING: usize = fame_evolve::EvolveConfig::DEFAULT_MAX_OFFSPRING;

/// A resume changes the settings of the next generation on that the flags (or the
/// selection file's labels) give: labels, crossover cap, ranking, `--keep`. `--labels` wins
/// over the selection's labels.
fn apply_settings(
    args: &EvolveArgs,
    selection: Option<&Selection>,
    run: &mut Run,
    dir: &Path,
) -> CliResult<()> {
    let mut settings = run.record().config.settings();
    let before = settings.clone();
    if let Some(labels) = args
        .user_labels()?
        .or_else(|| selection.and_then(|s| s.labels.clone()))
    {
        settings.user_labels = labels;
    }
    if let Some(cap) = args.max_offspring {
        settings.max_offspring = cap;
    }
    if let Some(ranking) = args.ranking() {
        settings.ranking = ranking;
    }
    if let Some(keep) = args.keep {
        settings.keep = keep;
    }
    if settings == before {
        return Ok(());
    }
    let index = run.record().generations.len() + 1;
    run.set_settings(settings).map_err(|e| {
        anyhow::anyhow!(
            "{}: generation {index}: {}",
            dir.join("run.json").display(),
            e
        )
    })?;
    Ok(())
}

/// A shard leaves `run.json` alone, so every shard and the merge see the same generation:
/// flags that would change its settings are refused (resume without `--shards` to change
/// them first).
fn refuse_settings_with_shards(args: &EvolveArgs) -> CliResult<()> {
    let given = [
        ("--labels", args.labels.is_some()),
        ("--generations", args.generations.is_some()),
        ("--parents", args.parents != "auto"),
        ("--keep", args.keep.is_some()),
        ("--seed", args.seed.is_some()),
        ("--simplified", args.simplified),
        ("--space-filter", args.space_filter),
        ("--paper-filters", args.paper_filters),
        ("--multi-functionality", args.multi_functionality),
        ("--ranking", args.ranking.is_some()),
        ("--all-categories", args.all_categories),
        ("--max-offspring", args.max_offspring.is_some()),
    ];
    if let Some((flag, _)) = given.iter().find(|(_, set)| *set) {
        return Err(anyhow::anyhow!(
            "{flag}: a shard runs the next generation as run.json sets it, and writes nothing there; change settings with a resume without --shards first"
        )
        .into());
    }
    Ok(())
}

/// A resume continues the run as it was created in what holds for the whole run (seed,
/// matching, categories): flags that differ from what `run.json` records are refused.
fn check_resume_flags(args: &EvolveArgs, run: &Run, dir: &Path) -> CliResult<()> {
    let config = &run.record().config;
    let file = dir.join("run.json");
    if let Some(seed) = args.seed.filter(|&s| s != config.seed) {
        return Err(anyhow::anyhow!(
            "--seed: {} has seed {}, not {seed}; a run keeps its seed (drop --seed)",
            file.display(),
            config.seed
        )
        .into());
    }
    if args.simplified && !config.simplified {
        return Err(anyhow::anyhow!(
            "--simplified: {} was created with the reverse beam search; a resume continues with the run's own matching (drop --simplified)",
            file.display()
        )
        .into());
    }
    if args.space_filter && !config.space_filter {
        return Err(anyhow::anyhow!(
            "--space-filter: {} was created without it; a resume continues as the run began (drop --space-filter)",
            file.display()
        )
        .into());
    }
    if args.paper_filters && !config.paper_filters {
        return Err(anyhow::anyhow!(
            "--paper-filters: {} was created with every test of fame check; a resume continues as the run began (drop --paper-filters)",
            file.display()
        )
        .into());
    }
    if args.all_categories && !config.all_categories {
        return Err(anyhow::anyhow!(
            "--all-categories: {} scores offspring with the run's categories; a resume continues as the run began",
            file.display()
        )
        .into());
    }
    Ok(())
}

/// Evolves the run's next generation with the knowledge base's functional fitness and the
/// LFD diversity; the best `keep` become the next parents. Prints a line unless `json`.
pub(crate) fn step(
    run: &mut Run,
    kb: &KnowledgeBase,
    options: &StepOptions,
    json: bool,
    control: &Control,
) -> CliResult<GenerationSummary> {
    let fitness = FunctionalFitness::for_run(kb, &run.record().config);
    let diversity = LfdDiversity::default();
    let index = run.record().generations.len() + 1;
    let spinner = crate::progress::spinner(
        &format!("generation {index}: crossing, filtering, scoring"),
        json,
    );
    let finished = AtomicBool::new(false);
    let outcome = std::thread::scope(|scope| {
        if !spinner.is_hidden() {
            // The spinner says how far the generation is.
            scope.spawn(|| {
                while !finished.load(Ordering::SeqCst) {
                    spinner.set_message(format!(
                        "generation {index}: {}",
                        describe_progress(&control.progress())
                    ));
                    std::thread::sleep(std::time::Duration::from_millis(150));
                }
            });
        }
        let outcome = run.step_with(&fitness, &diversity, &mut TopK(options.keep), control);
        finished.store(true, Ordering::SeqCst);
        outcome
    });
    spinner.finish_and_clear();
    let Some(generation) = outcome? else {
        return Err(CliError::Internal(anyhow::anyhow!(
            "the run is complete; nothing to evolve"
        )));
    };
    Ok(report(generation, options, json))
}

/// Prints a recorded generation's line and best five (unless `json`) and sums it up.
pub(crate) fn report(
    generation: &fame_evolve::run::GenerationRecord,
    options: &StepOptions,
    json: bool,
) -> GenerationSummary {
    let c = &generation.counts.crossovers;
    if !json {
        println!(
            "generation {}: {} crossovers{}, {} made; removed: {} intersecting, {} detached, {} severed, {} loose, {} unstable, {}{}{} missing a label, {} duplicates, {} failed; {} valid, {} kept after diversity",
            generation.index,
            c.candidates,
            if c.capped { " (capped)" } else { "" },
            c.generated,
            c.intersecting,
            c.disconnected,
            c.severed,
            c.loose,
            c.unstable,
            if options.paper_filters {
                String::new()
            } else {
                format!(
                    "{} floating, {} dead part, {} no key part, {} perched, {} through each other, {} doubled, ",
                    c.unrooted,
                    c.dead_part,
                    c.no_key_part,
                    c.perched,
                    c.interpenetrating,
                    c.clutter
                )
            },
            if options.space_filter {
                format!("{} obstructed, ", c.obstructed)
            } else {
                String::new()
            },
            c.missing_label,
            c.duplicate,
            c.failed,
            c.kept,
            generation.counts.kept_after_diversity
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
    GenerationSummary {
        index: generation.index,
        crossovers: c.candidates,
        valid: c.kept,
        kept_after_diversity: generation.counts.kept_after_diversity,
        offspring: generation.offspring.len(),
        best: generation.offspring.first().map(|o| BestSummary {
            name: o.name.clone(),
            file: o.file.clone(),
            plausibility: o.plausibility,
            multi_functionality: o.multi_functionality,
        }),
        selected: generation.selected.clone(),
    }
}

/// One line for a generation's progress: `crossovers 512/1030`, `scoring 40/209`.
pub(crate) fn describe_progress(progress: &Progress) -> String {
    match progress.stage {
        Stage::Crossovers => format!("crossovers {}/{}", progress.done, progress.total),
        Stage::Scoring => format!("scoring {}/{}", progress.done, progress.total),
        Stage::Done => "writing".to_owned(),
        _ => "planning".to_owned(),
    }
}
