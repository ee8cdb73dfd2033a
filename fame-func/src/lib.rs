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
//! * [`obstruction`]: the functional-space boxes per label.
//! * [`evaluate`]: leave-one-shape-out quality figures, with labels removed and predicted.
//! * [`reference`](mod@reference): a loader for the authors' published histograms, weights
//!   and scores; the test suite reproduces their stored scores with it.
//! * [`baseline`]: the partial matching before its caches, kept as the benches' baseline.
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
//! None: the crate has no optional features. Everything is deterministic and single-threaded,
//! except [`evaluate::evaluate`], which spreads its queries over threads with the same result.

pub mod baseline;
pub mod classify;
pub mod descriptor;
mod error;
pub mod evaluate;
pub mod hist;
pub mod histogram;
mod kb;
mod mlp;
mod model;
pub mod normalise;
pub mod obstruction;
mod partial;
pub mod predict;
pub mod query;
pub mod reference;
mod train;

pub use crate::error::{FuncError, Result};
pub use crate::kb::*;
pub use crate::model::*;
pub use crate::normalise::{Normalisation, ScoreScale, auc, fit_logistic, learn_block_weights};
pub use crate::partial::*;
pub use crate::query::{Categories, Query, ScoreOptions};
pub use crate::train::{CategoryTrainReport, TrainParams, TrainingSet};
