//! The pcc model along one control for the branch continuation (`crate::branches`): the
//! energy of `energy.rs` in the node angles θ, its tridiagonal Hessian formed densely, and
//! ∂g/∂u from its exact gradient rate (minus the rate of the magnet torques).

use super::chain::{Link, Load, arc_chord};
use super::energy::{factor_tridiagonal, solve_tridiagonal};
use super::{PccModel, PccRoot};
use crate::branches::{Control, Equations, System};
use crate::models::Controls;
use crate::{Error, Result};
use nalgebra::Vector2;

/// The pcc model at fixed controls but one.
pub(crate) struct PccSystem<'a> {
    model: &'a PccModel,
    b: Vector2<f64>,
    psi: Vec<f64>,
    dead: f64,
    control: Control,
    scale: f64,
    grad: Vec<f64>,
    diag: Vec<f64>,
    off: Vec<f64>,
    work_psi: Vec<f64>,
    rate_psi: Vec<f64>,
    pivots: Vec<f64>,
    ratios: Vec<f64>,
}

impl<'a> PccSystem<'a> {
    pub fn new(model: &'a PccModel, controls: &Controls, control: Control) -> Result<Self> {
        let chain = &model.chain;
        let b = controls.planar_field("pcc", chain.n_modules)?;
        if let Control::Psi { module, .. } = &control
            && *module >= chain.n_modules
        {
            return Err(crate::models::no_module(*module, chain.n_modules));
        }
        if matches!(control, Control::FieldMagnitude) && b.norm() == 0.0 {
            return Err(Error::Invalid {
                message: "field-mt as the control needs the field's direction: give a non-zero field".into(),
            });
        }
        let n = chain.n_arcs;
        let psi = controls.psi.clone();
        let scale = chain.stiffest + chain.load_scale(&Load { b, psi: &psi, dead: controls.load_factor });
        Ok(PccSystem {
            model,
            b,
            dead: controls.load_factor,
            control,
            scale,
            grad: vec![0.0; n],
            diag: vec![0.0; n],
            off: vec![0.0; n],
            pivots: vec![0.0; n],
            ratios: vec![0.0; n],
            work_psi: psi.clone(),
            rate_psi: vec![0.0; psi.len()],
            psi,
        })
    }

    /// The control's value (internal units) in these controls.
    pub fn value(&self) -> f64 {
        self.control.planar_value(&self.b, &self.psi)
    }

    /// The node angles of a root at value `u` of the control.
    pub fn unknowns(&mut self, root: &PccRoot, u: f64) -> Vec<f64> {
        let mut theta = vec![0.0; self.model.chain.n_arcs];
        self.work_psi.copy_from_slice(&self.psi);
        let b = self.control.apply_planar(&self.b, &mut self.work_psi, u);
        let l = Load { b, psi: &self.work_psi, dead: self.dead };
        self.model.chain.node_angles(root.base_moment, &l, &mut theta);
        theta
    }
}

impl System for PccSystem<'_> {
    fn dim(&self) -> usize {
        self.model.chain.n_arcs
    }

    fn evaluate(&mut self, x: &[f64], u: f64, out: &mut Equations) -> bool {
        if !u.is_finite() || x.iter().any(|v| !v.is_finite()) {
            return false;
        }
        self.work_psi.copy_from_slice(&self.psi);
        let b = self.control.apply_planar(&self.b, &mut self.work_psi, u);
        if crate::magnetics::check_applied_field(&b).is_err() {
            return false;
        }
        let l = Load { b, psi: &self.work_psi, dead: self.dead };
        let chain = &self.model.chain;
        chain.energy_derivatives(x, &l, &mut self.grad, &mut self.diag, &mut self.off);
        let s = self.scale;
        out.g.iter_mut().zip(&self.grad).for_each(|(o, v)| *o = v / s);
        self.rate_psi.fill(0.0);
        let rate_b = match &self.control {
            Control::Psi { module, .. } => {
                self.rate_psi[*module] = 1.0;
                Vector2::zeros()
            }
            c => c.field_rate(&self.b, u),
        };
        let rate = Load { b: rate_b, psi: &self.rate_psi, dead: 0.0 };
        chain.gradient_rate(x, &l, &rate, &mut self.grad);
        out.gu.iter_mut().zip(&self.grad).for_each(|(o, v)| *o = v / s);
        out.g.iter().chain(out.gu.iter()).all(|v| v.is_finite())
    }

    fn hessian(&mut self, out: &mut Equations) {
        let (n, s) = (self.diag.len(), self.scale);
        out.h.fill(0.0);
        for k in 0..n {
            out.h[(k, k)] = self.diag[k] / s;
            if k + 1 < n {
                out.h[(k, k + 1)] = self.off[k] / s;
                out.h[(k + 1, k)] = self.off[k] / s;
            }
        }
    }

    fn definite(&mut self) -> bool {
        factor_tridiagonal(&self.diag, &self.off, 0.0, &mut self.pivots, &mut self.ratios)
    }

    fn solve(&self, b: &mut [f64]) {
        solve_tridiagonal(&self.pivots, &self.ratios, b);
        b.iter_mut().for_each(|v| *v *= self.scale);
    }

    fn step_limit(&mut self, _x: &[f64], _dx: &[f64]) -> f64 {
        1.0
    }

    fn tip(&mut self, x: &[f64], _u: f64) -> (f64, [f64; 2]) {
        let chain = &self.model.chain;
        let (mut p, mut at, mut k) = (chain.base_position, chain.base_angle, 0);
        for link in &chain.links {
            match *link {
                Link::Arc { length, .. } => {
                    p += arc_chord(at, (x[k] - at) / length, length);
                    at = x[k];
                    k += 1;
                }
                Link::Rigid { length, .. } => p += Vector2::new(at.cos(), at.sin()) * length,
                Link::Torque { .. } => {}
            }
        }
        (at, [p.x, p.y])
    }
}
