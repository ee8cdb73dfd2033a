//! Category functionality models, score normalisation and functionality partial matching.

mod error;
pub mod hist;
pub mod reference;

pub use crate::error::{FuncError, Result};
