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

use nalgebra::{Matrix3, Vector3};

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
    /// VALIDATION case 7, and models may skip gradient terms).
    fn is_uniform(&self) -> bool {
        false
    }
}

/// Largest applied field magnitude the models accept, T: beyond any laboratory magnet, and
/// far below where the energies would overflow.
pub const MAX_FIELD_T: f64 = 100.0;

/// Checks an applied in-plane field: finite and at most [`MAX_FIELD_T`].
pub fn check_applied_field(b: &nalgebra::Vector2<f64>) -> crate::Result<()> {
    let n = b.norm();
    if !(n.is_finite() && n <= MAX_FIELD_T) {
        return Err(crate::Error::out_of_range("field magnitude (T)", n, format!("finite and ≤ {MAX_FIELD_T} T")));
    }
    Ok(())
}

/// Torque on a dipole `m` in the field `b`, τ = m × B (paper eq. 1), in N·m.
pub fn torque(m: &Vector3<f64>, b: &Vector3<f64>) -> Vector3<f64> {
    m.cross(b)
}

/// Force on a dipole `m` (held fixed) in a field with sample `s`, F = ∇(m·B) = (∇B)ᵀ m
/// (paper eq. 1), in newtons.
pub fn force(m: &Vector3<f64>, s: &FieldSample) -> Vector3<f64> {
    s.gradient.transpose() * m
}
