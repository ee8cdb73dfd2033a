//! Axis-aligned bounding boxes.

use crate::math::{Real, Vector};

/// An axis-aligned bounding box. An empty box has `min > max` on every axis.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Aabb {
    /// The smallest corner.
    pub min: Vector,
    /// The largest corner.
    pub max: Vector,
}

impl Default for Aabb {
    fn default() -> Self {
        Self::EMPTY
    }
}

impl Aabb {
    /// The empty box: the identity of [`Aabb::union`].
    pub const EMPTY: Aabb = Aabb {
        min: Vector::splat(Real::INFINITY),
        max: Vector::splat(Real::NEG_INFINITY),
    };

    /// The box with the given corners (they are sorted per axis).
    pub fn new(a: Vector, b: Vector) -> Self {
        Aabb {
            min: a.min(b),
            max: a.max(b),
        }
    }

    /// The smallest box holding every point; [`Aabb::EMPTY`] for no points.
    pub fn from_points<'a>(points: impl IntoIterator<Item = &'a Vector>) -> Self {
        points
            .into_iter()
            .fold(Self::EMPTY, |b, p| b.with_point(*p))
    }

    /// Whether the box holds no point.
    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x || self.min.y > self.max.y || self.min.z > self.max.z
    }

    /// This box grown to hold `point`.
    pub fn with_point(self, point: Vector) -> Self {
        Aabb {
            min: self.min.min(point),
            max: self.max.max(point),
        }
    }

    /// The smallest box holding both.
    pub fn union(self, other: Aabb) -> Self {
        Aabb {
            min: self.min.min(other.min),
            max: self.max.max(other.max),
        }
    }

    /// The centre (the mean of the corners).
    pub fn center(&self) -> Vector {
        (self.min + self.max) * 0.5
    }

    /// The size along each axis (zero for an empty box).
    pub fn extent(&self) -> Vector {
        if self.is_empty() {
            Vector::ZERO
        } else {
            self.max - self.min
        }
    }

    /// The length of the diagonal (zero for an empty box).
    pub fn diagonal(&self) -> Real {
        self.extent().length()
    }

    /// The index (0 = x, 1 = y, 2 = z) of the longest axis; the first one on ties.
    pub fn longest_axis(&self) -> usize {
        let e = self.extent();
        if e.x >= e.y && e.x >= e.z {
            0
        } else if e.y >= e.z {
            1
        } else {
            2
        }
    }

    /// Whether `point` lies inside or on the box.
    pub fn contains(&self, point: Vector) -> bool {
        point.cmpge(self.min).all() && point.cmple(self.max).all()
    }

    /// This box grown by `margin` on every side.
    pub fn expanded(&self, margin: Real) -> Self {
        Aabb {
            min: self.min - Vector::splat(margin),
            max: self.max + Vector::splat(margin),
        }
    }

    /// The distance between the two boxes (zero when they overlap or touch).
    pub fn distance(&self, other: &Aabb) -> Real {
        let gap = (other.min - self.max)
            .max(self.min - other.max)
            .max(Vector::ZERO);
        gap.length()
    }

    /// The eight corners.
    pub fn corners(&self) -> [Vector; 8] {
        let (a, b) = (self.min, self.max);
        [
            Vector::new(a.x, a.y, a.z),
            Vector::new(b.x, a.y, a.z),
            Vector::new(a.x, b.y, a.z),
            Vector::new(b.x, b.y, a.z),
            Vector::new(a.x, a.y, b.z),
            Vector::new(b.x, a.y, b.z),
            Vector::new(a.x, b.y, b.z),
            Vector::new(b.x, b.y, b.z),
        ]
    }
}
