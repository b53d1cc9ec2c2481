//! The `rod3d` model: the robot in 3D as an inextensible, unshearable Kirchhoff rod with
//! bending about both axes and torsion, carrying the rigid modules at their true length,
//! clamped at the base in position and full orientation, loaded by magnet torques and
//! forces from any field source, magnetised segments, dipole–dipole interaction, gravity and
//! dead loads, and kept free of interpenetration (bodies, the rod itself, obstacles) by the
//! IPC barrier. Equilibria are minima of the total potential energy found by Newton's method
//! on SO(3)ⁿ with the exact Hessian; paths of controls are followed quasi-statically with
//! snap, attach/detach and touch/release events. See `docs/rod3d.md`.
//!
//! ```
//! use rmcr::prelude::*;
//! use rmcr::models::rod3d::{Controls3, Rod3dModel, Rod3dOptions};
//! use nalgebra::Vector3;
//!
//! // The paper's robot under a 4 mT field out of its plane (along +z).
//! let model = Rod3dModel::new(&Robot::builtin("paper-rmcr")?, Rod3dOptions::default())?;
//! let c = Controls3 { b: Vector3::new(0.0, 0.0, 4e-3), psi: vec![0.0, 0.0] };
//! let (state, _events) = model.follow3(&model.straight(), &|s| Controls3 { b: c.b * s, psi: c.psi.clone() })?;
//! let eq = model.report3(&state, &c)?;
//! assert!(eq.converged && eq.stable && eq.tip.position_mm[2] > 1.0);
//! # Ok::<(), rmcr::Error>(())
//! ```

mod chain_rule;
mod contact;
mod continuation;
mod energy;
mod geometry;
mod layout;
mod newton;
mod report;
mod rotation;
#[cfg(test)]
mod tests;
#[cfg(test)]
mod tests_derivatives;
pub mod vessel;

pub use contact::Obstacle;
pub use continuation::{Event3, Event3Kind};
pub use layout::Spatial;
pub use report::{Frame3, ModuleState3, ObstacleContact, Rod3dEquilibrium, SegmentState3, TipPose3};

use crate::magnetics::{FieldSource, MAX_FIELD_T};
use crate::robot::{LoadPoint, Robot};
use crate::units::MM;
use crate::{Error, Result};
use chain_rule::Scratch;
use contact::Pair;
use layout::Layout;
use nalgebra::{UnitQuaternion, Vector3};
use std::sync::Arc;

/// The controls of a robot in 3D: a uniform field and every module's psi.
#[derive(Debug, Clone, PartialEq)]
pub struct Controls3 {
    /// Uniform field, T.
    pub b: Vector3<f64>,
    /// Psi per module (base to tip), rad: the magnet's turn about its reprogramming axis.
    pub psi: Vec<f64>,
}

/// A dead load in 3D, in the global frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Load3 {
    /// Point of application.
    pub at: LoadPoint,
    /// Force, N.
    pub force: Vector3<f64>,
    /// Moment, N·m (a potential −M·φ in the element's rotation vector φ from the straight
    /// robot: exact for rotations about a fixed axis, see docs/rod3d.md).
    pub moment: Vector3<f64>,
}

/// Settings of the rod3d model, validated when set.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rod3dOptions {
    elements_per_mm: f64,
    gravity: Option<Vector3<f64>>,
    interaction: bool,
    contact: bool,
    self_contact: bool,
    tolerance: f64,
    max_iterations: usize,
    barrier_reach: f64,
    barrier_stiffness: f64,
    max_newton_step: f64,
    max_step: f64,
    min_step: f64,
    max_angle_change: f64,
}

impl Default for Rod3dOptions {
    /// As the planar rod: 1 element/mm, gravity off, interaction and contact on (with
    /// rod–rod self-contact), tolerance 1e-9, barrier reach 0.1 mm and stiffness 1 N/m.
    fn default() -> Self {
        Rod3dOptions {
            elements_per_mm: 1.0,
            gravity: None,
            interaction: true,
            contact: true,
            self_contact: true,
            tolerance: 1e-9,
            max_iterations: 200,
            barrier_reach: 0.1 * MM,
            barrier_stiffness: 1.0,
            max_newton_step: 0.5,
            max_step: 1.0,
            min_step: 1e-6,
            max_angle_change: 0.1,
        }
    }
}

