//! Contact points between two parts.

use crate::math::Vector;
use crate::part::PartId;

/// A point where two parts touch. The relation graph has an edge wherever two parts share
/// at least one contact.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Contact {
    /// Where the parts touch.
    pub position: Vector,
    /// The two parts, smaller id first.
    pub parts: [PartId; 2],
}

impl Contact {
    /// A contact at `position` between parts `a` and `b` (in either order).
    pub fn new(position: Vector, a: PartId, b: PartId) -> Self {
        Contact {
            position,
            parts: if a <= b { [a, b] } else { [b, a] },
        }
    }

    /// Whether the contact touches part `id`.
    pub fn involves(&self, id: PartId) -> bool {
        self.parts[0] == id || self.parts[1] == id
    }

    /// The other part of the contact, if `id` is one of its two parts.
    pub fn other(&self, id: PartId) -> Option<PartId> {
        match self.parts {
            [a, b] if a == id => Some(b),
            [a, b] if b == id => Some(a),
            _ => None,
        }
    }

    /// Whether the contact joins parts `a` and `b` (in either order).
    pub fn joins(&self, a: PartId, b: PartId) -> bool {
        self.parts == Contact::new(Vector::ZERO, a, b).parts
    }
}

/// A set of parts that are copies of each other under a symmetry (mirror pairs of legs,
/// arms, wheels). Symmetric parts form part groups together, and alone (structure breaking).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(transparent)
)]
pub struct SymmetryGroup {
    /// The parts, in ascending id order, at least two.
    pub parts: Vec<PartId>,
}

impl SymmetryGroup {
    /// A group of the given parts (sorted, duplicates removed).
    pub fn new(parts: impl IntoIterator<Item = PartId>) -> Self {
        let mut parts: Vec<PartId> = parts.into_iter().collect();
        parts.sort_unstable();
        parts.dedup();
        SymmetryGroup { parts }
    }

    /// Whether the group holds part `id`.
    pub fn contains(&self, id: PartId) -> bool {
        self.parts.binary_search(&id).is_ok()
    }
}
