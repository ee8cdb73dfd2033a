//! `fame evolve --resume RUN --shards N --shard K` and `fame merge RUN`: one generation of a
//! run made by several processes or machines (fame-evolve's sharded generations). Each shard
//! writes a fragment, `RUN/shards/gen-NNN/KKK-of-NNN.json` (to a temporary name, then
//! renamed), and leaves `run.json` alone; the merge checks that every shard is there, makes
//! the generation from them as one process would, records it, and removes the fragments.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use fame_evolve::run::Run;
use fame_evolve::{Fragment, LfdDiversity, Outcome, TopK};
use fame_func::KnowledgeBase;

use crate::evolve::{StepOptions, fitness, knowledge_base, report};
use crate::{CliError, CliResult};

/// Arguments of `fame merge`.
#[derive(Args, Debug)]
pub(crate) struct MergeArgs {
    /// The run whose next generation the fragments make.
    #[arg(value_name = "RUN")]
    run: PathBuf,
    /// The knowledge base the gallery's functional spaces come from (default: the one built
    /// into fame-func). Scores come from the fragments.
    #[arg(long, value_name = "MODEL")]
    model: Option<PathBuf>,
    /// Do not write the gallery.
    #[arg(long)]
    no_gallery: bool,
}

/// The run with a next generation: a complete run is extended by one, in memory only (the
/// merge saves it, as a resume of a complete run would).
fn open_for_next(dir: &Path) -> CliResult<(Run, usize)> {
    let mut run = Run::open(dir)?;
    if run.is_complete() {
        let have = run.record().generations.len();
        run.extend_to(have + 1);
    }
    let index = run
        .next_index()
        .context("the run has no next generation")
        .map_err(CliError::Internal)?;
    Ok((run, index))
}

fn fragment_folder(dir: &Path, index: usize) -> PathBuf {
    dir.join("shards").join(format!("gen-{index:03}"))
}

fn fragment_name(shard: usize, shards: usize) -> String {
    format!("{shard:03}-of-{shards:03}.json")
}

/// What `fame evolve --shards --json` prints.
#[derive(serde::Serialize)]
struct ShardSummary {
    generation: usize,
    shard: usize,
    shards: usize,
    crossovers: [usize; 2],
    valid: usize,
    fragment: PathBuf,
    bytes: usize,
    seconds: f64,
}

/// Runs shard `shard` of `shards` of the next generation of the run in `dir` and writes its
/// fragment.
pub(crate) fn run_one(
    dir: &Path,
    shards: usize,
    shard: usize,
    kb: &KnowledgeBase,
    json: bool,
) -> CliResult<()> {
    let started = Instant::now();
    let (run, index) = open_for_next(dir)?;
    let plan = run.plan_shards(shards).context("--shards")?;
    let Some(this) = plan.get(shard) else {
        return Err(anyhow::anyhow!("--shard: {shard} is not below --shards {shards}").into());
    };
    let options = StepOptions::of(&run);
    let fitness = fitness(kb, &options);
    let fragment = run.run_shard(this, &fitness, &LfdDiversity::default())?;
    let folder = fragment_folder(dir, index);
    std::fs::create_dir_all(&folder).with_context(|| folder.display().to_string())?;
    let file = folder.join(fragment_name(shard, shards));
    let bytes = serde_json::to_vec(&fragment).map_err(|e| CliError::Internal(e.into()))?;
    fame_geom::io::write_atomic(&file, &bytes)?;
    let valid = fragment
        .outcomes
        .iter()
        .filter(|o| matches!(o, Outcome::Valid(_)))
        .count();
    let summary = ShardSummary {
        generation: index,
        shard,
        shards,
        crossovers: [this.start, this.end],
        valid,
        fragment: file,
        bytes: bytes.len(),
        seconds: started.elapsed().as_secs_f64(),
    };
    if json {
        crate::print_json(&summary)?;
    } else {
        println!(
            "generation {index}, shard {shard} of {shards}: crossovers {}..{}, {valid} valid (before duplicates); fragment {} ({} bytes) in {:.1} s",
            this.start,
            this.end,
            summary.fragment.display(),
            summary.bytes,
            summary.seconds
        );
    }
    Ok(())
}

