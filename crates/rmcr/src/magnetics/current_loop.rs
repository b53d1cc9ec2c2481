//! Circular current loop and thin coil of N turns: exact B from complete elliptic
//! integrals, exact ∇B and ∇∇B by dual numbers (docs/validation.md, circular loop and Helmholtz pair).
//!
//! Loop of radius a in its local x–y plane, centred at the origin, current I flowing
//! counter-clockwise about the local +z axis (right-hand rule), so B points along +z at the
//! centre. With ρ² = x² + y², r² = ρ² + z², α² = a² + r² − 2aρ, β² = a² + r² + 2aρ,
//! m = k² = 4aρ/β² and C = μ0 N I/π (J. C. Simpson et al., NASA/TM-2001-210563; W. R. Smythe,
//! *Static and Dynamic Electricity*, 1950):
//!
//! B_z = C / (2α²β) · [(a² − r²) E(m) + α² K(m)],
//! B_ρ = C z / (2α²βρ) · [(a² + r²) E(m) − α² K(m)].
//!
//! On the axis B_ρ/ρ is 0/0 and nearby the closed form cancels: within ρ < 10⁻² a the field
//! is the axis series B_z = B₀ − ρ²B₀''/4 + ρ⁴B₀''''/64 − ρ⁶B₀⁽⁶⁾/2304,
//! B_ρ = −ρB₀'/2 + ρ³B₀'''/16 − ρ⁵B₀⁽⁵⁾/384, with B₀(z) = μ0 N I a² / (2 (a² + z²)^{3/2})
//! (truncation ~ (ρ/a)⁸ ≈ 10⁻¹⁶ relative).
//! On the wire itself (distance below 10⁻¹⁰ a) B diverges; the source reports B = 0 and
//! ∇B = 0 there.

use super::dual::{Dual, Real};
use super::frame::{LocalField, local_field, local_hessian};
use super::{FieldSample, FieldSource, Frame};
use crate::units::MU0;
use crate::{Error, Result};
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;

/// Below this ρ/a the axis series is used.
const AXIS_RHO: f64 = 1e-2;
/// Below this (distance to the wire / a)² the point counts as on the wire.
const WIRE_DIST2: f64 = 1e-20;

/// A thin circular coil: `turns` coincident turns of radius `radius`, carrying `current`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CurrentLoop {
    /// Radius a in metres.
    pub radius: f64,
    /// Number of turns N (1 for a single loop).
    pub turns: u32,
    /// Current I in amperes, positive counter-clockwise about the axis.
    pub current: f64,
    /// Centre and axis (local z).
    pub frame: Frame,
}

impl CurrentLoop {
    /// A loop centred at `position` (m) with normal `axis`; checks radius > 0, turns ≥ 1
    /// and a finite current.
    pub fn new(radius: f64, turns: u32, current: f64, position: Vector3<f64>, axis: Vector3<f64>) -> Result<Self> {
        if !(radius > 0.0 && radius.is_finite()) {
            return Err(Error::out_of_range("loop radius (m)", radius, "> 0"));
        }
        if turns == 0 {
            return Err(Error::out_of_range("loop turns", 0.0, "≥ 1"));
        }
        if !current.is_finite() {
            return Err(Error::out_of_range("loop current (A)", current, "a finite number"));
        }
        Ok(CurrentLoop { radius, turns, current, frame: Frame::on_axis(position, axis)? })
    }

    /// Ampere-turns N·I.
    pub fn ampere_turns(&self) -> f64 {
        self.turns as f64 * self.current
    }

    /// On-axis field at signed distance `z` (m) from the centre, along the axis:
    /// B = μ0 N I a² / (2 (a² + z²)^{3/2}) (docs/validation.md, circular loop and Helmholtz pair).
    pub fn on_axis(&self, z: f64) -> f64 {
        let a = self.radius;
        MU0 * self.ampere_turns() * a * a / (2.0 * (a * a + z * z).powf(1.5))
    }
}

