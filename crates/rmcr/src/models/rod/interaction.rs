//! Magnet–magnet interaction between every pair of module magnets, as point dipoles:
//!
//! U = μ0/(4π)·[m₁·m₂/|r|³ − 3(m₁·r)(m₂·r)/|r|⁵],  r = x₂ − x₁,
//!
//! (VALIDATION case 6). The forces and torques on both magnets are exactly −∇U because the
//! solver only ever uses the derivatives of U (through jets in the magnets' positions and
//! angles); [`pair_energy`] is the single formula.

use super::RodModel;
use super::energy::{Loads, Local, Workspace};
use super::jet::Jet;
use crate::units::MU0;
use std::f64::consts::PI;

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

impl RodModel {
    /// Σ over module pairs of U, with its derivatives into `ws`.
    pub(crate) fn interaction(&self, theta: &[f64], loads: &Loads, ws: &mut Workspace, derivatives: bool) -> f64 {
        let layout = &self.layout;
        let mut e = 0.0;
        for (i, mi) in layout.modules.iter().enumerate() {
            for (j, mj) in layout.modules.iter().enumerate().skip(i + 1) {
                let (ki, kj) = (mi.element, mj.element);
                let (ai, aj) = (0.5 * layout.elements[ki].length, 0.5 * layout.elements[kj].length);
                let pi = layout.point(&ws.nodes, ki, ai);
                let pj = layout.point(&ws.nodes, kj, aj);
                let u = pair_energy(
                    [pi.x, pi.y],
                    [pj.x, pj.y],
                    layout.angle(theta, ki) + loads.psi[i],
                    layout.angle(theta, kj) + loads.psi[j],
                    mi.moment,
                    mj.moment,
                ) * loads.factor;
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
