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
    /// IKEA MuJoCo `.xml` assemblies, `.off` (with `<stem>.seg` beside it, if present),
    /// `.stl`. A folder imports every such file under it (a dataset), and then a bad file is
    /// listed with its error instead of stopping the others.
    #[arg(required = true, value_name = "SRC")]
    sources: Vec<PathBuf>,
    /// The sources' up axis (`x`, `y`, `z`, `-x`, `-y`, `-z`), or `guess` to turn each shape
    /// by the guessed axis when the guess is confident. Without it each format's convention
    /// is kept (+Y for plain glTF, +Z for the others) and the guess is only reported. An OBJ
    /// sidecar's `up` wins for its file.
    #[arg(long, value_name = "AXIS|guess")]
    up: Option<String>,
    /// The axis the sources' front faces (default: +Z for Y-up files, −Y for Z-up ones); it
    /// needs `--up AXIS`.
    #[arg(long, value_name = "AXIS")]
    front: Option<String>,
    /// A uniform scale factor (after `--units`). A sidecar's `size` or `scale` wins.
    #[arg(long, value_name = "F")]
    scale: Option<f32>,
    /// The size of the bounding box, width,depth,height in metres (replaces `--scale` and
    /// `--units`).
    #[arg(long, value_name = "W,D,H", value_delimiter = ',', num_args = 3)]
    size: Option<Vec<f32>>,
    /// The sources' length unit: `mm`, `cm`, `m` or `in`.
    #[arg(long, value_name = "UNIT")]
    units: Option<String>,
    /// Where a PartNet shape's hierarchy is cut into parts: `semantic` (default: the level
    /// where seat, back, legs and arms are parts, decided by the label map) or a depth (1:
    /// the root's children).
    #[arg(long, value_name = "semantic|N", default_value = "semantic")]
    partnet_level: String,
    /// The table from source part names to semantic names and labels (default: the data
    /// folder's `annotations/label-map.json`).
    #[arg(long, value_name = "FILE")]
    names_map: Option<PathBuf>,
    /// The part names of integer `.seg` labels (COSEG, PSB): a JSON object such as
    /// `{"1": "back", "2": "seat"}`; the names then go through the label map.
    #[arg(long, value_name = "FILE")]
    labels_map: Option<PathBuf>,
    /// The shipped data folder (default: $FAME_DATA, else ./data, else the one beside the
    /// sources this binary was built from).
    #[arg(long, value_name = "DIR")]
    data: Option<PathBuf>,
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

/// The frame options of `fame import`, checked.
fn frame_options(args: &ImportArgs) -> anyhow::Result<io::FrameOptions> {
    let mut options = io::FrameOptions::default();
    match args.up.as_deref() {
        None => {}
        Some(text) if text.eq_ignore_ascii_case("guess") => options.guess_up = true,
        Some(text) => {
            options.up = Some(text.parse().map_err(|e| anyhow::anyhow!("--up: {e}"))?);
        }
    }
    if let Some(text) = &args.front {
        options.front = Some(text.parse().map_err(|e| anyhow::anyhow!("--front: {e}"))?);
    }
    if let Some(text) = &args.units {
        options.units = Some(text.parse().map_err(|e| anyhow::anyhow!("--units: {e}"))?);
    }
    options.scale = args.scale;
    options.size = args.size.as_ref().map(|s| [s[0], s[1], s[2]]);
    options.validate().map_err(anyhow::Error::msg)?;
    Ok(options)
}

