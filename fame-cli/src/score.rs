//! `fame score`: how functionally plausible shapes are under a knowledge base.

use std::path::{Path, PathBuf};

use clap::Args;
use fame_func::{
    Categories, FieldSource, KnowledgeBase, MULTI_FUNCTIONALITY_THRESHOLD, PartialMatch,
    PartialParams, Patches, ScoreOptions,
};
use fame_geom::Shape;
use indicatif::ParallelProgressIterator;
use rayon::prelude::*;
use serde::Serialize;

use crate::{CliError, CliResult};

/// Arguments of `fame score`.
#[derive(Args, Debug)]
pub(crate) struct ScoreArgs {
    /// Shape files (canonical `.glb`, anything `fame import` reads, or `.pts` / `.txt` point
    /// sets; those are given detected contacts and surface samples first).
    #[arg(required = true, value_name = "SHAPE")]
    shapes: Vec<PathBuf>,
    /// The knowledge base (default: the one built into fame-func, trained on the shipped
    /// library).
    #[arg(long, value_name = "MODEL")]
    model: Option<PathBuf>,
    /// Use the simplified partial matching (the whole shape and each origin's parts) instead
    /// of the reverse beam search.
    #[arg(long)]
    simplified: bool,
    /// Categories listed per shape in the text output after the shape's own (all with
    /// `--json`).
    #[arg(long, default_value_t = 5, value_name = "N")]
    top: usize,
    /// The part names of integer `.seg` labels of OFF, OBJ and `.pts` shapes (a JSON object
    /// such as `{"1": "back", "2": "seat"}`, as `fame import --labels-map` takes); the label
    /// map then labels the named parts, and `--patches auto` scores by those labels.
    #[arg(long, value_name = "FILE")]
    labels_map: Option<PathBuf>,
    /// The label map `--labels-map` names go through (default: the data folder's
    /// `annotations/label-map.json`).
    #[arg(long, value_name = "FILE", requires = "labels_map")]
    names_map: Option<PathBuf>,
    /// Where the proto-patch weight fields come from: `auto` (the labels when any part is
    /// labelled, else predicted by each category model), `labels` or `predicted`.
    #[arg(long, value_enum, default_value_t = PatchesArg::Auto)]
    patches: PatchesArg,
    /// Also list the functional spaces of the best match's category: each labelled part's
    /// space (learned from the library, or the label's box), free or obstructed, and how
    /// much of it is blocked. `--json` always carries them.
    #[arg(long)]
    explain: bool,
    /// How plausibility is judged: `whole` (the default; every part earning its place, the
    /// tests of `fame check`, calibrated as the probability that a person keeps the shape) or
    /// `paper` (the best part subset's normalised score, maximised over categories).
    #[arg(long, value_enum, default_value_t = RankingArg::Whole)]
    ranking: RankingArg,
    /// Draw each shape's functional spaces (as `--explain` lists them) as translucent boxes,
    /// green when free and red when obstructed, into `DIR/<file stem>.spaces.glb`: a glTF
    /// picture for any viewer, not a shape file.
    #[arg(long, value_name = "DIR")]
    draw_spaces: Option<PathBuf>,
}

/// One functional space of a shape ([`fame_func::obstruction::SpaceVerdict`]).
#[derive(Serialize, Debug)]
struct SpaceReport {
    /// The label whose function needs the space.
    label: fame_geom::Label,
    /// The patch's parts (names).
    parts: Vec<String>,
    /// Where the space came from: `learned`, `pooled` or `box`.
    kind: fame_func::obstruction::SpaceKind,
    /// How much of it is blocked.
    obstruction: f64,
    /// Whether it is obstructed.
    obstructed: bool,
    /// The boxes it is drawn with: `(min, max, blocked share)`, in the shape's frame.
    boxes: Vec<([f32; 3], [f32; 3], f64)>,
}

/// `--patches`.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub(crate) enum PatchesArg {
    /// Labels when the shape has any, else predicted.
    Auto,
    /// The part labels.
    Labels,
    /// Predicted by each category model.
    Predicted,
}

impl From<PatchesArg> for Patches {
    fn from(p: PatchesArg) -> Self {
        match p {
            PatchesArg::Auto => Patches::Auto,
            PatchesArg::Labels => Patches::Labels,
            PatchesArg::Predicted => Patches::Predicted,
        }
    }
}

