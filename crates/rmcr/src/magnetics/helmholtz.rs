//! Helmholtz pairs and the three-axis Helmholtz coil system (docs/validation.md, circular loop and Helmholtz pair).
//!
//! A pair is two identical coaxial thin coils of radius R, N turns each, at ±R/2 along the
//! axis, carrying the same current in the same sense. Its centre field is
//! B₀ = (4/5)^{3/2} μ0 N I / R, and on the axis B(z)/B₀ = 1 − (144/125)(z/R)⁴ + O((z/R)⁶):
//! the separation R makes the z² term vanish.

use super::current_loop::CurrentLoop;
use super::dual::Real;
use super::frame::{LocalField, local_field, local_hessian};
use super::{FieldSample, FieldSource, Frame};
use crate::units::MU0;
use crate::{Error, Result};
use nalgebra::{Matrix3, Vector3};

/// Two coaxial coils of radius R at ±R/2 along the local z axis, same current and sense.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HelmholtzPair {
    /// Coil radius R (= separation) in metres.
    pub radius: f64,
    /// Turns per coil.
    pub turns: u32,
    /// Current in each coil, amperes (positive: B along +axis at the centre).
    pub current: f64,
    /// Centre of the pair and its axis (local z).
    pub frame: Frame,
}

impl HelmholtzPair {
    /// A pair centred at `position` with axis `axis`; checks radius > 0, turns ≥ 1.
    pub fn new(radius: f64, turns: u32, current: f64, position: Vector3<f64>, axis: Vector3<f64>) -> Result<Self> {
        // The loop constructor checks the numbers.
        CurrentLoop::new(radius, turns, current, position, axis)?;
        Ok(HelmholtzPair { radius, turns, current, frame: Frame::on_axis(position, axis)? })
    }

    /// Centre field per ampere, (4/5)^{3/2} μ0 N / R, in T/A.
    pub fn centre_field_per_ampere(&self) -> f64 {
        0.8f64.powf(1.5) * MU0 * self.turns as f64 / self.radius
    }

    /// The two coils as placed loops.
    pub fn coils(&self) -> [CurrentLoop; 2] {
        let ax = self.frame.rotation.column(2).into_owned();
        [-0.5, 0.5].map(|s| CurrentLoop {
            radius: self.radius,
            turns: self.turns,
            current: self.current,
            frame: Frame { origin: self.frame.origin + ax * (s * self.radius), rotation: self.frame.rotation },
        })
    }
}

