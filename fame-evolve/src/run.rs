//! Persistent runs: a run directory that holds every generation as it completes, the
//! lineage and scores of every offspring, and enough state to resume an interrupted run.
//!
//! Layout (documented for users in `docs/formats.md`):
//!
//! - `run.json` — the configuration, the seed, the initial population and, per completed
//!   generation, the filter counts, every kept offspring (file, lineage, scores) and the
//!   indices selected as the next parents;
//! - `gen-000/<name>.glb` — the initial population;
//! - `gen-NNN/<rank>.glb` — generation NNN's offspring, best first, and
//!   `gen-NNN/scores.csv`.
//!
//! Every file is written to a temporary name and renamed into place, and `run.json` is
//! written last: a generation exists once `run.json` lists it. A run killed in the middle of a
//! generation resumes by computing that generation again, which gives the same bytes (the
//! generation's seed is derived from the run's seed and its index), so nothing is lost or
//! duplicated.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use fame_geom::{Label, PlacementMode, Shape, io};
use serde::{Deserialize, Serialize};

use crate::control::Control;
use crate::crossover::{CrossoverCounts, Lineage, Operation, Step};
use crate::error::{EvolveError, Result};
use crate::generation::{
    CompactGeneration, EvolveConfig, Ranking, Recipe, evolve_compact_with, map_in_order,
};
use crate::shard::{Fragment, Shard};
use crate::traits::{Diversity, Fitness, ParentSelector};

mod shards;
pub use shards::{WrittenShard, fragment_file_name, fragment_folder};

/// The format tag of `run.json`.
pub const RUN_FORMAT: &str = "fame-run/1";

/// What a run is asked to do. [`RunConfig::user_labels`], [`RunConfig::max_offspring`],
/// [`RunConfig::ranking`] and [`RunConfig::keep`] are the settings of the *next* generation:
/// they may change between generations ([`Run::set_settings`]), and each generation records
/// the ones it was made with ([`GenerationRecord::settings`]). The others hold for the whole
/// run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunConfig {
    /// The run's seed: every generation's randomness derives from it.
    pub seed: u64,
    /// How many generations to evolve.
    pub generations: usize,
    /// The labels every offspring must carry.
    pub user_labels: BTreeSet<Label>,
    /// Ranking.
    pub ranking: RankingName,
    /// The cap on crossovers per generation.
    pub max_offspring: usize,
    /// Whether offspring are scored by the simplified partial matching instead of the reverse
    /// beam search (the CLI's `--simplified`). Recorded so that a resume scores as the run
    /// began; `false` in files written before it was recorded.
    #[serde(default)]
    pub simplified: bool,
    /// How many best-ranked offspring become the next parents when no picks are given (the
    /// CLI's `--keep`); 4 in files written before it was recorded.
    #[serde(default = "default_keep")]
    pub keep: usize,
    /// The run's categories: those of the initial population. Every offspring is scored by
    /// their models (multi-functionality counts over them; plausibility is the best of the
    /// offspring's own). Empty in files written before it was recorded: offspring are then
    /// scored by their own categories only.
    #[serde(default)]
    pub categories: Vec<fame_geom::Category>,
    /// Whether offspring are scored by every model of the knowledge base instead (the CLI's
    /// `--all-categories`).
    #[serde(default)]
    pub all_categories: bool,
    /// Whether offspring with an obstructed functional space are removed before scoring
    /// (the CLI's `--space-filter`, [`crate::FunctionalFitness::space_filter`]).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub space_filter: bool,
    /// Whether offspring pass only the paper's validity filters
    /// ([`ValidityParams::paper`](crate::ValidityParams::paper), the CLI's
    /// `--paper-filters`) instead of also every test of [`fame_func::check`]. `true` in files
    /// written before the tests were recorded, so that such a run resumes as it began.
    #[serde(default = "default_paper_filters")]
    pub paper_filters: bool,
}

/// [`RunConfig::keep`] of a `run.json` that does not record it.
fn default_keep() -> usize {
    4
}