/// `--ranking`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum RankingArg {
    /// The whole shape judged, calibrated ([`fame_func::whole`]).
    Whole,
    /// The paper's rule: the best subset's score, maximised over categories.
    Paper,
}

/// One category's score of a shape.
#[derive(Serialize, Debug)]
struct CategoryReport {
    /// The category.
    category: fame_func::Category,
    /// The category's score in `[0, 1]`: the judged subset's normalised score times the
    /// shape's wholeness (0 when no subset is stable).
    score: f64,
    /// Its raw score.
    raw: f64,
    /// Whether the shape declares the category (its own categories come first).
    own: bool,
    /// Where the weight fields came from (`labels` or `predicted`).
    fields: FieldSource,
    /// Whether none of the category's proto-patches was found on the shape.
    patches_missing: bool,
    /// The normalised score of the whole shape.
    whole_shape: f64,
    /// The judged subset's parts (names), the best stable subset when there is one.
    parts: Vec<String>,
    /// Whether the judged subset is statically stable.
    stable: bool,
}

/// The best partial match of a shape.
#[derive(Serialize, Debug)]
struct BestMatch {
    /// Its category.
    category: fame_func::Category,
    /// Its normalised score (= the plausibility).
    score: f64,
    /// The parts of the subset (names).
    parts: Vec<String>,
    /// The shape's parts not in the subset.
    left_out: Vec<String>,
}

/// What `fame score` reports about one shape.
#[derive(Serialize, Debug)]
struct ShapeScore {
    /// The file.
    file: PathBuf,
    /// The shape's name.
    name: String,
    /// Its declared categories.
    declared: Vec<String>,
    /// Plausibility by `--ranking`: the probability that a person would keep the shape
    /// (`whole`), or the paper's rule.
    plausibility: f64,
    /// The ranking plausibility was judged by (`whole` or `paper`).
    ranking: &'static str,
    /// The paper's plausibility: the best judged normalised score over categories.
    paper_plausibility: f64,
    /// Multi-functionality: categories scoring above the threshold (with `whole`, only those
    /// whose matched subset passes the tests in place).
    multi_functionality: usize,
    /// The whole-shape judgement: every part's place (earned by which category's function,
    /// holding which part up, or costing its area), the tests of `fame check` and the
    /// features the calibration weighs.
    whole: WholeReport,
    /// The share of the shape's area in its largest connected piece (every score is
    /// multiplied by it).
    wholeness: f64,
    /// The threshold.
    threshold: f64,
    /// The partial match plausibility is taken from: the best of the shape's own categories,
    /// or, for a shape of no known category, that of its most probable category.
    best: Option<BestMatch>,
    /// The category the shape most probably belongs to, by its whole-shape score
    /// (`fame_func::CategoryScore::probability`), and that probability.
    most_probable: Option<(fame_func::Category, f64)>,
    /// Where the weight fields came from.
    fields: FieldSource,
    /// The library shapes left out of every model because the shape is made of them (its
    /// parts' origins and its own name): a library shape scores its leave-one-out score.
    left_out: Vec<String>,
    /// Every category, best first.
    categories: Vec<CategoryReport>,
    /// The functional spaces of the best match's category on the whole shape (none for a
    /// shape without part labels).
    spaces: Vec<SpaceReport>,
    /// The category whose spaces these are.
    spaces_category: Option<fame_func::Category>,
}

