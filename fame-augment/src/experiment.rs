//! The whole experiment: split the library's real shapes of a category, evolve FAME hybrids
//! from the training shapes only, make the same number of jittered copies, and train a
//! PointNet on the real training shapes plus growing shares of either, several seeds each;
//! measure on the held-out real shapes, whole and partial.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;
use std::time::Instant;

use anyhow::{Context, bail, ensure};
use fame_evolve::{EvolveConfig, FunctionalFitness, LfdDiversity, evolve_generation};
use fame_func::{KnowledgeBase, TrainParams};
use fame_geom::Shape;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::cloud::{POINTS, partial};
use crate::{Cloud, Metrics, PointNet, PointNetConfig, Task, TrainConfig, evaluate, train};

/// Which knowledge base ranks the hybrids while they are evolved.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RankingModel {
    /// A knowledge base trained afresh on the library without the task's test shapes, so
    /// that no test shape has a say in which hybrids are kept (the experiment's default).
    RetrainedWithoutTest,
    /// The shipped default knowledge base, which was trained on every library shape (test
    /// shapes included; for quick runs and tests).
    Default,
}

/// The settings of an experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExperimentConfig {
    /// The tasks (chair, table).
    pub tasks: Vec<Task>,
    /// The network seeds: each training set is trained once per seed (weights and batches).
    pub seeds: Vec<u64>,
    /// The shares of the hybrids (and of the jittered copies) added to the real training
    /// shapes; the real shapes alone are always trained too.
    pub fractions: Vec<f64>,
    /// The share of a category's real shapes held out for testing.
    pub test_fraction: f64,
    /// The seed of the split, of the evolution and of every sampling.
    pub split_seed: u64,
    /// Partial copies made of each test shape.
    pub partial_copies: usize,
    /// Hybrids per task (`None`: the paper's 138 chairs and 100 tables).
    pub hybrids: Option<usize>,
    /// The cap on crossovers of the one evolved generation.
    pub max_crossovers: usize,
    /// The jitter baseline's stretch: each axis scaled by a factor in `[1 - j, 1 + j]`.
    pub jitter: f32,
    /// Which knowledge base ranks the hybrids.
    pub ranking_model: RankingModel,
    /// Network training.
    pub train: TrainConfig,
}

impl Default for ExperimentConfig {
    /// Both tasks, seeds 0, 1 and 2, shares 25 %, 50 % and 100 %, 30 % of the real shapes
    /// held out, 3 partial copies per test shape, the paper's hybrid counts from at most
    /// 2,000 crossovers, jitter ±30 %, a knowledge base retrained without the test shapes.
    fn default() -> Self {
        ExperimentConfig {
            tasks: Task::ALL.to_vec(),
            seeds: vec![0, 1, 2],
            fractions: vec![0.25, 0.5, 1.0],
            test_fraction: 0.3,
            split_seed: 0,
            partial_copies: 3,
            hybrids: None,
            max_crossovers: 2000,
            jitter: 0.3,
            ranking_model: RankingModel::RetrainedWithoutTest,
            train: TrainConfig::default(),
        }
    }
}

/// One task's data: the split, the hybrids and every cloud.
#[derive(Debug)]
pub struct TaskData {
    /// The task.
    pub task: Task,
    /// The real training shapes' names.
    pub train_names: Vec<String>,
    /// The real test shapes' names.
    pub test_names: Vec<String>,
    /// The hybrids, best ranked first, with where they came from.
    pub hybrids: Vec<HybridRecord>,
    /// Crossovers enumerated and offspring ranked in the evolved generation.
    pub evolution: EvolutionRecord,
    /// Clouds of the real training shapes.
    pub train: Vec<Cloud>,
    /// Clouds of the hybrids, in a seeded order (a share takes a prefix).
    pub hybrid_clouds: Vec<Cloud>,
    /// Jittered clouds of the real training shapes, as many as hybrids, in a seeded order.
    pub jitter_clouds: Vec<Cloud>,
    /// Clouds of the whole test shapes.
    pub test_whole: Vec<Cloud>,
    /// Clouds of the partial test shapes.
    pub test_partial: Vec<Cloud>,
}

