//! Integration tests of fame-evolve.

mod generation;
mod lineage;
mod run;
