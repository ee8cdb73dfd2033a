//! Writes the offspring a run's filters removed, as GLB files named by the filter, to look
//! at with `fame render DIR/*.glb --sheet SHEET.png`: each made again from its crossover
//! (`fame_evolve::run::Run::rejected_offspring`), with what the test found printed.
//!
//! Run with `cargo run --release -p fame-examples --example rejected -- RUN OUT
//! [--generation G] [--per-rejection N]` (default: the newest generation, 4 per filter).

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{Context, bail};

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let (Some(run), Some(out)) = (args.next(), args.next()) else {
        bail!("usage: rejected RUN OUT [--generation G] [--per-rejection N]");
    };
    let (mut generation, mut per) = (None, 4usize);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--generation" => generation = Some(args.next().context("--generation G")?.parse()?),
            "--per-rejection" => per = args.next().context("--per-rejection N")?.parse()?,
            other => bail!("unknown argument {other:?}"),
        }
    }
    let run = fame_evolve::run::Run::read(&PathBuf::from(&run))?;
    let g = generation.unwrap_or(run.record().generations.len());
    let record = g
        .checked_sub(1)
        .and_then(|i| run.record().generations.get(i))
        .with_context(|| format!("generation {g} is not recorded"))?;
    let out = PathBuf::from(out);
    std::fs::create_dir_all(&out)?;
    let mut written: BTreeMap<String, usize> = BTreeMap::new();
    for r in &record.rejected {
        let name = serde_json::to_value(r.rejection)?
            .as_str()
            .unwrap_or("rejected")
            .to_string();
        let n = written.entry(name.clone()).or_default();
        if *n >= per {
            continue;
        }
        let Ok(offspring) = run.rejected_offspring(g, r.crossover) else {
            continue;
        };
        *n += 1;
        let file = out.join(format!("{name}-{:05}.glb", r.crossover));
        fame_geom::io::write_glb(&offspring.shape, &file)?;
        println!(
            "{}: {}",
            file.display(),
            r.reason.as_deref().unwrap_or("(a paper filter)")
        );
    }
    Ok(())
}
