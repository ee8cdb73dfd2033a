//! Integration tests of fame-evolve.

mod generation;
mod run;
