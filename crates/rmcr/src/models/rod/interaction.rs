//! Magnet–magnet interaction between every pair of module magnets, as point dipoles:
//!
//! U = μ0/(4π)·[m₁·m₂/|r|³ − 3(m₁·r)(m₂·r)/|r|⁵],  r = x₂ − x₁,
//!
//! (docs/validation.md, dipole field and pair force). The forces and torques on both magnets are exactly −∇U because the
//! solver only ever uses the derivatives of U (through jets in the magnets' positions and
//! angles); [`pair_energy`] is the single formula.

use super::RodModel;
use super::energy::{Loads, Local, Scratch};
use super::jet::Jet;
use crate::magnetics::{CylinderMagnet, MagnetGeometry, Quadrature, magnet_wrench_energy};
use crate::units::MU0;
use crate::{Error, Result};
use nalgebra::Vector3;
use std::f64::consts::PI;

/// The module–module interaction model (`interaction = "dipole" | "exact"`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum InteractionModel {
    /// Point dipoles at the magnet centres: exact energy, gradient and Hessian of the
    /// dipole–dipole energy (docs/validation.md, dipole field and pair force).
    #[default]
    Dipole,
    /// The finite ring magnets: energy, forces and torques from the exact field of one
    /// ring integrated over the other (`magnet_wrench_energy`); the Hessian of this term is
    /// the dipole one (a quasi-Newton approximation, docs/rod-model.md). Needs every
    /// module's magnet geometry.
    Exact,
}

impl InteractionModel {
    /// Every model, in the order they are listed.
    pub const ALL: &'static [InteractionModel] = &[InteractionModel::Dipole, InteractionModel::Exact];

    /// Name in files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            InteractionModel::Dipole => "dipole",
            InteractionModel::Exact => "exact",
        }
    }

    /// The model called `name`.
    pub fn from_name(name: &str) -> Result<Self> {
        Self::ALL.iter().copied().find(|k| k.name() == name).ok_or_else(|| Error::UnknownName {
            what: "interaction model",
            name: name.to_string(),
            valid: Self::ALL.iter().map(|k| k.name().to_string()).collect(),
        })
    }
}

/// Interaction energy (J) of two in-plane dipoles of magnitudes `m1`, `m2` at angles `a1`,
/// `a2`, separated by `r` (from 1 to 2), as a jet in (x₁, y₁, x₂, y₂, a₁, a₂).
pub(crate) fn pair_energy(p1: [f64; 2], p2: [f64; 2], a1: f64, a2: f64, m1: f64, m2: f64) -> Jet<6> {
    let x1 = Jet::<6>::var(p1[0], 0);
    let y1 = Jet::<6>::var(p1[1], 1);
    let x2 = Jet::<6>::var(p2[0], 2);
    let y2 = Jet::<6>::var(p2[1], 3);
    let (s1, c1) = Jet::<6>::var(a1, 4).sin_cos();
    let (s2, c2) = Jet::<6>::var(a2, 5).sin_cos();
    let rx = x2 - x1;
    let ry = y2 - y1;
    let r2 = rx * rx + ry * ry;
    let inv_r = r2.sqrt().recip();
    let inv_r3 = inv_r * inv_r * inv_r;
    let inv_r5 = inv_r3 * inv_r * inv_r;
    let m1m2 = c1 * c2 + s1 * s2;
    let m1r = c1 * rx + s1 * ry;
    let m2r = c2 * rx + s2 * ry;
    (m1m2 * inv_r3 - m1r * m2r * inv_r5 * 3.0) * (MU0 / (4.0 * PI) * m1 * m2)
}

/// The value of [`pair_energy`] alone, by the same operations in the same order (so the
/// same number to the last bit; test `value_alone_is_the_jets_value_to_the_bit`): the
/// line search's trial points need no derivatives, and the jet's 48 numbers per operation
/// made the interaction of a 100-module chain most of such an evaluation.
pub(crate) fn pair_energy_value(p1: [f64; 2], p2: [f64; 2], a1: f64, a2: f64, m1: f64, m2: f64) -> f64 {
    let (s1, c1) = a1.sin_cos();
    let (s2, c2) = a2.sin_cos();
    let rx = p2[0] - p1[0];
    let ry = p2[1] - p1[1];
    let r2 = rx * rx + ry * ry;
    let inv_r = 1.0 / r2.sqrt();
    let inv_r3 = inv_r * inv_r * inv_r;
    let inv_r5 = inv_r3 * inv_r * inv_r;
    let m1m2 = c1 * c2 + s1 * s2;
    let m1r = c1 * rx + s1 * ry;
    let m2r = c2 * rx + s2 * ry;
    (m1m2 * inv_r3 - m1r * m2r * inv_r5 * 3.0) * (MU0 / (4.0 * PI) * m1 * m2)
}

