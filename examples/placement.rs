//! Part-group exchange and insertion on two shipped library shapes.
//!
//! Gives a table the legs of a chair (exchange of the `support` groups) and a chair the
//! wheels of a wheelbarrow (insertion of the `rolling` group), then prints how each group
//! was placed and whether the offspring stands.
//!
//! Run with `cargo run -p fame-examples --example placement [OUT_DIR]`.

use std::path::{Path, PathBuf};

use anyhow::Context;
use fame_geom::{ExchangeParams, InsertParams, Label, PartId, Shape, io};

fn library_shape(category: &str, name: &str) -> anyhow::Result<Shape> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../data/library")
        .join(category)
        .join(format!("{name}.glb"));
    io::read_glb(&path).with_context(|| format!("loading {}", path.display()))
}

fn group(shape: &Shape, label: &Label) -> Vec<PartId> {
    shape
        .parts
        .iter()
        .filter(|p| p.has_label(label))
        .map(|p| p.id)
        .collect()
}

fn report(shape: &Shape, out: &Path) -> anyhow::Result<()> {
    let verdict = fame_geom::stability(shape, &Default::default());
    let path = out.join(format!("{}.glb", shape.name.replace('+', "_with_")));
    io::write_glb(shape, &path)?;
    println!(
        "  {}: {} parts, labels {:?}, {} (support margin {:.3}); written to {}",
        shape.name,
        shape.parts.len(),
        shape
            .labels()
            .iter()
            .map(|l| l.as_str())
            .collect::<Vec<_>>(),
        if verdict.stable {
            "stable"
        } else {
            "not stable"
        },
        verdict.margin,
        path.display()
    );
    Ok(())
}

fn main() -> anyhow::Result<()> {
    let out = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("fame-placement-example"));
    std::fs::create_dir_all(&out)?;
    let table = library_shape("table", "table_lack_0825")?;
    let chair = library_shape("chair", "chair_antique_chair")?;
    let barrow = library_shape("handcart", "handcart_wheelbarrow")?;

    let legs = group(&chair, &Label::SUPPORT);
    let made = fame_geom::exchange(
        &table,
        &group(&table, &Label::SUPPORT),
        &chair,
        &legs,
        &ExchangeParams::default(),
    )?;
    println!(
        "exchange: the chair's {} legs replace the table's; placement {:?}, {} contact pairs matched, largest refined residual {:.4}",
        legs.len(),
        made.placement.mode,
        made.placement.matches.len(),
        made.placement.refined_max_residual
    );
    report(&made.shape, &out)?;

    let wheels = group(&barrow, &Label::ROLLING);
    let inserted = fame_geom::insert(&chair, &barrow, &wheels, &InsertParams::default())?;
    println!(
        "insertion: the wheelbarrow's wheel goes to {:?} (fallback: {}, anchors {:?})",
        inserted.site.location, inserted.fallback, inserted.site.anchors
    );
    report(&inserted.shape, &out)?;
    Ok(())
}
