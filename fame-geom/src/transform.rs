//! Per-axis scale and translation: the only deformation FAME applies to parts.

use crate::aabb::Aabb;
use crate::math::{Real, Vector};

/// `p ↦ scale ∘ p + translation` (component-wise scale, then translation).
///
/// Input shapes are pre-aligned, so placement never rotates (paper, "Part group exchange").
/// Scales are positive.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct PartTransform {
    /// Scale per axis (all positive).
    pub scale: Vector,
    /// Translation applied after the scale.
    pub translation: Vector,
}

impl Default for PartTransform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl PartTransform {
    /// The identity.
    pub const IDENTITY: PartTransform = PartTransform {
        scale: Vector::ONE,
        translation: Vector::ZERO,
    };

    /// A pure translation.
    pub fn from_translation(translation: Vector) -> Self {
        PartTransform {
            scale: Vector::ONE,
            translation,
        }
    }

    /// A scale about `center`: `p ↦ center + scale ∘ (p − center)`.
    pub fn from_scale_about(scale: Vector, center: Vector) -> Self {
        PartTransform {
            scale,
            translation: center - scale * center,
        }
    }

    /// Applies the transform to a point.
    pub fn apply(&self, point: Vector) -> Vector {
        self.scale * point + self.translation
    }

    /// Applies the transform to a unit normal: scales by the inverse scale and renormalises
    /// (normals transform by the inverse transpose). Degenerate input returns `normal`.
    pub fn apply_normal(&self, normal: Vector) -> Vector {
        let n = normal / self.scale;
        n.try_normalize().unwrap_or(normal)
    }

    /// Applies the transform to a box (exact, since scales are positive).
    pub fn apply_aabb(&self, aabb: &Aabb) -> Aabb {
        if aabb.is_empty() {
            return *aabb;
        }
        Aabb::new(self.apply(aabb.min), self.apply(aabb.max))
    }

    /// `self ∘ inner`: first `inner`, then `self`.
    pub fn after(&self, inner: &PartTransform) -> PartTransform {
        PartTransform {
            scale: self.scale * inner.scale,
            translation: self.apply(inner.translation),
        }
    }

    /// The inverse transform.
    pub fn inverse(&self) -> PartTransform {
        let inv = Vector::ONE / self.scale;
        PartTransform {
            scale: inv,
            translation: -self.translation * inv,
        }
    }

    /// Whether every component is finite and every scale positive.
    pub fn is_valid(&self) -> bool {
        self.scale.is_finite()
            && self.translation.is_finite()
            && self.scale.cmpgt(Vector::ZERO).all()
    }

    /// The largest ratio between two axis scales (1 for a uniform scale).
    pub fn anisotropy(&self) -> Real {
        self.scale.max_element() / self.scale.min_element()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn compose_and_inverse() {
        let a = PartTransform {
            scale: Vector::new(2.0, 1.0, 0.5),
            translation: Vector::new(1.0, 2.0, 3.0),
        };
        let b = PartTransform::from_scale_about(Vector::splat(3.0), Vector::ONE);
        let p = Vector::new(0.3, -0.7, 2.0);
        assert!((a.after(&b).apply(p) - a.apply(b.apply(p))).length() < 1e-5);
        assert!((a.inverse().apply(a.apply(p)) - p).length() < 1e-5);
        assert!((b.apply(Vector::ONE) - Vector::ONE).length() < 1e-6);
    }
}
