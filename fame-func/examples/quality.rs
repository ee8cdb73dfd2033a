//! The functionality models' quality as a user meets it, leave-one-shape-out on the shipped
//! library (see `fame_func::evaluate`): each shape is scored by a knowledge base trained on
//! every other shape, with its categories removed and its labels removed and predicted (the
//! annotated labels in a second column), against broken variants of it.
//!
//! `cargo run --release -p fame-func --example quality -- [--every N] [--min-shapes M] [--whole]
//! [--redescribe] [--no-stable] [--no-whole] [--best-of-all] [--no-classifier]
//! [--normalisation NAME]
//! [--threads T]
//! [--json FILE] [library dir]`
//!
//! `--every N` evaluates every N-th eligible shape; `--min-shapes M` trains a model for the
//! categories of at least M shapes (6, as the shipped knowledge base); `--whole` judges plausibility by the
//! whole-shape score instead of partial matching; `--redescribe` describes every subset of
//! the partial matching as a shape of its own; `--no-stable` and `--no-whole` drop the
//! stability requirement and the connected-piece weighting of partial matching;
//! `--best-of-all` judges a shape by the best score of every model instead of by its most
//! probable category; `--no-classifier` drops the joint category classifier (each model's
//! own calibration names the most probable category).

use std::path::{Path, PathBuf};

use fame_func::evaluate::{EvalOptions, evaluate};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut options = EvalOptions::default();
    // As the shipped knowledge base is trained (`fame train`'s default): a category of fewer
    // shapes has no model, so it is neither a query nor a candidate.
    options.train.min_shapes = 6;
    let mut root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/library");
    let mut json: Option<PathBuf> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--every" => options.every = args.next().ok_or("--every needs a number")?.parse()?,
            "--threads" => {
                options.threads = args.next().ok_or("--threads needs a number")?.parse()?
            }
            "--min-shapes" => {
                options.train.min_shapes =
                    args.next().ok_or("--min-shapes needs a number")?.parse()?
            }
            "--whole" => options.partial = false,
            "--best-of-all" => options.matching.classify_unknown = false,
            "--no-classifier" => options.joint_classifier = false,
            "--redescribe" => options.matching.redescribe = true,
            "--no-stable" => options.matching.require_stable = false,
            "--no-whole" => options.matching.whole_object = false,
            "--normalisation" => {
                let name = args.next().ok_or("--normalisation needs a name")?;
                options.train.normalisation = fame_func::Normalisation::ALL
                    .into_iter()
                    .find(|n| format!("{n:?}").eq_ignore_ascii_case(&name))
                    .ok_or_else(|| format!("unknown normalisation {name}"))?;
            }
            "--json" => json = Some(PathBuf::from(args.next().ok_or("--json needs a file")?)),
            _ => root = PathBuf::from(a),
        }
    }
    let files = fame_geom::io::find_glb_files(&root)?;
    let shapes = files
        .iter()
        .map(|p| fame_geom::io::read_glb(p))
        .collect::<Result<Vec<_>, _>>()?;
    let t = std::time::Instant::now();
    let evaluation = evaluate(&shapes, &options)?;
    println!(
        "{} shapes in {}; evaluated in {:.1?} on {} threads (plausibility by {})\n",
        shapes.len(),
        root.display(),
        t.elapsed(),
        options.threads,
        if options.partial {
            "reverse beam-search partial matching"
        } else {
            "the whole-shape score"
        }
    );
    print!("{}", evaluation.report());
    if let Some(path) = json {
        fame_geom::io::write_atomic(&path, serde_json::to_string_pretty(&evaluation)?.as_bytes())?;
        println!("records written to {}", path.display());
    }
    Ok(())
}
