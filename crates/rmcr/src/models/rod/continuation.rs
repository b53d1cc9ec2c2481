//! Quasi-static path following: adaptive steps with secant predictors and Newton
//! correctors, fold detection, snaps along the softest mode, and attach/detach events.
//!
//! A step from s to s + ds is accepted when the corrector converges within a few
//! iterations, no element angle moved by more than `max_angle_change`, and a stable state
//! stayed stable. Otherwise ds is halved; below `min_step` the branch has ended (a fold):
//! the last state is pushed along the eigenvector of the smallest Hessian eigenvalue and
//! minimised afresh at the new controls, which is a `snap`. Contact changes between two
//! accepted states are located by bisection on s, so the reported path parameter does not
//! depend on the step size.

use super::energy::{Loads, Scratch};
use super::newton::Branch;
use super::{PlanarControls, RodModel, RodState};
use crate::magnetics::FieldSource;
use crate::models::{Event, EventKind};
use crate::numerics::{ChainFactor, Factor, path_step};
use crate::{Error, Result};
use std::sync::Arc;

/// Barrier stiffness factor of the first stage of a snap's descent ([`RodModel::snap_descent`]).
const SNAP_BARRIER_FACTOR: f64 = 100.0;

/// A point of a load path: controls, load factor, and an optional source of that point.
pub(crate) type PathPoint = (PlanarControls, f64, Option<Arc<dyn FieldSource>>);
type LoadPath<'a> = dyn Fn(f64) -> PathPoint + 'a;

impl RodModel {
    fn solve_at(&self, start: &[f64], c: &PathPoint, ws: &mut Scratch) -> Result<super::newton::Minimum> {
        self.check_controls(&c.0)?;
        let loads = Loads { b: c.0.b, psi: &c.0.psi, factor: c.1, extra: c.2.as_deref() };
        self.minimise(start, &loads, ws)
    }

    /// Follows the equilibrium from `start` along `path(s) = (controls, load factor)`.
    pub(crate) fn follow_loads(&self, start: &RodState, path: &LoadPath) -> Result<(RodState, Vec<Event>)> {
        let opts = self.options;
        let mut ws = Scratch::new(&self.layout);
        if start.theta.len() != self.layout.n_dof {
            return Err(Error::Invalid {
                message: format!("rod state has {} angles, the model {}", start.theta.len(), self.layout.n_dof),
            });
        }
        let mut events = Vec::new();
        let c0 = path(0.0);
        // Reuse the start when the previous path ended exactly here (uniform controls only:
        // an extra source cannot be compared).
        let here = c0.2.is_none() && start.solved_at.as_ref().is_some_and(|(c, f)| *c == c0.0 && *f == c0.1);
        // Cholesky factor of the unshifted Hessian at `cur`, when the solve that gave `cur`
        // ended with one: the tangent predictor's matrix.
        let mut tangent = ChainFactor::default();
        let mut tangent_ok = false;
        let mut cur = if here {
            if let Some(f) = start.factor.as_ref().filter(|f| f.dim() == self.layout.n_dof) {
                tangent.clone_from(f);
                tangent_ok = true;
            }
            start.clone()
        } else {
            let m0 = self.solve_at(&start.theta, &c0, &mut ws)?;
            tangent_ok = m0.stable;
            if tangent_ok {
                tangent.clone_from(&ws.solver.factor);
            }
            let cur = self.state_from(m0, &start.attached, &mut ws);
            self.contact_events(start, &cur, 0.0, &mut ws, &mut events);
            cur
        };
        let mut s = 0.0;
        let mut ds = opts.max_step;
        let mut prev: Option<(f64, Vec<f64>)> = None;
        let mut predicted = vec![0.0; self.layout.n_dof];
        while s < 1.0 {
            if ws.work > opts.work_budget {
                return Err(Error::NoConvergence {
                    solver: "rod path",
                    residual: ws.last_residual,
                    iterations: ws.work,
                    detail: format!(
                        "work budget of {} Newton iterations exhausted at s = {s:.6} of the path (step {ds:.1e}); the residual is the last corrector's",
                        opts.work_budget
                    ),
                });
            }
            let s_new = (s + ds).min(1.0);
            let c = path(s_new);
            self.check_controls(&c.0)?;
            let loads = Loads { b: c.0.b, psi: &c.0.psi, factor: c.1, extra: c.2.as_deref() };
            // With the factor of the Hessian at `cur`, the corrector starts with chord steps
            // from `cur`, the first being the tangent predictor θ − H⁻¹∇E(θ; s + ds), exact
            // to first order in ds (∇E(θ; s) = 0). Else the secant through the last two
            // states predicts, kept only when feasible.
            predicted.copy_from_slice(&cur.theta);
            if let Some((sp, tp)) = prev.as_ref().filter(|_| !tangent_ok) {
                let r = (s_new - s) / (s - sp);
                for ((p, t), q) in predicted.iter_mut().zip(&cur.theta).zip(tp) {
                    *p = t + r * (t - q);
                }
                self.layout.nodes(&predicted, &mut ws.nodes);
                if self.options.contact && !self.feasible(&ws.nodes) {
                    predicted.copy_from_slice(&cur.theta);
                }
            }
            let branch = Branch {
                anchor: &cur.theta,
                radius: 2.0 * opts.max_angle_change,
                max_indefinite: if cur.stable { 2 } else { usize::MAX },
                chord: tangent_ok.then_some(&tangent),
            };
            let trial = self.minimise_within(&predicted, &loads, &mut ws, 25, Some(branch));
            let mut moved = 0.0;
            let accepted = trial.ok().filter(|m| {
                moved = m.theta.iter().zip(&cur.theta).fold(0.0_f64, |a, (x, y)| a.max((x - y).abs()));
                m.iterations <= 25 && moved <= opts.max_angle_change && (m.stable || !cur.stable)
            });
            if let Some(m) = accepted {
                tangent_ok = m.stable;
                if tangent_ok {
                    tangent.clone_from(&ws.solver.factor);
                }
                let next = self.state_from(m, &cur.attached, &mut ws);
                if next.attached != cur.attached {
                    self.locate_contact_change(path, s, &cur, s_new, &next, &mut ws, &mut events);
                }
                ds = path_step::grown(ds, moved, opts.max_angle_change, next.iterations <= 4, opts.max_step);
                prev = Some((s, std::mem::replace(&mut cur, next).theta));
                s = s_new;
            } else if ds > opts.min_step {
                ds = path_step::shrunk(ds, moved, opts.max_angle_change);
            } else {
                let next = self.snap(&cur, &c, &mut ws)?;
                let moved = next.theta.iter().zip(&cur.theta).fold(0.0_f64, |a, (x, y)| a.max((x - y).abs()));
                if moved > opts.max_angle_change || !cur.stable {
                    events.push(Event {
                        kind: EventKind::Snap,
                        at: s_new,
                        tip_before: self.tip(&cur.theta, &mut ws),
                        tip_after: self.tip(&next.theta, &mut ws),
                        module_distance_mm: None,
                        modules: None,
                    });
                }
                self.contact_events(&cur, &next, s_new, &mut ws, &mut events);
                cur = next;
                prev = None;
                tangent_ok = false;
                s = s_new;
                ds = (opts.min_step * 64.0).min(opts.max_step);
            }
        }
        let c1 = path(1.0);
        cur.solved_at = if c1.2.is_none() { Some((c1.0, c1.1)) } else { None };
        cur.factor = (tangent_ok && cur.solved_at.is_some()).then(|| Arc::new(tangent));
        Ok((cur, events))
    }