impl LocalField for HelmholtzPair {
    #[inline(always)]
    fn eval<T: Real>(&self, p: [T; 3]) -> [T; 3] {
        let coil =
            CurrentLoop { radius: self.radius, turns: self.turns, current: self.current, frame: Frame::default() };
        let h = 0.5 * self.radius;
        let a = coil.eval([p[0], p[1], p[2] - h]);
        let b = coil.eval([p[0], p[1], p[2] + h]);
        [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
    }
}

impl FieldSource for HelmholtzPair {
    fn sample(&self, p: &Vector3<f64>) -> FieldSample {
        let l = self.frame.to_local(p);
        let coil =
            CurrentLoop { radius: self.radius, turns: self.turns, current: self.current, frame: Frame::default() };
        let h = Vector3::new(0.0, 0.0, 0.5 * self.radius);
        let s = coil.local_sample(&(l - h)) + coil.local_sample(&(l + h));
        self.frame.sample_to_global(&s)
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

/// Three orthogonal Helmholtz pairs sharing one centre, with a current limit per pair.
/// Pair k's axis is column k of `frame.rotation` (by default global x, y, z).
#[derive(Debug, Clone, PartialEq)]
pub struct HelmholtzSystem {
    /// The x, y and z pairs.
    pub pairs: [HelmholtzPair; 3],
    /// Largest |current| per pair, amperes (`f64::INFINITY` for none).
    pub max_current: [f64; 3],
    /// Workspace centre and orientation.
    pub frame: Frame,
}

/// Names of the three pairs, for messages.
pub const PAIR_NAMES: [&str; 3] = ["x pair", "y pair", "z pair"];

impl HelmholtzSystem {
    /// A system centred at `frame.origin` with pairs of the given radii (m) and turns, all
    /// currents zero.
    pub fn new(frame: Frame, radius: [f64; 3], turns: [u32; 3], max_current: [f64; 3]) -> Result<Self> {
        let mut pairs = Vec::with_capacity(3);
        for k in 0..3 {
            if !(max_current[k] > 0.0) {
                return Err(Error::out_of_range(format!("{} max current (A)", PAIR_NAMES[k]), max_current[k], "> 0"));
            }
            let axis = frame.rotation.column(k).into_owned();
            pairs.push(HelmholtzPair::new(radius[k], turns[k], 0.0, frame.origin, axis)?);
        }
        Ok(HelmholtzSystem { pairs: [pairs[0], pairs[1], pairs[2]], max_current, frame })
    }

    /// Present currents of the x, y, z pairs, amperes.
    pub fn currents(&self) -> [f64; 3] {
        self.pairs.map(|p| p.current)
    }

    /// Sets the three currents, refusing ([`Error::CurrentLimit`]) any beyond its limit.
    pub fn set_currents(&mut self, currents: [f64; 3]) -> Result<()> {
        for k in 0..3 {
            if !currents[k].is_finite() {
                return Err(Error::out_of_range(format!("{} current (A)", PAIR_NAMES[k]), currents[k], "finite"));
            }
            if currents[k].abs() > self.max_current[k] {
                return Err(Error::CurrentLimit {
                    coil: PAIR_NAMES[k].to_string(),
                    required_a: currents[k],
                    limit_a: self.max_current[k],
                });
            }
        }
        for (pair, i) in self.pairs.iter_mut().zip(currents) {
            pair.current = i;
        }
        Ok(())
    }

    /// Centre field per ampere: column k is the field (T/A) pair k makes at the centre.
    pub fn field_per_ampere(&self) -> Matrix3<f64> {
        let c = self.frame.origin;
        Matrix3::from_columns(&self.pairs.map(|p| {
            let unit = HelmholtzPair { current: 1.0, ..p };
            unit.field(&c)
        }))
    }

    /// The currents that make field `b` (T) at the centre, refusing when a pair's limit
    /// would be exceeded (the error names the pair, the current needed and the limit).
    pub fn currents_for_field(&self, b: &Vector3<f64>) -> Result<[f64; 3]> {
        let m = self.field_per_ampere();
        let i = m.lu().solve(b).ok_or_else(|| Error::Invalid {
            message: "the coil system's centre field matrix is singular (pairs not independent)".into(),
        })?;
        let currents = [i.x, i.y, i.z];
        for k in 0..3 {
            if currents[k].abs() > self.max_current[k] {
                return Err(Error::CurrentLimit {
                    coil: PAIR_NAMES[k].to_string(),
                    required_a: currents[k],
                    limit_a: self.max_current[k],
                });
            }
        }
        Ok(currents)
    }

    /// Sets the currents for field `b` (T) at the centre.
    pub fn set_field(&mut self, b: &Vector3<f64>) -> Result<[f64; 3]> {
        let i = self.currents_for_field(b)?;
        self.set_currents(i)?;
        Ok(i)
    }

    /// The largest centre-field magnitude reachable along every direction at once
    /// (T): the smallest over pairs of limit × centre field per ampere.
    pub fn max_uniform_field(&self) -> f64 {
        (0..3).map(|k| self.max_current[k] * self.pairs[k].centre_field_per_ampere()).fold(f64::INFINITY, f64::min)
    }
}

impl FieldSource for HelmholtzSystem {
    fn sample(&self, p: &Vector3<f64>) -> FieldSample {
        self.pairs.iter().filter(|c| c.current != 0.0).fold(FieldSample::zero(), |s, c| s + c.sample(p))
    }
    fn field(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.pairs.iter().filter(|c| c.current != 0.0).map(|c| c.field(p)).sum()
    }
    fn second_derivatives(&self, p: &Vector3<f64>) -> [Matrix3<f64>; 3] {
        let mut h = [Matrix3::zeros(); 3];
        for c in self.pairs.iter().filter(|c| c.current != 0.0) {
            let hc = c.second_derivatives(p);
            for i in 0..3 {
                h[i] += hc[i];
            }
        }
        h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn helmholtz_centre_field_and_uniformity_law_validation_case_8() {
        let (r, n, i) = (0.1, 50, 2.0);
        let pair = HelmholtzPair::new(r, n, i, Vector3::zeros(), Vector3::z()).unwrap();
        let b0 = 0.8f64.powf(1.5) * MU0 * n as f64 * i / r;
        let s = pair.sample(&Vector3::zeros());
        assert!((s.b.z - b0).abs() < 1e-13 * b0);
        assert!(s.gradient.norm() < 1e-12 * b0 / r, "centre gradient {:?}", s.gradient);
        // B(z)/B0 ≈ 1 − (144/125)(z/R)^4; the next term is O((z/R)^6).
        for zr in [0.02, 0.05, 0.1, 0.15] {
            let b = pair.field(&Vector3::new(0.0, 0.0, zr * r)).z / b0;
            let law = 1.0 - 144.0 / 125.0 * zr.powi(4);
            assert!((b - law).abs() < 2.0 * zr.powi(6), "z/R = {zr}: {b} vs {law}");
        }
    }

    #[test]
    fn system_currents_for_target_field_and_limits() {
        let mut sys =
            HelmholtzSystem::new(Frame::default(), [0.10, 0.12, 0.14], [100, 120, 140], [3.0, 3.0, 3.0]).unwrap();
        let target = Vector3::new(2e-3, -1e-3, 0.5e-3);
        let i = sys.set_field(&target).unwrap();
        assert!((sys.field(&Vector3::zeros()) - target).norm() < 1e-12 * target.norm());
        assert_eq!(sys.currents(), i);
        // Each pair's centre field is along its axis, so I_k = B_k / (field per ampere).
        assert!((i[0] - 2e-3 / sys.pairs[0].centre_field_per_ampere()).abs() < 1e-9);
        let err = sys.currents_for_field(&Vector3::new(0.0, 0.0, 1.0)).unwrap_err();
        match err {
            Error::CurrentLimit { coil, limit_a, .. } => {
                assert_eq!(coil, "z pair");
                assert_eq!(limit_a, 3.0);
            }
            e => panic!("unexpected {e}"),
        }
        assert!(sys.set_currents([0.0, 3.5, 0.0]).is_err());
    }
}
