//! Rotations for the 3D rod: the local chart Q exp(ω̂) of SO(3) and its exact derivatives
//! at ω = 0 (docs/rod3d.md, "Rotations").
//!
//! Every derivative the solver needs is taken at ω = 0 (the state is re-anchored after each
//! accepted step), so exp may be replaced by its second-order expansion: as a unit
//! quaternion exp(ω̂) = (1 − |ω|²/8, ω/2) + O(|ω|³), and for a body vector
//! exp(ω̂)v = v + ω × v + ½ ω × (ω × v) + O(|ω|³). Value, gradient and Hessian at 0 are then
//! exact. The rotation vector of a quaternion (w, v), w > 0, is
//! φ = 2 atan(|v|/w)/|v| · v = (2/w) f(u) v with u = |v|²/w² and f(u) = atan(√u)/√u, an
//! analytic function of u, so log is smooth through the identity (a straight rod) where the
//! usual formula divides by |v| = 0.

use crate::models::rod::jet::Jet;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

/// f(u) = atan(√u)/√u and its first two derivatives (u ≥ 0).
pub(crate) fn atan_ratio(u: f64) -> (f64, f64, f64) {
    if u < 0.1 {
        // f = Σ (−u)^k/(2k+1): 18 terms reach round-off for u < 0.1.
        let (mut f, mut f1, mut f2) = (0.0, 0.0, 0.0);
        let mut p = 1.0; // (−u)^k
        for k in 0..18 {
            f += p / (2.0 * k as f64 + 1.0);
            p *= -u;
        }
        // The derivatives by their own series (no division by u).
        let mut q = 1.0; // (−u)^(k−1)
        for k in 1..19 {
            let kf = k as f64;
            f1 -= kf / (2.0 * kf + 1.0) * q;
            q *= -u;
        }
        let mut r = 1.0; // (−u)^(k−2)
        for k in 2..20 {
            let kf = k as f64;
            f2 += kf * (kf - 1.0) / (2.0 * kf + 1.0) * r;
            r *= -u;
        }
        (f, f1, f2)
    } else {
        let r = u.sqrt();
        let f = r.atan() / r;
        let g = 1.0 / (1.0 + u) - f;
        let f1 = g / (2.0 * u);
        let f2 = (-1.0 / ((1.0 + u) * (1.0 + u)) - f1) / (2.0 * u) - f1 / u;
        (f, f1, f2)
    }
}

/// A quaternion of jets (w, x, y, z).
#[derive(Debug, Clone, Copy)]
pub(crate) struct QJet<const N: usize> {
    pub w: Jet<N>,
    pub v: [Jet<N>; 3],
}

impl<const N: usize> QJet<N> {
    /// A constant quaternion.
    pub fn constant(q: &UnitQuaternion<f64>) -> Self {
        let c = |x| Jet::constant(x);
        QJet { w: c(q.w), v: [c(q.i), c(q.j), c(q.k)] }
    }

    /// exp(ω̂) to second order about ω = 0, ω being the variables `first..first + 3`.
    pub fn exp_at_zero(first: usize) -> Self {
        let v = [Jet::var(0.0, first), Jet::var(0.0, first + 1), Jet::var(0.0, first + 2)];
        let mut w = Jet::constant(1.0);
        for i in 0..3 {
            w.h[first + i][first + i] = -0.25;
        }
        QJet { w, v: v.map(|x| x.scale(0.5)) }
    }

    /// The conjugate (inverse of a unit quaternion).
    pub fn conj(self) -> Self {
        QJet { w: self.w, v: self.v.map(|x| -x) }
    }

    /// Hamilton product.
    pub fn mul(&self, o: &Self) -> Self {
        let (a, b) = (self, o);
        let [ax, ay, az] = a.v;
        let [bx, by, bz] = b.v;
        QJet {
            w: a.w * b.w - (ax * bx + ay * by + az * bz),
            v: [
                a.w * bx + b.w * ax + (ay * bz - az * by),
                a.w * by + b.w * ay + (az * bx - ax * bz),
                a.w * bz + b.w * az + (ax * by - ay * bx),
            ],
        }
    }

    /// Rotation vector φ (log map), for w > 0.
    pub fn log(&self) -> [Jet<N>; 3] {
        let [x, y, z] = self.v;
        let s = x * x + y * y + z * z;
        let wi = self.w.recip();
        let u = s * wi * wi;
        let (f, f1, f2) = atan_ratio(u.v.max(0.0));
        let k = u.chain(f, f1, f2) * wi * 2.0;
        [x * k, y * k, z * k]
    }
}

/// Rotation vector of a unit quaternion (|φ| ≤ π).
pub(crate) fn log(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    q.scaled_axis()
}