    fn state_from(&self, m: super::newton::Minimum, attached_before: &[bool], ws: &mut Scratch) -> RodState {
        let attached = self.attachment(&m.theta, attached_before, ws);
        RodState {
            theta: m.theta,
            attached,
            iterations: m.iterations,
            residual: m.residual,
            stable: m.stable,
            solved_at: None,
            factor: None,
        }
    }

    /// The state after a fold: push along the softest mode (the side of lower energy) and
    /// minimise; repeat from saddles until a stable minimum is reached.
    fn snap(&self, cur: &RodState, c: &PathPoint, ws: &mut Scratch) -> Result<RodState> {
        let loads = Loads { b: c.0.b, psi: &c.0.psi, factor: c.1, extra: c.2.as_deref() };
        let mut theta = cur.theta.clone();
        let mut last_err = None;
        let mut pushes = 0;
        for _ in 0..6 {
            if ws.work > self.options.work_budget || self.evaluate(&theta, &loads, ws, true).is_none() {
                break;
            }
            pushes += 1;
            let (_, v) = Self::softest_mode(ws);
            let vmax = v.iter().fold(0.0_f64, |m, x| m.max(x.abs())).max(1e-300);
            let mut best: Option<(f64, Vec<f64>)> = None;
            for eps in [0.05, 0.02, 0.005] {
                for sign in [1.0, -1.0] {
                    let t: Vec<f64> = theta.iter().zip(&v).map(|(a, b)| a + sign * eps / vmax * b).collect();
                    if let Some(e) = self.evaluate(&t, &loads, ws, false)
                        && best.as_ref().is_none_or(|(be, _)| e < *be)
                    {
                        best = Some((e, t));
                    }
                }
                if best.is_some() {
                    break;
                }
            }
            let Some((_, start)) = best else { break };
            match self.snap_descent(&start, &loads, ws) {
                Ok(m) if m.stable => return Ok(self.state_from(m, &cur.attached, ws)),
                Ok(m) => theta = m.theta,
                Err(Error::NoConvergence { solver, residual, iterations, detail }) => {
                    let detail = format!("{detail}, in the descent of a snap after the branch ended at a fold");
                    last_err = Some(Error::NoConvergence { solver, residual, iterations, detail });
                    break;
                }
                Err(e) => {
                    last_err = Some(e);
                    break;
                }
            }
        }
        if let Some(e) = last_err {
            return Err(e);
        }
        // Where the search stopped: its residual, if that state is feasible at all.
        let residual = match self.evaluate(&theta, &loads, ws, true) {
            Some(_) => super::newton::inf_norm(&ws.grad) / self.moment_scale(&loads),
            None => f64::INFINITY,
        };
        let detail = if ws.work > self.options.work_budget {
            format!(
                "no stable state found after the fold: the path's work budget of {} Newton iterations ran out after {pushes} push(es) along the softest mode",
                self.options.work_budget
            )
        } else {
            format!(
                "no stable state found after the fold: {pushes} push(es) along the softest mode ended at saddles or found no feasible side"
            )
        };
        Err(Error::NoConvergence { solver: "rod snap", residual, iterations: pushes, detail })
    }

