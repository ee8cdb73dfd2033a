//! Unconstrained evolution (paper, Fig. "unconstrained"): a mixed set of four shapes — a
//! chair, a shelf, a handcart and a table (`data/populations/mixed4.json`) — evolved over
//! three generations with no label constraint. Every generation exchanges every part group
//! of each parent for every part group of each other parent, filters the offspring,
//! keeps the most diverse half (LFD) and ranks it by functional plausibility; the four best
//! become the next parents.
//!
//! The paper reports 31 offspring for its first generation from four shapes with a pool of
//! 17 part groups, and 78 / 113 / 52 (first set) and 31 / 96 / 45 (second set, with an
//! unknown-category toy: try `--population unknown`) over three generations.
//!
//! Run with `cargo run --release -p fame-examples --example unconstrained` (add `--help`
//! for the flags; `--max-offspring 0` lifts the cap on crossovers per generation).

use std::collections::BTreeSet;

use fame_examples::{Options, evolve_schedule, load_kb, load_population, print_total};

fn main() -> anyhow::Result<()> {
    let options = Options::from_args(
        "Unconstrained evolution of a mixed set of four over three generations.",
        Options::new("mixed4", 3, 100),
    )?;
    let kb = load_kb()?;
    let parents = load_population(&options.population)?;
    println!(
        "{}: {}",
        options.population,
        parents
            .iter()
            .map(|p| p.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    );
    let schedule = vec![BTreeSet::new(); options.generations];
    let evolved = evolve_schedule(parents, &schedule, &kb, &options)?;
    print_total("unconstrained", &evolved);
    Ok(())
}