/// f(z) = (1 + z²)^{−3/2} and its first six derivatives, f^{(n)} = P_n(z)/(1 + z²)^{n+3/2}
/// with P_{n+1} = (1 + z²) P_n' − (2n + 3) z P_n (the loop's on-axis profile; the cylinder's
/// on-axis profile t/√(1+t²) has f as its derivative).
pub(crate) fn axis_derivatives<T: Real>(z: T) -> [T; 7] {
    let s = z * z + 1.0;
    let w = s.sqrt();
    let z2 = z * z;
    let p = [
        T::cst(1.0),
        z * -3.0,
        z2 * 12.0 - 3.0,
        z * (-z2 * 60.0 + 45.0),
        z2 * (z2 * 360.0 - 540.0) + 45.0,
        z * (z2 * (z2 * -2520.0 + 6300.0) - 1575.0),
        z2 * (z2 * (z2 * 20160.0 - 75600.0) + 37800.0) - 1575.0,
    ];
    let mut d = T::cst(1.0) / (s * w);
    let inv = T::cst(1.0) / s;
    let mut out = [T::cst(0.0); 7];
    for n in 0..7 {
        out[n] = p[n] * d;
        d = d * inv;
    }
    out
}

impl CurrentLoop {
    /// (Q, F) at dimensionless s = (ρ/a)², ẑ = z/a, with B_x = Q x/a, B_y = Q y/a,
    /// B_z = F (tesla). Written in s = ρ² rather than ρ so that the axis needs no 0/0.
    #[inline(always)]
    fn qf<T: Real>(&self, rho2: T, z: T) -> (T, T) {
        let a = self.radius;
        if rho2.re() < AXIS_RHO * AXIS_RHO {
            // Axis series of an axisymmetric harmonic field, B₀ = μ0 N I/(2a) · f(ẑ):
            // B_z = Σ (−1)^k (ρ/2)^{2k}/(k!)² B₀^{(2k)}, B_ρ/ρ = Σ (−1)^{k+1} (ρ/2)^{2k}/(2 k!(k+1)!) B₀^{(2k+1)}.
            let scale = MU0 * self.ampere_turns() / (2.0 * a);
            let f = axis_derivatives(z);
            let q = (f[1] * -0.5 + rho2 * (f[3] / 16.0 - rho2 * f[5] / 384.0)) * scale;
            let bz = (f[0] - rho2 * (f[2] / 4.0 - rho2 * (f[4] / 64.0 - rho2 * f[6] / 2304.0))) * scale;
            return (q, bz);
        }
        let rho = rho2.sqrt();
        let r2 = rho2 + z * z;
        let alpha2 = r2 + 1.0 - rho * 2.0;
        if alpha2.re() < WIRE_DIST2 {
            return (T::cst(0.0), T::cst(0.0));
        }
        let beta2 = r2 + 1.0 + rho * 2.0;
        let beta = beta2.sqrt();
        let m = rho * 4.0 / beta2;
        let (k, e) = m.ellip_ke();
        let c = T::cst(MU0 * self.ampere_turns() / (PI * a)) / (alpha2 * beta * 2.0);
        let bz = c * ((-r2 + 1.0) * e + alpha2 * k);
        let q = c * z * ((r2 + 1.0) * e - alpha2 * k) / rho2;
        (q, bz)
    }

    /// B and ∇B at local point `p` (ignoring `frame`): two-variable duals over (ρ², z),
    /// then the chain rule by hand — the fast path behind `sample`.
    #[inline]
    pub(crate) fn local_sample(&self, p: &Vector3<f64>) -> FieldSample {
        let inv = 1.0 / self.radius;
        let (x, y, z) = (p.x * inv, p.y * inv, p.z * inv);
        let (q, f) = self.qf(Dual::<f64, 2>::var(x * x + y * y, 0), Dual::var(z, 1));
        let (qs, qz, fs, fz) = (2.0 * q.d[0] * inv, q.d[1] * inv, 2.0 * f.d[0] * inv, f.d[1] * inv);
        let qv = q.v * inv;
        let g =
            Matrix3::new(qv + x * x * qs, x * y * qs, x * qz, x * y * qs, qv + y * y * qs, y * qz, x * fs, y * fs, fz);
        FieldSample { b: Vector3::new(q.v * x, q.v * y, f.v), gradient: g }
    }
}

impl LocalField for CurrentLoop {
    #[inline(always)]
    fn eval<T: Real>(&self, p: [T; 3]) -> [T; 3] {
        let inv_a = 1.0 / self.radius;
        let (x, y, z) = (p[0] * inv_a, p[1] * inv_a, p[2] * inv_a);
        let (q, f) = self.qf(x * x + y * y, z);
        [x * q, y * q, f]
    }
}

