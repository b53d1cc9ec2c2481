//! The pcc/rod oracle: for torque-only loads in a uniform field the rod model without
//! interaction and contact solves the same continuous problem as pcc (paper eqs. 6–9), so
//! the two must agree to within the rod's discretisation error.
//!
//! The bound. Between modules the bending moment is constant, so the exact shape of a
//! segment is an arc and its tangent is linear in arc length; the rod's discrete equations
//! are satisfied by the exact tangent sampled at its element midpoints, so the rod's
//! element angles, module angles and tip angle are the exact ones (to the solvers'
//! tolerances) whatever the element length. Positions differ: the rod joins its nodes by
//! straight elements of length l at the midpoint tangent, where the arc advances by
//! l·sinc(κl/2) in the same direction, a shortfall of l(1 − sinc(κl/2)) ≤ l(κl)²/24 per
//! element. Summed over the n_i elements of segment i (length L_i, curvature κ_i), the tip
//! moves by at most
//!
//! ```text
//! δ_tip ≤ Σ_i L_i (κ_i L_i / n_i)² / 24
//! ```
//!
//! which is [`rod_chord_bound_mm`]. Rigid modules are exact in both models.

use crate::Result;
use crate::magnetics::UniformField;
use crate::models::Equilibrium;
use crate::models::pcc::{self, PccOptions};
use crate::models::rod::{self, RodOptions};
use crate::robot::{Part, Robot};
use crate::units::MM;

/// The chord bound δ_tip (mm) of the rod's tip position for `robot` in the shape `eq`
/// (whose segment curvatures are used) at `elements_per_mm` (see the module docs).
pub fn rod_chord_bound_mm(robot: &Robot, eq: &Equilibrium, elements_per_mm: f64) -> f64 {
    robot
        .parts
        .iter()
        .filter_map(|p| match p {
            Part::Segment(s) => Some(s),
            Part::Module(_) => None,
        })
        .zip(&eq.segments)
        .map(|(s, st)| {
            let l_mm = s.length / MM;
            let n = ((l_mm * elements_per_mm).ceil()).max(2.0);
            let kl = st.curvature_per_mm * l_mm / n;
            l_mm * kl * kl / 24.0
        })
        .sum()
}

/// How pcc and the rod (interaction and contact off) compare on one robot and field, both
/// solved from the straight robot by ramping the field.
#[derive(Debug, Clone)]
pub struct Agreement {
    /// The pcc equilibrium.
    pub pcc: Equilibrium,
    /// The rod equilibrium.
    pub rod: Equilibrium,
    /// |tip angle difference|, degrees.
    pub angle_deg: f64,
    /// Tip distance, mm.
    pub position_mm: f64,
    /// The rod's chord bound on the tip distance, mm ([`rod_chord_bound_mm`]).
    pub bound_mm: f64,
    /// How far round-off of the base moment alone can move pcc's shape, degrees
    /// ([`PccModel::shape_round_off`](crate::models::pcc::PccModel::shape_round_off)).
    pub pcc_round_off_deg: f64,
}

impl Agreement {
    /// Whether the models agree: tip angles within `angle_tol_deg` plus ten times pcc's
    /// round-off, tip positions within the chord bound plus `position_slack_mm` (and the
    /// same round-off over the robot's length).
    pub fn agrees(&self, angle_tol_deg: f64, position_slack_mm: f64, length_mm: f64) -> bool {
        let r = 10.0 * self.pcc_round_off_deg;
        self.angle_deg <= angle_tol_deg + r
            && self.position_mm <= self.bound_mm + position_slack_mm + r.to_radians() * length_mm
    }
}

/// Solves `robot` in `field` with pcc and with the rod model (interaction and contact off,
/// `elements_per_mm`), and compares them. Errors are either model's.
pub fn pcc_rod_agreement(robot: &Robot, field: &UniformField, elements_per_mm: f64) -> Result<Agreement> {
    let (model, root) = pcc::ramp_from_straight(robot, field, &PccOptions::default())?;
    let (b, psi): (_, Vec<f64>) = (pcc::planar(field), robot.modules().map(|m| m.psi).collect());
    let p = model.equilibrium(&root, &b, &psi);
    let pcc_round_off_deg = model.shape_round_off(&root, &b, &psi).to_degrees();
    let opts =
        RodOptions::default().with_interaction(false).with_contact(false).with_elements_per_mm(elements_per_mm)?;
    let r = rod::solve_from_straight(robot, field, &opts)?;
    let angle_deg = (p.tip.angle_deg - r.tip.angle_deg).abs();
    let position_mm = (p.tip.position_mm[0] - r.tip.position_mm[0]).hypot(p.tip.position_mm[1] - r.tip.position_mm[1]);
    let bound_mm = rod_chord_bound_mm(robot, &p, elements_per_mm);
    Ok(Agreement { pcc: p, rod: r, angle_deg, position_mm, bound_mm, pcc_round_off_deg })
}
