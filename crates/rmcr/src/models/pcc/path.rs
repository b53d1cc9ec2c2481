//! The result of following one PCC equilibrium along a path of controls (field, psi), and
//! the [`PathModel`] interface; the continuation itself is in `arclength`.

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

/// Smallest turn of any link (rad) at a jump that counts as a snap (2°).
pub const SNAP_ANGLE: f64 = 2.0 * std::f64::consts::PI / 180.0;

impl PccModel {
    /// Follows the equilibrium `start` (valid at `path(0)`) to `path(1)` by pseudo-arclength
    /// continuation (see `docs/pcc-model.md`), with every jump between branches the path
    /// met. [`PathModel::follow`] is this with the jumps turned into events.
    pub fn follow_branch(&self, start: PccRoot, path: impl Fn(f64) -> Controls) -> Result<PathResult> {
        self.follow_load(start, |s| {
            let c = path(s);
            (c.b, c.psi, 1.0)
        })
    }
}

impl PathModel for PccModel {
    type State = PccRoot;

    fn name(&self) -> &'static str {
        "pcc"
    }

    fn straight(&self) -> PccRoot {
        PccRoot::STRAIGHT
    }

    fn follow(&self, state: &PccRoot, path: &dyn Fn(f64) -> Controls) -> Result<(PccRoot, Vec<Event>)> {
        let result = self.follow_branch(*state, path)?;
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