/// [`RunConfig::paper_filters`] of a `run.json` that does not record it.
fn default_paper_filters() -> bool {
    true
}

/// [`Ranking`] as it is written in `run.json`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RankingName {
    /// [`Ranking::Plausibility`].
    Plausibility,
    /// [`Ranking::MultiFunctionality`].
    MultiFunctionality,
    /// [`Ranking::Paper`].
    Paper,
}

/// The settings that may change from one generation to the next (the paper's designer adds
/// `storage` and `rolling` at generation 3): the part of [`RunConfig`] that
/// [`Run::set_settings`] replaces, as each [`GenerationRecord`] records it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct GenerationSettings {
    /// The labels every offspring must carry.
    pub user_labels: BTreeSet<Label>,
    /// The cap on crossovers.
    pub max_offspring: usize,
    /// Ranking.
    pub ranking: RankingName,
    /// How many best-ranked offspring the automatic parent selection keeps.
    pub keep: usize,
}

impl RunConfig {
    /// The settings the next generation will be made with.
    pub fn settings(&self) -> GenerationSettings {
        GenerationSettings {
            user_labels: self.user_labels.clone(),
            max_offspring: self.max_offspring,
            ranking: self.ranking,
            keep: self.keep,
        }
    }

    fn apply(&mut self, settings: GenerationSettings) {
        self.user_labels = settings.user_labels;
        self.max_offspring = settings.max_offspring;
        self.ranking = settings.ranking;
        self.keep = settings.keep;
    }

    /// The generation settings this run uses (geometric parameters at their defaults).
    pub fn evolve_config(&self) -> EvolveConfig {
        EvolveConfig {
            user_labels: self.user_labels.clone(),
            max_offspring: self.max_offspring,
            ranking: match self.ranking {
                RankingName::Plausibility => Ranking::Plausibility,
                RankingName::MultiFunctionality => Ranking::MultiFunctionality,
                RankingName::Paper => Ranking::Paper,
            },
            validity: if self.paper_filters {
                crate::ValidityParams::paper()
            } else {
                crate::ValidityParams::default()
            },
            ..EvolveConfig::default()
        }
    }
}

/// One offspring as `run.json` records it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OffspringRecord {
    /// The file, relative to the run directory.
    pub file: String,
    /// The offspring's name.
    pub name: String,
    /// The parent that received the group.
    pub target: String,
    /// The parent that gave it.
    pub donor: String,
    /// `exchange`, `insertion` or `insertion-as-exchange`.
    pub operation: String,
    /// Names of the target's parts removed.
    pub removed: Vec<String>,
    /// Names of the donor's parts that came in.
    pub incoming: Vec<String>,
    /// `refined`, `initial`, or `null` for a plain insertion.
    pub placement: Option<String>,
    /// The plausibility score (the whole-shape judgement: the probability that a person
    /// would keep it).
    pub plausibility: f32,
    /// The paper's plausibility, when it differs from [`Self::plausibility`]
    /// ([`crate::Scores::paper_plausibility`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper_plausibility: Option<f32>,
    /// The multi-functionality score.
    pub multi_functionality: u32,
    /// The normalised score per category.
    pub per_category: Vec<(String, f32)>,
    /// Why it ranks where it does: the tests in place and every part's place
    /// ([`crate::Explanation`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub explanation: Option<crate::Explanation>,
    /// Further insertions for labels still missing after the first operation, in order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub further: Vec<StepRecord>,
    /// Whether the offspring breaks a symmetry group (structure breaking).
    #[serde(default)]
    pub breaks_symmetry: bool,
    /// Ids, in the offspring's file, of the parts that came from a donor (the first
    /// operation's and the further insertions'; [`crate::Lineage::incoming_ids`]); every other
    /// part is the receiving parent's. Empty in runs written before they were recorded.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub incoming_ids: Vec<u32>,
}

/// A further insertion ([`crate::Step`]) as `run.json` records it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepRecord {
    /// The parent the group came from.
    pub donor: String,
    /// `insertion` or `insertion-as-exchange`.
    pub operation: String,
    /// Names of the parts removed.
    pub removed: Vec<String>,
    /// Names of the donor's parts that came in.
    pub incoming: Vec<String>,
    /// `refined`, `initial`, or `null` for a plain insertion.
    pub placement: Option<String>,
}

