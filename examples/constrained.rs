//! Constrained evolution (paper, Fig. "constrained"): the mixed set of four is evolved with
//! the labels *placement* and *grasping* (the `holding` label: handles) required on every
//! offspring for G1 and G2; for G3 the user adds *storage* and *rolling*, so G3's offspring
//! carry all four. As in the paper ("included as new preferences into the evolution of all
//! the shapes"), G3 evolves G2's selected shapes together with the initial population (G2's
//! offspring alone carry no wheels). Parents that miss a required label get a part group
//! carrying it inserted (or exchanged for parts that carry no required label), one
//! insertion per missing label.
//!
//! The paper reports 6 offspring for one generation of four shapes with two labels.
//!
//! Run with `cargo run --release -p fame-examples --example constrained` (`--help` for the
//! flags).

use fame_examples::{
    Options, evolve_one, evolve_schedule, labels, load_kb, load_population, print_total,
    top_parents,
};

fn main() -> anyhow::Result<()> {
    let options = Options::from_args(
        "Constrained evolution: placement + grasping for G1 and G2, then storage + rolling added for G3.",
        Options::new("mixed4", 3, 120),
    )?;
    let kb = load_kb()?;
    let parents = load_population(&options.population)?;
    let two = labels(&["placement", "holding"])?;
    let four = labels(&["placement", "holding", "storage", "rolling"])?;
    let schedule = vec![two; options.generations.saturating_sub(1).max(1)];
    let mut evolved = evolve_schedule(parents.clone(), &schedule, &kb, &options)?;
    if options.generations >= 2 {
        let last = evolved
            .last()
            .map(|e| top_parents(&e.generation, options.keep));
        let mut all = last.unwrap_or_default();
        all.extend(parents);
        evolved.push(evolve_one(evolved.len() + 1, &all, &four, &kb, &options)?);
    }
    print_total("constrained", &evolved);
    Ok(())
}