impl Rod3dOptions {
    /// Elements per millimetre of flexible segment (0.05–50; at least two per segment).
    pub fn with_elements_per_mm(mut self, n: f64) -> Result<Self> {
        if !(n.is_finite() && (0.05..=50.0).contains(&n)) {
            return Err(Error::out_of_range("rod3d elements per mm", n, "0.05 ≤ n ≤ 50"));
        }
        self.elements_per_mm = n;
        Ok(self)
    }

    /// Gravity along `direction` (normalised; g = 9.80665 m/s²), or off.
    pub fn with_gravity(mut self, direction: Option<[f64; 3]>) -> Result<Self> {
        self.gravity = match direction {
            None => None,
            Some(d) => {
                let v = Vector3::from(d);
                let n = v.norm();
                if !(n.is_finite() && n > 0.0) {
                    return Err(Error::out_of_range("gravity direction length", n, "a finite non-zero vector"));
                }
                Some(v / n)
            }
        };
        Ok(self)
    }

    /// Magnet–magnet interaction (point dipoles) on or off.
    pub fn with_interaction(mut self, on: bool) -> Self {
        self.interaction = on;
        self
    }

    /// Contact between bodies on or off (obstacles always take part).
    pub fn with_contact(mut self, on: bool) -> Self {
        self.contact = on;
        self
    }

    /// Rod–rod self-contact on or off (with contact on).
    pub fn with_self_contact(mut self, on: bool) -> Self {
        self.self_contact = on;
        self
    }

    /// Convergence tolerance on ‖∇E‖∞ relative to the load scale (0 < tol ≤ 1e-4).
    pub fn with_tolerance(mut self, tolerance: f64) -> Result<Self> {
        if !(tolerance > 0.0 && tolerance <= 1e-4) {
            return Err(Error::out_of_range("rod3d tolerance", tolerance, "0 < tolerance ≤ 1e-4"));
        }
        self.tolerance = tolerance;
        Ok(self)
    }

    /// Contact barrier: reach ĝ in mm (0.001–1) and stiffness κ in N/m (> 0).
    pub fn with_barrier(mut self, reach_mm: f64, stiffness_n_per_m: f64) -> Result<Self> {
        if !(reach_mm.is_finite() && (0.001..=1.0).contains(&reach_mm)) {
            return Err(Error::out_of_range("barrier reach (mm)", reach_mm, "0.001 ≤ reach ≤ 1"));
        }
        if !(stiffness_n_per_m.is_finite() && stiffness_n_per_m > 0.0) {
            return Err(Error::out_of_range("barrier stiffness (N/m)", stiffness_n_per_m, "> 0"));
        }
        self.barrier_reach = reach_mm * MM;
        self.barrier_stiffness = stiffness_n_per_m;
        Ok(self)
    }

    /// Largest and smallest continuation step as fractions of a path (0 < min < max ≤ 1).
    pub fn with_steps(mut self, max_step: f64, min_step: f64) -> Result<Self> {
        if !(max_step > 0.0 && max_step <= 1.0) {
            return Err(Error::out_of_range("rod3d max continuation step", max_step, "0 < step ≤ 1"));
        }
        if !(min_step > 0.0 && min_step < max_step) {
            return Err(Error::out_of_range("rod3d min continuation step", min_step, "0 < min < max step"));
        }
        self.max_step = max_step;
        self.min_step = min_step;
        Ok(self)
    }

    /// Relative convergence tolerance.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }
}

/// A dead load located on the discretisation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PlacedLoad {
    element: usize,
    offset: f64,
    force: Vector3<f64>,
    moment: Vector3<f64>,
}

/// An equilibrium of the rod3d model (warm start for the next solve). It serialises without
/// its caches (the controls it was last solved at and its Hessian's factor), its frames as
/// unit quaternions [w, x, y, z]: a state read back solves the first point of its next path
/// again.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Rod3dState {
    /// Frame of every free body (element or rigid group), base to tip.
    #[serde(with = "quaternions_serde")]
    pub rotations: Vec<UnitQuaternion<f64>>,
    /// Per module–module pair: attached (hysteresis as in the planar rod).
    pub attached: Vec<bool>,
    /// Per obstacle: touched (within half the barrier reach; released beyond the reach).
    pub touching: Vec<bool>,
    /// Newton iterations of the last solve.
    pub iterations: usize,
    /// Relative residual of the last solve.
    pub residual: f64,
    /// Whether the Hessian (on the tangent space of SO(3)ⁿ) was positive definite.
    pub stable: bool,
    #[serde(skip)]
    pub(crate) solved_at: Option<(Controls3, f64)>,
    #[serde(skip)]
    pub(crate) factor: Option<Arc<Vec<f64>>>,
}