fn placement_name(mode: Option<PlacementMode>) -> Option<String> {
    mode.map(|m| match m {
        PlacementMode::Refined => "refined".to_owned(),
        PlacementMode::Initial => "initial".to_owned(),
    })
}

/// How many offspring [`Run::step`] makes again at once to write them: enough to keep every
/// thread busy, few enough that their shapes take little memory.
const WRITE_BATCH: usize = 32;

/// The record of the offspring `recipe` of `rank`, written to `file` as `name`; appends its
/// line of `scores.csv` to `csv`.
fn offspring_record(
    rank: usize,
    recipe: &Recipe,
    file: String,
    name: String,
    csv: &mut String,
) -> OffspringRecord {
    let lineage = &recipe.lineage;
    csv.push_str(&format!(
        "{rank},{name},{},{},{},{},{}\n",
        recipe.scores.plausibility,
        recipe.scores.multi_functionality,
        lineage.operation.as_str(),
        lineage.target,
        lineage.donor
    ));
    OffspringRecord {
        file,
        name,
        target: lineage.target.clone(),
        donor: lineage.donor.clone(),
        operation: lineage.operation.as_str().to_owned(),
        removed: lineage.removed.clone(),
        incoming: lineage.incoming.clone(),
        incoming_ids: lineage.incoming_ids.iter().map(|id| id.0).collect(),
        placement: placement_name(lineage.placement),
        plausibility: recipe.scores.plausibility,
        paper_plausibility: recipe.scores.paper_plausibility,
        explanation: recipe.scores.explanation.clone(),
        multi_functionality: recipe.scores.multi_functionality,
        per_category: recipe
            .scores
            .per_category
            .iter()
            .map(|(c, s)| (c.to_string(), *s))
            .collect(),
        further: lineage
            .further
            .iter()
            .map(|step| StepRecord {
                donor: step.donor.clone(),
                operation: step.operation.as_str().to_owned(),
                removed: step.removed.clone(),
                incoming: step.incoming.clone(),
                placement: placement_name(step.placement),
            })
            .collect(),
        breaks_symmetry: lineage.breaks_symmetry,
    }
}

fn parse_operation(name: &str, field: &str) -> Result<Operation> {
    Operation::parse(name).ok_or_else(|| EvolveError::Invalid {
        message: format!("{field}: unknown operation {name:?}"),
    })
}

fn parse_placement(name: Option<&str>, field: &str) -> Result<Option<PlacementMode>> {
    match name {
        None => Ok(None),
        Some("refined") => Ok(Some(PlacementMode::Refined)),
        Some("initial") => Ok(Some(PlacementMode::Initial)),
        Some(other) => Err(EvolveError::Invalid {
            message: format!("{field}: unknown placement {other:?}"),
        }),
    }
}

impl OffspringRecord {
    /// The recorded lineage, for [`crate::replay`] (the ids of the incoming parts are not
    /// recorded: replay recomputes them). Errors name the field of `run.json` that is bad.
    pub fn lineage(&self) -> Result<Lineage> {
        let field = |f: &str| format!("offspring {}: {f}", self.name);
        Ok(Lineage {
            target: self.target.clone(),
            donor: self.donor.clone(),
            operation: parse_operation(&self.operation, &field("operation"))?,
            removed: self.removed.clone(),
            incoming: self.incoming.clone(),
            incoming_ids: Vec::new(),
            placement: parse_placement(self.placement.as_deref(), &field("placement"))?,
            further: self
                .further
                .iter()
                .enumerate()
                .map(|(k, step)| {
                    Ok(Step {
                        donor: step.donor.clone(),
                        operation: parse_operation(
                            &step.operation,
                            &field(&format!("further[{k}].operation")),
                        )?,
                        removed: step.removed.clone(),
                        incoming: step.incoming.clone(),
                        placement: parse_placement(
                            step.placement.as_deref(),
                            &field(&format!("further[{k}].placement")),
                        )?,
                    })
                })
                .collect::<Result<_>>()?,
            breaks_symmetry: self.breaks_symmetry,
        })
    }
}

