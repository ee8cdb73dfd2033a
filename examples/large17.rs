//! Scalability in the number of shapes (paper, Fig. "large set"): the 17-shape population
//! (`data/populations/large17.json`: chairs, tables, a desk, shelves, a bench, a TV stand, a
//! dresser, a wheelbarrow, a stroller, a tricycle, a basket, a drying rack, a jar and a
//! rocking horse) evolved three times, with *sitting* + *leaning*, *placement* + *storage*
//! and *rolling* + *grasping* (`holding`) required.
//!
//! The paper's populations have 141, 234 and 258 shapes; one generation took the authors
//! 2.2 h with the simplified matching.
//!
//! Run with `cargo run --release -p fame-examples --example large17` (`--help` for the
//! flags; `--max-offspring 0` evaluates every crossover).

use fame_examples::{Options, evolve_schedule, labels, load_kb, load_population, print_total};

fn main() -> anyhow::Result<()> {
    let options = Options::from_args(
        "The 17-shape population with three pairs of required labels.",
        Options::new("large17", 1, 200),
    )?;
    let kb = load_kb()?;
    let parents = load_population(&options.population)?;
    println!("{}: {} shapes", options.population, parents.len());
    for names in [
        ["sitting", "leaning"],
        ["placement", "storage"],
        ["rolling", "holding"],
    ] {
        println!("== {}", names.join(" + "));
        let schedule = vec![labels(&names)?; options.generations];
        let evolved = evolve_schedule(parents.clone(), &schedule, &kb, &options)?;
        print_total(&names.join(" + "), &evolved);
    }
    Ok(())
}
