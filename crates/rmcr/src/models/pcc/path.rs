//! The result of following one PCC equilibrium along a path of controls (field, psi), and
//! the jumps it met; the continuation itself is in `arclength`, the [`PathModel`](crate::models::PathModel)
//! interface in `path_model`.

use super::PccRoot;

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