    /// The descent from a snap's pushed state to the next equilibrium, in two stages: first
    /// with the contact barrier [`SNAP_BARRIER_FACTOR`] times stiffer, then with the true
    /// barrier from that minimum. A snap usually ends with two bodies in contact, and the
    /// descent then rolls them along each other: with the true barrier the gap stays at
    /// nanometres (its equilibrium gap is κĝ²/F, 0.1 µm at 0.1 N), where the second-order
    /// change of the gap under a Newton step of the soft, rolling modes is as large as the
    /// gap itself, so each step can only make a rotation of about √(gap · radius) — hundreds
    /// of iterations. The stiffer barrier keeps the gap a hundred times wider during the
    /// long descent (steps ten times longer); the true barrier then only settles the gap and
    /// the contact force, in a few iterations. The result is a minimum of the true energy;
    /// when either stage fails, or the second stops at a saddle (a contact the stiffer
    /// barrier held that the true one does not), the direct descent with the true barrier
    /// is the answer.
    fn snap_descent(&self, start: &[f64], loads: &Loads, ws: &mut Scratch) -> Result<super::newton::Minimum> {
        // A descent that still lowers the energy may go on as long as the path's budget lasts.
        let limit = |ws: &Scratch| self.options.work_budget.saturating_sub(ws.work).max(self.options.max_iterations);
        if self.pairs.is_empty() {
            return self.minimise_within(start, loads, ws, limit(ws), None);
        }
        let mut stiff = self.clone();
        stiff.barrier.stiffness *= SNAP_BARRIER_FACTOR;
        let staged = stiff
            .minimise_within(start, loads, ws, limit(ws), None)
            .and_then(|m| self.minimise_within(&m.theta, loads, ws, limit(ws), None));
        match staged {
            Ok(m) if m.stable => Ok(m),
            _ => self.minimise_within(start, loads, ws, limit(ws), None),
        }
    }

    /// Attach/detach events between two states, all at path parameter `at`.
    fn contact_events(&self, a: &RodState, b: &RodState, at: f64, ws: &mut Scratch, out: &mut Vec<Event>) {
        for (i, (was, is)) in a.attached.iter().zip(&b.attached).enumerate() {
            if was == is {
                continue;
            }
            let (d, names) = self.module_distance_mm(i, &b.theta, ws);
            out.push(Event {
                kind: if *is { EventKind::Attach } else { EventKind::Detach },
                at,
                tip_before: self.tip(&a.theta, ws),
                tip_after: self.tip(&b.theta, ws),
                module_distance_mm: Some(d),
                modules: Some(names),
            });
        }
    }

    /// Bisects [s0, s1] (a continuous branch) for the first change of the contact flags.
    #[allow(clippy::too_many_arguments)]
    fn locate_contact_change(
        &self,
        path: &LoadPath,
        s0: f64,
        a: &RodState,
        s1: f64,
        b: &RodState,
        ws: &mut Scratch,
        out: &mut Vec<Event>,
    ) {
        let (mut lo, mut hi) = (s0, s1);
        let mut before = a.clone();
        let mut after = b.clone();
        for _ in 0..12 {
            if hi - lo <= self.options.min_step {
                break;
            }
            let mid = 0.5 * (lo + hi);
            let Ok(m) = self.solve_at(&before.theta, &path(mid), ws) else { break };
            let st = self.state_from(m, &before.attached, ws);
            if st.attached == before.attached {
                lo = mid;
                before = st;
            } else {
                hi = mid;
                after = st;
            }
        }
        // Flags of the located change, then whatever else changed up to `b`.
        self.contact_events(&before, &after, hi, ws, out);
        if after.attached != b.attached {
            self.contact_events(&after, b, s1, ws, out);
        }
    }
}
