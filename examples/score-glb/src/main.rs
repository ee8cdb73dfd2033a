//! `fame-score`: scores a GLB shape with the default FAME knowledge base, as a program that
//! depends on fame-func and fame-geom alone would.
//!
//! ```text
//! cargo run --release -p fame-score-example -- <shape.glb> [--kb <kb.json>] [--simplified]
//! ```
//!
//! It prints the plausibility (the best normalised partial-matching score over the
//! categories), the multi-functionality (the number of categories above 0.9), and per
//! category the whole-shape score and the best part subset with its score. The shape is
//! prepared as `fame import` prepares one (contacts detected, sampled when it has no
//! samples); a shape with no labelled part is scored with weight fields each category model
//! predicts on it.

use std::path::PathBuf;
use std::process::ExitCode;

use fame_func::{Categories, KnowledgeBase, PartialParams, ScoreOptions};

/// The command line.
struct Args {
    shape: PathBuf,
    /// `--kb`: a knowledge base file instead of the built-in one.
    kb: Option<PathBuf>,
    simplified: bool,
}

const USAGE: &str = "usage: fame-score <shape.glb> [--kb <kb.json>] [--simplified]";

fn parse_args() -> Result<Args, String> {
    let mut shape = None;
    let mut kb = None;
    let mut simplified = false;
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        match a.as_str() {
            "--kb" => kb = Some(it.next().ok_or("--kb needs a path")?.into()),
            "--simplified" => simplified = true,
            "-h" | "--help" => return Err(USAGE.into()),
            s if s.starts_with("--") => return Err(format!("unknown option {s}\n{USAGE}")),
            s if shape.is_none() => shape = Some(PathBuf::from(s)),
            s => return Err(format!("unexpected argument {s}\n{USAGE}")),
        }
    }
    Ok(Args {
        shape: shape.ok_or(USAGE)?,
        kb,
        simplified,
    })
}

fn run(args: &Args) -> Result<(), Box<dyn std::error::Error>> {
    let kb = match &args.kb {
        Some(path) => KnowledgeBase::load(path)?,
        None => KnowledgeBase::default_model()?,
    };
    let mut shape = fame_geom::io::read_glb(&args.shape)?;
    fame_func::query::prepare(&mut shape, 0)?;
    let score = ScoreOptions {
        categories: Categories::All,
        ..ScoreOptions::default()
    };
    let params = PartialParams {
        score: score.clone(),
        ..PartialParams::default()
    };
    let m = if args.simplified {
        kb.simplified_match(&shape, &params)?
    } else {
        kb.partial_match(&shape, &params)?
    };
    let whole = kb.scores(&shape, &score)?;
    println!(
        "{}: {} parts, categories {:?}",
        args.shape.display(),
        shape.parts.len(),
        shape
            .categories
            .iter()
            .map(|c| c.as_str())
            .collect::<Vec<_>>()
    );
    if let Some(c) = m.categories.first() {
        println!("weight fields       {}", c.source);
    }
    println!("plausibility        {:.3}", m.plausibility);
    println!("multi-functionality {}", m.multi_functionality);
    println!(
        "{:<14} {:>9} {:>9} {:>9} {:>7}  best subset",
        "category", "raw", "whole", "subset", "stable"
    );
    let mut rows: Vec<_> = m.categories.iter().zip(&whole).collect();
    rows.sort_by(|a, b| b.0.score.total_cmp(&a.0.score));
    for (c, w) in rows {
        let j = c.judged();
        let names: Vec<&str> = j
            .parts
            .iter()
            .filter_map(|&i| shape.parts.get(i).map(|p| p.name.as_str()))
            .collect();
        let subset = if j.parts.len() == shape.parts.len() {
            "all parts".to_string()
        } else {
            names.join(", ")
        };
        println!(
            "{:<14} {:>9.4} {:>9.3} {:>9.3} {:>7}  {}",
            c.category, w.raw, w.normalised, c.score, j.stable, subset
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("fame-score: {e}");
            ExitCode::FAILURE
        }
    }
}
