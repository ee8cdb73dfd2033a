//! `fame library build`: the shipped shape library, rebuilt from its sources and the
//! checked-in annotations (`data/annotations/`).
//!
//! Each manifest entry names a source model (an IKEA MJCF assembly, a Sweet Home 3D OBJ or a
//! furniture-bench kit of part OBJs) and its annotation (the human decisions: part names,
//! labels, semantic names, symmetry, categories, splits, decimation). The build imports the
//! model, applies the annotation, detects the contacts the source lacks, samples the surface
//! with a seed derived from the shape's name, and writes `library/<category>/<name>.glb`. The
//! result is byte-for-byte reproducible.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use clap::{Args, Subcommand};
use fame_geom::{Category, Label, Semantic, Shape, SymmetryGroup, io};
use rayon::prelude::*;
use serde::Deserialize;

use crate::data::DataDir;
use crate::{CliResult, inspect};

/// Arguments of `fame library`.
#[derive(Args, Debug)]
pub(crate) struct LibraryArgs {
    #[command(subcommand)]
    command: LibraryCommand,
}

#[derive(Subcommand, Debug)]
enum LibraryCommand {
    /// Build (or check) `library/` from the sources named in `annotations/manifest.json`.
    Build(BuildArgs),
}

/// Arguments of `fame library build`.
#[derive(Args, Debug)]
pub(crate) struct BuildArgs {
    /// The IKEA furniture folder (holding `objects/`).
    #[arg(long, value_name = "DIR", default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/../../shared/data/ikea-furniture"))]
    ikea: PathBuf,
    /// Folders holding extracted Sweet Home 3D libraries as `<Library>/<path in the .sh3f>`
    /// (see `data/tools/fetch-sweethome3d.sh`); searched in order.
    #[arg(long, value_name = "DIR")]
    sweethome: Vec<PathBuf>,
    /// The furniture-bench wheel, extracted (holding `furniture_bench/assets/`; see
    /// `data/tools/fetch-furniture-bench.sh`).
    #[arg(long, value_name = "DIR", default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/../target/sources/furniture-bench"))]
    furniture_bench: PathBuf,
    /// Fail when a source is missing instead of skipping its shapes.
    #[arg(long)]
    require_all: bool,
    /// Where to write the library (default: the data folder's `library/`).
    #[arg(short, long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Build only these shapes (library names).
    #[arg(long, value_name = "NAME")]
    only: Vec<String>,
    /// Do not write anything: rebuild in memory and compare with the files in the library.
    #[arg(long)]
    check: bool,
}

/// A shape built from its sources, with its canonical GLB bytes.
type BuiltShape = (Shape, Vec<u8>);

/// One entry of `annotations/manifest.json`.
#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields)]
pub(crate) struct ManifestEntry {
    pub(crate) source: String,
    pub(crate) library: String,
    pub(crate) path: String,
    pub(crate) annotation: String,
    pub(crate) category: String,
    pub(crate) name: String,
    pub(crate) licence: String,
    pub(crate) creator: String,
    pub(crate) catalog_name: String,
    /// The source's triangle count, as the annotator counted it (informative).
    #[allow(dead_code)]
    pub(crate) triangles: u64,
    /// The annotated part count (informative).
    #[allow(dead_code)]
    pub(crate) parts: u64,
}

/// An IKEA annotation (`annotations/ikea/<model>.json`).
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct IkeaAnnotation {
    model: String,
    categories: Vec<String>,
    bodies: BTreeMap<String, IkeaBody>,
    symmetry: Vec<Vec<String>>,
    /// Decimate the assembly to about this many triangles (see `fame_geom::decimate_shape`).
    #[serde(default)]
    max_triangles: Option<u32>,
    /// A uniform scale factor to real size (the assemblies are in simulation units).
    #[serde(default)]
    scale: Option<f32>,
    #[allow(dead_code)]
    notes: Option<String>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct IkeaBody {
    name: String,
    label: Option<String>,
    #[serde(default)]
    semantic: Option<String>,
}

/// The seed of a library shape's surface samples: FNV-1a of its name, so it is stable
/// across platforms and independent of the build order.
pub(crate) fn name_seed(name: &str) -> u64 {
    name.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Reads the manifest.
pub(crate) fn read_manifest(path: &Path) -> anyhow::Result<Vec<ManifestEntry>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("{}: cannot read", path.display()))?;
    let entries: Vec<ManifestEntry> = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a valid manifest", path.display()))?;
    Ok(entries)
}

