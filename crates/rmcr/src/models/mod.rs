//! Equilibrium models of the robot: the paper's PCC model ([`pcc`]), and the common
//! interface ([`PathModel`]) that path-following drivers (load ramps, scenarios) use.

mod equilibrium;
mod kind;
pub mod pcc;
pub mod rod;

pub use equilibrium::{Contact, EnergySplit, Equilibrium, Event, EventKind, ModuleState, SegmentState, TipPose};
pub use kind::{ModelKind, WithModel};

use crate::Result;
use nalgebra::Vector2;

/// The controls of a robot in a uniform field: the field and every module's psi.
#[derive(Debug, Clone, PartialEq)]
pub struct Controls {
    /// In-plane uniform field, T.
    pub b: Vector2<f64>,
    /// Body-frame psi per module (base to tip), rad.
    pub psi: Vec<f64>,
}

/// A quasi-static model whose equilibrium can be followed along a path of controls.
///
/// `path(s)` for s ∈ [0, 1] gives the controls; the model starts from `state`, an
/// equilibrium at `path(0)`, and returns the equilibrium reached at `path(1)` with the
/// events (snaps, attach, detach) met on the way, their `at` being the path parameter.
pub trait PathModel {
    /// Everything needed to warm-start the next solve.
    type State: Clone + Send + Sync;

    /// Model name as reported (`pcc`, `rod`).
    fn name(&self) -> &'static str;

    /// The unloaded straight robot.
    fn straight(&self) -> Self::State;

    /// Follows the equilibrium along `path`.
    fn follow(&self, state: &Self::State, path: &dyn Fn(f64) -> Controls) -> Result<(Self::State, Vec<Event>)>;

    /// The report of a state at `controls`.
    fn report(&self, state: &Self::State, controls: &Controls) -> Equilibrium;
}
