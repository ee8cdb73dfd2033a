//! Category functionality models, score normalisation and functionality partial matching
//! for FAME (Guan et al., "3D Shape Generation via Functionality-Aware Model Evolution",
//! section 4), following the authors' code where it is known (see `NOTES.md` section 5 of the
//! shared reference).
//!
//! # Overview
//!
//! * [`descriptor`]: 18 per-point descriptors in `[0, 1]` in the authors' column layout.
//! * [`hist`]: the histogram layout (420 values per proto-patch, 110 per patch pair) and the
//!   kNN block distances (k = 5, squared L2), raw score `1 - sum w_t d_t` over 17 blocks.
//! * [`reference`](mod@reference): a loader for the authors' published histograms, weights and scores; the
//!   test suite reproduces their stored scores with it.
//! * [`CategoryModel`] (a [`FunctionalityModel`]): proto-patches derived from part labels,
//!   training histograms, 17 learned block weights, normalisation ([`Normalisation`]).
//! * [`obstruction`]: the functional-space boxes per label and the obstruction test of partial
//!   matching.
//! * [`baseline`]: the partial matching before its caches, kept as the benches' baseline.
//! * [`predict`]: the per-point patch predictor for unlabelled shapes (k nearest neighbours
//!   over the descriptors) and part labels by the paper's rule.
//! * [`KnowledgeBase`]: one model per category, [`KnowledgeBase::train`], JSON
//!   [`save`](KnowledgeBase::save) / [`load`](KnowledgeBase::load),
//!   [`scores`](KnowledgeBase::scores), reverse beam-search
//!   [`partial_match`](KnowledgeBase::partial_match) (plausibility, multi-functionality) and
//!   [`simplified_match`](KnowledgeBase::simplified_match).
//!
//! ```
//! use fame_func::{KnowledgeBase, PartialParams, TrainParams};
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
//! // A chair scores higher under the chair model than under the table model.
//! let scores = kb.scores(&shapes[0], None);
//! let chair = scores.iter().find(|s| s.category == "chair").unwrap();
//! let table = scores.iter().find(|s| s.category == "table").unwrap();
//! assert!(chair.raw > table.raw);
//!
//! // Partial matching: best part subsets per category, plausibility = max normalised score.
//! let m = kb.partial_match(&shapes[0], &PartialParams::default())?;
//! assert!(m.plausibility >= 0.0 && m.plausibility <= 1.0);
//! # Ok::<(), fame_func::FuncError>(())
//! ```
//!
//! # Crate features
//!
//! None: the crate has no optional features. Everything is deterministic and single-threaded.

pub mod baseline;
pub mod descriptor;
mod error;
pub mod hist;
mod kb;
mod mlp;
mod model;
pub mod obstruction;
mod partial;
pub mod predict;
pub mod reference;

pub use crate::error::{FuncError, Result};
pub use crate::kb::*;
pub use crate::model::*;
pub use crate::partial::*;
