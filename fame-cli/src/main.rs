//! The `fame` command: import, inspect and evolve segmented 3D shapes.
//!
//! Exit codes: 0 on success, 1 for a user error (bad input, a missing file; the message
//! names the file and the field), 2 for an internal error.

mod check;
mod data;
mod demo;
mod evolve;
mod export;
mod gallery;
mod inspect;
mod library;
mod progress;
mod render;
mod score;
#[cfg(feature = "serve")]
mod serve;
mod shards;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// The `fame` binary's allocator: mimalloc gives freed memory back to the system, where
/// glibc's malloc keeps the peak of a generation's many short-lived offspring meshes.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// FAME-rs: functionality-aware evolution of segmented 3D shapes.
#[derive(Parser, Debug)]
#[command(name = "fame", version, about, long_about = None)]
struct Cli {
    /// The shipped data folder (default: $FAME_DATA, else ./data, else the one beside the
    /// sources this binary was built from).
    #[arg(long, global = true, value_name = "DIR")]
    data: Option<PathBuf>,
    /// Print machine-readable JSON instead of text.
    #[arg(long, global = true)]
    json: bool,
    /// Say more on stderr: -v what the libraries report (info), -vv debug, -vvv trace.
    /// Warnings are always shown; RUST_LOG (for example `fame_evolve=debug`), when set,
    /// decides instead.
    #[arg(short, long, global = true, action = clap::ArgAction::Count)]
    verbose: u8,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// The main job on the shipped data: evolve a demo population for two generations with
    /// the default knowledge base, and write the run and its design gallery.
    Demo(demo::DemoArgs),
    /// (Re)write the static design gallery of a run directory: RUN/index.html, thumbnails
    /// and an offline 3D viewer.
    Gallery(gallery::GalleryArgs),
    /// Evolve a population (the paper's Algorithm 1) into a run directory with its gallery,
    /// or resume a run.
    Evolve(evolve::EvolveArgs),
    /// Make a run's next generation from the fragments of `fame evolve --resume RUN --shards
    /// N --shard K` (every K): the same generation one process makes, recorded in the run.
    Merge(shards::MergeArgs),
    /// Train a knowledge base of category functionality models on a shape library.
    Train(evolve::TrainArgs),
    /// Print the parts, labels, contacts and stability of shape files.
    Info(inspect::InfoArgs),
    /// Import OBJ (+ JSON sidecar), GLB/glTF, IKEA MJCF or OFF (+ .seg) files into canonical
    /// GLB files, with detected contacts and surface samples.
    Import(inspect::ImportArgs),
    /// Build the shipped shape library from its sources and annotations.
    Library(library::LibraryArgs),
    /// Score shapes with a knowledge base: plausibility, multi-functionality, per-category
    /// scores and the best partial match (the part subset that scores best).
    Score(score::ScoreArgs),
    /// Check that every part of shape files can do its job where it sits (wheels on the
    /// ground, seats free above, no floating pieces, nothing perched or run through), the
    /// tests the evolution applies to every offspring.
    Check(check::CheckArgs),
    /// Export a run's offspring (or shape files) as GLB, OBJ or labelled point clouds (one
    /// label per point) for data augmentation.
    Export(export::ExportArgs),
    /// Serve a run's gallery on 127.0.0.1; picking parents and pressing "Evolve" in the page
    /// evolves the next generation.
    #[cfg(feature = "serve")]
    Serve(serve::ServeArgs),
    /// Render shaded PNG thumbnails of shape files, parts coloured by label.
    Render(render::RenderArgs),
}

/// An error with its exit code.
#[derive(Debug)]
pub(crate) enum CliError {
    /// Bad input or usage: exit code 1.
    User(anyhow::Error),
    /// A bug or an unexpected failure: exit code 2.
    Internal(anyhow::Error),
}

impl<E: Into<anyhow::Error>> From<E> for CliError {
    fn from(error: E) -> Self {
        CliError::User(error.into())
    }
}

/// The result type of the subcommands.
pub(crate) type CliResult<T = ()> = Result<T, CliError>;

/// Prints `value` as pretty JSON on stdout (the `--json` output of a command).
pub(crate) fn print_json<T: serde::Serialize>(value: &T) -> CliResult {
    let text = serde_json::to_string_pretty(value).map_err(|e| CliError::Internal(e.into()))?;
    println!("{text}");
    Ok(())
}

/// Prints `--help` and `--version` (exit 0), or a bad command line as one line (exit 1).
fn usage_error(error: &clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    match error.kind() {
        ErrorKind::DisplayHelp
        | ErrorKind::DisplayVersion
        | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            let _ = error.print();
            if error.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                ExitCode::from(1)
            } else {
                ExitCode::SUCCESS
            }
        }
        _ => {
            // clap's message up to its first blank line, on one line.
            let text = error.to_string();
            let message: Vec<&str> = text
                .lines()
                .take_while(|l| !l.trim().is_empty())
                .map(str::trim)
                .collect();
            let message = message.join(" ");
            let message = message.strip_prefix("error: ").unwrap_or(&message);
            eprintln!("error: {message} (see --help)");
            ExitCode::from(1)
        }
    }
}

/// Installs the subscriber that prints the libraries' `tracing` events on stderr: warnings
/// and errors, more with `-v`, or what `RUST_LOG` selects.
fn init_logging(verbose: u8) {
    use tracing_subscriber::EnvFilter;
    let level = match verbose {
        0 => "warn",
        1 => "info",
        2 => "debug",
        _ => "trace",
    };
    let filter = match std::env::var("RUST_LOG") {
        Ok(spec) if !spec.trim().is_empty() => EnvFilter::try_new(&spec).unwrap_or_else(|e| {
            eprintln!("warning: RUST_LOG={spec:?} is not a filter ({e}); using {level:?}");
            EnvFilter::new(level)
        }),
        _ => EnvFilter::new(level),
    };
    tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_target(false)
        .without_time()
        .init();
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(error) => return usage_error(&error),
    };
    init_logging(cli.verbose);
    let data = data::DataDir::locate(cli.data.as_deref());
    let outcome = std::panic::catch_unwind(|| match &cli.command {
        Command::Demo(args) => demo::run(args, &data, cli.json),
        Command::Gallery(args) => gallery::run(args, cli.json),
        Command::Info(args) => inspect::info(args, cli.json),
        Command::Evolve(args) => evolve::evolve(args, &data, cli.json).map(|_| ()),
        Command::Merge(args) => shards::merge(args, cli.json),
        Command::Train(args) => evolve::train(args, &data, cli.json),
        Command::Import(args) => inspect::import(args, cli.json),
        Command::Library(args) => library::run(args, &data, cli.json),
        Command::Render(args) => render::run(args),
        Command::Score(args) => score::run(args, cli.json),
        Command::Check(args) => check::run(args, cli.json),
        Command::Export(args) => export::run(args, cli.json),
        #[cfg(feature = "serve")]
        Command::Serve(args) => serve::run(args, cli.json),
    });
    match outcome {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(CliError::User(error))) => {
            eprintln!("error: {error:#}");
            ExitCode::from(1)
        }
        Ok(Err(CliError::Internal(error))) => {
            eprintln!("internal error: {error:#}");
            ExitCode::from(2)
        }
        Err(_) => {
            eprintln!("internal error: the command panicked (please report this)");
            ExitCode::from(2)
        }
    }
}
