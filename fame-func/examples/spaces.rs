//! Functional spaces on the shipped library: what is learned per category and label, and
//! how well the learned spaces tell a real shape from one whose space is filled,
//! leave-one-shape-out, against the hand-made boxes (`fame_func::spaces_eval`).
//!
//! `cargo run --release -p fame-func --example spaces -- [--min-shapes M] [--json FILE]
//! [library dir]`
//!
//! Prints the spaces of the default knowledge base, the evaluation table (the one in
//! `docs/algorithms.md`), the real patches the learned check judges obstructed, the
//! learned verdicts at other thresholds, and, for every shipped shape, the spaces of its own
//! category that its whole shape obstructs.

use std::path::{Path, PathBuf};

use fame_func::obstruction::FunctionalSpaces;
use fame_func::spaces::{REGIONS, cell_count, region_cells};
use fame_func::spaces_eval::evaluate_spaces;
use fame_func::{FunctionalityModel, KnowledgeBase};
use fame_graph::PartSet;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/library");
    let mut min_shapes = 6;
    let mut json: Option<PathBuf> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--min-shapes" => {
                min_shapes = args.next().ok_or("--min-shapes needs a number")?.parse()?
            }
            "--json" => json = Some(PathBuf::from(args.next().ok_or("--json needs a file")?)),
            _ => root = PathBuf::from(a),
        }
    }
    let files = fame_geom::io::find_glb_files(&root)?;
    let shapes = files
        .iter()
        .map(|f| fame_geom::io::read_glb(f))
        .collect::<Result<Vec<_>, _>>()?;
    println!("{} shapes from {}", shapes.len(), root.display());

    let kb = KnowledgeBase::default_model()?;
    println!("\nLearned spaces of the default knowledge base (cells per region: {REGIONS:?}):\n");
    println!("| category | label | source | shapes | patches | cells | per region |");
    println!("|---|---|---|---|---|---|---|");
    for m in &kb.models {
        for s in m.functional_spaces() {
            let per: Vec<String> = (0..REGIONS.len())
                .map(|r| {
                    region_cells(r)
                        .filter(|&c| s.cells[c / 64] & (1 << (c % 64)) != 0)
                        .count()
                        .to_string()
                })
                .collect();
            println!(
                "| {} | {} | {} | {} | {} | {} | {} |",
                m.category,
                s.label,
                if s.pooled { "pooled" } else { "own" },
                s.shapes,
                s.patches,
                cell_count(&s.cells),
                per.join(" / ")
            );
        }
        let missing: Vec<&str> = m
            .patch_labels
            .iter()
            .filter(|l| fame_func::spaces::has_space(l))
            .filter(|l| !m.spaces.iter().any(|s| &s.label == *l))
            .map(|l| l.as_str())
            .collect();
        if !missing.is_empty() {
            println!(
                "| {} | {} | none (box or nothing) | | | | |",
                m.category,
                missing.join(", ")
            );
        }
    }

    let t = std::time::Instant::now();
    let eval = evaluate_spaces(&shapes, min_shapes);
    println!(
        "\nLeave-one-shape-out, categories of at least {min_shapes} shapes ({:.1} s):\n",
        t.elapsed().as_secs_f64()
    );
    print!("{}", eval.table());
    println!("\nReal patches the learned check judges obstructed (leave-one-shape-out):");
    for (shape, label) in eval.false_alarms() {
        println!("- {shape}: {label}");
    }

    println!(
        "\nShipped shapes whose whole shape obstructs a space of its own category (default knowledge base):"
    );
    let mut n = 0;
    for shape in &shapes {
        let Some(m) = shape.categories.first().and_then(|c| kb.model(c.as_str())) else {
            continue;
        };
        let spaces = FunctionalSpaces::new(shape);
        let check = spaces.check(&m.patch_labels, &m.spaces);
        for v in check.verdicts(&spaces, PartSet::first_n(shape.parts.len())) {
            if v.obstructed {
                n += 1;
                let names: Vec<&str> = v
                    .parts
                    .iter()
                    .map(|&p| shape.parts[p].name.as_str())
                    .collect();
                // The parts that block it on their own.
                let own = PartSet::from_indices(v.parts.iter().copied());
                let blockers: Vec<&str> = (0..shape.parts.len())
                    .filter(|p| !v.parts.contains(p))
                    .filter(|&p| {
                        let mut set = own;
                        set.insert(p);
                        check.verdicts(&spaces, set).iter().any(|w| {
                            w.parts == v.parts && w.label == v.label && w.obstruction > 0.0
                        })
                    })
                    .map(|p| shape.parts[p].name.as_str())
                    .collect();
                println!(
                    "- {} ({}): {} space of {} obstructed {:.2} ({:?}), by {}",
                    shape.name,
                    m.category,
                    v.label,
                    names.join(", "),
                    v.obstruction,
                    v.kind,
                    blockers.join(", ")
                );
            }
        }
    }
    println!("{n} obstructed spaces");
    println!(
        "\nThe learned spaces' verdicts at other thresholds (patches judged by a learned or pooled space; the default is {:.3}):\n",
        fame_func::spaces::OBSTRUCTED_FRACTION
    );
    println!("| threshold | detected | false alarms |\n|---|---|---|");
    let learned: Vec<_> = eval
        .records
        .iter()
        .filter(|r| {
            r.kind
                .is_some_and(|k| k != fame_func::obstruction::SpaceKind::Box)
        })
        .collect();
    let broken = learned.iter().map(|r| r.broken.len()).sum::<usize>().max(1);
    for t in [0.1, 0.2, 0.25, 1.0 / 3.0, 0.4, 0.5] {
        let detected = learned
            .iter()
            .flat_map(|r| &r.broken)
            .filter(|b| b.1[0] > t)
            .count();
        let alarms = learned.iter().filter(|r| r.real[0] > t).count();
        println!(
            "| {t:.3} | {:.1} % | {:.1} % |",
            100.0 * detected as f64 / broken as f64,
            100.0 * alarms as f64 / learned.len().max(1) as f64
        );
    }
    if let Some(path) = json {
        std::fs::write(&path, serde_json::to_string_pretty(&eval)?)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
