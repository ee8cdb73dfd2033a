//! Process CPU time of partial matching per offspring, next to the baseline, for a shared
//! (loaded) machine where criterion's wall-clock figures are inflated by other processes.
//! Linux only (reads `/proc/self/stat`).
//!
//! `cargo run --release -p fame-func --example partial_timing [-- [--predicted | --labels]
//! [--all-categories] <shape name | all> [iterations]]`
//! (`SKIP_BASELINE=1` leaves the slow baseline out, `ONLY_MATCH=1` the breakdown too).

use std::path::Path;
use std::time::Instant;

use fame_func::obstruction::FunctionalSpaces;
use fame_func::{Categories, KnowledgeBase, PartialParams, Patches, Query, SubsetScorer, baseline};

/// User + system CPU seconds of this process, if `/proc/self/stat` can be read.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name in parentheses; utime and stime are fields 14 and 15.
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

fn time<T>(label: &str, iters: usize, mut f: impl FnMut() -> T) {
    let (c0, t0) = (cpu_seconds(), Instant::now());
    for _ in 0..iters {
        std::hint::black_box(f());
    }
    let wall = t0.elapsed().as_secs_f64() / iters as f64;
    match (c0, cpu_seconds()) {
        (Some(a), Some(b)) => println!(
            "{label:<40} cpu {:>8.2} ms   wall {:>8.2} ms",
            (b - a) / iters as f64 * 1e3,
            wall * 1e3
        ),
        _ => println!("{label:<40} wall {:>8.2} ms", wall * 1e3),
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut params = PartialParams::default();
    let mut positional = Vec::new();
    for a in std::env::args().skip(1) {
        match a.as_str() {
            "--predicted" => params.score.patches = Patches::Predicted,
            "--labels" => params.score.patches = Patches::Labels,
            "--all-categories" => params.score.categories = Categories::All,
            _ => positional.push(a),
        }
    }
    let mut args = positional.into_iter();
    let name = args.next().unwrap_or_else(|| "chair_agam_0005".to_string());
    let iters: usize = args.next().map(|a| a.parse()).transpose()?.unwrap_or(40);
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let kb = KnowledgeBase::default_model()?;
    let files = fame_geom::io::find_glb_files(&root.join("data/library"))?;
    let shapes: Vec<_> = files
        .iter()
        .filter_map(|p| fame_geom::io::read_glb(p).ok())
        .collect();
    if name == "all" {
        // The mean over the whole library, each shape `iters` times.
        let parts: usize = shapes.iter().map(|s| s.parts.len()).sum();
        println!(
            "{} library shapes, {:.1} parts on average; per shape:",
            shapes.len(),
            parts as f64 / shapes.len() as f64
        );
        let mut k = 0;
        time("partial_match (library mean)", iters * shapes.len(), || {
            k += 1;
            kb.partial_match(&shapes[k % shapes.len()], &params)
        });
        return Ok(());
    }
    let shape = shapes
        .into_iter()
        .find(|s| s.name == name)
        .ok_or_else(|| format!("no library shape named {name}"))?;
    let models = params.score.categories.models(&(&kb).into(), &shape);
    println!(
        "{}: {} parts, {} of {} models, fields {:?}, {iters} iterations",
        shape.name,
        shape.parts.len(),
        models.len(),
        kb.models.len(),
        params.score.patches
    );
    time("partial_match", iters, || kb.partial_match(&shape, &params));
    if std::env::var_os("ONLY_MATCH").is_some() {
        return Ok(());
    }
    time(
        "  Query::new (descriptors, predictor inputs)",
        iters,
        || Query::new(&shape, &params.score),
    );
    let query = Query::new(&shape, &params.score)?;
    time(
        "  SubsetScorer::for_query (fields, pair histograms)",
        iters,
        || SubsetScorer::for_query(&kb, &query, &models),
    );
    time("  FunctionalSpaces::new", iters, || {
        FunctionalSpaces::new(&shape)
    });
    time("  RelationGraph::from_shape", iters, || {
        fame_graph::RelationGraph::from_shape(&shape)
    });
    time("  PartSupportCache::new", iters, || {
        fame_geom::PartSupportCache::new(&shape, &params.stability)
    });
    if std::env::var_os("SKIP_BASELINE").is_none() {
        // The baseline scores every model with labels and leaves nothing out.
        time(
            "baseline::partial_match (all models, labels)",
            iters.div_ceil(4),
            || baseline::partial_match(&kb, &shape, &params),
        );
    }
    Ok(())
}
