//! One generation's crossovers, exactly as the paper's Algorithm 1 enumerates them, and the
//! validity filters applied to their offspring, in three concerns:
//!
//! - `candidates`: the enumeration over every ordered pair of parents, the cap, duplicates;
//! - `operations`: performing a crossover through fame-geom's placement, the lineage it
//!   records, replay;
//! - `validity`: the filters (intersection, detached parts, stability) and their counts.

mod candidates;
mod operations;
mod validity;

use fame_geom::{PartId, PlacementMode, Shape};

#[cfg(test)]
pub(crate) use self::candidates::duplicate_key;
pub(crate) use self::candidates::{Candidate, CrossoverSettings, Plan, Tally, plan};
pub use self::operations::replay;
pub(crate) use self::operations::{Refusal, make_checked, perform, rebuild};
pub use self::validity::{
    CrossoverCounts, RejectedCrossover, Rejection, RestingLabels, SeveredPart, ValidityParams,
    check_validity, check_validity_among, check_validity_from, severed_parts, tipping_ratio,
};

/// How an offspring was made.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Operation {
    /// Part-group exchange: a group of the target replaced by a group of the donor.
    Exchange,
    /// Part-group insertion: a donor group carrying a missing label added to the target.
    Insertion,
    /// An insertion whose location was occupied by target parts carrying no user label, so
    /// those were exchanged for the group instead (paper, "Part group insertion").
    InsertionAsExchange,
}

impl Operation {
    /// A short lowercase name (`exchange`, `insertion`, `insertion-as-exchange`).
    pub fn as_str(self) -> &'static str {
        match self {
            Operation::Exchange => "exchange",
            Operation::Insertion => "insertion",
            Operation::InsertionAsExchange => "insertion-as-exchange",
        }
    }

    /// The operation named by [`Operation::as_str`], if any.
    pub fn parse(name: &str) -> Option<Operation> {
        [
            Operation::Exchange,
            Operation::Insertion,
            Operation::InsertionAsExchange,
        ]
        .into_iter()
        .find(|o| o.as_str() == name)
    }
}

/// One further insertion, made when an offspring still missed a user label after its first
/// operation (paper, "User-in-the-loop modeling": "for each missing functionality in S_A, we
/// randomly select a part group g that possesses the missing functionality, from the pool of
/// all part groups derived from the parent shapes").
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Step {
    /// The parent the group came from.
    pub donor: String,
    /// [`Operation::Insertion`] or [`Operation::InsertionAsExchange`].
    pub operation: Operation,
    /// Names of the parts (of the offspring so far) that were removed (empty for an
    /// insertion).
    pub removed: Vec<String>,
    /// Names of the donor's parts that came in.
    pub incoming: Vec<String>,
    /// How the exchanged group was placed (`None` for a plain insertion).
    pub placement: Option<PlacementMode>,
}

/// Where an offspring came from.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Lineage {
    /// The parent that received the group (S_A in Algorithm 1).
    pub target: String,
    /// The parent that gave it (S_B).
    pub donor: String,
    /// The operation.
    pub operation: Operation,
    /// Names of the target's parts that were removed (empty for an insertion).
    pub removed: Vec<String>,
    /// Names of the donor's parts that came in.
    pub incoming: Vec<String>,
    /// Ids, in the offspring, of the parts that came in.
    pub incoming_ids: Vec<PartId>,
    /// How the exchanged group was placed (`None` for a plain insertion).
    pub placement: Option<PlacementMode>,
    /// Further insertions, in order, for user labels still missing after the first
    /// operation (empty unless two or more labels were missing).
    pub further: Vec<Step>,
    /// Whether the offspring breaks a symmetry group (the paper's structure breaking): a
    /// removed set takes some but not all parts of one of the receiving shape's symmetry
    /// groups, or an incoming set some but not all parts of one of the donor's.
    pub breaks_symmetry: bool,
}

/// An offspring and its lineage.
#[derive(Clone, Debug, PartialEq)]
pub struct Offspring {
    /// The offspring shape (upright on z = 0, categories of both parents).
    pub shape: Shape,
    /// Where it came from.
    pub lineage: Lineage,
}