/// The files `fame import` reads: each source file, and every supported file under each
/// source folder (sorted by path). Returns them and whether a folder was given.
fn import_files(sources: &[PathBuf]) -> anyhow::Result<(Vec<PathBuf>, bool)> {
    let mut files = Vec::new();
    let mut any_folder = false;
    for source in sources {
        if !source.is_dir() || io::is_partnet_dir(source) {
            files.push(source.clone());
            continue;
        }
        any_folder = true;
        let mut found = Vec::new();
        let mut stack = vec![source.clone()];
        while let Some(folder) = stack.pop() {
            let entries = std::fs::read_dir(&folder)
                .with_context(|| format!("{}: cannot list", folder.display()))?;
            for entry in entries {
                let path = entry
                    .with_context(|| format!("{}: cannot list", folder.display()))?
                    .path();
                if path.is_dir() && io::is_partnet_dir(&path) {
                    found.push(path);
                } else if path.is_dir() {
                    stack.push(path);
                } else if path
                    .extension()
                    .and_then(|e| e.to_str())
                    .is_some_and(|e| importable(&e.to_ascii_lowercase()))
                    && !is_part_file(&path)
                {
                    found.push(path);
                }
            }
        }
        if found.is_empty() {
            anyhow::bail!(
                "{}: no shape file in the folder (expected {})",
                source.display(),
                io::SUPPORTED_EXTENSIONS
                    .into_iter()
                    .filter(|e| importable(e))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        found.sort();
        files.extend(found);
    }
    Ok((files, any_folder))
}

/// Whether files of the (lower-case) extension `e` can join a library: every format
/// `read_any` reads but `.pts` and `.txt` point sets, which have no surfaces (a folder walk
/// leaves them out; a named one is refused by [`refuse_point_set`]).
fn importable(e: &str) -> bool {
    !matches!(e, "pts" | "txt") && io::SUPPORTED_EXTENSIONS.contains(&e)
}

/// Refuses a `.pts` or `.txt` point set, naming the file and what to do with it instead.
fn refuse_point_set(path: &Path) -> anyhow::Result<()> {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("pts") || e.eq_ignore_ascii_case("txt"))
    {
        anyhow::bail!(
            "{}: a point set cannot join a library (its parts have no surfaces to exchange,              render or export as meshes); score it with `fame score`, or write it as labelled              points with `fame export --format points`",
            path.display()
        );
    }
    Ok(())
}

/// Whether `path` is a mesh that an IKEA MJCF assembly beside it uses (an STL under a
/// folder that holds an `.xml`), rather than a shape of its own.
fn is_part_file(path: &Path) -> bool {
    let is_stl = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("stl"));
    is_stl
        && path.ancestors().skip(1).take(3).any(|dir| {
            std::fs::read_dir(dir).is_ok_and(|entries| {
                entries.flatten().any(|e| {
                    e.path()
                        .extension()
                        .is_some_and(|x| x.eq_ignore_ascii_case("xml"))
                })
            })
        })
}

/// One imported file, ready to write.
struct Prepared {
    out: PathBuf,
    shape: Shape,
    notes: Vec<String>,
    from_source: usize,
    from_names: usize,
    predicted: usize,
}

/// `--labels-map` (and `--names-map`) of `fame score` and `fame export`: names for the
/// `seg<label>` parts of OFF, OBJ and `.pts` files, then labels and semantic names from the
/// label map for the names it knows.
pub(crate) struct SegNaming {
    seg_names: std::collections::BTreeMap<i64, String>,
    map: Option<io::LabelMap>,
}

impl SegNaming {
    /// Reads the seg names `labels_map` and the label map `names_map` (default: the data
    /// folder's `annotations/label-map.json`, when there is one).
    pub(crate) fn read(labels_map: &Path, names_map: Option<&Path>) -> anyhow::Result<Self> {
        let seg_names = io::read_seg_names(labels_map)?;
        let map = match names_map {
            Some(path) => Some(io::LabelMap::read(path)?),
            None => {
                let path = crate::data::DataDir::locate(None)
                    .root()
                    .join("annotations/label-map.json");
                path.is_file()
                    .then(|| io::LabelMap::read(&path))
                    .transpose()?
            }
        };
        Ok(SegNaming { seg_names, map })
    }

    /// Names the seg parts of `shape`, then labels the parts the label map knows (parts
    /// with labels keep them). Returns how many parts were named.
    pub(crate) fn apply(&self, shape: &mut Shape) -> usize {
        let named = io::rename_seg_parts(shape, &self.seg_names);
        if let Some(map) = &self.map {
            map.apply(shape);
        }
        named
    }
}

