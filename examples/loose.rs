//! How often the loose-group filter (`ValidityParams::min_tipping_ratio`) would fire on real
//! furniture: every unit of every library shape (`fame_graph::RelationGraph::units`) that
//! rests on top of the parts it touches, with its tipping ratio (the tangent of the angle at
//! which it would tip over). Library shapes are real designs, so a unit below the threshold
//! here is a false positive of the filter, unless the pair of labels (its, and what it rests
//! on) is one that `RestingLabels` allows because a parent rests that way.
//!
//! Then one uncapped generation of the `mixed4` population (the demo's; a geometric
//! fitness, no knowledge base) with the filter off and on, from the same run: how many
//! offspring it removes.
//!
//! Run with `cargo run --release -p fame-examples --example loose`.

use std::path::Path;

use fame_evolve::{
    BoxDiversity, EvolveConfig, RestingLabels, ValidityParams, evolve_generation, tipping_ratio,
};
use fame_examples::Margin;
use fame_geom::{PartMeshes, Shape};

fn main() -> anyhow::Result<()> {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/library");
    let params = ValidityParams::default();
    let mut files = Vec::new();
    for category in std::fs::read_dir(&data)? {
        let category = category?.path();
        if !category.is_dir() {
            continue;
        }
        for file in std::fs::read_dir(&category)? {
            let file = file?.path();
            if file.extension().is_some_and(|e| e == "glb") {
                files.push(file);
            }
        }
    }
    files.sort();
    let (mut units, mut resting, mut loose) = (0usize, 0usize, Vec::new());
    let mut library: Vec<Shape> = Vec::new();
    for file in &files {
        let shape = fame_geom::io::read_glb(file)?;
        library.push(shape.clone());
        let graph = fame_graph::RelationGraph::from_shape(&shape)?;
        let meshes = PartMeshes::new(&shape);
        let tolerance = params.attach_fraction * shape.diagonal();
        for unit in graph.units(&fame_graph::GroupParams::default()) {
            units += 1;
            let group: Vec<usize> = unit.iter().collect();
            if let Some(ratio) = tipping_ratio(&meshes, &group, tolerance, &params.stability) {
                resting += 1;
                if ratio < params.min_tipping_ratio {
                    let names: Vec<&str> = group
                        .iter()
                        .map(|&i| shape.parts[i].name.as_str())
                        .collect();
                    loose.push(format!("  {} {names:?}: ratio {ratio:.3}", shape.name));
                }
            }
        }
    }
    println!(
        "{} library shapes, {units} units, {resting} resting on top of what they touch, {} below the tipping ratio {}:",
        files.len(),
        loose.len(),
        params.min_tipping_ratio
    );
    for line in loose {
        println!("{line}");
    }
    let allowed = RestingLabels::of_shapes(&library, &params, &fame_graph::GroupParams::default());
    println!(
        "pairs (resting label, supporting label) the library's tippy units give: {:?}",
        allowed.pairs().collect::<Vec<_>>()
    );

    let parents = fame_examples::load_population("mixed4")?;
    for (name, ratio) in [("off", 0.0), ("on", params.min_tipping_ratio)] {
        let mut config = EvolveConfig {
            max_offspring: usize::MAX,
            ..EvolveConfig::default()
        };
        config.validity.min_tipping_ratio = ratio;
        let generation = evolve_generation(
            &parents,
            &config,
            &Margin,
            &BoxDiversity { fraction: 0.5 },
            0,
        )?;
        let c = &generation.counts;
        println!(
            "mixed4, one uncapped generation, filter {name}: {} crossovers, {} intersecting, {} detached, {} loose, {} unstable, {} valid",
            c.generated, c.intersecting, c.disconnected, c.loose, c.unstable, c.kept
        );
    }
    Ok(())
}