/// Applies an IKEA annotation to an imported assembly.
fn apply_ikea(import: io::MjcfImport, annotation_path: &Path) -> anyhow::Result<Shape> {
    let text = std::fs::read_to_string(annotation_path)
        .with_context(|| format!("{}: cannot read", annotation_path.display()))?;
    let annotation: IkeaAnnotation = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a valid IKEA annotation", annotation_path.display()))?;
    let at = |field: String| format!("{}: {field}", annotation_path.display());
    let mut shape = import.shape;
    let mut seen = 0;
    for part_report in &import.report.parts {
        let Some(body) = annotation.bodies.get(&part_report.body) else {
            bail!(
                "{}",
                at(format!(
                    "bodies: body {:?} of model {:?} is not annotated",
                    part_report.body, annotation.model
                ))
            );
        };
        seen += 1;
        let Some(part) = shape.part_mut(part_report.id) else {
            bail!(
                "internal: the MJCF report names part {} which the shape lacks",
                part_report.id
            );
        };
        part.name = body.name.clone();
        part.label = match &body.label {
            Some(text) => Some(Label::try_new(text).map_err(|e| {
                anyhow::anyhow!(at(format!("bodies.{}.label: {e}", part_report.body)))
            })?),
            None => None,
        };
        part.semantic = match &body.semantic {
            Some(text) => Some(Semantic::try_new(text).map_err(|e| {
                anyhow::anyhow!(at(format!("bodies.{}.semantic: {e}", part_report.body)))
            })?),
            None => None,
        };
    }
    if seen != annotation.bodies.len() {
        let known: Vec<&str> = import
            .report
            .parts
            .iter()
            .map(|p| p.body.as_str())
            .collect();
        let extra: Vec<&String> = annotation
            .bodies
            .keys()
            .filter(|b| !known.contains(&b.as_str()))
            .collect();
        bail!(
            "{}",
            at(format!("bodies: {extra:?} are not bodies of the model"))
        );
    }
    shape.categories = annotation
        .categories
        .iter()
        .enumerate()
        .map(|(i, c)| {
            Category::try_new(c).map_err(|e| anyhow::anyhow!(at(format!("categories[{i}]: {e}"))))
        })
        .collect::<anyhow::Result<_>>()?;
    let ids: HashMap<String, fame_geom::PartId> =
        shape.parts.iter().map(|p| (p.name.clone(), p.id)).collect();
    shape.symmetry.clear();
    for (i, group) in annotation.symmetry.iter().enumerate() {
        let mut members = Vec::new();
        for name in group {
            let Some(id) = ids.get(name) else {
                bail!("{}", at(format!("symmetry[{i}]: no part named {name:?}")));
            };
            members.push(*id);
        }
        shape.symmetry.push(SymmetryGroup::new(members));
    }
    if let Some(scale) = annotation.scale {
        if !(scale.is_finite() && scale > 0.0) {
            bail!(
                "{}",
                at(format!("scale: {scale} must be positive and finite"))
            );
        }
        shape.transform(&fame_geom::PartTransform {
            scale: fame_geom::math::Vector::splat(scale),
            translation: fame_geom::math::Vector::ZERO,
        });
    }
    if let Some(max_triangles) = annotation.max_triangles {
        fame_geom::decimate_shape(&mut shape, max_triangles as usize);
        let aabb = shape.aabb();
        let center = aabb.center();
        shape.transform(&fame_geom::PartTransform::from_translation(
            fame_geom::math::Vector::new(-center.x, -center.y, -aabb.min.z),
        ));
    }
    shape
        .validate()
        .with_context(|| annotation_path.display().to_string())?;
    Ok(shape)
}

/// Finds a Sweet Home 3D source among the search folders.
fn find_sweethome(entry: &ManifestEntry, roots: &[PathBuf]) -> Option<PathBuf> {
    roots
        .iter()
        .map(|root| root.join(&entry.library).join(&entry.path))
        .find(|p| p.is_file())
}