impl RodModel {
    /// Σ over module pairs of U, with its derivatives into `ws`.
    pub(crate) fn interaction(&self, theta: &[f64], loads: &Loads, ws: &mut Scratch, derivatives: bool) -> f64 {
        let layout = &self.layout;
        let mut e = 0.0;
        for (i, mi) in layout.modules.iter().enumerate() {
            for (j, mj) in layout.modules.iter().enumerate().skip(i + 1) {
                let (ki, kj) = (mi.element, mj.element);
                let (ai, aj) = (0.5 * layout.elements[ki].length, 0.5 * layout.elements[kj].length);
                let pi = layout.point(&ws.nodes, ki, ai);
                let pj = layout.point(&ws.nodes, kj, aj);
                let exact = self.options.interaction_model == InteractionModel::Exact
                    && mi.geometry.is_some()
                    && mj.geometry.is_some();
                if !derivatives && !exact {
                    let (a_i, a_j) = (layout.angle(theta, ki) + loads.psi[i], layout.angle(theta, kj) + loads.psi[j]);
                    e += pair_energy_value([pi.x, pi.y], [pj.x, pj.y], a_i, a_j, mi.moment, mj.moment) * loads.factor;
                    continue;
                }
                let u = pair_energy(
                    [pi.x, pi.y],
                    [pj.x, pj.y],
                    layout.angle(theta, ki) + loads.psi[i],
                    layout.angle(theta, kj) + loads.psi[j],
                    mi.moment,
                    mj.moment,
                );
                let u = match (self.options.interaction_model, mi.geometry, mj.geometry) {
                    (InteractionModel::Exact, Some(gi), Some(gj)) => {
                        let ai_ = layout.angle(theta, ki) + loads.psi[i];
                        let aj_ = layout.angle(theta, kj) + loads.psi[j];
                        exact_pair(&u, [pi.x, pi.y], [pj.x, pj.y], ai_, aj_, &gi, &gj)
                    }
                    _ => u,
                } * loads.factor;
                e += if derivatives {
                    let vars = [
                        Local::X(ki, ai),
                        Local::Y(ki, ai),
                        Local::X(kj, aj),
                        Local::Y(kj, aj),
                        Local::Angle(ki),
                        Local::Angle(kj),
                    ];
                    ws.add_local(layout, &vars, &u)
                } else {
                    u.v
                };
            }
        }
        e
    }
}

/// The ring magnet of shape `g` centred at `p` (m, in the plane) with its axis and
/// polarisation at angle `a` (rad): how the exact interaction sees a module's magnet.
pub(crate) fn ring(g: &MagnetGeometry, p: [f64; 2], a: f64) -> Result<CylinderMagnet> {
    let dir = Vector3::new(a.cos(), a.sin(), 0.0);
    CylinderMagnet::new(
        g.outer_diameter,
        g.inner_diameter,
        g.height,
        dir * g.remanence,
        Vector3::new(p[0], p[1], 0.0),
        dir,
    )
}