/// One hybrid of the experiment.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct HybridRecord {
    /// Its name (`<task>_hybrid_<rank>`).
    pub name: String,
    /// The parent that received the part group.
    pub target: String,
    /// The parent that gave it.
    pub donor: String,
    /// The library shapes its parts came from.
    pub origins: BTreeSet<String>,
    /// Its plausibility score.
    pub plausibility: f32,
}

/// What the evolution did.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EvolutionRecord {
    /// Crossovers enumerated (before the cap).
    pub enumerated: usize,
    /// Offspring made.
    pub generated: usize,
    /// Offspring that passed the validity filters.
    pub valid: usize,
    /// Offspring ranked (after diversity selection).
    pub ranked: usize,
    /// Wall time in seconds.
    pub seconds: f64,
}

/// Checks the split: no real test shape is a training shape, and every training cloud
/// (real, hybrid or jittered) comes from real training shapes only.
///
/// # Errors
/// Names the cloud and the shape that leaks.
pub fn check_split<'a>(
    train_names: &[String],
    test_names: &[String],
    training: impl IntoIterator<Item = &'a Cloud>,
) -> anyhow::Result<()> {
    let train: BTreeSet<&str> = train_names.iter().map(String::as_str).collect();
    let test: BTreeSet<&str> = test_names.iter().map(String::as_str).collect();
    if let Some(both) = train.intersection(&test).next() {
        bail!("{both} is both a training and a test shape");
    }
    for cloud in training {
        for origin in &cloud.origins {
            if test.contains(origin.as_str()) {
                bail!(
                    "training cloud {} is made from test shape {origin}",
                    cloud.name
                );
            }
            if !train.contains(origin.as_str()) {
                bail!(
                    "training cloud {} is made from {origin}, which is not a training shape",
                    cloud.name
                );
            }
        }
    }
    Ok(())
}

/// Splits `names` (sorted first) into training and test names: a seeded shuffle, the first
/// `round(test_fraction × n)` (at least one) to test.
pub fn split_names(names: &[String], test_fraction: f64, seed: u64) -> (Vec<String>, Vec<String>) {
    let mut names = names.to_vec();
    names.sort();
    shuffle(&mut names, seed);
    let tests = ((test_fraction * names.len() as f64).round() as usize)
        .clamp(1, names.len().saturating_sub(1).max(1));
    let mut test = names[..tests].to_vec();
    let mut train = names[tests..].to_vec();
    test.sort();
    train.sort();
    (train, test)
}

/// A seed for one purpose of one item, mixed from the experiment's seed.
fn mix(seed: u64, purpose: u64, item: u64) -> u64 {
    let mut x = seed
        ^ purpose.wrapping_mul(0x9E37_79B9_7F4A_7C15)
        ^ item.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x ^= x >> 31;
    x = x.wrapping_mul(0x94D0_49BB_1331_11EB);
    x ^ (x >> 29)
}

/// Loads the shape library (`library` folder of GLB files), in name order.
pub fn load_library(library: &Path) -> anyhow::Result<Vec<Shape>> {
    let files = fame_geom::io::find_glb_files(library)
        .with_context(|| format!("{}: cannot list the library", library.display()))?;
    ensure!(!files.is_empty(), "{}: no .glb files", library.display());
    let mut shapes: Vec<Shape> = files
        .par_iter()
        .map(|f| fame_geom::io::read_glb(f).map_err(anyhow::Error::from))
        .collect::<anyhow::Result<_>>()?;
    shapes.sort_by(|a, b| a.name.cmp(&b.name));
    Ok(shapes)
}

