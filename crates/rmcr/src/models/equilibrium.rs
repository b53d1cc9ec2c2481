//! The equilibrium report every model returns (MODEL.md §6), in file units.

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
    /// Smallest eigenvalue of the energy Hessian in angle coordinates, N·mm per rad².
    pub min_eigenvalue: f64,
    /// Tip pose.
    pub tip: TipPose,
    /// Modules, base to tip.
    pub modules: Vec<ModuleState>,
    /// Flexible segments, base to tip.
    pub segments: Vec<SegmentState>,
    /// Polyline of the centreline from base to tip, mm.
    pub centerline_mm: Vec<[f64; 2]>,
}
