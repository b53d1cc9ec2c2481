//! Equilibrium models of the robot: the paper's PCC model ([`pcc`]), and the common
//! interface ([`PathModel`]) that path-following drivers (load ramps, scenarios) use.

mod equilibrium;
mod kind;
pub mod pcc;
pub mod rod;
pub mod rod3d;

pub use equilibrium::{Contact, EnergySplit, Equilibrium, Event, EventKind, ModuleState, SegmentState, TipPose};
pub use kind::{ModelKind, WithModel};

use crate::magnetics::FieldSource;
use crate::{Error, Result};
use nalgebra::Vector2;
use std::sync::Arc;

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

    /// The report of a state that a path has just ended at, `controls` being that path's
    /// end, for a frame of a simulation. A model may take the residual and the stability
    /// from the solve that produced the state instead of analysing it afresh, and leave out
    /// `min_eigenvalue`; it must fall back to [`report`](Self::report) for any other
    /// controls. Default: [`report`](Self::report).
    fn frame_report(&self, state: &Self::State, controls: &Controls) -> Equilibrium {
        self.report(state, controls)
    }

    /// Follows the equilibrium along `path`, whose points also carry a (generally
    /// non-uniform) field source acting on every magnet besides the controls' uniform field
    /// (coil currents or magnet positions varying along the path). Models that take
    /// uniform fields only refuse ([`Error::Invalid`] naming the model).
    fn follow_in(&self, state: &Self::State, path: &SourcePath) -> Result<(Self::State, Vec<Event>)> {
        let _ = (state, path);
        Err(uniform_only(self.name()))
    }

    /// The report of a state at `controls` with `source` acting besides the uniform field.
    fn report_in(&self, state: &Self::State, controls: &Controls, source: &dyn FieldSource) -> Result<Equilibrium> {
        let _ = (state, controls, source);
        Err(uniform_only(self.name()))
    }
}

/// A path of controls with a field source at every point (see [`PathModel::follow_in`]).
pub type SourcePath<'a> = dyn Fn(f64) -> (Controls, Arc<dyn FieldSource>) + 'a;

fn uniform_only(model: &str) -> Error {
    Error::Invalid {
        message: format!(
            "the {model} model takes uniform fields only and cannot follow a non-uniform source (coils, magnets); use the rod model"
        ),
    }
}
