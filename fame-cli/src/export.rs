//! `fame export`: a run's offspring (or shape files) as GLB, OBJ or labelled point clouds,
//! for data augmentation.
//!
//! Everything is written into a temporary sibling folder that is renamed to the output
//! folder at the end, so a failed export leaves nothing behind.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use clap::{Args, ValueEnum};
use fame_geom::{Shape, io};
use indicatif::ParallelProgressIterator;
use rayon::prelude::*;
use serde::Serialize;
use serde_json::json;

use crate::{CliError, CliResult};

/// Output formats of `fame export`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum Format {
    /// Canonical GLB (parts, labels, contacts, samples).
    Glb,
    /// Wavefront OBJ, one object per part.
    Obj,
    /// Binary PLY point clouds: position, normal, part id and one label id per point.
    Points,
}

impl Format {
    fn extension(self) -> &'static str {
        match self {
            Format::Glb => "glb",
            Format::Obj => "obj",
            Format::Points => "ply",
        }
    }
}

/// The label columns of `fame export --format points`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub(crate) enum PointLabelsArg {
    /// `label_id` and `semantic_id`.
    Both,
    /// `label_id` only: the functionality labels (sitting, support, ...).
    Functionality,
    /// `semantic_id` only: the part names (seat, leg, ...), as a segmentation network learns.
    Semantic,
}

impl PointLabelsArg {
    fn columns(self) -> io::PointLabels {
        match self {
            PointLabelsArg::Both => io::PointLabels::Both,
            PointLabelsArg::Functionality => io::PointLabels::Functionality,
            PointLabelsArg::Semantic => io::PointLabels::Semantic,
        }
    }
}

/// Arguments of `fame export`.
#[derive(Args, Debug)]
pub(crate) struct ExportArgs {
    /// A run directory (its offspring are exported, every generation) or shape files.
    #[arg(required = true, value_name = "RUN|SHAPE")]
    inputs: Vec<PathBuf>,
    /// The output format.
    #[arg(long, value_enum)]
    format: Format,
    /// Points per shape with `--format points` (sampled afresh, area-weighted; a `.pts`
    /// point set gives this many of its own points, or all of them when it has fewer).
    #[arg(long, default_value_t = 2048, value_name = "N")]
    points: usize,
    /// The per-point labels of `--format points`: functionality labels, semantic part
    /// names, or both (one PLY column each; `export.json` lists each vocabulary in id order).
    #[arg(long, value_enum, default_value = "both", value_name = "KIND")]
    labels: PointLabelsArg,
    /// The sampling seed of `--format points`.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// With a run: export only this generation's offspring (0 = the initial population).
    #[arg(long, value_name = "N")]
    generation: Option<usize>,
    /// With shape files: the part names of integer `.seg` labels (a JSON object such as
    /// `{"1": "back", "2": "seat"}`, as `fame import --labels-map` takes); the named parts then
    /// get semantic names and labels from the label map, so that a `.pts` + `.seg` point set
    /// exports labelled.
    #[arg(long, value_name = "FILE")]
    labels_map: Option<PathBuf>,
    /// The label map `--labels-map` names go through (default: the data folder's
    /// `annotations/label-map.json`).
    #[arg(long, value_name = "FILE", requires = "labels_map")]
    names_map: Option<PathBuf>,
    /// The output folder (must not exist, or be empty).
    #[arg(short, long, value_name = "DIR")]
    out: PathBuf,
}

/// One shape to export.
struct Job {
    /// Where it comes from.
    source: PathBuf,
    /// The output file name (without extension).
    stem: String,
    /// Its scores, when it comes from a run.
    scores: Option<serde_json::Value>,
    /// Whether it was named as a shape file (not a run's shape).
    shape_file: bool,
}

/// One written file, in `export.json`.
#[derive(Serialize)]
struct Written {
    file: String,
    source: String,
    name: String,
    labels: Vec<String>,
    parts: usize,
    points: Option<usize>,
    scores: Option<serde_json::Value>,
}

