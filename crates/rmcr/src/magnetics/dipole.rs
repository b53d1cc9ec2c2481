//! Permanent magnets as point dipoles: moment from geometry, field, force, torque and
//! pair interaction (closed forms checked in docs/validation.md).

use super::{FieldSample, FieldSource};
use crate::units::MU0;
use crate::{Error, Result};
use nalgebra::{Matrix3, Vector3};
use std::f64::consts::PI;

/// Shape and remanence of an axially magnetised ring or cylinder magnet.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MagnetGeometry {
    /// Outer diameter in metres.
    pub outer_diameter: f64,
    /// Inner diameter in metres (0 for a solid cylinder).
    pub inner_diameter: f64,
    /// Height along the magnetisation axis in metres.
    pub height: f64,
    /// Remanence Br in tesla.
    pub remanence: f64,
}

impl MagnetGeometry {
    /// Checked constructor: positive sizes, inner < outer, Br > 0.
    pub fn new(outer_diameter: f64, inner_diameter: f64, height: f64, remanence: f64) -> Result<Self> {
        check_ring_dimensions(outer_diameter, inner_diameter, height)?;
        if !(remanence > 0.0 && remanence.is_finite()) {
            return Err(Error::out_of_range("magnet remanence (T)", remanence, "> 0"));
        }
        Ok(MagnetGeometry { outer_diameter, inner_diameter, height, remanence })
    }

    /// Magnet volume in m³.
    pub fn volume(&self) -> f64 {
        PI / 4.0 * (self.outer_diameter.powi(2) - self.inner_diameter.powi(2)) * self.height
    }

    /// Dipole moment magnitude |m| = Br·V/μ0 in A·m².
    pub fn moment(&self) -> f64 {
        self.remanence * self.volume() / MU0
    }
}

/// Checks the size of a ring or cylinder magnet (m): outer diameter and height positive and
/// finite, 0 ≤ inner < outer diameter.
pub(crate) fn check_ring_dimensions(outer_diameter: f64, inner_diameter: f64, height: f64) -> Result<()> {
    if !(outer_diameter > 0.0 && outer_diameter.is_finite()) {
        return Err(Error::out_of_range("magnet outer diameter (m)", outer_diameter, "> 0"));
    }
    if !(inner_diameter >= 0.0 && inner_diameter < outer_diameter) {
        return Err(Error::out_of_range(
            "magnet inner diameter (m)",
            inner_diameter,
            format!("0 ≤ inner < outer diameter {outer_diameter}"),
        ));
    }
    if !(height > 0.0 && height.is_finite()) {
        return Err(Error::out_of_range("magnet height (m)", height, "> 0"));
    }
    Ok(())
}

/// Flux density of a point dipole `m` at offset `r` from it,
/// B = μ0/(4π r³)·[3 r̂(r̂·m) − m].
pub fn dipole_field(m: &Vector3<f64>, r: &Vector3<f64>) -> Vector3<f64> {
    let d = r.norm();
    let u = r / d;
    MU0 / (4.0 * PI * d.powi(3)) * (3.0 * u * u.dot(m) - m)
}

/// Gradient ∂B_i/∂r_j of the dipole field at offset `r`.
pub fn dipole_field_gradient(m: &Vector3<f64>, r: &Vector3<f64>) -> Matrix3<f64> {
    // B = c [3 r (r·m)/|r|^5 − m/|r|^3], c = μ0/4π.
    let c = MU0 / (4.0 * PI);
    let d2 = r.norm_squared();
    let d = d2.sqrt();
    let d5 = d2 * d2 * d;
    let rm = r.dot(m);
    let mut g = Matrix3::zeros();
    for i in 0..3 {
        for j in 0..3 {
            let dij = if i == j { 1.0 } else { 0.0 };
            g[(i, j)] = c
                * (3.0 * (dij * rm + r[i] * m[j]) / d5 - 15.0 * r[i] * rm * r[j] / (d5 * d2) + 3.0 * m[i] * r[j] / d5);
        }
    }
    g
}

/// Pair interaction energy of dipoles `m1`, `m2` with `r` from 1 to 2,
/// U = μ0/(4π r³)[m1·m2 − 3(m1·r̂)(m2·r̂)], in joules.
pub fn interaction_energy(m1: &Vector3<f64>, m2: &Vector3<f64>, r: &Vector3<f64>) -> f64 {
    -m2.dot(&dipole_field(m1, r))
}

/// Force on dipole 2 from dipole 1, `r` from 1 to 2, in newtons:
/// F₂ = 3μ0/(4π r⁴)[(m₁·r̂)m₂ + (m₂·r̂)m₁ + (m₁·m₂)r̂ − 5(m₁·r̂)(m₂·r̂)r̂].
pub fn interaction_force(m1: &Vector3<f64>, m2: &Vector3<f64>, r: &Vector3<f64>) -> Vector3<f64> {
    let d = r.norm();
    let u = r / d;
    let a = m1.dot(&u);
    let b = m2.dot(&u);
    3.0 * MU0 / (4.0 * PI * d.powi(4)) * (a * m2 + b * m1 + m1.dot(m2) * u - 5.0 * a * b * u)
}

