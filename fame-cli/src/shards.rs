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
use fame_evolve::{LfdDiversity, TopK};
use fame_func::KnowledgeBase;

use crate::evolve::{StepOptions, knowledge_base, report};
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
    let fitness = fame_evolve::FunctionalFitness::for_run(kb, &run.record().config);
    let written = run.write_shard(shards, shard, &fitness, &LfdDiversity::default())?;
    let valid = written.valid;
    let summary = ShardSummary {
        generation: index,
        shard,
        shards,
        crossovers: [this.start, this.end],
        valid,
        fragment: written.path,
        bytes: written.bytes,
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

/// Runs `fame merge`.
pub(crate) fn merge(args: &MergeArgs, json: bool) -> CliResult {
    let started = Instant::now();
    let (mut run, index) = open_for_next(&args.run)?;
    let options = StepOptions::of(&run);
    let generation = run
        .merge_shards(&LfdDiversity::default(), &mut TopK(options.keep))
        .map_err(|e| {
            anyhow::anyhow!(
                "{e} (each shard's fragment is written by `fame evolve --resume {} --shards N --shard K`)",
                args.run.display()
            )
        })?;
    let summary = report(generation, &options, json);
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
