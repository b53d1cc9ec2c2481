//! The rod model along one control for the branch continuation (`crate::branches`): its
//! gradient and exact Hessian (bending, field, interaction, contact barrier) from the
//! solver's own evaluation, formed densely, and ∂g/∂u exactly — the gradient is a
//! first-degree trigonometric polynomial in each psi (the field and dipole terms are linear
//! in each moment) and affine in the uniform field, so a symmetric difference over ±π/2 in
//! psi, or over ±dB/du in the field, is exact; the barrier depends on neither and cancels.

use super::energy::{Loads, Scratch};
use super::{PlanarControls, RodModel, RodState};
use crate::branches::{Control, Equations, System};
use crate::numerics::structured::ChainHessian;
use crate::numerics::{ChainFactor, Factor, Level, SymmetricMatrix};
use crate::{Error, Result};
use nalgebra::Vector2;

/// The rod model at fixed controls but one.
pub(crate) struct RodSystem<'a> {
    model: &'a RodModel,
    base: PlanarControls,
    factor: f64,
    control: Control,
    /// Fixed load scale S (N·m) of the equations.
    scale: f64,
    ws: Scratch,
    psi: Vec<f64>,
    plus: Vec<f64>,
    /// The Hessian of the last evaluation (the gradients of g_u reuse the scratch space),
    /// and its Cholesky factor.
    hessian: ChainHessian,
    chol: ChainFactor,
}

impl<'a> RodSystem<'a> {
    pub fn new(model: &'a RodModel, controls: &crate::models::Controls, control: Control) -> Result<Self> {
        let (base, factor) = model.planar(controls)?;
        if let Control::Psi { module, .. } = &control
            && *module >= base.psi.len()
        {
            return Err(crate::models::no_module(*module, base.psi.len()));
        }
        if matches!(control, Control::FieldMagnitude) && base.b.norm() == 0.0 {
            return Err(Error::Invalid {
                message: "field-mt as the control needs the field's direction: give a non-zero field".into(),
            });
        }
        let ws = Scratch::new(&model.layout);
        let psi = base.psi.clone();
        let loads = Loads { b: base.b, psi: &psi, factor, extra: None };
        let scale = model.moment_scale(&loads);
        let hessian = ws.hess.clone();
        Ok(RodSystem {
            model,
            base,
            factor,
            control,
            scale,
            ws,
            psi,
            plus: Vec::new(),
            hessian,
            chol: ChainFactor::default(),
        })
    }

    /// The control's value (internal units) in these controls.
    pub fn value(&self) -> f64 {
        self.control.planar_value(&self.base.b, &self.base.psi)
    }

    /// The unknowns of a state, checked against the model.
    pub fn unknowns(&self, state: &RodState) -> Result<Vec<f64>> {
        if state.theta.len() != self.model.layout.n_dof {
            return Err(Error::Invalid {
                message: format!("rod state has {} angles, the model {}", state.theta.len(), self.model.layout.n_dof),
            });
        }
        Ok(state.theta.clone())
    }

    fn field(&mut self, u: f64) -> Vector2<f64> {
        self.psi.copy_from_slice(&self.base.psi);
        self.control.apply_planar(&self.base.b, &mut self.psi, u)
    }
}

impl System for RodSystem<'_> {
    fn dim(&self) -> usize {
        self.model.layout.n_dof
    }

    fn evaluate(&mut self, x: &[f64], u: f64, out: &mut Equations) -> bool {
        if !u.is_finite() || x.iter().any(|v| !v.is_finite()) {
            return false;
        }
        let b = self.field(u);
        if crate::magnetics::check_applied_field(&b).is_err() {
            return false;
        }
        let s = self.scale;
        let psi = std::mem::take(&mut self.psi);
        let loads = Loads { b, psi: &psi, factor: self.factor, extra: None };
        let ok = self.model.evaluate_at(x, &loads, &mut self.ws, Level::Hessian).is_some();
        if ok {
            std::mem::swap(&mut self.hessian, &mut self.ws.hess);
            out.g.iter_mut().zip(&self.ws.grad).for_each(|(o, v)| *o = v / s);
            // ∂g/∂u by the exact symmetric difference (module docs), contact left out
            let (mut pp, mut pm) = (psi.clone(), psi.clone());
            let (bp, bm, width) = match &self.control {
                Control::Psi { module, .. } => {
                    pp[*module] += std::f64::consts::FRAC_PI_2;
                    pm[*module] -= std::f64::consts::FRAC_PI_2;
                    (b, b, 2.0)
                }
                c => {
                    let rate = c.field_rate(&self.base.b, u);
                    (b + rate, b - rate, 2.0)
                }
            };
            let lp = Loads { b: bp, psi: &pp, factor: self.factor, extra: None };
            self.model.evaluate_terms(x, &lp, &mut self.ws, Level::Gradient, false);
            self.plus.clone_from(&self.ws.grad);
            let lm = Loads { b: bm, psi: &pm, factor: self.factor, extra: None };
            self.model.evaluate_terms(x, &lm, &mut self.ws, Level::Gradient, false);
            for ((o, p), m) in out.gu.iter_mut().zip(&self.plus).zip(&self.ws.grad) {
                *o = (p - m) / (width * s);
            }
        }
        self.psi = psi;
        ok && out.g.iter().chain(out.gu.iter()).all(|v| v.is_finite())
    }

    fn hessian(&mut self, out: &mut Equations) {
        let h = self.hessian.to_dense();
        out.h.iter_mut().zip(h.iter()).for_each(|(o, v)| *o = v / self.scale);
    }

    fn definite(&mut self) -> bool {
        self.hessian.cholesky(0.0, &mut self.chol).is_ok()
    }

    fn solve(&self, b: &mut [f64]) {
        self.chol.solve_in_place(b);
        b.iter_mut().for_each(|v| *v *= self.scale);
    }

    fn step_limit(&mut self, x: &[f64], dx: &[f64]) -> f64 {
        if !self.model.options.contact || self.model.pairs.is_empty() {
            return 1.0;
        }
        self.model.layout.nodes(x, &mut self.ws.nodes);
        match self.model.min_gap(&self.ws.nodes) {
            Some(gap) => self.model.travel_scale(dx, gap),
            None => 0.0,
        }
    }

    fn tip(&mut self, x: &[f64], _u: f64) -> (f64, [f64; 2]) {
        self.model.layout.nodes(x, &mut self.ws.nodes);
        let p = self.ws.nodes.nodes.last().copied().unwrap_or(self.model.layout.base);
        (self.model.tip_angle(x), [p.x, p.y])
    }
}
