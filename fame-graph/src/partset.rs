//! `PartSet`: a fixed-capacity, `Copy` bitset over part indices.

use std::fmt;
use std::ops::{BitAnd, BitAndAssign, BitOr, BitOrAssign, Sub, SubAssign};

const WORDS: usize = 2;

/// A set of part *indices* (positions in `shape.parts`), stored inline as a 128-bit mask.
///
/// It is `Copy` and never allocates, so connectivity queries over subsets of parts
/// ([`crate::RelationGraph::is_connected`]) are bit-parallel and heap-free. The capacity is
/// [`PartSet::CAPACITY`] = 128 parts; [`crate::RelationGraph::from_shape`] refuses bigger
/// shapes with [`crate::GraphError::TooManyParts`] (the shipped library's largest shape has
/// 17 parts). Indices at or above the capacity are never members: [`PartSet::insert`] ignores
/// them and returns `false`.
///
/// The order (`Ord`) compares the raw words; it is total and deterministic, nothing more.
///
/// ```
/// use fame_graph::PartSet;
///
/// let mut set = PartSet::from_indices([3, 1, 70]);
/// assert!(set.contains(70));
/// assert_eq!(set.iter().collect::<Vec<_>>(), [1, 3, 70]);
/// set.remove(3);
/// assert_eq!(set.len(), 2);
/// assert_eq!(set | PartSet::single(5), PartSet::from_indices([1, 5, 70]));
/// ```
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct PartSet {
    words: [u64; WORDS],
}

impl PartSet {
    /// The largest number of parts a set (and so a relation graph) can index.
    pub const CAPACITY: usize = 64 * WORDS;

    /// The empty set.
    pub const EMPTY: PartSet = PartSet { words: [0; WORDS] };

    /// The set `{index}` (empty when `index` is out of capacity).
    pub fn single(index: usize) -> Self {
        let mut set = Self::EMPTY;
        set.insert(index);
        set
    }

    /// The set `{0, 1, …, n - 1}` (capped at the capacity).
    pub fn first_n(n: usize) -> Self {
        let mut set = Self::EMPTY;
        let n = n.min(Self::CAPACITY);
        for (w, word) in set.words.iter_mut().enumerate() {
            let lo = w * 64;
            if n >= lo + 64 {
                *word = u64::MAX;
            } else if n > lo {
                *word = (1u64 << (n - lo)) - 1;
            }
        }
        set
    }

    /// The set of the given indices (out-of-capacity ones are ignored).
    pub fn from_indices(indices: impl IntoIterator<Item = usize>) -> Self {
        let mut set = Self::EMPTY;
        for index in indices {
            set.insert(index);
        }
        set
    }

    /// Adds `index`; returns whether it was newly added (`false` when it was already a
    /// member or is out of capacity).
    pub fn insert(&mut self, index: usize) -> bool {
        if index >= Self::CAPACITY {
            return false;
        }
        let (w, bit) = (index / 64, 1u64 << (index % 64));
        let fresh = self.words[w] & bit == 0;
        self.words[w] |= bit;
        fresh
    }

    /// Removes `index`; returns whether it was a member.
    pub fn remove(&mut self, index: usize) -> bool {
        if index >= Self::CAPACITY {
            return false;
        }
        let (w, bit) = (index / 64, 1u64 << (index % 64));
        let present = self.words[w] & bit != 0;
        self.words[w] &= !bit;
        present
    }

    /// Whether `index` is a member.
    pub fn contains(&self, index: usize) -> bool {
        index < Self::CAPACITY && self.words[index / 64] & (1u64 << (index % 64)) != 0
    }

    /// The number of members.
    pub fn len(&self) -> usize {
        self.words.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// Whether the set is empty.
    pub fn is_empty(&self) -> bool {
        self.words.iter().all(|&w| w == 0)
    }

    /// The smallest member.
    pub fn first(&self) -> Option<usize> {
        self.words
            .iter()
            .enumerate()
            .find(|(_, w)| **w != 0)
            .map(|(i, w)| i * 64 + w.trailing_zeros() as usize)
    }

    /// The members in ascending order.
    pub fn iter(&self) -> PartSetIter {
        PartSetIter {
            words: self.words,
            word: 0,
        }
    }

    /// `self ∪ other`.
    pub fn union(self, other: PartSet) -> PartSet {
        let mut out = self;
        for (a, b) in out.words.iter_mut().zip(other.words) {
            *a |= b;
        }
        out
    }

    /// `self ∩ other`.
    pub fn intersection(self, other: PartSet) -> PartSet {
        let mut out = self;
        for (a, b) in out.words.iter_mut().zip(other.words) {
            *a &= b;
        }
        out
    }

    /// `self \ other`.
    pub fn difference(self, other: PartSet) -> PartSet {
        let mut out = self;
        for (a, b) in out.words.iter_mut().zip(other.words) {
            *a &= !b;
        }
        out
    }

    /// Whether every member of `self` is in `other`.
    pub fn is_subset(&self, other: &PartSet) -> bool {
        self.difference(*other).is_empty()
    }

    /// Whether the sets share a member.
    pub fn intersects(&self, other: &PartSet) -> bool {
        !self.intersection(*other).is_empty()
    }
}

impl fmt::Debug for PartSet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_set().entries(self.iter()).finish()
    }
}

