//! The FAME evolution driver: Algorithm 1 of the paper, crossover (part-group exchange),
//! insertion for missing labels, constraints, ranking and persistent runs.
//!
//! **Status: not yet implemented.** This crate is an empty shell reserved by the workspace
//! layout (see `docs/ARCHITECTURE.md`); its contents are tracked by the fame-evolve issue.
//! The building blocks it will use — shapes, placement and stability — already live in
//! [`fame_geom`].
