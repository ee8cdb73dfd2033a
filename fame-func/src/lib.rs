//! Category functionality models, score normalisation and functionality partial matching
//! for FAME (Guan et al., "3D Shape Generation via Functionality-Aware Model Evolution",
//! section 4), following the authors' code where it is known (see `NOTES.md` section 5 of the
//! shared reference).
//!
//! # Overview
//!
//! * [`descriptor`]: 18 per-point descriptors in `[0, 1]` in the authors' column layout,
//!   continuous in the geometry.
//! * [`histogram`] and [`hist`]: patch histograms (420 values per proto-patch, 110 per patch
//!   pair, linear binning), the shape's proportions, and the kNN block distances (k = 5,
//!   squared L2); raw score `1 - sum w_t d_t` over 18 blocks.
//! * [`predict`]: the per-point patch predictor of each category (a small network over the
//!   point descriptors and the point's part) and part labels by the paper's rule.
//! * [`CategoryModel`] (a [`FunctionalityModel`]): proto-patches, training histograms, the
//!   predictor, and two fitted [`ScoreScale`]s, one for label fields and one for predicted
//!   ones ([`FieldSource`]).
//! * [`KnowledgeBase`]: one model per category; [`KnowledgeBase::train`] (see
//!   [`TrainingSet`]), JSON [`save`](KnowledgeBase::save) / [`load`](KnowledgeBase::load),
//!   whole-shape [`scores`](KnowledgeBase::scores), reverse beam-search
//!   [`partial_match`](KnowledgeBase::partial_match) (plausibility, multi-functionality) and
//!   [`simplified_match`](KnowledgeBase::simplified_match).
//! * [`query`]: how a shape is scored ([`ScoreOptions`]: which models, where the fields come
//!   from, ancestors left out so that every score is on the leave-one-out scale) and
//!   [`query::prepare`] for an imported shape.
//! * [`classify`]: the joint category classifier over every model's raw score.
//! * [`spaces`]: functional spaces learned from the library per category and label (the
//!   free space a function needs), stored in each model; [`obstruction`]: how partial
//!   matching checks them (with hand-made boxes as the fallback); [`spaces_eval`]: how well
//!   they tell real shapes from filled ones, leave-one-shape-out.
//! * [`evaluate`]: leave-one-shape-out quality figures, with labels removed and predicted.
//! * [`FunctionalityModel`]: the seam through which every model is used; [`ModelSet`]:
//!   models that judge shapes together, a knowledge base's or a program's own (see
//!   [`model`](mod@model) for how to plug one in).
//! * `reference` and `baseline` (feature `oracles`, for tests and benches, not a stable API):
//!   a loader for the authors' published histograms, weights and scores, which the test
//!   suite reproduces, and the partial matching before its caches, the benches' baseline.
//!
//! # Scoring a shape
//!
//! With the built-in knowledge base (the default `default-model` feature), a program that
//! depends on `fame-func` alone scores any supported file in three calls: [`load`] (which
//! prepares the shape: contacts, surface samples), [`KnowledgeBase::default_model`] and
//! [`KnowledgeBase::score`]:
//!
//! ```
//! use fame_func::KnowledgeBase;
//!
//! # let dir = tempfile::tempdir()?;
//! # let path = dir.path().join("chair.glb");
//! # fame_func::fame_geom::io::write_glb(&fame_func::fame_geom::testutil::box_chair(), &path)?;
//! let kb = KnowledgeBase::default_model()?;
//! let shape = fame_func::load(&path)?; // .glb, .obj (+ sidecar), IKEA .xml, .off/.pts (+ .seg)
//! let verdict = kb.score(&shape)?;
//! let judged = verdict.judged_category().expect("the model has categories");
//! println!("{}: plausibility {:.3} as a {}", shape.name, verdict.plausibility, judged.category);
//! assert!((0.0..=1.0).contains(&verdict.plausibility));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The whole of `examples/downstream/src/main.rs`, a program whose only dependency is
//! `fame-func` (`.ci/run` builds and runs it):
//!
//! ```no_run
//! //! Scores shape files (.glb, .obj + sidecar, IKEA .xml, .off + .seg) with fame-func's built-in
//! //! knowledge base, depending on fame-func alone (`examples/downstream/README.md`).
//! use fame_func::KnowledgeBase;
//! use std::{path::Path, process::ExitCode};
//!
//! fn run(files: &[String]) -> fame_func::Result<()> {
//!     let kb = KnowledgeBase::default_model()?;
//!     for file in files {
//!         let shape = fame_func::load(Path::new(file))?; // contacts and samples added
//!         let verdict = kb.score(&shape)?;
//!         let judged = verdict.judged_category();
//!         let c = judged.map_or("no category", |c| c.category.as_str());
//!         let (p, m) = (verdict.plausibility, verdict.multi_functionality);
//!         println!("{file}: plausibility {p:.3} as {c}, multi-functionality {m}");
//!     }
//!     Ok(())
//! }
//!
//! fn main() -> ExitCode {
//!     let files: Vec<String> = std::env::args().skip(1).collect();
//!     let result = match files.is_empty() {
//!         true => Err("usage: fame-downstream <shape file>...".to_string()),
//!         false => run(&files).map_err(|e| e.to_string()),
//!     };
//!     if let Err(e) = &result {
//!         eprintln!("fame-downstream: {e}");
//!     }
//!     ExitCode::from(u8::from(result.is_err()))
//! }
//! ```
//!
//! # Training and the parts of a score
//!
//! ```
//! use fame_func::{Categories, KnowledgeBase, PartialParams, Patches, ScoreOptions, TrainParams};
//! use fame_geom::math::Vector;
//! use fame_geom::testutil::{box_chair, box_table};
//! use fame_geom::{PartTransform, sample_surface};
//!
//! // Two chairs and two tables (the second of each stretched), sampled.
//! let mut shapes = Vec::new();
//! for (i, base) in [box_chair(), box_chair(), box_table(), box_table()].into_iter().enumerate() {
//!     let mut s = base;
//!     if i % 2 == 1 {
//!         s.transform(&PartTransform {
//!             scale: Vector::new(1.2, 0.9, 1.1),
//!             translation: Vector::ZERO,
//!         });
//!     }
//!     sample_surface(&mut s, 400, i as u64);
//!     shapes.push(s);
//! }
//! let (kb, report) = KnowledgeBase::train(&shapes, &TrainParams::default())?;
//! assert_eq!(kb.models.len(), 2); // chair and table
//! assert_eq!(report.len(), 2);
//!
//! // Every model's score of the first chair, from its labels.
//! let options = ScoreOptions {
//!     patches: Patches::Labels,
//!     categories: Categories::All,
//!     ..ScoreOptions::default()
//! };
//! let scores = kb.scores(&shapes[0], &options)?;
//! let chair = scores.iter().find(|s| s.category == "chair").unwrap();
//! let table = scores.iter().find(|s| s.category == "table").unwrap();
//! assert!(chair.raw > table.raw);
//!
//! // Partial matching with the chair's own category: plausibility = its best normalised score.
//! let m = kb.partial_match(&shapes[0], &PartialParams::default())?;
//! assert!(m.plausibility >= 0.0 && m.plausibility <= 1.0);
//! # Ok::<(), fame_func::FuncError>(())
//! ```
//!
//! # Crate features
//!
//! - `default-model` (default): [`KnowledgeBase::default_model`], the knowledge base trained
//!   on the shipped library, built into the crate (the JSON `fame train` writes). Without
//!   it, load a knowledge base from a file with [`KnowledgeBase::load`].
//! - `oracles` (off): the test oracles `baseline`, `reference` and
//!   `descriptor::point_descriptors_all_pairs`, slow reference implementations the test
//!   suite and the benches compare the fast paths with. Not part of the stable API.
//!
//! Everything is deterministic and single-threaded, except [`evaluate::evaluate`], which
//! spreads its queries over threads with the same result.