/// The body-frame rotation vector δ with b = a · exp(δ̂) (the shorter way round).
pub(crate) fn between(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> Vector3<f64> {
    log(&(a.inverse() * b))
}

/// a · exp(δ̂), renormalised.
pub(crate) fn retract(a: &UnitQuaternion<f64>, delta: &Vector3<f64>) -> UnitQuaternion<f64> {
    let q = a * UnitQuaternion::from_scaled_axis(*delta);
    UnitQuaternion::new_normalize(q.into_inner())
}

/// Gradient and Hessian at ω = 0 of f·(Q exp(ω̂) v): with f′ = Qᵀf,
/// ∇ = v × f′ and ∇² = ½(f′vᵀ + v f′ᵀ) − (f′·v) I.
#[inline]
pub(crate) fn body_vector_derivatives(
    q: &Matrix3<f64>,
    v: &Vector3<f64>,
    f: &Vector3<f64>,
) -> (Vector3<f64>, Matrix3<f64>) {
    let fp = q.transpose() * f;
    let outer = fp * v.transpose();
    (v.cross(&fp), 0.5 * (outer + outer.transpose()) - Matrix3::identity() * fp.dot(v))
}

/// The components of Q exp(ω̂) v as jets to second order at ω = 0 (variables
/// `first..first + 3`), scaled by `scale`.
pub(crate) fn body_vector_jet<const N: usize>(
    q: &Matrix3<f64>,
    v: &Vector3<f64>,
    scale: f64,
    first: usize,
) -> [Jet<N>; 3] {
    // exp(ω̂)v = v + ω×v + ½(ω(ω·v) − v|ω|²)
    let mut local = [Jet::<N>::constant(v.x), Jet::constant(v.y), Jet::constant(v.z)];
    let e = [Vector3::x(), Vector3::y(), Vector3::z()];
    for (c, lc) in local.iter_mut().enumerate() {
        for (j, ej) in e.iter().enumerate() {
            // ∂(ω×v)_c/∂ω_j = (e_j × v)_c
            lc.g[first + j] = ej.cross(v)[c];
            for k in 0..3 {
                // ½ ∂²/∂ω_j∂ω_k of (ω_c (ω·v) − v_c |ω|²)
                let dc = |a: usize, b: usize| if a == b { 1.0 } else { 0.0 };
                lc.h[first + j][first + k] = 0.5 * (dc(c, j) * v[k] + dc(c, k) * v[j]) - v[c] * dc(j, k);
            }
        }
    }
    let mut out = [Jet::constant(0.0); 3];
    for (r, o) in out.iter_mut().enumerate() {
        *o = local[0] * (q[(r, 0)] * scale) + local[1] * (q[(r, 1)] * scale) + local[2] * (q[(r, 2)] * scale);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atan_ratio_series_and_closed_form_agree_at_the_switch() {
        for u in [0.0999999, 0.1000001, 0.05, 0.3] {
            let (f, f1, f2) = atan_ratio(u);
            let r = u.sqrt();
            assert!((f - r.atan() / r).abs() < 1e-15, "{u}");
            let h = 1e-5;
            let fd1 = (atan_ratio(u + h).0 - atan_ratio(u - h).0) / (2.0 * h);
            let fd2 = (atan_ratio(u + h).1 - atan_ratio(u - h).1) / (2.0 * h);
            assert!((f1 - fd1).abs() < 1e-9 && (f2 - fd2).abs() < 1e-8, "{u}: {f1} {fd1} {f2} {fd2}");
        }
        assert_eq!(atan_ratio(0.0), (1.0, -1.0 / 3.0, 0.4));
    }

    #[test]
    #[allow(clippy::needless_range_loop)]
    fn log_of_a_jet_quaternion_matches_the_rotation_vector_and_its_derivatives() {
        // φ(ω) = log(p0 · exp(ω̂)) against nalgebra's log of finite rotations.
        let p0 = UnitQuaternion::from_scaled_axis(Vector3::new(0.3, -0.2, 0.5));
        let j = QJet::<3>::constant(&p0).mul(&QJet::exp_at_zero(0)).log();
        let phi = |w: Vector3<f64>| (p0 * UnitQuaternion::from_scaled_axis(w)).scaled_axis();
        let h = 1e-5;
        for c in 0..3 {
            assert!((j[c].v - phi(Vector3::zeros())[c]).abs() < 1e-15);
            for a in 0..3 {
                let mut e = Vector3::zeros();
                e[a] = h;
                let d = (phi(e)[c] - phi(-e)[c]) / (2.0 * h);
                assert!((j[c].g[a] - d).abs() < 1e-9);
                for b in 0..3 {
                    let mut f = Vector3::zeros();
                    f[b] = h;
                    let d2 = (phi(e + f)[c] - phi(e - f)[c] - phi(f - e)[c] + phi(-e - f)[c]) / (4.0 * h * h);
                    assert!((j[c].h[a][b] - d2).abs() < 1e-5, "{c} {a} {b}: {} {d2}", j[c].h[a][b]);
                }
            }
        }
    }
}
