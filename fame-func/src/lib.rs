//! Category functionality models, score normalisation and functionality partial matching.

pub mod descriptor;
mod error;
pub mod hist;
mod kb;
mod model;
mod partial;
pub mod reference;

pub use crate::error::{FuncError, Result};
pub use crate::kb::*;
pub use crate::model::*;
pub use crate::partial::*;