/// The whole-shape judgement of a shape ([`fame_func::whole::Judgement`]).
#[derive(Serialize, Debug)]
struct WholeReport {
    /// The calibrated plausibility.
    plausibility: f64,
    /// The earned parts' share of the surface area.
    earned_share: f64,
    /// Every part's place.
    parts: Vec<fame_func::whole::PartEarning>,
    /// The feature values, by name.
    features: Vec<(&'static str, f64)>,
    /// The tests of `fame check` that ran, and whether each passed.
    tests: Vec<(fame_func::check::Test, bool)>,
    /// What they found.
    findings: Vec<fame_func::check::Finding>,
    /// Whether the knowledge base carries a calibration (without one, the whole plausibility
    /// is the paper's).
    calibrated: bool,
}

/// Scores one shape.
fn score(
    path: &Path,
    shape: &Shape,
    kb: &KnowledgeBase,
    args: &ScoreArgs,
) -> anyhow::Result<ShapeScore> {
    let simplified = args.simplified;
    let options = ScoreOptions {
        patches: args.patches.into(),
        categories: Categories::All,
        leave_out_ancestors: true,
    };
    let params = PartialParams {
        score: options.clone(),
        ..PartialParams::default()
    };
    let matched: PartialMatch = if simplified {
        kb.simplified_match(shape, &params)
    } else {
        kb.partial_match(shape, &params)
    }
    .map_err(|e| anyhow::anyhow!("{}: partial matching: {e}", path.display()))?;
    let judgement = fame_func::whole::judge(
        shape,
        &fame_func::ModelSet::from(kb),
        matched.clone(),
        &fame_func::check::CheckParams::default(),
    );
    let whole = kb
        .scores(shape, &options)
        .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
    let names = |parts: &[usize]| -> Vec<String> {
        parts
            .iter()
            .filter_map(|&i| shape.parts.get(i).map(|p| p.name.clone()))
            .collect()
    };
    let mut categories: Vec<CategoryReport> = matched
        .categories
        .iter()
        .map(|c| {
            let judged = c.judged();
            CategoryReport {
                category: c.category.clone(),
                score: c.score,
                raw: judged.raw,
                own: c.relevant,
                fields: c.source,
                patches_missing: c.patches_missing,
                whole_shape: whole
                    .iter()
                    .find(|w| w.category == c.category)
                    .map_or(0.0, |w| w.normalised),
                parts: names(&judged.parts),
                stable: judged.stable,
            }
        })
        .collect();
    categories.sort_by(|a, b| {
        b.own
            .cmp(&a.own)
            .then(b.score.total_cmp(&a.score))
            .then_with(|| a.category.cmp(&b.category))
    });
    // The category plausibility is taken from: the best own one, or the most probable one
    // for a shape of no known category.
    let best = matched.judged.map(|i| &matched.categories[i]).map(|c| {
        let judged = c.judged();
        BestMatch {
            category: c.category.clone(),
            score: c.score,
            parts: names(&judged.parts),
            left_out: shape
                .parts
                .iter()
                .enumerate()
                .filter(|(i, _)| !judged.parts.contains(i))
                .map(|(_, p)| p.name.clone())
                .collect(),
        }
    });
    let ancestors = fame_func::query::ancestors(shape);
    let left_out = kb
        .models
        .iter()
        .flat_map(|m| m.training_names.iter())
        .filter(|n| ancestors.contains(n.as_str()))
        .cloned()
        .collect::<std::collections::BTreeSet<String>>()
        .into_iter()
        .collect();
    let most_probable = whole
        .iter()
        .max_by(|a, b| {
            a.probability
                .total_cmp(&b.probability)
                .then_with(|| b.category.cmp(&a.category))
        })
        .map(|c| (c.category.clone(), c.probability));
    let spaces_category = best
        .as_ref()
        .map(|b| b.category.clone())
        .filter(|c| kb.model(c.as_str()).is_some());
    let spaces = match &spaces_category {
        Some(c) => kb
            .functional_spaces(shape, c.as_str())
            .map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?
            .into_iter()
            .map(|v| SpaceReport {
                label: v.label.clone(),
                parts: names(&v.parts),
                kind: v.kind,
                obstruction: v.obstruction,
                obstructed: v.obstructed,
                boxes: v
                    .boxes
                    .iter()
                    .map(|(b, f)| (b.min.to_array(), b.max.to_array(), *f))
                    .collect(),
            })
            .collect(),
        None => Vec::new(),
    };
    Ok(ShapeScore {
        spaces,
        spaces_category,
        most_probable,
        fields: Patches::from(args.patches).source_for(shape),
        left_out,
        file: path.to_path_buf(),
        name: shape.name.clone(),
        declared: shape.categories.iter().map(|c| c.to_string()).collect(),
        plausibility: match args.ranking {
            RankingArg::Whole => judgement.plausibility,
            RankingArg::Paper => matched.plausibility,
        },
        ranking: match args.ranking {
            RankingArg::Whole => "whole",
            RankingArg::Paper => "paper",
        },
        paper_plausibility: matched.plausibility,
        multi_functionality: match args.ranking {
            RankingArg::Whole => judgement.multi_functionality,
            RankingArg::Paper => matched.multi_functionality,
        },
        whole: WholeReport {
            plausibility: judgement.plausibility,
            earned_share: judgement.earned_share,
            features: fame_func::whole::FEATURES
                .iter()
                .copied()
                .zip(judgement.features.iter().copied())
                .collect(),
            tests: judgement
                .check
                .tests
                .iter()
                .map(|&t| (t, judgement.check.passed_test(t)))
                .collect(),
            findings: judgement.check.findings.clone(),
            calibrated: kb.calibration.is_some(),
            parts: judgement.parts,
        },
        wholeness: matched.wholeness,
        threshold: MULTI_FUNCTIONALITY_THRESHOLD,
        best,
        categories,
    })
}

/// Runs `fame score`.
pub(crate) fn run(args: &ScoreArgs, json: bool) -> CliResult {
    // Read everything first: a bad file fails before any work.
    let naming = args
        .labels_map
        .as_deref()
        .map(|l| crate::inspect::SegNaming::read(l, args.names_map.as_deref()))
        .transpose()?;
    let mut shapes: Vec<Shape> = args
        .shapes
        .iter()
        .map(|p| fame_func::load(p))
        .collect::<fame_func::Result<_>>()?;
    if let Some(naming) = &naming {
        for shape in &mut shapes {
            naming.apply(shape);
        }
    }
    let (kb, model) = crate::evolve::knowledge_base(args.model.as_deref())?;
    if kb.models.is_empty() {
        return Err(anyhow::anyhow!("{model}: models: the knowledge base is empty").into());
    }
    let bar = crate::progress::bar(shapes.len(), "scoring", json);
    let reports: Vec<ShapeScore> = args
        .shapes
        .par_iter()
        .zip(shapes.par_iter())
        .progress_with(bar.clone())
        .map(|(path, shape)| score(path, shape, &kb, args))
        .collect::<anyhow::Result<_>>()?;
    bar.finish_and_clear();
    if let Some(dir) = &args.draw_spaces {
        std::fs::create_dir_all(dir)
            .map_err(|e| anyhow::anyhow!("{}: cannot create: {e}", dir.display()))?;
        for (r, shape) in reports.iter().zip(&shapes) {
            let file = r
                .file
                .file_stem()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_else(|| r.name.clone());
            let out = dir.join(format!("{file}.spaces.glb"));
            let bytes = fame_geom::io::glb_with_boxes_to_vec(shape, &overlay_boxes(&r.spaces))
                .map_err(|e| anyhow::anyhow!("{}: {e}", r.file.display()))?;
            fame_geom::io::write_atomic(&out, &bytes)?;
            if !json {
                println!("drew {} spaces into {}", r.spaces.len(), out.display());
            }
        }
    }
    if json {
        println!(
            "{}",
            serde_json::to_string_pretty(&reports).map_err(|e| CliError::Internal(e.into()))?
        );
        return Ok(());
    }
    for r in &reports {
        println!(
            "{} ({}): plausibility {:.3}{}, multi-functionality {} (categories above {})",
            r.name,
            if r.declared.is_empty() {
                "no declared category".to_owned()
            } else {
                r.declared.join(", ")
            },
            r.plausibility,
            if r.ranking == "whole" {
                format!(
                    " (the probability that a person keeps it; the paper's rule gives {:.3})",
                    r.paper_plausibility
                )
            } else {
                " (the paper's rule)".to_owned()
            },
            r.multi_functionality,
            r.threshold
        );
        let failed: Vec<&str> = r
            .whole
            .tests
            .iter()
            .filter(|(_, ok)| !ok)
            .map(|(t, _)| t.name())
            .collect();
        if failed.is_empty() {
            println!(
                "  in place: passes all {} tests of fame check",
                r.whole.tests.len()
            );
        } else {
            println!("  in place: fails {}", failed.join(", "));
            for f in &r.whole.findings {
                println!("    {f}");
            }
        }
        println!(
            "  weight fields: {}{}",
            match r.fields {
                FieldSource::Labels => "the part labels",
                FieldSource::Predicted => "predicted by each category model (no labelled part)",
            },
            if r.left_out.is_empty() {
                String::new()
            } else {
                format!(
                    "; left out of the models, as the shape is made of them: {}",
                    r.left_out.join(", ")
                )
            }
        );
        if let Some((category, p)) = &r.most_probable {
            println!("  most probable category: {category} ({p:.2})");
        }
        if r.wholeness < 1.0 {
            println!(
                "  not in one piece: its largest connected piece has {:.0} % of its area, and every score counts that share",
                100.0 * r.wholeness
            );
        }
        if let Some(best) = &r.best {
            println!(
                "  best match{}: {} {:.3} on {} of {} parts ({}){}",
                if r.categories.iter().any(|c| c.own) {
                    ""
                } else {
                    " (judged as its most probable category)"
                },
                best.category,
                best.score,
                best.parts.len(),
                best.parts.len() + best.left_out.len(),
                best.parts.join(", "),
                if best.left_out.is_empty() {
                    String::new()
                } else {
                    format!("; leaves out {}", best.left_out.join(", "))
                }
            );
        }
        if args.explain {
            println!(
                "  parts ({:.0} % of the area earns its place):",
                100.0 * r.whole.earned_share
            );
            for p in &r.whole.parts {
                let how = match &p.earned {
                    fame_func::whole::Earned::Function { category, label } => format!(
                        "serves {} in the {category} match ({:.2})",
                        label.as_ref().map_or("its structure", |l| l.as_str()),
                        p.credit
                    ),
                    fame_func::whole::Earned::HoldsUp { part } => {
                        format!("holds up {part} ({:.2})", p.credit)
                    }
                    fame_func::whole::Earned::Nothing => {
                        format!(
                            "earns no place: costs {:.0} % of the area",
                            100.0 * p.area_share
                        )
                    }
                };
                println!(
                    "    {:<24} {how}{}",
                    p.name,
                    if p.fails_in_place {
                        "; fails a test in place"
                    } else {
                        ""
                    }
                );
            }
            let features: Vec<String> = r
                .whole
                .features
                .iter()
                .map(|(k, v)| format!("{k} {v:.3}"))
                .collect();
            println!("  features: {}", features.join(", "));
            match &r.spaces_category {
                None => println!("  functional spaces: no model of the best match's category"),
                Some(_) if r.spaces.is_empty() => println!(
                    "  functional spaces: none checked (no part carries a label of the category's patches)"
                ),
                Some(c) => {
                    println!("  functional spaces under the {c} model (whole shape):");
                    for sp in &r.spaces {
                        println!(
                            "    {:<10} {:<11} {:>4.0} % blocked  {} ({})",
                            sp.label.as_str(),
                            if sp.obstructed { "obstructed" } else { "free" },
                            100.0 * sp.obstruction,
                            sp.parts.join(", "),
                            match sp.kind {
                                fame_func::obstruction::SpaceKind::Learned =>
                                    "learned from the category",
                                fame_func::obstruction::SpaceKind::Pooled =>
                                    "learned from every category",
                                _ => "the label's box",
                            }
                        );
                    }
                }
            }
        }
        println!(
            "  {:<14} {:>6} {:>6} {:>6}  subset",
            "category", "score", "whole", "stable"
        );
        let own = r.categories.iter().filter(|c| c.own).count();
        for (k, c) in r.categories.iter().take(own + args.top).enumerate() {
            if k == own && own > 0 {
                println!("  (other categories)");
            }
            println!(
                "  {:<14} {:>6.3} {:>6.3} {:>6}  {} parts{}{}",
                c.category.as_str(),
                c.score,
                c.whole_shape,
                if c.stable { "yes" } else { "no" },
                c.parts.len(),
                if c.own { ", own category" } else { "" },
                if c.patches_missing {
                    ", none of its proto-patches found"
                } else {
                    ""
                }
            );
        }
    }
    Ok(())
}

/// The translucent boxes of `spaces`: each region green when free, red when blocked above
/// its kind's threshold.
fn overlay_boxes(spaces: &[SpaceReport]) -> Vec<fame_geom::io::OverlayBox> {
    let mut out = Vec::new();
    for (k, sp) in spaces.iter().enumerate() {
        let threshold = sp.kind.threshold();
        for (j, (min, max, blocked)) in sp.boxes.iter().enumerate() {
            let (rgba, state) = if *blocked > threshold {
                ([0.9, 0.15, 0.12, 0.45], "blocked")
            } else {
                ([0.15, 0.8, 0.3, 0.3], "free")
            };
            out.push(fame_geom::io::OverlayBox {
                name: format!(
                    "space {k}.{j}: {} of {} ({state})",
                    sp.label.as_str(),
                    sp.parts.join(", ")
                ),
                aabb: fame_geom::Aabb::new((*min).into(), (*max).into()),
                rgba,
            });
        }
    }
    out
}