/// What every file of one `fame import` shares.
struct ImportContext {
    options: io::FrameOptions,
    level: io::PartnetLevel,
    names_map: Option<io::LabelMap>,
    seg_names: Option<std::collections::BTreeMap<i64, String>>,
    kb: Option<KnowledgeBase>,
}

/// The label map, the seg names and the PartNet level of `fame import`.
fn import_context(args: &ImportArgs, kb: Option<KnowledgeBase>) -> anyhow::Result<ImportContext> {
    let options = frame_options(args)?;
    let level = if args.partnet_level.eq_ignore_ascii_case("semantic") {
        io::PartnetLevel::Semantic
    } else {
        let depth: u32 = args.partnet_level.parse().map_err(|_| {
            anyhow::anyhow!(
                "--partnet-level: {:?} is not `semantic` or a depth (1, 2, ...)",
                args.partnet_level
            )
        })?;
        if depth == 0 {
            anyhow::bail!("--partnet-level: the depth must be at least 1 (the root's children)");
        }
        io::PartnetLevel::Depth(depth)
    };
    let names_map = match &args.names_map {
        Some(path) => Some(io::LabelMap::read(path)?),
        None => {
            let path = crate::data::DataDir::locate(args.data.as_deref())
                .root()
                .join("annotations/label-map.json");
            if path.is_file() {
                Some(io::LabelMap::read(&path)?)
            } else {
                None
            }
        }
    };
    let seg_names = args
        .labels_map
        .as_deref()
        .map(io::read_seg_names)
        .transpose()?;
    Ok(ImportContext {
        options,
        level,
        names_map,
        seg_names,
        kb,
    })
}

/// Reads, frames, prepares and labels one source file (or PartNet folder).
fn prepare_one(
    path: &Path,
    args: &ImportArgs,
    context: &ImportContext,
) -> anyhow::Result<Prepared> {
    refuse_point_set(path)?;
    let loaded = if path.is_dir() {
        let empty = io::LabelMap::default();
        let map = match (&context.names_map, context.level) {
            (Some(map), _) => map,
            (None, io::PartnetLevel::Depth(_)) => &empty,
            (None, io::PartnetLevel::Semantic) => anyhow::bail!(
                "{}: the semantic PartNet level needs the label map (annotations/label-map.json \
                 in the data folder, or --names-map); or pass --partnet-level N",
                path.display()
            ),
        };
        io::read_partnet_with(path, context.level, map, &context.options)?
    } else {
        io::read_any_with(path, &context.options)?
    };
    let io::Loaded {
        mut shape,
        mut notes,
        ..
    } = loaded;
    if let Some(names) = &context.seg_names {
        let renamed = io::rename_seg_parts(&mut shape, names);
        if renamed > 0 {
            notes.push(format!("{renamed} seg parts named by --labels-map"));
        }
    }
    let from_source = shape.parts.iter().filter(|p| p.label.is_some()).count();
    if let Some(map) = &context.names_map {
        let given = map.apply(&mut shape);
        if !given.is_empty() {
            notes.push(format!(
                "labels from part names (the label map): {}",
                given.join(", ")
            ));
        }
    }
    let from_names = shape.parts.iter().filter(|p| p.label.is_some()).count() - from_source;
    let kb = context.kb.as_ref();
    let added = finish_shape(&mut shape, args.samples, args.seed)?;
    notes.push(format!("{added} contacts detected"));
    if let Some(kb) = kb
        && let Some(note) = predict_labels(&mut shape, kb, args.category.as_deref())?
    {
        notes.push(note);
    }
    let predicted =
        shape.parts.iter().filter(|p| p.label.is_some()).count() - from_source - from_names;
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
        anyhow::bail!("{}: exists; pass --force to replace it", out.display());
    }
    Ok(Prepared {
        out,
        shape,
        notes,
        from_source,
        from_names,
        predicted,
    })
}