#[cfg(feature = "oracles")]
pub mod baseline;
pub mod check;
pub mod classify;
pub mod descriptor;
mod error;
pub mod evaluate;
pub mod fields;
pub mod hist;
pub mod histogram;
pub mod judged;
pub mod kb;
mod mlp;
pub mod model;
pub mod normalise;
pub mod obstruction;
pub mod partial;
pub mod predict;
pub mod query;
#[cfg(feature = "oracles")]
pub mod reference;
pub mod set;
pub mod spaces;
pub mod spaces_eval;
pub mod subsets;
pub mod train;
pub mod whole;

/// The geometry crate this one's API is written in: depend on `fame-func` alone and reach
/// shapes, meshes and loaders through it (`fame_func::fame_geom::io::read_glb`).
pub use fame_geom;
pub use fame_geom::{Category, Label, Mesh, Part, PartId, Shape};
/// The set of part indices that partial matching passes to [`SubsetScores::raw`].
pub use fame_graph::PartSet;

pub use crate::error::{FuncError, Result};
pub use crate::fields::{DescribedShape, FieldSource, PREDICTED_FLOOR, Patches, weight_field_key};
pub use crate::kb::{CategoryLabels, CategoryScore, FORMAT, KnowledgeBase};
pub use crate::model::{CategoryModel, FunctionalityModel, RawScore, SubsetMode, SubsetScores};
pub use crate::normalise::{Normalisation, ScoreScale, auc, fit_logistic, learn_block_weights};
pub use crate::partial::{
    CategoryMatch, MULTI_FUNCTIONALITY_THRESHOLD, PartialMatch, PartialParams, SubsetScore,
};
pub use crate::query::{Categories, Query, ScoreOptions, prepare};
pub use crate::set::ModelSet;
pub use crate::subsets::SubsetScorer;
pub use crate::train::{CategoryTrainReport, TrainParams, TrainingSet};

/// Reads a shape from any file [`fame_geom::io::read_any`] reads (GLB, OBJ with its sidecar,
/// IKEA MJCF, OFF with its `.seg`, STL, `.pts` point sets with their `.seg`) and prepares it
/// for scoring: a GLB with surface samples
/// (as FAME writes them) is used as it is; any other shape gets [`prepare`] (seed 0), that is
/// detected contacts and, when it has none, surface samples. The loaders' notes are dropped;
/// call `read_any` and `prepare` to keep them. Errors name the file.
///
/// ```no_run
/// let kb = fame_func::KnowledgeBase::default_model()?;
/// let shape = fame_func::load(std::path::Path::new("chair.obj"))?;
/// println!("plausibility {:.3}", kb.score(&shape)?.plausibility);
/// # Ok::<(), fame_func::FuncError>(())
/// ```
pub fn load(path: &std::path::Path) -> Result<Shape> {
    let mut shape = fame_geom::io::read_any(path)?.shape;
    let canonical = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("glb"));
    if !canonical || shape.parts.iter().all(|p| p.samples.is_empty()) {
        prepare(&mut shape, 0).map_err(|e| FuncError::Parse {
            path: path.to_path_buf(),
            field: "(shape)".into(),
            message: e.to_string(),
        })?;
    }
    Ok(shape)
}