/// Prepares one task: split, ranking model, evolution, checks and clouds. `say` gets one
/// line per stage.
pub fn prepare(
    task: Task,
    library: &[Shape],
    config: &ExperimentConfig,
    say: &mut dyn FnMut(String),
) -> anyhow::Result<TaskData> {
    let real: Vec<&Shape> = library
        .iter()
        .filter(|s| s.categories.first().map(|c| c.as_str()) == Some(task.category()))
        .collect();
    ensure!(
        real.len() >= 4,
        "the library has {} {} shapes; the experiment needs at least 4",
        real.len(),
        task.category()
    );
    let names: Vec<String> = real.iter().map(|s| s.name.clone()).collect();
    let (train_names, test_names) = split_names(&names, config.test_fraction, config.split_seed);
    let by_name: BTreeMap<&str, &Shape> = real.iter().map(|s| (s.name.as_str(), *s)).collect();
    let train_shapes: Vec<Shape> = train_names
        .iter()
        .map(|n| by_name[n.as_str()].clone())
        .collect();
    let test_shapes: Vec<&Shape> = test_names.iter().map(|n| by_name[n.as_str()]).collect();
    say(format!(
        "{task}: {} real shapes, {} for training, {} held out",
        real.len(),
        train_names.len(),
        test_names.len()
    ));

    let kb = match config.ranking_model {
        RankingModel::Default => KnowledgeBase::default_model()?,
        RankingModel::RetrainedWithoutTest => {
            let started = Instant::now();
            let test: BTreeSet<&str> = test_names.iter().map(String::as_str).collect();
            let rest: Vec<Shape> = library
                .iter()
                .filter(|s| !test.contains(s.name.as_str()))
                .cloned()
                .collect();
            let (kb, _) = KnowledgeBase::train(&rest, &TrainParams::default())?;
            say(format!(
                "{task}: knowledge base trained on {} shapes (the test shapes left out) in {:.1} s",
                rest.len(),
                started.elapsed().as_secs_f64()
            ));
            kb
        }
    };

    let wanted = config.hybrids.unwrap_or(task.paper_hybrids());
    let started = Instant::now();
    let fitness = FunctionalFitness::for_population(&kb, &train_shapes);
    let evolve = EvolveConfig {
        user_labels: task.required_labels(),
        max_offspring: config.max_crossovers.max(1),
        ..EvolveConfig::default()
    };
    let generation = evolve_generation(
        &train_shapes,
        &evolve,
        &fitness,
        &LfdDiversity::default(),
        mix(config.split_seed, 1, 0),
    )?;
    let evolution = EvolutionRecord {
        enumerated: generation.counts.candidates,
        generated: generation.counts.generated,
        valid: generation.counts.kept,
        ranked: generation.offspring.len(),
        seconds: started.elapsed().as_secs_f64(),
    };
    let mut hybrids = Vec::new();
    let mut hybrid_shapes = Vec::new();
    for (rank, ranked) in generation.offspring.iter().take(wanted).enumerate() {
        let mut shape = ranked.offspring.shape.clone();
        shape.name = format!("{task}_hybrid_{rank:03}");
        hybrids.push(HybridRecord {
            name: shape.name.clone(),
            target: ranked.offspring.lineage.target.clone(),
            donor: ranked.offspring.lineage.donor.clone(),
            origins: crate::cloud::origins(&shape),
            plausibility: ranked.scores.plausibility,
        });
        hybrid_shapes.push(shape);
    }
    say(format!(
        "{task}: evolved {} of {} crossovers in {:.1} s, {} ranked, {} hybrids kept (asked {wanted})",
        evolution.generated,
        evolution.enumerated,
        evolution.seconds,
        evolution.ranked,
        hybrids.len()
    ));
    ensure!(!hybrids.is_empty(), "{task}: the evolution kept no hybrid");

    let seed = config.split_seed;
    let sample = |shapes: &[&Shape], purpose: u64| -> anyhow::Result<Vec<Cloud>> {
        shapes
            .par_iter()
            .enumerate()
            .map(|(i, s)| Cloud::sample(s, task, POINTS, mix(seed, purpose, i as u64)))
            .collect()
    };
    let train_refs: Vec<&Shape> = train_shapes.iter().collect();
    let train = sample(&train_refs, 2)?;
    let mut hybrid_clouds = sample(&hybrid_shapes.iter().collect::<Vec<_>>(), 3)?;
    shuffle(&mut hybrid_clouds, mix(seed, 4, 0));
    let mut rng = ChaCha8Rng::seed_from_u64(mix(seed, 5, 0));
    let picks: Vec<usize> = (0..hybrid_clouds.len())
        .map(|_| rng.random_range(0..train_shapes.len()))
        .collect();
    let jitter_clouds: Vec<Cloud> = picks
        .par_iter()
        .enumerate()
        .map(|(j, &i)| {
            Ok(
                Cloud::sample(&train_shapes[i], task, POINTS, mix(seed, 6, j as u64))?
                    .jittered(config.jitter, mix(seed, 7, j as u64)),
            )
        })
        .collect::<anyhow::Result<_>>()?;
    let test_whole = sample(&test_shapes, 8)?;
    let partial_shapes: Vec<Shape> = test_shapes
        .iter()
        .enumerate()
        .flat_map(|(i, s)| {
            (0..config.partial_copies).map(move |k| partial(s, mix(seed, 9, (i * 1000 + k) as u64)))
        })
        .collect();
    let test_partial = sample(&partial_shapes.iter().collect::<Vec<_>>(), 10)?;

    check_split(
        &train_names,
        &test_names,
        train.iter().chain(&hybrid_clouds).chain(&jitter_clouds),
    )?;
    Ok(TaskData {
        task,
        train_names,
        test_names,
        hybrids,
        evolution,
        train,
        hybrid_clouds,
        jitter_clouds,
        test_whole,
        test_partial,
    })
}

