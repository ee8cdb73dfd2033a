//! Category functionality models, score normalisation and functionality partial matching.
//!
//! **Status: not yet implemented.** This crate is an empty shell reserved by the workspace
//! layout (see `docs/ARCHITECTURE.md`); its contents are tracked by the fame-func issue.
//! It will hold the Hu-style per-category functionality model (per-point descriptors,
//! proto-patch weight fields, patch histograms, learned block weights), the in/out-of-category
//! score normalisation and the reverse beam search for partial matching.
