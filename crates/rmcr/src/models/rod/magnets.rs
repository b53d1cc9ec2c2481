//! The rod's module magnets in SI: poses, the field at each, and the torque on each as the
//! model's own energy gives it (point dipoles or exact rings, scaled by the load factor).

use super::discretization::Frames;
use super::interaction::{InteractionModel, ring};
use super::{RodModel, RodState};
use crate::magnetics::dipole::dipole_field;
use crate::magnetics::{FieldSource, Quadrature, magnet_wrench, torque};
use crate::models::{Controls, MagnetPose, no_module};
use crate::{Error, Result};
use nalgebra::{Vector2, Vector3};

/// One module magnet of a state: centre (m), angle of its moment (rad), |m| (A·m²).
struct Placed {
    centre: Vector2<f64>,
    axis: f64,
    phi: f64,
    moment: f64,
}

impl Placed {
    fn position(&self) -> Vector3<f64> {
        Vector3::new(self.centre.x, self.centre.y, 0.0)
    }
    fn moment(&self) -> Vector3<f64> {
        Vector3::new(self.phi.cos(), self.phi.sin(), 0.0) * self.moment
    }
}

impl RodModel {
    /// The module magnets of `state` at `controls` (checked).
    fn placed(&self, state: &RodState, controls: &Controls) -> Result<(Vec<Placed>, f64)> {
        let (_, factor) = self.planar(controls)?;
        let theta = &state.theta;
        if theta.len() != self.layout.n_dof {
            return Err(Error::Invalid {
                message: format!("rod state has {} angles, the model {}", theta.len(), self.layout.n_dof),
            });
        }
        let mut frames = Frames::default();
        self.layout.nodes(theta, &mut frames);
        let placed = self
            .layout
            .modules
            .iter()
            .zip(&controls.psi)
            .map(|(m, psi)| {
                let half = 0.5 * self.layout.elements[m.element].length;
                let axis = self.layout.angle(theta, m.element);
                Placed { centre: self.layout.point(&frames, m.element, half), axis, phi: axis + psi, moment: m.moment }
            })
            .collect();
        Ok((placed, factor))
    }

    pub(super) fn magnet_poses(&self, state: &RodState, controls: &Controls) -> Result<Vec<MagnetPose>> {
        let (placed, _) = self.placed(state, controls)?;
        Ok(self
            .robot
            .modules()
            .zip(&placed)
            .map(|(m, p)| MagnetPose {
                name: m.name.clone(),
                position: p.position(),
                axis: Vector3::new(p.axis.cos(), p.axis.sin(), 0.0),
                moment: p.moment(),
            })
            .collect())
    }

    /// Whether the exact rings act (interaction on, `exact`, every magnet's shape known —
    /// which [`RodModel::new`] ensures).
    fn exact_rings(&self) -> bool {
        self.options.interaction
            && self.options.interaction_model == InteractionModel::Exact
            && self.layout.modules.iter().all(|m| m.geometry.is_some())
    }

    /// The field at magnet `i`'s centre: applied + factor × (background + the other magnets,
    /// as point dipoles or exact rings).
    pub(super) fn magnet_field(&self, state: &RodState, controls: &Controls, i: usize) -> Result<Vector3<f64>> {
        let (placed, factor) = self.placed(state, controls)?;
        let me = placed.get(i).ok_or_else(|| no_module(i, placed.len()))?;
        let at = me.position();
        let mut other = self.background.as_ref().map_or_else(Vector3::zeros, |src| src.field(&at));
        if self.options.interaction {
            for (j, p) in placed.iter().enumerate().filter(|(j, _)| *j != i) {
                other += match (self.exact_rings(), self.layout.modules[j].geometry) {
                    (true, Some(g)) => ring(&g, [p.centre.x, p.centre.y], p.phi)?.field(&at),
                    _ => dipole_field(&p.moment(), &(at - p.position())),
                };
            }
        }
        Ok(controls.b + other * factor)
    }

