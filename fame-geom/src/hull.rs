//! 2D convex hulls (Andrew's monotone chain) and point-in-convex-polygon tests, for the
//! ground-contact support polygon of the stability check.

use std::cmp::Ordering;

use crate::math::{Real, Vector2};

/// The cross product `(a - o) × (b - o)` in f64 (positive when `o → a → b` turns left).
fn cross(o: Vector2, a: Vector2, b: Vector2) -> f64 {
    let (ox, oy) = (f64::from(o.x), f64::from(o.y));
    (f64::from(a.x) - ox) * (f64::from(b.y) - oy) - (f64::from(a.y) - oy) * (f64::from(b.x) - ox)
}

fn lexicographic(a: Vector2, b: Vector2) -> Ordering {
    a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y))
}

/// The convex hull of `points`, as indices into `points`, counter-clockwise, starting at the
/// lexicographically smallest point (smallest x, then smallest y).
///
/// Andrew's monotone chain in O(n log n). Duplicates are removed (the first occurrence is
/// kept), no hull vertex lies on the edge between its neighbours, and non-finite points are
/// ignored. Degenerate inputs give degenerate hulls: no point for no finite input, one point
/// when all points coincide, and the two extreme points when all are collinear.
pub fn convex_hull_2d_idx(points: &[Vector2]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len())
        .filter(|&i| points[i].is_finite())
        .collect();
    // A stable sort keeps the first of equal points first, so dedup keeps it.
    order.sort_by(|&a, &b| lexicographic(points[a], points[b]));
    order.dedup_by(|a, b| points[*a] == points[*b]);
    let n = order.len();
    if n <= 2 {
        return order;
    }
    let mut hull: Vec<usize> = Vec::with_capacity(n + 1);
    // Lower chain, left to right.
    for &i in &order {
        while hull.len() >= 2
            && cross(
                points[hull[hull.len() - 2]],
                points[hull[hull.len() - 1]],
                points[i],
            ) <= 0.0
        {
            hull.pop();
        }
        hull.push(i);
    }
    // Upper chain, right to left.
    let lower_len = hull.len() + 1;
    for &i in order.iter().rev().skip(1) {
        while hull.len() >= lower_len
            && cross(
                points[hull[hull.len() - 2]],
                points[hull[hull.len() - 1]],
                points[i],
            ) <= 0.0
        {
            hull.pop();
        }
        hull.push(i);
    }
    // The last point is the first one again.
    hull.pop();
    hull
}

/// The convex hull of `points`, counter-clockwise; see [`convex_hull_2d_idx`] for the rules
/// (duplicates removed, no collinear vertices, degenerate hulls of 0, 1 or 2 points).
///
/// ```
/// use fame_geom::{convex_hull_2d, math::Vector2};
///
/// let square = [Vector2::new(0.0, 0.0), Vector2::new(1.0, 0.0), Vector2::new(0.5, 0.5),
///               Vector2::new(1.0, 1.0), Vector2::new(0.0, 1.0), Vector2::new(0.5, 0.0)];
/// assert_eq!(convex_hull_2d(&square).len(), 4);
/// ```
pub fn convex_hull_2d(points: &[Vector2]) -> Vec<Vector2> {
    convex_hull_2d_idx(points)
        .into_iter()
        .map(|i| points[i])
        .collect()
}

/// The distance from `p` to the segment `[a, b]`.
pub(crate) fn distance_to_segment(p: Vector2, a: Vector2, b: Vector2) -> Real {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).length()
}

/// The signed distance from `p` to the boundary of the convex polygon `hull` (as returned by
/// [`convex_hull_2d`]): positive inside, negative outside.
///
/// For a degenerate hull (a segment or a point) it is minus the distance to it; for an empty
/// hull, negative infinity.
pub fn convex_polygon_signed_distance(p: Vector2, hull: &[Vector2]) -> Real {
    match hull.len() {
        0 => Real::NEG_INFINITY,
        1 => -(p - hull[0]).length(),
        2 => -distance_to_segment(p, hull[0], hull[1]),
        n => {
            let mut inside = true;
            let mut min_edge_line = Real::INFINITY;
            let mut min_edge_segment = Real::INFINITY;
            for i in 0..n {
                let (a, b) = (hull[i], hull[(i + 1) % n]);
                let len = (b - a).length();
                if len <= 0.0 {
                    continue;
                }
                // Distance to the edge's line, positive on the inner (left) side.
                let line = (cross(a, b, p) / f64::from(len)) as Real;
                if line < 0.0 {
                    inside = false;
                }
                min_edge_line = min_edge_line.min(line);
                min_edge_segment = min_edge_segment.min(distance_to_segment(p, a, b));
            }
            if inside {
                min_edge_line
            } else {
                -min_edge_segment
            }
        }
    }
}

/// Whether `p` lies inside or on the convex polygon `hull` (counter-clockwise, as returned by
/// [`convex_hull_2d`]), allowing `eps` of slack outside the boundary.
///
/// Degenerate hulls are handled: for two points, `p` must lie within `eps` of the segment;
/// for one point, within `eps` of it; an empty hull contains nothing.
pub fn point_in_convex_polygon(p: Vector2, hull: &[Vector2], eps: Real) -> bool {
    match hull.len() {
        0 => false,
        1 | 2 => -convex_polygon_signed_distance(p, hull) <= eps,
        n => (0..n).all(|i| {
            let (a, b) = (hull[i], hull[(i + 1) % n]);
            let len = f64::from((b - a).length());
            cross(a, b, p) >= -f64::from(eps) * len
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f32, y: f32) -> Vector2 {
        Vector2::new(x, y)
    }

    #[test]
    fn degenerate_inputs() {
        assert!(convex_hull_2d(&[]).is_empty());
        assert_eq!(convex_hull_2d(&[v(1.0, 2.0)]), vec![v(1.0, 2.0)]);
        assert_eq!(
            convex_hull_2d(&[v(1.0, 2.0), v(1.0, 2.0)]),
            vec![v(1.0, 2.0)]
        );
        let line = [v(1.0, 1.0), v(0.0, 0.0), v(2.0, 2.0), v(0.5, 0.5)];
        assert_eq!(convex_hull_2d(&line), vec![v(0.0, 0.0), v(2.0, 2.0)]);
        assert_eq!(
            convex_hull_2d(&[v(f32::NAN, 0.0), v(1.0, 0.0)]),
            vec![v(1.0, 0.0)]
        );
    }

    #[test]
    fn square_with_collinear_and_inner_points() {
        let pts = [
            v(0.0, 0.0),
            v(0.5, 0.0),
            v(1.0, 0.0),
            v(1.0, 1.0),
            v(0.0, 1.0),
            v(0.3, 0.4),
        ];
        assert_eq!(convex_hull_2d_idx(&pts), vec![0, 2, 3, 4]);
        let hull = convex_hull_2d(&pts);
        assert!(point_in_convex_polygon(v(0.5, 0.5), &hull, 0.0));
        assert!(point_in_convex_polygon(v(1.0, 0.5), &hull, 0.0));
        assert!(!point_in_convex_polygon(v(1.1, 0.5), &hull, 0.0));
        assert!(point_in_convex_polygon(v(1.05, 0.5), &hull, 0.1));
        assert!((convex_polygon_signed_distance(v(0.5, 0.5), &hull) - 0.5).abs() < 1e-6);
        assert!((convex_polygon_signed_distance(v(2.0, 0.5), &hull) + 1.0).abs() < 1e-6);
    }
}
