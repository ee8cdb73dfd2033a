//! The judged set (`data/judged/`, `../shared/design/HUMAN-REVIEW.md`): offspring people
//! judged from renders, kept as small GLB files with their letters.
//!
//! `pack`: adds judged shapes to the set. Each shape is read, its surface samples and
//! sample fields dropped (they are drawn again, with seed 0, when the file is loaded, and its
//! contacts detected again), each part's mesh decimated to at most `--max-triangles`
//! triangles (default 256, `fame_geom::decimate_mesh`: the set must stay small),
//! and written as `OUT/shapes/<id>.glb`; `OUT/judged.tsv` gets a row per shape: its id, the
//! run it came from, its rank there, the split (`tune` or `test`), the judges' letters and
//! their reasons.
//!
//! ```text
//! cargo run --release -p fame-examples --example judged -- pack --key KEY.tsv --split tune \
//!     --out data/judged ANSWERS.tsv...
//! ```
//!
//! `eval`: the figures of a knowledge base's whole-shape plausibility against the letters
//! (`fame_func::judged::figures`): ranking AUC (and the paper's rule's), Spearman's rho,
//! calibration, what `fame check` rejects, and per run the plausible share and the top 12.
//!
//! ```text
//! cargo run --release -p fame-examples --example judged -- eval --split test
//! ```
//!
//! `KEY.tsv` holds `id, run, file, rank` per line (as the review sheets' key); each
//! `ANSWERS.tsv` one judge's `id, letter, reason` per line.

use std::collections::BTreeMap;
use std::path::PathBuf;

use anyhow::{Context, bail};

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        Some("pack") => pack(&args[1..]),
        Some("eval") => eval(&args[1..]),
        _ => bail!(
            "usage: judged pack --key KEY.tsv --split tune|test --out DIR [--max-triangles N] ANSWERS.tsv...\n       judged eval [--dir DIR] [--split tune|test|all] [--model MODEL] [--json]"
        ),
    }
}

fn pack(args: &[String]) -> anyhow::Result<()> {
    let (mut key, mut split, mut out, mut max_triangles) = (None, None, None, 256usize);
    let mut answers = Vec::new();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--key" => key = it.next().map(PathBuf::from),
            "--split" => split = it.next().cloned(),
            "--out" => out = it.next().map(PathBuf::from),
            "--max-triangles" => max_triangles = it.next().context("--max-triangles N")?.parse()?,
            other => answers.push(PathBuf::from(other)),
        }
    }
    let (key, split, out) = (
        key.context("--key")?,
        split.context("--split")?,
        out.context("--out")?,
    );
    if split != "tune" && split != "test" {
        bail!("--split: tune or test, not {split:?}");
    }
    let mut letters: BTreeMap<String, Vec<(String, String)>> = BTreeMap::new();
    for file in &answers {
        let text = std::fs::read_to_string(file).with_context(|| file.display().to_string())?;
        let mut seen = std::collections::BTreeSet::new();
        for line in text.lines() {
            let f: Vec<&str> = line.split('\t').collect();
            if f.len() < 2 || !seen.insert(f[0].to_string()) {
                continue;
            }
            let letter = f[1].trim().to_uppercase();
            if !["P", "B", "I"].contains(&letter.as_str()) {
                bail!(
                    "{}: {}: letter {letter:?} is not P, B or I",
                    file.display(),
                    f[0]
                );
            }
            letters
                .entry(f[0].to_string())
                .or_default()
                .push((letter, f.get(2).unwrap_or(&"").trim().to_string()));
        }
    }
    std::fs::create_dir_all(out.join("shapes"))?;
    let table = out.join("judged.tsv");
    let mut rows = if table.exists() {
        std::fs::read_to_string(&table)?
    } else {
        "id\trun\trank\tsplit\tletters\treasons\n".to_string()
    };
    let text = std::fs::read_to_string(&key).with_context(|| key.display().to_string())?;
    let mut packed = 0;
    for line in text.lines() {
        let f: Vec<&str> = line.split('\t').collect();
        let [id, run, file, rank] = f[..] else {
            bail!(
                "{}: a line needs id, run, file and rank: {line:?}",
                key.display()
            );
        };
        let Some(judged) = letters.get(id) else {
            bail!("{}: no judge gave a letter to {id}", key.display());
        };
        if judged.len() != answers.len() {
            bail!(
                "{id}: {} letters from {} judges",
                judged.len(),
                answers.len()
            );
        }
        let mut shape = fame_geom::io::read_glb(std::path::Path::new(file))?;
        for part in &mut shape.parts {
            part.samples.clear();
            part.sample_fields.clear();
        }
        // Contacts are detected again when the file is loaded, as for any unsampled shape.
        shape.contacts.clear();
        for part in &mut shape.parts {
            if let Some((mesh, _)) = fame_geom::decimate_mesh(&part.mesh, max_triangles) {
                part.mesh = mesh;
            }
        }
        shape.drop_to_ground();
        shape.name = id.to_string();
        fame_geom::io::write_glb(&shape, &out.join("shapes").join(format!("{id}.glb")))?;
        let l: String = judged.iter().map(|(l, _)| l.as_str()).collect();
        let reasons: Vec<&str> = judged.iter().map(|(_, r)| r.as_str()).collect();
        rows.push_str(&format!(
            "{id}\t{run}\t{rank}\t{split}\t{l}\t{}\n",
            reasons.join(" | ")
        ));
        packed += 1;
    }
    fame_geom::io::write_atomic(&table, rows.as_bytes())?;
    println!("packed {packed} shapes into {}", out.display());
    Ok(())
}

