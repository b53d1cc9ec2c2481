//! Magnetics: field sources, magnets, torques and forces on dipoles (paper eq. 1).
//!
//! All quantities are SI and three-dimensional; planar models use the z = 0 plane.

pub mod current_loop;
pub mod cylinder;
pub mod dipole;
pub mod dual;
pub mod elliptic;
pub mod frame;
pub mod helmholtz;
pub mod interaction;
pub mod sources;
mod sources_file;
pub mod superposition;
mod uniform;

pub use current_loop::CurrentLoop;
pub use cylinder::CylinderMagnet;
pub use dipole::{Dipole, MagnetGeometry};
pub use frame::Frame;
pub use helmholtz::{HelmholtzPair, HelmholtzSystem};
pub use interaction::{Quadrature, Wrench, magnet_wrench, magnet_wrench_energy};
pub use sources::{Source, SourceSet};
pub use superposition::Superposition;
pub use uniform::UniformField;

use nalgebra::{Matrix3, Vector2, Vector3};

/// The field of a source at one point: flux density and its spatial gradient.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FieldSample {
    /// Flux density B in tesla.
    pub b: Vector3<f64>,
    /// Gradient in T/m, `gradient[(i, j)] = ∂B_i/∂x_j`.
    pub gradient: Matrix3<f64>,
}

impl FieldSample {
    /// A zero field.
    pub fn zero() -> Self {
        FieldSample { b: Vector3::zeros(), gradient: Matrix3::zeros() }
    }
}

impl std::ops::Add for FieldSample {
    type Output = FieldSample;
    fn add(self, o: FieldSample) -> FieldSample {
        FieldSample { b: self.b + o.b, gradient: self.gradient + o.gradient }
    }
}

/// Anything that makes a magnetic field: a uniform field, a coil, a permanent magnet, a sum.
///
/// Solvers see sources only through this trait, so a new source needs no solver change.
/// Positions are in metres, fields in tesla.
pub trait FieldSource: Send + Sync + std::fmt::Debug {
    /// B and ∇B at `p`.
    fn sample(&self, p: &Vector3<f64>) -> FieldSample;

    /// B at `p` (override when the gradient costs extra).
    fn field(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.sample(p).b
    }

    /// Second derivatives `h[i][(j, k)] = ∂²B_i/∂x_j∂x_k` in T/m², which exact Newton
    /// Hessians of a magnet's energy −m·B(x) need.
    fn second_derivatives(&self, p: &Vector3<f64>) -> [Matrix3<f64>; 3];

    /// True when the field is the same everywhere (then every force on a magnet vanishes,
    /// docs/validation.md, and models may skip gradient terms).
    fn is_uniform(&self) -> bool {
        false
    }
}

/// Largest applied field magnitude the models accept, T: beyond any laboratory magnet, and
/// far below where the energies would overflow.
pub const MAX_FIELD_T: f64 = 100.0;

/// Checks an applied field (in-plane or in space): finite and at most [`MAX_FIELD_T`].
pub fn check_applied_field<const D: usize>(b: &nalgebra::SVector<f64, D>) -> crate::Result<()> {
    let n = b.norm();
    if !(n.is_finite() && n <= MAX_FIELD_T) {
        return Err(crate::Error::out_of_range("field magnitude (T)", n, format!("finite and ≤ {MAX_FIELD_T} T")));
    }
    Ok(())
}

/// Torque on a dipole `m` (A·m²) in the field `b` (T), τ = m × B (paper eq. 1), in N·m.
///
/// The one formula of the magnetic torque: the models' energies differentiate −m·B to the
/// same value, [`planar_torque`] is its z component for in-plane vectors, and the heat
/// coupling and the models' torque queries call these two.
#[inline]
pub fn torque(m: &Vector3<f64>, b: &Vector3<f64>) -> Vector3<f64> {
    m.cross(b)
}

/// z component of [`torque`] for an in-plane dipole of magnitude `moment` (A·m²) along the
/// unit vector `dir` = (cos φ, sin φ) in the in-plane field `b` (T):
/// τ_z = |m| (cos φ B_y − sin φ B_x) (paper eq. 1), in N·m. Written for the solvers' inner
/// loops, which have the direction's sine and cosine at hand.
#[inline]
pub fn planar_torque(moment: f64, dir: Vector2<f64>, b: &Vector2<f64>) -> f64 {
    moment * (dir.x * b.y - dir.y * b.x)
}

/// Force on a dipole `m` (held fixed) in a field with sample `s`, F = ∇(m·B) = (∇B)ᵀ m
/// (paper eq. 1), in newtons.
pub fn force(m: &Vector3<f64>, s: &FieldSample) -> Vector3<f64> {
    s.gradient.transpose() * m
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The planar torque is the z component of m × B, and m × B is −∂(−m·B)/∂φ for a dipole
    /// turned about z (eq. 1 from the energy).
    #[test]
    fn planar_torque_is_the_z_component_of_m_cross_b() {
        let (moment, b) = (0.0214, Vector2::new(1.5e-3, -3.5e-3));
        for phi in [-2.0f64, 0.3, 1.9] {
            let dir = Vector2::new(phi.cos(), phi.sin());
            let m = Vector3::new(dir.x, dir.y, 0.0) * moment;
            let t = torque(&m, &Vector3::new(b.x, b.y, 0.0));
            assert!((planar_torque(moment, dir, &b) - t.z).abs() < 1e-18 && t.x == 0.0 && t.y == 0.0);
            let energy = |p: f64| -moment * (p.cos() * b.x + p.sin() * b.y);
            let h = 1e-6;
            let fd = -(energy(phi + h) - energy(phi - h)) / (2.0 * h);
            assert!((fd - t.z).abs() < 1e-9 * moment * b.norm());
        }
    }
}
