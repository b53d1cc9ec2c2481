//! Distances between points and segments in 3D, plain and as jets (docs/rod3d.md,
//! "Contact").
//!
//! In 3D two segments may be closest at interior points of both (the planar shortcut
//! through end points does not hold): [`closest_parameters`] is the exact clamped
//! minimisation (Ericson, *Real-Time Collision Detection*, §5.1.9), and the interior case
//! has its own distance, that of the two lines, d = |(p₀ − q₀)·n|/|n| with
//! n = (p₁ − p₀) × (q₁ − q₀).

use crate::models::rod::jet::Jet;
use nalgebra::Vector3;

/// Parameters (s, t) ∈ [0, 1]² of the closest points of [p0, p1] and [q0, q1]
/// ([`crate::geometry::closest_points`]).
pub(crate) fn closest_parameters(
    p0: &Vector3<f64>,
    p1: &Vector3<f64>,
    q0: &Vector3<f64>,
    q1: &Vector3<f64>,
) -> (f64, f64) {
    let c = crate::geometry::closest_points(*p0, *p1, *q0, *q1);
    (c.s, c.t)
}

/// Distance between two segments.
pub(crate) fn segment_segment(p0: &Vector3<f64>, p1: &Vector3<f64>, q0: &Vector3<f64>, q1: &Vector3<f64>) -> f64 {
    let (s, t) = closest_parameters(p0, p1, q0, q1);
    ((p0 + (p1 - p0) * s) - (q0 + (q1 - q0) * t)).norm()
}

/// Whether the closest points are interior to both segments, which are not near parallel
/// (sin² of their angle ≥ 10⁻⁶): then only the line–line distance describes the gap.
pub(crate) fn interior_case(p0: &Vector3<f64>, p1: &Vector3<f64>, q0: &Vector3<f64>, q1: &Vector3<f64>) -> bool {
    let (s, t) = closest_parameters(p0, p1, q0, q1);
    let (d1, d2) = (p1 - p0, q1 - q0);
    let n2 = d1.cross(&d2).norm_squared();
    s > 0.0 && s < 1.0 && t > 0.0 && t < 1.0 && n2 >= 1e-6 * d1.norm_squared() * d2.norm_squared()
}

/// Distance from a point to a segment.
pub(crate) fn point_segment(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let e = b - a;
    let l2 = e.norm_squared();
    let t = if l2 > 0.0 { ((p - a).dot(&e) / l2).clamp(0.0, 1.0) } else { 0.0 };
    (p - a - e * t).norm()
}

/// A vector of jets.
pub(crate) type V3<const N: usize> = [Jet<N>; 3];

/// The point with coordinates as variables `first..first + 3`.
pub(crate) fn var3<const N: usize>(p: &Vector3<f64>, first: usize) -> V3<N> {
    std::array::from_fn(|c| Jet::var(p[c], first + c))
}

/// A constant point.
pub(crate) fn const3<const N: usize>(p: &Vector3<f64>) -> V3<N> {
    std::array::from_fn(|c| Jet::constant(p[c]))
}

fn sub<const N: usize>(a: &V3<N>, b: &V3<N>) -> V3<N> {
    std::array::from_fn(|c| a[c] - b[c])
}

fn dot<const N: usize>(a: &V3<N>, b: &V3<N>) -> Jet<N> {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross<const N: usize>(a: &V3<N>, b: &V3<N>) -> V3<N> {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn value<const N: usize>(a: &V3<N>) -> Vector3<f64> {
    Vector3::new(a[0].v, a[1].v, a[2].v)
}

/// Distance from point `p` to segment [a, b] as a jet (the branch of the clamped
/// parameter at the current values).
pub(crate) fn point_segment_jet<const N: usize>(p: &V3<N>, a: &V3<N>, b: &V3<N>) -> Jet<N> {
    let (pv, av, bv) = (value(p), value(a), value(b));
    let e = bv - av;
    let l2 = e.norm_squared();
    let t = if l2 > 0.0 { (pv - av).dot(&e) / l2 } else { 0.0 };
    if t <= 0.0 {
        let d = sub(p, a);
        dot(&d, &d).sqrt()
    } else if t >= 1.0 {
        let d = sub(p, b);
        dot(&d, &d).sqrt()
    } else {
        let ej = sub(b, a);
        let c = cross(&sub(p, a), &ej);
        (dot(&c, &c) * dot(&ej, &ej).recip()).sqrt()
    }
}

/// Distance between the lines through [p0, p1] and [q0, q1] as a jet (not parallel).
pub(crate) fn line_line_jet<const N: usize>(p0: &V3<N>, p1: &V3<N>, q0: &V3<N>, q1: &V3<N>) -> Jet<N> {
    let n = cross(&sub(p1, p0), &sub(q1, q0));
    let w = dot(&sub(p0, q0), &n);
    (w * w * dot(&n, &n).recip()).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn brute(p0: &Vector3<f64>, p1: &Vector3<f64>, q0: &Vector3<f64>, q1: &Vector3<f64>) -> f64 {
        let mut best = f64::INFINITY;
        let n = 400;
        for i in 0..=n {
            let p = p0 + (p1 - p0) * (i as f64 / n as f64);
            best = best.min(point_segment(&p, q0, q1));
        }
        best
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn segment_distance_is_the_minimum_over_both_segments(c in proptest::collection::vec(-1.0..1.0f64, 12)) {
            let v = |i: usize| Vector3::new(c[i], c[i + 1], c[i + 2]);
            let (p0, p1, q0, q1) = (v(0), v(3), v(6), v(9));
            let d = segment_segment(&p0, &p1, &q0, &q1);
            let b = brute(&p0, &p1, &q0, &q1);
            // the sampled minimum is above the exact one by at most half a sample spacing
            // (the distance is 1-Lipschitz along the segment)
            prop_assert!(d <= b + 1e-12 && b - d <= 0.5 * (p1 - p0).norm() / 400.0 + 1e-12, "{d} {b}");
            if interior_case(&p0, &p1, &q0, &q1) {
                let j = line_line_jet::<12>(&var3(&p0, 0), &var3(&p1, 3), &var3(&q0, 6), &var3(&q1, 9));
                prop_assert!((j.v - d).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn crossing_skew_segments_are_closest_between_their_end_points() {
        // The planar end-point rule would give 1 here; the true distance is 0.2.
        let (p0, p1) = (Vector3::new(-1.0, 0.0, 0.0), Vector3::new(1.0, 0.0, 0.0));
        let (q0, q1) = (Vector3::new(0.0, -1.0, 0.2), Vector3::new(0.0, 1.0, 0.2));
        assert!((segment_segment(&p0, &p1, &q0, &q1) - 0.2).abs() < 1e-15);
        assert!(interior_case(&p0, &p1, &q0, &q1));
        assert!(point_segment(&p0, &q0, &q1) > 1.0);
    }
}
