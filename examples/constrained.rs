//! Constrained evolution (paper, Fig. "constrained"): the mixed set of four is evolved with
//! the labels *placement* and *grasping* (the `holding` label: handles) required on every
//! offspring for G1 and G2; for G3 the user adds *storage* and *rolling*, so G3's offspring
//! carry all four. Parents that miss a required label get a part group carrying it inserted
//! (or exchanged for parts that carry no required label), one insertion per missing label.
//!
//! The paper reports 6 offspring for one generation of four shapes with two labels.
//!
//! Run with `cargo run --release -p fame-examples --example constrained` (`--help` for the
//! flags).

use fame_examples::{Options, evolve_schedule, labels, load_kb, load_population, print_total};

fn main() -> anyhow::Result<()> {
    let options = Options::from_args(
        "Constrained evolution: placement + grasping for G1 and G2, then storage + rolling added for G3.",
        Options::new("mixed4", 3, 300),
    )?;
    let kb = load_kb()?;
    let parents = load_population(&options.population)?;
    let two = labels(&["placement", "holding"])?;
    let four = labels(&["placement", "holding", "storage", "rolling"])?;
    let mut schedule = vec![two; options.generations.saturating_sub(1).max(1)];
    if options.generations >= 2 {
        schedule.push(four);
    }
    let evolved = evolve_schedule(parents, &schedule, &kb, &options)?;
    print_total("constrained", &evolved);
    Ok(())
}
