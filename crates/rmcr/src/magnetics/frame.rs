//! Placing a source in space: a position and an orientation, and the glue that turns a
//! field written once in the source's own frame (generic over [`Real`]) into B, its exact
//! gradient and its exact second derivatives in the global frame.

use super::FieldSample;
use super::dual::{Dual, Real, seed3};
use crate::{Error, Result};
use nalgebra::{Matrix3, Vector3};

/// Where a source sits: origin and orientation (columns of `rotation` are the source's
/// local x, y, z axes in global coordinates; local z is the source's axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Origin (the source's centre) in metres.
    pub origin: Vector3<f64>,
    /// Local-to-global rotation.
    pub rotation: Matrix3<f64>,
}

impl Default for Frame {
    fn default() -> Self {
        Frame { origin: Vector3::zeros(), rotation: Matrix3::identity() }
    }
}

impl Frame {
    /// A frame at `origin` whose local z axis is `axis` (normalised here; it must not be
    /// zero). The local x axis is the component of `x_hint` normal to the axis, or, when
    /// that vanishes, any unit vector normal to the axis.
    pub fn with_axis(origin: Vector3<f64>, axis: Vector3<f64>, x_hint: Vector3<f64>) -> Result<Self> {
        let n = axis.norm();
        if !(n.is_finite() && n > 0.0) {
            return Err(Error::Invalid { message: format!("a source axis must be a non-zero vector, got {axis:?}") });
        }
        if !origin.iter().all(|x| x.is_finite()) {
            return Err(Error::Invalid { message: format!("a source position must be finite, got {origin:?}") });
        }
        let ez = axis / n;
        let mut ex = x_hint - ez * ez.dot(&x_hint);
        if ex.norm() < 1e-12 * x_hint.norm().max(1e-300) || ex.norm() == 0.0 {
            // Any normal: cross with the global axis least aligned with ez.
            let pick = if ez.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
            ex = pick - ez * ez.dot(&pick);
        }
        let ex = ex.normalize();
        let ey = ez.cross(&ex);
        Ok(Frame { origin, rotation: Matrix3::from_columns(&[ex, ey, ez]) })
    }

    /// A frame at `origin` with local z along `axis`.
    pub fn on_axis(origin: Vector3<f64>, axis: Vector3<f64>) -> Result<Self> {
        Self::with_axis(origin, axis, Vector3::x())
    }

    /// Local coordinates of the global point `p`.
    #[inline]
    pub fn to_local(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation.transpose() * (p - self.origin)
    }

    /// A local vector in global coordinates.
    #[inline]
    pub fn vector_to_global(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * v
    }

    /// A sample taken in local coordinates, in global ones (B → R B, ∇B → R ∇B Rᵀ).
    #[inline]
    pub fn sample_to_global(&self, s: &FieldSample) -> FieldSample {
        let r = &self.rotation;
        FieldSample { b: r * s.b, gradient: r * s.gradient * r.transpose() }
    }

    /// Second derivatives taken in local coordinates, in global ones:
    /// h_g[i] = Σ_a R_ia · R h_l[a] Rᵀ.
    pub fn hessian_to_global(&self, h: &[Matrix3<f64>; 3]) -> [Matrix3<f64>; 3] {
        let r = &self.rotation;
        let rot: [Matrix3<f64>; 3] = [0, 1, 2].map(|a| r * h[a] * r.transpose());
        [0, 1, 2].map(|i| rot[0] * r[(i, 0)] + rot[1] * r[(i, 1)] + rot[2] * r[(i, 2)])
    }
}

/// A field written once in the source's own frame, generic over the number type, so
/// plain, dual and nested-dual evaluation give B, ∇B and ∇∇B from one formula.
pub(crate) trait LocalField {
    /// B (tesla) at local point `p` (metres).
    fn eval<T: Real>(&self, p: [T; 3]) -> [T; 3];
}

pub(crate) fn local_field<F: LocalField>(f: &F, p: &Vector3<f64>) -> Vector3<f64> {
    let b = f.eval([p.x, p.y, p.z]);
    Vector3::new(b[0], b[1], b[2])
}

#[inline]
pub(crate) fn local_sample<F: LocalField>(f: &F, p: &Vector3<f64>) -> FieldSample {
    let b: [Dual<f64, 3>; 3] = f.eval(seed3([p.x, p.y, p.z]));
    FieldSample { b: Vector3::new(b[0].v, b[1].v, b[2].v), gradient: Matrix3::from_fn(|i, j| b[i].d[j]) }
}

pub(crate) fn local_hessian<F: LocalField>(f: &F, p: &Vector3<f64>) -> [Matrix3<f64>; 3] {
    let b: [Dual<Dual<f64, 3>, 3>; 3] = f.eval(seed3(seed3([p.x, p.y, p.z])));
    [0, 1, 2].map(|i| Matrix3::from_fn(|j, k| b[i].d[j].d[k]))
}

/// Implements [`super::FieldSource`] for a type with a `frame: Frame` field and a
/// [`LocalField`] impl.
macro_rules! placed_source {
    ($t:ty) => {
        impl $crate::magnetics::FieldSource for $t {
            fn sample(&self, p: &nalgebra::Vector3<f64>) -> $crate::magnetics::FieldSample {
                let l = self.frame.to_local(p);
                self.frame.sample_to_global(&$crate::magnetics::frame::local_sample(self, &l))
            }
            fn field(&self, p: &nalgebra::Vector3<f64>) -> nalgebra::Vector3<f64> {
                let l = self.frame.to_local(p);
                self.frame.vector_to_global(&$crate::magnetics::frame::local_field(self, &l))
            }
            fn second_derivatives(&self, p: &nalgebra::Vector3<f64>) -> [nalgebra::Matrix3<f64>; 3] {
                let l = self.frame.to_local(p);
                self.frame.hessian_to_global(&$crate::magnetics::frame::local_hessian(self, &l))
            }
        }
    };
}
pub(crate) use placed_source;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_is_orthonormal_and_right_handed() {
        let f = Frame::with_axis(Vector3::zeros(), Vector3::new(1.0, 2.0, -0.5), Vector3::new(0.0, 0.0, 1.0)).unwrap();
        let r = f.rotation;
        assert!((r.transpose() * r - Matrix3::identity()).norm() < 1e-14);
        assert!((r.determinant() - 1.0).abs() < 1e-14);
        assert!(Frame::on_axis(Vector3::zeros(), Vector3::zeros()).is_err());
    }
}
