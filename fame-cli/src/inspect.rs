//! `fame info` and `fame import`.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::Args;
use fame_func::KnowledgeBase;
use fame_geom::{Shape, StabilityParams, io};
use serde::Serialize;

use crate::CliResult;

/// Arguments of `fame info`.
#[derive(Args, Debug)]
pub(crate) struct InfoArgs {
    /// Shape files (canonical `.glb`, or anything `fame import` reads).
    #[arg(required = true, value_name = "SHAPE")]
    shapes: Vec<PathBuf>,
}

/// Arguments of `fame import`.
#[derive(Args, Debug)]
pub(crate) struct ImportArgs {
    /// Source files: `.obj` (with `<stem>.fame.json` beside it, if present), `.glb`/`.gltf`,
    /// IKEA MuJoCo `.xml` assemblies, `.off` (with `<stem>.seg` beside it, if present).
    #[arg(required = true, value_name = "SRC")]
    sources: Vec<PathBuf>,
    /// The output folder; each source becomes `<DIR>/<name>.glb`.
    #[arg(short, long, value_name = "DIR")]
    out: PathBuf,
    /// Surface samples per shape.
    #[arg(long, default_value_t = fame_geom::DEFAULT_SAMPLES_PER_SHAPE)]
    samples: usize,
    /// The sampling seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Replace existing output files (otherwise an existing file is an error).
    #[arg(long)]
    force: bool,
    /// The knowledge base whose patch predictor labels unlabelled parts (default: the one
    /// built into fame-func, trained on the shipped library).
    #[arg(long, value_name = "MODEL")]
    model: Option<PathBuf>,
    /// The category whose model predicts the labels (default: the shape's own category when
    /// the knowledge base has it, else the category that scores the shape best).
    #[arg(long, value_name = "CATEGORY")]
    category: Option<String>,
    /// Leave unlabelled parts unlabelled instead of predicting their labels.
    #[arg(long)]
    no_predict: bool,
}

#[derive(Serialize)]
struct PartInfo {
    id: u32,
    name: String,
    label: Option<String>,
    semantic: Option<String>,
    triangles: usize,
    samples: usize,
}

#[derive(Serialize)]
struct ShapeInfo {
    file: String,
    name: String,
    categories: Vec<String>,
    parts: Vec<PartInfo>,
    contacts: usize,
    symmetry_groups: Vec<Vec<u32>>,
    extent: [f32; 3],
    stable: bool,
    support: String,
    notes: Vec<String>,
}

fn describe(path: &Path, shape: &Shape, notes: Vec<String>) -> ShapeInfo {
    let verdict = fame_geom::stability(shape, &StabilityParams::default());
    ShapeInfo {
        file: path.display().to_string(),
        name: shape.name.clone(),
        categories: shape.categories.iter().map(|c| c.to_string()).collect(),
        parts: shape
            .parts
            .iter()
            .map(|p| PartInfo {
                id: p.id.0,
                name: p.name.clone(),
                label: p.label.as_ref().map(|l| l.to_string()),
                semantic: p.semantic.as_ref().map(|l| l.to_string()),
                triangles: p.mesh.triangles().len(),
                samples: p.samples.len(),
            })
            .collect(),
        contacts: shape.contacts.len(),
        symmetry_groups: shape
            .symmetry
            .iter()
            .map(|g| g.parts.iter().map(|p| p.0).collect())
            .collect(),
        extent: shape.aabb().extent().to_array(),
        stable: verdict.stable,
        support: format!("{:?}", verdict.kind),
        notes,
    }
}

/// Runs `fame info`.
pub(crate) fn info(args: &InfoArgs, json: bool) -> CliResult {
    let mut infos = Vec::new();
    for path in &args.shapes {
        let loaded = io::read_any(path)?;
        infos.push(describe(path, &loaded.shape, loaded.notes));
    }
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&infos)
                .map_err(|e| crate::CliError::Internal(e.into()))?
        );
        return Ok(());
    }
    for info in &infos {
        println!(
            "{} ({}): {} parts, {} contacts, extent {:.3} x {:.3} x {:.3}, {}",
            info.name,
            info.categories.join(", "),
            info.parts.len(),
            info.contacts,
            info.extent[0],
            info.extent[1],
            info.extent[2],
            if info.stable { "stable" } else { "not stable" }
        );
        for part in &info.parts {
            println!(
                "  #{:<3} {:<28} {:<10} {:<10} {:>7} triangles {:>5} samples",
                part.id,
                part.name,
                part.label.as_deref().unwrap_or("-"),
                part.semantic.as_deref().unwrap_or("-"),
                part.triangles,
                part.samples
            );
        }
        for note in &info.notes {
            println!("  note: {note}");
        }
    }
    Ok(())
}