    /// The torque on magnet `i` about its centre, −∂E/∂ψᵢ of the model's energy: m × B for
    /// the applied field, the background and point-dipole neighbours (eq. 1); for exact rings,
    /// the torque of each neighbour's exact field integrated over this ring, taken for a pair
    /// (lower, higher module) as the energy's gradient takes it (the higher ring's torque in
    /// the lower's field, and −τ − r × F for the lower).
    pub(super) fn torque_on_magnet(&self, state: &RodState, controls: &Controls, i: usize) -> Result<Vector3<f64>> {
        let (placed, factor) = self.placed(state, controls)?;
        let me = placed.get(i).ok_or_else(|| no_module(i, placed.len()))?;
        if !self.exact_rings() {
            return Ok(torque(&me.moment(), &self.magnet_field(state, controls, i)?));
        }
        let at = me.position();
        let background = self.background.as_ref().map_or_else(Vector3::zeros, |src| src.field(&at));
        let mut tau = torque(&me.moment(), &(controls.b + background * factor));
        let rings = placed
            .iter()
            .zip(&self.layout.modules)
            .map(|(p, m)| match m.geometry {
                Some(g) => ring(&g, [p.centre.x, p.centre.y], p.phi),
                None => Err(Error::Invalid { message: "exact interaction without a magnet shape".into() }),
            })
            .collect::<Result<Vec<_>>>()?;
        for j in (0..placed.len()).filter(|j| *j != i) {
            let (lo, hi) = (i.min(j), i.max(j));
            let w = magnet_wrench(&rings[lo], &rings[hi], Quadrature::default());
            let on_me = if i == hi {
                w.torque
            } else {
                -w.torque - (placed[hi].position() - placed[lo].position()).cross(&w.force)
            };
            tau += on_me * factor;
        }
        Ok(tau)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::rod::RodOptions;
    use crate::models::{PathModel, ramp_from_straight};
    use crate::robot::Robot;

    /// The torque the model reports is −∂E/∂ψ of its own energy (central differences of the
    /// total energy in one psi at a held shape), for point dipoles and exact rings, at an
    /// attached state where the interaction matters.
    #[test]
    fn magnet_torque_is_minus_the_energy_derivative_in_psi() {
        let robot = Robot::builtin("paper-rmcr").unwrap();
        for interaction in [InteractionModel::Dipole, InteractionModel::Exact] {
            let model = RodModel::new(&robot, RodOptions::default().with_interaction_model(interaction)).unwrap();
            let c = Controls::new(&robot).field_mt_deg(4.0, 90.0).psi_deg("MRM-1", -200.0).unwrap();
            let (state, _) = ramp_from_straight(&model, &c).unwrap();
            for i in 0..2 {
                let energy = |d: f64| {
                    let mut c = c.clone();
                    c.psi[i] += d;
                    let (planar, factor) = model.planar(&c).unwrap();
                    let loads = super::super::energy::Loads { b: planar.b, psi: &planar.psi, factor, extra: None };
                    let mut ws = super::super::energy::Scratch::new(&model.layout);
                    model.evaluate(&state.theta, &loads, &mut ws, false).unwrap();
                    ws.split.field + ws.split.interaction
                };
                let h = 1e-5;
                let fd = -(energy(h) - energy(-h)) / (2.0 * h);
                let tau = model.magnet_torque(&state, &c, i).unwrap();
                assert!(tau.x.abs() < 1e-9 * tau.norm() && tau.y.abs() < 1e-9 * tau.norm(), "{tau:?}");
                assert!(
                    (tau.z - fd).abs() < 1e-6 * fd.abs().max(1e-7),
                    "{interaction:?} module {i}: {} vs {fd}",
                    tau.z
                );
            }
            let mags = model.magnets(&state, &c).unwrap();
            let b = model.field_at_magnet(&state, &c, 1).unwrap();
            assert!((b - c.b).norm() > 1e-4, "the other magnet's field counts: {b:?}");
            assert!((mags[1].moment.norm() - robot.modules().nth(1).unwrap().magnet.moment).abs() < 1e-15);
            assert!(model.field_at_magnet(&state, &c, 2).is_err());
        }
    }
}
