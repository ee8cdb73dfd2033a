//! `fame demo`: part-group crossover over a shipped demo population.

use std::collections::BTreeSet;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};
use clap::Args;
use fame_geom::{
    ExchangeParams, InsertParams, Label, PartId, PlacementMode, Shape, StabilityParams, io,
};
use serde::Serialize;

use crate::CliResult;
use crate::data::DataDir;

/// Arguments of `fame demo`.
#[derive(Args, Debug)]
pub(crate) struct DemoArgs {
    /// The population to cross (a file `populations/<NAME>.json` of the data folder).
    #[arg(long, default_value = "mixed4", value_name = "NAME")]
    population: String,
    /// Where to write the offspring; refused if it exists and was not written by `fame demo`.
    #[arg(short, long, default_value = "runs/demo", value_name = "DIR")]
    out: PathBuf,
}

/// The marker file that says a folder was written by `fame demo`.
const MARKER: &str = ".fame-demo";

/// One offspring in the demo's summary.
#[derive(Serialize, Debug)]
struct Row {
    file: String,
    target: String,
    donor: String,
    operation: &'static str,
    label: String,
    placement: &'static str,
    parts: usize,
    labels: Vec<String>,
    stable: bool,
    support_margin: f32,
}

/// The demo's summary (`summary.json`).
#[derive(Serialize, Debug)]
struct Summary {
    population: String,
    parents: Vec<String>,
    offspring: Vec<Row>,
    stable: usize,
    milliseconds: f64,
}

/// The parts of `shape` carrying `label`: the demo's part groups (one per label).
fn label_group(shape: &Shape, label: &Label) -> Vec<PartId> {
    shape
        .parts
        .iter()
        .filter(|p| p.has_label(label))
        .map(|p| p.id)
        .collect()
}

/// Runs `fame demo`.
pub(crate) fn run(args: &DemoArgs, data: &DataDir, json: bool) -> CliResult {
    let started = Instant::now();
    let parents = data
        .population(&args.population)
        .with_context(|| format!("data folder {}", data.root().display()))?;
    prepare_output(&args.out)?;
    let stability_params = StabilityParams::default();
    let mut rows = Vec::new();
    for target in &parents {
        let target_labels = target.labels();
        for donor in &parents {
            if std::ptr::eq(target, donor) {
                continue;
            }
            let donor_labels: BTreeSet<Label> = donor.labels();
            for label in &donor_labels {
                let incoming = label_group(donor, label);
                let (offspring, operation, placement) = if target_labels.contains(label) {
                    let removed = label_group(target, label);
                    let params = ExchangeParams::default();
                    let made = fame_geom::exchange(target, &removed, donor, &incoming, &params)?;
                    (made.shape, "exchange", made.placement.mode)
                } else {
                    let site = fame_geom::insertion_site(
                        target,
                        donor,
                        &incoming,
                        &InsertParams::default(),
                    )?;
                    if site.occupied.is_empty() {
                        let made =
                            fame_geom::insert(target, donor, &incoming, &InsertParams::default())?;
                        (made.shape, "insert", PlacementMode::Initial)
                    } else {
                        // The paper: an occupied location means a standard exchange instead.
                        let params = ExchangeParams::default();
                        let made =
                            fame_geom::exchange(target, &site.occupied, donor, &incoming, &params)?;
                        (made.shape, "insert-as-exchange", made.placement.mode)
                    }
                };
                let verdict = fame_geom::stability(&offspring, &stability_params);
                let file = format!("{:03}-{}.glb", rows.len(), sanitize(&offspring.name));
                io::write_glb(&offspring, &args.out.join(&file))?;
                rows.push(Row {
                    file,
                    target: target.name.clone(),
                    donor: donor.name.clone(),
                    operation,
                    label: label.to_string(),
                    placement: match placement {
                        PlacementMode::Refined => "refined",
                        PlacementMode::Initial => "initial",
                    },
                    parts: offspring.parts.len(),
                    labels: offspring.labels().iter().map(|l| l.to_string()).collect(),
                    stable: verdict.stable,
                    support_margin: verdict.margin,
                });
            }
        }
    }
    let summary = Summary {
        population: args.population.clone(),
        parents: parents.iter().map(|p| p.name.clone()).collect(),
        stable: rows.iter().filter(|r| r.stable).count(),
        offspring: rows,
        milliseconds: started.elapsed().as_secs_f64() * 1e3,
    };
    let text =
        serde_json::to_string_pretty(&summary).map_err(|e| crate::CliError::Internal(e.into()))?;
    io::write_atomic(&args.out.join("summary.json"), text.as_bytes())?;
    if json {
        println!("{text}");
    } else {
        print_summary(&summary, &args.out);
    }
    Ok(())
}

/// Creates the output folder, or checks that an existing one was made by `fame demo`.
fn prepare_output(out: &std::path::Path) -> anyhow::Result<()> {
    if out.exists() {
        if !out.join(MARKER).is_file() {
            bail!(
                "{}: exists and was not written by `fame demo`; choose another folder with --out",
                out.display()
            );
        }
        // Remove the previous demo's offspring so that the folder shows this run only.
        for entry in std::fs::read_dir(out).with_context(|| format!("{}", out.display()))? {
            let path = entry?.path();
            if path.extension().is_some_and(|e| e == "glb") {
                std::fs::remove_file(&path).with_context(|| format!("{}", path.display()))?;
            }
        }
    } else {
        std::fs::create_dir_all(out)
            .with_context(|| format!("{}: cannot create", out.display()))?;
    }
    std::fs::write(out.join(MARKER), b"written by fame demo\n")
        .with_context(|| format!("{}", out.join(MARKER).display()))?;
    Ok(())
}

/// A file-name-safe version of a shape name.
fn sanitize(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '~'
            }
        })
        .collect()
}

fn print_summary(summary: &Summary, out: &std::path::Path) {
    println!(
        "population {} ({} parents): {}",
        summary.population,
        summary.parents.len(),
        summary.parents.join(", ")
    );
    println!(
        "{:<5} {:<26} {:<26} {:<19} {:<10} {:<8} {:>5} {:>7}",
        "#", "target", "donor", "operation", "label", "placed", "parts", "stable"
    );
    for (i, row) in summary.offspring.iter().enumerate() {
        println!(
            "{:<5} {:<26} {:<26} {:<19} {:<10} {:<8} {:>5} {:>7}",
            i,
            row.target,
            row.donor,
            row.operation,
            row.label,
            row.placement,
            row.parts,
            if row.stable { "yes" } else { "no" }
        );
    }
    println!(
        "{} offspring, {} stable, in {:.1} ms; written to {} (summary.json and one .glb per offspring)",
        summary.offspring.len(),
        summary.stable,
        summary.milliseconds,
        out.display()
    );
}
