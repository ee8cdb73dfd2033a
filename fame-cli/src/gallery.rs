//! `fame gallery`: the static design gallery of a run directory.
//!
//! Writes, inside the run directory:
//!
//! - `index.html` — one self-contained page (styles, script and the run's data inline):
//!   generations as rows, newest first, offspring as cards ranked by score;
//! - `thumbs/gen-NNN/<stem>.png` — a shaded thumbnail of every shape, rendered by
//!   [`crate::render`];
//! - `view/gen-NNN/<stem>.js` — the shape's GLB (surface samples left out) as a base64
//!   string in a classic script, so the 3D view also works from `file://`, where browsers
//!   refuse to fetch files;
//! - `vendor/` — the vendored `<model-viewer>` bundle and its licences.
//!
//! Thumbnails and view scripts newer than their GLB are kept, so rewriting the gallery after
//! each generation only renders the new offspring.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::SystemTime;

use anyhow::{Context, anyhow};
use clap::Args;
use fame_evolve::run::{RUN_FORMAT, RunRecord};
use fame_geom::{Label, Shape, io};
use indicatif::ParallelProgressIterator;
use rayon::prelude::*;
use serde::Serialize;
use serde_json::{Value, json};

use crate::render::{View, png_bytes, render};
use crate::{CliError, CliResult};

/// Arguments of `fame gallery`.
#[derive(Args, Debug)]
pub(crate) struct GalleryArgs {
    /// The run directory (holding `run.json`).
    #[arg(value_name = "RUN")]
    run: PathBuf,
    /// Thumbnail width and height in pixels.
    #[arg(long, default_value_t = 256)]
    thumb_size: u32,
    /// Render every thumbnail again, even those newer than their GLB.
    #[arg(long)]
    force: bool,
    /// The knowledge base whose functional spaces the 3D view draws (default: the one built
    /// into fame-func).
    #[arg(long, value_name = "MODEL")]
    model: Option<PathBuf>,
}

/// The functional spaces of `shape` under each of its own categories that `kb` models:
/// `{category: [space, ...]}`, each space its label, parts (names), kind, verdict and boxes
/// (`[min x, y, z, max x, y, z, blocked share, 1 when blocked above the kind's threshold]`,
/// rounded to 0.1 mm), as the 3D view draws them.
fn spaces_facts(shape: &Shape, kb: &fame_func::KnowledgeBase) -> Value {
    let round = |x: f64| (x * 1e4).round() / 1e4;
    let mut out = serde_json::Map::new();
    for c in &shape.categories {
        let Ok(verdicts) = kb.functional_spaces(shape, c.as_str()) else {
            continue;
        };
        let spaces: Vec<Value> = verdicts
            .iter()
            .map(|v| {
                json!({
                    "label": v.label.as_str(),
                    "kind": v.kind,
                    "obstructed": v.obstructed,
                    "obstruction": round(v.obstruction),
                    "parts": v.parts.iter().filter_map(|&p| shape.parts.get(p).map(|p| p.name.as_str())).collect::<Vec<_>>(),
                    "boxes": v.boxes.iter().map(|(b, f)| {
                        let mut row: Vec<f64> = b.min.to_array().into_iter().chain(b.max.to_array()).map(|x| round(f64::from(x))).collect();
                        row.push(round(*f));
                        row.push(f64::from(u8::from(*f > v.kind.threshold())));
                        row
                    }).collect::<Vec<_>>(),
                })
            })
            .collect();
        out.insert(c.to_string(), Value::Array(spaces));
    }
    Value::Object(out)
}

/// The page template and its inline styles and script.
const TEMPLATE: &str = include_str!("../assets/gallery/index.html");
const STYLE: &str = include_str!("../assets/gallery/gallery.css");
const SCRIPT: &str = include_str!("../assets/gallery/gallery.js");

