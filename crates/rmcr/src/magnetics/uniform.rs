//! The ideal uniform field the paper assumes.

use super::{FieldSample, FieldSource};
use crate::units::MT;
use nalgebra::{Matrix3, Vector3};

/// A field that is the same everywhere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UniformField {
    /// Flux density in tesla.
    pub b: Vector3<f64>,
}

impl UniformField {
    /// An in-plane field of `magnitude_mt` millitesla at `angle_deg` CCW from +x.
    pub fn from_mt_deg(magnitude_mt: f64, angle_deg: f64) -> Self {
        let a = angle_deg.to_radians();
        UniformField { b: Vector3::new(a.cos(), a.sin(), 0.0) * magnitude_mt * MT }
    }

    /// Magnitude in tesla.
    pub fn magnitude(&self) -> f64 {
        self.b.norm()
    }

    /// In-plane direction, radians CCW from +x.
    pub fn angle(&self) -> f64 {
        self.b.y.atan2(self.b.x)
    }
}

impl FieldSource for UniformField {
    fn sample(&self, _p: &Vector3<f64>) -> FieldSample {
        FieldSample { b: self.b, gradient: Matrix3::zeros() }
    }
    fn field(&self, _p: &Vector3<f64>) -> Vector3<f64> {
        self.b
    }
    fn second_derivatives(&self, _p: &Vector3<f64>) -> [Matrix3<f64>; 3] {
        [Matrix3::zeros(); 3]
    }
    fn is_uniform(&self) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::magnetics::{force, torque};
    use approx::assert_relative_eq;

    /// docs/validation.md, uniform field: in a uniform field the net force vanishes and the torque is m × B.
    #[test]
    fn uniform_field_exerts_torque_only() {
        let f = UniformField::from_mt_deg(4.0, 90.0);
        let m = Vector3::new(0.02145, 0.0, 0.0);
        let s = f.sample(&Vector3::new(0.01, -0.02, 0.0));
        assert_eq!(force(&m, &s), Vector3::zeros());
        let t = torque(&m, &s.b);
        assert_relative_eq!(t.z, 0.02145 * 4e-3, max_relative = 1e-12);
        assert_relative_eq!(f.angle(), std::f64::consts::FRAC_PI_2, epsilon = 1e-15);
        assert_relative_eq!(f.magnitude(), 4e-3, max_relative = 1e-15);
    }
}
