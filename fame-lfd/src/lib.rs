//! The Light Field Descriptor (Chen et al. 2003, as computed by their v1.8 code) and
//! LFD-based diversity selection.
//!
//! **Status: not yet implemented.** This crate is an empty shell reserved by the workspace
//! layout (see `docs/ARCHITECTURE.md`); its contents are tracked by the fame-lfd issue.
//! It will render 100 silhouettes per shape, extract ART, Fourier, eccentricity and
//! circularity coefficients, compute the min-over-rotations distance, and select a diverse
//! subset by farthest-point sampling.