/// The exact ring–ring term: energy and gradient in (x₁, y₁, x₂, y₂, a₁, a₂) from ring 1's
/// exact field integrated over ring 2 (force F₂, torque τ₂ about its centre; F₁ = −F₂ and
/// τ₁ = −τ₂ − (x₂ − x₁) × F₂), with the Hessian of the dipole term `dipole`. Falls back to
/// the dipole term if a ring cannot be built (never for validated geometries).
pub(crate) fn exact_pair(
    dipole: &Jet<6>,
    p1: [f64; 2],
    p2: [f64; 2],
    a1: f64,
    a2: f64,
    g1: &MagnetGeometry,
    g2: &MagnetGeometry,
) -> Jet<6> {
    let (Ok(r1), Ok(r2)) = (ring(g1, p1, a1), ring(g2, p2, a2)) else { return *dipole };
    let (w, energy) = magnet_wrench_energy(&r1, &r2, Quadrature::default());
    let r = Vector3::new(p2[0] - p1[0], p2[1] - p1[1], 0.0);
    let tau1 = -w.torque - r.cross(&w.force);
    let mut u = *dipole;
    u.v = energy;
    u.g = [w.force.x, w.force.y, -w.force.x, -w.force.y, -tau1.z, -w.torque.z];
    u
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_ring() -> MagnetGeometry {
        MagnetGeometry::new(3e-3, 1e-3, 3.3e-3, 1.3).unwrap()
    }

    fn both(p2: [f64; 2], a1: f64, a2: f64) -> (Jet<6>, Jet<6>) {
        let g = paper_ring();
        let m = g.moment();
        let d = pair_energy([0.0, 0.0], p2, a1, a2, m, m);
        (d, exact_pair(&d, [0.0, 0.0], p2, a1, a2, &g, &g))
    }

    #[test]
    fn value_alone_is_the_jets_value_to_the_bit() {
        let mut rng = crate::testkit::SplitMix64::new(11);
        for _ in 0..1000 {
            let p1 = [rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1)];
            let p2 = [rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1)];
            let (a1, a2) = (rng.uniform(-10.0, 10.0), rng.uniform(-10.0, 10.0));
            let (m1, m2) = (rng.log_uniform(1e-4, 0.1), rng.log_uniform(1e-4, 0.1));
            let jet = pair_energy(p1, p2, a1, a2, m1, m2).v;
            assert_eq!(pair_energy_value(p1, p2, a1, a2, m1, m2).to_bits(), jet.to_bits(), "{p1:?} {p2:?} {a1} {a2}");
        }
    }

    #[test]
    fn exact_and_dipole_agree_far_apart() {
        let (d, e) = both([0.04, 0.01], 0.3, -1.1);
        assert!((e.v - d.v).abs() < 2e-3 * d.v.abs(), "{} vs {}", e.v, d.v);
        let scale = d.g.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        for k in 0..6 {
            assert!((e.g[k] - d.g[k]).abs() < 5e-3 * scale, "{k}: {} vs {}", e.g[k], d.g[k]);
        }
    }

    #[test]
    fn coaxial_force_differs_by_the_documented_amounts() {
        // docs/field-sources.md: dipole force error −8.29 % at 6 mm, −6.37 % at 8 mm,
        // −4.64 % at 10 mm (coaxial, both along the axis).
        for (d_mm, err) in [(6.0, -0.0829), (8.0, -0.0637), (10.0, -0.0464)] {
            let (d, e) = both([d_mm * 1e-3, 0.0], 0.0, 0.0);
            let (fd, fe) = (-d.g[2], -e.g[2]);
            assert!(fe < 0.0, "attracting");
            assert!(((fd - fe) / fe - err).abs() < 1e-3, "{d_mm} mm: {}", (fd - fe) / fe);
        }
    }

    #[test]
    fn exact_gradient_is_the_derivative_of_the_exact_energy() {
        let g = paper_ring();
        let base = ([0.0005, -0.0003], [0.006, 0.004], 0.4, 2.0);
        let energy = |x: [f64; 6]| {
            let d = pair_energy([x[0], x[1]], [x[2], x[3]], x[4], x[5], 1.0, 1.0);
            exact_pair(&d, [x[0], x[1]], [x[2], x[3]], x[4], x[5], &g, &g)
        };
        let x0 = [base.0[0], base.0[1], base.1[0], base.1[1], base.2, base.3];
        let j = energy(x0);
        let scale = j.g.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        for k in 0..6 {
            let h = if k < 4 { 1e-7 } else { 1e-5 };
            let (mut xp, mut xm) = (x0, x0);
            xp[k] += h;
            xm[k] -= h;
            let fd = (energy(xp).v - energy(xm).v) / (2.0 * h);
            let tol = if k < 4 { 1e-5 * scale } else { 1e-5 * scale * 1e-2 };
            assert!((fd - j.g[k]).abs() < tol.max(1e-6 * j.g[k].abs()), "{k}: fd {fd} vs {}", j.g[k]);
        }
    }
}