/// Builds one library shape from its sources, or `Ok(None)` when the source is absent.
pub(crate) fn build_entry(
    entry: &ManifestEntry,
    data_root: &Path,
    sources: &Sources,
) -> anyhow::Result<Option<Shape>> {
    let (ikea, sweethome) = (&sources.ikea, &sources.sweethome);
    let annotation = data_root.join(&entry.annotation);
    let mut shape = match entry.source.as_str() {
        "ikea" => {
            let source = ikea.join("objects").join(&entry.path);
            if !source.is_file() {
                return Ok(None);
            }
            apply_ikea(io::read_mjcf(&source)?, &annotation)?
        }
        "sweethome3d" => {
            let Some(source) = find_sweethome(entry, sweethome) else {
                return Ok(None);
            };
            io::read_obj(&source, Some(&annotation))?.shape
        }
        "furniture-bench" => {
            if !sources.furniture_bench.join(&entry.path).is_dir() {
                return Ok(None);
            }
            io::read_assembly(&annotation, &sources.furniture_bench)?
        }
        other => bail!(
            "manifest entry {:?}: source: unknown source {other:?}",
            entry.name
        ),
    };
    shape.name = entry.name.clone();
    let category = Category::try_new(&entry.category)
        .map_err(|e| anyhow::anyhow!("manifest entry {:?}: category: {e}", entry.name))?;
    if !shape.categories.contains(&category) {
        shape.categories.insert(0, category);
    }
    for part in &mut shape.parts {
        part.origin = Some(entry.name.clone());
    }
    inspect::finish_shape(
        &mut shape,
        fame_geom::DEFAULT_SAMPLES_PER_SHAPE,
        name_seed(&entry.name),
    )?;
    Ok(Some(shape))
}

/// Where the sources of the library are.
pub(crate) struct Sources {
    /// The IKEA furniture folder (holding `objects/`).
    pub(crate) ikea: PathBuf,
    /// Folders holding extracted Sweet Home 3D libraries, searched in order.
    pub(crate) sweethome: Vec<PathBuf>,
    /// The extracted furniture-bench wheel.
    pub(crate) furniture_bench: PathBuf,
}

/// The library path of an entry.
pub(crate) fn entry_path(library: &Path, entry: &ManifestEntry) -> PathBuf {
    library
        .join(&entry.category)
        .join(format!("{}.glb", entry.name))
}

/// Runs `fame library`.
pub(crate) fn run(args: &LibraryArgs, data: &DataDir, _json: bool) -> CliResult {
    let LibraryCommand::Build(build) = &args.command;
    let manifest_path = data.root().join("annotations/manifest.json");
    let entries = read_manifest(&manifest_path)?;
    let library = build
        .out
        .clone()
        .unwrap_or_else(|| data.root().join("library"));
    let mut sweethome = build.sweethome.clone();
    sweethome.push(PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../target/sources/sweethome3d"
    )));
    sweethome.push(PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../shared/data/sweethome3d-furniture"
    )));
    let sources = Sources {
        ikea: build.ikea.clone(),
        sweethome,
        furniture_bench: build.furniture_bench.clone(),
    };
    let mut built = Vec::new();
    let (mut skipped, mut mismatched) = (Vec::new(), Vec::new());
    let selected: Vec<&ManifestEntry> = entries
        .iter()
        .filter(|e| build.only.is_empty() || build.only.contains(&e.name))
        .collect();
    // Shapes are built in parallel (each is independent and deterministic) and then
    // checked, written and reported in manifest order.
    let results: Vec<anyhow::Result<Option<BuiltShape>>> = selected
        .par_iter()
        .map(|entry| {
            let shape = build_entry(entry, data.root(), &sources)
                .with_context(|| format!("library shape {:?}", entry.name))?;
            match shape {
                Some(shape) => {
                    let bytes = io::glb_to_vec(&shape)?;
                    Ok(Some((shape, bytes)))
                }
                None => Ok(None),
            }
        })
        .collect();
    for (entry, result) in selected.into_iter().zip(results) {
        let Some((shape, bytes)) = result? else {
            if build.require_all {
                return Err(anyhow::anyhow!(
                    "library shape {:?}: the {} source {:?} of library {:?} is not on this machine (--require-all)",
                    entry.name,
                    entry.source,
                    entry.path,
                    entry.library
                )
                .into());
            }
            skipped.push(entry.name.clone());
            continue;
        };
        let path = entry_path(&library, entry);
        if build.check {
            let same = std::fs::read(&path)
                .map(|old| old == bytes)
                .unwrap_or(false);
            if !same {
                mismatched.push(path.display().to_string());
            }
        } else {
            if let Some(dir) = path.parent() {
                std::fs::create_dir_all(dir)
                    .with_context(|| format!("{}: cannot create", dir.display()))?;
            }
            io::write_atomic(&path, &bytes)?;
        }
        println!(
            "{} {:<40} {:>3} parts {:>3} contacts {:>7} triangles",
            if build.check { "checked" } else { "built" },
            entry.name,
            shape.parts.len(),
            shape.contacts.len(),
            shape.triangle_count()
        );
        built.push((entry.clone(), shape));
    }
    if !skipped.is_empty() {
        println!(
            "skipped {} shapes whose sources were not found: {}",
            skipped.len(),
            skipped.join(", ")
        );
    }
    if build.check {
        if !mismatched.is_empty() {
            return Err(anyhow::anyhow!(
                "{} library files differ from a rebuild: {}",
                mismatched.len(),
                mismatched.join(", ")
            )
            .into());
        }
        println!("{} library shapes match their rebuild", built.len());
    } else if build.only.is_empty() && skipped.is_empty() {
        let taxonomy_path = data.root().join("annotations/taxonomy.md");
        let taxonomy = std::fs::read_to_string(&taxonomy_path)
            .with_context(|| format!("{}: cannot read", taxonomy_path.display()))?;
        let readme = library_readme(&built, &taxonomy);
        io::write_atomic(&library.join("README.md"), readme.as_bytes())?;
    }
    Ok(())
}

