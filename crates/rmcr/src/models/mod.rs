//! Equilibrium models of the robot and the one way to drive them.
//!
//! - [`Model`] picks a model by [`ModelKind`] (`pcc`: the paper's piecewise constant
//!   curvature model, [`pcc`]; `rod`: the discretised Kirchhoff rod, [`rod`]) with
//!   [`ModelOptions`]; every model implements [`PathModel`];
//! - [`Controls`] say what the robot is asked to do (uniform field, psi, load factor);
//! - [`solve`] / [`ramp_from_straight`] give the equilibrium reached from the straight
//!   robot, [`Follower`] follows one warm-started as the controls change;
//! - [`PathModel::magnets`], [`PathModel::field_at_magnet`] and [`PathModel::magnet_torque`]
//!   answer in SI what the [`Equilibrium`] report (file units, output only) shows.
//!
//! ```
//! use rmcr::prelude::*;
//!
//! let robot = Robot::builtin("paper-rmcr")?;
//! let model = Model::new(ModelKind::Pcc, &robot, &ModelOptions::default())?;
//! let eq = rmcr::models::solve(&model, &Controls::new(&robot).field_mt_deg(4.0, 90.0).psi_deg("MRM-1", -90.0)?)?;
//! assert!(eq.converged && eq.stable);
//! # Ok::<(), rmcr::Error>(())
//! ```

mod controls;
mod equilibrium;
mod follower;
mod kind;
mod model;
pub mod pcc;
mod ramp;
pub mod rod;
pub mod rod3d;

pub use controls::Controls;
pub use equilibrium::{Contact, EnergySplit, Equilibrium, Event, EventKind, ModuleState, SegmentState, TipPose};
pub use follower::{FollowEvent, Follower, FollowerState, Increment, Step};
pub use kind::ModelKind;
pub use model::{Model, ModelOptions, ModelState};
pub use ramp::{Resolution, Setpoint, ramp_fraction, ramp_from_straight, solve};
pub use rod::InteractionModel;

/// What a frame report ([`PathModel::frame_report`]) computes beyond the tip, the module
/// poses, the segments' curvatures and the contacts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameDetail {
    /// The centreline (`centerline_mm`); without it the report's centreline is empty.
    pub centerline: bool,
}

impl FrameDetail {
    /// Everything a report carries.
    pub const FULL: FrameDetail = FrameDetail { centerline: true };
    /// No centreline: what a frame needs when nothing draws the shape.
    pub const LEAN: FrameDetail = FrameDetail { centerline: false };
}

pub(crate) use controls::{PlanarPath, planar_field};

use crate::magnetics::FieldSource;
use crate::robot::Robot;
use crate::{Error, Result};
use nalgebra::Vector3;
use std::sync::Arc;

/// A module's magnet in an equilibrium, in SI.
#[derive(Debug, Clone, PartialEq)]
pub struct MagnetPose {
    /// Module name.
    pub name: String,
    /// Magnet centre (the module's centre), m.
    pub position: Vector3<f64>,
    /// Unit vector along the module's axis, toward the tip.
    pub axis: Vector3<f64>,
    /// Magnetic moment, A·m²: |m| along the axis turned by psi.
    pub moment: Vector3<f64>,
}

/// A quasi-static model whose equilibrium can be followed along a path of controls.
///
/// `path(s)` for s ∈ [0, 1] gives the controls; the model starts from `state`, an
/// equilibrium at `path(0)`, and returns the equilibrium reached at `path(1)` with the
/// events (snaps, attach, detach) met on the way, their `at` being the path parameter.
/// A model takes each path as one continuation with adaptive steps; drivers cut long paths
/// into increments first ([`Setpoint::increments`], [`ramp_from_straight`], [`Follower`]).
pub trait PathModel {
    /// Everything needed to warm-start the next solve.
    type State: Clone + Send + Sync;

    /// Model name as reported (`pcc`, `rod`).
    fn name(&self) -> &'static str;

    /// The robot the model was built for.
    fn robot(&self) -> &Robot;

    /// The unloaded straight robot.
    fn straight(&self) -> Self::State;

    /// Follows the equilibrium along `path`.
    fn follow(&self, state: &Self::State, path: &dyn Fn(f64) -> Controls) -> Result<(Self::State, Vec<Event>)>;

    /// The report of a state at `controls` (file units: mm, degrees; output only).
    fn report(&self, state: &Self::State, controls: &Controls) -> Result<Equilibrium>;

