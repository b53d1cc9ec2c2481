//! Following one PCC equilibrium along a path of controls (field, psi), with adaptive
//! steps: long where the branch is smooth, short near folds, and a recorded jump where the
//! branch ends (a snap).

use super::{PccModel, PccRoot};
use crate::Result;
use crate::models::{Controls, Event, EventKind, PathModel};

/// The end of a followed path.
#[derive(Debug, Clone, PartialEq)]
pub struct PathResult {
    /// The final root.
    pub end: PccRoot,
    /// Accepted continuation steps.
    pub steps: usize,
    /// Where the branch folded and the state jumped to another.
    pub jumps: Vec<Jump>,
}

/// A jump between branches at a fold.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jump {
    /// Last path parameter on the old branch.
    pub s_before: f64,
    /// The state there.
    pub before: PccRoot,
    /// Path parameter of the new state.
    pub s_after: f64,
    /// The new state.
    pub after: PccRoot,
}

impl PccModel {
    /// Follows the equilibrium `start` (valid at `path(0)`) to `path(1)`.
    ///
    /// Each step is predicted by secant extrapolation and corrected by Newton. A step is
    /// accepted when Newton converges quickly, the state moved continuously (no silent
    /// branch switch) and stability was not lost; otherwise it is halved. Below the
    /// minimum step the branch has folded: the state jumps to the nearest stable root,
    /// and the jump is recorded.
    pub fn follow(&self, start: PccRoot, path: impl Fn(f64) -> Controls) -> Result<PathResult> {
        let opts = self.options;
        let mut s = 0.0;
        let mut ds = opts.max_step;
        let mut cur = start;
        let mut prev: Option<(f64, f64)> = None; // (s, M0) of the previous accepted point
        let mut steps = 0;
        let mut jumps = Vec::new();
        while s < 1.0 {
            let s_new = (s + ds).min(1.0);
            let c = path(s_new);
            let scale = self.chain.load_scale(&c.b).max(self.chain.load_scale(&path(s).b));
            let predicted = match prev {
                Some((sp, mp)) if s > sp => cur.base_moment + (cur.base_moment - mp) / (s - sp) * (s_new - s),
                _ => cur.base_moment,
            };
            let trial = self.newton(&c.b, &c.psi, predicted);
            let ok = match &trial {
                Ok(r) => {
                    let continuous = (r.base_moment - predicted).abs() <= 0.05 * scale.max(1e-300)
                        || (r.base_moment - cur.base_moment).abs() <= 0.05 * scale.max(1e-300);
                    r.iterations <= 12 && continuous && (r.stable || !cur.stable)
                }
                Err(_) => false,
            };
            if ok {
                let r = trial.expect("checked above");
                prev = Some((s, cur.base_moment));
                cur = r;
                s = s_new;
                steps += 1;
                if r.iterations <= 4 {
                    ds = (ds * 2.0).min(opts.max_step);
                }
            } else if ds > opts.min_step {
                ds *= 0.5;
            } else {
                // Fold: no small step stays on the branch. Jump to the nearest stable root.
                let r = self.solve_near(&c.b, &c.psi, cur.base_moment)?;
                jumps.push(Jump { s_before: s, before: cur, s_after: s_new, after: r });
                prev = None;
                cur = r;
                s = s_new;
                steps += 1;
                ds = opts.min_step * 16.0;
            }
        }
        Ok(PathResult { end: cur, steps, jumps })
    }
}

impl PathModel for PccModel {
    type State = PccRoot;

    fn name(&self) -> &'static str {
        "pcc"
    }

    fn straight(&self) -> PccRoot {
        PccRoot { base_moment: 0.0, iterations: 0, residual: 0.0, stable: true }
    }

    fn follow(&self, state: &PccRoot, path: &dyn Fn(f64) -> Controls) -> Result<(PccRoot, Vec<Event>)> {
        let result = PccModel::follow(self, *state, path)?;
        let events = result
            .jumps
            .iter()
            .map(|j| {
                let (cb, ca) = (path(j.s_before), path(j.s_after));
                Event {
                    kind: EventKind::Snap,
                    at: j.s_after,
                    tip_before: self.equilibrium(&j.before, &cb.b, &cb.psi).tip,
                    tip_after: self.equilibrium(&j.after, &ca.b, &ca.psi).tip,
                    module_distance_mm: None,
                    modules: None,
                }
            })
            .collect();
        Ok((result.end, events))
    }

    fn report(&self, state: &PccRoot, controls: &Controls) -> crate::models::Equilibrium {
        self.equilibrium(state, &controls.b, &controls.psi)
    }
}