/// A seeded Fisher-Yates shuffle.
fn shuffle<T>(items: &mut [T], seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for i in (1..items.len()).rev() {
        let j = rng.random_range(0..=i);
        items.swap(i, j);
    }
}

/// Where the extra training shapes of a run come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Extra {
    /// None: the real training shapes alone.
    None,
    /// FAME hybrids.
    Fame,
    /// Jittered copies of the real training shapes.
    Jitter,
}

/// One trained network's figures.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunRecord {
    /// The task.
    pub task: Task,
    /// What was added.
    pub extra: Extra,
    /// The share of the extra shapes added.
    pub fraction: f64,
    /// How many extra shapes were added.
    pub added: usize,
    /// The network seed.
    pub seed: u64,
    /// On the real training shapes (how well the network fits what it saw).
    pub fit: Metrics,
    /// On the whole test shapes.
    pub whole: Metrics,
    /// On the partial test shapes.
    pub partial: Metrics,
    /// The mean loss of the last tenth of the steps.
    pub final_loss: f32,
    /// Training wall time in seconds.
    pub seconds: f64,
}

/// Mean and sample standard deviation of one figure over seeds.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct Spread {
    /// The mean.
    pub mean: f64,
    /// The sample standard deviation (0 for one seed).
    pub std: f64,
}

impl Spread {
    fn of(values: &[f64]) -> Spread {
        let n = values.len().max(1) as f64;
        let mean = values.iter().sum::<f64>() / n;
        let std = if values.len() > 1 {
            (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
        } else {
            0.0
        };
        Spread { mean, std }
    }
}

/// One point of the plot: a training set's figures over the seeds.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Summary {
    /// The task.
    pub task: Task,
    /// What was added.
    pub extra: Extra,
    /// The share added.
    pub fraction: f64,
    /// How many extra shapes.
    pub added: usize,
    /// Accuracy on whole test shapes.
    pub whole_accuracy: Spread,
    /// mIoU on whole test shapes.
    pub whole_miou: Spread,
    /// Accuracy on partial test shapes.
    pub partial_accuracy: Spread,
    /// mIoU on partial test shapes.
    pub partial_miou: Spread,
}

/// One task's part of the report.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TaskReport {
    /// The task.
    pub task: Task,
    /// The classes, in id order.
    pub classes: Vec<String>,
    /// The real training shapes.
    pub train: Vec<String>,
    /// The real test shapes.
    pub test: Vec<String>,
    /// Partial test clouds.
    pub partial_clouds: usize,
    /// The share of training points of each class, real shapes and hybrids.
    pub class_shares: BTreeMap<String, [f64; 2]>,
    /// The evolution.
    pub evolution: EvolutionRecord,
    /// The hybrids.
    pub hybrids: Vec<HybridRecord>,
}

/// The format tag of [`Report`]'s JSON.
pub const REPORT_FORMAT: &str = "fame-augment/1";

