//! Scalability in the number of constraints (paper, Fig. "multi-func"): one population
//! evolved three times, with 2, 3 and 5 required labels — *sitting* + *leaning*; then
//! *placement* too; then *rolling* and *grasping* (`holding`) as well, which asks for chairs
//! one can sit on, lean against, put things on, roll and hold. The population
//! (`data/populations/unknown.json`: a kick scooter, a chair, a table, a stroller) has every
//! one of these labels; a parent missing several gets one insertion per missing label.
//!
//! Run with `cargo run --release -p fame-examples --example label_constraints` (`--help`
//! for the flags; `--generations` applies to each of the three settings).

use fame_examples::{Options, evolve_schedule, labels, load_kb, load_population, print_total};

fn main() -> anyhow::Result<()> {
    let options = Options::from_args(
        "Evolution constrained by 2, 3 and 5 labels.",
        Options::new("unknown", 1, 400),
    )?;
    let kb = load_kb()?;
    let parents = load_population(&options.population)?;
    for names in [
        &["sitting", "leaning"][..],
        &["sitting", "leaning", "placement"],
        &["sitting", "leaning", "placement", "rolling", "holding"],
    ] {
        let required = labels(names)?;
        println!("== {} labels: {}", names.len(), names.join(" + "));
        let schedule = vec![required; options.generations];
        let evolved = evolve_schedule(parents.clone(), &schedule, &kb, &options)?;
        print_total(&format!("{} labels", names.len()), &evolved);
    }
    Ok(())
}
