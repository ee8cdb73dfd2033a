//! `fame demo`: the main job on the shipped data — evolve a demo population with the default
//! knowledge base and write the run and its gallery.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use clap::Args;

use crate::CliResult;
use crate::data::DataDir;
use crate::evolve::{EvolveArgs, evolve};

/// Arguments of `fame demo`.
#[derive(Args, Debug)]
pub(crate) struct DemoArgs {
    /// The population to evolve (a file `populations/<NAME>.json` of the data folder).
    #[arg(long, default_value = "mixed4", value_name = "NAME")]
    population: String,
    /// Where to write the run; refused if it exists and was not written by `fame demo`
    /// (a previous demo run there is replaced).
    #[arg(short, long, default_value = "runs/demo", value_name = "DIR")]
    out: PathBuf,
    /// Generations to evolve.
    #[arg(long, default_value_t = 2)]
    generations: usize,
    /// At most this many crossovers per generation, as `fame evolve`'s default: a safety limit
    /// that the demo does not reach (on mixed4 both generations run all their crossovers, 232
    /// and 372).
    #[arg(long, default_value_t = crate::evolve::DEFAULT_MAX_OFFSPRING)]
    max_offspring: usize,
    /// The run's seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
}

/// The marker file that says a folder was written by `fame demo`.
const MARKER: &str = ".fame-demo";

/// Runs `fame demo`.
pub(crate) fn run(args: &DemoArgs, data: &DataDir, json: bool) -> CliResult {
    // Check the population before touching the output folder.
    data.population(&args.population)
        .with_context(|| format!("data folder {}", data.root().display()))?;
    prepare_output(&args.out)?;
    let evolve_args = EvolveArgs::for_demo(
        args.population.clone(),
        args.out.clone(),
        args.generations,
        args.max_offspring,
        args.seed,
    );
    let dir = evolve(&evolve_args, data, json)?;
    std::fs::write(dir.join(MARKER), b"written by fame demo\n")
        .with_context(|| dir.join(MARKER).display().to_string())?;
    if !json {
        println!(
            "open {} in a browser to look at the offspring and pick parents",
            dir.join("index.html").display()
        );
    }
    Ok(())
}

/// Makes sure `out` is free: absent, empty, or a previous demo run (which is removed).
fn prepare_output(out: &Path) -> anyhow::Result<()> {
    if !out.exists() {
        return Ok(());
    }
    let empty = std::fs::read_dir(out)
        .with_context(|| out.display().to_string())?
        .next()
        .is_none();
    if empty {
        return Ok(());
    }
    if !out.join(MARKER).is_file() {
        bail!(
            "{}: exists and was not written by `fame demo`; choose another folder with --out",
            out.display()
        );
    }
    std::fs::remove_dir_all(out)
        .with_context(|| format!("{}: cannot remove the previous demo run", out.display()))?;
    Ok(())
}
