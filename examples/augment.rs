//! Data augmentation (paper, "Application to data augmentation"): 7 chairs and 9 shapes of
//! other classes (`data/populations/augment16.json`) evolved with the chair's functions
//! (*sitting* + *leaning*) required, so every offspring is a hybrid chair; each kept
//! offspring is exported as a labelled point cloud of 2048 points (binary PLY: position,
//! normal, part id, label id, semantic part name id; `fame_geom::io::write_points_ply`) for
//! segmentation training.
//!
//! The paper evolved 138 hybrid chairs from this kind of set. With `--population
//! augment_tables15` (10 tables and 5 others) the table's functions (*placement* +
//! *support*) are required instead, so every offspring is a hybrid table.
//!
//! Run with `cargo run --release -p fame-examples --example augment` (`--help` for the
//! flags; `--out DIR` picks the folder, `--generations N` evolves further).

use std::path::Path;

use anyhow::Context;
use fame_examples::{Options, evolve_one, labels, load_kb, load_population, top_parents};

/// Points per exported cloud (PointNet's usual input size).
const POINTS: usize = 2048;

fn main() -> anyhow::Result<()> {
    let mut defaults = Options::new("augment16", 1, 200);
    defaults.out = None;
    let options = Options::from_args(
        "Hybrid chairs from 7 chairs and 9 other shapes (or hybrid tables from \
         --population augment_tables15), exported as labelled point clouds.",
        defaults,
    )?;
    let out = options.out.clone().unwrap_or_else(|| {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../target")
            .join(&options.population)
    });
    std::fs::create_dir_all(&out).with_context(|| format!("{}: cannot create", out.display()))?;
    let kb = load_kb()?;
    // The table set asks for a table's functions, every other set for a chair's.
    let required = if options.population == "augment_tables15" {
        labels(&["placement", "support"])?
    } else {
        labels(&["sitting", "leaning"])?
    };
    let mut parents = load_population(&options.population)?;
    let mut written = 0;
    for index in 1..=options.generations {
        let evolved = evolve_one(index, &parents, &required, &kb, &options)?;
        for ranked in &evolved.generation.offspring {
            let mut shape = ranked.offspring.shape.clone();
            // A fresh, evenly spread sampling of exactly POINTS points (the offspring's own
            // samples came from its parents and do not add up to POINTS).
            fame_geom::sample_surface(&mut shape, POINTS, options.seed ^ written as u64);
            let points = fame_geom::io::shape_points(&shape);
            anyhow::ensure!(
                points.len() == POINTS,
                "{}: {} points",
                shape.name,
                points.len()
            );
            fame_geom::io::write_points_ply(&points, &out.join(format!("{}.ply", shape.name)))?;
            written += 1;
        }
        parents = top_parents(&evolved.generation, options.keep);
        if parents.len() < 2 {
            break;
        }
    }
    println!(
        "augment: {written} labelled point clouds of {POINTS} points in {}",
        out.display()
    );
    Ok(())
}