impl BitOr for PartSet {
    type Output = PartSet;
    fn bitor(self, rhs: PartSet) -> PartSet {
        self.union(rhs)
    }
}

impl BitOrAssign for PartSet {
    fn bitor_assign(&mut self, rhs: PartSet) {
        *self = self.union(rhs);
    }
}

impl BitAnd for PartSet {
    type Output = PartSet;
    fn bitand(self, rhs: PartSet) -> PartSet {
        self.intersection(rhs)
    }
}

impl BitAndAssign for PartSet {
    fn bitand_assign(&mut self, rhs: PartSet) {
        *self = self.intersection(rhs);
    }
}

impl Sub for PartSet {
    type Output = PartSet;
    fn sub(self, rhs: PartSet) -> PartSet {
        self.difference(rhs)
    }
}

impl SubAssign for PartSet {
    fn sub_assign(&mut self, rhs: PartSet) {
        *self = self.difference(rhs);
    }
}

impl FromIterator<usize> for PartSet {
    fn from_iter<I: IntoIterator<Item = usize>>(iter: I) -> Self {
        Self::from_indices(iter)
    }
}

impl Extend<usize> for PartSet {
    fn extend<I: IntoIterator<Item = usize>>(&mut self, iter: I) {
        for index in iter {
            self.insert(index);
        }
    }
}

impl IntoIterator for PartSet {
    type Item = usize;
    type IntoIter = PartSetIter;
    fn into_iter(self) -> PartSetIter {
        self.iter()
    }
}

impl IntoIterator for &PartSet {
    type Item = usize;
    type IntoIter = PartSetIter;
    fn into_iter(self) -> PartSetIter {
        self.iter()
    }
}

/// The members of a [`PartSet`] in ascending order (see [`PartSet::iter`]).
#[derive(Clone, Debug)]
pub struct PartSetIter {
    words: [u64; WORDS],
    word: usize,
}

impl Iterator for PartSetIter {
    type Item = usize;

    fn next(&mut self) -> Option<usize> {
        while self.word < WORDS {
            let bits = self.words[self.word];
            if bits != 0 {
                self.words[self.word] = bits & (bits - 1);
                return Some(self.word * 64 + bits.trailing_zeros() as usize);
            }
            self.word += 1;
        }
        None
    }

    fn size_hint(&self) -> (usize, Option<usize>) {
        let n = self.words[self.word.min(WORDS)..]
            .iter()
            .map(|w| w.count_ones() as usize)
            .sum();
        (n, Some(n))
    }
}

impl ExactSizeIterator for PartSetIter {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_operations_match_a_vec_of_bools() {
        let a = PartSet::from_indices([0, 5, 63, 64, 127]);
        let b = PartSet::from_indices([5, 64, 100]);
        assert_eq!((a | b).iter().collect::<Vec<_>>(), [0, 5, 63, 64, 100, 127]);
        assert_eq!((a & b).iter().collect::<Vec<_>>(), [5, 64]);
        assert_eq!((a - b).iter().collect::<Vec<_>>(), [0, 63, 127]);
        assert_eq!(a.len(), 5);
        assert_eq!(a.iter().len(), 5);
        assert_eq!(b.first(), Some(5));
        assert!(!PartSet::EMPTY.intersects(&a));
        assert!((a & b).is_subset(&a));
        assert!(!PartSet::single(128).contains(128));
        assert!(PartSet::single(128).is_empty());
    }

    #[test]
    fn first_n_fills_prefixes() {
        for n in [0, 1, 63, 64, 65, 127, 128, 500] {
            let set = PartSet::first_n(n);
            assert_eq!(set.len(), n.min(PartSet::CAPACITY), "n = {n}");
            assert_eq!(set.iter().last(), n.min(128).checked_sub(1));
        }
    }
}
