//! Quasi-static path following in 3D, as in the planar rod (docs/rod-model.md, "Path
//! following"): adaptive steps, chord steps from the carried Hessian factor (the first is
//! the tangent predictor) or a secant predictor on SO(3), folds ended by a push along the
//! softest mode (a `snap`), attach/detach of module pairs and touch/release of obstacles
//! located by bisection on the path parameter.

use super::chain_rule::Scratch;
use super::energy::Loads;
use super::newton::{Branch, Minimum, Rot, max_rotation, retract_all};
use super::report::TipPose3;
use super::rotation::between;
use super::{Controls3, Rod3dModel, Rod3dState};
use crate::magnetics::FieldSource;
use crate::numerics::path_step;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Barrier stiffness factor of a snap's first descent stage (as the planar rod).
const SNAP_BARRIER_FACTOR: f64 = 100.0;

/// What happened on a followed path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Event3Kind {
    /// The state jumped to another branch after a fold.
    Snap,
    /// A module–module contact appeared.
    Attach,
    /// A module–module contact disappeared.
    Detach,
    /// The robot came into contact with an obstacle.
    Touch,
    /// The robot left an obstacle.
    Release,
}

/// An event on a followed 3D path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Event3 {
    /// Kind of event.
    pub kind: Event3Kind,
    /// Path parameter in [0, 1].
    pub at: f64,
    /// Tip pose just before.
    pub tip_before: TipPose3,
    /// Tip pose just after.
    pub tip_after: TipPose3,
    /// Centre distance of the modules (attach/detach), mm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub module_distance_mm: Option<f64>,
    /// The modules (attach/detach), or the obstacle (touch/release, second entry empty).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bodies: Option<[String; 2]>,
}

/// Newton iterations a snap's descent may take (each stage): after a fold the state may have
/// to travel radians along a long curved valley at a few hundredths of a radian per step
/// (the travel bound and Armijo cut the steps), far beyond an ordinary solve's limit.
const SNAP_DESCENT_ITERATIONS: usize = 5000;

/// A point of a load path: controls, load factor, optional source.
pub(crate) type PathPoint = (Controls3, f64, Option<Arc<dyn FieldSource>>);
type LoadPath<'a> = dyn Fn(f64) -> PathPoint + 'a;

impl Rod3dModel {
    /// Follows the equilibrium from `state` along `path` (controls at s ∈ [0, 1]); returns
    /// the state at `path(1)` and the events met, `at` being the path parameter.
    pub fn follow3(&self, state: &Rod3dState, path: &dyn Fn(f64) -> Controls3) -> Result<(Rod3dState, Vec<Event3>)> {
        self.follow_loads(state, &|s| (path(s), 1.0, None))
    }

    /// [`follow3`](Self::follow3) with a field source at every path point besides the
    /// uniform field.
    pub fn follow3_in(
        &self,
        state: &Rod3dState,
        path: &dyn Fn(f64) -> (Controls3, Arc<dyn FieldSource>),
    ) -> Result<(Rod3dState, Vec<Event3>)> {
        self.follow_loads(state, &|s| {
            let (c, src) = path(s);
            (c, 1.0, Some(src))
        })
    }

    fn solve_at(&self, start: &[nalgebra::UnitQuaternion<f64>], c: &PathPoint, ws: &mut Scratch) -> Result<Minimum> {
        self.check_controls(&c.0)?;
        let loads = Loads { b: c.0.b, psi: &c.0.psi, factor: c.1, extra: c.2.as_deref() };
        self.minimise(start, &loads, ws)
    }