/// Frames as [w, x, y, z]; read back normalised (a quaternion of zero or non-finite length
/// is refused).
mod quaternions_serde {
    use nalgebra::{Quaternion, UnitQuaternion};
    use serde::{Deserialize, Deserializer, Serializer, de::Error as _};

    pub fn serialize<S: Serializer>(q: &[UnitQuaternion<f64>], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(q.iter().map(|q| [q.w, q.i, q.j, q.k]))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<UnitQuaternion<f64>>, D::Error> {
        let raw = Vec::<[f64; 4]>::deserialize(d)?;
        raw.into_iter()
            .enumerate()
            .map(|(k, [w, x, y, z])| {
                let q = Quaternion::new(w, x, y, z);
                let n = q.norm();
                if n.is_finite() && n > 0.0 {
                    Ok(UnitQuaternion::from_quaternion(q))
                } else {
                    Err(D::Error::custom(format!("rotation {k} is not a quaternion of finite non-zero length")))
                }
            })
            .collect()
    }
}

/// A point checked against an obstacle: element, offset along it (m), capsule radius (m).
pub(crate) type Sample = (usize, f64, f64);

/// The rod3d model of one robot.
#[derive(Debug, Clone)]
pub struct Rod3dModel {
    robot: Robot,
    layout: Layout,
    options: Rod3dOptions,
    background: Option<Arc<dyn FieldSource>>,
    pairs: Vec<Pair>,
    /// Obstacles with their sample points (element, offset, radius).
    obstacles: Vec<(Obstacle, Vec<Sample>)>,
    barrier: crate::models::rod::contact::Barrier,
    dead_loads: Vec<PlacedLoad>,
    thinnest_radius: f64,
}

impl Rod3dModel {
    /// Discretises `robot`, placed in 3D as its description says ([`Spatial::from_robot`]).
    pub fn new(robot: &Robot, options: Rod3dOptions) -> Result<Self> {
        Self::with_spatial(robot, &Spatial::from_robot(robot), options)
    }

    /// Discretises `robot` with its 3D placement `spatial`.
    pub fn with_spatial(robot: &Robot, spatial: &Spatial, options: Rod3dOptions) -> Result<Self> {
        let layout = Layout::new(robot, spatial, options.elements_per_mm)?;
        let pairs = if options.contact { contact::pairs(&layout, options.self_contact) } else { Vec::new() };
        let mut model = Rod3dModel {
            robot: robot.clone(),
            barrier: contact::barrier(options.barrier_reach, options.barrier_stiffness),
            layout,
            options,
            background: None,
            pairs,
            obstacles: Vec::new(),
            dead_loads: Vec::new(),
            thinnest_radius: f64::INFINITY,
        };
        let planar: Vec<Load3> = robot
            .loads
            .iter()
            .map(|l| Load3 {
                at: l.at,
                force: Vector3::new(l.force.x, l.force.y, 0.0),
                moment: Vector3::new(0.0, 0.0, l.moment),
            })
            .collect();
        model = model.with_loads(&planar)?;
        model.update_thinnest();
        Ok(model)
    }

    fn update_thinnest(&mut self) {
        let from_pairs = self.pairs.iter().map(|p| p.a.radius.min(p.b.radius));
        let from_obstacles = self.obstacles.iter().flat_map(|(_, s)| s.iter().map(|x| x.2));
        self.thinnest_radius = from_pairs.chain(from_obstacles).fold(f64::INFINITY, f64::min);
    }

    /// Adds 3D dead loads (besides the robot file's planar ones).
    pub fn with_loads(mut self, loads: &[Load3]) -> Result<Self> {
        for l in loads {
            let s = match l.at {
                LoadPoint::Tip => self.layout.length,
                LoadPoint::ArcLength(s) => s,
            };
            if !(s >= 0.0 && s <= self.layout.length * (1.0 + 1e-12)) {
                return Err(Error::out_of_range(
                    "dead load arc length (m)",
                    s,
                    format!("0 ≤ s ≤ {}", self.layout.length),
                ));
            }
            if !(l.force.iter().chain(l.moment.iter()).all(|x| x.is_finite())) {
                return Err(Error::Invalid { message: "a dead load's force or moment is not finite".into() });
            }
            let (element, offset) = self.layout.locate(s);
            self.dead_loads.push(PlacedLoad { element, offset, force: l.force, moment: l.moment });
        }
        Ok(self)
    }