/// The shapes of the inputs.
fn jobs(args: &ExportArgs) -> anyhow::Result<Vec<Job>> {
    let mut jobs = Vec::new();
    for input in &args.inputs {
        if input.is_dir() {
            let record = crate::gallery::read_record(input)?;
            let mut added = 0;
            if args.generation == Some(0) {
                for file in &record.initial {
                    let stem = Path::new(file)
                        .file_stem()
                        .and_then(|s| s.to_str())
                        .unwrap_or("shape");
                    jobs.push(Job {
                        source: input.join(file),
                        stem: format!("gen-000-{stem}"),
                        scores: None,
                        shape_file: false,
                    });
                    added += 1;
                }
            }
            for generation in &record.generations {
                if args.generation.is_some_and(|g| g != generation.index) {
                    continue;
                }
                for (rank, o) in generation.offspring.iter().enumerate() {
                    crate::gallery::stem_path(&o.file, &input.join("run.json"))?;
                    jobs.push(Job {
                        source: input.join(&o.file),
                        stem: format!("gen-{:03}-{rank:04}", generation.index),
                        scores: Some(json!({
                            "plausibility": o.plausibility,
                            "multi_functionality": o.multi_functionality,
                            "per_category": o.per_category,
                            "operation": o.operation,
                            "target": o.target,
                            "donor": o.donor,
                        })),
                        shape_file: false,
                    });
                    added += 1;
                }
            }
            if added == 0 {
                match args.generation {
                    Some(g) => bail!(
                        "{}: --generation: the run has no generation {g} (it has {})",
                        input.display(),
                        record.generations.len()
                    ),
                    None => bail!("{}: the run has no offspring yet", input.display()),
                }
            }
        } else {
            let stem = input
                .file_stem()
                .and_then(|s| s.to_str())
                .map(str::to_owned)
                .with_context(|| format!("{}: not a file name", input.display()))?;
            jobs.push(Job {
                source: input.clone(),
                stem,
                scores: None,
                shape_file: true,
            });
        }
    }
    let mut stems = std::collections::BTreeSet::new();
    for job in &jobs {
        if !stems.insert(job.stem.clone()) {
            bail!(
                "{}: two inputs would both be written as {}; export them separately",
                job.source.display(),
                job.stem
            );
        }
    }
    Ok(jobs)
}

/// Reads one shape (naming the seg parts of a shape file by `naming`).
fn load(job: &Job, naming: Option<&crate::inspect::SegNaming>) -> anyhow::Result<Shape> {
    let mut shape = fame_geom::io::read_any(&job.source)?.shape;
    if let Some(naming) = naming
        && job.shape_file
    {
        naming.apply(&mut shape);
    }
    if shape.contacts.is_empty() || shape.parts.iter().all(|p| p.samples.is_empty()) {
        crate::inspect::finish_shape(&mut shape, fame_geom::DEFAULT_SAMPLES_PER_SHAPE, 0)
            .map_err(|e| anyhow::anyhow!("{}: {e:#}", job.source.display()))?;
    }
    Ok(shape)
}

/// Writes one shape into `dir`.
fn write(
    dir: &Path,
    job: &Job,
    shape: &Shape,
    args: &ExportArgs,
    ply: &io::PlyOptions,
) -> anyhow::Result<Written> {
    let file = format!("{}.{}", job.stem, args.format.extension());
    let path = dir.join(&file);
    let mut points = None;
    if shape.is_point_set() && args.format != Format::Points {
        anyhow::bail!(
            "{}: a point set has no surface to write as {}; export it with --format points",
            job.source.display(),
            args.format.extension().to_ascii_uppercase()
        );
    }
    match args.format {
        Format::Glb => io::write_glb(shape, &path)?,
        Format::Obj => io::write_obj(shape, &path)?,
        Format::Points => {
            let mut sampled = shape.clone();
            fame_geom::sample_surface(&mut sampled, args.points, args.seed);
            let cloud = io::shape_points(&sampled);
            points = Some(cloud.len());
            io::write_points_ply_with(&cloud, &path, ply)?;
        }
    }
    Ok(Written {
        file,
        source: job.source.display().to_string(),
        name: shape.name.clone(),
        labels: shape.labels().iter().map(|l| l.to_string()).collect(),
        parts: shape.parts.len(),
        points,
        scores: job.scores.clone(),
    })
}

/// Checks that `out` is absent or an empty folder.
fn check_out(out: &Path) -> anyhow::Result<()> {
    if out.exists() {
        let empty = out.is_dir()
            && std::fs::read_dir(out)
                .with_context(|| format!("{}: cannot list", out.display()))?
                .next()
                .is_none();
        if !empty {
            bail!(
                "{}: exists and is not an empty folder; choose another --out",
                out.display()
            );
        }
    }
    Ok(())
}

