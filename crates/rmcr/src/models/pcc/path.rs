//! Following one PCC equilibrium along a path of controls (field, psi), with adaptive
//! steps: long where the branch is smooth, short near folds, and a recorded jump where the
//! branch ends (a snap).

use super::chain::Load;
use super::{PccModel, PccRoot};
use crate::Result;
use nalgebra::Vector2;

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

/// Smallest turn of any link (rad) at a jump that counts as a snap (2°).
pub const SNAP_ANGLE: f64 = 2.0 * std::f64::consts::PI / 180.0;

impl PccModel {
    /// Follows the equilibrium `start` (valid at `path(0)`) to `path(1)`, the path giving
    /// (in-plane field, psi, dead-moment factor).
    ///
    /// Each step is predicted by secant extrapolation and corrected by Newton. A step is
    /// accepted when Newton converges quickly, the state moved continuously (no silent
    /// branch switch) and stability was not lost; otherwise it is halved. Below the
    /// minimum step the branch has folded: the state jumps to the nearest stable root,
    /// and the jump is recorded.
    pub(crate) fn follow_load(
        &self,
        start: PccRoot,
        path: impl Fn(f64) -> (Vector2<f64>, Vec<f64>, f64),
    ) -> Result<PathResult> {
        let opts = self.options;
        let mut s = 0.0;
        let mut ds = opts.max_step;
        let mut cur = start;
        let mut prev: Option<(f64, f64)> = None; // (s, M0) of the previous accepted point
        let mut steps = 0;
        let mut jumps = Vec::new();
        while s < 1.0 {
            let s_new = (s + ds).min(1.0);
            let (b_new, psi_new, dead_new) = path(s_new);
            let l = Load { b: b_new, psi: &psi_new, dead: dead_new };
            let (b_old, psi_old, dead_old) = path(s);
            let scale =
                self.chain.load_scale(&l).max(self.chain.load_scale(&Load { b: b_old, psi: &psi_old, dead: dead_old }));
            let predicted = match prev {
                Some((sp, mp)) if s > sp => cur.base_moment + (cur.base_moment - mp) / (s - sp) * (s_new - s),
                _ => cur.base_moment,
            };
            let trial = self.newton_load(&l, predicted);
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
                let r = self.solve_near_load(&l, cur.base_moment)?;
                // A fold makes the state jump by a finite amount however small the step; a
                // supercritical bifurcation (stability handed to a new branch growing from the
                // old one) moves it by an amount that vanishes with the step. Only the first
                // is a snap: record it when some link turns by more than SNAP_ANGLE.
                let (_, a_old) = self.chain.moments_and_angles(cur.base_moment, &l);
                let (_, a_new) = self.chain.moments_and_angles(r.base_moment, &l);
                let turn = a_old.iter().zip(&a_new).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                if turn > SNAP_ANGLE {
                    jumps.push(Jump { s_before: s, before: cur, s_after: s_new, after: r });
                }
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