    /// Adds fixed obstacles; the straight robot must not touch them.
    pub fn with_obstacles(mut self, obstacles: Vec<Obstacle>) -> Result<Self> {
        for o in obstacles {
            let o = o.validated()?;
            let samples = contact::obstacle_samples(&self.layout, &o);
            self.obstacles.push((o, samples));
        }
        self.update_thinnest();
        let mut f = layout::Frames::default();
        self.layout.frames(&self.layout.straight(), &mut f);
        for o in 0..self.obstacles.len() {
            let (_, gap) = self.obstacle_force(o, &f);
            if !(gap > 0.0) {
                return Err(Error::Invalid {
                    message: format!(
                        "the straight robot already touches or enters obstacle '{}' (gap {:.4} mm); place it clear of the robot",
                        self.obstacles[o].0.name(),
                        gap / MM
                    ),
                });
            }
        }
        Ok(self)
    }

    /// Adds a non-uniform background source acting on every magnet.
    pub fn with_background(mut self, source: Arc<dyn FieldSource>) -> Self {
        self.background = Some(source);
        self
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// Number of unknowns (three per free body).
    pub fn unknowns(&self) -> usize {
        self.layout.n_dof()
    }

    /// The robot's own psi values (rad), base to tip.
    pub fn robot_psi(&self) -> Vec<f64> {
        self.robot.modules().map(|m| m.psi).collect()
    }

    /// The unloaded straight robot.
    pub fn straight(&self) -> Rod3dState {
        Rod3dState {
            rotations: self.layout.straight(),
            attached: vec![false; self.pairs.iter().filter(|p| p.modules.is_some()).count()],
            touching: vec![false; self.obstacles.len()],
            iterations: 0,
            residual: 0.0,
            stable: true,
            solved_at: None,
            factor: None,
        }
    }

    pub(crate) fn check_controls(&self, c: &Controls3) -> Result<()> {
        if c.psi.len() != self.layout.modules.len() {
            return Err(Error::Invalid {
                message: format!("{} psi values given for {} modules", c.psi.len(), self.layout.modules.len()),
            });
        }
        if let Some(p) = c.psi.iter().find(|p| !p.is_finite()) {
            return Err(Error::out_of_range("psi (rad)", *p, "a finite angle"));
        }
        let n = c.b.norm();
        if !(n.is_finite() && n <= MAX_FIELD_T) {
            return Err(Error::out_of_range("field magnitude (T)", n, format!("finite and ≤ {MAX_FIELD_T} T")));
        }
        Ok(())
    }

    pub(crate) fn check_state(&self, state: &Rod3dState) -> Result<()> {
        if state.rotations.len() != self.layout.n_bodies {
            return Err(Error::Invalid {
                message: format!(
                    "rod3d state has {} rotations, the model {}",
                    state.rotations.len(),
                    self.layout.n_bodies
                ),
            });
        }
        Ok(())
    }

    /// One Newton solve at `controls` from `start` (no continuation).
    pub fn solve3(&self, start: &Rod3dState, controls: &Controls3) -> Result<Rod3dState> {
        self.check_controls(controls)?;
        self.check_state(start)?;
        let mut ws = Scratch::new(&self.layout);
        let loads = energy::Loads { b: controls.b, psi: &controls.psi, factor: 1.0, extra: None };
        let m = self.minimise(&start.rotations, &loads, &mut ws)?;
        let mut st = self.state_from(m, start, &mut ws);
        st.solved_at = Some((controls.clone(), 1.0));
        Ok(st)
    }

    /// Smallest surface gap over every body pair and obstacle, mm (∞ without any).
    pub fn clearance_mm(&self, state: &Rod3dState) -> f64 {
        if self.check_state(state).is_err() {
            return f64::NAN;
        }
        let mut f = layout::Frames::default();
        self.layout.frames(&state.rotations, &mut f);
        let pairs = self.pairs.iter().map(|p| self.pair_gap(p, &f));
        let obstacles = (0..self.obstacles.len()).map(|o| self.obstacle_force(o, &f).1);
        pairs.chain(obstacles).fold(f64::INFINITY, f64::min) / MM
    }

    /// The equilibrium reached by ramping every load from the straight robot at the
    /// robot's own psi values (as `rmcr solve`), with the events met on the ramp.
    pub fn solve_from_straight(&self, b: Vector3<f64>) -> Result<Rod3dEquilibrium> {
        let psi = self.robot_psi();
        let path = |s: f64| (Controls3 { b: b * s, psi: psi.clone() }, s, None);
        let (state, events) = self.follow_loads(&self.straight(), &path)?;
        let mut eq = self.report3(&state, &Controls3 { b, psi: psi.clone() })?;
        eq.events = events;
        Ok(eq)
    }
}
