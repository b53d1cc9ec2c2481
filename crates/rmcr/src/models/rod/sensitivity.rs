//! The rod model linearised at an equilibrium for [`crate::sensitivity`]: the Hessian the
//! Newton solver assembles (bending, field, interaction, contact barrier) factored once by
//! its chain structure, and ∂g/∂u from the analytic gradient — exact differences where the
//! gradient is affine (field vector, magnet moments) or a first-degree trigonometric
//! polynomial (psi, point dipoles), the joint stiffnesses' derivatives in Young's moduli in
//! closed form, and the base angle in closed form unless an element is clamped to it (then
//! a central difference of the gradient over 10⁻⁶ rad).

use super::RodModel;
use super::RodState;
use super::contact::point_segment_jet;
use super::discretization::{ElementKind, Frames};
use super::energy::{Loads, Scratch};
use super::interaction::InteractionModel;
use crate::models::Controls;
use crate::numerics::{ChainFactor, Factor, Level, SymmetricMatrix};
use crate::robot::Part;
use crate::sensitivity::{Input, Linearisation, Output, material_key};
use crate::{Error, Result};
use nalgebra::Vector2;

/// Inverse-iteration steps of the smallest eigenvalue's estimate (the softest mode of a
/// rod is well separated: the error falls by (λ₁/λ₂)² per step).
const INVERSE_STEPS: usize = 8;

/// The rod model at one equilibrium.
pub(crate) struct RodLinear<'a> {
    model: &'a RodModel,
    b: Vector2<f64>,
    psi: Vec<f64>,
    factor: f64,
    theta: Vec<f64>,
    ws: Scratch,
    chol: ChainFactor,
    /// Active contacts as the report lists them: body names and their pairs' indices.
    contacts: Vec<(String, String, Vec<usize>)>,
    /// Smallest gap of the active contacts, m (∞ without).
    min_active_gap: f64,
    /// A copy of the model whose layout the parameter differences move.
    moved: Option<Box<RodModel>>,
    /// The frames (nodes, tangents) at θ*, for the closed-form output rates.
    frames0: Frames,
    scratch: Vec<f64>,
}

impl RodModel {
    /// Linearises the equilibrium `state` at `controls`: fails unless it is one (gradient
    /// within 10 × the tolerance) and stable, and for the exact ring interaction, whose
    /// Hessian is the dipole one.
    pub(crate) fn linearise(&self, state: &RodState, controls: &Controls) -> Result<RodLinear<'_>> {
        if self.options.interaction && self.options.interaction_model == InteractionModel::Exact {
            return Err(Error::Invalid {
                message: "sensitivities need the exact Hessian; the exact ring interaction uses the dipole one — use interaction = \"dipole\"".into(),
            });
        }
        let (planar, factor) = self.planar(controls)?;
        if state.theta.len() != self.layout.n_dof {
            return Err(Error::Invalid {
                message: format!("rod state has {} angles, the model {}", state.theta.len(), self.layout.n_dof),
            });
        }
        let mut ws = Scratch::new(&self.layout);
        let loads = Loads { b: planar.b, psi: &planar.psi, factor, extra: None };
        if self.evaluate_at(&state.theta, &loads, &mut ws, Level::Hessian).is_none() {
            return Err(self.interpenetration("the rod state", &state.theta));
        }
        let residual = crate::numerics::inf_norm(&ws.grad) / self.moment_scale(&loads);
        let allowed = (10.0 * self.options.tolerance).max(1e-8);
        // an equilibrium as the solver and the report decide it: the residual test, or (where
        // round-off in stiff contact floors the gradient) a Newton step below round-off
        if !(residual <= allowed || self.converged_at(residual, &ws)) {
            return Err(Error::Invalid {
                message: format!(
                    "the rod state is not an equilibrium at these controls (residual {residual:.1e}, tolerance {allowed:.0e}); solve at these controls first"
                ),
            });
        }
        let mut chol = ChainFactor::default();
        if ws.hess.cholesky(0.0, &mut chol).is_err() {
            return Err(Error::Invalid {
                message: "sensitivities need a stable equilibrium: the rod state's Hessian is not positive definite"
                    .into(),
            });
        }
        let mut contacts: Vec<(String, String, Vec<usize>)> = Vec::new();
        let mut min_active_gap = f64::INFINITY;
        for (i, p) in self.pairs.iter().enumerate() {
            let st = self.pair_state(p, &ws.nodes);
            if st.gap >= self.barrier.reach {
                continue;
            }
            min_active_gap = min_active_gap.min(st.gap);
            let (a, b) = (self.body_name(&p.a), self.body_name(&p.b));
            match contacts.iter_mut().find(|c| c.0 == a && c.1 == b) {
                Some(c) => c.2.push(i),
                None => contacts.push((a, b, vec![i])),
            }
        }
        let mut lin = RodLinear {
            model: self,
            b: planar.b,
            psi: planar.psi,
            factor,
            theta: state.theta.clone(),
            ws,
            chol,
            contacts,
            min_active_gap,
            moved: None,
            frames0: Frames { nodes: Vec::new(), tangents: Vec::new() },
            scratch: Vec::new(),
        };
        lin.frames0 = lin.frames(&state.theta, 0.0);
        Ok(lin)
    }
}