/// Reads the fragments of generation `index`: every `*.json` of its folder, each named as
/// the shard it holds, all of one split, none missing.
fn read_fragments(dir: &Path, index: usize) -> CliResult<Vec<Fragment>> {
    let folder = fragment_folder(dir, index);
    let hint = format!(
        "run `fame evolve --resume {} --shards N --shard K` for each K first",
        dir.display()
    );
    let mut files: Vec<PathBuf> = match std::fs::read_dir(&folder) {
        Ok(entries) => entries
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "json"))
            .collect(),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
        Err(e) => return Err(anyhow::anyhow!("{}: {e}", folder.display()).into()),
    };
    files.sort();
    if files.is_empty() {
        return Err(anyhow::anyhow!(
            "{}: no fragments of generation {index}; {hint}",
            folder.display()
        )
        .into());
    }
    let mut fragments = Vec::with_capacity(files.len());
    for file in &files {
        let bytes = std::fs::read(file).with_context(|| file.display().to_string())?;
        let fragment: Fragment = serde_json::from_slice(&bytes)
            .map_err(|e| anyhow::anyhow!("{}: not a fragment: {e}", file.display()))?;
        let expected = fragment_name(fragment.shard.index, fragment.shard.shards);
        if file.file_name().is_none_or(|n| *n != *expected) {
            return Err(anyhow::anyhow!(
                "{}: shard: it holds shard {} of {}, which is {expected}",
                file.display(),
                fragment.shard.index,
                fragment.shard.shards
            )
            .into());
        }
        fragments.push(fragment);
    }
    let shards = fragments[0].shard.shards;
    if let Some(other) = fragments.iter().find(|f| f.shard.shards != shards) {
        return Err(anyhow::anyhow!(
            "{}: fragments of two splits ({shards} and {} shards); remove one",
            folder.display(),
            other.shard.shards
        )
        .into());
    }
    let missing: Vec<String> = (0..shards)
        .filter(|k| !fragments.iter().any(|f| f.shard.index == *k))
        .map(|k| k.to_string())
        .collect();
    if !missing.is_empty() {
        return Err(anyhow::anyhow!(
            "{}: shards {} of {shards} are missing; {hint}",
            folder.display(),
            missing.join(", ")
        )
        .into());
    }
    Ok(fragments)
}

/// Runs `fame merge`.
pub(crate) fn merge(args: &MergeArgs, json: bool) -> CliResult {
    let started = Instant::now();
    let (mut run, index) = open_for_next(&args.run)?;
    let fragments = read_fragments(&args.run, index)?;
    let options = StepOptions::of(&run);
    let generation = run
        .merge_fragments(fragments, &LfdDiversity::default(), &mut TopK(options.keep))
        .with_context(|| format!("{}", fragment_folder(&args.run, index).display()))?
        .context("the run has no next generation")
        .map_err(CliError::Internal)?;
    let summary = report(generation, &options, json);
    // The generation is recorded: its fragments are spent. Failing to remove them does not
    // undo the generation (a later merge reads the next generation's folder), so it is a
    // warning.
    let folder = fragment_folder(&args.run, index);
    if let Err(e) = std::fs::remove_dir_all(&folder) {
        eprintln!(
            "warning: {}: the merged fragments stay: {e}",
            folder.display()
        );
    }
    let _ = std::fs::remove_dir(args.run.join("shards"));
    let gallery = if args.no_gallery {
        None
    } else {
        let (kb, _) = knowledge_base(args.model.as_deref())?;
        Some(
            crate::gallery::write_gallery(
                &args.run,
                &crate::render::View::default(),
                false,
                json,
                &kb,
            )?
            .index,
        )
    };
    if json {
        let out = serde_json::json!({
            "run": args.run,
            "gallery": gallery,
            "seconds": started.elapsed().as_secs_f64(),
            "generations": [summary],
        });
        crate::print_json(&out)?;
    } else {
        println!(
            "generation {index} merged in {:.1} s; the run has {}; run in {}{}",
            started.elapsed().as_secs_f64(),
            run.record().generations.len(),
            args.run.display(),
            gallery.map_or(String::new(), |g| format!(", gallery: {}", g.display()))
        );
    }
    Ok(())
}