/// A point dipole placed in space, usable as a field source.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dipole {
    /// Position in metres.
    pub position: Vector3<f64>,
    /// Moment in A·m².
    pub moment: Vector3<f64>,
}

impl FieldSource for Dipole {
    fn sample(&self, p: &Vector3<f64>) -> FieldSample {
        let r = p - self.position;
        if r.norm_squared() == 0.0 {
            // The point field is singular at the dipole itself; report no field there
            // rather than NaN (a magnet does not act on itself).
            return FieldSample::zero();
        }
        FieldSample { b: dipole_field(&self.moment, &r), gradient: dipole_field_gradient(&self.moment, &r) }
    }

    fn second_derivatives(&self, p: &Vector3<f64>) -> [Matrix3<f64>; 3] {
        let r = p - self.position;
        let d2 = r.norm_squared();
        if d2 == 0.0 {
            return [Matrix3::zeros(); 3];
        }
        // B_i = c [3 r_i (r·m) d^-5 − m_i d^-3]; differentiate the gradient once more.
        let c = MU0 / (4.0 * PI);
        let d = d2.sqrt();
        let d5 = d2 * d2 * d;
        let d7 = d5 * d2;
        let d9 = d7 * d2;
        let m = &self.moment;
        let rm = r.dot(m);
        let del = |a: usize, b: usize| if a == b { 1.0 } else { 0.0 };
        let mut h = [Matrix3::zeros(); 3];
        for (i, hi) in h.iter_mut().enumerate() {
            for j in 0..3 {
                for k in 0..3 {
                    let t1 = 3.0 * (del(i, j) * m[k] + del(i, k) * m[j] + del(j, k) * m[i]) / d5;
                    let t2 = -15.0
                        * (del(i, j) * rm * r[k]
                            + del(i, k) * rm * r[j]
                            + del(j, k) * rm * r[i]
                            + r[i] * m[j] * r[k]
                            + r[i] * r[j] * m[k]
                            + m[i] * r[j] * r[k])
                        / d7;
                    let t3 = 105.0 * r[i] * r[j] * r[k] * rm / d9;
                    hi[(j, k)] = c * (t1 + t2 + t3);
                }
            }
        }
        h
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn paper_ring_magnet_moment() {
        let g = MagnetGeometry::new(3e-3, 1e-3, 3.3e-3, 1.3).unwrap();
        assert_relative_eq!(g.moment(), 0.02145, max_relative = 1e-3);
    }

    #[test]
    fn coaxial_pair_force_closed_form() {
        let m = 0.02;
        let r = 0.01;
        let f = interaction_force(&Vector3::new(m, 0.0, 0.0), &Vector3::new(m, 0.0, 0.0), &Vector3::new(r, 0.0, 0.0));
        assert_relative_eq!(f.x, -3.0 * MU0 * m * m / (2.0 * PI * r.powi(4)), max_relative = 1e-12);
    }

    #[test]
    fn dipole_gradients_match_finite_differences() {
        let d = Dipole { position: Vector3::new(0.001, -0.002, 0.0005), moment: Vector3::new(0.01, 0.02, -0.005) };
        let p = Vector3::new(0.01, 0.004, -0.003);
        let s = d.sample(&p);
        let h = d.second_derivatives(&p);
        let eps = 1e-7;
        for j in 0..3 {
            let mut dp = Vector3::zeros();
            dp[j] = eps;
            let sp = d.sample(&(p + dp));
            let sm = d.sample(&(p - dp));
            let fd_b = (sp.b - sm.b) / (2.0 * eps);
            let fd_g = (sp.gradient - sm.gradient) / (2.0 * eps);
            for i in 0..3 {
                assert_relative_eq!(s.gradient[(i, j)], fd_b[i], max_relative = 1e-6, epsilon = 1e-9);
                for k in 0..3 {
                    assert_relative_eq!(h[i][(k, j)], fd_g[(i, k)], max_relative = 1e-6, epsilon = 1e-6);
                }
            }
        }
    }

    #[test]
    fn force_on_dipole_is_minus_energy_gradient() {
        let m1 = Vector3::new(0.01, 0.02, 0.0);
        let m2 = Vector3::new(-0.015, 0.005, 0.003);
        let r = Vector3::new(0.008, -0.004, 0.002);
        let f = interaction_force(&m1, &m2, &r);
        let eps = 1e-9;
        for j in 0..3 {
            let mut dr = Vector3::zeros();
            dr[j] = eps;
            let fd = -(interaction_energy(&m1, &m2, &(r + dr)) - interaction_energy(&m1, &m2, &(r - dr))) / (2.0 * eps);
            assert_relative_eq!(f[j], fd, max_relative = 1e-6);
        }
    }
}