impl RodLinear<'_> {
    /// ∇E at θ* with field `b`, psi `psi`, for `model` (the model or its moved copy), into
    /// `out`.
    /// The contact barrier is left out unless `contact`: it depends on the positions only,
    /// and cancels from every difference at fixed θ* but the base angle's.
    fn gradient(
        model: &RodModel,
        theta: &[f64],
        loads: &Loads,
        ws: &mut Scratch,
        out: &mut Vec<f64>,
        contact: bool,
    ) -> Result<()> {
        // Level::Gradient leaves the workspace's Hessian (the one factored) as it was
        if model.evaluate_terms(theta, loads, ws, Level::Gradient, contact).is_none() {
            return Err(model.interpenetration("the rod state", theta));
        }
        out.clear();
        out.extend_from_slice(&ws.grad);
        Ok(())
    }

    /// (g(plus) − g(minus)) / width into `out`, both at the unmoved model.
    fn difference(
        &mut self,
        plus: (Vector2<f64>, &[f64]),
        minus: (Vector2<f64>, &[f64]),
        width: f64,
        out: &mut [f64],
    ) -> Result<()> {
        let mut gm = Vec::new();
        let lp = Loads { b: plus.0, psi: plus.1, factor: self.factor, extra: None };
        Self::gradient(self.model, &self.theta, &lp, &mut self.ws, &mut self.scratch, false)?;
        let lm = Loads { b: minus.0, psi: minus.1, factor: self.factor, extra: None };
        Self::gradient(self.model, &self.theta, &lm, &mut self.ws, &mut gm, false)?;
        for ((o, p), m) in out.iter_mut().zip(&self.scratch).zip(&gm) {
            *o = (p - m) / width;
        }
        Ok(())
    }

    /// (g − g′)/width where `set(model, +1/−1)` moves the copy's layout and `set(model, 0)`
    /// restores it.
    fn moved_difference(
        &mut self,
        set: &dyn Fn(&mut RodModel, f64),
        width: f64,
        contact: bool,
        out: &mut [f64],
    ) -> Result<()> {
        let moved = self.moved.get_or_insert_with(|| Box::new(self.model.clone()));
        let loads = Loads { b: self.b, psi: &self.psi, factor: self.factor, extra: None };
        let mut gm = Vec::new();
        set(moved, 1.0);
        let plus = Self::gradient(moved, &self.theta, &loads, &mut self.ws, &mut self.scratch, contact);
        set(moved, -1.0);
        let minus = Self::gradient(moved, &self.theta, &loads, &mut self.ws, &mut gm, contact);
        set(moved, 0.0);
        plus?;
        minus?;
        for ((o, p), m) in out.iter_mut().zip(&self.scratch).zip(&gm) {
            *o = (p - m) / width;
        }
        Ok(())
    }

    /// ∂g/∂E of `material` in closed form: joint j's stiffness is 1/Σ_sides (l/2)/EI, so
    /// ∂k_j/∂E = k_j² Σ_{sides of the material} (l/2)/(EI·E), and g_j = ±k_j (θ_b − θ_a).
    fn modulus_rate(&self, material: &str, out: &mut [f64]) -> Result<()> {
        let model = self.model;
        let layout = &model.layout;
        out.fill(0.0);
        let mut found = false;
        let of_material = |e: usize| -> Option<(f64, f64)> {
            let el = &layout.elements[e];
            let ElementKind::Flexible { ei, .. } = el.kind else { return None };
            match &model.robot.parts[el.part] {
                Part::Segment(s) if material_key(s) == material => {
                    Some((0.5 * el.length / ei, s.material.youngs_modulus))
                }
                _ => None,
            }
        };
        for j in &layout.joints {
            let sides = [Some(j.b), j.a];
            let mut dc = 0.0;
            for e in sides.into_iter().flatten() {
                if let Some((compliance, modulus)) = of_material(e) {
                    dc += compliance / modulus;
                    found = true;
                }
            }
            if dc == 0.0 {
                continue;
            }
            let dk = j.stiffness * j.stiffness * dc;
            let ta = j.a.map_or(layout.base_angle, |a| layout.angle(&self.theta, a));
            let d = layout.angle(&self.theta, j.b) - ta;
            if let Some(b) = layout.elements[j.b].dof {
                out[b] += dk * d;
            }
            if let Some(a) = j.a.and_then(|a| layout.elements[a].dof) {
                out[a] -= dk * d;
            }
        }
        match found {
            true => Ok(()),
            false => Err(Error::Invalid { message: format!("no segment of the robot is of material '{material}'") }),
        }
    }

    /// Frames of unknowns `x` with the base angle moved by `db`.
    fn frames(&self, x: &[f64], db: f64) -> Frames {
        let layout = &self.model.layout;
        let mut f = Frames {
            nodes: Vec::with_capacity(layout.elements.len() + 1),
            tangents: Vec::with_capacity(layout.elements.len()),
        };
        let mut p = layout.base;
        f.nodes.push(p);
        for e in &layout.elements {
            let a = e.dof.map_or(layout.base_angle + db, |d| x[d]);
            let t = Vector2::new(a.cos(), a.sin());
            p += e.length * t;
            f.nodes.push(p);
            f.tangents.push(t);
        }
        f
    }
}