/// The library's README: counts, the categories without a model, the taxonomy
/// (`annotations/taxonomy.md`, copied), then one row per shape.
fn library_readme(built: &[(ManifestEntry, Shape)], taxonomy: &str) -> String {
    let mut by_category: BTreeMap<&str, usize> = BTreeMap::new();
    for (entry, _) in built {
        *by_category.entry(entry.category.as_str()).or_default() += 1;
    }
    let min_shapes = crate::evolve::DEFAULT_MIN_SHAPES;
    let mut text = String::from(
        "# The shipped shape library\n\n\
         Generated by `cargo run --release -p fame-cli -- library build` from the sources and the annotations in `../annotations/` (do not edit by hand).\n\
         Every shape is a canonical GLB (see `docs/formats.md`): upright on z = 0, parts with functionality labels and semantic names, symmetry groups, contacts (from the source where it has them, else detected) and 2000 surface samples.\n\
         Licence notices are in `../LICENSES/`; CC-BY shapes are credited in `../LICENSES/ATTRIBUTION.md`.\n\n",
    );
    text.push_str(&format!(
        "{} shapes in {} categories: ",
        built.len(),
        by_category.len()
    ));
    let counts: Vec<String> = by_category
        .iter()
        .map(|(c, n)| format!("{c} {n}"))
        .collect();
    text.push_str(&counts.join(", "));
    text.push_str(".\n\n");
    let few: Vec<String> = by_category
        .iter()
        .filter(|(_, n)| **n < min_shapes)
        .map(|(c, n)| format!("{c} ({n})"))
        .collect();
    if !few.is_empty() {
        text.push_str(&format!(
            "Categories with fewer than {min_shapes} shapes get no model in the default knowledge base (`fame train --min-shapes`, default {min_shapes}): {}.\n\n",
            few.join(", ")
        ));
    }
    text.push_str(taxonomy.trim_end());
    text.push_str("\n\n## Shapes\n\n| shape | category | source | licence | creator | parts | labelled | triangles | labels | semantic names |\n| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
    for (entry, shape) in built {
        let labels: Vec<String> = shape.labels().iter().map(|l| l.to_string()).collect();
        let labelled = shape.parts.iter().filter(|p| p.label.is_some()).count();
        let semantics: std::collections::BTreeSet<&str> = shape
            .parts
            .iter()
            .filter_map(|p| p.semantic.as_ref().map(Semantic::as_str))
            .collect();
        text.push_str(&format!(
            "| `{}` | {} | {} {:?} (`{}`) | {} | {} | {} | {} | {} | {} | {} |\n",
            entry.name,
            entry.category,
            entry.library,
            entry.catalog_name,
            entry.path,
            entry.licence,
            entry.creator,
            shape.parts.len(),
            labelled,
            shape.triangle_count(),
            labels.join(", "),
            semantics.into_iter().collect::<Vec<_>>().join(", ")
        ));
    }
    text
}
