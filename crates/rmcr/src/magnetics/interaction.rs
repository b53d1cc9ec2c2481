//! Force and torque on a finite magnet in any source's field, and how the point-dipole
//! approximation of the paper's ring magnets compares with their exact fields.
//!
//! A uniformly magnetised body (magnetisation M = J/μ0, volume V) in an external field B
//! feels F = ∫_V ∇(M·B) dV = ∫_V (∇B)ᵀ M dV and, about its centre c,
//! τ = ∫_V [M × B + (r − c) × (∇B)ᵀ M] dV. The integrals are taken by Gauss–Legendre
//! quadrature over the magnet's cylindrical volume (radius and height) and the periodic
//! trapezoidal rule in angle, both converging exponentially for fields that are smooth
//! over the magnet (any source outside it). This is the exact interaction up to the
//! quadrature error, which the tests bound; the integrand is the closed-form field.

use super::cylinder::CylinderMagnet;
use super::dipole::{dipole_field, interaction_force};
use super::{FieldSource, torque};
use crate::units::MU0;
use nalgebra::Vector3;
use std::f64::consts::PI;

/// Force (N) and torque (N·m, about the magnet's centre) on a body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wrench {
    /// Net force in newtons.
    pub force: Vector3<f64>,
    /// Net torque about the magnet's centre in N·m.
    pub torque: Vector3<f64>,
}

/// Quadrature points per direction (radius, angle, height).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Quadrature {
    /// Gauss–Legendre points across the wall (radius).
    pub radial: usize,
    /// Trapezoidal points around the axis.
    pub angular: usize,
    /// Gauss–Legendre points along the height.
    pub axial: usize,
}

impl Default for Quadrature {
    /// 4 × 12 × 6 points: below 10⁻⁶ relative error for the paper's rings at ≥ 6 mm.
    fn default() -> Self {
        Quadrature { radial: 4, angular: 12, axial: 6 }
    }
}

/// Gauss–Legendre nodes and weights on [−1, 1] (Newton iteration on P_n).
pub fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            let pn = if n == 0 { 1.0 } else { p1 };
            let pn1 = if n == 0 { 0.0 } else { p0 };
            dp = n as f64 * (x * pn - pn1) / (x * x - 1.0);
            let dx = pn / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        out.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    out
}

/// Force and torque on `magnet` in the field of `source` (the magnet's own field is not
/// part of `source`), by quadrature of the exact field over the magnet's volume.
pub fn magnet_wrench(source: &dyn FieldSource, magnet: &CylinderMagnet, q: Quadrature) -> Wrench {
    magnet_wrench_energy(source, magnet, q).0
}

/// [`magnet_wrench`] and the magnet's energy in the field, U = −∫_V M·B dV (J), from the
/// same quadrature points.
pub fn magnet_wrench_energy(source: &dyn FieldSource, magnet: &CylinderMagnet, q: Quadrature) -> (Wrench, f64) {
    let m_density = magnet.polarization / MU0; // A/m
    let (a0, a1, h) = (magnet.inner_radius, magnet.outer_radius, magnet.height);
    let gr = gauss_legendre(q.radial.max(1));
    let gz = gauss_legendre(q.axial.max(1));
    let nphi = q.angular.max(1);
    let mut force = Vector3::zeros();
    let mut tau = Vector3::zeros();
    let mut energy = 0.0;
    for &(xr, wr) in &gr {
        let rho = 0.5 * (a0 + a1) + 0.5 * (a1 - a0) * xr;
        for &(xz, wz) in &gz {
            let z = 0.5 * h * xz;
            for k in 0..nphi {
                let phi = 2.0 * PI * (k as f64 + 0.5) / nphi as f64;
                let local = Vector3::new(rho * phi.cos(), rho * phi.sin(), z);
                let offset = magnet.frame.vector_to_global(&local);
                let s = source.sample(&(magnet.frame.origin + offset));
                let dv = wr * 0.5 * (a1 - a0) * rho * wz * 0.5 * h * 2.0 * PI / nphi as f64;
                let f = s.gradient.transpose() * m_density * dv;
                force += f;
                tau += torque(&(m_density * dv), &s.b) + offset.cross(&f);
                energy -= (m_density * dv).dot(&s.b);
            }
        }
    }
    (Wrench { force, torque: tau }, energy)
}

