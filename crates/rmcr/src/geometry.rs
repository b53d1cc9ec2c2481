//! Closest points between line segments, in the plane and in space: the distance between
//! two capsule bodies (a module, a rod element) is the distance between their axes minus
//! their radii.
//!
//! One routine per dimension, used by every model and driver that needs a gap:
//! [`segment_distance_2d`] for the planar models' contact barrier and [`closest_points`]
//! (any dimension ≤ 3, written for 3D) for reports and 3D bodies. Both are exact for
//! non-degenerate segments and handle zero-length segments (points).

use nalgebra::{Vector2, Vector3};

/// Distance from `p` to the segment [a, b] in the plane.
#[inline]
pub fn point_segment_distance_2d(p: Vector2<f64>, a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    let e = b - a;
    let l2 = e.norm_squared();
    let t = if l2 > 0.0 { ((p - a).dot(&e) / l2).clamp(0.0, 1.0) } else { 0.0 };
    (p - a - t * e).norm()
}

#[inline]
fn cross(a: Vector2<f64>, b: Vector2<f64>) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Distance between the segments [p0, p1] and [q0, q1] in the plane (0 when they cross).
///
/// In the plane two disjoint segments are closest at an end point of one of them, so the
/// distance is the smallest of the four end-point-to-segment distances; a proper crossing
/// (strict sign changes of both orientation tests) gives 0.
///
/// The crossing test is taken only for segments that are not parallel to within 10⁻⁹ rad:
/// for (nearly) collinear segments the four side tests are round-off, and disjoint segments
/// on one line would read as crossing. Overlapping collinear or nearly parallel segments
/// have an end point on, or within 10⁻⁹ of their length of, the other segment, which the
/// point distances see.
#[inline]
pub fn segment_distance_2d(p0: Vector2<f64>, p1: Vector2<f64>, q0: Vector2<f64>, q1: Vector2<f64>) -> f64 {
    let (e, f) = (p1 - p0, q1 - q0);
    let d1 = cross(e, q0 - p0);
    let d2 = cross(e, q1 - p0);
    let d3 = cross(f, p0 - q0);
    let d4 = cross(f, p1 - q0);
    let parallel = cross(e, f).abs() <= 1e-9 * e.norm() * f.norm();
    if !parallel && d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return 0.0;
    }
    point_segment_distance_2d(p0, q0, q1)
        .min(point_segment_distance_2d(p1, q0, q1))
        .min(point_segment_distance_2d(q0, p0, p1))
        .min(point_segment_distance_2d(q1, p0, p1))
}

/// The closest points of two segments in space.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosestPoints {
    /// Parameter of the closest point on the first segment, p0 + s (p1 − p0), s ∈ [0, 1].
    pub s: f64,
    /// Parameter of the closest point on the second segment, q0 + t (q1 − q0), t ∈ [0, 1].
    pub t: f64,
    /// The closest point on the first segment.
    pub on_first: Vector3<f64>,
    /// The closest point on the second segment.
    pub on_second: Vector3<f64>,
    /// Their distance, in the segments' unit.
    pub distance: f64,
}

/// Closest points of the segments [p0, p1] and [q0, q1] in space (Ericson, *Real-Time
/// Collision Detection*, §5.1.9): minimise |p(s) − q(t)|² over the unit square, clamping
/// the unconstrained minimiser to an edge and re-solving for the other parameter. Parallel
/// segments give one of their (equally close) pairs.
pub fn closest_points(p0: Vector3<f64>, p1: Vector3<f64>, q0: Vector3<f64>, q1: Vector3<f64>) -> ClosestPoints {
    let (d1, d2, r) = (p1 - p0, q1 - q0, p0 - q0);
    let (a, e, f) = (d1.norm_squared(), d2.norm_squared(), d2.dot(&r));
    // Relative to the segments' own size, below which a segment counts as a point.
    let tiny = 1e-30 * (a + e + r.norm_squared()).max(f64::MIN_POSITIVE);
    let (s, t) = if a <= tiny && e <= tiny {
        (0.0, 0.0)
    } else if a <= tiny {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(&r);
        if e <= tiny {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(&d2);
            let denom = a * e - b * b;
            let mut s = if denom > 1e-14 * a * e { ((b * f - c * e) / denom).clamp(0.0, 1.0) } else { 0.0 };
            let mut t = (b * s + f) / e;
            if t < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            }
            (s, t)
        }
    };
    let (on_first, on_second) = (p0 + d1 * s, q0 + d2 * t);
    ClosestPoints { s, t, on_first, on_second, distance: (on_first - on_second).norm() }
}

