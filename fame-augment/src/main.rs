//! `fame-augment experiment --out DIR`: the paper's data-augmentation experiment on the
//! shipped library (see the crate docs and `docs/augmentation.md`).

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::{Parser, Subcommand};
use fame_augment::experiment::{
    ExperimentConfig, REPORT_FORMAT, RankingModel, Report, load_library, run,
};
use fame_augment::{Task, plot};
use indicatif::{ProgressBar, ProgressStyle};

/// The paper's data-augmentation experiment: PointNet part segmentation of real chairs and
/// tables, trained on real shapes alone and with FAME hybrids or jittered copies added.
#[derive(Parser, Debug)]
#[command(version)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run the experiment and write augmentation.json, augmentation.svg and
    /// augmentation.md into the output folder.
    Experiment(ExperimentArgs),
    /// Rewrite augmentation.svg and augmentation.md from an experiment's
    /// augmentation.json (no training).
    Plot(PlotArgs),
}

#[derive(clap::Args, Debug)]
struct PlotArgs {
    /// The experiment's augmentation.json.
    report: PathBuf,
    /// The output folder (default: the report's folder).
    #[arg(short, long, value_name = "DIR")]
    out: Option<PathBuf>,
}

#[derive(clap::Args, Debug)]
struct ExperimentArgs {
    /// The output folder (created; files in it are replaced).
    #[arg(short, long, value_name = "DIR")]
    out: PathBuf,
    /// The shape library (default: `data/library` beside the sources).
    #[arg(long, value_name = "DIR")]
    library: Option<PathBuf>,
    /// The tasks, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "chair,table")]
    tasks: Vec<Task>,
    /// Network seeds (each training set is trained once per seed).
    #[arg(long, default_value_t = 3, value_name = "N")]
    seeds: u64,
    /// Optimisation steps per network (default 2000).
    #[arg(long, value_name = "N")]
    steps: Option<usize>,
    /// Clouds per training batch (default 8).
    #[arg(long, value_name = "N")]
    batch: Option<usize>,
    /// Points drawn from each cloud of a batch (default 256).
    #[arg(long, value_name = "N")]
    points: Option<usize>,
    /// The shares of the hybrids added, comma-separated (default 0.25,0.5,1).
    #[arg(long, value_delimiter = ',', value_name = "F")]
    fractions: Vec<f64>,
    /// Hybrids per task (default: the paper's 138 chairs and 100 tables).
    #[arg(long, value_name = "N")]
    hybrids: Option<usize>,
    /// The seed of the split, the evolution and the sampling.
    #[arg(long, default_value_t = 0)]
    split_seed: u64,
    /// Rank the hybrids with the shipped knowledge base (trained on every library shape,
    /// test shapes included) instead of one retrained without the test shapes: faster, for
    /// trying things out.
    #[arg(long)]
    shipped_model: bool,
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let outcome = match cli.command {
        Command::Experiment(args) => experiment(&args),
        Command::Plot(args) => replot(&args),
    };
    match outcome {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> anyhow::Result<()> {
    let path = dir.join(name);
    fame_geom::io::write_atomic(&path, bytes)
        .with_context(|| format!("{}: cannot write", path.display()))
}

/// Writes the plot and the table of `report` into `dir`; returns the table.
fn write_figures(report: &Report, dir: &Path) -> anyhow::Result<String> {
    write(dir, "augmentation.svg", plot::svg(report).as_bytes())?;
    let table = plot::markdown(report);
    write(dir, "augmentation.md", table.as_bytes())?;
    Ok(table)
}

fn replot(args: &PlotArgs) -> anyhow::Result<()> {
    let text = std::fs::read_to_string(&args.report)
        .with_context(|| format!("{}: cannot read", args.report.display()))?;
    let report: Report = serde_json::from_str(&text)
        .with_context(|| format!("{}: not an experiment report", args.report.display()))?;
    anyhow::ensure!(
        report.format == REPORT_FORMAT,
        "{}: format: {:?}, not {REPORT_FORMAT:?}",
        args.report.display(),
        report.format
    );
    let dir = match &args.out {
        Some(out) => out.clone(),
        None => args
            .report
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from(".")),
    };
    std::fs::create_dir_all(&dir).with_context(|| format!("{}: cannot create", dir.display()))?;
    print!("{}", write_figures(&report, &dir)?);
    Ok(())
}

fn experiment(args: &ExperimentArgs) -> anyhow::Result<()> {
    anyhow::ensure!(args.seeds >= 1, "--seeds: at least 1");
    let mut config = ExperimentConfig {
        tasks: args.tasks.clone(),
        seeds: (0..args.seeds).collect(),
        hybrids: args.hybrids,
        split_seed: args.split_seed,
        ..ExperimentConfig::default()
    };
    if let Some(steps) = args.steps {
        anyhow::ensure!(steps >= 1, "--steps: at least 1");
        config.train.steps = steps;
    }
    if let Some(batch) = args.batch {
        anyhow::ensure!(batch >= 1, "--batch: at least 1");
        config.train.batch = batch;
    }
    if let Some(points) = args.points {
        anyhow::ensure!(
            (1..=fame_augment::POINTS).contains(&points),
            "--points: between 1 and {}",
            fame_augment::POINTS
        );
        config.train.points = points;
    }
    if !args.fractions.is_empty() {
        config.fractions = args.fractions.clone();
    }
    if args.shipped_model {
        config.ranking_model = RankingModel::Default;
    }
    let library = args
        .library
        .clone()
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/library"));
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("{}: cannot create", args.out.display()))?;
    eprintln!("reading the library {}", library.display());
    let shapes = load_library(&library)?;
    let bar = if std::io::stderr().is_terminal() {
        ProgressBar::new(0)
    } else {
        ProgressBar::hidden()
    };
    if let Ok(style) = ProgressStyle::with_template(
        "{msg:>10} [{bar:30.cyan/blue}] {pos}/{len} {elapsed} (eta {eta})",
    ) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar.set_message("networks");
    let mut say = |line: String| {
        if bar.is_hidden() {
            eprintln!("{line}");
        } else {
            bar.println(line);
        }
    };
    let step = |done: usize, total: usize| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
        if bar.is_hidden() && (done.is_multiple_of(6) || done == total) {
            eprintln!("networks trained: {done}/{total}");
        }
    };
    let report = run(&shapes, &config, &mut say, &step)?;
    bar.finish_and_clear();
    let json = serde_json::to_string_pretty(&report)?;
    write(&args.out, "augmentation.json", json.as_bytes())?;
    let table = write_figures(&report, &args.out)?;
    println!("{table}");
    println!(
        "{} networks in {:.0} s; written to {}",
        report.runs.len(),
        report.seconds,
        args.out.display()
    );
    Ok(())
}
