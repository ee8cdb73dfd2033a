//! What the severed-part filter (`ValidityParams::min_kept_contact`) removes: one uncapped
//! generation of a population (default `mixed4`, the demo's; a geometric fitness, no
//! knowledge base) with the filter off, and for every valid offspring the parts of its
//! receiving parent that the exchange left severed: parts that rested against the removed
//! group with `held` surface samples and keep only `kept` against the group that came in.
//! Then the counts with the filter on, from the same run.
//!
//! `-- --write DIR` also writes each removed offspring as `DIR/<crossover>.glb`, to look at
//! with `fame render DIR/*.glb -o DIR`.
//!
//! Run with `cargo run --release -p fame-examples --example severed [-- POPULATION] [--write DIR]`.

use std::path::PathBuf;

use anyhow::Context;
use fame_evolve::{BoxDiversity, EvolveConfig, evolve_generation, severed_parts};
use fame_examples::Margin;

fn main() -> anyhow::Result<()> {
    let mut population = "mixed4".to_owned();
    let mut write: Option<PathBuf> = None;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--write" => write = Some(args.next().context("--write needs a folder")?.into()),
            _ => population = arg,
        }
    }
    let parents = fame_examples::load_population(&population)?;
    let defaults = EvolveConfig::default().validity;
    let mut off = EvolveConfig {
        max_offspring: usize::MAX,
        ..EvolveConfig::default()
    };
    off.validity.min_kept_contact = 0.0;
    let all = BoxDiversity { fraction: 1.0 };
    let generation = evolve_generation(&parents, &off, &Margin, &all, 0)?;
    if let Some(dir) = &write {
        std::fs::create_dir_all(dir).with_context(|| dir.display().to_string())?;
    }
    let mut removed = 0;
    for (k, ranked) in generation.offspring.iter().enumerate() {
        let o = &ranked.offspring;
        let target = parents
            .iter()
            .find(|p| p.name == o.lineage.target)
            .context("the receiving parent")?;
        let severed = severed_parts(o, target, &defaults);
        if severed.is_empty() {
            continue;
        }
        removed += 1;
        let parts: Vec<String> = severed
            .iter()
            .map(|s| {
                let name = target.part(s.part).map_or("?", |p| p.name.as_str());
                format!("{name} {}/{}", s.kept, s.held)
            })
            .collect();
        println!(
            "{:>4} {} <- {} ({}): severed {}",
            k,
            o.lineage.target,
            o.lineage.donor,
            o.lineage.incoming.join(" + "),
            parts.join(", ")
        );
        if let Some(dir) = &write {
            let file = dir.join(format!("{k:04}.glb"));
            fame_geom::io::write_glb(&o.shape, &file)?;
        }
    }
    let on = evolve_generation(
        &parents,
        &EvolveConfig {
            max_offspring: usize::MAX,
            ..EvolveConfig::default()
        },
        &Margin,
        &all,
        0,
    )?;
    println!(
        "{population}, one uncapped generation: {} crossovers, {} valid with the filter off, {removed} of them severed (kept/held samples above); with it on ({} of the contact kept, parts holding at least {} samples judged): {} severed, {} valid",
        generation.counts.generated,
        generation.counts.kept,
        defaults.min_kept_contact,
        defaults.min_severed_samples,
        on.counts.severed,
        on.counts.kept
    );
    Ok(())
}