/// The vendored viewer and its licences, written to `RUN/vendor/`.
const VENDOR: &[(&str, &[u8])] = &[
    (
        "model-viewer-umd.min.js",
        include_bytes!("../assets/vendor/model-viewer-umd.min.js"),
    ),
    (
        "LICENSE-model-viewer",
        include_bytes!("../assets/vendor/LICENSE-model-viewer"),
    ),
    (
        "LICENSE-three.js",
        include_bytes!("../assets/vendor/LICENSE-three.js"),
    ),
    (
        "LICENSE-lit",
        include_bytes!("../assets/vendor/LICENSE-lit"),
    ),
    ("README.md", include_bytes!("../assets/vendor/README.md")),
];

/// What `fame gallery` wrote.
#[derive(Serialize, Debug)]
pub(crate) struct GallerySummary {
    /// The page.
    pub(crate) index: PathBuf,
    /// Shapes on the page.
    pub(crate) shapes: usize,
    /// Thumbnails rendered this time (the others were up to date).
    pub(crate) rendered: usize,
    /// Wall-clock milliseconds.
    pub(crate) milliseconds: f64,
}

/// One shape of the page, before its files are written.
struct Item {
    /// The GLB, relative to the run directory (`gen-NNN/<stem>.glb`).
    file: String,
    /// `thumbs/gen-NNN/<stem>.png`.
    thumb: String,
    /// `view/gen-NNN/<stem>.js`.
    view: String,
}

/// `gen-001/0003.glb` → `gen-001/0003`, refusing paths that leave the run directory.
pub(crate) fn stem_path(file: &str, run_json: &Path) -> anyhow::Result<String> {
    let path = Path::new(file);
    let safe = path
        .components()
        .all(|c| matches!(c, std::path::Component::Normal(_)));
    let stem = file.strip_suffix(".glb");
    match stem {
        Some(stem) if safe && !stem.is_empty() => Ok(stem.to_owned()),
        _ => Err(anyhow!(
            "{}: file {file:?}: expected a relative path to a .glb file inside the run",
            run_json.display()
        )),
    }
}

/// Reads and checks `run.json` (without touching the run, unlike `Run::open`).
pub(crate) fn read_record(dir: &Path) -> anyhow::Result<RunRecord> {
    let path = dir.join("run.json");
    let bytes = std::fs::read(&path).with_context(|| {
        format!(
            "{}: cannot read the run (is {} a run directory?)",
            path.display(),
            dir.display()
        )
    })?;
    let format = serde_json::from_slice::<Value>(&bytes)
        .with_context(|| format!("{}: not valid JSON", path.display()))?
        .get("format")
        .and_then(Value::as_str)
        .map(str::to_owned);
    if format.as_deref() != Some(RUN_FORMAT) {
        return Err(anyhow!(
            "{}: format: expected {RUN_FORMAT:?}, found {}",
            path.display(),
            format.map_or("none".to_owned(), |f| format!("{f:?}"))
        ));
    }
    serde_json::from_slice(&bytes).with_context(|| format!("{}: not a valid run", path.display()))
}

/// Whether `derived` exists and is at least as new as `source`.
fn up_to_date(derived: &Path, source: &Path) -> bool {
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    match (modified(derived), modified(source)) {
        (Some(d), Some(s)) => d >= s && s != SystemTime::UNIX_EPOCH,
        _ => false,
    }
}

/// A linear-RGB palette colour as a CSS hex colour (sRGB, as the thumbnails show it).
fn css_color(linear: [f32; 3]) -> String {
    let [r, g, b] = linear.map(|c| {
        let x = c.clamp(0.0, 1.0);
        let s = if x <= 0.003_130_8 {
            12.92 * x
        } else {
            1.055 * x.powf(1.0 / 2.4) - 0.055
        };
        (s * 255.0).round() as u8
    });
    format!("#{r:02x}{g:02x}{b:02x}")
}