/// Detects contacts (keeping given ones), samples the surface, validates: what every import
/// does after loading ([`fame_func::query::prepare_with_samples`]).
pub(crate) fn finish_shape(shape: &mut Shape, samples: usize, seed: u64) -> anyhow::Result<usize> {
    fame_func::query::prepare_with_samples(shape, samples, seed)
        .with_context(|| format!("shape {:?}", shape.name))
}

/// Labels the unlabelled parts of `shape` with the patch predictor of the knowledge base
/// (fame-func's per-point predictor, then the paper's part rule) and says which labels it
/// gave, so the user can check them and fix them in the sidecar. The category is `category`,
/// else the shape's first category the knowledge base models, else the best-scoring one with
/// predicted weight fields. Returns `None` when every part already has a label.
fn predict_labels(
    shape: &mut Shape,
    kb: &KnowledgeBase,
    category: Option<&str>,
) -> anyhow::Result<Option<String>> {
    if shape.parts.iter().all(|p| p.label.is_some()) {
        return Ok(None);
    }
    let own = shape
        .categories
        .iter()
        .map(|c| c.as_str().to_owned())
        .find(|c| kb.model(c).is_some());
    let (category, how): (String, &str) = match (category, own) {
        (Some(c), _) => (c.to_owned(), "given"),
        (None, Some(c)) => (c, "the shape's category"),
        (None, None) => {
            // Score with predicted fields: every model predicts its own patches.
            let options = fame_func::ScoreOptions {
                patches: fame_func::Patches::Predicted,
                categories: fame_func::Categories::All,
                leave_out_ancestors: true,
            };
            let best = kb
                .scores(shape, &options)?
                .into_iter()
                .max_by(|a, b| a.probability.total_cmp(&b.probability))
                .context("the knowledge base has no category models")?;
            (best.category.to_string(), "most probable category")
        }
    };
    let labels = kb.predict_part_labels(shape, &category)?;
    let mut given = Vec::new();
    for (part, label) in shape.parts.iter_mut().zip(labels) {
        if part.label.is_none()
            && let Some(label) = label
        {
            given.push(format!("{} = {}", part.name, label));
            part.label = Some(label);
        }
    }
    Ok(Some(if given.is_empty() {
        format!("no label predicted ({category} model, {how})")
    } else {
        format!(
            "predicted labels ({category} model, {how}; check them and fix them in the sidecar): {}",
            given.join(", ")
        )
    }))
}

/// Runs `fame import`.
pub(crate) fn import(args: &ImportArgs, json: bool) -> CliResult {
    // Read and check everything before writing anything: a bad source leaves no output.
    let kb = if args.no_predict {
        None
    } else {
        let (kb, model) = crate::evolve::knowledge_base(args.model.as_deref())?;
        if let Some(category) = &args.category
            && kb.model(category).is_none()
        {
            return Err(anyhow::anyhow!(
                "--category: {} has no model of {category:?}; it has {}",
                model,
                kb.models
                    .iter()
                    .map(|m| m.category.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
            .into());
        }
        Some(kb)
    };
    let mut prepared = Vec::new();
    for path in &args.sources {
        let io::Loaded {
            mut shape,
            mut notes,
            ..
        } = io::read_any(path)?;
        let added = finish_shape(&mut shape, args.samples, args.seed)?;
        notes.push(format!("{added} contacts detected"));
        if let Some(kb) = &kb
            && let Some(note) = predict_labels(&mut shape, kb, args.category.as_deref())?
        {
            notes.push(note);
        }
        let unlabelled: Vec<&str> = shape
            .parts
            .iter()
            .filter(|p| p.label.is_none())
            .map(|p| p.name.as_str())
            .collect();
        if !unlabelled.is_empty() {
            notes.push(format!(
                "unlabelled parts (label them in the sidecar): {}",
                unlabelled.join(", ")
            ));
        }
        let out = args.out.join(format!("{}.glb", shape.name));
        if out.exists() && !args.force {
            return Err(
                anyhow::anyhow!("{}: exists; pass --force to replace it", out.display()).into(),
            );
        }
        if prepared
            .iter()
            .any(|(o, _, _): &(PathBuf, Shape, Vec<String>)| *o == out)
        {
            return Err(anyhow::anyhow!(
                "{}: two sources are both named {:?}; import them separately",
                path.display(),
                shape.name
            )
            .into());
        }
        prepared.push((out, shape, notes));
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("{}: cannot create", args.out.display()))?;
    let mut infos = Vec::new();
    for (out, shape, notes) in prepared {
        io::write_glb(&shape, &out)?;
        infos.push(describe(&out, &shape, notes));
    }
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&infos)
                .map_err(|e| crate::CliError::Internal(e.into()))?
        );
    } else {
        for info in &infos {
            println!(
                "{}: {} parts, {} contacts",
                info.file,
                info.parts.len(),
                info.contacts
            );
            for note in &info.notes {
                println!("  {note}");
            }
        }
    }
    Ok(())
}