/// Everything an experiment measured (written as `augmentation.json`).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Report {
    /// The format tag, [`REPORT_FORMAT`].
    pub format: String,
    /// The settings.
    pub config: ExperimentConfig,
    /// The network's widths per task.
    pub networks: BTreeMap<String, PointNetConfig>,
    /// Per task: split, evolution, hybrids.
    pub tasks: Vec<TaskReport>,
    /// Every trained network.
    pub runs: Vec<RunRecord>,
    /// The runs summarised over seeds.
    pub summary: Vec<Summary>,
    /// Total wall time in seconds.
    pub seconds: f64,
}

/// The share of points of each class in `clouds`.
fn class_shares(clouds: &[Cloud], classes: usize) -> Vec<f64> {
    let mut counts = vec![0usize; classes];
    for c in clouds {
        for &k in &c.classes {
            counts[k as usize] += 1;
        }
    }
    let total = counts.iter().sum::<usize>().max(1) as f64;
    counts.iter().map(|&c| c as f64 / total).collect()
}

/// Runs the experiment on `library`. `say` gets one line per stage; `step` is called
/// with (networks done, networks in all) after each network.
pub fn run(
    library: &[Shape],
    config: &ExperimentConfig,
    say: &mut dyn FnMut(String),
    step: &(dyn Fn(usize, usize) + Sync),
) -> anyhow::Result<Report> {
    ensure!(!config.tasks.is_empty(), "no task");
    ensure!(!config.seeds.is_empty(), "no seed");
    ensure!(
        config.fractions.iter().all(|f| *f > 0.0 && *f <= 1.0),
        "fractions: each must be in (0, 1], got {:?}",
        config.fractions
    );
    let started = Instant::now();
    let mut data = Vec::new();
    for &task in &config.tasks {
        data.push(prepare(task, library, config, say)?);
    }
    struct Job<'a> {
        data: &'a TaskData,
        extra: Extra,
        fraction: f64,
        seed: u64,
    }
    let mut jobs = Vec::new();
    for d in &data {
        for &seed in &config.seeds {
            jobs.push(Job {
                data: d,
                extra: Extra::None,
                fraction: 0.0,
                seed,
            });
            for extra in [Extra::Fame, Extra::Jitter] {
                for &fraction in &config.fractions {
                    jobs.push(Job {
                        data: d,
                        extra,
                        fraction,
                        seed,
                    });
                }
            }
        }
    }
    say(format!(
        "training {} networks ({} steps of {} clouds x {} points each)",
        jobs.len(),
        config.train.steps,
        config.train.batch,
        config.train.points
    ));
    let done = std::sync::atomic::AtomicUsize::new(0);
    let total = jobs.len();
    // One network at a time: candle already spreads each matrix product over the cores,
    // and two trainings side by side contend (measured 4x slower each).
    let runs: Vec<RunRecord> = jobs
        .iter()
        .map(|job| -> anyhow::Result<RunRecord> {
            let d = job.data;
            let extras = match job.extra {
                Extra::None => &d.hybrid_clouds[..0],
                Extra::Fame => &d.hybrid_clouds[..],
                Extra::Jitter => &d.jitter_clouds[..],
            };
            let added = (job.fraction * extras.len() as f64).round() as usize;
            let set: Vec<&Cloud> = d.train.iter().chain(&extras[..added]).collect();
            let started = Instant::now();
            let net = PointNet::new(&PointNetConfig::new(d.task.classes().len()), job.seed)?;
            let losses = train(&net, &set, &config.train, mix(job.seed, 11, 0), |_| ())?;
            let tail = (losses.len() / 10).max(1);
            let final_loss = losses[losses.len().saturating_sub(tail)..]
                .iter()
                .sum::<f32>()
                / tail as f32;
            let record = RunRecord {
                task: d.task,
                extra: job.extra,
                fraction: job.fraction,
                added,
                seed: job.seed,
                fit: evaluate(&net, &d.train)?,
                whole: evaluate(&net, &d.test_whole)?,
                partial: evaluate(&net, &d.test_partial)?,
                final_loss,
                seconds: started.elapsed().as_secs_f64(),
            };
            let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
            step(n, total);
            Ok(record)
        })
        .collect::<anyhow::Result<_>>()?;

    let mut summary = Vec::new();
    for d in &data {
        let mut keys: Vec<(Extra, u64)> = runs
            .iter()
            .filter(|r| r.task == d.task)
            .map(|r| (r.extra, (r.fraction * 1e6) as u64))
            .collect();
        keys.sort();
        keys.dedup();
        for (extra, f) in keys {
            let rs: Vec<&RunRecord> = runs
                .iter()
                .filter(|r| r.task == d.task && r.extra == extra && (r.fraction * 1e6) as u64 == f)
                .collect();
            let spread = |f: &dyn Fn(&RunRecord) -> f64| {
                Spread::of(&rs.iter().map(|r| f(r)).collect::<Vec<_>>())
            };
            summary.push(Summary {
                task: d.task,
                extra,
                fraction: rs[0].fraction,
                added: rs[0].added,
                whole_accuracy: spread(&|r| r.whole.accuracy),
                whole_miou: spread(&|r| r.whole.miou),
                partial_accuracy: spread(&|r| r.partial.accuracy),
                partial_miou: spread(&|r| r.partial.miou),
            });
        }
    }
    let tasks = data
        .iter()
        .map(|d| {
            let classes = d.task.classes();
            let real = class_shares(&d.train, classes.len());
            let hyb = class_shares(&d.hybrid_clouds, classes.len());
            TaskReport {
                task: d.task,
                classes: classes.iter().map(|c| c.to_string()).collect(),
                train: d.train_names.clone(),
                test: d.test_names.clone(),
                partial_clouds: d.test_partial.len(),
                class_shares: classes
                    .iter()
                    .enumerate()
                    .map(|(i, c)| (c.to_string(), [real[i], hyb[i]]))
                    .collect(),
                evolution: d.evolution.clone(),
                hybrids: d.hybrids.clone(),
            }
        })
        .collect();
    Ok(Report {
        format: REPORT_FORMAT.to_owned(),
        config: config.clone(),
        networks: config
            .tasks
            .iter()
            .map(|t| (t.to_string(), PointNetConfig::new(t.classes().len())))
            .collect(),
        tasks,
        runs,
        summary,
        seconds: started.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cloud(name: &str, origins: &[&str]) -> Cloud {
        Cloud {
            name: name.into(),
            positions: vec![],
            classes: vec![],
            origins: origins.iter().map(|s| s.to_string()).collect(),
        }
    }

    #[test]
    fn the_split_check_catches_every_leak() {
        let train = vec!["a".to_string(), "b".to_string()];
        let test = vec!["c".to_string()];
        let ok = [cloud("a", &["a"]), cloud("h", &["a", "b"])];
        check_split(&train, &test, &ok).unwrap();
        let leak = [cloud("h", &["a", "c"])];
        let e = check_split(&train, &test, &leak).unwrap_err().to_string();
        assert!(e.contains("test shape c"), "{e}");
        let stranger = [cloud("h", &["a", "z"])];
        assert!(check_split(&train, &test, &stranger).is_err());
        let both = vec!["a".to_string()];
        assert!(check_split(&train, &both, &ok).is_err());
    }

    #[test]
    fn splits_are_seeded_disjoint_and_complete() {
        let names: Vec<String> = (0..20).map(|i| format!("s{i:02}")).collect();
        let (train, test) = split_names(&names, 0.3, 4);
        assert_eq!(test.len(), 6);
        assert_eq!(train.len(), 14);
        let all: BTreeSet<_> = train.iter().chain(&test).collect();
        assert_eq!(all.len(), 20);
        assert_eq!(split_names(&names, 0.3, 4), (train.clone(), test.clone()));
        assert_ne!(split_names(&names, 0.3, 5).1, test);
        let mut reversed = names.clone();
        reversed.reverse();
        assert_eq!(split_names(&reversed, 0.3, 4).1, test);
    }

    #[test]
    fn spreads() {
        let s = Spread::of(&[1.0, 2.0, 3.0]);
        assert!((s.mean - 2.0).abs() < 1e-12 && (s.std - 1.0).abs() < 1e-12);
        assert_eq!(Spread::of(&[5.0]).std, 0.0);
    }
}