impl FieldSource for CurrentLoop {
    fn sample(&self, p: &Vector3<f64>) -> FieldSample {
        let l = self.frame.to_local(p);
        self.frame.sample_to_global(&self.local_sample(&l))
    }
    fn field(&self, p: &Vector3<f64>) -> Vector3<f64> {
        let l = self.frame.to_local(p);
        self.frame.vector_to_global(&local_field(self, &l))
    }
    fn second_derivatives(&self, p: &Vector3<f64>) -> [Matrix3<f64>; 3] {
        let l = self.frame.to_local(p);
        self.frame.hessian_to_global(&local_hessian(self, &l))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::magnetics::FieldSource;

    fn lp() -> CurrentLoop {
        CurrentLoop::new(0.04, 10, 1.5, Vector3::zeros(), Vector3::z()).unwrap()
    }

    #[test]
    fn on_axis_closed_form_validation_case_8() {
        let l = lp();
        for z in [-0.1, -0.03, 0.0, 0.01, 0.04, 0.2] {
            let b = l.field(&Vector3::new(0.0, 0.0, z));
            assert!((b.z - l.on_axis(z)).abs() < 1e-13 * l.on_axis(0.0), "z = {z}");
            assert_eq!((b.x, b.y), (0.0, 0.0));
        }
        // Centre: μ0 N I / (2a).
        let b0 = l.field(&Vector3::zeros()).z;
        assert!((b0 - MU0 * 15.0 / 0.08).abs() < 1e-15);
    }

    #[test]
    fn axis_series_and_elliptic_forms_join_continuously() {
        let l = lp();
        for z in [-0.05, 0.0, 0.013, 0.04] {
            for phi in [0.3f64, 2.0] {
                let r_in = (1.0 - 1e-9) * AXIS_RHO * l.radius;
                let r_out = (1.0 + 1e-9) * AXIS_RHO * l.radius;
                let a = l.sample(&Vector3::new(r_in * phi.cos(), r_in * phi.sin(), z));
                let b = l.sample(&Vector3::new(r_out * phi.cos(), r_out * phi.sin(), z));
                let bs = l.field(&Vector3::zeros()).norm();
                assert!((a.b - b.b).norm() < 1e-8 * bs, "B jump at z={z}: {:?} vs {:?}", a.b, b.b);
                assert!((a.gradient - b.gradient).norm() < 1e-7 * bs / l.radius, "∇B jump at z={z}");
            }
        }
    }

    #[test]
    fn fast_sample_path_equals_generic_duals() {
        let l = CurrentLoop::new(0.03, 7, -2.0, Vector3::new(0.01, 0.0, 0.0), Vector3::new(1.0, 1.0, 0.2)).unwrap();
        for p in [[0.01, 0.02, -0.03], [0.0, 0.0, 0.0], [0.04, -0.01, 0.005], [0.0101, 0.0, 0.0]] {
            let p = Vector3::from(p);
            let fast = l.sample(&p);
            let q = l.frame.to_local(&p);
            let generic = l.frame.sample_to_global(&crate::magnetics::frame::local_sample(&l, &q));
            assert!((fast.b - generic.b).norm() <= 1e-14 * generic.b.norm());
            assert!((fast.gradient - generic.gradient).norm() <= 1e-12 * generic.gradient.norm(), "{p:?}");
        }
    }

    #[test]
    fn on_the_wire_is_finite_and_documented_zero() {
        let l = lp();
        let s = l.sample(&Vector3::new(0.04, 0.0, 0.0));
        assert_eq!(s.b, Vector3::zeros());
        let h = l.second_derivatives(&Vector3::new(0.0, 0.04, 0.0));
        assert!(h.iter().all(|m| m.iter().all(|x| x.is_finite())));
        // Very close but off the wire: large, finite.
        let s = l.sample(&Vector3::new(0.04 + 1e-7, 0.0, 0.0));
        assert!(s.b.norm().is_finite() && s.b.norm() > 1.0);
    }

    #[test]
    fn bad_parameters_are_refused() {
        assert!(CurrentLoop::new(0.0, 1, 1.0, Vector3::zeros(), Vector3::z()).is_err());
        assert!(CurrentLoop::new(0.1, 0, 1.0, Vector3::zeros(), Vector3::z()).is_err());
        assert!(CurrentLoop::new(0.1, 1, f64::NAN, Vector3::zeros(), Vector3::z()).is_err());
        assert!(CurrentLoop::new(0.1, 1, 1.0, Vector3::zeros(), Vector3::zeros()).is_err());
    }
}