/// Standard base64 with padding.
fn base64(bytes: &[u8]) -> String {
    const TABLE: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for (i, shift) in [18, 12, 6, 0].into_iter().enumerate() {
            if i <= chunk.len() {
                out.push(TABLE[((n >> shift) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// Escapes text for HTML.
fn html_escape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

/// Renders the thumbnail and writes the view script of one shape, unless both are up to
/// date. Returns whether it rendered, and the shape's card facts.
fn prepare(
    dir: &Path,
    item: &Item,
    view: &View,
    force: bool,
    kb: &fame_func::KnowledgeBase,
) -> CliResult<(bool, Value)> {
    let glb = dir.join(&item.file);
    let thumb = dir.join(&item.thumb);
    let script = dir.join(&item.view);
    let shape: Shape = io::read_glb(&glb)?;
    let fresh = !force && up_to_date(&thumb, &glb) && up_to_date(&script, &glb);
    if !fresh {
        for path in [&thumb, &script] {
            if let Some(parent) = path.parent() {
                std::fs::create_dir_all(parent)
                    .with_context(|| format!("{}: cannot create", parent.display()))?;
            }
        }
        let image = render(&shape, view);
        io::write_atomic(&thumb, &png_bytes(&image).map_err(CliError::Internal)?)?;
        let mut light = shape.clone();
        for part in &mut light.parts {
            part.samples = Vec::new();
        }
        let bytes = io::glb_to_vec(&light).map_err(|e| CliError::Internal(e.into()))?;
        let text = format!(
            "window.fameGlb&&window.fameGlb({},\"{}\");\n",
            json!(item.file),
            base64(&bytes)
        );
        io::write_atomic(&script, text.as_bytes())?;
    }
    let labels: Vec<String> = shape.labels().iter().map(|l| l.to_string()).collect();
    let categories: Vec<String> = shape.categories.iter().map(|c| c.to_string()).collect();
    let facts = json!({
        "shape_name": shape.name,
        "parts": shape.parts.len(),
        "labels": labels,
        "categories": categories,
        "spaces": spaces_facts(&shape, kb),
    });
    Ok((!fresh, facts))
}

/// Writes the gallery of run directory `dir`.
pub(crate) fn write_gallery(
    dir: &Path,
    view: &View,
    force: bool,
    json: bool,
    kb: &fame_func::KnowledgeBase,
) -> CliResult<GallerySummary> {
    let started = std::time::Instant::now();
    let record = read_record(dir)?;
    let run_json = dir.join("run.json");
    let run_name = std::fs::canonicalize(dir)
        .ok()
        .and_then(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .unwrap_or_else(|| dir.display().to_string());

    // Every shape of the page: the initial population, then each generation's offspring.
    let mut rows: Vec<Vec<Item>> = Vec::with_capacity(record.generations.len() + 1);
    let item = |file: &str| -> anyhow::Result<Item> {
        let stem = stem_path(file, &run_json)?;
        Ok(Item {
            file: file.to_owned(),
            thumb: format!("thumbs/{stem}.png"),
            view: format!("view/{stem}.js"),
        })
    };
    rows.push(
        record
            .initial
            .iter()
            .map(|f| item(f))
            .collect::<Result<_, _>>()?,
    );
    for generation in &record.generations {
        rows.push(
            generation
                .offspring
                .iter()
                .map(|o| item(&o.file))
                .collect::<Result<_, _>>()?,
        );
    }
    let flat: Vec<&Item> = rows.iter().flatten().collect();
    let bar = crate::progress::bar(flat.len(), "thumbnails", json);
    let prepared: Vec<(bool, Value)> = flat
        .par_iter()
        .progress_with(bar.clone())
        .map(|item| prepare(dir, item, view, force, kb))
        .collect::<CliResult<_>>()?;
    bar.finish_and_clear();
    let rendered = prepared.iter().filter(|(r, _)| *r).count();
    let mut facts = prepared.into_iter().map(|(_, f)| f);
    let mut next_fact = || facts.next().unwrap_or(Value::Null);

    // The page's data.
    let mut label_names = std::collections::BTreeSet::new();
    let mut generations = Vec::with_capacity(rows.len());
    let selected_initial: Vec<usize> = (0..record.initial.len()).collect();
    for (g, items) in rows.iter().enumerate() {
        let offspring = g.checked_sub(1).and_then(|i| record.generations.get(i));
        let selected = match offspring {
            Some(generation) => generation.selected.clone(),
            None if record.generations.is_empty() => Vec::new(),
            None => selected_initial.clone(),
        };
        let mut cards = Vec::with_capacity(items.len());
        for (rank, it) in items.iter().enumerate() {
            let fact = next_fact();
            if let Some(labels) = fact["labels"].as_array() {
                label_names.extend(labels.iter().filter_map(Value::as_str).map(str::to_owned));
            }
            let mut card = json!({
                "rank": rank,
                "file": it.file,
                "thumb": it.thumb,
                "view": it.view,
                "parts": fact["parts"],
                "labels": fact["labels"],
                "parent_next": selected.contains(&rank),
            });
            // The spaces of the best-scoring own category (the first for an initial shape).
            let spaces = fact["spaces"].as_object();
            let best_own = offspring
                .and_then(|gen_record| gen_record.offspring.get(rank))
                .and_then(|o| {
                    o.per_category
                        .iter()
                        .filter(|(c, _)| spaces.is_some_and(|s| s.contains_key(c.as_str())))
                        .max_by(|a, b| a.1.total_cmp(&b.1))
                        .map(|(c, _)| c.to_string())
                })
                .or_else(|| spaces.and_then(|s| s.keys().next().cloned()));
            if let Some(c) = &best_own {
                card["spaces_category"] = json!(c);
                card["spaces"] = fact["spaces"][c.as_str()].clone();
            }
            match offspring.and_then(|gen_record| gen_record.offspring.get(rank)) {
                Some(o) => {
                    let mut per_category = o.per_category.clone();
                    per_category.sort_by(|a, b| b.1.total_cmp(&a.1));
                    card["name"] = json!(o.name);
                    card["plausibility"] = json!(o.plausibility);
                    card["paper_plausibility"] = json!(o.paper_plausibility);
                    card["explanation"] = json!(o.explanation);
                    card["multi_functionality"] = json!(o.multi_functionality);
                    card["categories"] = json!(per_category);
                    card["target"] = json!(o.target);
                    card["donor"] = json!(o.donor);
                    card["operation"] = json!(o.operation);
                    card["removed"] = json!(o.removed);
                    card["incoming"] = json!(o.incoming);
                    card["incoming_ids"] = json!(o.incoming_ids);
                    card["placement"] = json!(o.placement);
                    card["further"] = json!(
                        o.further
                            .iter()
                            .map(|s| json!({"donor": s.donor, "incoming": s.incoming}))
                            .collect::<Vec<_>>()
                    );
                }
                None => {
                    card["name"] = fact["shape_name"].clone();
                    card["categories"] = json!(
                        fact["categories"]
                            .as_array()
                            .map(|c| c.iter().map(|name| json!([name, Value::Null])).collect())
                            .unwrap_or_else(Vec::<Value>::new)
                    );
                }
            }
            cards.push(card);
        }
        let rejected = match offspring {
            Some(generation) if g == record.generations.len() => {
                rejected_cards(dir, generation, view, force)?
            }
            _ => Vec::new(),
        };
        generations.push(json!({
            "index": g,
            "counts": offspring.map(|o| json!(o.counts)),
            "settings": offspring.and_then(|o| o.settings.clone()),
            "cards": cards,
            "rejected": rejected,
            "rejected_total": offspring.map_or(0, |o| o.rejected.len()),
        }));
    }
    let palette: BTreeMap<String, String> = label_names
        .iter()
        .map(|name| {
            let label = Label::try_new(name).ok();
            (name.clone(), css_color(io::label_color(label.as_ref())))
        })
        .collect();
    let data = json!({
        "format": "fame-gallery/1",
        "run": run_name,
        "config": record.config,
        "palette": palette,
        "unlabelled": css_color(io::label_color(None)),
        "generations": generations,
    });
    // `<` never appears raw inside the inline JSON, so `</script>` cannot end it early.
    let data_text = data.to_string().replace('<', "\\u003c");
    let page = TEMPLATE
        .replace("{{TITLE}}", &html_escape(&run_name))
        .replace("/*{{STYLE}}*/", STYLE)
        .replace("/*{{SCRIPT}}*/", SCRIPT)
        .replace("{{DATA}}", &data_text);

    let vendor = dir.join("vendor");
    std::fs::create_dir_all(&vendor)
        .with_context(|| format!("{}: cannot create", vendor.display()))?;
    for (name, bytes) in VENDOR {
        let path = vendor.join(name);
        if std::fs::read(&path).ok().as_deref() != Some(*bytes) {
            io::write_atomic(&path, bytes)?;
        }
    }
    let index = dir.join("index.html");
    io::write_atomic(&index, page.as_bytes())?;
    Ok(GallerySummary {
        index,
        shapes: flat.len(),
        rendered,
        milliseconds: started.elapsed().as_secs_f64() * 1e3,
    })
}

/// How many rejected offspring of the newest generation the page shows (with thumbnails).
const REJECTED_SHOWN: usize = 48;

/// The newest generation's rejected offspring the page shows ("Show rejected"): those a test
/// of `fame check` removed first (they say why), then the others, in enumeration order, at
/// most [`REJECTED_SHOWN`]; each made again from its crossover and rendered to
/// `thumbs/gen-NNN/rejected-<crossover>.png`. A crossover that cannot be made again is left out.
fn rejected_cards(
    dir: &Path,
    generation: &fame_evolve::run::GenerationRecord,
    view: &View,
    force: bool,
) -> CliResult<Vec<Value>> {
    if generation.rejected.is_empty() {
        return Ok(Vec::new());
    }
    let run = fame_evolve::run::Run::read(dir)?;
    let mut shown: Vec<&fame_evolve::RejectedCrossover> = generation
        .rejected
        .iter()
        .filter(|r| r.reason.is_some())
        .collect();
    shown.extend(generation.rejected.iter().filter(|r| r.reason.is_none()));
    shown.truncate(REJECTED_SHOWN);
    let folder = format!("thumbs/gen-{:03}", generation.index);
    std::fs::create_dir_all(dir.join(&folder))
        .with_context(|| format!("{}: cannot create", dir.join(&folder).display()))?;
    let cards: Vec<Option<Value>> = shown
        .par_iter()
        .map(|r| -> CliResult<Option<Value>> {
            let Ok(offspring) = run.rejected_offspring(generation.index, r.crossover) else {
                return Ok(None);
            };
            let thumb = format!("{folder}/rejected-{:05}.png", r.crossover);
            let path = dir.join(&thumb);
            if force || !path.exists() {
                let image = render(&offspring.shape, view);
                io::write_atomic(&path, &png_bytes(&image).map_err(CliError::Internal)?)?;
            }
            let l = &offspring.lineage;
            Ok(Some(json!({
                "crossover": r.crossover,
                "rejection": r.rejection,
                "reason": r.reason,
                "thumb": thumb,
                "target": l.target,
                "donor": l.donor,
                "operation": l.operation.as_str(),
                "incoming": l.incoming,
                "removed": l.removed,
            })))
        })
        .collect::<CliResult<_>>()?;
    Ok(cards.into_iter().flatten().collect())
}

/// Runs `fame gallery`.
pub(crate) fn run(args: &GalleryArgs, json: bool) -> CliResult {
    let view = View {
        size: args.thumb_size,
        ..View::default()
    };
    let (kb, _) = crate::evolve::knowledge_base(args.model.as_deref())?;
    let summary = write_gallery(&args.run, &view, args.force, json, &kb)?;
    if json {
        crate::print_json(&summary)?;
    } else {
        println!(
            "{} shapes ({} thumbnails rendered) in {:.0} ms\nopen {}",
            summary.shapes,
            summary.rendered,
            summary.milliseconds,
            summary.index.display()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_the_standard_alphabet_and_padding() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foo"), "Zm9v");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
        assert_eq!(base64(&[0xff, 0xfe]), "//4=");
    }

    #[test]
    fn stem_paths_stay_inside_the_run() {
        let json = Path::new("run.json");
        assert_eq!(stem_path("gen-001/0003.glb", json).unwrap(), "gen-001/0003");
        assert!(stem_path("../x.glb", json).is_err());
        assert!(stem_path("/etc/x.glb", json).is_err());
        assert!(stem_path("gen-001/0003.obj", json).is_err());
    }

    #[test]
    fn palette_colours_are_srgb_hex() {
        assert_eq!(css_color([0.0, 1.0, 0.0]), "#00ff00");
        assert_eq!(css_color([0.5, 0.5, 0.5]), "#bcbcbc");
    }
}
