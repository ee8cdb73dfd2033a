//! Relation graphs, connectivity queries and part-group enumeration for FAME.
//!
//! A shape's [`RelationGraph`] has a node per part and an edge wherever two parts share a
//! contact point (the paper's "relation graph"). It answers connectivity questions about any
//! subset of parts, given as a [`PartSet`] (a `Copy` bitset over part indices), without heap
//! allocation, and enumerates the shape's candidate [`PartGroup`]s, what crossover
//! exchanges and inserts: base groups of adjacent same-label parts or of symmetric parts,
//! their breadth-first expansions, single symmetric parts (structure breaking, off by
//! default) and the null group (insertion). By default groups are made of whole units
//! ([`RelationGraph::units`]), so a drawer moves with its knob, the four legs move together,
//! and so do repeated copies such as a bookcase's equal boards.
//!
//! # Overview
//!
//! ```
//! use fame_geom::{testutil, Label, PartId};
//! use fame_graph::{GroupKind, GroupParams, RelationGraph};
//!
//! let chair = testutil::box_chair();
//! let graph = RelationGraph::from_shape(&chair)?;
//! // The seat touches the back and the four legs.
//! assert_eq!(graph.degree(PartId(0)), 5);
//! let legs = graph.parts_with_label(&Label::SUPPORT);
//! assert!(!graph.is_connected(&legs));
//! assert!(graph.is_connected(&(legs | graph.set_of(&[PartId(0)])?)));
//!
//! let groups = graph.enumerate_groups(&GroupParams::default());
//! assert_eq!(groups.groups[0].kind, GroupKind::Null);
//! // The four legs, stored as two mirror pairs, form one unit and one base group.
//! let four_legs = groups.find(&legs).unwrap();
//! assert_eq!(four_legs.kind, GroupKind::Base);
//! assert_eq!(four_legs.adjacent_labels, [Some(Label::SITTING)]);
//! assert!(groups.groups.iter().all(|g| g.labels.len() <= 2));
//! # Ok::<(), fame_graph::GraphError>(())
//! ```
//!
//! # Crate features
//!
//! None. The relation graph is derived data, cheap to rebuild from a [`fame_geom::Shape`],
//! so it is not serialised.

mod error;
mod graph;
mod groups;
mod partset;

pub use crate::error::{GraphError, Result};
pub use crate::graph::{Components, RelationGraph};
pub use crate::groups::{
    Enumeration, GroupId, GroupKind, GroupParams, PartGroup, enumerate_groups,
};
pub use crate::partset::{PartSet, PartSetIter};