/// Runs `fame import`.
pub(crate) fn import(args: &ImportArgs, json: bool) -> CliResult {
    // Read and check everything before writing anything. Named files are all or nothing (a
    // bad one leaves no output); the files of a folder are a batch in which a bad one is
    // listed with its error and the others are written.
    frame_options(args)?;
    let (files, keep_going) = import_files(&args.sources)?;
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
    let context = import_context(args, kb)?;
    let bar = crate::progress::bar(files.len(), "importing", json);
    // In parallel across files; results are kept in file order, so the output is the same
    // for any thread count.
    let results: Vec<anyhow::Result<Prepared>> = {
        use rayon::prelude::*;
        files
            .par_iter()
            .map(|path| {
                let result = prepare_one(path, args, &context);
                bar.inc(1);
                result
            })
            .collect()
    };
    bar.finish_and_clear();
    let mut prepared: Vec<(PathBuf, Prepared)> = Vec::new();
    let mut failures: Vec<(PathBuf, String)> = Vec::new();
    for (path, result) in files.iter().zip(results) {
        let result = result.and_then(|p| {
            if let Some((other, _)) = prepared.iter().find(|(_, q)| q.out == p.out) {
                anyhow::bail!(
                    "{}: named {:?}, as {} is; import them separately",
                    path.display(),
                    p.shape.name,
                    other.display()
                );
            }
            Ok(p)
        });
        match result {
            Ok(p) => prepared.push((path.clone(), p)),
            Err(e) if keep_going => failures.push((path.clone(), format!("{e:#}"))),
            Err(e) => return Err(e.into()),
        }
    }
    if !prepared.is_empty() {
        std::fs::create_dir_all(&args.out)
            .with_context(|| format!("{}: cannot create", args.out.display()))?;
    }
    let mut infos = Vec::new();
    let (mut parts, mut from_source, mut from_names, mut predicted, mut warnings) = (0, 0, 0, 0, 0);
    for (_, p) in &prepared {
        io::write_glb(&p.shape, &p.out)?;
        parts += p.shape.parts.len();
        from_source += p.from_source;
        from_names += p.from_names;
        predicted += p.predicted;
        warnings += p.notes.iter().filter(|n| is_warning(n)).count();
        infos.push(describe(&p.out, &p.shape, p.notes.clone()));
    }
    if json {
        let value = if keep_going {
            serde_json::json!({
                "imported": infos,
                "failures": failures
                    .iter()
                    .map(|(path, error)| serde_json::json!({"file": path.display().to_string(), "error": error}))
                    .collect::<Vec<_>>(),
            })
        } else {
            serde_json::to_value(&infos).map_err(|e| crate::CliError::Internal(e.into()))?
        };
        println!(
            "{}",
            serde_json::to_string_pretty(&value)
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
        if files.len() > 1 {
            println!();
            println!("{:<28} {:>8}", "summary", "count");
            for (what, n) in [
                ("shapes imported", prepared.len()),
                ("parts", parts),
                ("labels from the file", from_source),
                ("labels from part names", from_names),
                ("labels predicted", predicted),
                (
                    "parts left unlabelled",
                    parts - from_source - from_names - predicted,
                ),
                ("warnings", warnings),
                ("failures", failures.len()),
            ] {
                println!("{what:<28} {n:>8}");
            }
            for (path, error) in &failures {
                // The error names the file already, as every loader's does.
                let name = path.display().to_string();
                if error.contains(&name) {
                    println!("failed: {error}");
                } else {
                    println!("failed: {name}: {error}");
                }
            }
        }
    }
    if !failures.is_empty() {
        return Err(anyhow::anyhow!(
            "{} of {} files failed to import (listed above)",
            failures.len(),
            files.len()
        )
        .into());
    }
    Ok(())
}

/// Whether an import note is a warning (something to check), rather than information.
fn is_warning(note: &str) -> bool {
    !(note.ends_with("contacts detected")
        || note.starts_with("predicted labels")
        || note.starts_with("labels from part names")
        || note.ends_with("named by --labels-map")
        || note.contains("became an unlabelled part")
        || note.contains(": the file's"))
}
