//! The paper's data-augmentation experiment ("Application to data augmentation"),
//! reproduced: does adding FAME hybrids to a segmentation network's training shapes help it
//! label the parts of shapes it has not seen, whole or with parts missing?
//!
//! - [`Task`]: chairs (seat, back, leg, arm) and tables (top, leg), each part class a group of
//!   the library's semantic part names ([`Task::class_of`]).
//! - [`Cloud`]: a shape sampled with 2048 labelled points in the unit sphere; [`partial`]
//!   test shapes; [`Cloud::jittered`], the "just more data" baseline.
//! - [`PointNet`]: a PointNet segmentation network on candle's CPU tensors, seeded;
//!   [`train`] and [`evaluate`] (accuracy and mIoU).
//! - [`experiment::run`]: split the library's real shapes, evolve hybrids from the
//!   training shapes alone ([`experiment::check_split`] asserts it), train on 0, 25, 50 and
//!   100 % of them (and of as many jittered copies) over several seeds, measure, and
//!   [`plot`] the result. The `fame-augment experiment` command runs it and writes the
//!   JSON, the SVG plot and a Markdown table (`docs/augmentation.md` shows them).
//!
//! The crate sits above fame-evolve and outside `fame demo`'s dependency tree.
//!
//! # Example
//!
//! A tiny network learns to tell the seat, back and legs of a box chair apart:
//!
//! ```
//! use fame_augment::{Cloud, PointNet, PointNetConfig, Task, TrainConfig, evaluate, train};
//! use fame_geom::{Label, Semantic};
//!
//! let mut chair = fame_geom::testutil::box_chair();
//! for part in &mut chair.parts {
//!     // The box chair's parts carry functionality labels; name them as a library shape is.
//!     part.semantic = Some(match part.label.as_ref() {
//!         Some(l) if *l == Label::SITTING => Semantic::SEAT,
//!         Some(l) if *l == Label::LEANING => Semantic::BACK,
//!         _ => Semantic::LEG,
//!     });
//! }
//! let clouds: Vec<Cloud> = (0..2)
//!     .map(|seed| Cloud::sample(&chair, Task::Chair, 256, seed))
//!     .collect::<anyhow::Result<_>>()?;
//! let net = PointNet::new(&PointNetConfig::tiny(Task::Chair.classes().len()), 7)?;
//! let config = TrainConfig { steps: 40, batch: 2, points: 128, learning_rate: 1e-2, weight_decay: 0.0 };
//! let losses = train(&net, &clouds.iter().collect::<Vec<_>>(), &config, 1, |_| ())?;
//! assert!(losses[39] < losses[0]);
//! let metrics = evaluate(&net, &clouds)?;
//! assert!(metrics.accuracy > 0.5);
//! # Ok::<(), anyhow::Error>(())
//! ```

mod cloud;
pub mod experiment;
pub mod plot;
mod pointnet;
mod task;
mod train;

pub use crate::cloud::{Cloud, POINTS, origins, partial};
pub use crate::pointnet::{PointNet, PointNetConfig};
pub use crate::task::Task;
pub use crate::train::{Metrics, TrainConfig, evaluate, metrics, train};