/// How two identical ring magnets are arranged for [`dipole_vs_exact`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arrangement {
    /// On a common axis, both polarised along it (they attract).
    Coaxial,
    /// Side by side, both polarised normal to the line joining them (they repel).
    SideBySide,
}

/// Point-dipole versus exact values at one centre distance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DipoleComparison {
    /// Centre distance, metres.
    pub distance: f64,
    /// |B| of magnet 1 at magnet 2's centre, exact (T).
    pub field_exact: f64,
    /// The same from the point dipole (T).
    pub field_dipole: f64,
    /// Force on magnet 2 along the line from 1 to 2, exact (N; < 0 attracts).
    pub force_exact: f64,
    /// The same between point dipoles.
    pub force_dipole: f64,
}

impl DipoleComparison {
    /// (dipole − exact)/exact for the field.
    pub fn field_error(&self) -> f64 {
        (self.field_dipole - self.field_exact) / self.field_exact
    }
    /// (dipole − exact)/exact for the force.
    pub fn force_error(&self) -> f64 {
        (self.force_dipole - self.force_exact) / self.force_exact
    }
}

/// Two copies of the ring `template` (its size and |J|) at centre distance `distance`.
pub fn dipole_vs_exact(
    template: &CylinderMagnet,
    distance: f64,
    arrangement: Arrangement,
) -> crate::Result<DipoleComparison> {
    let j = template.polarization.norm();
    let (line, pol) = match arrangement {
        Arrangement::Coaxial => (Vector3::z(), Vector3::z()),
        Arrangement::SideBySide => (Vector3::x(), Vector3::z()),
    };
    let make = |c: Vector3<f64>| {
        CylinderMagnet::new(
            2.0 * template.outer_radius,
            2.0 * template.inner_radius,
            template.height,
            pol * j,
            c,
            Vector3::z(),
        )
    };
    let m1 = make(Vector3::zeros())?;
    let m2 = make(line * distance)?;
    let r = line * distance;
    let field_exact = m1.field(&r).norm();
    let field_dipole = dipole_field(&m1.moment(), &r).norm();
    let exact = magnet_wrench(&m1, &m2, Quadrature::default()).force.dot(&line);
    let dip = interaction_force(&m1.moment(), &m2.moment(), &r).dot(&line);
    Ok(DipoleComparison { distance, field_exact, field_dipole, force_exact: exact, force_dipole: dip })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::magnetics::{CurrentLoop, Dipole, UniformField, force};

    fn ring(c: Vector3<f64>, j: Vector3<f64>) -> CylinderMagnet {
        CylinderMagnet::new(3e-3, 1e-3, 3.3e-3, j, c, Vector3::new(0.2, 0.1, 1.0)).unwrap()
    }

    #[test]
    fn gauss_legendre_integrates_polynomials_exactly() {
        let g = gauss_legendre(5);
        let int = |f: &dyn Fn(f64) -> f64| g.iter().map(|&(x, w)| w * f(x)).sum::<f64>();
        assert!((int(&|_| 1.0) - 2.0).abs() < 1e-14);
        assert!((int(&|x| x.powi(8)) - 2.0 / 9.0).abs() < 1e-14);
    }

    #[test]
    fn uniform_field_gives_torque_m_cross_b_and_no_force_validation_case_7() {
        let m = ring(Vector3::new(0.01, 0.0, 0.0), Vector3::new(0.3, -0.4, 1.2));
        let b = UniformField { b: Vector3::new(1e-3, 4e-3, -2e-3) };
        let w = magnet_wrench(&b, &m, Quadrature::default());
        assert!(w.force.norm() < 1e-18);
        let expect = torque(&m.moment(), &b.b);
        assert!((w.torque - expect).norm() < 1e-12 * expect.norm());
    }

    #[test]
    fn far_from_a_coil_the_magnet_acts_as_its_dipole() {
        let coil = CurrentLoop::new(0.05, 100, 2.0, Vector3::zeros(), Vector3::z()).unwrap();
        let m = ring(Vector3::new(0.01, 0.005, 0.02), Vector3::new(0.0, 0.9, 0.9));
        let w = magnet_wrench(&coil, &m, Quadrature::default());
        let s = coil.sample(&m.frame.origin);
        let f = force(&m.moment(), &s);
        // The magnet (3 mm) is small against the coil (50 mm): the size correction is ~(3/50)².
        assert!((w.force - f).norm() < 5e-3 * f.norm(), "{:?} vs {f:?}", w.force);
        assert!((w.torque - torque(&m.moment(), &s.b)).norm() < 5e-3 * w.torque.norm());
    }

    #[test]
    fn ring_pair_obeys_newtons_third_law_and_converges() {
        let m1 = ring(Vector3::zeros(), Vector3::new(0.0, 0.0, 1.3));
        let m2 = ring(Vector3::new(0.003, -0.002, 0.006), Vector3::new(0.5, 0.0, 1.2));
        let w2 = magnet_wrench(&m1, &m2, Quadrature::default());
        let w1 = magnet_wrench(&m2, &m1, Quadrature::default());
        assert!((w1.force + w2.force).norm() < 1e-6 * w2.force.norm());
        // Angular momentum balance: τ1 + τ2 + (c2 − c1) × F2 = 0 (docs/validation.md).
        let r = m2.frame.origin - m1.frame.origin;
        assert!((w1.torque + w2.torque + r.cross(&w2.force)).norm() < 1e-5 * w2.torque.norm());
        let fine = Quadrature { radial: 8, angular: 24, axial: 12 };
        let f = magnet_wrench(&m1, &m2, fine);
        assert!((f.force - w2.force).norm() < 1e-6 * f.force.norm());
        // The closest case in the docs' table: coaxial rings 6 mm apart (2.7 mm gap).
        let a = CylinderMagnet::new(3e-3, 1e-3, 3.3e-3, Vector3::new(0.0, 0.0, 1.3), Vector3::zeros(), Vector3::z())
            .unwrap();
        let b = a.with_pose(Vector3::new(0.0, 0.0, 6e-3), Vector3::z(), a.polarization()).unwrap();
        let (coarse, f) = (magnet_wrench(&a, &b, Quadrature::default()), magnet_wrench(&a, &b, fine));
        assert!((coarse.force - f.force).norm() < 1e-6 * f.force.norm(), "{:?} vs {:?}", coarse.force, f.force);
        // Against a point dipole source, the same body integral gives the dipole formula closely.
        let d = Dipole { position: Vector3::zeros(), moment: m1.moment() };
        let wd = magnet_wrench(&d, &m2, Quadrature::default());
        assert!((wd.force - w2.force).norm() < 0.1 * w2.force.norm());
    }

    #[test]
    fn dipole_error_shrinks_with_distance_for_the_paper_ring() {
        let template = ring(Vector3::zeros(), Vector3::new(0.0, 0.0, 1.3));
        for arr in [Arrangement::Coaxial, Arrangement::SideBySide] {
            let near = dipole_vs_exact(&template, 6e-3, arr).unwrap();
            let far = dipole_vs_exact(&template, 20e-3, arr).unwrap();
            assert!(far.force_error().abs() < near.force_error().abs());
            assert!(far.force_error().abs() < 0.02, "{arr:?}: {}", far.force_error());
            assert!(far.field_error().abs() < 0.01);
        }
        let c = dipole_vs_exact(&template, 10e-3, Arrangement::Coaxial).unwrap();
        assert!(c.force_exact < 0.0 && c.force_dipole < 0.0, "coaxial rings attract");
        assert!((c.field_error() + 0.015).abs() < 0.003, "about −1.5 % at 10 mm: {}", c.field_error());
    }
}
