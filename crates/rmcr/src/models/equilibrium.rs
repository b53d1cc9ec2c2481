//! The equilibrium report every model returns, in file units (mm, degrees, mJ): output only —
//! programs query the model in SI instead ([`PathModel::magnets`](super::PathModel::magnets)).
//! docs/json.md lists its fields as `rmcr solve --json` prints them.

use serde::{Deserialize, Serialize};

/// Pose of the free tip.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TipPose {
    /// Tip position in mm.
    pub position_mm: [f64; 2],
    /// Tip tangent angle in degrees CCW from +x, unwrapped from the base angle.
    pub angle_deg: f64,
}

/// One module in an equilibrium.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModuleState {
    /// Module name.
    pub name: String,
    /// Centre (and magnet position) in mm.
    pub center_mm: [f64; 2],
    /// Global angle of the module's axis (toward the tip), degrees.
    pub axis_angle_deg: f64,
    /// Global direction of the module's moment, axis angle + psi, degrees.
    pub moment_angle_deg: f64,
}

/// One flexible segment in an equilibrium.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SegmentState {
    /// Segment name.
    pub name: String,
    /// Mean curvature (exact for `pcc`) in 1/mm, CCW positive.
    pub curvature_per_mm: f64,
}

/// An equilibrium shape of the robot and how it was found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Equilibrium {
    /// Which model produced it (`pcc`, `rod`).
    pub model: String,
    /// Whether the solver met its tolerance.
    pub converged: bool,
    /// Whether the second variation of the total energy is positive definite.
    pub stable: bool,
    /// Newton iterations of the final solve.
    pub iterations: usize,
    /// Final residual, relative to the load scale (dimensionless).
    pub residual: f64,
    /// Smallest eigenvalue of the energy Hessian in angle coordinates, N·mm per rad²; `None`
    /// in the light reports of simulation frames (see [`PathModel::frame_report`]), whose
    /// stability comes from the solve's Cholesky factorisation.
    ///
    /// [`PathModel::frame_report`]: crate::models::PathModel::frame_report
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_eigenvalue: Option<f64>,
    /// Tip pose.
    pub tip: TipPose,
    /// Modules, base to tip.
    pub modules: Vec<ModuleState>,
    /// Flexible segments, base to tip.
    pub segments: Vec<SegmentState>,
    /// Polyline of the centreline from base to tip, mm.
    pub centerline_mm: Vec<[f64; 2]>,
    /// Active contacts (models with contact only).
    /// (Always present in JSON, empty when there is none.)
    #[serde(default)]
    pub contacts: Vec<Contact>,
    /// Energy split by term (models that compute it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub energy_mj: Option<EnergySplit>,
    /// Events met on the path that produced this state.
    /// (Always present in JSON, empty when there is none.)
    #[serde(default)]
    pub events: Vec<Event>,
}

/// A contact between two bodies (module capsules, or a capsule and the rod).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Contact {
    /// First body (a module name).
    pub a: String,
    /// Second body (a module name, or a segment name for capsule–rod contact).
    pub b: String,
    /// Surface gap, mm (≥ 0; contact is active within the barrier's reach).
    pub gap_mm: f64,
    /// Normal force, mN.
    pub normal_force_mn: f64,
}

/// Total potential energy split by term, mJ.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct EnergySplit {
    /// Bending.
    pub elastic: f64,
    /// Magnets (and magnetised segments) in the applied field, −m·B.
    pub field: f64,
    /// Magnet–magnet interaction.
    pub interaction: f64,
    /// Gravity.
    pub gravity: f64,
    /// Dead loads.
    pub loads: f64,
    /// Contact barrier.
    pub contact: f64,
}

/// What happened at a jump of the quasi-static path.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EventKind {
    /// The state jumped to another branch after a fold.
    Snap,
    /// A module–module contact appeared.
    Attach,
    /// A module–module contact disappeared.
    Detach,
}

/// An event on a followed path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// Kind of event.
    pub kind: EventKind,
    /// Path parameter in [0, 1] at which it happened (callers map it to a control value).
    pub at: f64,
    /// Tip pose just before.
    pub tip_before: TipPose,
    /// Tip pose just after.
    pub tip_after: TipPose,
    /// Centre distance of the modules involved (attach/detach), mm.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub module_distance_mm: Option<f64>,
    /// The modules involved (attach/detach).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub modules: Option<[String; 2]>,
}
