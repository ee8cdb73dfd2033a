//! Relation graphs, connectivity queries and part-group enumeration for FAME.
//!
//! **Status: not yet implemented.** This crate is an empty shell reserved by the workspace
//! layout (see `docs/ARCHITECTURE.md`); its contents are tracked by the fame-graph issue.
//! It will hold `RelationGraph` (a node per part, an edge per shared contact), bitset-based
//! connectivity of part subsets, and the paper's part-group enumeration.
//!
//! Until then it only re-exports nothing; depend on [`fame_geom`] for shapes.