/// A generation's counts as `run.json` records them: the crossover and filter counts, and
/// how many offspring diversity selection kept.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct CountsRecord {
    /// Crossovers made and what each filter removed.
    #[serde(flatten)]
    pub crossovers: CrossoverCounts,
    /// Kept by diversity selection.
    pub kept_after_diversity: usize,
}

/// One completed generation in `run.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenerationRecord {
    /// The generation's index (1 for the first offspring generation).
    pub index: usize,
    /// Filter counts.
    pub counts: CountsRecord,
    /// The offspring, best first.
    pub offspring: Vec<OffspringRecord>,
    /// Indices into `offspring` of the next generation's parents.
    pub selected: Vec<usize>,
    /// The settings the generation was made with (`None` in files written before they were
    /// recorded: the run's configuration then holds them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub settings: Option<GenerationSettings>,
    /// The crossovers a filter removed, with why ([`crate::CompactGeneration::rejected`];
    /// [`Run::rejected_offspring`] makes one again). Empty in files written before they were
    /// recorded.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub rejected: Vec<crate::RejectedCrossover>,
}

/// The content of `run.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// [`RUN_FORMAT`].
    pub format: String,
    /// The configuration.
    pub config: RunConfig,
    /// Files of the initial population, relative to the run directory.
    pub initial: Vec<String>,
    /// The completed generations, in order.
    pub generations: Vec<GenerationRecord>,
}

/// A run directory.
#[derive(Debug)]
pub struct Run {
    dir: PathBuf,
    record: RunRecord,
}

/// What the next generation of a run is made from.
struct NextGeneration {
    index: usize,
    parents: Vec<Shape>,
    config: EvolveConfig,
    seed: u64,
}

fn io_error(path: &Path, error: std::io::Error) -> EvolveError {
    EvolveError::Geom(fame_geom::GeomError::io(path, error))
}

/// The seed of generation `index` of a run seeded `seed` ([`fame_geom::seed::derive`]).
pub fn generation_seed(seed: u64, index: usize) -> u64 {
    fame_geom::seed::derive(seed, index as u64)
}