/// Distance between the segments [p0, p1] and [q0, q1] in space.
pub fn segment_distance(p0: Vector3<f64>, p1: Vector3<f64>, q0: Vector3<f64>, q1: Vector3<f64>) -> f64 {
    closest_points(p0, p1, q0, q1).distance
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn v2(x: f64, y: f64) -> Vector2<f64> {
        Vector2::new(x, y)
    }
    fn lift(p: Vector2<f64>) -> Vector3<f64> {
        Vector3::new(p.x, p.y, 0.0)
    }

    #[test]
    fn planar_cases() {
        assert_eq!(segment_distance_2d(v2(0.0, 0.0), v2(1.0, 0.0), v2(0.0, 1.0), v2(1.0, 1.0)), 1.0);
        assert_eq!(segment_distance_2d(v2(0.0, 0.0), v2(2.0, 2.0), v2(0.0, 2.0), v2(2.0, 0.0)), 0.0);
        let d = segment_distance_2d(v2(0.0, 0.0), v2(1.0, 0.0), v2(2.0, 1.0), v2(3.0, 1.0));
        assert!((d - 2f64.sqrt()).abs() < 1e-15);
        // a T: an end point on the other segment
        assert_eq!(segment_distance_2d(v2(0.0, 0.0), v2(2.0, 0.0), v2(1.0, 0.0), v2(1.0, 3.0)), 0.0);
        // a point against a segment
        assert_eq!(segment_distance_2d(v2(1.0, 2.0), v2(1.0, 2.0), v2(0.0, 0.0), v2(3.0, 0.0)), 2.0);
    }

    #[test]
    fn skew_segments_in_space() {
        // x axis at z = 0 against the y direction at z = 1, crossing above x = 0.5
        let c = closest_points(
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.5, -1.0, 1.0),
            Vector3::new(0.5, 1.0, 1.0),
        );
        assert!((c.distance - 1.0).abs() < 1e-15 && (c.s - 0.5).abs() < 1e-15 && (c.t - 0.5).abs() < 1e-15);
        // parallel, overlapping: distance is the offset
        let d =
            segment_distance(Vector3::zeros(), Vector3::x(), Vector3::new(0.5, 0.0, 2.0), Vector3::new(3.0, 0.0, 2.0));
        assert!((d - 2.0).abs() < 1e-15);
        // two points
        assert_eq!(segment_distance(Vector3::zeros(), Vector3::zeros(), Vector3::z(), Vector3::z()), 1.0);
    }

    proptest! {
        /// The 3D routine on the plane gives the planar distance, and no sampled pair of
        /// points on the two segments is closer than it.
        #[test]
        fn space_agrees_with_plane_and_is_a_minimum(
            p in prop::array::uniform8(-3.0f64..3.0),
            z in -1.0f64..1.0,
        ) {
            let (p0, p1, q0, q1) = (v2(p[0], p[1]), v2(p[2], p[3]), v2(p[4], p[5]), v2(p[6], p[7]));
            let d2 = segment_distance_2d(p0, p1, q0, q1);
            let c = closest_points(lift(p0), lift(p1), lift(q0), lift(q1));
            prop_assert!((c.distance - d2).abs() < 1e-12, "{} vs {}", c.distance, d2);
            prop_assert!(((c.on_first - c.on_second).norm() - c.distance).abs() < 1e-15);
            // lift the second segment off the plane: distance² grows by exactly z²
            let up = Vector3::new(0.0, 0.0, z);
            let c3 = closest_points(lift(p0), lift(p1), lift(q0) + up, lift(q1) + up);
            prop_assert!((c3.distance - (d2 * d2 + z * z).sqrt()).abs() < 1e-12);
            for i in 0..=8 {
                for j in 0..=8 {
                    let a = lift(p0) + (lift(p1) - lift(p0)) * (i as f64 / 8.0);
                    let b = lift(q0) + up + (lift(q1) - lift(q0)) * (j as f64 / 8.0);
                    prop_assert!((a - b).norm() >= c3.distance - 1e-12);
                }
            }
        }
    }
}