fn eval(args: &[String]) -> anyhow::Result<()> {
    let (mut dir, mut split, mut model, mut json) = (
        fame_examples::data_dir().join("judged"),
        "test".to_string(),
        None,
        false,
    );
    let mut it = args.iter();
    while let Some(a) = it.next() {
        match a.as_str() {
            "--dir" => dir = it.next().context("--dir DIR")?.into(),
            "--split" => split = it.next().context("--split")?.clone(),
            "--model" => model = Some(PathBuf::from(it.next().context("--model MODEL")?)),
            "--json" => json = true,
            other => bail!("eval: unknown argument {other:?}"),
        }
    }
    let kb = match &model {
        Some(path) => fame_func::KnowledgeBase::load(path)?,
        None => fame_func::KnowledgeBase::default_model()?,
    };
    let judged: Vec<fame_func::judged::JudgedShape> = fame_func::judged::read(&dir)?
        .into_iter()
        .filter(|j| match split.as_str() {
            "tune" => j.split == fame_func::judged::Split::Tune,
            "test" => j.split == fame_func::judged::Split::Test,
            _ => true,
        })
        .collect();
    let scored = fame_examples::score_judged(&kb, &judged)?;
    let figures = fame_func::judged::figures(&judged, &scored);
    if json {
        println!("{}", serde_json::to_string_pretty(&figures)?);
        return Ok(());
    }
    let [n, p, i] = figures.counts;
    println!("{n} judged shapes ({split}): {p} plausible, {i} implausible");
    println!(
        "ranking AUC {:.3} ({:.3} without tables-only runs); the paper's rule {:.3} ({:.3})",
        figures.auc,
        figures.auc_without_tables,
        figures.paper_auc,
        figures.paper_auc_without_tables
    );
    println!(
        "Spearman's rho {:.3}; multi-functionality AUC {:.3}; expected calibration error {:.3}; median plausibility of implausible shapes {:.3}",
        figures.spearman, figures.multi_functionality_auc, figures.ece, figures.median_implausible
    );
    println!(
        "fame check rejects {:.0} % of implausible shapes, {:.0} % of plausible ones",
        100.0 * figures.check_rejects_implausible,
        100.0 * figures.check_rejects_plausible
    );
    println!("reliability: predicted -> observed (shapes)");
    for b in &figures.reliability {
        println!(
            "  [{:.1}, {:.1}): {:.2} -> {:.2} ({})",
            b.range[0], b.range[1], b.predicted, b.observed, b.count
        );
    }
    println!(
        "{:<34} {:>6} {:>6} {:>10} {:>12}",
        "run", "judged", "mean", "plausible", "top 12"
    );
    for r in &figures.runs {
        println!(
            "{:<34} {:>6} {:>6.2} {:>9.0} % {:>7.1} ({})",
            r.run,
            r.judged,
            r.mean_human,
            100.0 * r.plausible_share,
            r.top12.0,
            r.top12.1
        );
    }
    Ok(())
}