    pub(crate) fn follow_loads(&self, start: &Rod3dState, path: &LoadPath) -> Result<(Rod3dState, Vec<Event3>)> {
        self.check_state(start)?;
        let opts = self.options;
        let n = self.layout.n_dof();
        let mut ws = Scratch::new(&self.layout);
        let mut events = Vec::new();
        let c0 = path(0.0);
        let here = c0.2.is_none() && start.solved_at.as_ref().is_some_and(|(c, f)| *c == c0.0 && *f == c0.1);
        let mut tangent = vec![0.0; n * n];
        let mut tangent_ok = false;
        let mut cur = if here {
            if let Some(f) = start.factor.as_ref().filter(|f| f.len() == tangent.len()) {
                tangent.copy_from_slice(f);
                tangent_ok = true;
            }
            start.clone()
        } else {
            let m0 = self.solve_at(&start.rotations, &c0, &mut ws)?;
            tangent_ok = m0.stable;
            if tangent_ok {
                tangent.copy_from_slice(&ws.factor);
            }
            let cur = self.state_from(m0, start, &mut ws);
            self.contact_events(start, &cur, 0.0, &mut ws, &mut events);
            cur
        };
        let mut s = 0.0;
        let mut ds = opts.max_step;
        let mut prev: Option<(f64, Rot)> = None;
        let mut predicted: Rot = Vec::with_capacity(cur.rotations.len());
        let mut secant = vec![0.0; n];
        while s < 1.0 {
            let s_new = (s + ds).min(1.0);
            let c = path(s_new);
            self.check_controls(&c.0)?;
            let loads = Loads { b: c.0.b, psi: &c.0.psi, factor: c.1, extra: c.2.as_deref() };
            predicted.clone_from(&cur.rotations);
            if let Some((sp, rp)) = prev.as_ref().filter(|_| !tangent_ok) {
                // secant on SO(3): Q_cur exp(r · log(Q_prevᵀ Q_cur))
                for (b, (q0, q1)) in rp.iter().zip(&cur.rotations).enumerate() {
                    let d = between(q0, q1);
                    secant[3 * b..3 * b + 3].copy_from_slice(d.as_slice());
                }
                retract_all(&cur.rotations, &secant, (s_new - s) / (s - sp), &mut predicted);
                self.layout.frames(&predicted, &mut ws.frames);
                if self.has_contact() && self.min_gap(&ws.frames).is_none() {
                    predicted.clone_from(&cur.rotations);
                }
            }
            let branch = Branch {
                anchor: &cur.rotations,
                radius: 2.0 * opts.max_angle_change,
                max_indefinite: if cur.stable { 2 } else { usize::MAX },
                chord: tangent_ok.then_some(tangent.as_slice()),
            };
            let trial = self.minimise_within(&predicted, &loads, &mut ws, 25, Some(branch));
            let mut moved = 0.0;
            let accepted = trial.ok().filter(|m| {
                moved = max_rotation(&m.rot, &cur.rotations);
                m.iterations <= 25 && moved <= opts.max_angle_change && (m.stable || !cur.stable)
            });
            if let Some(m) = accepted {
                tangent_ok = m.stable;
                if tangent_ok {
                    tangent.copy_from_slice(&ws.factor);
                }
                let next = self.state_from(m, &cur, &mut ws);
                if next.attached != cur.attached || next.touching != cur.touching {
                    self.locate_contact_change(path, s, &cur, s_new, &next, &mut ws, &mut events);
                }
                ds = path_step::grown(ds, moved, opts.max_angle_change, next.iterations <= 4, opts.max_step);
                prev = Some((s, std::mem::replace(&mut cur, next).rotations));
                s = s_new;
            } else if ds > opts.min_step {
                ds = path_step::shrunk(ds, moved, opts.max_angle_change);
            } else {
                let next = self.snap(&cur, &c, &mut ws)?;
                if max_rotation(&next.rotations, &cur.rotations) > opts.max_angle_change || !cur.stable {
                    events.push(Event3 {
                        kind: Event3Kind::Snap,
                        at: s_new,
                        tip_before: self.tip(&cur.rotations),
                        tip_after: self.tip(&next.rotations),
                        module_distance_mm: None,
                        bodies: None,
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

    /// A state from a minimum, with contact flags updated from `before` (hysteresis).
    pub(crate) fn state_from(&self, m: Minimum, before: &Rod3dState, ws: &mut Scratch) -> Rod3dState {
        self.layout.frames(&m.rot, &mut ws.frames);
        let reach = self.barrier.reach;
        let flag = |was: bool, gap: f64| if was { gap < reach } else { gap < 0.5 * reach };
        let attached = self
            .pairs
            .iter()
            .filter(|p| p.modules.is_some())
            .enumerate()
            .map(|(i, p)| flag(before.attached.get(i).copied().unwrap_or(false), self.pair_gap(p, &ws.frames)))
            .collect();
        let touching = (0..self.obstacles.len())
            .map(|o| flag(before.touching.get(o).copied().unwrap_or(false), self.obstacle_force(o, &ws.frames).1))
            .collect();
        Rod3dState {
            rotations: m.rot,
            attached,
            touching,
            iterations: m.iterations,
            residual: m.residual,
            stable: m.stable,
            solved_at: None,
            factor: None,
        }
    }

    /// After a fold: push along the softest mode to the lower side and minimise; repeat
    /// from saddles until a stable minimum is reached.
    fn snap(&self, cur: &Rod3dState, c: &PathPoint, ws: &mut Scratch) -> Result<Rod3dState> {
        let loads = Loads { b: c.0.b, psi: &c.0.psi, factor: c.1, extra: c.2.as_deref() };
        let mut rot = cur.rotations.clone();
        let mut pushes = 0;
        let mut trial = Vec::with_capacity(rot.len());
        for _ in 0..6 {
            if self.evaluate(&rot, &loads, ws, true).is_none() {
                break;
            }
            pushes += 1;
            let (_, v) = Self::softest_mode(ws);
            let vmax = v.iter().fold(0.0_f64, |m, x| m.max(x.abs())).max(1e-300);
            let mut best: Option<(f64, Rot)> = None;
            for eps in [0.05, 0.02, 0.005] {
                for sign in [1.0, -1.0] {
                    retract_all(&rot, &v, sign * eps / vmax, &mut trial);
                    if let Some(e) = self.evaluate(&trial, &loads, ws, false)
                        && best.as_ref().is_none_or(|(be, _)| e < *be)
                    {
                        best = Some((e, trial.clone()));
                    }
                }
                if best.is_some() {
                    break;
                }
            }
            let Some((_, start)) = best else { break };
            match self.snap_descent(&start, &loads, ws) {
                Ok(m) if m.stable => return Ok(self.state_from(m, cur, ws)),
                Ok(m) => rot = m.rot,
                Err(Error::NoConvergence { solver, residual, iterations, detail }) => {
                    let detail = format!("{detail}, in the descent of a snap after the branch ended at a fold");
                    return Err(Error::NoConvergence { solver, residual, iterations, detail });
                }
                Err(e) => return Err(e),
            }
        }
        Err(Error::NoConvergence {
            solver: "rod3d snap",
            residual: f64::INFINITY,
            iterations: pushes,
            detail: format!(
                "no stable state found after the fold: {pushes} push(es) along the softest mode ended at saddles or found no feasible side"
            ),
        })
    }

    /// A snap's descent: first with a stiffer barrier, then the true one (see the planar
    /// rod's `snap_descent`); the direct descent when that fails.
    fn snap_descent(
        &self,
        start: &[nalgebra::UnitQuaternion<f64>],
        loads: &Loads,
        ws: &mut Scratch,
    ) -> Result<Minimum> {
        // a descent that still lowers the energy may take the snap's budget, as in the plane
        let descend = |m: &Rod3dModel, from: &[nalgebra::UnitQuaternion<f64>], ws: &mut Scratch| {
            m.minimise_within(from, loads, ws, SNAP_DESCENT_ITERATIONS, None)
        };
        if !self.has_contact() {
            return descend(self, start, ws);
        }
        let mut stiff = self.clone();
        stiff.barrier.stiffness *= SNAP_BARRIER_FACTOR;
        match descend(&stiff, start, ws).and_then(|m| descend(self, &m.rot, ws)) {
            Ok(m) if m.stable => Ok(m),
            _ => descend(self, start, ws),
        }
    }

    /// Attach/detach and touch/release events between two states, at path parameter `at`.
    fn contact_events(&self, a: &Rod3dState, b: &Rod3dState, at: f64, ws: &mut Scratch, out: &mut Vec<Event3>) {
        let module_pairs: Vec<_> = self.pairs.iter().filter_map(|p| p.modules.map(|m| (p, m))).collect();
        for (i, (was, is)) in a.attached.iter().zip(&b.attached).enumerate() {
            if was == is {
                continue;
            }
            let (p, (ma, mb)) = module_pairs[i];
            self.layout.frames(&b.rotations, &mut ws.frames);
            let centre = |k: usize| self.layout.point(&ws.frames, k, 0.5 * self.layout.elements[k].length);
            let d = (centre(p.a.element) - centre(p.b.element)).norm() / crate::units::MM;
            out.push(Event3 {
                kind: if *is { Event3Kind::Attach } else { Event3Kind::Detach },
                at,
                tip_before: self.tip(&a.rotations),
                tip_after: self.tip(&b.rotations),
                module_distance_mm: Some(d),
                bodies: Some([self.module_name(ma), self.module_name(mb)]),
            });
        }
        for (o, (was, is)) in a.touching.iter().zip(&b.touching).enumerate() {
            if was != is {
                out.push(Event3 {
                    kind: if *is { Event3Kind::Touch } else { Event3Kind::Release },
                    at,
                    tip_before: self.tip(&a.rotations),
                    tip_after: self.tip(&b.rotations),
                    module_distance_mm: None,
                    bodies: Some([self.obstacles[o].0.name().to_string(), String::new()]),
                });
            }
        }
    }

    pub(crate) fn module_name(&self, m: usize) -> String {
        self.robot.modules().nth(m).map(|x| x.name.clone()).unwrap_or_default()
    }

    /// Bisects [s0, s1] for the first change of the contact flags.
    #[allow(clippy::too_many_arguments)]
    fn locate_contact_change(
        &self,
        path: &LoadPath,
        s0: f64,
        a: &Rod3dState,
        s1: f64,
        b: &Rod3dState,
        ws: &mut Scratch,
        out: &mut Vec<Event3>,
    ) {
        let (mut lo, mut hi) = (s0, s1);
        let mut before = a.clone();
        let mut after = b.clone();
        let same = |x: &Rod3dState, y: &Rod3dState| x.attached == y.attached && x.touching == y.touching;
        for _ in 0..12 {
            if hi - lo <= self.options.min_step {
                break;
            }
            let mid = 0.5 * (lo + hi);
            let Ok(m) = self.solve_at(&before.rotations, &path(mid), ws) else { break };
            let st = self.state_from(m, &before, ws);
            if same(&st, &before) {
                lo = mid;
                before = st;
            } else {
                hi = mid;
                after = st;
            }
        }
        self.contact_events(&before, &after, hi, ws, out);
        if !same(&after, b) {
            self.contact_events(&after, b, s1, ws, out);
        }
    }
}
