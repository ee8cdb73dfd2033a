//! The error type of fame-graph.

use fame_geom::PartId;

/// Everything that can go wrong in fame-graph.
///
/// Building a [`crate::RelationGraph`] checks the shape it reads: the errors name the shape
/// and the offending part or contact.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum GraphError {
    /// The shape has more parts than a [`crate::PartSet`] can hold.
    #[error("shape {shape:?} has {parts} parts; fame-graph handles at most {capacity}")]
    TooManyParts {
        /// The shape's name.
        shape: String,
        /// Its number of parts.
        parts: usize,
        /// [`crate::PartSet::CAPACITY`].
        capacity: usize,
    },
    /// Two parts of the shape have the same id.
    #[error("shape {shape:?}: two parts have the id {part}")]
    DuplicatePart {
        /// The shape's name.
        shape: String,
        /// The repeated id.
        part: PartId,
    },
    /// A contact or symmetry group names a part the shape does not have, or a caller asked
    /// about an unknown part.
    #[error("shape {shape:?}: {what} names part {part} which does not exist")]
    UnknownPart {
        /// The shape's name.
        shape: String,
        /// Which record names the part (for example `contact 3`, `symmetry group 1`).
        what: String,
        /// The unknown id.
        part: PartId,
    },
    /// A contact joins a part to itself.
    #[error("shape {shape:?}: contact {contact} joins part {part} to itself")]
    SelfContact {
        /// The shape's name.
        shape: String,
        /// The index of the contact in `shape.contacts`.
        contact: usize,
        /// The part.
        part: PartId,
    },
}

/// The result type of fame-graph.
pub type Result<T, E = GraphError> = std::result::Result<T, E>;