    /// The report of a state that a path has just ended at, `controls` being that path's
    /// end, for a frame of a simulation. A model may take the residual and the stability
    /// from the solve that produced the state instead of analysing it afresh, and leave out
    /// `min_eigenvalue`; it must fall back to [`report`](Self::report) for any other
    /// controls. With `detail.centerline` false the centreline may be left out (empty), for
    /// outputs that do not draw the shape. Default: [`report`](Self::report), its
    /// centreline dropped when not asked for.
    fn frame_report(&self, state: &Self::State, controls: &Controls, detail: FrameDetail) -> Result<Equilibrium> {
        let mut eq = self.report(state, controls)?;
        if !detail.centerline {
            eq.centerline_mm = Vec::new();
        }
        Ok(eq)
    }

    /// The report of a frame of a simulation ([`frame_report`](Self::frame_report), or
    /// [`report_in`](Self::report_in) with `source`) and, for a model in 3D, the frame's 3D
    /// block ([`rod3d::Frame3`]), from one analysis of the state. Default: the planar
    /// report and no 3D block.
    fn frame_reports(
        &self,
        state: &Self::State,
        controls: &Controls,
        detail: FrameDetail,
        source: Option<&dyn FieldSource>,
    ) -> Result<(Equilibrium, Option<rod3d::Frame3>)> {
        planar_frame_reports(self, state, controls, detail, source)
    }

    /// Every module's magnet at `state` and `controls`, base to tip, in SI.
    fn magnets(&self, state: &Self::State, controls: &Controls) -> Result<Vec<MagnetPose>>;

    /// The field at the centre of module `module`'s magnet (index base to tip), T: the
    /// applied field plus the model's background source plus the other modules' fields as
    /// the model represents them (point dipoles, or the exact rings), the latter two scaled
    /// by the load factor. Models without magnet–magnet interaction give the applied field.
    fn field_at_magnet(&self, state: &Self::State, controls: &Controls, module: usize) -> Result<Vector3<f64>>;

    /// The torque on module `module`'s magnet about its centre, N·m, as the model computes
    /// it: with the shape of `state` held, a change of the module's psi in `controls` turns
    /// the magnet alone, and for planar models τ_z = −∂E/∂ψ. Default: m × B with B from
    /// [`field_at_magnet`](Self::field_at_magnet) (paper eq. 1), exact for point dipoles;
    /// models of finite magnets override it.
    fn magnet_torque(&self, state: &Self::State, controls: &Controls, module: usize) -> Result<Vector3<f64>> {
        let magnets = self.magnets(state, controls)?;
        let m = magnets.get(module).ok_or_else(|| no_module(module, magnets.len()))?;
        Ok(crate::magnetics::torque(&m.moment, &self.field_at_magnet(state, controls, module)?))
    }

    /// Follows the equilibrium along `path`, whose points also carry a (generally
    /// non-uniform) field source acting on every magnet besides the controls' uniform field
    /// (coil currents or magnet positions varying along the path), scaled by the controls'
    /// load factor like every load but the uniform field. Models that take uniform fields
    /// only refuse ([`Error::Invalid`] naming the model).
    fn follow_in(&self, state: &Self::State, path: &SourcePath) -> Result<(Self::State, Vec<Event>)> {
        let _ = (state, path);
        Err(uniform_only(self.name()))
    }

    /// The fold of the equilibrium curve that a snap on the straight path `from` → `to` fell
    /// from, `state` the equilibrium at `from` ([`crate::branches::snap_fold`]); `None` for
    /// a model without branches, a path of more than one control, or no fold. Default: `None`.
    fn snap_fold(&self, state: &Self::State, from: &Controls, to: &Controls) -> Option<crate::branches::SnapFold> {
        let _ = (state, from, to);
        None
    }

    /// The report of a state at `controls` with `source` acting besides the uniform field.
    fn report_in(&self, state: &Self::State, controls: &Controls, source: &dyn FieldSource) -> Result<Equilibrium> {
        let _ = (state, controls, source);
        Err(uniform_only(self.name()))
    }
}

/// [`PathModel::frame_reports`] of a planar model: its frame report, no 3D block.
pub(crate) fn planar_frame_reports<M: PathModel + ?Sized>(
    model: &M,
    state: &M::State,
    controls: &Controls,
    detail: FrameDetail,
    source: Option<&dyn FieldSource>,
) -> Result<(Equilibrium, Option<rod3d::Frame3>)> {
    let eq = match source {
        Some(src) => {
            let mut eq = model.report_in(state, controls, src)?;
            if !detail.centerline {
                eq.centerline_mm = Vec::new();
            }
            eq
        }
        None => model.frame_report(state, controls, detail)?,
    };
    Ok((eq, None))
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

/// The error for a module index beyond the robot's modules.
pub(crate) fn no_module(index: usize, modules: usize) -> Error {
    Error::out_of_range("module index", index as f64, format!("0 ≤ index < {modules} (modules base to tip)"))
}