/// A name safe as a file name: letters, digits, `_` and `-`; others become `_`.
fn file_safe(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

impl Run {
    /// Creates a run in `dir` (which must not exist, or be empty) with the initial
    /// population `parents`.
    pub fn create(dir: &Path, parents: &[Shape], config: RunConfig) -> Result<Run> {
        if parents.len() < 2 {
            return Err(EvolveError::Invalid {
                message: format!("a run needs at least two parents, got {}", parents.len()),
            });
        }
        if dir.exists() && !Self::is_interrupted_create(dir, parents)? {
            let mut entries = std::fs::read_dir(dir).map_err(|e| io_error(dir, e))?;
            if entries.next().is_some() {
                return Err(EvolveError::Invalid {
                    message: format!(
                        "{}: exists and is not empty; resume it or choose another folder",
                        dir.display()
                    ),
                });
            }
        }
        let gen0 = dir.join("gen-000");
        std::fs::create_dir_all(&gen0).map_err(|e| io_error(&gen0, e))?;
        let mut initial = Vec::new();
        let mut names = BTreeSet::new();
        for parent in parents {
            if !names.insert(parent.name.clone()) {
                return Err(EvolveError::Invalid {
                    message: format!("two parents are named {:?}", parent.name),
                });
            }
            let file = format!("gen-000/{}.glb", file_safe(&parent.name));
            io::write_glb(parent, &dir.join(&file))?;
            initial.push(file);
        }
        let run = Run {
            dir: dir.to_path_buf(),
            record: RunRecord {
                format: RUN_FORMAT.to_owned(),
                config,
                initial,
                generations: Vec::new(),
            },
        };
        run.save()?;
        Ok(run)
    }

    /// Whether `dir` is what a [`Run::create`] of `parents` killed before it wrote `run.json`
    /// leaves: no `run.json`, only `gen-000/` (holding only these parents' files) and write
    /// temporaries. Such a folder is taken over (its temporaries removed) instead of refused.
    fn is_interrupted_create(dir: &Path, parents: &[Shape]) -> Result<bool> {
        let gen0 = dir.join("gen-000");
        if dir.join("run.json").exists() || !gen0.is_dir() {
            return Ok(false);
        }
        let is_temporary = |name: &str| name.starts_with('.') && name.contains(".tmp-");
        let mut temporaries = Vec::new();
        for entry in std::fs::read_dir(dir).map_err(|e| io_error(dir, e))? {
            let entry = entry.map_err(|e| io_error(dir, e))?;
            let name = entry.file_name().to_string_lossy().into_owned();
            // A temporary here is the run.json being written when the run was killed.
            if is_temporary(&name) {
                temporaries.push(entry.path());
            } else if name != "gen-000" {
                return Ok(false);
            }
        }
        let expected: BTreeSet<String> = parents
            .iter()
            .map(|p| format!("{}.glb", file_safe(&p.name)))
            .collect();
        for entry in std::fs::read_dir(&gen0).map_err(|e| io_error(&gen0, e))? {
            let entry = entry.map_err(|e| io_error(&gen0, e))?;
            let name = entry.file_name().to_string_lossy().into_owned();
            if is_temporary(&name) {
                temporaries.push(entry.path());
            } else if !expected.contains(&name) {
                return Ok(false);
            }
        }
        for path in temporaries {
            std::fs::remove_file(&path).map_err(|e| io_error(&path, e))?;
        }
        Ok(true)
    }

    /// Opens an existing run (to inspect or resume it). Leftover temporary files of an
    /// interrupted write are removed.
    pub fn open(dir: &Path) -> Result<Run> {
        let run = Self::read(dir)?;
        run.remove_temporaries()?;
        Ok(run)
    }

    /// Reads an existing run without touching its folder (no temporary file is removed):
    /// to look at it, as the gallery does.
    pub fn read(dir: &Path) -> Result<Run> {
        let path = dir.join("run.json");
        let bytes = std::fs::read(&path).map_err(|e| io_error(&path, e))?;
        let record: RunRecord = serde_json::from_slice(&bytes).map_err(|e| {
            EvolveError::Geom(fame_geom::GeomError::parse(
                &path,
                "run.json",
                e.to_string(),
            ))
        })?;
        if record.format != RUN_FORMAT {
            return Err(EvolveError::Geom(fame_geom::GeomError::parse(
                &path,
                "format",
                format!("expected {RUN_FORMAT:?}, found {:?}", record.format),
            )));
        }
        Ok(Run {
            dir: dir.to_path_buf(),
            record,
        })
    }

    /// The run's record.
    pub fn record(&self) -> &RunRecord {
        &self.record
    }

    /// The run directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Raises the run's target number of generations to `generations` (to evolve further
    /// after it completed); lower values are ignored. Saved with the next generation.
    pub fn extend_to(&mut self, generations: usize) {
        self.record.config.generations = self.record.config.generations.max(generations);
    }

    /// Replaces the parents the newest generation selected for the next one with `ranks`
    /// (the user's picks, e.g. from the design gallery), and saves `run.json`. Errors, leaving
    /// the run unchanged, when the run has no generation yet, when a rank is out of range or
    /// repeated, or when fewer than two ranks are given.
    pub fn select_parents(&mut self, ranks: &[usize]) -> Result<()> {
        let Some(last) = self.record.generations.last_mut() else {
            return Err(EvolveError::Invalid {
                message: "the run has no generation to pick parents from yet".to_owned(),
            });
        };
        let mut seen = BTreeSet::new();
        for &rank in ranks {
            if rank >= last.offspring.len() {
                return Err(EvolveError::Invalid {
                    message: format!(
                        "rank {rank} is not in generation {} ({} offspring)",
                        last.index,
                        last.offspring.len()
                    ),
                });
            }
            if !seen.insert(rank) {
                return Err(EvolveError::Invalid {
                    message: format!("rank {rank} is picked twice"),
                });
            }
        }
        if ranks.len() < 2 {
            return Err(EvolveError::Invalid {
                message: format!("pick at least two parents, got {}", ranks.len()),
            });
        }
        let previous = std::mem::replace(&mut last.selected, ranks.to_vec());
        if let Err(error) = self.save() {
            if let Some(last) = self.record.generations.last_mut() {
                last.selected = previous;
            }
            return Err(error);
        }
        Ok(())
    }

    /// Replaces the settings of the next generation and of those after it (until they change
    /// again), and saves `run.json`. Errors, leaving the run unchanged, when `max_offspring`
    /// is 0, when `keep` is below 2, or when a label of `user_labels` is carried by no part
    /// of the next generation's parents (no crossover could then give it to an offspring).
    pub fn set_settings(&mut self, settings: GenerationSettings) -> Result<()> {
        if settings.max_offspring == 0 {
            return Err(EvolveError::Invalid {
                message: "max_offspring: a generation needs at least one crossover".to_owned(),
            });
        }
        if settings.keep < 2 {
            return Err(EvolveError::Invalid {
                message: format!(
                    "keep: the next generation needs at least two parents, not {}",
                    settings.keep
                ),
            });
        }
        if settings.user_labels != self.record.config.user_labels {
            let present: BTreeSet<Label> = self
                .next_parents()?
                .iter()
                .flat_map(|p| p.labels())
                .collect();
            if let Some(absent) = settings.user_labels.iter().find(|l| !present.contains(*l)) {
                let index = self.record.generations.len() + 1;
                return Err(EvolveError::Invalid {
                    message: format!(
                        "user_labels: no parent of generation {index} has a part labelled {:?}; they carry {:?}",
                        absent.as_str(),
                        present.iter().map(Label::as_str).collect::<Vec<_>>()
                    ),
                });
            }
        }
        let previous = self.record.config.settings();
        self.record.config.apply(settings);
        if let Err(error) = self.save() {
            self.record.config.apply(previous);
            return Err(error);
        }
        Ok(())
    }

    /// Whether every configured generation is done.
    pub fn is_complete(&self) -> bool {
        self.record.generations.len() >= self.record.config.generations
    }

    fn remove_temporaries(&self) -> Result<()> {
        let mut folders = vec![self.dir.clone()];
        for entry in std::fs::read_dir(&self.dir).map_err(|e| io_error(&self.dir, e))? {
            let path = entry.map_err(|e| io_error(&self.dir, e))?.path();
            if path.is_dir() {
                folders.push(path);
            }
        }
        for folder in folders {
            for entry in std::fs::read_dir(&folder).map_err(|e| io_error(&folder, e))? {
                let path = entry.map_err(|e| io_error(&folder, e))?.path();
                let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
                if name.starts_with('.') && name.contains(".tmp-") {
                    std::fs::remove_file(&path).map_err(|e| io_error(&path, e))?;
                }
            }
        }
        Ok(())
    }

    fn save(&self) -> Result<()> {
        let text =
            serde_json::to_string_pretty(&self.record).map_err(|e| EvolveError::Invalid {
                message: format!("serialising run.json: {e}"),
            })?;
        io::write_atomic(&self.dir.join("run.json"), text.as_bytes())?;
        Ok(())
    }

    fn load(&self, file: &str) -> Result<Shape> {
        Ok(io::read_glb(&self.dir.join(file))?)
    }

    /// The parents of the next generation: the initial population, or the offspring the
    /// last generation selected.
    pub fn next_parents(&self) -> Result<Vec<Shape>> {
        match self.record.generations.last() {
            None => self.record.initial.iter().map(|f| self.load(f)).collect(),
            Some(last) => last
                .selected
                .iter()
                .filter_map(|&i| last.offspring.get(i))
                .map(|o| self.load(&o.file))
                .collect(),
        }
    }

    /// The offspring of crossover `crossover` (its position in the full enumeration) of
    /// recorded generation `generation` (1 for the first), as the generation made it before a
    /// filter removed it ([`GenerationRecord::rejected`]): its parents, settings and seed are
    /// the run's, so the shape is the one that was judged. Errors when the generation is not
    /// recorded, its parents cannot be read, or it has no such crossover (or it fails to
    /// place).
    pub fn rejected_offspring(
        &self,
        generation: usize,
        crossover: usize,
    ) -> Result<crate::Offspring> {
        let invalid = |message: String| EvolveError::Invalid { message };
        let record = generation
            .checked_sub(1)
            .and_then(|g| self.record.generations.get(g))
            .ok_or_else(|| invalid(format!("generation {generation} is not recorded")))?;
        let parents: Vec<Shape> = match generation.checked_sub(2) {
            None => self
                .record
                .initial
                .iter()
                .map(|f| self.load(f))
                .collect::<Result<_>>()?,
            Some(g) => {
                let before = &self.record.generations[g];
                before
                    .selected
                    .iter()
                    .filter_map(|&i| before.offspring.get(i))
                    .map(|o| self.load(&o.file))
                    .collect::<Result<_>>()?
            }
        };
        let mut run_config = self.record.config.clone();
        if let Some(settings) = &record.settings {
            run_config.apply(settings.clone());
        }
        let config = run_config.evolve_config();
        let seed = generation_seed(self.record.config.seed, generation);
        let settings = crate::generation::settings(&config, seed);
        let plan = crate::crossover::plan(&parents, &settings)?;
        let candidate = plan
            .candidates
            .iter()
            .find(|c| c.index == crossover)
            .ok_or_else(|| {
                invalid(format!(
                    "generation {generation} has no crossover {crossover}"
                ))
            })?;
        crate::crossover::perform(candidate, &parents, &plan.groups, &settings).map_err(|r| {
            invalid(format!(
                "generation {generation}, crossover {crossover}: it fails to place ({r:?})"
            ))
        })
    }

    /// Evolves and records the next generation; `selector` picks its parents for the one
    /// after. Returns `None` when the run is complete.
    pub fn step(
        &mut self,
        fitness: &dyn Fitness,
        diversity: &dyn Diversity,
        selector: &mut dyn ParentSelector,
    ) -> Result<Option<&GenerationRecord>> {
        self.step_with(fitness, diversity, selector, &Control::new())
    }

    /// [`Self::step`], watched and stoppable through `control`
    /// ([`crate::evolve_compact_with`]). A cancelled generation returns
    /// [`EvolveError::Cancelled`] before anything of it is written: the run stays as it was.
    pub fn step_with(
        &mut self,
        fitness: &dyn Fitness,
        diversity: &dyn Diversity,
        selector: &mut dyn ParentSelector,
        control: &Control,
    ) -> Result<Option<&GenerationRecord>> {
        let Some(next) = self.next_generation()? else {
            return Ok(None);
        };
        let generation = evolve_compact_with(
            &next.parents,
            &next.config,
            fitness,
            diversity,
            next.seed,
            control,
        )?;
        self.record_generation(next.index, &generation, selector)
    }

    /// The next generation to evolve: its index, parents (at least two), settings and seed;
    /// `None` when the run is complete.
    fn next_generation(&self) -> Result<Option<NextGeneration>> {
        if self.is_complete() {
            return Ok(None);
        }
        let index = self.record.generations.len() + 1;
        let parents = self.next_parents()?;
        if parents.len() < 2 {
            return Err(EvolveError::Invalid {
                message: format!(
                    "generation {index} has {} parents; select at least two",
                    parents.len()
                ),
            });
        }
        let config = self.record.config.evolve_config();
        let seed = generation_seed(self.record.config.seed, index);
        Ok(Some(NextGeneration {
            index,
            parents,
            config,
            seed,
        }))
    }

    /// The index of the generation a step would evolve next (`None` when the run is
    /// complete): the one [`Self::plan_shards`], [`Self::run_shard`] and
    /// [`Self::merge_fragments`] work on.
    pub fn next_index(&self) -> Option<usize> {
        (!self.is_complete()).then(|| self.record.generations.len() + 1)
    }

    /// The shards of the next generation ([`crate::plan_shards`]); an error when the run is
    /// complete.
    pub fn plan_shards(&self, shards: usize) -> Result<Vec<Shard>> {
        let next = self.require_next()?;
        crate::plan_shards(&next.parents, &next.config, next.seed, shards)
    }

    /// Performs one shard of the next generation ([`crate::run_shard`]), writing nothing:
    /// the fragment is the caller's to keep until [`Self::merge_fragments`].
    pub fn run_shard(
        &self,
        shard: &Shard,
        fitness: &dyn Fitness,
        diversity: &dyn Diversity,
    ) -> Result<Fragment> {
        let next = self.require_next()?;
        crate::run_shard(
            &next.parents,
            &next.config,
            fitness,
            diversity,
            next.seed,
            shard,
        )
    }

    /// Merges the fragments of every shard of the next generation
    /// ([`crate::merge_fragments`]) and records the generation as [`Self::step`] does: the
    /// run is then byte-identical to one stepped in one process.
    pub fn merge_fragments(
        &mut self,
        fragments: Vec<Fragment>,
        diversity: &dyn Diversity,
        selector: &mut dyn ParentSelector,
    ) -> Result<Option<&GenerationRecord>> {
        let next = self.require_next()?;
        let generation =
            crate::merge_fragments(&next.parents, &next.config, diversity, next.seed, fragments)?;
        self.record_generation(next.index, &generation, selector)
    }

    fn require_next(&self) -> Result<NextGeneration> {
        self.next_generation()?.ok_or_else(|| EvolveError::Invalid {
            message: format!(
                "the run has its {} generations; extend it first",
                self.record.generations.len()
            ),
        })
    }

    /// Writes generation `index` (its shapes, `scores.csv`) and records it in `run.json`
    /// with the parents `selector` picks for the next one.
    fn record_generation(
        &mut self,
        index: usize,
        generation: &CompactGeneration<'_>,
        selector: &mut dyn ParentSelector,
    ) -> Result<Option<&GenerationRecord>> {
        let folder = format!("gen-{index:03}");
        std::fs::create_dir_all(self.dir.join(&folder))
            .map_err(|e| io_error(&self.dir.join(&folder), e))?;
        let mut records = Vec::with_capacity(generation.len());
        let mut csv =
            String::from("rank,name,plausibility,multi_functionality,operation,target,donor\n");
        // The shapes are made again a batch at a time (in parallel), written and dropped, so
        // the generation never holds them all.
        let ranks: Vec<usize> = (0..generation.len()).collect();
        for batch in ranks.chunks(WRITE_BATCH) {
            let shapes = map_in_order(batch, |&rank| generation.offspring(rank));
            for (&rank, offspring) in batch.iter().zip(shapes) {
                let mut shape = offspring?.shape;
                let name = format!("g{index:03}_{rank:04}");
                shape.name = name.clone();
                let file = format!("{folder}/{rank:04}.glb");
                io::write_glb(&shape, &self.dir.join(&file))?;
                let recipe = &generation.ranked()[rank];
                records.push(offspring_record(rank, recipe, file, name, &mut csv));
            }
        }
        io::write_atomic(&self.dir.join(&folder).join("scores.csv"), csv.as_bytes())?;
        let selected = selector.select(generation);
        self.record.generations.push(GenerationRecord {
            index,
            counts: CountsRecord {
                crossovers: generation.counts().clone(),
                kept_after_diversity: generation.kept_after_diversity(),
            },
            offspring: records,
            selected,
            settings: Some(self.record.config.settings()),
            rejected: generation.rejected().to_vec(),
        });
        self.save()?;
        Ok(self.record.generations.last())
    }

    /// Steps until the run is complete (or a generation has fewer than two selected
    /// parents, which is an error).
    pub fn run_to_end(
        &mut self,
        fitness: &dyn Fitness,
        diversity: &dyn Diversity,
        selector: &mut dyn ParentSelector,
    ) -> Result<()> {
        while self.step(fitness, diversity, selector)?.is_some() {}
        Ok(())
    }
}