impl Linearisation for RodLinear<'_> {
    fn x(&self) -> &[f64] {
        &self.theta
    }

    fn gradient_rate(&mut self, input: &Input, out: &mut [f64]) -> Result<()> {
        let b = self.b;
        let bn = b.norm();
        let psi = self.psi.clone();
        match input {
            Input::FieldMagnitude | Input::FieldDirection => {
                if bn == 0.0 {
                    return Err(Error::Invalid { message: "field sensitivities need a non-zero field".into() });
                }
                // only −m·B of the uniform field depends on it: g_d −= |m|(cos φ b_y − sin φ b_x)
                // for every magnet on unknown d, so ∂g_d/∂b = |m|(sin φ, −cos φ)
                let (dir, factor) = match input {
                    Input::FieldMagnitude => (b / bn, 1.0),
                    _ => (Vector2::new(-b.y, b.x) / bn, bn),
                };
                out.fill(0.0);
                let layout = &self.model.layout;
                for (i, el) in layout.elements.iter().enumerate() {
                    let Some(d) = el.dof else { continue };
                    let (moment, body_angle) = match el.kind {
                        ElementKind::Module { module } => (layout.modules[module].moment, psi[module]),
                        ElementKind::Flexible { magnetization: Some((ma, angle)), .. } => (ma * el.length, angle),
                        _ => continue,
                    };
                    let (sn, cs) = (layout.angle(&self.theta, i) + body_angle).sin_cos();
                    out[d] += factor * moment * (sn * dir.x - cs * dir.y);
                }
                Ok(())
            }
            Input::Psi { index, .. } => {
                let (mut p, mut m) = (psi.clone(), psi.clone());
                p[*index] += std::f64::consts::FRAC_PI_2;
                m[*index] -= std::f64::consts::FRAC_PI_2;
                self.difference((b, &p), (b, &m), 2.0, out)
            }
            Input::YoungsModulus { material } => self.modulus_rate(material, out),
            Input::CoilCurrent { pair } => {
                // the background is linear in each pair's current and enters the gradient
                // through −m·B(P) (torques from B, forces from ∇B at every magnet), so
                // ∂g/∂I_k = g(with pair k at 1 A added) − g: exact
                let coils = self.model.coils.as_ref().ok_or_else(|| Error::Invalid {
                    message: "coil-current sensitivities need a model whose field comes from a coil system (rmcr solve --sources)".into(),
                })?;
                let unit = crate::magnetics::HelmholtzPair {
                    current: 1.0,
                    ..*coils
                        .pairs
                        .get(*pair)
                        .ok_or_else(|| Error::out_of_range("coil pair", *pair as f64, "0, 1 or 2"))?
                };
                let mut g0 = Vec::new();
                let with = Loads { b, psi: &psi, factor: self.factor, extra: Some(&unit) };
                Self::gradient(self.model, &self.theta, &with, &mut self.ws, &mut self.scratch, false)?;
                let without = Loads { b, psi: &psi, factor: self.factor, extra: None };
                Self::gradient(self.model, &self.theta, &without, &mut self.ws, &mut g0, false)?;
                for ((o, p), m) in out.iter_mut().zip(&self.scratch).zip(&g0) {
                    *o = p - m;
                }
                Ok(())
            }
            Input::Moment { index, .. } => {
                let modules = self.model.layout.modules.len();
                let moment = self
                    .model
                    .layout
                    .modules
                    .get(*index)
                    .ok_or_else(|| crate::models::no_module(*index, modules))?
                    .moment;
                let h = if moment > 0.0 { 0.5 * moment } else { 1e-3 };
                let k = *index;
                self.moved_difference(
                    &|m: &mut RodModel, s: f64| m.layout.modules[k].moment = moment + s * h,
                    2.0 * h,
                    false,
                    out,
                )
            }
            Input::BaseAngle => {
                let layout = &self.model.layout;
                if layout.elements[0].dof.is_some() {
                    // only the clamp's joint sees the base angle: g_0 = k_0 (θ_0 − β)
                    out.fill(0.0);
                    if let (Some(j), Some(d)) = (layout.joints.iter().find(|j| j.a.is_none()), layout.elements[0].dof) {
                        out[d] = -j.stiffness;
                    }
                    Ok(())
                } else {
                    // ±1e-6 rad, or less where bodies at a round-off gap would overlap in
                    // the turned clamp (the difference of the analytic gradient stays
                    // accurate to ~h²)
                    let beta = layout.base_angle;
                    let mut tried = Ok(());
                    for h in [1e-6, 1e-8, 1e-10] {
                        tried = self.moved_difference(
                            &|m: &mut RodModel, s: f64| m.layout.base_angle = beta + s * h,
                            2.0 * h,
                            true,
                            out,
                        );
                        if tried.is_ok() {
                            break;
                        }
                    }
                    tried
                }
            }
        }
    }

    fn solve(&self, b: &mut [f64]) {
        self.chol.solve_in_place(b);
    }

    fn mul(&self, x: &[f64], y: &mut [f64]) {
        self.ws.hess.mul_vec(x, y);
    }

    fn spectrum(&self) -> (f64, f64, f64) {
        // estimates from the factor only (no eigensolver): the smallest by inverse
        // iteration, its Rayleigh quotient after a fixed number of steps (an upper bound),
        // the largest by the largest diagonal entry (a lower bound)
        let h = &self.ws.hess;
        let n = self.theta.len();
        let mut x: Vec<f64> = (0..n).map(|i| 1.0 + 0.1 * (i % 3) as f64).collect();
        let rayleigh = |x: &[f64], y: &mut Vec<f64>| {
            h.mul_vec(x, y);
            x.iter().zip(y.iter()).map(|(a, b)| a * b).sum::<f64>() / x.iter().map(|a| a * a).sum::<f64>()
        };
        let normalise = |x: &mut Vec<f64>| {
            let norm = x.iter().map(|v| v * v).sum::<f64>().sqrt();
            x.iter_mut().for_each(|v| *v /= norm);
        };
        let mut y = vec![0.0; n];
        for _ in 0..INVERSE_STEPS {
            self.chol.solve_in_place(&mut x);
            normalise(&mut x);
        }
        let min = rayleigh(&x, &mut y);
        // λ_max ≥ max H_ii, and for this diagonally dominated stiffness matrix within a
        // small factor of it
        let max = h.max_abs_diagonal();
        let loads = Loads { b: self.b, psi: &self.psi, factor: self.factor, extra: None };
        (min, max.max(min), self.model.moment_scale(&loads))
    }

    fn outputs(&self) -> Vec<Output> {
        let mut v = vec![Output::TipX, Output::TipY, Output::TipAngle];
        for k in 0..self.model.layout.modules.len() {
            v.extend([Output::ModuleX(k), Output::ModuleY(k), Output::ModuleAxis(k), Output::ModuleMoment(k)]);
        }
        v.extend(self.contacts.iter().map(|(a, b, _)| Output::ContactForce { a: a.clone(), b: b.clone() }));
        v
    }

    fn evaluate_outputs(&self, x: &[f64], input: &Input, t: f64, out: &mut Vec<f64>) {
        let model = self.model;
        let layout = &model.layout;
        let db = if *input == Input::BaseAngle { t } else { 0.0 };
        let f = self.frames(x, db);
        out.clear();
        let tip = f.nodes.last().copied().unwrap_or(layout.base);
        let last = layout.elements.len() - 1;
        let tip_angle = model.tip_angle(x) + if layout.elements[last].dof.is_none() { db } else { 0.0 };
        out.extend([tip.x, tip.y, tip_angle]);
        for (k, m) in layout.modules.iter().enumerate() {
            let e = m.element;
            let c = layout.point(&f, e, 0.5 * layout.elements[e].length);
            let axis = layout.elements[e].dof.map_or(layout.base_angle + db, |d| x[d]);
            let dpsi = match input {
                Input::Psi { index, .. } if *index == k => t,
                _ => 0.0,
            };
            out.extend([c.x, c.y, axis, axis + self.psi[k] + dpsi]);
        }
        for (_, _, pairs) in &self.contacts {
            out.push(pairs.iter().map(|&i| model.pair_state(&model.pairs[i], &f).normal_force).sum());
        }
    }

    fn output_step(&self, v: &[f64], input: &Input) -> f64 {
        let direct = matches!(input, Input::Psi { .. } | Input::BaseAngle);
        let h = crate::sensitivity::driver::angle_step(v, direct, 1e-4);
        if self.contacts.is_empty() {
            return h;
        }
        // keep every body clear of the others (the contact forces themselves are
        // differentiated in closed form, exact_rates)
        let layout = &self.model.layout;
        let base = if *input == Input::BaseAngle { 1.0 } else { 0.0 };
        let travel: f64 = layout.elements.iter().map(|e| e.length * e.dof.map_or(base, |d| v[d].abs())).sum();
        if travel > 0.0 { h.min(0.25 * self.min_active_gap / travel) } else { h }
    }

    fn all_rates_exact(&self) -> bool {
        true
    }

    fn refine(&self) -> bool {
        !self.contacts.is_empty()
    }

    /// Every output in closed form along (`v`, 1), from the rod's kinematics: node k moves
    /// by Σ_{i<k} l_i n_i dθ_i, a point at offset a on element e by that plus a n_e dθ_e, an
    /// angle by its unknown's rate. The contact forces F = Σ −b′(g_i) over the active
    /// point–segment primitives: dF = Σ −b″(g_i) ∇g_i · dP.
    fn exact_rates(&self, v: &[f64], input: &Input, column: &mut [f64]) {
        let model = self.model;
        let layout = &model.layout;
        let db = if *input == Input::BaseAngle { 1.0 } else { 0.0 };
        let f = &self.frames0;
        let rate = |e: usize| layout.elements[e].dof.map_or(db, |d| v[d]);
        let mut node_rate = Vec::with_capacity(layout.elements.len() + 1);
        let mut acc = Vector2::zeros();
        node_rate.push(acc);
        for (i, e) in layout.elements.iter().enumerate() {
            let t = f.tangents[i];
            acc += Vector2::new(-t.y, t.x) * (e.length * rate(i));
            node_rate.push(acc);
        }
        let point_rate = |e: usize, offset: f64| {
            let t = f.tangents[e];
            node_rate[e] + Vector2::new(-t.y, t.x) * (offset * rate(e))
        };
        let last = layout.elements.len() - 1;
        column[0] = acc.x;
        column[1] = acc.y;
        // the tip angle's dead-moment correction is constant
        column[2] = rate(last);
        for (k, m) in layout.modules.iter().enumerate() {
            let e = m.element;
            let c = point_rate(e, 0.5 * layout.elements[e].length);
            let dpsi = match input {
                Input::Psi { index, .. } if *index == k => 1.0,
                _ => 0.0,
            };
            column[3 + 4 * k..7 + 4 * k].copy_from_slice(&[c.x, c.y, rate(e), rate(e) + dpsi]);
        }
        let first = column.len() - self.contacts.len();
        for (c, (_, _, pairs)) in self.contacts.iter().enumerate() {
            let mut df = 0.0;
            for &i in pairs {
                let p = &model.pairs[i];
                let (a0, a1) = p.a.ends(layout, f);
                let (b0, b1) = p.b.ends(layout, f);
                let radii = p.a.radius + p.b.radius;
                let prims = [
                    (a0, (p.a.element, p.a.offset0), b0, b1, &p.b),
                    (a1, (p.a.element, p.a.offset1), b0, b1, &p.b),
                    (b0, (p.b.element, p.b.offset0), a0, a1, &p.a),
                    (b1, (p.b.element, p.b.offset1), a0, a1, &p.a),
                ];
                for (q, (qe, qo), s0, s1, sb) in prims {
                    let jet = point_segment_jet(q, s0, s1);
                    let g = jet.v - radii;
                    if !(g > 0.0 && g < model.barrier.reach) {
                        continue;
                    }
                    let rates =
                        [point_rate(qe, qo), point_rate(sb.element, sb.offset0), point_rate(sb.element, sb.offset1)];
                    let dg: f64 = (0..3).map(|k| jet.g[2 * k] * rates[k].x + jet.g[2 * k + 1] * rates[k].y).sum();
                    df -= model.barrier.eval(g).2 * dg;
                }
            }
            column[first + c] = df;
        }
    }
}