/// Runs `fame export`.
pub(crate) fn run(args: &ExportArgs, json: bool) -> CliResult {
    if args.format == Format::Points && args.points == 0 {
        return Err(anyhow::anyhow!("--points: must be at least 1").into());
    }
    check_out(&args.out)?;
    let jobs = jobs(args)?;
    let naming = args
        .labels_map
        .as_deref()
        .map(|l| crate::inspect::SegNaming::read(l, args.names_map.as_deref()))
        .transpose()?;
    let bar = crate::progress::bar(jobs.len(), "reading", json);
    let shapes: Vec<Shape> = jobs
        .par_iter()
        .progress_with(bar.clone())
        .map(|job| load(job, naming.as_ref()))
        .collect::<anyhow::Result<_>>()?;
    bar.finish_and_clear();

    let name = args
        .out
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or("export");
    let parent = match args.out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&parent)
        .with_context(|| format!("{}: cannot create", parent.display()))?;
    let staging = parent.join(format!(".{name}.tmp-{}", std::process::id()));
    if staging.exists() {
        std::fs::remove_dir_all(&staging)
            .with_context(|| format!("{}: cannot remove", staging.display()))?;
    }
    std::fs::create_dir(&staging)
        .with_context(|| format!("{}: cannot create", staging.display()))?;
    // Custom labels and names are numbered after the built-in ones in one order for the
    // whole export, so that an id means the same in every file.
    let custom = |names: Vec<&str>, known: &[&str]| -> Vec<String> {
        let set: std::collections::BTreeSet<&str> =
            names.into_iter().filter(|n| !known.contains(n)).collect();
        set.into_iter().map(str::to_owned).collect()
    };
    let parts = || shapes.iter().flat_map(|s| &s.parts);
    let ply = io::PlyOptions {
        labels: args.labels.columns(),
        custom_labels: custom(
            parts()
                .filter_map(|p| p.label.as_ref().map(|l| l.as_str()))
                .collect(),
            fame_geom::Label::KNOWN,
        ),
        custom_semantics: custom(
            parts()
                .filter_map(|p| p.semantic.as_ref().map(|l| l.as_str()))
                .collect(),
            fame_geom::Semantic::KNOWN,
        ),
    };
    let vocabulary = |known: &[&str], custom: &[String]| -> Vec<String> {
        known
            .iter()
            .map(|k| k.to_string())
            .chain(custom.iter().cloned())
            .collect()
    };
    let points = args.format == Format::Points;
    let outcome = (|| -> CliResult<Vec<Written>> {
        let bar = crate::progress::bar(jobs.len(), "writing", json);
        let written: Vec<Written> = jobs
            .par_iter()
            .zip(shapes.par_iter())
            .progress_with(bar.clone())
            .map(|(job, shape)| write(&staging, job, shape, args, &ply))
            .collect::<anyhow::Result<_>>()?;
        bar.finish_and_clear();
        let mut manifest = json!({
            "format": "fame-export/1",
            "shape_format": args.format.extension(),
            "points_per_shape": points.then_some(args.points),
            "point_labels": points.then_some(match args.labels {
                PointLabelsArg::Both => "both",
                PointLabelsArg::Functionality => "functionality",
                PointLabelsArg::Semantic => "semantic",
            }),
            "shapes": written,
        });
        if !points || ply.labels.functionality() {
            manifest["label_ids"] = json!(vocabulary(fame_geom::Label::KNOWN, &ply.custom_labels));
        }
        if !points || ply.labels.semantic() {
            manifest["semantic_ids"] = json!(vocabulary(
                fame_geom::Semantic::KNOWN,
                &ply.custom_semantics
            ));
        }
        let text =
            serde_json::to_string_pretty(&manifest).map_err(|e| CliError::Internal(e.into()))?;
        io::write_atomic(&staging.join("export.json"), text.as_bytes())?;
        if args.out.exists() {
            std::fs::remove_dir(&args.out)
                .with_context(|| format!("{}: cannot replace", args.out.display()))?;
        }
        std::fs::rename(&staging, &args.out).with_context(|| {
            format!("{}: cannot move the export into place", args.out.display())
        })?;
        Ok(written)
    })();
    let written = match outcome {
        Ok(w) => w,
        Err(error) => {
            let _ = std::fs::remove_dir_all(&staging);
            return Err(error);
        }
    };
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&json!({
                "out": args.out,
                "files": written.len(),
                "manifest": args.out.join("export.json"),
            }))
            .map_err(|e| CliError::Internal(e.into()))?
        );
    } else {
        println!(
            "{} shapes written to {} as {} (list: {})",
            written.len(),
            args.out.display(),
            args.format.extension(),
            args.out.join("export.json").display()
        );
    }
    Ok(())
}
